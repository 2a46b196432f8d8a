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


def _step_rate(u: np.ndarray) -> np.ndarray:
    """d/du of :func:`~umv_lab.motion.keyframes.minimum_jerk` (0 outside [0, 1])."""
    inside = (u > 0.0) & (u < 1.0)
    return np.where(inside, 30.0 * u**2 - 60.0 * u**3 + 30.0 * u**4, 0.0)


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
    flight = landing_s - take_off_s
    u = (motion.time - take_off_s) / flight
    out.base_pos[:, 2] += (height * kf.minimum_jerk(u)).astype(out.base_pos.dtype)
    out.base_lin_vel[:, 2] += (height * _step_rate(u) / flight).astype(out.base_lin_vel.dtype)
    x_land = float(np.interp(landing_s, motion.time, motion.base_pos[:, 0]))
    y_land = float(np.interp(landing_s, motion.time, motion.base_pos[:, 1]))
    edge = x_land - margin
    scene = dict(motion.scene)
    scene["table"] = {"center": [edge + length / 2.0, y_land], "half": [length / 2.0, width / 2.0], "height": height}
    out.meta = {
        **motion.meta,
        "name": f"{motion.meta.get('name', 'motion')}_table{round(height * 100):d}",
        "source": f"onto_table({motion.meta.get('name', '?')}, height={height:g}, take_off={take_off_s:g}, "
        f"landing={landing_s:g}, margin={margin:g})",
        "scene": scene,
    }
    return out.validate("onto_table")


def settle(motion: ReferenceMotion, start_s: float, joints: tuple[str, ...] = ("q_h", "q_n", "q_s")) -> ReferenceMotion:
    """``motion`` whose ``joints`` move from where they are at ``start_s`` to 0 (the crouched default pose) by its
    end, on a minimum-jerk curve (their velocities its rate); before ``start_s`` nothing changes. For a reference
    that ends in a pose the next policy cannot start from (the probe's flip ends with the head folded at -2.8 rad,
    where the drive policy fails: docs/imitation_tasks.md). ValueError for a start outside the motion or an unknown
    joint."""
    if not 0.0 <= start_s < motion.duration:
        raise ValueError(f"settle: start ({start_s}) must lie in [0, {motion.duration:.2f}) s")
    out = copy.deepcopy(motion)
    span = motion.duration - start_s
    u = (motion.time - start_s) / span
    blend, rate = kf.minimum_jerk(u), _step_rate(u) / span
    for name in joints:
        pos, _ = motion.joint(name)
        j = motion.joint_names.index(name)
        held = float(np.interp(start_s, motion.time, pos))
        after = motion.time >= start_s
        out.joint_pos[after, j] = (held * (1.0 - blend[after])).astype(out.joint_pos.dtype)
        out.joint_vel[after, j] = (-held * rate[after]).astype(out.joint_vel.dtype)
    out.meta = {
        **motion.meta,
        "name": f"{motion.meta.get('name', 'motion')}_settled",
        "source": f"settle({motion.meta.get('name', '?')}, start={start_s:g}, joints={','.join(joints)})",
    }
    return out.validate("settle")
