"""Curriculum terms (footnotes of Tables S3-S5 and Table S10)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch

from umv_lab.managers.registry import register


@register("curriculum")
def reward_weight_after(env: Any, env_mask: torch.Tensor, term: str, weight: float, after_iteration: int) -> float:
    """Switch reward ``term`` to ``weight`` once training passes ``after_iteration``; logs the weight."""
    rm = env.reward_manager
    if env.learning_iteration >= after_iteration and rm.weights[term] != weight:
        rm.set_weight(term, weight)
    return rm.weights[term]


@register("curriculum")
def termination_after(env: Any, env_mask: torch.Tensor, term: str, after_iteration: int) -> float:
    """Enable termination ``term`` from ``after_iteration`` on; logs 1 when enabled."""
    tm = env.termination_manager
    if env.learning_iteration >= after_iteration:
        tm.set_enabled(term, True)
    return float(tm.enabled[term])


@register("curriculum")
def termination_param_ramp(
    env: Any,
    env_mask: torch.Tensor,
    term: str,
    param: str,
    start: float,
    end: float,
    from_iteration: int,
    to_iteration: int,
    step: float = 0.0,
) -> float:
    """Ramp termination ``term``'s ``param`` from ``start`` (lenient) to ``end`` between two iterations
    ("linear interp. A to B", Table S10). The term is enabled from ``from_iteration``. ``step`` > 0 moves the
    value in steps of that size, so that a captured env step is re-captured once a step, not every iteration."""
    tm = env.termination_manager
    it = env.learning_iteration
    value = _ramp(start, end, it - from_iteration, to_iteration - from_iteration, step)
    tm.set_param(term, param, value)
    tm.set_enabled(term, it >= from_iteration)
    return value


def _ramp(start: float, end: float, done: float, length: float, step: float = 0.0) -> float:
    """``start`` before the ramp (``done`` <= 0), ``end`` after ``length`` iterations, linear between; rounded to
    a multiple of ``step`` when it is > 0."""
    frac = min(max(done / max(length, 1), 0.0), 1.0)
    value = start + frac * (end - start)
    return round(value / step) * step if step > 0 else value


class FirstSuccess:
    """Iterations at which a success was first seen, by ``(command, metric, threshold)``: ``"first_success"`` in
    ``env.task_state``, kept by checkpoints, so a resumed run keeps its success-triggered switches."""

    def __init__(self) -> None:
        self.found: dict[str, int] = {}  # key -> iteration of the first success
        self._checked: dict[str, int] = {}  # key -> iteration last checked (at most one host read per iteration)

    @staticmethod
    def key(command: str, metric: str, threshold: float) -> str:
        """The name of one success criterion."""
        return f"{command}/{metric}>{float(threshold)!r}"

    def first(self, key: str, iteration: int, achieved: Callable[[], bool]) -> int | None:
        """The iteration of ``key``'s first success; while there is none, ``achieved()`` is asked once per iteration."""
        if key not in self.found and self._checked.get(key) != iteration:
            self._checked[key] = iteration
            if achieved():
                self.found[key] = iteration
        return self.found.get(key)

    def state_dict(self) -> dict[str, Any]:
        """The found iterations (plain data)."""
        return {"found": dict(self.found)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Remember the saved first successes."""
        self.found.update({str(k): int(v) for k, v in state.get("found", {}).items()})


FIRST_SUCCESS = "first_success"  # the name of the :class:`FirstSuccess` state in ``env.task_state``


def first_success_iteration(env: Any, command: str, metric: str = "success", threshold: float = 0.0) -> int | None:
    """Iteration at which some environment first finished an episode with ``metric > threshold``.

    The command term must offer ``metric(name) -> (N,)`` of each env's latest finished episode. Checked at
    most once per PPO iteration (one host read), remembered afterwards (also across a resume).
    """
    state = env.task_state.get_or_create(FIRST_SUCCESS, FirstSuccess)
    return state.first(
        FirstSuccess.key(command, metric, threshold),
        env.learning_iteration,
        lambda: bool((env.command_manager.term(command).metric(metric) > threshold).any()),
    )


@register("curriculum")
def termination_after_success(
    env: Any,
    env_mask: torch.Tensor,
    term: str,
    after_iterations: int,
    command: str,
    metric: str = "success",
    threshold: float = 0.0,
) -> float:
    """Enable termination ``term`` ``after_iterations`` after the first success ("N iter. after success",
    Table S10); logs 1 when enabled."""
    first = first_success_iteration(env, command, metric, threshold)
    tm = env.termination_manager
    if first is not None and env.learning_iteration >= first + after_iterations:
        tm.set_enabled(term, True)
    return float(tm.enabled[term])


@register("curriculum")
def termination_param_ramp_after_success(
    env: Any,
    env_mask: torch.Tensor,
    term: str,
    param: str,
    start: float,
    end: float,
    ramp_iterations: int,
    command: str,
    metric: str = "success",
    threshold: float = 0.0,
    after_iterations: int = 0,
    step: float = 0.01,
) -> float:
    """Hold termination ``term``'s ``param`` at ``start`` until ``after_iterations`` past the first success, then
    ramp it linearly to ``end`` over ``ramp_iterations`` (the guided column's "after success" schedules, applied
    to a threshold), in steps of ``step`` so that a captured env step is re-captured only at each step; logs the
    value."""
    first = first_success_iteration(env, command, metric, threshold)
    done = -1 if first is None else env.learning_iteration - first - after_iterations
    value = _ramp(start, end, done, ramp_iterations, step)
    env.termination_manager.set_param(term, param, value)
    return value


@register("curriculum")
def reward_weight_after_success(
    env: Any,
    env_mask: torch.Tensor,
    term: str,
    weight: float,
    command: str,
    after_iterations: int = 0,
    metric: str = "success",
    threshold: float = 0.0,
) -> float:
    """Switch reward ``term`` to ``weight`` once the robot first succeeds (plus ``after_iterations``): the
    footnotes "activated after the robot first completes the reference" of Tables S6, S7."""
    first = first_success_iteration(env, command, metric, threshold)
    rm = env.reward_manager
    if first is not None and env.learning_iteration >= first + after_iterations:
        rm.set_weight(term, weight)
    return rm.weights[term]
