"""Hop feasibility on the simulator, before any training: how high both tyres get while driving, landing upright.

Two batched cross-entropy searches (``cem.py``) over the open-loop neck/head profile of ``jumps.py`` at a
constant wheel speed, on the guided formulation's PD gains (:func:`run_probe`). ``docs/guided_tasks.md`` gives
the figures.

``python -m umv_lab.capability.hop [population=256] [iterations=25]`` (2-core CPU: about 6 min at 252 x 25).
"""

from __future__ import annotations

import json
import math
import sys
import time
from typing import Any

import torch

from umv_lab.cli.options import Command, Option

PROBE_SPEED = 2.0  # m/s: the approach speed of the probe (a hop while driving)
PROBE_TARGETS = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8)  # m: the Fig. S2(C, D) hop heights


def probe_scenario(speed: float = PROBE_SPEED) -> Any:
    """A rolling jump on flat ground at constant wheel speed: the open-loop neck/head profile of
    ``capability/jumps.py`` (push, tuck, land; no pitch feedback, no pop, no wheel phases)."""
    from umv_lab.capability.jumps import Scenario

    return Scenario("hop_probe", seconds=2.2, start_window=(0.1, 0.6), start_speed=speed, top_speed=speed)


def landed_upright(ro: Any) -> torch.Tensor:
    """Worlds ``(N,)`` that end with both tyres on the ground (bottoms below 5 cm), the bike within 30 deg of
    upright, and that never tipped past 60 deg on the way."""
    from umv_lab.capability.jumps import kept_upright

    down = (ro.wheel_bottom[-1] < 0.05).all(1)
    return down & (ro.upright[-1] > math.cos(math.radians(30.0))) & kept_upright(ro)


def run_probe(population: int = 256, iterations: int = 25, seed: int = 0, device: str = "cpu") -> dict[str, Any]:
    """How high both tyres get (bike within 20 deg of level) in a hop at :data:`PROBE_SPEED`, landing upright.

    Two batched cross-entropy searches (``capability/cem.py``) on the guided formulation's PD gains: (1) the
    highest level clearance with an upright landing; (2) one search per height of :data:`PROBE_TARGETS`
    (``population // len(PROBE_TARGETS)`` worlds each, all in one simulation) for a landed hop whose level
    clearance is at least that height. Returns the figures (printed as JSON by ``__main__``).
    """
    from umv_lab.capability.cem import cross_entropy_search
    from umv_lab.capability.jumps import JumpRig, level_clearance, summary

    scen = probe_scenario()
    t0 = time.time()
    rig = JumpRig(population, device, formulation="guided", log=False)

    def clear_and_land(p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, Any]:
        ro = rig.rollout(p, scen)
        return level_clearance(ro), landed_upright(ro), ro

    def best_height(p: torch.Tensor) -> torch.Tensor:
        c, ok, _ = clear_and_land(p)
        return c - 2.0 * (~ok).float()

    res = cross_entropy_search(
        best_height, 1, scen.profile_dim, population, iterations, max(4, population // 16), seed=seed, device=rig.dev
    )
    c, ok, ro = clear_and_land(res.best_params.expand(population, -1).contiguous())
    best = summary(ro, scen, 0)
    out: dict[str, Any] = {
        "speed": PROBE_SPEED,
        "population": population,
        "iterations": iterations,
        "max_level_clearance_landed": float(c[0]) if bool(ok[0]) else None,
        "best": best,
    }
    per = population // len(PROBE_TARGETS)
    targets = torch.tensor(PROBE_TARGETS, device=rig.dev)
    rig_t = (
        rig if per * len(PROBE_TARGETS) == population else JumpRig(per * len(PROBE_TARGETS), device, "guided", False)
    )

    def reach(p: torch.Tensor) -> torch.Tensor:
        ro = rig_t.rollout(p, scen)
        c, ok = level_clearance(ro), landed_upright(ro)
        h = targets.repeat_interleave(per)
        return torch.minimum(c, h) - 2.0 * (~ok).float() - 0.1 * (c - h).clamp(min=0.0)  # reach h, not beyond

    res_t = cross_entropy_search(
        reach,
        len(PROBE_TARGETS),
        scen.profile_dim,
        per,
        iterations,
        min(per, max(4, per // 8)),
        seed=seed,
        device=rig.dev,
    )
    ro = rig_t.rollout(res_t.best_params.repeat_interleave(per, 0).contiguous(), scen)
    c, ok = level_clearance(ro)[::per], landed_upright(ro)[::per]
    power = ro.electrical_power.max(0).values[::per]
    out["targets"] = [
        {"height": h, "level_clearance": round(float(ci), 3), "landed_upright": bool(oi), "peak_kw": float(pw) / 1e3}
        for h, ci, oi, pw in zip(PROBE_TARGETS, c, ok, power)
    ]
    out["seconds"] = round(time.time() - t0, 1)
    return out


OPTIONS = Command(
    "hop probe",
    (
        Option("population", "int", 256, "worlds of the search", positive=True),
        Option("iterations", "int", 25, "search iterations", positive=True),
    ),
    usage="[name=value ...]",
    program="python -m umv_lab.capability.hop",
)


def main(argv: list[str]) -> int:
    """Print the probe's figures as JSON."""
    opts = OPTIONS.parse_or_usage(argv)
    if opts is None:
        return 2
    print(json.dumps(run_probe(opts["population"], opts["iterations"]), indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
