"""Time to a skill (``umv bench train``): training time and env-steps until training-time metrics first reach
their targets, so that sample efficiency and throughput are judged together.

A target is ``<metric><op><value>`` with ``op`` one of ``>=`` and ``<=``, or ``<metric>:<value>`` (``<=`` for a
metric whose name contains ``error``, ``>=`` otherwise); several, comma-separated, must hold at the same
iteration. ``<metric>`` is a logged scalar tag (``Metrics/twist/error_lin_vel_x``) or its unique ending
(``error_lin_vel_x``, ``terrain_levels/success_top``).

Two ways to measure: train a new run until the targets hold (or a time limit passes), or read a finished run's
TensorBoard events (``run=<dir>``; for runs trained in chunks on a GPU machine, whose events come back).
Training time is the sum of rsl-rl's collection and update times (``Perf/collection_time`` +
``Perf/learning_time``), without set-up and kernel compilation; env-steps are those of the iterations up to
the first one that meets the targets.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from umv_lab.errors import ConfigError, did_you_mean

UNKNOWN_AFTER = 10  # iterations before a metric that no tag names is an error (episode metrics come late)
_TARGET = re.compile(r"^\s*([^:<>=\s]+)\s*(>=|<=|:)\s*([-+0-9.eE]+)\s*$")


@dataclass(frozen=True)
class Target:
    """A metric that must reach ``value``: at most (``below``) or at least."""

    metric: str
    value: float
    below: bool

    def met(self, value: float) -> bool:
        """Whether ``value`` meets the target."""
        return value <= self.value if self.below else value >= self.value

    def __str__(self) -> str:
        return f"{self.metric} {'<=' if self.below else '>='} {self.value:g}"


def parse_targets(text: str) -> list[Target]:
    """``"error_lin_vel_x:0.05,success>=0.9"`` -> targets; a one-line ConfigError for anything else."""
    targets = []
    for part in [p for p in str(text).split(",") if p.strip()]:
        m = _TARGET.match(part)
        if not m:
            raise ConfigError(
                f"bench train: target '{part.strip()}' is not <metric>:<value>, <metric>>=<value> or <metric><=<value>"
            )
        metric, op, value = m.groups()
        below = op == "<=" or (op == ":" and "error" in metric.lower())
        targets.append(Target(metric, float(value), below))
    if not targets:
        raise ConfigError("bench train: give target=<metric>:<value> (e.g. target=error_lin_vel_x:0.05)")
    return targets


def resolve_metric(metric: str, tags: list[str]) -> str | None:
    """The logged tag that ``metric`` names (the tag itself or its unique ending after a ``/``); None while no
    tag matches; a ConfigError when several do."""
    if metric in tags:
        return metric
    matches = [t for t in tags if t.endswith("/" + metric)]
    if len(matches) > 1:
        raise ConfigError(f"bench train: metric '{metric}' is ambiguous: {', '.join(sorted(matches))}")
    return matches[0] if matches else None


@dataclass
class Reached:
    """The first iteration at which every target held, and what it took to get there."""

    iteration: int
    env_steps: int
    train_seconds: float
    values: dict[str, float]


class TargetWatch:
    """Follows the scalars of each logged iteration and reports the first iteration that meets every target."""

    def __init__(self, targets: list[Target]) -> None:
        self.targets = targets
        self.env_steps = 0
        self.train_seconds = 0.0
        self.reached: Reached | None = None
        self.tags: list[str] = []

    def update(
        self, iteration: int, scalars: dict[str, float], totals: tuple[int, float] | None = None
    ) -> Reached | None:
        """Account for one iteration's scalars; the :class:`Reached` record once every target holds.

        ``totals``: (env-steps, wall-clock seconds of learning) so far, where the trainer knows them exactly;
        otherwise they are summed from the iteration's times and rate (``Perf/total_fps``, an integer: within one
        env-step per second of iteration), its seconds taken from ``Perf/wall_fps`` where the run logged it (the
        host-timed rsl-rl figures miss asynchronous GPU work: ``umv_lab/rl/logger.py``)."""
        if totals is not None:
            self.env_steps, self.train_seconds = int(totals[0]), float(totals[1])
        else:
            seconds = scalars.get("Perf/collection_time", 0.0) + scalars.get("Perf/learning_time", 0.0)
            steps = round(scalars.get("Perf/total_fps", 0.0) * seconds)
            wall_fps = scalars.get("Perf/wall_fps", 0.0)
            self.train_seconds += steps / wall_fps if wall_fps > 0 else seconds
            self.env_steps += steps
        self.tags = sorted(set(self.tags) | set(scalars))
        if self.reached is None:
            values = {}
            for t in self.targets:
                tag = resolve_metric(t.metric, list(scalars))
                if tag is None or not t.met(scalars[tag]):
                    return None
                values[tag] = scalars[tag]
            self.reached = Reached(iteration, self.env_steps, self.train_seconds, values)
        return self.reached

    def unknown_metrics(self) -> list[str]:
        """The targets' metrics that no logged tag names (checked once scalars have been seen)."""
        return [t.metric for t in self.targets if self.tags and resolve_metric(t.metric, self.tags) is None]


