"""The autonomous wheelie's table world (pi_aw): one table per world, a goal beside one of its long edges, and the
heading along that edge that the robot must reach it with (the stage before a lateral jump onto the table).

Layout of one world, drawn at every reset (``reset_table_side``), with the robot starting at the world origin
heading +x: the goal ``g`` lies ``distance`` from the origin in the direction ``bearing``; the table's long edge
runs ``offset`` beside ``g`` in the direction ``bearing + edge_angle`` (the *target heading*, roughly the way the
robot arrives), and the table lies on the far side of that edge from the start (so the straight way from the start
to the goal never crosses it), with the goal at least ``margin`` inside the edge's ends. ``side`` says where the
table must be at the goal: ``left`` of the target heading (the lateral jump's side, ``tasks/lateral_jump0.yaml``),
``right``, or ``either`` (the edge's direction then counts both ways). The box comes from ``terrain.table_box``.

``table_goal`` is the waypoint goal (``waypoint.WaypointGoal``: the 2-D goal in the heading frame, its distance and
metrics) placed on that point; its ``heading_error`` is the bike's yaw against the target heading (for ``either``
folded into ``[-pi/2, pi/2]``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.registry import register
from umv_lab.mdp import kernels
from umv_lab.mdp.sampling import uniform_columns
from umv_lab.mdp.terrain import table_box
from umv_lab.mdp.waypoint import WaypointGoal
from umv_lab.utils.math import wrap_to_pi, yaw_from_quat

TABLE_SIDE = "wheelie_table"  # the name of the table world's state in ``env.task_state``
SIDES = ("left", "right", "either")


@dataclass
class TableSide:
    """Per-world layout of the latest reset: table centre and half size (along, across the edge) ``(N, 2)``, top
    height ``(N,)``, the target heading along the edge ``edge_yaw (N,)``, the table's side of it (+1 left, -1 right)
    and the goal ``(N, 2)``; ``either``: the heading counts both ways along the edge. Lives in ``env.task_state`` as
    ``"wheelie_table"``; a layout is drawn again at every reset, so a resumed run needs none of it (``state_dict``
    is empty)."""

    center: torch.Tensor
    half: torch.Tensor
    height: torch.Tensor
    edge_yaw: torch.Tensor
    side: torch.Tensor
    goal: torch.Tensor
    either: bool = False

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        return None


def _new_state(env: Any) -> TableSide:
    if env.sim.obstacles.count < 1:
        raise ConfigError("reset_table_side: the table needs sim.num_obstacles >= 1, got 0")
    n, dev = env.num_envs, env.device
    z = torch.zeros(n, device=dev)
    return TableSide(
        torch.zeros(n, 2, device=dev),
        torch.ones(n, 2, device=dev),
        z.clone(),
        z.clone(),
        z + 1,
        z[:, None].repeat(1, 2),
    )


def table_side(env: Any) -> TableSide:
    """The env's table world; a ConfigError if the task has no ``reset_table_side`` event."""
    state = env.task_state.get(TABLE_SIDE)
    if state is None:
        raise ConfigError("this term needs the table world: add the reset_table_side event (mode: reset)")
    return state


