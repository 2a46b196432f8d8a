"""A flat-ground reference made to land on a table (the flip-on-table ablation, Fig. S2 F-H; docs/imitation_tasks.md).

:func:`onto_table` raises the base from take-off to landing by a minimum-jerk step of the table's height (the base's
vertical velocity gains the step's rate), keeps it raised after the landing, and names the table in the scene: its
near edge ``margin`` behind where the base (the rear axle) lands, as the keyframe generator places it
(``motion/flip.py``). The joints and the orientation are the flat flip's. So the result is kinematically a flip onto
the table, not a dynamically consistent one (a higher landing shortens the fall): a reference for RSI and imitation,
which IMI rounds may then replace by the policy's own rollouts.
"""

from __future__ import annotations

import copy

import numpy as np

from umv_lab.motion import keyframes as kf
from umv_lab.motion.reference import ReferenceMotion


def _ramp(time: np.ndarray, start_s: float, span_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A minimum-jerk step from 0 at ``start_s`` to 1 ``span_s`` later, and its rate [1/s], at ``time``."""
    u = (time - start_s) / span_s
    return kf.minimum_jerk(u), kf.minimum_jerk_rate(u) / span_s


def _derived(
    motion: ReferenceMotion, out: ReferenceMotion, suffix: str, source: str, **meta: object
) -> ReferenceMotion:
    """``out`` named after ``motion`` with ``suffix``, its ``source`` and any other ``meta`` keys set, validated."""
    name = motion.meta.get("name", "motion")
    out.meta = {**motion.meta, "name": f"{name}_{suffix}", "source": source, **meta}
    return out.validate(out.meta["name"])


def onto_table(
    motion: ReferenceMotion,
    height: float,
    take_off_s: float,
    landing_s: float,
    margin: float = 0.25,
    length: float = 3.0,
    width: float = 1.5,
) -> ReferenceMotion:
    """``motion`` landing ``height`` m higher, on a table (module doc); ValueError for a height below 0 or times
    outside the motion or out of order."""
    if height < 0.0:
        raise ValueError(f"onto_table: height must be >= 0 m, got {height}")
    if not 0.0 <= take_off_s < landing_s <= motion.duration:
        raise ValueError(
            f"onto_table: need 0 <= take_off ({take_off_s}) < landing ({landing_s}) "
            f"<= the motion's {motion.duration:.2f} s"
        )
    out = copy.deepcopy(motion)
    step, rate = _ramp(motion.time, take_off_s, landing_s - take_off_s)
    out.base_pos[:, 2] += (height * step).astype(out.base_pos.dtype)
    out.base_lin_vel[:, 2] += (height * rate).astype(out.base_lin_vel.dtype)
    x_land = float(np.interp(landing_s, motion.time, motion.base_pos[:, 0]))
    y_land = float(np.interp(landing_s, motion.time, motion.base_pos[:, 1]))
    edge = x_land - margin
    scene = dict(motion.scene)
    scene["table"] = {"center": [edge + length / 2.0, y_land], "half": [length / 2.0, width / 2.0], "height": height}
    source = (
        f"onto_table({motion.meta.get('name', '?')}, height={height:g}, take_off={take_off_s:g}, "
        f"landing={landing_s:g}, margin={margin:g})"
    )
    return _derived(motion, out, f"table{round(height * 100):d}", source, scene=scene)


def settle(motion: ReferenceMotion, start_s: float, joints: tuple[str, ...] = ("q_h", "q_n", "q_s")) -> ReferenceMotion:
    """``motion`` whose ``joints`` move from where they are at ``start_s`` to 0 (the crouched default pose) by its
    end, on a minimum-jerk curve (their velocities its rate); before ``start_s`` nothing changes. For a reference
    that ends in a pose the next policy cannot start from (the probe's flip ends with the head folded at -2.8 rad,
    where the drive policy fails: docs/imitation_tasks.md). ValueError for a start outside the motion or an unknown
    joint."""
    if not 0.0 <= start_s < motion.duration:
        raise ValueError(f"settle: start ({start_s}) must lie in [0, {motion.duration:.2f}) s")
    out = copy.deepcopy(motion)
    blend, rate = _ramp(motion.time, start_s, motion.duration - start_s)
    after = motion.time >= start_s
    for name in joints:
        pos, _ = motion.joint(name)
        j = motion.joint_names.index(name)
        held = float(np.interp(start_s, motion.time, pos))
        out.joint_pos[after, j] = (held * (1.0 - blend[after])).astype(out.joint_pos.dtype)
        out.joint_vel[after, j] = (-held * rate[after]).astype(out.joint_vel.dtype)
    source = f"settle({motion.meta.get('name', '?')}, start={start_s:g}, joints={','.join(joints)})"
    return _derived(motion, out, "settled", source)
