"""Event manager: randomisation and perturbations at start-up, at reset, and at random intervals."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.term import Term, format_table, parse_terms

MODES = ("startup", "reset", "interval")


class EventManager:
    """Applies event terms ``func(env, env_mask, **params)`` by mode.

    ``startup`` terms run once for all environments when the environment is built, ``reset`` terms for
    the environments being reset, ``interval`` terms (pushes) for each environment when its own timer,
    drawn from ``interval_s: [lo, hi]``, expires. A term with ``training_only: true`` (a start that helps
    training but is not the task's, such as ``recorded_state_init``) is skipped once :meth:`disable_training_only`
    has been called (evaluation mode).
    """

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        terms = parse_terms(
            "event",
            cfg,
            "events",
            {"mode": None, "interval_s": None, "training_only": False},
            env,
            skip=("env", "env_mask"),
        )
        self.by_mode: dict[str, list[Term]] = {m: [] for m in MODES}
        for t in terms:
            mode = t.settings["mode"]
            if mode not in MODES:
                raise ConfigError(f"events.{t.name}: mode must be one of {', '.join(MODES)}, got {mode!r}")
            if mode == "interval":
                iv = t.settings["interval_s"]
                if not (isinstance(iv, (list, tuple)) and len(iv) == 2 and 0 < iv[0] <= iv[1]):
                    raise ConfigError(f"events.{t.name}: interval events need interval_s: [lo, hi] with 0 < lo <= hi")
            self.by_mode[mode].append(t)
        self.disabled: set[str] = set()  # modes switched off (evaluation: no pushes)
        self.skipped: set[str] = set()  # terms switched off (evaluation: no training-only starts)
        n, dev = env.num_envs, env.device
        self._timers = {t.name: torch.zeros(n, device=dev) for t in self.by_mode["interval"]}
        for t in self.by_mode["interval"]:
            self._draw(t, torch.ones(n, dtype=torch.bool, device=dev))

    def _draw(self, t: Term, mask: torch.Tensor) -> None:
        lo, hi = t.settings["interval_s"]
        timer = self._timers[t.name]
        timer.copy_(torch.where(mask, torch.empty_like(timer).uniform_(lo, hi), timer))

    def disable_mode(self, mode: str) -> None:
        """Stop applying the terms of ``mode`` (their timers stop too); a captured step is captured again."""
        if mode not in MODES:
            raise KeyError(f"unknown event mode '{mode}'; valid: {', '.join(MODES)}")
        if mode not in self.disabled:
            self.disabled.add(mode)
            self.env.invalidate_step_graph()

    def disable_training_only(self) -> None:
        """Stop applying the terms marked ``training_only``; a captured step is captured again."""
        names = {t.name for terms in self.by_mode.values() for t in terms if t.settings["training_only"]}
        if names - self.skipped:
            self.skipped |= names
            self.env.invalidate_step_graph()

    def term(self, name: str) -> Term:
        """The configured event term ``name`` (of any mode)."""
        for terms in self.by_mode.values():
            for t in terms:
                if t.name == name:
                    return t
        names = [t.name for terms in self.by_mode.values() for t in terms]
        raise KeyError(f"unknown event term '{name}'; valid: {', '.join(names) or 'none'}")

    def apply(self, mode: str, env_mask: torch.Tensor, dt: float = 0.0) -> None:
        """Run the terms of ``mode`` for ``env_mask``; interval terms also advance their timers by dt."""
        if mode in self.disabled:
            return
        if mode == "interval":
            for t in self.by_mode["interval"]:
                timer = self._timers[t.name]
                timer -= dt
                due = timer <= 0
                t(self.env, due)
                self._draw(t, due)
            return
        for t in self.by_mode[mode]:
            if t.name not in self.skipped:
                t(self.env, env_mask)

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        return {}

    def summary(self) -> str:
        rows = [(t.name, t.func_name, m, t.settings["interval_s"] or "-") for m in MODES for t in self.by_mode[m]]
        return format_table("events", ("term", "func", "mode", "interval_s"), rows)
