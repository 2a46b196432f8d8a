"""Probe: does pitching the bike up before the push (a pop) leave it upright in the air?

Rolling at 1.3 m/s on flat ground, each world spins its rear wheel up for up to 0.6 s (a wheelie) and
starts a held push (neck setpoint 3.5 rad, head level) once the bike is pitched up by the trigger angle
(at 0.7 s at the latest). Printed per world: when the push started, the bike's pitch at lift-off
(nose-down positive), the whole-body pitch momentum then, lift-off vz, and the bike's pitch 0.5 s
after lift-off. Usage: ``python scripts/pop_probe.py [sim.device]`` (cpu by default).
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace

import torch

from umv_lab.capability.jumps import AIRBORNE, TABLE_1M, JumpRig

FLAT = replace(TABLE_1M, name="rolling", table_height=0.0, seconds=1.6)
START = 0.7  # s: the push starts here
# (pop seconds, pop wheel speed [m/s], pitch that starts the push [rad])
POPS = [(0.0, 1.3, 1.2)] + [(0.6, wheel, pitch) for wheel in (7.0, 9.0, 11.0) for pitch in (0.2, 0.35, 0.5, 0.65, 0.8)]


def profiles() -> torch.Tensor:
    """One table-scenario profile per pop, the push held up (no tuck); unnamed entries idle or 0."""
    held = {"start": START, "speed": 1.3, "push_neck": 3.5, "push_seconds": 0.5, "tuck_neck": 1.5}
    held.update({"tuck_seconds": 0.6, "land_neck": 1.5, "push_wheel": 1.3, "tuck_wheel": 1.3, "land_wheel": 1.3})
    rows = []
    for sec, wheel, pitch in POPS:
        values = {**held, "pop_seconds": sec, "pop_wheel": wheel, "pop_pitch": pitch}
        rows.append(replace(FLAT, seed=tuple(values.items())).seed_profile())
    return torch.stack(rows)


def main(device: str = "cpu") -> None:
    rig = JumpRig(len(POPS), device, log=False)
    ro = rig.rollout(profiles().to(rig.dev), FLAT)
    air = (ro.clearance > AIRBORNE) & (ro.time.view(-1, 1) > ro.extra["pushed_at"].view(1, -1))
    lift = air.float().argmax(0)
    later = round(0.5 / rig.sim.step_dt)
    print(
        "pop [s]  wheel [m/s]  trigger [deg]  push at [s]  pitch at lift-off [deg]  momentum [N m s]  vz [m/s]"
        "  pitch +0.5 s [deg]"
    )
    for k, (sec, wheel, trig) in enumerate(POPS):
        lead = f"{sec:7.2f}  {wheel:11.1f}  {math.degrees(trig):13.0f}  {float(ro.extra['pushed_at'][k]):11.2f}"
        i = int(lift[k])
        if not bool(air[:, k].any()):
            print(f"{lead}  (no lift-off)")
            continue
        j = min(i + later, len(ro.time) - 1)
        print(
            f"{lead}  {math.degrees(float(ro.pitch[i, k])):23.1f}"
            f"  {float(ro.pitch_momentum[i, k]):16.2f}  {float(ro.com_vz[i, k]):8.2f}"
            f"  {math.degrees(float(ro.pitch[j, k])):18.1f}"
        )


if __name__ == "__main__":
    main(*sys.argv[1:2])
