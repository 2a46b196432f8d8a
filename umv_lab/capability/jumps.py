"""Open-loop jumps on the simulator: a crouch/push/tuck/land profile, rolled out in many worlds at once.

A profile is numbers in [-1, 1] (``Scenario.phases`` gives each one's range): when the push starts
(within the scenario's start window), the rear wheel's speed setpoint (a rider may speed up before a
table), and for each of three phases after the start (push, tuck, land) a neck setpoint, a head
pitch offset and, for push and tuck, a duration; a rolling scenario adds a rear-wheel speed setpoint
per phase (``WHEEL_PHASES``: the wheel's torque on the ground, and in the air its reaction on the
bike, is the one pitch lever that the neck's swing does not couple to the lift). Before the start the
neck is pressed onto its fold stop. The head is servoed level on the measured neck angle
(``q_h* = -q_n + offset``), so the search shapes the neck's push and a little head pitch, not a whip
of the head. Setpoints go through the PD law of a formulation (Table S2 gains, zero velocity
setpoints, as a policy's would) and the full motor and battery model; they may lie past the joint
stops: that is how a PD law asks for full torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import torch

from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg
from umv_lab.sim.simulation import Simulation

AIRBORNE = 0.01  # m: both tyres this far above the ground count as airborne
FOLDED = -0.5  # rad: neck setpoint before the push (pressed onto its fold stop)
NECK_TOP = robot_params.joint_params("locked")["q_n"].upper  # rad: the neck's upper stop
# (name, low, high) of each profile entry; "start" and "speed" scale into the scenario's own ranges
PHASES = (
    ("start", 0.0, 1.0),
    ("speed", 0.0, 1.0),
    ("push_neck", 1.0, NECK_TOP + 3.0),  # rad: up to 3 rad past the upper stop (full torque through the PD law)
    ("push_seconds", 0.1, 0.5),
    ("push_head", -0.8, 0.8),  # rad: head pitch offset about level
    ("tuck_neck", -2.0, 1.5),  # rad: down to 2 rad past the fold stop
    ("tuck_seconds", 0.05, 0.6),
    ("tuck_head", -0.8, 0.8),
    ("land_neck", -0.5, 2.0),
    ("land_head", -0.8, 0.8),
)
PROFILE_DIM = len(PHASES)  # a profile without wheel phases (standing, clearance, the design study)
WHEEL_SPEED = (-3.0, 11.0)  # m/s at the tyre: braking to 77 rad/s (the wheel's limit)
WHEEL_PHASES = tuple((f"{name}_wheel", *WHEEL_SPEED) for name in ("push", "tuck", "land"))
# Pitch feedback in the air (tuck and land phases): setpoints move with the bike's pitch theta
# (nose-down positive, rad) and pitch rate (rad/s). Raising the neck or pitching the head forward
# turns the bike nose-up by reaction, so positive gains right a bike that noses over.
FEEDBACK_PHASES = (
    ("neck_pitch_gain", 0.0, 3.0),  # rad of neck setpoint per rad of pitch
    ("neck_rate_gain", 0.0, 0.4),  # rad per rad/s
    ("head_pitch_gain", -3.0, 3.0),
    ("head_rate_gain", -0.4, 0.4),
)
# A pop before the push (rolling scenarios): for up to ``pop_seconds`` before the start the neck, head and
# rear wheel take their own setpoints, and the push starts early once the bike has pitched up by
# ``pop_pitch`` (a wheelie grows like a falling pendulum: timed open loop, it is all or nothing). The
# hardware "pitches upward immediately before takeoff" [P]: a bike pitched up puts the CoM over the rear
# tyre, which then takes the push without turning the robot over (``scripts/pop_probe.py``).
POP_PHASES = (
    ("pop_seconds", 0.0, 1.6),
    ("pop_pitch", 0.1, 1.2),  # rad nose-up: the push starts as soon as the bike is pitched up this far
    ("pop_neck", FOLDED, 1.5),
    ("pop_head", -0.8, 0.8),
    ("pop_wheel", *WHEEL_SPEED),
)
IDLE = {"pop_seconds": 0.0, "pop_neck": FOLDED, "pop_pitch": 1.2}  # the value of an entry that changes nothing (else 0)


@dataclass(frozen=True)
class Scenario:
    """A jump to optimise: from rest (``start_speed`` 0) or rolling at a table of ``table_height``."""

    name: str
    seconds: float  # rollout length
    start_window: tuple[float, float]  # s: when the push may start
    start_speed: float = 0.0  # m/s
    top_speed: float = 0.0  # m/s: the wheel speed setpoint may lie in [start_speed, top_speed]
    table_height: float = 0.0  # m; 0: no table
    table_distance: float = 1.0  # m from the front tyre to the table's face at the start
    table_depth: float = 1.6  # m
    wheel_phases: bool = False  # the profile sets the rear wheel's speed in each phase
    pitch_feedback: bool = False  # the profile's air phases feed the bike's pitch back to neck and head
    pop_phase: bool = False  # the profile sets neck, head and wheel for a while before the push
    seed: tuple[tuple[str, float], ...] = ()  # (entry, physical value): where the search starts (else the middle)

    @property
    def phases(self) -> tuple[tuple[str, float, float], ...]:
        """(name, low, high) of each entry of this scenario's profiles."""
        return sum((block for block, on in self._blocks() if on), PHASES)

    def _blocks(self) -> tuple[tuple[tuple, bool], ...]:
        return ((WHEEL_PHASES, self.wheel_phases), (FEEDBACK_PHASES, self.pitch_feedback), (POP_PHASES, self.pop_phase))

    def seed_profile(self) -> torch.Tensor | None:
        """The profile ``(profile_dim,)`` the search starts from: ``seed``'s values, every other entry idle."""
        if not self.seed:
            return None
        values = {**IDLE, **dict(self.seed)}
        return torch.tensor([float(encode(n, values.get(n, 0.0), self)) for n, _, _ in self.phases]).clamp(-1.0, 1.0)

    @property
    def profile_dim(self) -> int:
        """Length of this scenario's profiles."""
        return len(self.phases)


