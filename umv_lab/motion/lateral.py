"""A keyframe stand-in for the lateral table jump reference (paper: Table 1 row 15; docs/imitation_tasks.md).

The paper's pi_lj imitates rollouts of the waypoint-following policy pi_lj0 (``umv motion record``); until one is
trained, ``tasks/lateral_jump.yaml`` starts from this reference: the Yoll robot rolls forward at ``speed``, swings
its neck up and its Yoll joint out over ``push_s``, and hops sideways onto a table on its left in a ballistic
flight of ``flight_s`` (no rotation: the body stays upright), landing ``inset`` past the table's near edge, then
rolls to a stop. Like the flip's, it need not be physically consistent.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from umv_lab.motion import keyframes as kf
from umv_lab.motion.reference import ReferenceMotion
from umv_lab.robot import params as robot_params


@dataclass(frozen=True)
class LateralKeyframes:
    """The generator's settings (module doc)."""

    speed: float = 1.0  # m/s forward throughout
    lead_in_s: float = 0.5
    push_s: float = 0.2
    flight_s: float = 0.45
    lead_out_s: float = 0.8
    table_edge: float = 0.35  # m: the table's near edge left of the bike's centre line
    table_height: float = 0.3  # m
    inset: float = 0.45  # m: the bike's centre line past the edge after landing
    table_length: float = 4.0  # m along the bike
    table_width: float = 1.5  # m across it
    neck_takeoff: float = 1.4  # rad
    yoll_takeoff: float = 0.3  # rad

    def __post_init__(self) -> None:
        for name in ("speed", "lead_in_s", "push_s", "flight_s", "lead_out_s", "table_width", "table_length"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"lateral jump: {name} must be positive, got {getattr(self, name)}")


def lateral_jump_reference(settings: LateralKeyframes | None = None) -> ReferenceMotion:
    """The stand-in lateral jump reference (Yoll robot: joints q_h, q_n, q_y, q_s, q_w, q_f)."""
    s = settings or LateralKeyframes()
    r = robot_params.UMV.wheel_radius
    t_to = s.lead_in_s + s.push_s
    t_land = t_to + s.flight_s
    duration = t_land + s.lead_out_s
    y_land = s.table_edge + s.inset
    vz = kf.ballistic_launch(s.flight_s, s.table_height)

    def forward(t: np.ndarray) -> np.ndarray:
        tau = np.clip(t - t_land, 0.0, s.lead_out_s)
        return np.where(t <= t_land, s.speed * t, s.speed * (t_land + tau - tau**2 / (2.0 * s.lead_out_s)))

    def base_pos(t: np.ndarray) -> np.ndarray:
        tau = np.clip(t - t_to, 0.0, s.flight_s)
        y = y_land * tau / s.flight_s
        z = np.where(t >= t_land, r + s.table_height, r + vz * tau - 0.5 * kf.GRAVITY * tau**2)
        return np.stack((forward(t), y, np.where(t <= t_to, r, z)), 1)

    def base_euler(t: np.ndarray) -> np.ndarray:
        return np.zeros((t.shape[0], 3))

    times = (0.0, s.lead_in_s, t_to, t_to + 0.5 * s.flight_s, t_land, t_land + 0.5 * s.lead_out_s)
    neck = (0.0, 0.0, s.neck_takeoff, 0.4, 0.5, 0.0)
    yoll = (0.0, 0.0, s.yoll_takeoff, -0.5 * s.yoll_takeoff, 0.0, 0.0)
    wheel = lambda t: forward(t) / r  # noqa: E731
    joints = {
        "q_h": lambda t: -kf.keyframe_curve(t, times, neck),  # head level: q_h = -q_n
        "q_n": lambda t: kf.keyframe_curve(t, times, neck),
        "q_y": lambda t: kf.keyframe_curve(t, times, yoll),
        "q_s": np.zeros_like,
        "q_w": wheel,
        "q_f": wheel,
    }
    x0 = -1.0
    scene = {
        "table": {
            "center": [x0 + s.table_length / 2.0, s.table_edge + s.table_width / 2.0],
            "half": [s.table_length / 2.0, s.table_width / 2.0],
            "height": s.table_height,
        }
    }
    meta = {
        "source": "generator:lateral_jump (stand-in for pi_lj0 rollouts)",
        "settings": asdict(s),
        "robot_version": "yoll",
        "scene": scene,
        "keyframes_s": {"take_off": t_to, "landing": t_land},
    }
    return kf.sample_motion("lateral_jump", duration, base_pos, base_euler, joints, meta)
