"""Probe: the whole-body pitch momentum that a standing push leaves at lift-off, against the push setpoint.

Each world pushes the neck to a setpoint (held: no tuck) with the head level and records, when both tyres
leave the ground, the CoM height and vertical speed and the angular momentum about y (nose-down
positive, conserved in flight: divided by the pitch inertia, 1.3 to 5.5 kg m^2, it is the bike's spin). Usage:
``python scripts/pitch_probe.py [sim.device]`` (cpu by default).
"""

from __future__ import annotations

import sys

import torch

from umv_lab.capability.jumps import AIRBORNE, STANDING, JumpRig, held_push


def main(device: str = "cpu") -> None:
    setpoints = torch.tensor([1.4, 1.8, 2.2, 2.8, 3.5, 4.2, 5.0])
    rig = JumpRig(len(setpoints), device, log=False)
    ro = rig.rollout(held_push(setpoints).to(rig.dev), STANDING)
    air = ro.clearance > AIRBORNE
    lift = air.float().argmax(0)
    print("push setpoint [rad]  lift-off CoM [m]  vz [m/s]  pitch momentum [N m s]")
    for k in range(len(setpoints)):
        if not bool(air[:, k].any()):
            print(f"{float(setpoints[k]):19.2f}  (no lift-off)")
            continue
        i = int(lift[k])
        print(
            f"{float(setpoints[k]):19.2f}  {float(ro.com_z[i, k]):16.3f}  {float(ro.com_vz[i, k]):8.2f}"
            f"  {float(ro.pitch_momentum[i, k]):22.2f}"
        )


if __name__ == "__main__":
    main(*sys.argv[1:2])