STANDING = Scenario("standing", seconds=1.4, start_window=(0.0, 0.2))
LEVEL_TILT = math.radians(20.0)  # the "clearance" scenario: how high both tyres get with the bike this level
CLEARANCE = Scenario("clearance", seconds=1.4, start_window=(0.0, 0.2))
TABLE_1M = Scenario(
    "table",
    seconds=3.2,
    start_window=(0.0, 1.6),
    table_distance=2.0,  # m: room for a wheelie before the push
    start_speed=1.3,
    top_speed=2.5,
    table_height=1.0,
    wheel_phases=True,
    pitch_feedback=True,
    pop_phase=True,
    # The hardware's way onto a table [P: it "approaches closely, pitches upward immediately before
    # takeoff, and pitches downward just before touchdown"]: spin the rear wheel up into a wheelie from
    # 0.5 s (the front tyre ~1.4 m before the face), push once the bike is pitched up ~17 deg, hold the
    # neck up in the air.
    # A search from the middle of the ranges finds only somersaults onto the table (2-core CPU, 256 x 30).
    seed=(
        ("start", 1.6),
        ("speed", 1.3),
        ("push_neck", 3.5),
        ("push_seconds", 0.3),
        ("tuck_neck", 1.5),
        ("tuck_seconds", 0.6),
        ("land_neck", 0.5),
        ("push_wheel", 1.3),
        ("tuck_wheel", 1.3),
        ("land_wheel", 1.3),
        ("pop_seconds", 1.1),
        ("pop_neck", FOLDED),
        ("pop_wheel", 9.0),
        ("pop_pitch", 0.3),
    ),
)
SCENARIOS = {s.name: s for s in (STANDING, TABLE_1M, CLEARANCE)}


def _bounds(name: str, lo: float, hi: float, scenario: Scenario) -> tuple[float, float]:
    """Physical range of a profile entry: "start" and "speed" take the scenario's own ranges."""
    if name == "start":
        return scenario.start_window
    if name == "speed":
        return scenario.start_speed, max(scenario.top_speed, scenario.start_speed)
    return lo, hi


