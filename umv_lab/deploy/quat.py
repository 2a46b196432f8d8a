"""Quaternion helpers of the deployment runtime in numpy (x, y, z, w order, as ``umv_lab/utils/math.py`` in torch)."""

from __future__ import annotations

import numpy as np


def quat_from_euler_xyz(roll: float | np.ndarray, pitch: float | np.ndarray, yaw: float | np.ndarray) -> np.ndarray:
    """Quaternion(s) (x, y, z, w) ``(..., 4)`` of the intrinsic rotation yaw (z), pitch (y), roll (x)
    (``utils/math.py``); scalars give one ``(4,)``, arrays of angles one quaternion each."""
    cr, sr = np.cos(np.asarray(roll) / 2), np.sin(np.asarray(roll) / 2)
    cp, sp = np.cos(np.asarray(pitch) / 2), np.sin(np.asarray(pitch) / 2)
    cy, sy = np.cos(np.asarray(yaw) / 2), np.sin(np.asarray(yaw) / 2)
    return np.stack(
        (
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ),
        axis=-1,
    )


def quat_rotate(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``v (..., 3)`` by the unit quaternion(s) ``q (..., 4)`` (x, y, z, w)."""
    xyz, w = q_xyzw[..., :3], q_xyzw[..., 3:4]
    t = 2.0 * np.cross(xyz, v)
    return v + w * t + np.cross(xyz, t)


def quat_rotate_inverse(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``v (..., 3)`` by the inverse of the unit quaternion(s) ``q (..., 4)`` (x, y, z, w)."""
    xyz, w = q_xyzw[..., :3], q_xyzw[..., 3:4]
    t = 2.0 * np.cross(xyz, v)
    return v - w * t + np.cross(xyz, t)


def yaw_from_quat(q_xyzw: np.ndarray) -> float:
    """Heading (rotation about world z) of a quaternion (x, y, z, w)."""
    x, y, z, w = q_xyzw
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
