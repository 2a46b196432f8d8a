"""Keyframe tools of the reference generators: smooth joint keyframes, ballistic flight, and a motion sampled
from functions of time (velocities by differentiation on a fine grid, then kept at the policy rate).

A generated reference need not be physically consistent (the IMI loop replaces it by the policy's own rollouts);
it must be smooth and kinematically sensible: wheels on the ground before take-off and after landing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from umv_lab.deploy.quat import quat_from_euler_xyz
from umv_lab.motion.reference import ReferenceMotion
from umv_lab.robot import params as robot_params

GRAVITY = 9.81  # m/s^2
POLICY_DT = 0.02  # s: 50 Hz
FINE = 20  # fine samples per frame for the derivatives


def minimum_jerk(s: np.ndarray) -> np.ndarray:
    """``10 s^3 - 15 s^4 + 6 s^5`` on ``s`` clipped to [0, 1]: 0 -> 1 with zero rate and acceleration at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def minimum_jerk_rate(s: np.ndarray) -> np.ndarray:
    """d/ds of :func:`minimum_jerk`: ``30 s^2 - 60 s^3 + 30 s^4`` on (0, 1), 0 outside."""
    inside = (s > 0.0) & (s < 1.0)
    return np.where(inside, 30.0 * s**2 - 60.0 * s**3 + 30.0 * s**4, 0.0)


def keyframe_curve(t: np.ndarray, times: Sequence[float], values: Sequence[float]) -> np.ndarray:
    """Values at ``t`` through keyframes ``(times[k], values[k])``, minimum-jerk between neighbours (held
    outside the first and last keyframe)."""
    times, values = np.asarray(times, float), np.asarray(values, float)
    if times.ndim != 1 or times.shape != values.shape or (np.diff(times) <= 0).any():
        raise ValueError(f"keyframes need increasing times and one value each, got {times} and {values}")
    out = np.full_like(t, values[0], dtype=float)
    for k in range(len(times) - 1):
        s = (t - times[k]) / (times[k + 1] - times[k])
        inside = (t >= times[k]) & (t <= times[k + 1])
        out = np.where(inside, values[k] + (values[k + 1] - values[k]) * minimum_jerk(s), out)
    return np.where(t > times[-1], values[-1], out)


def ballistic_launch(flight_s: float, rise: float) -> float:
    """Vertical launch speed [m/s] of a ballistic flight of ``flight_s`` [s] that lands ``rise`` [m] higher."""
    return (rise + 0.5 * GRAVITY * flight_s**2) / flight_s


def rotation_centre() -> np.ndarray:
    """The whole robot's centre of mass at the default (crouched) pose in the root frame ``(3,)``: the point that a
    generated flight keeps on a ballistic path (the body turns about it)."""
    rear_axle = np.array(robot_params.UMV.link("bike").origin)
    return np.asarray(robot_params.UMV.com, float) - rear_axle


def rotation_matrices(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(T, 3, 3)`` of unit quaternions ``(T, 4)`` xyzw."""
    x, y, z, w = quat.T
    return np.stack(
        (
            np.stack((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)), -1),
            np.stack((2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)), -1),
            np.stack((2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)), -1),
        ),
        -2,
    )


def angular_velocity(quat: np.ndarray, dt: float) -> np.ndarray:
    """World angular velocity ``(T, 3)`` of a sign-continuous quaternion path sampled every ``dt``:
    ``omega = 2 (dq/dt) q^-1`` (vector part)."""
    dq = np.gradient(quat, dt, axis=0)
    x, y, z, w = quat.T
    conj = np.stack((-x, -y, -z, w), -1)
    ax, ay, az, aw = dq.T
    bx, by, bz, bw = conj.T
    prod = np.stack(
        (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        -1,
    )
    return 2.0 * prod


def sample_motion(
    name: str,
    duration: float,
    base_pos: Callable[[np.ndarray], np.ndarray],
    base_euler: Callable[[np.ndarray], np.ndarray],
    joints: dict[str, Callable[[np.ndarray], np.ndarray]],
    meta: dict[str, Any],
    dt: float = POLICY_DT,
) -> ReferenceMotion:
    """A reference from functions of time ``t (F,)``: ``base_pos -> (F, 3)`` (root origin), ``base_euler -> (F, 3)``
    (roll, pitch, yaw, unwrapped) and one joint angle ``(F,)`` each; velocities are their time derivatives on a
    grid ``FINE`` times finer than ``dt``, kept every ``dt`` up to ``duration``."""
    frames = round(duration / dt) + 1
    fine = np.arange((frames - 1) * FINE + 1) * (dt / FINE)
    pos = np.asarray(base_pos(fine), float)
    euler = np.asarray(base_euler(fine), float)
    quat = quat_from_euler_xyz(euler[:, 0], euler[:, 1], euler[:, 2])
    for i in range(1, len(quat)):  # sign-continuous for the derivative
        if np.dot(quat[i - 1], quat[i]) < 0:
            quat[i] = -quat[i]
    names = tuple(joints)
    jp = np.stack([np.asarray(f(fine), float) for f in joints.values()], 1) if names else np.zeros((len(fine), 0))
    h = dt / FINE
    keep = slice(None, None, FINE)
    return ReferenceMotion(
        time=fine[keep],
        base_pos=pos[keep],
        base_quat=quat[keep],
        base_lin_vel=np.gradient(pos, h, axis=0)[keep],
        base_ang_vel=angular_velocity(quat, h)[keep],
        joint_names=names,
        joint_pos=jp[keep],
        joint_vel=np.gradient(jp, h, axis=0)[keep],
        meta={"name": name, **meta},
    ).validate(name)