def decode(profiles: torch.Tensor, scenario: Scenario) -> dict[str, torch.Tensor]:
    """Physical values ``(N,)`` of each profile entry, from ``profiles (N, scenario.profile_dim)``."""
    if profiles.shape[-1] != scenario.profile_dim:
        raise ValueError(
            f"{scenario.name} profiles have {scenario.profile_dim} entries "
            f"({', '.join(n for n, _, _ in scenario.phases)}), got {profiles.shape[-1]}"
        )
    out = {}
    for i, (name, lo, hi) in enumerate(scenario.phases):
        lo, hi = _bounds(name, lo, hi, scenario)
        out[name] = lo + (profiles[:, i] + 1.0) * 0.5 * (hi - lo)
    return out


def encode(name: str, value: torch.Tensor | float, scenario: Scenario) -> torch.Tensor | float:
    """The profile entry (in [-1, 1] when ``value`` lies in its range) of a physical ``value``; ``decode``'s inverse."""
    lo, hi = next(_bounds(n, lo, hi, scenario) for n, lo, hi in scenario.phases if n == name)
    return 2.0 * (value - lo) / (hi - lo) - 1.0


def widen(profile: torch.Tensor, scenario: Scenario) -> torch.Tensor:
    """An earlier, shorter profile as one of ``scenario``: each block it lacks is appended doing nothing new
    (the wheel phases keep the approach speed, feedback gains 0, no pop)."""
    base = len(PHASES)
    if profile.shape[-1] == scenario.profile_dim or profile.shape[-1] < base:
        return profile
    batch = profile.shape[:-1]
    plain = replace(scenario, wheel_phases=False, pitch_feedback=False, pop_phase=False)
    speed = decode(profile[..., :base].reshape(-1, base), plain)["speed"].reshape(*batch, 1)
    parts, at = [profile[..., :base]], base
    for block, on in scenario._blocks():
        if not on:
            continue
        if profile.shape[-1] >= at + len(block):
            parts.append(profile[..., at : at + len(block)])
            at += len(block)
            continue
        for name, _, _ in block:
            value = speed if name.endswith("_wheel") else torch.full_like(speed, IDLE.get(name, 0.0))
            parts.append(encode(name, value, scenario))
    return torch.cat(parts, dim=-1)


def held_push(setpoints: torch.Tensor, scenario: Scenario = STANDING) -> torch.Tensor:
    """Profiles ``(len(setpoints), dim)``: push at once to each neck setpoint [rad] and hold the neck up (no tuck)."""
    profile = torch.zeros(len(setpoints), scenario.profile_dim)
    names = [n for n, _, _ in scenario.phases]
    for name, value in (("start", -1.0), ("push_seconds", 1.0), ("tuck_seconds", 1.0)):
        profile[:, names.index(name)] = value
    profile[:, names.index("push_neck")] = encode("push_neck", setpoints.float(), scenario)
    for name in ("tuck_neck", "land_neck"):
        profile[:, names.index(name)] = encode(name, 1.5, scenario)
    return profile.clamp(-1.0, 1.0)


def bike_pitch(robot) -> torch.Tensor:
    """Bike pitch ``(N,)`` [rad] from its projected gravity, nose-down positive."""
    grav = robot.projected_gravity
    return torch.atan2(grav[:, 0], -grav[:, 2])


@dataclass
class Rollout:
    """Per-world time series ``(T, N)`` of one batch of profiles, and the scenario's scores."""

    time: torch.Tensor  # (T,) s
    com_z: torch.Tensor
    com_vz: torch.Tensor
    com_vx: torch.Tensor  # forward
    clearance: torch.Tensor  # lowest tyre point above the ground [m]
    upright: torch.Tensor  # bike z axis, world z component
    pitch: torch.Tensor  # bike pitch [rad], nose-down positive
    pitch_momentum: torch.Tensor  # whole-body angular momentum about y [N m s], nose-down positive
    electrical_power: torch.Tensor  # W, peak over the policy step
    mechanical_power: torch.Tensor  # W
    bus_voltage: torch.Tensor  # V, lowest over the policy step
    neck: torch.Tensor
    head: torch.Tensor
    wheel_bottom: torch.Tensor  # (T, N, 2) front, rear tyre bottom heights
    wheel_x: torch.Tensor  # (T, N, 2) front, rear axle x
    table_face: float = 0.0
    extra: dict = field(default_factory=dict)


