"""Torch views of the robot state in every world, and the quantities derived from it."""

from __future__ import annotations

import newton
import torch
import warp as wp

from umv_lab.sim.scene import RobotLayout
from umv_lab.utils.math import quat_rotate_inverse


class RobotData:
    """Zero-copy views of a Newton state plus derived frames, refreshed once per policy step.

    Shapes: ``root_pos (N, 3)``, ``root_quat (N, 4)`` xyzw, ``root_lin_vel_w/_b (N, 3)`` (bike COM
    velocity in world / bike frame), ``root_ang_vel_w/_b (N, 3)``, ``projected_gravity (N, 3)`` (gravity
    direction in the bike frame), ``joint_pos/joint_vel (N, J)`` in ``joint_names`` order,
    ``body_pos (N, B, 3)``, ``body_quat (N, B, 4)``.
    """

    def __init__(self, state: newton.State, layout: RobotLayout, num_envs: int, device: str) -> None:
        self.layout = layout
        self.num_envs = num_envs
        self.joint_names = layout.joint_names
        self.joint_q = wp.to_torch(state.joint_q).view(num_envs, layout.coords_per_world)
        self.joint_qd = wp.to_torch(state.joint_qd).view(num_envs, layout.dofs_per_world)
        self.body_q = wp.to_torch(state.body_q).view(num_envs, layout.bodies_per_world, 7)
        self.body_qd = wp.to_torch(state.body_qd).view(num_envs, layout.bodies_per_world, 6)
        dev = torch.device(device)
        self.coord_idx = torch.tensor([layout.coord_index[j] for j in layout.joint_names], device=dev)
        self.dof_idx = torch.tensor([layout.dof_index[j] for j in layout.joint_names], device=dev)
        self.gravity_w = torch.tensor([0.0, 0.0, -1.0], device=dev).expand(num_envs, 3)
        root = layout.root_body
        # views (always current) and persistent buffers for derived quantities: refresh() writes in place,
        # so a captured step and eager code read the same tensors
        self.root_pos = self.body_q[:, root, :3]
        self.root_quat = self.body_q[:, root, 3:7]
        self.root_lin_vel_w = self.body_qd[:, root, :3]
        self.root_ang_vel_w = self.body_qd[:, root, 3:6]
        self.body_pos = self.body_q[..., :3]
        self.body_quat = self.body_q[..., 3:7]
        self._frame_b = torch.zeros(num_envs, 3, 3, device=dev)  # lin vel, ang vel, gravity in the bike frame
        self.root_lin_vel_b = self._frame_b[:, 0]
        self.root_ang_vel_b = self._frame_b[:, 1]
        self.projected_gravity = self._frame_b[:, 2]
        self.joint_pos = torch.zeros(num_envs, len(layout.joint_names), device=dev)
        self.joint_vel = torch.zeros_like(self.joint_pos)
        self.refresh()

    def joint_index(self, name: str) -> int:
        """Column of joint ``name`` in ``joint_pos``/``joint_vel``; raises naming the valid joints."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise KeyError(f"unknown joint '{name}'; valid: {', '.join(self.joint_names)}") from None

    def body_index(self, name: str) -> int:
        """Index of body ``name`` within a world; raises naming the valid bodies."""
        try:
            return self.layout.body_names.index(name)
        except ValueError:
            raise KeyError(f"unknown body '{name}'; valid: {', '.join(self.layout.body_names)}") from None

    def refresh(self) -> None:
        """Recompute derived quantities from the views (call after each physics step or reset)."""
        world = torch.stack((self.root_lin_vel_w, self.root_ang_vel_w, self.gravity_w), 1)
        self._frame_b.copy_(quat_rotate_inverse(self.root_quat.unsqueeze(1), world))  # one batched rotation
        torch.index_select(self.joint_q, 1, self.coord_idx, out=self.joint_pos)
        torch.index_select(self.joint_qd, 1, self.dof_idx, out=self.joint_vel)
