"""Whole-robot quantities of every world: centre of mass, its velocity, the inertia and angular momentum about it."""

from __future__ import annotations

import newton
import torch
import warp as wp

from umv_lab.utils.math import quat_rotate


def _rotation_matrix(q: torch.Tensor) -> torch.Tensor:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)`` (xyzw)."""
    eye = torch.eye(3, device=q.device, dtype=q.dtype).expand(*q.shape[:-1], 3, 3)
    return quat_rotate(q.unsqueeze(-2), eye.transpose(-1, -2)).transpose(-1, -2)


class WholeBody:
    """Reads the model's per-world masses, CoMs and inertias (randomised values included) as views.

    Shapes: ``body_q (N, B, 7)`` and ``body_qd (N, B, 6)`` as in ``RobotData``; results per world.
    """

    def __init__(self, model: newton.Model, num_envs: int, bodies_per_world: int) -> None:
        n, b = num_envs, bodies_per_world
        self.mass = wp.to_torch(model.body_mass).view(n, b)
        self.com_local = wp.to_torch(model.body_com).view(n, b, 3)
        self.inertia_local = wp.to_torch(model.body_inertia).view(n, b, 3, 3)

    def body_com(self, body_q: torch.Tensor) -> torch.Tensor:
        """World position of each body's CoM ``(N, B, 3)``."""
        return body_q[..., :3] + quat_rotate(body_q[..., 3:7], self.com_local)

    def com(self, body_q: torch.Tensor) -> torch.Tensor:
        """Whole-robot CoM ``(N, 3)`` [m]."""
        m = self.mass.unsqueeze(-1)
        return (m * self.body_com(body_q)).sum(1) / m.sum(1)

    def com_velocity(self, body_qd: torch.Tensor) -> torch.Tensor:
        """Whole-robot CoM velocity ``(N, 3)`` [m/s] (Newton's body_qd holds each body's CoM velocity)."""
        m = self.mass.unsqueeze(-1)
        return (m * body_qd[..., :3]).sum(1) / m.sum(1)

    def body_inertia(self, body_q: torch.Tensor) -> torch.Tensor:
        """Each body's inertia about its own CoM ``(N, B, 3, 3)`` in world axes [kg m^2]."""
        rot = _rotation_matrix(body_q[..., 3:7])
        return rot @ self.inertia_local @ rot.transpose(-1, -2)

    def inertia(self, body_q: torch.Tensor) -> torch.Tensor:
        """Whole-robot inertia about its CoM ``(N, 3, 3)`` in world axes [kg m^2]."""
        own = self.body_inertia(body_q)
        d = self.body_com(body_q) - self.com(body_q).unsqueeze(1)
        eye = torch.eye(3, device=d.device, dtype=d.dtype)
        shift = (d * d).sum(-1)[..., None, None] * eye - d.unsqueeze(-1) * d.unsqueeze(-2)
        return (own + self.mass[..., None, None] * shift).sum(1)

    def angular_momentum_by_body(self, body_q: torch.Tensor, body_qd: torch.Tensor) -> torch.Tensor:
        """Each body's share ``(N, B, 3)`` of the angular momentum about the whole-body CoM [N m s], world axes.

        A share is the body's spin (its inertia times its angular velocity, ``body_qd[..., 3:6]``) plus
        the moment of its CoM's momentum relative to the whole-body CoM.
        """
        spin = (self.body_inertia(body_q) @ body_qd[..., 3:6].unsqueeze(-1)).squeeze(-1)
        d = self.body_com(body_q) - self.com(body_q).unsqueeze(1)
        v = body_qd[..., :3] - self.com_velocity(body_qd).unsqueeze(1)
        return spin + self.mass.unsqueeze(-1) * torch.cross(d, v, dim=-1)

    def angular_momentum(self, body_q: torch.Tensor, body_qd: torch.Tensor) -> torch.Tensor:
        """Whole-robot angular momentum about its CoM ``(N, 3)`` in world axes [N m s]; conserved in flight."""
        return self.angular_momentum_by_body(body_q, body_qd).sum(1)
