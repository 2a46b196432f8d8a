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
from umv_lab.utils.math import quat_conjugate, quat_mul, rotation_vector


@register("observation")
def reference_error(env: Any) -> torch.Tensor:
    """``(N, 6)``: the base position minus the reference's in the world frame [m] (the frame of the deviation
    termination; a heading frame would flip when the flipping reference passes upside down), then the rotation
    from the reference's base orientation to the robot's as a rotation vector in the reference's base frame [rad]."""
    ref = imitation_state(env).reference()
    turn = rotation_vector(quat_mul(quat_conjugate(ref.quat), env.robot.root_quat))
    return torch.cat((env.robot.root_pos - ref.pos, turn), dim=1)
