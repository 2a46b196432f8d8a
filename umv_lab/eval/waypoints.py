"""Deployment of a jump policy (pi_j, pi_mj) along waypoint lists on held-out table courses (paper: Table
Jumps, Orchestrator): the current waypoint is the policy's goal and the next one takes over within 1.5 m.

Also the helpers the jump evaluations share: :func:`set_tables`, :func:`wheels_on_tables`. The hardware
courses' exact layouts are not published: the ones below are stand-ins with the paper's table heights (42, 75,
100 cm; 42 + 42; 42 + 75; 42 + 75 + 75).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.mdp.terrain import table_box
from umv_lab.rl.policy import act
from umv_lab.robot import params as robot_params

WAYPOINT_RADIUS = 1.5  # m: the orchestrator's waypoint tolerance
WHEEL_CONTACT_N = 1.0  # N: a wheel touches something
SURFACE_TOL = (-0.05, 0.08)  # m: wheel bottom (centre - radius) relative to a surface that it stands on


def set_tables(
    env: Any, center_xy: torch.Tensor, half_xy: torch.Tensor, height: torch.Tensor, yaw: torch.Tensor | None = None
) -> None:
    """Lay out ``B`` tables per world (``(N, B, 2)`` centres and half sizes, ``(N, B)`` tops and yaws); the other
    obstacle boxes are buried."""
    obstacles = env.sim.obstacles
    n, b = height.shape
    if b > obstacles.count:
        raise ValueError(f"{b} tables need sim.num_obstacles >= {b}, got {obstacles.count}")
    center, half = obstacles.buried()
    c, h = table_box(center_xy, half_xy, height)
    center[:, :b], half[:, :b] = c, h
    full_yaw = torch.zeros(n, obstacles.count, device=height.device)
    if yaw is not None:
        full_yaw[:, :b] = yaw
    everyone = torch.ones(n, dtype=torch.bool, device=height.device)
    obstacles.set_boxes(everyone, center, half, full_yaw)


def wheel_state(env: Any) -> tuple[torch.Tensor, torch.Tensor]:
    """Wheel centres ``(N, 2, 3)`` (rear, front) and whether each touches something ``(N, 2)``."""
    robot, contacts = env.robot, env.sim.contacts
    idx = [robot.body_index("rear_wheel"), robot.body_index("front_wheel")]
    cols = [contacts.column("rear_wheel"), contacts.column("front_wheel")]
    return robot.body_pos[:, idx], contacts.peak[:, cols] > WHEEL_CONTACT_N


def on_surface(wheel_z: torch.Tensor, surface: torch.Tensor) -> torch.Tensor:
    """Wheel bottoms ``wheel_z - r`` within :data:`SURFACE_TOL` of ``surface`` (same shapes)."""
    dz = wheel_z - robot_params.UMV.wheel_radius - surface
    return (dz >= SURFACE_TOL[0]) & (dz <= SURFACE_TOL[1])


def wheels_on_tables(env: Any, num_tables: int) -> torch.Tensor:
    """``(N, num_tables)``: both wheels touch down on top of table ``k`` (the first obstacle boxes) this step."""
    obs = env.sim.obstacles
    wheels, down = wheel_state(env)
    d = wheels[:, :, None, :2] - obs.center[:, None, :num_tables, :2]  # (N, 2, B, 2)
    c, s = torch.cos(obs.yaw[:, None, :num_tables]), torch.sin(obs.yaw[:, None, :num_tables])
    lx, ly = c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]
    half = obs.half_extents[:, None, :num_tables]
    inside = (lx.abs() <= half[..., 0]) & (ly.abs() <= half[..., 1])
    top = (obs.center[..., 2] + obs.half_extents[..., 2])[:, None, :num_tables]
    ok = inside & on_surface(wheels[..., 2:3], top) & down[..., None]
    return ok.all(1)


def wheels_on_ground(env: Any) -> torch.Tensor:
    """``(N,)``: both wheels touch down on the ground (z = 0) this step."""
    wheels, down = wheel_state(env)
    return (on_surface(wheels[..., 2], torch.zeros_like(wheels[..., 2])) & down).all(1)


class JumpCounter:
    """Table jumps per env: one each time both wheels come down on a table after both last stood on the
    ground (a bounce on the table, or one wheel dropping off, counts nothing)."""

    def __init__(self, n: int, device: torch.device | str) -> None:
        self.count = torch.zeros(n, dtype=torch.long, device=device)
        self.up = torch.zeros(n, dtype=torch.bool, device=device)  # on a table since last on the ground

    def update(self, on_table: torch.Tensor, on_ground: torch.Tensor) -> None:
        """Advance one step with ``(N,)`` masks: both wheels on a table / both on the ground."""
        self.count += (on_table & ~self.up).long()
        self.up = (self.up | on_table) & ~on_ground


# -------------------------------------------------------------------------------------------- courses
@dataclass(frozen=True)
class Table:
    """A table: centre ``x, y`` [m], ``length`` along the course, ``width`` across it, ``height`` [m]."""

    x: float
    y: float
    length: float
    width: float
    height: float


@dataclass(frozen=True)
class Course:
    """Tables and waypoints in the course frame; the robot starts at the origin heading +x."""

    name: str
    tables: tuple[Table, ...]
    waypoints: tuple[tuple[float, float], ...]


def _line(name: str, heights: tuple[float, ...], gaps: tuple[float, ...], start: float = 2.0) -> Course:
    """Tables of 1.5 m x 2.0 m in a row from ``start``, ``gaps[i]`` after table ``i``; a waypoint on every table
    and one 3 m past the last."""
    tables, x = [], start
    for i, h in enumerate(heights):
        tables.append(Table(x + 0.75, 0.0, 1.5, 2.0, h))
        x += 1.5 + (gaps[i] if i < len(gaps) else 0.0)
    waypoints = (*((t.x, 0.0) for t in tables), (tables[-1].x + 0.75 + 3.0, 0.0))
    return Course(name, tuple(tables), waypoints)


def _steer(name: str, height: float, turn_deg: float, radius: float = 3.0, spacing: float = 1.0) -> Course:
    """A table as in :func:`_line`, crossed along a path of waypoints ``spacing`` apart that keeps moving (a user
    steering with a joystick): straight over the table's centre, then an arc of ``radius`` turning by
    ``turn_deg`` (positive: left) after the landing. Waypoints start 1 m ahead of the robot."""
    table = _line(name, (height,), ()).tables[0]
    end = table.x + table.length / 2 + 1.0  # 1 m past the table, the arc begins
    points = [(x, 0.0) for x in torch.arange(1.0, end + 1e-6, spacing).tolist()]
    turn = math.radians(turn_deg)
    steps = max(1, round(abs(turn) * radius / spacing))
    side = math.copysign(radius, turn)  # arc centre to the left (+y) for a left turn
    for k in range(1, steps + 1):
        a = turn * k / steps
        points.append((end + abs(radius) * math.sin(abs(a)), side - side * math.cos(a)))
    return Course(name, (table,), tuple(points))


def _oval(name: str, height: float, laps: int, straight: float = 9.0, radius: float = 2.5) -> Course:
    """Laps of an oval with a table in the middle of each straight (two jumps up and two down per lap): the
    paper's "more than 15 consecutive autonomous jumps while following waypoints". Waypoints: 3 m before each
    table, on it, 3 m past it, and every 45 deg of each turn."""
    half = straight / 2
    tables = (Table(half, 0.0, 1.5, 2.0, height), Table(half, 2 * radius, 1.5, 2.0, height))
    lap: list[tuple[float, float]] = []
    for y, sign, x0 in ((0.0, 1.0, 0.0), (2 * radius, -1.0, straight)):  # out along y=0, back along y=2r
        lap += [(x0 + sign * (half - 3.75), y), (half, y), (x0 + sign * (half + 3.75), y)]
        cx = straight if sign > 0 else 0.0
        for k in range(1, 5):  # the turn: a half circle about (cx, radius)
            a = math.pi * k / 4
            lap.append((cx + sign * radius * math.sin(a), radius - sign * radius * math.cos(a)))
    return Course(name, tables, tuple(lap * laps))


COURSES: tuple[Course, ...] = (
    _line("table_42", (0.42,), ()),
    _line("table_75", (0.75,), ()),
    _line("table_100", (1.00,), ()),
    _line("tables_42_42", (0.42, 0.42), (1.0,)),
    _line("tables_42_75", (0.42, 0.75), (0.0,)),  # adjacent: a 33 cm step up, then 75 cm down
    _line("tables_42_75_75", (0.42, 0.75, 0.75), (0.0, 0.8)),  # the pi_mj course
    _steer("steer_left_75", 0.75, 90.0),  # Table 1 row 4: steerable jumps, curved paths after landing
    _steer("steer_right_75", 0.75, -90.0),
)
LAPS = _oval("laps_75", 0.75, laps=8)  # 16 table jumps: `umv eval suite=laps`
APPROACH_DEG = (-30.0, 0.0, 30.0)  # course rotated about the first table's near edge


@dataclass
class CourseResult:
    """Per (course, approach angle): success rate, waypoints reached and time to the last waypoint."""

    courses: tuple[str, ...]
    angles_deg: tuple[float, ...]
    success: torch.Tensor  # (C, A)
    waypoint_fraction: torch.Tensor  # (C, A)
    time_s: torch.Tensor  # (C, A), NaN where no env finished
    jumps: torch.Tensor  # (C, A) mean table jumps before the first termination (ground, then both wheels on a table)
    jumps_max: torch.Tensor  # (C, A) most jumps of one env

    def table(self) -> str:
        head = "| course \\ approach | " + " | ".join(f"{a:+.0f} deg" for a in self.angles_deg) + " |"
        lines = [head, "|---" * (len(self.angles_deg) + 1) + "|"]
        for i, c in enumerate(self.courses):
            cells = [
                f"{self.success[i, j]:.2f} ({self.waypoint_fraction[i, j]:.2f} wp, {self.time_s[i, j]:.1f} s, "
                f"{self.jumps[i, j]:.1f} jumps, max {int(self.jumps_max[i, j])})"
                for j in range(len(self.angles_deg))
            ]
            lines.append(f"| {c} | " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def summary(self) -> dict[str, float]:
        return {
            "success": float(self.success.mean()),
            "waypoint_fraction": float(self.waypoint_fraction.mean()),
            "jumps_max": int(self.jumps_max.max()),
        }


def _course_tensors(courses: tuple[Course, ...], angles_deg: tuple[float, ...], n: int, device: torch.device):
    cells = [(c, a) for c in courses for a in angles_deg]
    if n % len(cells):
        raise ValueError(f"num_envs ({n}) must be a multiple of courses x angles ({len(cells)})")
    b = max(len(c.tables) for c in courses)
    w = max(len(c.waypoints) for c in courses)
    center, half = torch.zeros(len(cells), b, 2), torch.ones(len(cells), b, 2)
    height, yaw = torch.zeros(len(cells), b), torch.zeros(len(cells), b)
    wps = torch.zeros(len(cells), w, 2)
    counts, tables = torch.zeros(len(cells), dtype=torch.long), torch.zeros(len(cells), dtype=torch.long)
    for i, (course, angle) in enumerate(cells):
        a = math.radians(angle)
        pivot = torch.tensor([course.tables[0].x - course.tables[0].length / 2, 0.0])
        rot = torch.tensor([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        for k, t in enumerate(course.tables):
            center[i, k] = pivot + rot @ (torch.tensor([t.x, t.y]) - pivot)
            half[i, k] = torch.tensor([t.length / 2, t.width / 2])
            height[i, k], yaw[i, k] = t.height, a
        for k, p in enumerate(course.waypoints):
            wps[i, k] = pivot + rot @ (torch.tensor(p) - pivot)
        wps[i, len(course.waypoints) :] = wps[i, len(course.waypoints) - 1]
        counts[i], tables[i] = len(course.waypoints), len(course.tables)
    reps = n // len(cells)
    return [x.repeat(reps, *([1] * (x.dim() - 1))).to(device) for x in (center, half, height, yaw, wps, counts, tables)]


@torch.no_grad()
def evaluate_courses(
    env: Any,
    actor: Any,
    courses: tuple[Course, ...] = COURSES,
    angles_deg: tuple[float, ...] = APPROACH_DEG,
    seconds: float = 25.0,
    radius: float = WAYPOINT_RADIUS,
) -> CourseResult:
    """Drive every (course, angle) in ``env.num_envs / cells`` parallel envs. Success: every waypoint reached in
    order (each within ``radius``), both wheels down on top of every table at some point, no termination."""
    from umv_lab.mdp.terrain import place_robot

    n, dev = env.num_envs, env.device
    env.set_evaluation_mode()
    env.reset()
    center, half, height, yaw, wps, counts, n_tables = _course_tensors(tuple(courses), tuple(angles_deg), n, dev)
    set_tables(env, center, half, height, yaw)
    everyone = torch.ones(n, dtype=torch.bool, device=dev)
    zero = torch.zeros(n, device=dev)
    place_robot(env, everyone, torch.zeros(n, 2, device=dev), zero)
    goal = env.command_manager.term("goal")
    arange = torch.arange(n, device=dev)
    index = torch.zeros(n, dtype=torch.long, device=dev)
    goal.set_goal(everyone, wps[arange, index])
    obs = env.obs = env.observation_manager.compute()
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    visited = torch.zeros(n, center.shape[1], dtype=torch.bool, device=dev)
    finish = torch.full((n,), float("nan"), device=dev)
    success = torch.zeros(n, dtype=torch.bool, device=dev)
    unused = torch.arange(center.shape[1], device=dev)[None] >= n_tables[:, None]
    jumps = JumpCounter(n, dev)
    for k in range(int(seconds / env.step_dt)):
        obs, _, _, extras = env.step(act(actor, obs, n))
        alive &= ~extras["terminated"]
        on_tables = wheels_on_tables(env, center.shape[1]) & alive[:, None]
        visited |= on_tables
        jumps.update(on_tables.any(1), wheels_on_ground(env))
        index = index + (alive & (goal.distance() < radius) & (index < counts)).long()
        newly = (index >= counts) & torch.isnan(finish)
        finish = torch.where(newly, torch.full_like(finish, (k + 1) * env.step_dt), finish)
        success |= newly & (visited | unused).all(1)
        goal.set_goal(everyone, wps[arange, index.clamp(max=wps.shape[1] - 1)])
        obs = env.observation_manager.compute()
        if k % 50 == 49 and not (alive & (index < counts)).any():
            break
    cells = len(courses) * len(angles_deg)
    shape = (len(courses), len(angles_deg))
    frac = (index.float() / counts.float()).view(-1, cells).mean(0)
    t = finish.view(-1, cells)
    t_mean = torch.nanmean(t, 0)
    count = jumps.count.view(-1, cells)
    return CourseResult(
        tuple(c.name for c in courses),
        tuple(angles_deg),
        success.float().view(-1, cells).mean(0).view(shape).cpu(),
        frac.view(shape).cpu(),
        t_mean.view(shape).cpu(),
        count.float().mean(0).view(shape).cpu(),
        count.max(0).values.view(shape).cpu(),
    )
