"""Open-loop jumps on the simulator: a crouch/push/tuck/land profile, rolled out in many worlds at once.

A profile is ``PROFILE_DIM`` numbers in [-1, 1] (``PHASES`` gives each one's range): when the push
starts (within the scenario's start window), the rear wheel's speed setpoint (a rider may speed up
before a table), and for each of three phases after the start (push, tuck, land) a neck setpoint, a
head pitch offset and, for push and tuck, a duration. Before the start the neck is pressed onto its
fold stop. The head is servoed level on the measured neck angle (``q_h* = -q_n + offset``), so the
search shapes the neck's push and a little head pitch, not a whip of the head. Setpoints go through
the PD law of a formulation (Table S2 gains, zero velocity setpoints, as a policy's would) and the
full motor and battery model; they may lie past the joint stops: that is how a PD law asks for full
torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch

from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg
from umv_lab.sim.simulation import Simulation

AIRBORNE = 0.01  # m: both tyres this far above the ground count as airborne
FOLDED = -0.5  # rad: neck setpoint before the push (pressed onto its fold stop)
# (name, low, high) of each profile entry; "start" and "speed" scale into the scenario's own ranges
PHASES = (
    ("start", 0.0, 1.0),
    ("speed", 0.0, 1.0),
    ("push_neck", 1.0, 3.7),  # rad: up to 1.5 rad past the upper stop (full torque)
    ("push_seconds", 0.1, 0.5),
    ("push_head", -0.8, 0.8),  # rad: head pitch offset about level
    ("tuck_neck", -1.0, 1.5),
    ("tuck_seconds", 0.05, 0.6),
    ("tuck_head", -0.8, 0.8),
    ("land_neck", -0.5, 2.0),
    ("land_head", -0.8, 0.8),
)
PROFILE_DIM = len(PHASES)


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


STANDING = Scenario("standing", seconds=1.4, start_window=(0.0, 0.2))
LEVEL_TILT = math.radians(20.0)  # the "clearance" scenario: how high both tyres get with the bike this level
CLEARANCE = Scenario("clearance", seconds=1.4, start_window=(0.0, 0.2))
TABLE_1M = Scenario("table", seconds=2.6, start_window=(0.0, 1.0), start_speed=1.3, top_speed=2.5, table_height=1.0)
SCENARIOS = {s.name: s for s in (STANDING, TABLE_1M, CLEARANCE)}


def decode(profiles: torch.Tensor, scenario: Scenario) -> dict[str, torch.Tensor]:
    """Physical values ``(N,)`` of each profile entry (``PHASES``), from ``profiles (N, PROFILE_DIM)``."""
    out = {}
    for i, (name, lo, hi) in enumerate(PHASES):
        if name == "start":
            lo, hi = scenario.start_window
        elif name == "speed":
            lo, hi = scenario.start_speed, max(scenario.top_speed, scenario.start_speed)
        out[name] = lo + (profiles[:, i] + 1.0) * 0.5 * (hi - lo)
    return out


@dataclass
class Rollout:
    """Per-world time series ``(T, N)`` of one batch of profiles, and the scenario's scores."""

    time: torch.Tensor  # (T,) s
    com_z: torch.Tensor
    com_vz: torch.Tensor
    clearance: torch.Tensor  # lowest tyre point above the ground [m]
    upright: torch.Tensor  # bike z axis, world z component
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
        """Run ``profiles (num_envs, PROFILE_DIM)`` through ``scenario`` from its start."""
        sim, r, act = self.sim, self.sim.robot, self.sim.actuator
        face = self.place(scenario)
        steps = round(scenario.seconds / sim.step_dt)
        p = decode(profiles, scenario)
        tuck_at = p["start"] + p["push_seconds"]
        land_at = tuck_at + p["tuck_seconds"]
        pos = torch.zeros(self.num_envs, len(act.joint_names), device=self.dev)
        vel = torch.zeros_like(pos)
        vel[:, self._col["q_w"]] = p["speed"] / robot_params.UMV.wheel_radius
        series: dict[str, list[torch.Tensor]] = {name: [] for name in Rollout.__dataclass_fields__}
        for s in range(steps):
            t = s * sim.step_dt
            phase = [t >= p["start"], t >= tuck_at, t >= land_at]
            neck = torch.full_like(tuck_at, FOLDED)
            offset = torch.zeros_like(tuck_at)
            for now, name in zip(phase, ("push", "tuck", "land")):
                neck = torch.where(now, p[f"{name}_neck"], neck)
                offset = torch.where(now, p[f"{name}_head"], offset)
            pos[:, self._col["q_n"]] = neck
            pos[:, self._col["q_h"]] = -r.joint_pos[:, self._jn] + offset
            sim.set_joint_targets(pos, vel)
            sim.step()
            wheels = r.body_pos[:, self._wheels]  # (N, 2, 3) axles
            series["com_z"].append(sim.whole_body.com(r.body_q)[:, 2])
            series["com_vz"].append(sim.whole_body.com_velocity(r.body_qd)[:, 2])
            bottom = wheels[..., 2] - robot_params.UMV.wheel_radius
            series["wheel_bottom"].append(bottom)
            series["wheel_x"].append(wheels[..., 0])
            series["clearance"].append(bottom.min(1).values)
            series["upright"].append(-r.projected_gravity[:, 2])
            series["electrical_power"].append(act.peak_power.clone())
            series["mechanical_power"].append(act.mechanical_power.clone())
            series["bus_voltage"].append(act.min_voltage.clone())
            series["neck"].append(r.joint_pos[:, self._jn].clone())
            series["head"].append(r.joint_pos[:, self._jh].clone())
        data = {name: torch.stack(v) for name, v in series.items() if v}
        time = torch.arange(1, steps + 1, device=self.dev) * sim.step_dt
        return Rollout(time=time, table_face=face, extra=p, **data)


