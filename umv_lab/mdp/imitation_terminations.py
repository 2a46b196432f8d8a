"""Terminations of the motion-imitation column of Table S9 that the kind modules lack: reference position and
orientation deviation (d) and the mechanical joint power limit (c). Thresholds are not in the paper:
``docs/imitation_tasks.md``."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.imitation import imitation_state
from umv_lab.mdp.indexing import axis_columns
from umv_lab.utils.math import quat_angle_between, quat_rotate_inverse, vector_angle


@register("termination")
def reference_position_deviation(env: Any, limit: float = 0.5, axes: list | None = None) -> torch.Tensor:
    """The base more than ``limit`` [m] from the reference's base position while the phase is below 1; ``axes``
    (of the world's ``x, y, z``) measures the distance along those only (``[z]``: the height, as mjlab's tracking
    task ``bad_ref_pos_z_only``)."""
    state = imitation_state(env)
    offset = env.robot.root_pos - state.reference().pos
    if axes is not None:
        offset = offset[:, axis_columns(env, axes)]
    err = torch.linalg.vector_norm(offset, dim=1)
    return (err > limit) & (state.current_phase() < 1.0)


@register("termination")
def reference_orientation_deviation(env: Any, limit: float = 1.0, measure: str = "rotation") -> torch.Tensor:
    """The base orientation more than ``limit`` [rad] from the reference's while the phase is below 1. ``measure``
    ``rotation``: the whole relative rotation; ``tilt``: the angle between the gravity directions seen in the two
    base frames, blind to a turn about the world's z (as mjlab's tracking task ``bad_ref_ori`` compares projected
    gravity)."""
    state = imitation_state(env)
    reference = state.reference().quat
    robot = env.robot
    if measure == "rotation":
        angle = quat_angle_between(robot.root_quat, reference)
    elif measure == "tilt":
        angle = vector_angle(robot.projected_gravity, quat_rotate_inverse(reference, robot.gravity_w))
    else:
        raise ValueError(f"reference_orientation_deviation: unknown measure {measure!r}; valid: rotation, tilt")
    return (angle > limit) & (state.current_phase() < 1.0)


@register("termination")
def mechanical_power_limit(env: Any, limit: float = 5000.0) -> torch.Tensor:
    """Mechanical joint power ``|sum_j tau_j qd_j|`` of the latest substep above ``limit`` [W]."""
    return env.sim.actuator.mechanical_power.abs() > limit
