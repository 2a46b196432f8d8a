"""Where a node's policy gets its commands: the sources a repertoire file names, each vectorised over the robots.

```yaml
commands:
  twist: {joystick: [[0.0, 1.0, 0.0], [4.0, 2.0, 0.3]]}    # piecewise constant [t, values...] (clock: node | run)
  twist: {value: [0.0, 0.0]}                               # held: with pi_d this is a track stand
  twist: {pursuit: {path: true, speed: 1.0}}               # pure pursuit along the planned path (park)
  twist: {pursuit: {list: loop}}                           # ... or along a waypoint list
  goal:  {waypoints: {list: loop}}                         # the active waypoint, in the heading frame (pi_j)
  goal:  {path_waypoints: {spacing: 1.5}}                  # the planned path as waypoints 1.5 m apart (pi_j)
  stunt: {trigger: {after: 0.0}}                           # c_stunt 0 -> 1 at `after` s in the node (kips, hop)
  guide: {trigger: {after: 0.0, distance: 3.5}}            # ... back to 0 after 3.5 m driven (a guideline's length)
  phase: {phase: {after: 0.0}}                             # phi 0 -> 1 over the reference's duration (flip, ...)
```

``waypoints`` sources share their list's active waypoint (an index per robot, kept by the FSM, which moves it
on within ``tolerance``): the orchestrator "only selects which waypoint is active" (paper, Orchestrator).
A ``trigger`` source also anchors the guideline of a guided-tracking policy at the robot's pose when it fires.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from umv_lab.errors import ConfigError, did_you_mean
from umv_lab.orchestrator import schema
from umv_lab.orchestrator.predicates import WAYPOINT_TOLERANCE, Context, active_waypoint
from umv_lab.orchestrator.pursuit import Pursuit, PursuitParams

KINDS = ("value", "joystick", "pursuit", "waypoints", "path_waypoints", "trigger", "phase")
GOALS = ("waypoint_goal", "table_goal", "side_table_goal")  # 2-D goals in the bike's heading frame
FUNCS = {  # command funcs (metadata "commands") each source kind may feed
    "pursuit": ("twist",),
    "waypoints": GOALS,
    "path_waypoints": GOALS,
    "trigger": ("stunt_trigger", "hop_guideline", "three_point_turn_guideline"),
    "phase": ("reference_phase",),
}


class Source:
    """One command's values ``(N, dim)`` for every robot (meaningful for the robots in the source's node)."""

    dim: int
    waypoint_list: tuple[str, float, bool] | None = None  # (list, tolerance, loop) this source advances
    needs_plan: bool = False

    def on_entry(self, mask: np.ndarray, ctx: Context, plan: Any = None) -> None:
        """The masked robots enter the node."""

    def value(self, ctx: Context) -> np.ndarray:
        raise NotImplementedError


@dataclass
class Constant(Source):
    values: np.ndarray

    def __post_init__(self) -> None:
        self.dim = len(self.values)

    def value(self, ctx: Context) -> np.ndarray:
        return np.broadcast_to(self.values, (ctx.frame.num_envs, self.dim)).copy()


@dataclass
class Joystick(Source):
    """Piecewise-constant script: rows ``[t, values...]`` sorted by t, read at the node's or the run's clock."""

    times: np.ndarray
    values: np.ndarray
    clock: str = "node"

    def __post_init__(self) -> None:
        self.dim = self.values.shape[1]

    def value(self, ctx: Context) -> np.ndarray:
        t = ctx.time_in_node if self.clock == "node" else ctx.elapsed
        row = np.clip(np.searchsorted(self.times, t + 1e-9, side="right") - 1, 0, len(self.times) - 1)
        return self.values[row]


class Waypoints(Source):
    """The list's active waypoint in the bike's heading frame ``(N, 2)`` (``umv_lab.mdp.waypoint.WaypointGoal``)."""

    def __init__(self, name: str, tolerance: float, loop: bool) -> None:
        self.dim, self.name = 2, name
        self.waypoint_list = (name, tolerance, loop)

    def value(self, ctx: Context) -> np.ndarray:
        return heading_frame(active_waypoint(ctx, self.name) - ctx.frame.state.root_pos[:, :2], ctx.frame.yaw)


def heading_frame(vec_w: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """World vectors ``(N, 2)`` in the heading frame of yaw ``(N,)``."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack((c * vec_w[:, 0] + s * vec_w[:, 1], -s * vec_w[:, 0] + c * vec_w[:, 1]), 1)