def standing_scores(ro: Rollout) -> torch.Tensor:
    """CoM apex while airborne and upright; not airborne or tumbled past 45 deg at the apex: minus 1."""
    apex, at = ro.com_z.max(0)
    cols = torch.arange(ro.com_z.shape[1], device=apex.device)
    airborne = ro.clearance[at, cols] > AIRBORNE
    upright = ro.upright[at, cols] > math.cos(math.radians(45.0))
    return apex - 1.0 * (~(airborne & upright)).float()


def tyre_crossing_heights(ro: Rollout) -> torch.Tensor:
    """Height of each tyre ``(N, 2)`` when its front first reaches the table's face with the bike upright-ish.

    0 for a tyre that never reaches the face that way (a robot turning over does not count).
    """
    upright = (ro.upright > 0.5).unsqueeze(-1)  # within 60 deg
    reach = (ro.wheel_x >= ro.table_face - robot_params.UMV.wheel_radius) & upright  # (T, N, 2)
    first = reach.float().argmax(0)  # first True (0 when none)
    height = torch.gather(ro.wheel_bottom, 0, first.unsqueeze(0)).squeeze(0)
    return torch.where(reach.any(0), height, torch.zeros_like(height))


def table_success(ro: Rollout, table_height: float) -> torch.Tensor:
    """Both tyres cleared the face and ended on the table top (within 5 cm), the bike upright (30 deg)."""
    bottom, x = ro.wheel_bottom[-1], ro.wheel_x[-1]
    cleared = (tyre_crossing_heights(ro) >= table_height - 0.02).all(1)
    on_top = ((bottom - table_height).abs() < 0.05).all(1) & (x > ro.table_face + 0.05).all(1)
    return cleared & on_top & (ro.upright[-1] > math.cos(math.radians(30.0)))


def table_scores(ro: Rollout, table_height: float) -> torch.Tensor:
    """Clearing the face with both tyres first (the lower crossing height), then landing on the top upright.

    The landing terms (tyres near the top past the face, uprightness at the end) count in proportion to
    the clearance, so staying on the ground upright scores nothing; success adds 2.
    """
    cleared = (tyre_crossing_heights(ro) / table_height).clamp(max=1.0).min(1).values
    near = 1.0 - (ro.wheel_bottom[-1] - table_height).abs().clamp(max=table_height) / table_height  # (N, 2)
    past = (ro.wheel_x[-1] > ro.table_face).float()
    landing = (near * past).mean(1) + ro.upright[-1].clamp(min=0.0)
    return 2.0 * cleared + cleared * landing + 2.0 * table_success(ro, table_height).float()


def level_clearance(ro: Rollout) -> torch.Tensor:
    """Highest height ``(N,)`` that both tyres reach at once while the bike is within ``LEVEL_TILT`` of upright."""
    level = ro.upright > math.cos(LEVEL_TILT)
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
        "upright_at_apex": float(ro.upright[int(com.argmax()), world]),
        "level_clearance": float(level_clearance(ro)[world]),
        "profile": {k: round(float(v[world]), 3) for k, v in ro.extra.items()},
    }
    if scenario.table_height > 0.0:
        out["on_table"] = float(table_success(ro, scenario.table_height)[world])
        out["crossing_heights"] = [round(float(v), 3) for v in tyre_crossing_heights(ro)[world]]
        out["final_tyre_heights"] = [round(float(v), 3) for v in ro.wheel_bottom[-1, world]]
    return out