class JumpRig:
    """``num_envs`` worlds of the locked robot on ``device`` for rolling out jump profiles."""

    def __init__(self, num_envs: int, device: str = "cpu", formulation: str = "waypoint", log: bool = True) -> None:
        cfg = SimCfg(num_envs=num_envs, device=device, formulation=formulation, num_obstacles=1)
        self.sim = Simulation(cfg, log=log)
        self.num_envs = num_envs
        self.dev = self.sim.torch_device
        r, act = self.sim.robot, self.sim.actuator
        self._col = {j: act.joint_names.index(j) for j in act.joint_names}
        self._jn, self._jh = r.joint_index("q_n"), r.joint_index("q_h")
        self._wheels = [r.body_index("front_wheel"), r.body_index("rear_wheel")]

    def place(self, scenario: Scenario) -> float:
        """Reset every world to the crouched pose at the scenario's start; returns the table face x."""
        n, sim, umv = self.num_envs, self.sim, robot_params.UMV
        everyone = torch.ones(n, dtype=torch.bool, device=self.dev)
        face = umv.wheelbase + umv.wheel_radius + scenario.table_distance
        center = torch.zeros(n, 1, 3, device=self.dev)
        half = torch.full((n, 1, 3), 0.5, device=self.dev)
        if scenario.table_height > 0.0:
            bottom = -0.5
            center[:, 0] = torch.tensor(
                [face + scenario.table_depth / 2, 0.0, (scenario.table_height + bottom) / 2], device=self.dev
            )
            half[:, 0] = torch.tensor(
                [scenario.table_depth / 2, 1.0, (scenario.table_height - bottom) / 2], device=self.dev
            )
        else:
            center[:, 0, 2] = -20.0  # buried
        sim.obstacles.set_boxes(everyone, center, half)
        pos = torch.zeros(n, 3, device=self.dev)
        pos[:, 2] = umv.spawn_height
        quat = torch.tensor([0.0, 0.0, 0.0, 1.0], device=self.dev).expand(n, 4)
        vel = torch.zeros(n, 3, device=self.dev)
        vel[:, 0] = scenario.start_speed
        joint_vel = torch.zeros(n, len(sim.robot.joint_names), device=self.dev)
        spin = scenario.start_speed / umv.wheel_radius
        for j in ("q_w", "q_f"):
            joint_vel[:, sim.robot.joint_index(j)] = spin
        sim.reset_envs(everyone, pos, quat, root_lin_vel=vel, joint_vel=joint_vel)
        return face

    def rollout(self, profiles: torch.Tensor, scenario: Scenario) -> Rollout:
        """Run ``profiles (num_envs, scenario.profile_dim)`` through ``scenario`` from its start."""
        sim, r, act = self.sim, self.sim.robot, self.sim.actuator
        face = self.place(scenario)
        steps = round(scenario.seconds / sim.step_dt)
        p = decode(profiles, scenario)
        pushed_at = torch.full_like(p["start"], math.inf)  # s: when each world's push started
        pos = torch.zeros(self.num_envs, len(act.joint_names), device=self.dev)
        vel = torch.zeros_like(pos)
        approach = p["speed"] / robot_params.UMV.wheel_radius
        series: dict[str, list[torch.Tensor]] = {name: [] for name in Rollout.__dataclass_fields__}
        pitch = bike_pitch(r)
        for s in range(steps):
            t = s * sim.step_dt
            waiting = torch.isinf(pushed_at)
            popping = waiting & (t >= p["start"] - p["pop_seconds"]) if scenario.pop_phase else None
            trigger = p["start"] <= t
            if popping is not None:
                trigger |= popping & (pitch <= -p["pop_pitch"])
            pushed_at = torch.where(waiting & trigger, t, pushed_at)
            tuck_at = pushed_at + p["push_seconds"]
            phase = [t >= pushed_at, t >= tuck_at, t >= tuck_at + p["tuck_seconds"]]
            stages = list(zip(phase, ("push", "tuck", "land")))
            if popping is not None:
                stages.insert(0, (popping, "pop"))
            neck = torch.full_like(tuck_at, FOLDED)
            offset = torch.zeros_like(tuck_at)
            wheel = approach
            for now, name in stages:  # later stages override earlier ones
                neck = torch.where(now, p[f"{name}_neck"], neck)
                offset = torch.where(now, p[f"{name}_head"], offset)
                if f"{name}_wheel" in p:
                    wheel = torch.where(now, p[f"{name}_wheel"] / robot_params.UMV.wheel_radius, wheel)
            vel[:, self._col["q_w"]] = wheel
            if scenario.pitch_feedback:
                rate = r.root_ang_vel_b[:, 1]
                air = phase[1].float()
                neck = neck + air * (p["neck_pitch_gain"] * pitch + p["neck_rate_gain"] * rate)
                offset = offset + air * (p["head_pitch_gain"] * pitch + p["head_rate_gain"] * rate)
            pos[:, self._col["q_n"]] = neck
            pos[:, self._col["q_h"]] = -r.joint_pos[:, self._jn] + offset
            sim.set_joint_targets(pos, vel)
            sim.step()
            wheels = r.body_pos[:, self._wheels]  # (N, 2, 3) axles
            series["com_z"].append(sim.whole_body.com(r.body_q)[:, 2])
            com_vel = sim.whole_body.com_velocity(r.body_qd)
            series["com_vz"].append(com_vel[:, 2])
            series["com_vx"].append(com_vel[:, 0])
            bottom = wheels[..., 2] - robot_params.UMV.wheel_radius
            series["wheel_bottom"].append(bottom)
            series["wheel_x"].append(wheels[..., 0])
            series["clearance"].append(bottom.min(1).values)
            series["upright"].append(-r.projected_gravity[:, 2])
            pitch = bike_pitch(r)
            series["pitch"].append(pitch)
            series["pitch_momentum"].append(sim.whole_body.angular_momentum(r.body_q, r.body_qd)[:, 1])
            series["electrical_power"].append(act.peak_power.clone())
            series["mechanical_power"].append(act.mechanical_power.clone())
            series["bus_voltage"].append(act.min_voltage.clone())
            series["neck"].append(r.joint_pos[:, self._jn].clone())
            series["head"].append(r.joint_pos[:, self._jh].clone())
        data = {name: torch.stack(v) for name, v in series.items() if v}
        time = torch.arange(1, steps + 1, device=self.dev) * sim.step_dt
        return Rollout(time=time, table_face=face, extra={**p, "pushed_at": pushed_at}, **data)