def watch_run(run_dir: Path, targets: list[Target]) -> TargetWatch:
    """Replay a run's TensorBoard events through a :class:`TargetWatch`."""
    from umv_lab.eval.training_curve import read_scalars

    series = read_scalars(run_dir)
    if not series:
        raise ConfigError(f"bench train: no TensorBoard events in {run_dir}")
    by_iteration: dict[int, dict[str, float]] = {}
    for tag, points in series.items():
        if tag.endswith("/time"):  # rsl-rl's series over seconds, not iterations
            continue
        for it, value in points:
            by_iteration.setdefault(it, {})[tag] = value
    watch = TargetWatch(targets)
    for it in sorted(by_iteration):
        watch.update(it, by_iteration[it])
    return watch


def train_until(cfg: dict[str, Any], targets: list[Target], minutes: float) -> tuple[TargetWatch, Path, float]:
    """Train a new run of ``cfg`` until every target holds or ``minutes`` of wall-clock pass; the watch, the
    run directory and the wall-clock seconds (set-up and compilation included). A metric that no logged tag
    names after :data:`UNKNOWN_AFTER` iterations is a ConfigError naming the logged ones."""
    from umv_lab.rl.train import StopTraining, stop_after, train

    watch, start, first = TargetWatch(targets), time.perf_counter(), []

    def on_iteration(it: int, scalars: dict[str, float], logger: Any) -> None:
        first[:] = first or [it]
        if watch.update(it, scalars, (logger.tot_timesteps, logger.wall_time)) is not None:
            raise StopTraining("targets reached")
        unknown = watch.unknown_metrics() if it - first[0] >= UNKNOWN_AFTER else []  # some appear late
        if unknown:
            raise ConfigError(
                f"bench train: no logged metric named {', '.join(unknown)}"
                f"{did_you_mean(unknown[0], watch.tags)}; logged: {', '.join(watch.tags)}"
            )

    run_dir = train(cfg, on_iteration=stop_after(60.0 * minutes, on_iteration, what="bench time limit"))
    return watch, run_dir, time.perf_counter() - start


def report(watch: TargetWatch, where: str, hardware: str, wall_seconds: float | None = None) -> str:
    """The lines ``umv bench train`` prints."""
    lines = [f"time to skill: {', '.join(str(t) for t in watch.targets)} ({where}, {hardware})"]
    r = watch.reached
    if r is None:
        lines.append(
            f"  not reached after {watch.train_seconds / 60:.2f} min of training and {watch.env_steps:,} env-steps"
        )
    else:
        got = ", ".join(f"{k} = {v:.4g}" for k, v in r.values.items())
        lines.append(
            f"  reached at iteration {r.iteration}: {r.train_seconds / 60:.2f} min of training, "
            f"{r.env_steps:,} env-steps ({got})"
        )
    if wall_seconds is not None:
        lines.append(f"  wall-clock of the command, set-up and compilation included: {wall_seconds / 60:.2f} min")
    return "\n".join(lines)
