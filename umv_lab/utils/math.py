"""Quaternion and frame helpers on batched torch tensors.

Quaternions follow Newton/Warp: (x, y, z, w) with w last.
"""

from __future__ import annotations

import torch


def quat_conjugate(q: torch.Tensor) -> torch.Tensor:
    """Conjugate (inverse for unit quaternions) of quaternions ``(..., 4)``."""
    return torch.cat((-q[..., :3], q[..., 3:]), dim=-1)


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product ``a * b`` of quaternions ``(..., 4)``."""
    ax, ay, az, aw = a.unbind(-1)
    bx, by, bz, bw = b.unbind(-1)
    return torch.stack(
        (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ),
        dim=-1,
    )


def quat_rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors ``v (..., 3)`` by unit quaternions ``q (..., 4)``."""
    xyz, w = q[..., :3], q[..., 3:]
    t = 2.0 * torch.linalg.cross(xyz, v, dim=-1)
    return v + w * t + torch.linalg.cross(xyz, t, dim=-1)


def quat_rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate world vectors ``v`` into the frame of ``q`` (apply the inverse rotation)."""
    return quat_rotate(quat_conjugate(q), v)


def quat_from_euler_xyz(roll: torch.Tensor, pitch: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """Quaternion of the intrinsic rotation yaw (z), then pitch (y), then roll (x)."""
    cr, sr = torch.cos(roll * 0.5), torch.sin(roll * 0.5)
    cp, sp = torch.cos(pitch * 0.5), torch.sin(pitch * 0.5)
    cy, sy = torch.cos(yaw * 0.5), torch.sin(yaw * 0.5)
    return torch.stack(
        (
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ),
        dim=-1,
    )


def yaw_from_quat(q: torch.Tensor) -> torch.Tensor:
    """Heading (rotation about world z) of quaternions ``(..., 4)``."""
    x, y, z, w = q.unbind(-1)
    return torch.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wrap_to_pi(angle: torch.Tensor) -> torch.Tensor:
    """Wrap angles to ``[-pi, pi)``."""
    return torch.remainder(angle + torch.pi, 2.0 * torch.pi) - torch.pi


def quat_angle_between(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Smallest rotation angle in ``[0, pi]`` taking unit quaternion ``a`` to ``b``."""
    dot = torch.abs((a * b).sum(-1)).clamp(max=1.0)
    return 2.0 * torch.acos(dot)


def vector_angle(u: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Angle in ``[0, pi]`` between the vectors ``u`` and ``v`` ``(N, 3)`` (atan2: exact near 0 and pi too)."""
    return torch.atan2(torch.linalg.vector_norm(torch.cross(u, v, dim=1), dim=1), (u * v).sum(1))


def rotation_vector(q: torch.Tensor) -> torch.Tensor:
    """Axis x angle ``(N, 3)`` of unit quaternions ``q (N, 4)`` xyzw, the angle in ``[0, pi]``."""
    q = torch.where(q[:, 3:4] < 0.0, -q, q)  # the short way round
    s = torch.linalg.vector_norm(q[:, :3], dim=1, keepdim=True)
    angle = 2.0 * torch.atan2(s, q[:, 3:4])
    return q[:, :3] * torch.where(s > 1e-6, angle / s.clamp(min=1e-6), torch.full_like(s, 2.0))