def standing_scores(ro: Rollout) -> torch.Tensor:
    """CoM apex while airborne and upright; not airborne or tumbled past 45 deg at the apex: minus 1."""
    apex, at = ro.com_z.max(0)
    cols = torch.arange(ro.com_z.shape[1], device=apex.device)
    airborne = ro.clearance[at, cols] > AIRBORNE
    upright = ro.upright[at, cols] > math.cos(math.radians(45.0))
    return apex - 1.0 * (~(airborne & upright)).float()


UPRIGHT = 0.5  # cos 60 deg: a rolling jump that tips the bike further than this has turned over
FLIP_SHARE = 0.1  # of the score kept by a rolling jump that turned over on the way


def tyre_crossing_heights(ro: Rollout) -> torch.Tensor:
    """Height of each tyre's bottom ``(N, 2)`` when its front first reaches the table's face (0: never)."""
    reach = ro.wheel_x >= ro.table_face - robot_params.UMV.wheel_radius  # (T, N, 2)
    first = reach.float().argmax(0)  # first True (0 when none)
    height = torch.gather(ro.wheel_bottom, 0, first.unsqueeze(0)).squeeze(0)
    return torch.where(reach.any(0), height, torch.zeros_like(height))


def kept_upright(ro: Rollout) -> torch.Tensor:
    """Worlds ``(N,)`` whose bike stayed within 60 deg of upright all along (no flip onto the table)."""
    return (ro.upright > UPRIGHT).all(0)


def landed_on_top(ro: Rollout, table_height: float) -> torch.Tensor:
    """Both tyres cleared the face and ended on the top (within 5 cm), the bike upright (30 deg) at the end."""
    bottom, x = ro.wheel_bottom[-1], ro.wheel_x[-1]
    cleared = (tyre_crossing_heights(ro) >= table_height - 0.02).all(1)
    on_top = ((bottom - table_height).abs() < 0.05).all(1) & (x > ro.table_face + 0.05).all(1)
    return cleared & on_top & (ro.upright[-1] > math.cos(math.radians(30.0)))


