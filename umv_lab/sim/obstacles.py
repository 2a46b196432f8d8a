"""Per-world static boxes (tables, ring segments, platforms) whose poses and sizes change at reset."""

from __future__ import annotations

from collections.abc import Callable

import newton
import torch
import warp as wp

from umv_lab.sim.scene import BURIED_Z, RobotLayout
from umv_lab.utils.math import quat_from_euler_xyz


class Obstacles:
    """``count`` boxes per world, each with a centre, half extents and yaw.

    ``center (N, K, 3)``, ``half_extents (N, K, 3)``, ``yaw (N, K)`` mirror what the solver sees. Write
    them with :meth:`set_boxes`; unused boxes stay buried below the ground. Terrain heights at
    arbitrary points (height maps) come from :meth:`height_at`, analytically from these boxes.
    """

    def __init__(
        self, model: newton.Model, notify: Callable[[int], None], layout: RobotLayout, num_envs: int, device: str
    ) -> None:
        self.count = len(layout.obstacle_shape_local)
        self.num_envs = num_envs
        self._notify = notify
        dev = torch.device(device)
        worlds = torch.arange(num_envs, device=dev).unsqueeze(1) * layout.shapes_per_world
        local = torch.as_tensor(layout.obstacle_shape_local, device=dev).unsqueeze(0)
        self.shape_ids = (worlds + local).reshape(-1)  # (N*K,) global shape indices, world-major
        self._transform = wp.to_torch(model.shape_transform).view(-1, 7)
        self._scale = wp.to_torch(model.shape_scale).view(-1, 3)
        if self.count:
            world = wp.to_torch(model.shape_world)[self.shape_ids].view(num_envs, self.count)
            expected = torch.arange(num_envs, device=dev, dtype=world.dtype).unsqueeze(1).expand_as(world)
            if not torch.equal(world, expected):
                raise RuntimeError("obstacle shapes are not laid out world by world")
        self.center = self._transform[self.shape_ids, :3].reshape(num_envs, self.count, 3).clone()
        self.half_extents = self._scale[self.shape_ids].reshape(num_envs, self.count, 3).clone()
        self.yaw = torch.zeros(num_envs, self.count, device=dev)

    def set_boxes(
        self,
        env_mask: torch.Tensor,
        center: torch.Tensor,
        half_extents: torch.Tensor,
        yaw: torch.Tensor | None = None,
    ) -> None:
        """Place the boxes of the worlds in ``env_mask (N,)``: ``center``/``half_extents (N, K, 3)``, ``yaw (N, K)``.

        Rows of unmasked worlds are ignored. Unused boxes should be buried (see :meth:`buried`).
        """
        if self.count == 0:
            return
        yaw = torch.zeros(center.shape[:2], device=center.device) if yaw is None else yaw
        m3 = env_mask[:, None, None]
        self.center.copy_(torch.where(m3, center, self.center))
        self.half_extents.copy_(torch.where(m3, half_extents.clamp(min=1e-3), self.half_extents))
        self.yaw.copy_(torch.where(env_mask[:, None], yaw, self.yaw))
        zeros = torch.zeros_like(self.yaw)
        quat = quat_from_euler_xyz(zeros, zeros, self.yaw)
        self._transform[self.shape_ids] = torch.cat((self.center, quat), dim=-1).reshape(-1, 7)
        self._scale[self.shape_ids] = self.half_extents.reshape(-1, 3)
        self._notify(newton.ModelFlags.SHAPE_PROPERTIES)

    def buried(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Centres and half extents ``(N, K, 3)`` that put every box below the ground, apart."""
        center = torch.zeros(self.num_envs, self.count, 3, device=self.center.device)
        center[..., 0] = torch.arange(self.count, device=center.device) * 5.0
        center[..., 2] = BURIED_Z
        return center, torch.full_like(center, 0.5)

    def height_at(self, points_xy: torch.Tensor) -> torch.Tensor:
        """Terrain height under points ``(N, P, 2)`` (world xy of each world): max of ground and box tops."""
        if self.count == 0:
            return torch.zeros(points_xy.shape[:2], device=points_xy.device)
        d = points_xy.unsqueeze(2) - self.center[:, None, :, :2]  # (N, P, K, 2)
        c, s = torch.cos(self.yaw)[:, None], torch.sin(self.yaw)[:, None]
        local_x = c * d[..., 0] + s * d[..., 1]
        local_y = -s * d[..., 0] + c * d[..., 1]
        he = self.half_extents[:, None]
        inside = (local_x.abs() <= he[..., 0]) & (local_y.abs() <= he[..., 1])
        top = (self.center[:, None, :, 2] + he[..., 2]).expand_as(inside)
        heights = torch.where(inside, top, torch.zeros_like(top))
        return heights.amax(dim=2).clamp(min=0.0)
