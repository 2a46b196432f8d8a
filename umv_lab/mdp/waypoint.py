"""Waypoint following (paper S5, Tables S1 and S3): the goal command, its task rewards and the height maps.

Frames: the "bike frame" of the goal observation is the heading frame (world frame rotated by the bike's
yaw; x forward, y left). Distances are horizontal (xy).
"""

from __future__ import annotations

import math
from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.managers.term import LastEpisodeStat
from umv_lab.mdp.terrain import find_ring_world
from umv_lab.robot import params as robot_params
from umv_lab.utils.math import yaw_from_quat


def _rotate(v: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """Rotate 2-D vectors ``(N, ..., 2)`` by ``yaw (N,)``."""
    shape = (-1,) + (1,) * (v.dim() - 2)
    c, s = torch.cos(yaw).view(shape), torch.sin(yaw).view(shape)
    return torch.stack((c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]), -1)


def _exit_distance(start: torch.Tensor, direction: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    """Distance from ``start (N, 2)`` along unit ``direction (N, 2)`` to the edge of the square ``|x|, |y| <= half``."""
    d = torch.where(direction.abs() < 1e-6, torch.full_like(direction, 1e-6), direction)
    t = (half[:, None] * torch.sign(d) - start) / d  # per axis, >= 0 from inside
    return t.amin(1).clamp(min=0.0)


@register("command", "waypoint_goal")
class WaypointGoal:
    """One 2-D goal per episode, fixed during the episode (S5): drawn outside the central platform, at most
    ``distance[1]`` m from the robot, within ``heading`` [rad] of its heading at reset.

    ``command (N, 2)`` is the goal in the bike's heading frame. The platform half size comes from the ring
    world (``find_ring_world``; none: only ``distance[0]`` applies); ``margin`` keeps goals that far outside it.
    Metrics of each finished episode: final distance and ``success`` (final distance below ``success_radius``),
    read at the last command update, one policy step before the end (as Isaac Lab's command metrics).
    """

    def __init__(
        self,
        env: Any,
        distance: list | tuple = (0.5, 8.0),
        heading: list | tuple = (-math.pi / 2, math.pi / 2),
        margin: float = 0.3,
        success_radius: float = 0.5,
    ) -> None:
        self.env = env
        n, dev = env.num_envs, env.device
        self.distance_range = (float(distance[0]), float(distance[1]))
        self.heading_range = (float(heading[0]), float(heading[1]))
        self.margin = margin
        self.success_radius = success_radius
        self.goal_w = torch.zeros(n, 2, device=dev)
        self.command = torch.zeros(n, 2, device=dev)
        self._last_distance = torch.zeros(n, device=dev)
        self.start_distance = torch.zeros(n, device=dev)  # distance to the goal when it was set
        self._steps = torch.zeros(n, dtype=torch.long, device=dev)
        self._stats = LastEpisodeStat(["final_distance", "success"], n, dev)

    def _robot_xy_yaw(self) -> tuple[torch.Tensor, torch.Tensor]:
        robot = self.env.robot
        return robot.root_pos[:, :2], yaw_from_quat(robot.root_quat)

    def resample(self, env_mask: torch.Tensor) -> None:
        """Draw new goals for the masked envs from the robot's current pose."""
        n, dev = self.env.num_envs, self.env.device
        xy, yaw = self._robot_xy_yaw()
        angle = yaw + torch.empty(n, device=dev).uniform_(*self.heading_range)
        direction = torch.stack((torch.cos(angle), torch.sin(angle)), 1)
        state = find_ring_world(self.env)
        lo, hi = self.distance_range
        r_min = torch.full((n,), lo, device=dev)
        if state is not None:
            r_min = torch.maximum(r_min, _exit_distance(xy, direction, state.platform_half) + self.margin)
        r_min = r_min.clamp(max=hi)
        r = r_min + (hi - r_min) * torch.rand(n, device=dev)
        self.set_goal(env_mask, xy + r[:, None] * direction)

    def set_goal(self, env_mask: torch.Tensor, goal_xy: torch.Tensor) -> None:
        """Set world-frame goals ``(N, 2)`` of the masked envs (deployment: the current waypoint)."""
        self.goal_w.copy_(torch.where(env_mask[:, None], goal_xy, self.goal_w))
        self.start_distance.copy_(torch.where(env_mask, self.distance(), self.start_distance))
        self._refresh()

    def to_goal(self) -> torch.Tensor:
        """World-frame vector from the rear axle to the goal ``(N, 2)``."""
        return self.goal_w - self.env.robot.root_pos[:, :2]

    def distance(self) -> torch.Tensor:
        """Horizontal distance to the goal now ``(N,)``."""
        return torch.linalg.vector_norm(self.to_goal(), dim=1)

    def _refresh(self) -> None:
        _, yaw = self._robot_xy_yaw()
        self.command.copy_(_rotate(self.to_goal(), -yaw))

    def update(self, dt: float) -> None:
        self._refresh()
        self._last_distance.copy_(torch.linalg.vector_norm(self.command, dim=1))
        self._steps += 1

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        d = self._last_distance
        finished = env_mask & (self._steps > 0)
        self._stats.record(finished, {"final_distance": d, "success": (d < self.success_radius).float()})
        self._steps.masked_fill_(env_mask, 0)
        self.resample(env_mask)
        self._last_distance.copy_(torch.where(env_mask, self.distance(), self._last_distance))
        return self._stats.means()

    def metric(self, name: str) -> torch.Tensor:
        """Per-env value ``(N,)`` of ``name`` (final_distance, success) for each env's latest finished episode."""
        return self._stats.values[name]

    def describe(self) -> dict[str, Any]:
        return {
            "layout": ["goal_x (heading frame) [m]", "goal_y (heading frame) [m]"],
            "distance": list(self.distance_range),
            "heading": list(self.heading_range),
            "success_radius": self.success_radius,
        }


# --------------------------------------------------------------------------------------------- rewards
@register("reward")
def goal_distance_exp(env: Any, command: str = "goal", sigma: float = 1.0) -> torch.Tensor:
    """``exp(-||x_goal^bike|| / sigma^2)``: distance-to-goal tracking (Table S3(A))."""
    return torch.exp(-env.command_manager.term(command).distance() / sigma**2)


@register("reward")
def goal_velocity_cos(
    env: Any, command: str = "goal", min_speed: float = 0.1, min_distance: float = 0.01
) -> torch.Tensor:
    """``cos`` of the angle between the bike's horizontal velocity and the direction to the goal (Table S3(A)
    footnote 1: ``v . x_goal / (|v| |x_goal|)``). The norms are clamped at ``min_speed`` [m/s] and
    ``min_distance`` [m], so the reward fades to 0 for a robot at rest instead of dividing by zero."""
    to_goal = env.command_manager.term(command).to_goal()
    v = env.robot.root_lin_vel_w[:, :2]
    speed = torch.linalg.vector_norm(v, dim=1).clamp(min=min_speed)
    dist = torch.linalg.vector_norm(to_goal, dim=1).clamp(min=min_distance)
    return (v * to_goal).sum(1) / (speed * dist)


# ---------------------------------------------------------------------------------------- observations
def grid_points(size: list | tuple, resolution: float, offset: list | tuple) -> torch.Tensor:
    """Heading-frame sample points ``(P, 2)`` of a ``size = [length_x, width_y]`` grid including both edges,
    centred at ``offset`` from the rear axle; x-major order (x from rear to front, then y from right to left)."""
    nx = round(size[0] / resolution) + 1
    ny = round(size[1] / resolution) + 1
    xs = torch.linspace(-size[0] / 2, size[0] / 2, nx) + offset[0]
    ys = torch.linspace(-size[1] / 2, size[1] / 2, ny) + offset[1]
    gx, gy = torch.meshgrid(xs, ys, indexing="ij")
    return torch.stack((gx.reshape(-1), gy.reshape(-1)), 1)


@register("observation", "height_map")
class HeightMap:
    """Robot-centric height map (Table S1: H1 1.5 m x 0.6 m at 0.1 m for the actor, H2 3.0 m x 1.2 m at 0.2 m for
    the critic; 16 x 7 = 112 cells each) from the analytic terrain of ``sim.obstacles``.

    Grid: yaw-aligned with the bike (gravity-aligned, pitch and roll ignored), centred ``offset`` [m] ahead of the
    rear axle. Cell value: terrain height minus the bike's wheel-contact height ``z_bike - spawn_height`` (0 on
    flat ground under a standing bike, ``+h`` for a table of height ``h``, negative while airborne). Per-episode
    noise of Table S8(E), drawn again at each reset: ``bias`` [m] added to every cell, and ``drift`` [m], a
    horizontal (world xy) offset of the whole grid (a misregistered map); ``null`` for none (critic).
    """

    def __init__(
        self,
        env: Any,
        size: list | tuple = (1.5, 0.6),
        resolution: float = 0.1,
        offset: list | tuple = (0.5, 0.0),
        bias: list | None = None,
        drift: list | None = None,
    ) -> None:
        self.env = env
        n, dev = env.num_envs, env.device
        self.points = grid_points(size, resolution, offset).to(dev)
        self.bias_range, self.drift_range = bias, drift
        self.bias = torch.zeros(n, 1, device=dev)
        self.drift = torch.zeros(n, 1, 2, device=dev)
        self.reset(torch.ones(n, dtype=torch.bool, device=dev))

    def reset(self, env_mask: torch.Tensor) -> None:
        """Draw the masked envs' bias and drift for their new episode."""
        if self.bias_range is not None:
            new = torch.empty_like(self.bias).uniform_(*self.bias_range)
            self.bias.copy_(torch.where(env_mask[:, None], new, self.bias))
        if self.drift_range is not None:
            new = torch.empty_like(self.drift).uniform_(*self.drift_range)
            self.drift.copy_(torch.where(env_mask[:, None, None], new, self.drift))

    def __call__(self, env: Any) -> torch.Tensor:
        robot = env.robot
        yaw = yaw_from_quat(robot.root_quat)
        n = yaw.shape[0]
        pts = _rotate(self.points.expand(n, -1, -1), yaw) + robot.root_pos[:, None, :2] + self.drift
        terrain = env.sim.obstacles.height_at(pts)
        z_ref = robot.root_pos[:, 2:3] - robot_params.UMV.spawn_height
        return terrain - z_ref + self.bias
