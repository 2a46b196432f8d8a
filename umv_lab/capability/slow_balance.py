"""Slow balance on the locked robot: can steering feedback alone hold it up rolling slowly forwards or backwards?

The three-point turn reverses at 0.4 m/s or more and its policies fall over while reversing
(``docs/guided_tasks.md``). This probe asks whether the simulated robot can balance there at all: the rear wheel
servoed at a constant speed, the head and neck held (``neck``, the head at -0.14 rad as the drive policy holds it),
and the steering setpoint linear in the roll and its rate, ``q_s* = clip(k_roll roll + k_rate roll_rate, +-0.6)``,
from a 0.03 rad roll. Every (speed, k_roll, k_rate) of the grid runs in its own world until the roll passes
0.6 rad or the bike or head touches the ground, for ``seconds`` at most; the guided formulation's PD gains.

``python -m umv_lab.capability.slow_balance [speeds=-0.3,-0.6,-1.0,0.6] [k_roll=...] [k_rate=...] [neck=2.0]
[seconds=6] [sim.device=cpu]`` prints, per speed, how many controllers held for the whole time and the best five.
"""

from __future__ import annotations

import itertools
import json
import sys
from dataclasses import dataclass

import torch

from umv_lab.capability.wheelie import CONTACT_N, R, WheelieRig
from umv_lab.cli.options import Command, Option

START_ROLL = 0.03  # rad
FALLEN_ROLL = 0.6  # rad
STEER_CLIP = 0.6  # rad, inside the 0.8 rad stops
HEAD = -0.14  # rad: the head's setpoint (the drive policy's in a track stand)
OPTIONS = Command(
    "slow balance probe",
    (
        Option("speeds", "floats", (-0.3, -0.6, -1.0, 0.6), "rear-wheel speeds [m/s] (negative: reversing)"),
        Option("k_roll", "floats", (-32.0, -16.0, -8.0, -4.0, 0.0, 4.0, 8.0, 16.0, 32.0), "rad of steer per rad"),
        Option("k_rate", "floats", (-4.0, -1.0, -0.3, 0.0, 0.3, 1.0, 4.0), "rad of steer per rad/s of roll rate"),
        Option("neck", "float", 2.0, "the neck's held setpoint [rad] (0: folded, 2.09: fully raised)"),
        Option("seconds", "float", 6.0, "longest hold [s]", positive=True),
        Option("sim.device", default="cpu", help="cpu or cuda"),
    ),
    usage="[name=value ...]",
    program="python -m umv_lab.capability.slow_balance",
)


@dataclass
class HoldTimes:
    """Per world: its ``(speed, k_roll, k_rate)`` and the time it stayed up ``held_s``."""

    cases: list[tuple[float, float, float]]
    held_s: torch.Tensor


def hold_times(
    cases: list[tuple[float, float, float]], neck: float = 2.0, seconds: float = 6.0, device: str = "cpu"
) -> HoldTimes:
    """Run every ``(speed [m/s], k_roll, k_rate)`` of ``cases`` in its own world (module doc)."""
    rig = WheelieRig(len(cases), device, robot_version="locked", formulation="guided")
    speed, k_roll, k_rate = (torch.tensor([c[i] for c in cases], dtype=torch.float, device=rig.dev) for i in range(3))
    rig.reset(0.0, START_ROLL, speed, neck, HEAD)  # on both wheels
    s = rig.state()
    alive = torch.ones(rig.n, dtype=torch.bool, device=rig.dev)
    held = torch.zeros(rig.n, device=rig.dev)
    for _ in range(round(seconds / rig.step_dt)):
        steer = (k_roll * s["roll"] + k_rate * s["roll_rate"]).clamp(-STEER_CLIP, STEER_CLIP)
        s = rig.step(q_s=steer, q_n=neck, q_h=HEAD, q_w=speed / R)
        alive &= (s["roll"].abs() < FALLEN_ROLL) & (s["body"] <= CONTACT_N)
        held += alive.float() * rig.step_dt
    return HoldTimes(cases, held.cpu())


def summary(result: HoldTimes, seconds: float, best: int = 5) -> dict[str, dict]:
    """Per speed: controllers that held the whole time, and the ``best`` ``(k_roll, k_rate, held_s)``."""
    out: dict[str, dict] = {}
    for v in dict.fromkeys(c[0] for c in result.cases):
        idx = [i for i, c in enumerate(result.cases) if c[0] == v]
        ranked = sorted(idx, key=lambda i: -float(result.held_s[i]))[:best]
        out[f"{v:+.2f} m/s"] = {
            "held_all": sum(float(result.held_s[i]) >= seconds - 0.05 for i in idx),
            "controllers": len(idx),
            "best": [(*result.cases[i][1:], round(float(result.held_s[i]), 2)) for i in ranked],
        }
    return out


def main(argv: list[str]) -> int:
    """Print the hold times' summary as JSON."""
    opts = OPTIONS.parse_or_usage(argv)
    if opts is None:
        return 2
    cases = list(itertools.product(opts["speeds"], opts["k_roll"], opts["k_rate"]))
    result = hold_times(cases, opts["neck"], opts["seconds"], opts["sim.device"])
    print(json.dumps({"neck": opts["neck"], "seconds": opts["seconds"], **summary(result, opts["seconds"])}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
