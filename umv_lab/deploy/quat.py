"""Quaternion helpers of the deployment runtime in numpy (x, y, z, w order, as ``umv_lab/utils/math.py`` in torch)."""

from __future__ import annotations

import math

import numpy as np


def quat_from_euler_xyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of the intrinsic rotation yaw (z), pitch (y), roll (x) (``utils/math.py``)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ]
    )


def quat_rotate(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``v (3,)`` by the unit quaternion ``q`` (x, y, z, w)."""
    xyz, w = q_xyzw[:3], q_xyzw[3]
    t = 2.0 * np.cross(xyz, v)
    return v + w * t + np.cross(xyz, t)


def quat_rotate_inverse(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``v (3,)`` by the inverse of the unit quaternion ``q`` (x, y, z, w)."""
    xyz, w = q_xyzw[:3], q_xyzw[3]
    t = 2.0 * np.cross(xyz, v)
    return v - w * t + np.cross(xyz, t)


def yaw_from_quat(q_xyzw: np.ndarray) -> float:
    """Heading (rotation about world z) of a quaternion (x, y, z, w)."""
    x, y, z, w = q_xyzw
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
