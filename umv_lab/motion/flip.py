"""The initial front-flip reference (paper: Table 1 row 14, Fig. S2 F-H; docs/imitation_tasks.md), from keyframes.

Phases (times in s from the start): drive straight at ``speed`` for ``lead_in_s``; ``push_s`` in which the neck
swings up (the wheels stay down); take-off; ``flight_s`` of ballistic flight of the crouched robot's centre of mass
(:func:`~umv_lab.motion.keyframes.rotation_centre`), the body turning about it by a full 2 pi of pitch, nose first
(positive pitch about the bike's y axis), on a minimum-jerk profile (peak rate ``1.875 * 2 pi / flight_s``:
19.6 rad/s for 0.6 s, the hardware's ~19 rad/s); landing on both wheels ``table_height`` above the take-off
surface; ``lead_out_s`` of rolling to a stop. The joints follow keyframes: crouched, neck up at take-off, tucked
mid-flight, half open at landing, crouched again. With a table, its near edge lies ``table_margin`` behind the
rear axle's landing point (``meta["scene"]["table"]``, which the ``reference_table`` event lays out).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from umv_lab.motion import keyframes as kf
from umv_lab.motion.reference import ReferenceMotion
from umv_lab.robot import params as robot_params


@dataclass(frozen=True)
class FlipKeyframes:
    """The generator's settings (module doc); defaults give the flat-ground flip."""

    speed: float = 2.0  # m/s approach and flight speed
    lead_in_s: float = 0.6
    push_s: float = 0.2
    flight_s: float = 0.6
    lead_out_s: float = 0.8
    table_height: float = 0.0  # m: landing surface above the take-off one (0: flat ground)
    table_margin: float = 0.25  # m: table edge behind the rear axle's landing point
    table_length: float = 3.0  # m along the approach
    table_width: float = 1.5  # m across it
    neck_takeoff: float = 1.6  # rad: q_n at take-off (neck swung up)
    head_takeoff: float = -1.2  # rad: q_h at take-off (the head pitched forward of level, -q_n)
    neck_tuck: float = 0.4  # rad: q_n mid-flight
    neck_landing: float = 0.6  # rad: q_n at touch-down (q_h = -q_n: head level)

    def __post_init__(self) -> None:
        for name in ("speed", "lead_in_s", "push_s", "flight_s", "lead_out_s"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"flip: {name} must be positive, got {getattr(self, name)}")
        if self.table_height < 0.0:
            raise ValueError(f"flip: table_height must be >= 0, got {self.table_height}")


def flip_reference(settings: FlipKeyframes | None = None, robot_version: str = "locked") -> ReferenceMotion:
    """The flip reference of ``settings`` for ``robot_version`` (joints q_h, q_n, q_s, q_w, q_f[, q_y])."""
    s = settings or FlipKeyframes()
    r = robot_params.UMV.wheel_radius
    t_to = s.lead_in_s + s.push_s
    t_land = t_to + s.flight_s
    duration = t_land + s.lead_out_s
    c_body = kf.rotation_centre()
    vz = kf.ballistic_launch(s.flight_s, s.table_height)
    x_land = s.speed * t_land

    def pitch(t: np.ndarray) -> np.ndarray:
        return 2.0 * math.pi * kf.minimum_jerk((t - t_to) / s.flight_s)

    def ground_distance(t: np.ndarray) -> np.ndarray:
        """Distance rolled (flight: at ``speed``), then a stop at constant deceleration."""
        tau = np.clip(t - t_land, 0.0, s.lead_out_s)
        return np.where(t <= t_land, s.speed * t, x_land + s.speed * tau - s.speed * tau**2 / (2.0 * s.lead_out_s))

    def base_pos(t: np.ndarray) -> np.ndarray:
        theta = pitch(t)
        tau = np.clip(t - t_to, 0.0, s.flight_s)
        centre = np.stack(
            (s.speed * t + c_body[0], np.full_like(t, c_body[1]), r + c_body[2] + vz * tau - 0.5 * kf.GRAVITY * tau**2),
            1,
        )
        c, sn = np.cos(theta), np.sin(theta)  # R_y(theta) c_body
        turned = np.stack(
            (c * c_body[0] + sn * c_body[2], np.full_like(t, c_body[1]), -sn * c_body[0] + c * c_body[2]), 1
        )
        flying = centre - turned
        rolling = np.stack((ground_distance(t), np.zeros_like(t), np.where(t >= t_land, r + s.table_height, r)), 1)
        in_flight = ((t > t_to) & (t < t_land))[:, None]
        return np.where(in_flight, flying, rolling)

    def base_euler(t: np.ndarray) -> np.ndarray:
        return np.stack((np.zeros_like(t), pitch(t), np.zeros_like(t)), 1)

    times = (0.0, s.lead_in_s, t_to, t_to + 0.45 * s.flight_s, t_land, t_land + 0.5 * s.lead_out_s)
    neck = (0.0, 0.0, s.neck_takeoff, s.neck_tuck, s.neck_landing, 0.0)
    head = (0.0, 0.0, s.head_takeoff, -s.neck_tuck, -s.neck_landing, 0.0)
    wheel = lambda t: ground_distance(t) / r  # noqa: E731  (both wheels roll, and spin on in the air)
    joints = {
        "q_h": lambda t: kf.keyframe_curve(t, times, head),
        "q_n": lambda t: kf.keyframe_curve(t, times, neck),
        "q_s": np.zeros_like,
        "q_w": wheel,
        "q_f": wheel,
    }
    if robot_version == "yoll":
        joints["q_y"] = np.zeros_like
    scene = {}
    if s.table_height > 0.0:
        edge = x_land - s.table_margin
        scene = {
            "table": {
                "center": [edge + s.table_length / 2.0, 0.0],
                "half": [s.table_length / 2.0, s.table_width / 2.0],
                "height": s.table_height,
            }
        }
    meta = {
        "source": "generator:flip",
        "settings": asdict(s),
        "robot_version": robot_version,
        "scene": scene,
        "keyframes_s": {"take_off": t_to, "apex": t_to + vz / kf.GRAVITY, "landing": t_land},
        "peak_pitch_rate": 1.875 * 2.0 * math.pi / s.flight_s,
    }
    return kf.sample_motion("flip", duration, base_pos, base_euler, joints, meta)
