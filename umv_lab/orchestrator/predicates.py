"""The named predicates that edge guards are built from, each vectorised over the robots: ``(ctx, params) -> (N,)``.

Defaults are the paper's values where it states one (Orchestrator section, Fig. 8(B), Section S9): waypoint
tolerance 1.5 m; the flip fired within 0.2 rad of table alignment; 0.8 s after a kip up or a flip. The paper
gives no numbers for its "safe state" (both wheels down, upright, small angular velocity): ours are marked
``[E]`` (an estimate) in :data:`PREDICATES` and in ``docs/orchestrator.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from umv_lab.orchestrator.state import WHEELS, Frame, wrap_angle
from umv_lab.orchestrator.world import World
from umv_lab.robot import params as robot_params

REQUIRED = object()  # a parameter without a default
WAYPOINT_TOLERANCE = 1.5  # m: the active waypoint advances within this radius (paper, Orchestrator)
YAW_TOLERANCE = 0.2  # rad: the flip fires only this close to table alignment (paper, Orchestrator)
DWELL_S = 0.8  # s: after a kip up, a flip, a kip down (paper, Orchestrator)
SURFACE_TOL = (-0.05, 0.08)  # m: a wheel bottom this close to a box top stands on it (as umv_lab/eval/waypoints.py)


@dataclass
class Context:
    """What guards read at one step, all ``(N, ...)``: the frame, the FSM's clocks, pending triggers, the active
    waypoint of every list, and the measured domains (``in_domain``)."""

    frame: Frame
    world: World
    time_in_node: np.ndarray
    elapsed: np.ndarray
    pending: dict[str, np.ndarray]
    waypoint_index: dict[str, np.ndarray]
    domains: dict[str, Any] = field(default_factory=dict)
    travelled: np.ndarray | None = None  # m driven since entering the node
    commands: dict[str, np.ndarray] = field(default_factory=dict)  # each robot's latest command values, by name


@dataclass(frozen=True)
class Predicate:
    """A named predicate: its parameters with defaults, the one a scalar sets (``timer: 0.8``), its function."""

    name: str
    params: dict[str, Any]
    shorthand: str | None
    doc: str
    fn: Callable[[Context, dict[str, Any]], np.ndarray]


def _timer(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return (ctx.time_in_node >= p["min"] - 1e-9) & (ctx.time_in_node <= p["max"])


def _travelled(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    d = np.zeros(ctx.frame.num_envs) if ctx.travelled is None else ctx.travelled
    return d >= p["min"] - 1e-9


def _phase_done(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    value = ctx.commands.get(p["command"])
    if value is None:  # no node has fed that command yet
        return np.zeros(ctx.frame.num_envs, dtype=bool)
    return value[:, 0] >= p["at"] - 1e-9


def _elapsed(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return (ctx.elapsed >= p["min"] - 1e-9) & (ctx.elapsed <= p["max"])


def _trigger(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return ctx.pending[p["name"]].copy()


def active_waypoint(ctx: Context, name: str) -> np.ndarray:
    """World xy ``(N, 2)`` of the active waypoint of list ``name``."""
    points = ctx.world.waypoints[name]
    return points[np.clip(ctx.waypoint_index[name], 0, len(points) - 1)]


def _waypoint_reached(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    name, index = p["list"], p["index"]
    last = len(ctx.world.waypoints[name]) - 1
    d = np.linalg.norm(ctx.frame.state.root_pos[:, :2] - active_waypoint(ctx, name), axis=1)
    close = d < p["tolerance"]
    if index == "any":
        return close
    want = last if index == "last" else int(index) % (last + 1)
    return close & (ctx.waypoint_index[name] == want)


def _point(ctx: Context, place: Any) -> np.ndarray:
    if isinstance(place, list | tuple):
        return np.broadcast_to(np.asarray(place, dtype=np.float64), (ctx.frame.num_envs, 2))
    if place in ctx.world.waypoints:
        return active_waypoint(ctx, place)
    return np.broadcast_to(np.asarray(ctx.world.rect(place).center), (ctx.frame.num_envs, 2))


def _near(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return np.linalg.norm(ctx.frame.state.root_pos[:, :2] - _point(ctx, p["place"]), axis=1) < p["tolerance"]


def _in_region(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return ctx.world.rect(p["place"]).contains(ctx.frame.state.root_pos[:, :2], p["margin"])


def _on_box(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    f, rect = ctx.frame, ctx.world.rect(p["box"])
    ok = f.wheels_down(p["threshold"])
    for wheel in WHEELS:
        centre = f.state.body_pos[:, f.body_names.index(wheel)]
        dz = centre[:, 2] - robot_params.UMV.wheel_radius - rect.height
        ok &= rect.contains(centre[:, :2]) & (dz >= SURFACE_TOL[0]) & (dz <= SURFACE_TOL[1])
    return ok


def _yaw_target(ctx: Context, target: Any) -> np.ndarray | float:
    if isinstance(target, int | float):
        return float(target)
    if target in ctx.world.waypoints:  # the direction to the active waypoint
        d = active_waypoint(ctx, target) - ctx.frame.state.root_pos[:, :2]
        return np.arctan2(d[:, 1], d[:, 0])
    return ctx.world.rect(target).yaw


def yaw_error(ctx: Context, target: Any, symmetric: bool) -> np.ndarray:
    """``|yaw - target|`` ``(N,)`` [rad], wrapped; ``symmetric``: either direction along the target axis."""
    err = np.abs(wrap_angle(ctx.frame.yaw - _yaw_target(ctx, target)))
    return np.minimum(err, np.pi - err) if symmetric else err


def _yaw_aligned(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return yaw_error(ctx, p["target"], p["symmetric"]) < p["tolerance"]


def _wheels_down(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return ctx.frame.wheels_down(p["threshold"])


def _upright(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return ctx.frame.tilt < p["max_tilt"]


def _inverted(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return ctx.frame.tilt > p["min_tilt"]


def _ang_vel_below(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return np.linalg.norm(ctx.frame.state.ang_vel_w, axis=1) < p["limit"]


def _safe(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return _wheels_down(ctx, p) & _upright(ctx, p) & _ang_vel_below(ctx, p)


def _body_contact(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    return np.any([ctx.frame.contact[b] > p["threshold"] for b in p["bodies"]], axis=0)


def _on_side(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    roll = np.abs(ctx.frame.roll)
    return (roll > p["min_roll"]) & (roll < p["max_roll"])


def _speed(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    v = ctx.frame.lin_vel_b[:, 0]
    return (v >= p["min"]) & (v <= p["max"])


def _stopped(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    f = ctx.frame
    return (np.linalg.norm(f.state.lin_vel_w[:, :2], axis=1) < p["max_speed"]) & (
        np.abs(f.state.ang_vel_w[:, 2]) < p["max_yaw_rate"]
    )


def _about_to_fall(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    f = ctx.frame
    return (np.abs(f.roll) > p["max_roll"]) | (np.abs(f.ang_vel_b[:, 0]) > p["max_roll_rate"])


def _in_domain(ctx: Context, p: dict[str, Any]) -> np.ndarray:
    domain = ctx.domains.get(p["node"])
    if domain is None:  # no measured domain loaded for this node: never refuse
        return np.ones(ctx.frame.num_envs, dtype=bool)
    return domain.score(ctx.frame) >= p["min_score"]


INF = math.inf
PREDICATES: dict[str, Predicate] = {
    p.name: p
    for p in (
        Predicate("timer", {"min": DWELL_S, "max": INF}, "min", "time in the node [s] (paper: 0.8 s)", _timer),
        Predicate(
            "phase_done",
            {"command": "phase", "at": 1.0},
            "command",
            "the node's phase command (a reference's clock: flip, lateral jump) reached `at`",
            _phase_done,
        ),
        Predicate("travelled", {"min": REQUIRED}, "min", "distance driven since entering the node [m]", _travelled),
        Predicate("elapsed", {"min": 0.0, "max": INF}, "min", "time since the run started [s]", _elapsed),
        Predicate(
            "trigger", {"name": REQUIRED}, "name", "a (scripted) button was pressed; consumed by the edge", _trigger
        ),
        Predicate(
            "waypoint_reached",
            {"list": REQUIRED, "index": "last", "tolerance": WAYPOINT_TOLERANCE},
            "list",
            "the active waypoint of a list is `index` (last, any, a number) and within `tolerance` [m] (paper 1.5 m)",
            _waypoint_reached,
        ),
        Predicate(
            "near", {"place": REQUIRED, "tolerance": WAYPOINT_TOLERANCE}, "place", "root within [m] of a place", _near
        ),
        Predicate("in_region", {"place": REQUIRED, "margin": 0.0}, "place", "root inside a box or region", _in_region),
        Predicate(
            "on_box", {"box": REQUIRED, "threshold": 1.0}, "box", "both wheels down on top of a box (table)", _on_box
        ),
        Predicate(
            "yaw_aligned",
            {"target": REQUIRED, "tolerance": YAW_TOLERANCE, "symmetric": False},
            "target",
            "heading within `tolerance` [rad] of a yaw [rad], a box's axis, or the direction to a list's active "
            "waypoint (paper: 0.2 rad); symmetric: either direction",
            _yaw_aligned,
        ),
        Predicate("wheels_down", {"threshold": 1.0}, "threshold", "both wheels in contact [N] [E]", _wheels_down),
        Predicate("upright", {"max_tilt": 0.35}, "max_tilt", "bike z axis within [rad] of vertical [E]", _upright),
        Predicate("inverted", {"min_tilt": 2.5}, "min_tilt", "bike upside down: tilt above [rad] [E]", _inverted),
        Predicate("ang_vel_below", {"limit": 1.5}, "limit", "|angular velocity| below [rad/s] [E]", _ang_vel_below),
        Predicate(
            "safe",
            {"threshold": 1.0, "max_tilt": 0.35, "limit": 1.5},
            None,
            "the paper's safe state: both wheels down, upright, small angular velocity [E]",
            _safe,
        ),
        Predicate(
            "body_contact",
            {"bodies": ["bike"], "threshold": 1.0},
            "bodies",
            "any of the bodies (bike, head, rear_wheel, front_wheel) touches something [N]",
            _body_contact,
        ),
        Predicate(
            "on_side",
            {"min_roll": 1.0, "max_roll": 2.4},
            None,
            "lying on its side: |roll| [rad] between the limits (0 upright, pi inverted as in a kip) [E]",
            _on_side,
        ),
        Predicate("speed", {"min": -INF, "max": INF}, None, "forward speed in [min, max] [m/s]", _speed),
        Predicate("stopped", {"max_speed": 0.2, "max_yaw_rate": 0.3}, None, "at rest [m/s, rad/s] [E]", _stopped),
        Predicate(
            "about_to_fall",
            {"max_roll": 0.6, "max_roll_rate": 3.0},
            None,
            "|roll| [rad] or |roll rate| [rad/s] beyond a limit: a state trigger for recovery [E]",
            _about_to_fall,
        ),
        Predicate(
            "in_domain",
            {"node": REQUIRED, "min_score": 0.5},
            "node",
            "the state lies inside the node's measured domain (umv orchestrate check=...)",
            _in_domain,
        ),
    )
}
