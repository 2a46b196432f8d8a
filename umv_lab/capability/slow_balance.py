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

from umv_lab.cli.options import Command, Option
from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg
from umv_lab.sim.simulation import Simulation
from umv_lab.utils.math import quat_from_euler_xyz

R = robot_params.UMV.wheel_radius
START_ROLL = 0.03  # rad
FALLEN_ROLL = 0.6  # rad
STEER_CLIP = 0.6  # rad, inside the 0.8 rad stops
HEAD = -0.14  # rad: the head's setpoint (the drive policy's in a track stand)
CONTACT_N = 1.0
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
    n = len(cases)
    sim = Simulation(SimCfg(num_envs=n, device=device, robot_version="locked", formulation="guided"))
    dev, r = sim.torch_device, sim.robot
    speed, k_roll, k_rate = (torch.tensor([c[i] for c in cases], dtype=torch.float, device=dev) for i in range(3))
    q = torch.zeros(n, len(r.joint_names), device=dev)
    qd = torch.zeros_like(q)
    q[:, r.joint_index("q_n")], q[:, r.joint_index("q_h")] = neck, HEAD
    qd[:, r.joint_index("q_w")] = qd[:, r.joint_index("q_f")] = speed / R
    pos = torch.zeros(n, 3, device=dev)
    pos[:, 2] = R
    zero = torch.zeros(n, device=dev)
    quat = quat_from_euler_xyz(torch.full((n,), START_ROLL, device=dev), zero, zero)
    vel = torch.stack((speed, zero, zero), 1)
    sim.reset_envs(torch.ones(n, dtype=torch.bool, device=dev), pos, quat, vel, joint_pos=q, joint_vel=qd)
    joints = robot_params.actuated_joints("locked")
    pos_target = torch.zeros(n, len(joints), device=dev)
    vel_target = torch.zeros_like(pos_target)
    pos_target[:, joints.index("q_n")], pos_target[:, joints.index("q_h")] = neck, HEAD
    vel_target[:, joints.index("q_w")] = speed / R
    contacts = sim.contacts
    bodies = [contacts.column(b) for b in ("bike", "head")]
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    held = torch.zeros(n, device=dev)
    for _ in range(round(seconds / sim.step_dt)):
        roll = torch.asin((-r.projected_gravity[:, 1]).clamp(-1.0, 1.0))
        steer = (k_roll * roll + k_rate * r.root_ang_vel_b[:, 0]).clamp(-STEER_CLIP, STEER_CLIP)
        pos_target[:, joints.index("q_s")] = steer
        sim.set_joint_targets(pos_target, vel_target)
        sim.step()
        roll = torch.asin((-r.projected_gravity[:, 1]).clamp(-1.0, 1.0))
        touched = contacts.peak[:, bodies].amax(1) > CONTACT_N
        alive &= (roll.abs() < FALLEN_ROLL) & ~touched
        held += alive.float() * sim.step_dt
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