class PursuitSource(Source):
    """Twist ``(N, 2)`` by pure pursuit along the planned path (``path: true``) or towards a list's active waypoint."""

    def __init__(self, num_envs: int, params: PursuitParams, path: bool, name: str | None, tolerance: float) -> None:
        self.dim, self.path, self.name = 2, path, name
        self.pursuit = Pursuit(num_envs, params)
        self.needs_plan = path
        if name is not None:
            self.waypoint_list = (name, tolerance, False)

    def on_entry(self, mask: np.ndarray, ctx: Context, plan: Any = None) -> None:
        if self.path:
            paths, _ = plan.paths(self.pursuit.reference(ctx.frame.state.root_pos[:, :2], ctx.frame.yaw))
            self.pursuit.set_paths(mask, paths)

    def value(self, ctx: Context) -> np.ndarray:
        xy, yaw = ctx.frame.state.root_pos[:, :2], ctx.frame.yaw
        if not self.path:  # a two-point path from the robot to the active waypoint, every step
            target = active_waypoint(ctx, self.name)
            everyone = np.ones(len(xy), dtype=bool)
            self.pursuit.set_paths(
                everyone, np.linspace(0.0, 1.0, 8)[None, :, None] * (target - xy)[:, None] + xy[:, None]
            )
        return self.pursuit.twist(xy, yaw)


class PathWaypoints(Source):
    """The planned path as waypoints ``spacing`` [m] apart, each taken over within ``tolerance``, for pi_j."""

    def __init__(self, num_envs: int, spacing: float, tolerance: float) -> None:
        self.dim, self.spacing, self.tolerance = 2, spacing, tolerance
        self.needs_plan = True
        self.points = np.zeros((num_envs, 1, 2))
        self.count = np.ones(num_envs, dtype=int)
        self.index = np.zeros(num_envs, dtype=int)

    def on_entry(self, mask: np.ndarray, ctx: Context, plan: Any = None) -> None:
        paths, _ = plan.paths(ctx.frame.state.root_pos[:, :2])
        from umv_lab.orchestrator.pursuit import arc_lengths

        s = arc_lengths(paths)
        marks = np.arange(self.spacing, s[:, -1].max() + self.spacing, self.spacing)
        idx = np.minimum(np.argmax(s[:, :, None] >= marks[None, None], axis=1), paths.shape[1] - 1)  # (N, M)
        idx = np.where(marks[None] <= s[:, -1:], idx, paths.shape[1] - 1)
        pts = np.concatenate((paths[np.arange(len(paths))[:, None], idx], paths[:, -1:]), 1)
        p = max(pts.shape[1], self.points.shape[1])
        pad = lambda a: np.concatenate((a, np.repeat(a[:, -1:], p - a.shape[1], 1)), 1)  # noqa: E731
        self.points = np.where(mask[:, None, None], pad(pts), pad(self.points))
        count = 1 + np.sum(marks[None] < s[:, -1:], axis=1)
        self.count = np.where(mask, count, self.count)
        self.index = np.where(mask, 0, self.index)

    def value(self, ctx: Context) -> np.ndarray:
        rows, xy = np.arange(ctx.frame.num_envs), ctx.frame.state.root_pos[:, :2]
        reached = np.linalg.norm(self.points[rows, self.index] - xy, axis=1) < self.tolerance
        self.index = np.where(reached, np.minimum(self.index + 1, self.count - 1), self.index)
        return heading_frame(self.points[rows, self.index] - xy, ctx.frame.yaw)


class Trigger(Source):
    """``c_stunt (N, 1)``: 1 from ``after`` s in the node, for ``for`` s or until ``distance`` m are driven from the
    firing (a guideline's length: training's command drops to 0 when the guideline is complete); the guideline
    anchor is the robot's pose when it fires (before that it follows the robot, as ``GuidelineCommand`` does)."""

    def __init__(self, num_envs: int, after: float, duration: float, distance: float = math.inf) -> None:
        self.dim, self.after, self.duration, self.distance = 1, after, duration, distance
        self.anchor_pos = np.zeros((num_envs, 3))
        self.anchor_yaw = np.zeros(num_envs)
        self.driven = np.zeros(num_envs)  # m since the trigger fired

    def value(self, ctx: Context) -> np.ndarray:
        t = ctx.time_in_node
        waiting = t < self.after - 1e-9
        f = ctx.frame
        self.anchor_pos = np.where(waiting[:, None], f.state.root_pos, self.anchor_pos)
        self.anchor_yaw = np.where(waiting, f.yaw, self.anchor_yaw)
        travelled = np.zeros(f.num_envs) if ctx.travelled is None else ctx.travelled
        self.driven = np.where(waiting, travelled, self.driven)  # the odometer at the firing, until it fires
        on = (~waiting) & (t < self.after + self.duration) & (travelled - self.driven < self.distance)
        return on.astype(np.float64)[:, None]

    def on_entry(self, mask: np.ndarray, ctx: Context, plan: Any = None) -> None:
        f = ctx.frame
        self.anchor_pos = np.where(mask[:, None], f.state.root_pos, self.anchor_pos)
        self.anchor_yaw = np.where(mask, f.yaw, self.anchor_yaw)


