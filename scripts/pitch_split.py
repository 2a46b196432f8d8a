"""Probe: where a standing push's nose-down pitch momentum sits, body by body, up to lift-off.

One world pushes the neck to ``setpoint`` (default 3.5 rad, about 3.4 m/s of lift-off) with the head
level and holds it. Every other policy step until just after lift-off it prints each body's share of
the angular momentum about y (nose-down positive, N m s), the total, the CoM and head x and the bike's
pitch rate (negative: nose-up, a wheelie). Usage: ``python scripts/pitch_split.py [setpoint]`` (CPU).
"""

from __future__ import annotations

import sys

import torch

from umv_lab.capability.jumps import AIRBORNE, STANDING, JumpRig, held_push

BODIES = ("bike", "fork", "front_wheel", "rear_wheel", "neck", "head")


def main(setpoint: float = 3.5) -> None:
    rig = JumpRig(1, "cpu", log=False)
    sim, robot = rig.sim, rig.sim.robot
    index = [robot.body_index(b) for b in BODIES]
    rows = []
    step = sim.step

    def step_and_record() -> None:
        step()
        shares = sim.whole_body.angular_momentum_by_body(robot.body_q, robot.body_qd)[0, :, 1]
        com_x = float(sim.whole_body.com(robot.body_q)[0, 0])
        head_x = float(robot.body_pos[0, robot.body_index("head"), 0])
        rows.append((shares[index].clone(), float(shares.sum()), com_x, head_x, float(robot.root_ang_vel_b[0, 1])))

    sim.step = step_and_record
    rollout = rig.rollout(held_push(torch.tensor([setpoint])), STANDING)
    lift = int((rollout.clearance[:, 0] > AIRBORNE).float().argmax())
    print(f"push setpoint {setpoint} rad, lift-off at {float(rollout.time[lift]):.2f} s")
    print("t [s] " + " ".join(f"{b:>11}" for b in BODIES) + "   total  CoM x  head x  bike pitch rate")
    for i in range(0, lift + 3):
        shares, total, com_x, head_x, rate = rows[i]
        if i % 2 and i < lift:
            continue
        cells = " ".join(f"{float(v):+11.1f}" for v in shares)
        print(f"{float(rollout.time[i]):.2f}  {cells}  {total:+6.1f}  {com_x:5.2f}  {head_x:6.2f}  {rate:+6.1f}")


if __name__ == "__main__":
    main(*(float(a) for a in sys.argv[1:2]))
