"""Privileged (critic) observation of motion imitation: where the robot is against the reference.

Not in Table S1(C), which gives the imitation critic only the bike's linear velocity: without it the value cannot
tell a ride that stays on the reference from one drifting towards the position-deviation termination (the actor
cannot either, and does not get it: the paper keeps references out of the policy's observations). Why it was added:
``docs/imitation_tasks.md`` ("The critic sees the reference error").
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.imitation import imitation_state
from umv_lab.utils.math import quat_conjugate, quat_mul


def rotation_vector(q: torch.Tensor) -> torch.Tensor:
    """Axis x angle ``(N, 3)`` of unit quaternions ``q (N, 4)`` xyzw, the angle in ``[0, pi]``."""
    q = torch.where(q[:, 3:4] < 0.0, -q, q)  # the short way round
    s = torch.linalg.vector_norm(q[:, :3], dim=1, keepdim=True)
    angle = 2.0 * torch.atan2(s, q[:, 3:4])
    return q[:, :3] * torch.where(s > 1e-6, angle / s.clamp(min=1e-6), torch.full_like(s, 2.0))


@register("observation")
def reference_error(env: Any) -> torch.Tensor:
    """``(N, 6)``: the base position minus the reference's in the world frame [m] (the frame of the deviation
    termination; a heading frame would flip when the flipping reference passes upside down), then the rotation
    from the reference's base orientation to the robot's as a rotation vector in the reference's base frame [rad]."""
    ref = imitation_state(env).reference()
    turn = rotation_vector(quat_mul(quat_conjugate(ref.quat), env.robot.root_quat))
    return torch.cat((env.robot.root_pos - ref.pos, turn), dim=1)
