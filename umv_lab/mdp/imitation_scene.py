"""Tables of the imitation tasks and of the lateral-jump pre-training (docs/imitation_tasks.md).

- ``reference_table``: the table a reference's scene names (flip on a table, lateral jump), laid out in one
  obstacle box at every reset; an evaluation changes its height and its offset per env through :class:`TableOverride`
  (``env.task_state["reference_table"]``). The offset moves the table toward the reference's start (positive: the
  robot lands farther onto it, "overshooting"; negative: short of it).
- ``reset_side_table`` + ``side_table_goal``: pi_lj0's waypoint following onto a table beside the robot (a table along
  the robot's heading, its near edge ``edge`` to the left) with the goal on its top.
"""

from __future__ import annotations

import math
from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.registry import register
from umv_lab.mdp.imitation import imitation_state
from umv_lab.mdp.indexing import cached_tensor
from umv_lab.mdp.sampling import uniform_columns
from umv_lab.mdp.terrain import table_box
from umv_lab.mdp.waypoint import WaypointGoal

REFERENCE_TABLE = "reference_table"
SIDE_TABLE = "side_table"


class TableOverride:
    """Per-env table height ``(N,)`` (NaN: the reference's) and offset ``(N,)`` [m] toward the reference's start;
    ``reference_table`` reads them at every reset. Evaluation settings: nothing for a checkpoint to keep."""

    def __init__(self, num_envs: int, device: torch.device) -> None:
        self.height = torch.full((num_envs,), math.nan, device=device)
        self.offset = torch.zeros(num_envs, device=device)

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        return None


def table_override(env: Any) -> TableOverride:
    """The env's :class:`TableOverride` (created on first use)."""
    return env.task_state.get_or_create(REFERENCE_TABLE, lambda: TableOverride(env.num_envs, env.device))


def approach_direction(table: dict[str, Any], start_xy: list[float]) -> tuple[float, float]:
    """The unit axis ``(dx, dy)`` from a table toward a start point outside it: the axis on which the point lies
    farthest outside the table's half extent."""
    (cx, cy), (hx, hy) = table["center"], table["half"]
    out_x, out_y = abs(start_xy[0] - cx) - hx, abs(start_xy[1] - cy) - hy
    if out_x >= out_y:
        return (math.copysign(1.0, start_xy[0] - cx), 0.0)
    return (0.0, math.copysign(1.0, start_xy[1] - cy))


@register("event")
def reference_table(env: Any, env_mask: torch.Tensor, box: int = 0) -> None:
    """Lay out the reference's table (``meta["scene"]["table"]``: centre, half sizes, height) in obstacle box
    ``box`` for the masked envs, with :class:`TableOverride`'s height and offset; without a table, bury the box."""
    motion = imitation_state(env).motion
    obstacles = env.sim.obstacles
    if box >= obstacles.count:
        raise ConfigError(f"reference_table: box {box} needs sim.num_obstacles >= {box + 1}, got {obstacles.count}")
    center, half = obstacles.buried()
    table = motion.scene.get("table")
    if table is not None:
        over = table_override(env)
        n = env.num_envs

        def layout() -> list[float]:
            direction = approach_direction(table, motion.base_pos[0, :2].tolist())
            return [*table["center"], *table["half"], *direction, float(table["height"])]

        const = cached_tensor(env, ("reference_table", box), layout, torch.float)  # built at the first (eager) reset
        c = const[0:2].expand(n, 2) + over.offset[:, None] * const[4:6]
        h = torch.where(over.height.isnan(), const[6].expand(n), over.height)
        cb, hb = table_box(c, const[2:4].expand(n, 2), h)
        center[:, box], half[:, box] = cb, hb
    obstacles.set_boxes(env_mask, center, half)


class SideTable:
    """The side table of each world: near edge ``edge (N,)`` [m] left of the start line, top ``height (N,)``,
    ``width (N,)`` across. Lives in ``env.task_state["side_table"]``; nothing for a checkpoint to keep."""

    def __init__(self, num_envs: int, device: torch.device) -> None:
        self.edge = torch.zeros(num_envs, device=device)
        self.height = torch.zeros(num_envs, device=device)
        self.width = torch.zeros(num_envs, device=device)

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        return None


@register("event")
def reset_side_table(
    env: Any,
    env_mask: torch.Tensor,
    edge: list | None = None,
    height: list | None = None,
    width: list | None = None,
    length: float = 4.0,
    x_start: float = -1.0,
    box: int = 0,
) -> None:
    """A table beside the robot (pi_lj0): along +x from ``x_start`` over ``length`` [m], its near edge
    ``U[edge]`` (default [0.3, 0.5]) m left of the world's x axis, top ``U[height]`` ([0, 0.4]), ``U[width]``
    ([1, 3], Table S8(E)) across. Run it before the robot placement."""
    obstacles = env.sim.obstacles
    if box >= obstacles.count:
        raise ConfigError(f"reset_side_table: box {box} needs sim.num_obstacles >= {box + 1}, got {obstacles.count}")
    state = env.task_state.get_or_create(SIDE_TABLE, lambda: SideTable(env.num_envs, env.device))
    e, h, w = uniform_columns(env, [edge or (0.3, 0.5), height or (0.0, 0.4), width or (1.0, 3.0)])
    center, half = obstacles.buried()
    cxy = torch.stack((torch.full_like(e, x_start + length / 2.0), e + w / 2.0), 1)
    hxy = torch.stack((torch.full_like(e, length / 2.0), w / 2.0), 1)
    center[:, box], half[:, box] = table_box(cxy, hxy, h)
    obstacles.set_boxes(env_mask, center, half)
    for value, new in ((state.edge, e), (state.height, h), (state.width, w)):
        value.copy_(torch.where(env_mask, new, value))


@register("command", "side_table_goal")
class TableGoal(WaypointGoal):
    """A waypoint goal on the side table (``reset_side_table``): ``U[ahead]`` m ahead of the robot along x and
    ``U[inset]`` m past the table's near edge (clipped to the table); otherwise :class:`WaypointGoal` (its rewards,
    metrics and ``set_goal``)."""

    def __init__(
        self,
        env: Any,
        ahead: list | tuple = (0.3, 1.0),
        inset: list | tuple = (0.3, 0.6),
        success_radius: float = 0.3,
    ) -> None:
        super().__init__(env, distance=(0.0, 10.0), heading=(0.0, 0.0), margin=0.0, success_radius=success_radius)
        self.ahead, self.inset = (float(ahead[0]), float(ahead[1])), (float(inset[0]), float(inset[1]))

    def resample(self, env_mask: torch.Tensor) -> None:
        table = self.env.task_state.get(SIDE_TABLE)
        if table is None:
            raise ConfigError(
                "side_table_goal needs the reset_side_table event (mode: reset) before the robot placement"
            )
        dx, di = uniform_columns(self.env, [self.ahead, self.inset])
        x = self.env.robot.root_pos[:, 0] + dx
        y = table.edge + torch.minimum(di, table.width - 0.05)
        self.set_goal(env_mask, torch.stack((x, y), 1))

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "ahead": list(self.ahead), "inset": list(self.inset)}