class Phase(Source):
    """``phi (N, 1)``: 0 until ``after`` s in the node, then rising to 1 over ``duration`` s (the reference's
    ``duration_s`` of the metadata by default), held at 1 after (``umv_lab.mdp.imitation.ReferencePhase``)."""

    def __init__(self, after: float, duration: float) -> None:
        self.dim, self.after, self.duration = 1, after, duration

    def value(self, ctx: Context) -> np.ndarray:
        return np.clip((ctx.time_in_node - self.after) / self.duration, 0.0, 1.0)[:, None]


def parse_source(where: str, spec: Any, command: dict[str, Any], num_envs: int, world: Any) -> Source:
    """The source of one command (``command``: its metadata entry: name, func, dim) from its ``spec``."""
    m = schema.mapping(where, spec)
    if len(m) != 1:
        raise ConfigError(f"{where}: give exactly one source, one of {', '.join(KINDS)}; got {list(m) or 'none'}")
    (kind, arg), dim, func = next(iter(m.items())), int(command["dim"]), command["func"]
    if kind not in KINDS:
        raise ConfigError(
            f"{where}: unknown command source '{kind}'{did_you_mean(kind, KINDS)}; valid: {', '.join(KINDS)}"
        )
    if kind in FUNCS and func not in FUNCS[kind]:
        raise ConfigError(f"{where}: a {kind} source feeds {', '.join(FUNCS[kind])} commands, not '{func}'")
    if kind == "value":
        return Constant(np.asarray(schema.floats(f"{where}.value", arg, dim)))
    if kind == "joystick":
        j = {"script": arg} if isinstance(arg, list) else schema.keys(f"{where}.joystick", arg, ("script",), ("clock",))
        rows = [schema.floats(f"{where}.joystick[{i}]", r, dim + 1) for i, r in enumerate(j["script"] or [])]
        if not rows or any(b[0] < a[0] for a, b in itertools.pairwise(rows)):
            raise ConfigError(f"{where}.joystick: rows [t, {dim} values] with t rising, got {j['script']!r}")
        clock = schema.name_in(f"{where}.joystick.clock", "clock", j.get("clock", "node"), ["node", "run"])
        table = np.asarray(rows)
        return Joystick(table[:, 0], table[:, 1:], clock)
    if kind == "waypoints":
        w = schema.keys(f"{where}.waypoints", arg, ("list",), ("tolerance", "loop"))
        schema.name_in(f"{where}.waypoints.list", "waypoint list", w["list"], list(world.waypoints))
        return Waypoints(w["list"], float(w.get("tolerance", WAYPOINT_TOLERANCE)), bool(w.get("loop", False)))
    if kind == "pursuit":
        fields = ("speed", "min_speed", "max_yaw_rate", "turn_yaw_rate", "lookahead", "slow_radius")
        p = schema.keys(f"{where}.pursuit", arg, (), ("path", "list", "tolerance", *fields))
        if bool(p.get("path")) == ("list" in p):
            raise ConfigError(f"{where}.pursuit: give path: true (the planned path) or list: <waypoint list>")
        if "list" in p:
            schema.name_in(f"{where}.pursuit.list", "waypoint list", p["list"], list(world.waypoints))
        params = PursuitParams(**{k: schema.number(f"{where}.pursuit.{k}", p[k]) for k in fields if k in p})
        tol = float(p.get("tolerance", WAYPOINT_TOLERANCE))
        return PursuitSource(num_envs, params, bool(p.get("path")), p.get("list"), tol)
    if kind == "path_waypoints":
        p = schema.keys(f"{where}.path_waypoints", arg, (), ("spacing", "tolerance"))
        spacing = schema.number(f"{where}.path_waypoints.spacing", p.get("spacing", WAYPOINT_TOLERANCE), positive=True)
        return PathWaypoints(num_envs, spacing, float(p.get("tolerance", WAYPOINT_TOLERANCE)))
    if kind == "phase":
        p = schema.keys(f"{where}.phase", arg, (), ("after", "duration"))
        duration = p.get("duration", command.get("duration_s"))
        if duration is None:
            raise ConfigError(f"{where}.phase: give duration [s] (the metadata's command has no duration_s)")
        return Phase(
            schema.number(f"{where}.phase.after", p.get("after", 0.0)),
            schema.number(f"{where}.phase.duration", duration, positive=True),
        )
    t = schema.keys(f"{where}.trigger", arg, (), ("after", "for", "distance"))
    after = schema.number(f"{where}.trigger.after", t.get("after", 0.0))
    duration = math.inf if t.get("for") is None else schema.number(f"{where}.trigger.for", t["for"], positive=True)
    distance = (
        math.inf
        if t.get("distance") is None
        else schema.number(f"{where}.trigger.distance", t["distance"], positive=True)
    )
    return Trigger(num_envs, after, duration, distance)
