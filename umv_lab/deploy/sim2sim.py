"""The sim2sim suites: ``umv eval``'s evaluations run in plain MuJoCo through the deploy runtime.

``tracking`` (twist policies): the grid, episode length and metrics of ``umv_lab/eval/tracking_grid.py``,
``episodes`` episodes per cell (2, as ``umv eval``'s 50 environments), one MuJoCo world per episode,
sequentially or in ``workers`` processes, under each requested perturbation.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.deploy.perturbations import perturbation
from umv_lab.deploy.runtime import Runtime
from umv_lab.eval import tracking_grid

_RUNTIMES: dict[tuple[str, str], Runtime] = {}  # per process: one runtime per (policy, perturbation)


def _runtime(policy: str, pert: str) -> Runtime:
    key = (policy, pert)
    if key not in _RUNTIMES:
        _RUNTIMES[key] = Runtime(policy, perturbation=perturbation(pert))
    return _RUNTIMES[key]


@dataclass
class EpisodeResult:
    """One held-command episode: mean errors after settling, whether (and by what) it terminated."""

    perturbation: str
    cell: int
    repeat: int
    lin_vel_error: float
    yaw_rate_error: float
    fell: bool
    terms: list[str] = field(default_factory=list)


def tracking_episode(
    policy: str,
    pert: str,
    cell: int,
    repeat: int,
    command: str = "twist",
    seconds: float = tracking_grid.SECONDS,
    settle_s: float = tracking_grid.SETTLE_S,
    seed: int = 0,
    step_hook: Callable[[Runtime, Any], None] | None = None,
) -> EpisodeResult:
    """Hold grid command ``cell`` for one episode (seeded by cell and repeat) and measure it."""
    rt = _runtime(policy, pert)
    target = tracking_grid.grid()[cell]
    rt.time = 0.0
    rt.reset(np.random.default_rng([seed, cell, repeat]))
    steps, settle = tracking_grid.step_counts(rt.policy_dt, seconds, settle_s)
    sums, count, fell, terms = np.zeros(2), 0, False, []
    for k in range(steps):
        rt.commands[command][:] = target
        info = rt.step()
        if info.terminated:
            fell, terms = True, terms + info.terms
            rt.reset()
        if step_hook is not None:
            step_hook(rt, info)
        if k >= settle:
            st = rt.world.state()
            sums += tracking_grid.twist_errors(float(st.lin_vel_b[0]), float(st.ang_vel_w[2]), target)
            count += 1
        if not np.isfinite(rt.world.data.qpos).all():
            raise FloatingPointError(f"MuJoCo state became non-finite ({pert}, command {target}, step {k})")
    err = sums / max(count, 1)
    return EpisodeResult(pert, cell, repeat, float(err[0]), float(err[1]), fell, terms)


def _job(args: tuple) -> EpisodeResult:
    return tracking_episode(*args)


@dataclass
class TrackingSummary:
    """Per-cell means over the episodes of one perturbation (grid shape ``(speeds, yaw_rates)``)."""

    perturbation: str
    lin_vel_error: np.ndarray
    yaw_rate_error: np.ndarray
    fall_rate: np.ndarray
    terms: dict[str, int]

    def summary(self) -> dict[str, float]:
        return {
            "mean_lin_vel_error": float(self.lin_vel_error.mean()),
            "mean_yaw_rate_error": float(self.yaw_rate_error.mean()),
            "fall_rate": float(self.fall_rate.mean()),
        }


def summarise(results: list[EpisodeResult]) -> dict[str, TrackingSummary]:
    """Group episode results by perturbation and average them per grid cell."""
    shape = (len(tracking_grid.SPEEDS), len(tracking_grid.YAW_RATES))
    out = {}
    for pert in dict.fromkeys(r.perturbation for r in results):
        rs = [r for r in results if r.perturbation == pert]
        cells = shape[0] * shape[1]
        lin, yaw, fall, n = np.zeros(cells), np.zeros(cells), np.zeros(cells), np.zeros(cells)
        terms: dict[str, int] = {}
        for r in rs:
            lin[r.cell] += r.lin_vel_error
            yaw[r.cell] += r.yaw_rate_error
            fall[r.cell] += r.fell
            n[r.cell] += 1
            for t in r.terms:
                terms[t] = terms.get(t, 0) + 1
        n = np.maximum(n, 1)
        out[pert] = TrackingSummary(
            pert, (lin / n).reshape(shape), (yaw / n).reshape(shape), (fall / n).reshape(shape), terms
        )
    return out


def run_tracking(
    policy: str | Path,
    perturbations: list[str],
    episodes: int = tracking_grid.EPISODES_PER_CELL,
    workers: int = 1,
    seconds: float = tracking_grid.SECONDS,
    seed: int = 0,
    progress: bool = True,
) -> dict[str, TrackingSummary]:
    """The tracking suite under each perturbation; a progress line on stderr."""
    for p in perturbations:
        perturbation(p)  # unknown names fail before any work
    cells = len(tracking_grid.grid())
    jobs = [
        (str(policy), p, c, r, "twist", seconds, tracking_grid.SETTLE_S, seed)
        for p in perturbations
        for r in range(episodes)
        for c in range(cells)
    ]
    results: list[EpisodeResult] = []
    t0 = time.perf_counter()

    def report(res: EpisodeResult) -> None:
        results.append(res)
        if progress:
            done = len(results)
            rate = (time.perf_counter() - t0) / done
            falls = sum(r.fell for r in results if r.perturbation == res.perturbation)
            sys.stderr.write(
                f"\r[sim2sim] {done}/{len(jobs)} episodes ({res.perturbation}: {falls} fell), "
                f"{time.perf_counter() - t0:.0f} s, ~{rate * (len(jobs) - done):.0f} s left   "
            )
            sys.stderr.flush()

    if workers <= 1:
        for job in jobs:
            report(_job(job))
    else:
        ctx = mp.get_context("fork" if sys.platform != "win32" else "spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            for res in pool.map(_job, jobs, chunksize=max(1, math.ceil(len(jobs) / (8 * workers)))):
                report(res)
    if progress:
        sys.stderr.write("\n")
    return summarise(results)