def table_success(ro: Rollout, table_height: float) -> torch.Tensor:
    """Landed on the top (``landed_on_top``) without turning over on the way: a jump, not a somersault."""
    return landed_on_top(ro, table_height) & kept_upright(ro)


def table_scores(ro: Rollout, table_height: float) -> torch.Tensor:
    """Clearing the face with both tyres first (their mean crossing height), then landing on the top upright.

    The landing terms (tyres near the top past the face, uprightness at the end) count in proportion to
    the clearance, so staying on the ground upright scores nothing; a bike that turns over on the way
    (a flip onto the table) keeps a tenth of the score; success adds 2.
    """
    cleared = (tyre_crossing_heights(ro) / table_height).clamp(max=1.0).mean(1)
    near = 1.0 - (ro.wheel_bottom[-1] - table_height).abs().clamp(max=table_height) / table_height  # (N, 2)
    past = (ro.wheel_x[-1] > ro.table_face).float()
    landing = (near * past).mean(1) + ro.upright[-1].clamp(min=0.0)
    score = 2.0 * cleared + cleared * landing
    score = torch.where(kept_upright(ro), score, FLIP_SHARE * score)
    return score + 2.0 * table_success(ro, table_height).float()


def level_clearance(ro: Rollout) -> torch.Tensor:
    """Highest height ``(N,)`` that both tyres reach at once with the bike within ``LEVEL_TILT`` of upright,
    before it ever tipped past 60 deg (a bike passing level again in a somersault does not count)."""
    not_yet_over = torch.cummin(ro.upright, 0).values > UPRIGHT
    level = (ro.upright > math.cos(LEVEL_TILT)) & not_yet_over
    return torch.where(level, ro.clearance, torch.full_like(ro.clearance, -1.0)).max(0).values


def scores(ro: Rollout, scenario: Scenario) -> torch.Tensor:
    """The optimiser's objective of ``scenario``."""
    if scenario.table_height > 0.0:
        return table_scores(ro, scenario.table_height)
    if scenario.name == "clearance":
        return level_clearance(ro)
    return standing_scores(ro)


def summary(ro: Rollout, scenario: Scenario, world: int = 0) -> dict[str, float]:
    """The figures of one world's jump: apex, clearance, powers, lift-off velocity, success."""
    com, clear = ro.com_z[:, world], ro.clearance[:, world]
    air = (clear > AIRBORNE).nonzero()
    lift = int(air[0]) if len(air) else -1
    out = {
        "com_start": float(com[0]),
        "com_apex": float(com.max()),
        "apex_time": float(ro.time[int(com.argmax())]),
        "clearance_max": float(clear.max()),
        "peak_electrical_kw": float(ro.electrical_power[:, world].max()) / 1e3,
        "peak_mechanical_kw": float(ro.mechanical_power[:, world].max()) / 1e3,
        "min_bus_voltage": float(ro.bus_voltage[:, world].min()),
        "liftoff_time": float(ro.time[lift]) if lift >= 0 else float("nan"),
        "liftoff_com": float(com[lift]) if lift >= 0 else float("nan"),
        "liftoff_vz": float(ro.com_vz[lift, world]) if lift >= 0 else float("nan"),
        "liftoff_vx": float(ro.com_vx[lift, world]) if lift >= 0 else float("nan"),
        "liftoff_pitch_momentum": float(ro.pitch_momentum[lift, world]) if lift >= 0 else float("nan"),
        "upright_at_apex": float(ro.upright[int(com.argmax()), world]),
        "level_clearance": float(level_clearance(ro)[world]),
        "profile": {k: round(float(v[world]), 3) for k, v in ro.extra.items()},
    }
    if scenario.table_height > 0.0:
        out["on_table"] = float(table_success(ro, scenario.table_height)[world])
        out["landed_on_top"] = float(landed_on_top(ro, scenario.table_height)[world])
        out["kept_upright"] = float(kept_upright(ro)[world])
        out["lowest_upright"] = float(ro.upright[:, world].min())
        out["crossing_heights"] = [round(float(v), 3) for v in tyre_crossing_heights(ro)[world]]
        out["final_tyre_heights"] = [round(float(v), 3) for v in ro.wheel_bottom[-1, world]]
    return out