@register("event")
def reset_table_side(
    env: Any,
    env_mask: torch.Tensor,
    distance: list | tuple = (2.0, 5.0),
    bearing: list | tuple = (-math.pi / 2, math.pi / 2),
    edge_angle: list | tuple = (-math.pi / 3, math.pi / 3),
    offset: list | tuple = (0.3, 0.5),
    length: list | tuple = (1.5, 3.0),
    width: list | tuple = (0.8, 1.5),
    height: list | tuple = (0.3, 0.8),
    margin: float = 0.3,
    side: str = "left",
) -> None:
    """Draw and lay out the masked worlds' table and goal (module doc); ranges ``[lo, hi]`` in m and rad (for
    ``left``/``right`` the edge angle's magnitude, its sign then set by the side). Run it before the robot's
    placement (the start stays clear of the table by construction)."""
    if side not in SIDES:
        raise ConfigError(f"reset_table_side: side must be one of {', '.join(SIDES)}, got '{side}'")
    state = env.task_state.get_or_create(TABLE_SIDE, lambda: _new_state(env))
    state.either = side == "either"
    d, b, a, off, ln, w, h, u = uniform_columns(
        env, [distance, bearing, edge_angle, offset, length, width, height, (-1.0, 1.0)]
    )
    if side != "either":  # the start on the far side: right of the target heading for a table on its left
        a = a.abs() * (-1.0 if side == "left" else 1.0)
    goal = torch.stack((d * torch.cos(b), d * torch.sin(b)), 1)
    yaw = b + a
    along = torch.stack((torch.cos(yaw), torch.sin(yaw)), 1)
    left = torch.stack((-torch.sin(yaw), torch.cos(yaw)), 1)
    start_side = torch.sin(a)  # the start's side of the edge line through the goal (+ left of the edge's direction)
    table = torch.where(start_side > 0, -torch.ones_like(a), torch.ones_like(a))
    slide = u * (ln / 2 - margin).clamp(min=0.0)  # the goal's place along the table
    center = goal + left * (table * (off + w / 2))[:, None] - along * slide[:, None]
    half = torch.stack((ln / 2, w / 2), 1)
    obstacles = env.sim.obstacles
    box_center, box_half = obstacles.buried()
    c, hx = table_box(center, half, h)
    box_center[:, 0], box_half[:, 0] = c, hx
    box_yaw = torch.zeros(env.num_envs, obstacles.count, device=env.device)
    box_yaw[:, 0] = yaw
    obstacles.set_boxes(env_mask, box_center, box_half, box_yaw)
    m1, m2 = env_mask, env_mask[:, None]
    for field, value in (("center", center), ("half", half), ("goal", goal)):
        getattr(state, field).copy_(torch.where(m2, value, getattr(state, field)))
    for field, value in (("height", h), ("edge_yaw", yaw), ("side", table)):
        getattr(state, field).copy_(torch.where(m1, value, getattr(state, field)))


def edge_heading_error(yaw: torch.Tensor, edge_yaw: torch.Tensor, either: bool = True) -> torch.Tensor:
    """``yaw - edge_yaw`` wrapped to ``[-pi, pi]``, with ``either`` folded into ``[-pi/2, pi/2]`` (0 heading either
    way along the edge) ``(N,)``."""
    e = wrap_to_pi(yaw - edge_yaw)
    if not either:
        return e
    return torch.where(e > math.pi / 2, e - math.pi, torch.where(e < -math.pi / 2, e + math.pi, e))


@register("command", "table_goal")
class TableGoal(WaypointGoal):
    """The waypoint goal placed beside the table of ``reset_table_side`` (module doc), fixed for the episode.

    The command is the 2-D goal in the heading frame, as every waypoint policy's; ``heading_error()`` the yaw
    against the target heading along the table's edge. Metrics as ``WaypointGoal``'s, with ``success_radius`` [m]."""

    def __init__(self, env: Any, success_radius: float = 0.3) -> None:
        super().__init__(env, distance=(0.0, 0.0), success_radius=success_radius)

    def resample(self, env_mask: torch.Tensor) -> None:
        """The goal of the masked worlds' latest table layout."""
        self.set_goal(env_mask, table_side(self.env).goal)

    def heading_error(self) -> torch.Tensor:
        """The bike's yaw against the target heading along the table edge ``(N,)`` [rad]."""
        state = table_side(self.env)
        return edge_heading_error(yaw_from_quat(self.env.robot.root_quat), state.edge_yaw, state.either)

    def describe(self) -> dict[str, Any]:
        out = super().describe()
        out["heading"] = "along the table edge, the table on the side of reset_table_side, read from the height map"
        return out


@register("reward")
def table_alignment_exp(env: Any, command: str = "goal", sigma: float = 0.5, radius: float = 1.0) -> torch.Tensor:
    """``exp(-|e_yaw| / sigma^2) exp(-(d / radius)^2)``: heading along the table edge, counted near the goal
    (``d`` the distance to it [m])."""
    goal = env.command_manager.term(command)
    near = torch.exp(-(goal.distance() / radius).square())
    return kernels.exp_kernel(goal.heading_error(), sigma) * near


@register("observation")
def table_heading_error(env: Any, command: str = "goal") -> torch.Tensor:
    """The bike's yaw against the target heading along the table edge ``(N, 1)`` [rad] (critic: privileged)."""
    return env.command_manager.term(command).heading_error().unsqueeze(1)
