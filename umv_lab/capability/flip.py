"""Front-flip feasibility on the simulator, before any training: open-loop flips of the locked robot (box head).

A batched cross-entropy search (``cem.py``) over open-loop setpoint profiles, all worlds in one ``Simulation`` on
the flip task's PD gains (Table S2, imitation column; nominal physics). Every world starts rolling at the
approach speed (searched in :data:`SPEED_RANGE`, or fixed by ``speed=``) with the neck and head crouched; from a
searched start time, ``KNOTS`` segments of searched length each set a neck, head and rear-wheel speed setpoint; the
last one is held to the end. Head and neck setpoints reach :data:`PAST_STOP` rad past the joint stops (the PD law
asks for full torque; the motor model decides what the robot gets).

Pitch is counted nose-down positive (the sign of ``motion/flip.py``'s reference), unwrapped across +-pi
(:func:`unwrap_pitch`). Flight: every sensed body free of contact for at least :data:`MIN_FLIGHT_S`; landing: the
first contact after it. Landed upright: 1 s after landing, projected gravity z below :data:`UPRIGHT_GZ` on both
wheels, head and bike never on the ground from take-off on, and a full turn (within :data:`TURN_TOLERANCE` of
2 pi). Score: the rotation up to the landing (in units of pi, capped just past a full turn) plus the flight time
plus 3 for an upright flip landing (with ``flight=<s>``, flight past ``s`` costs instead: a hardware-like flip).

With ``limits=<task>`` a profile that sets off one of that task's terminations on the robot's own state
(``task_limits.py``: joint ranges, motor effort, joint power, tyre impact, body contact) before the check loses
:data:`LIMIT_COST`. With ``starts=<task>`` the robots start with the joints of that task's RSI start "from scratch"
(Table S8(C), ``joint_pos_absolute``) instead of at 0, and with ``repeats=M`` each profile rolls out from M such
starts (the first at the middle of the ranges, the others drawn once, the same for every profile) and scores their
mean: a flip that holds over the task's start states, not one start's.

With ``table=<h>`` the robot starts on a table ``h`` high whose edge it reaches 0.6 s after the start (a flip off
the table onto the ground below).

``python -m umv_lab.capability.flip [population=128] [iterations=15] [speed=0] [table=0] [flight=0]
[limits=<task>] [starts=<task>] [repeats=1] [out=<file.json>] [reference=<file.npz>]`` (``reference``: the best
flip as a reference motion, ``flip_reference.py``)
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass
from typing import Any

import torch

from umv_lab.capability.cli import print_json
from umv_lab.cli.options import Command, Option
from umv_lab.errors import ConfigError
from umv_lab.robot import params as robot_params
from umv_lab.utils.math import quat_rotate_inverse, wrap_to_pi

KNOTS = 4
SEGMENT_S = (0.04, 0.3)  # s: range of each knot's length
START_S = (0.2, 0.8)  # s: range of the profile's start, rolling before it
SPEED_RANGE = (0.5, 4.0)  # m/s: approach speed when searched (the reference: 2 m/s)
PAST_STOP = 2.5  # rad: head/neck setpoints range this far beyond each stop
WHEEL_LIMIT = robot_params.joint_params("locked")["q_w"].velocity_limit  # rad/s: wheel speed setpoint range
SECONDS = 3.4  # s: rollout length
CHECK_S = 1.0  # s after landing: when the landing is judged
MIN_FLIGHT_S = 0.1  # s: a shorter time without contact is a bounce
UPRIGHT_GZ = -0.9  # projected gravity z below this: upright
TURN_TOLERANCE = 0.5  # rad: a landed flip has turned 2 pi within this
CONTACT_N = 5.0  # N: a body in contact
LIMIT_COST = 3.0  # score lost by a profile that passes one of the task's limits (``limits=<task>``) before the check
TABLE_LEAD_S = 0.6  # s: the table's edge is this far ahead at the approach speed
JOINTS = robot_params.joint_params("locked")


def pitch_of(quat: torch.Tensor) -> torch.Tensor:
    """Pitch ``(...,)`` [rad, nose-down positive, in (-pi, pi]] of base quaternions ``(..., 4)`` (x, y, z, w), from
    the projected gravity (as ``jumps.bike_pitch``)."""
    g = quat_rotate_inverse(quat, torch.tensor([0.0, 0.0, -1.0], device=quat.device).expand_as(quat[..., :3]))
    return torch.atan2(g[..., 0], -g[..., 2])


def unwrap_pitch(previous: torch.Tensor, current: torch.Tensor, total: torch.Tensor) -> torch.Tensor:
    """``total`` pitch rotation plus the step from ``previous`` to ``current`` pitch, taken the short way round (a
    step of less than pi per sample: 50 Hz covers 150 rad/s)."""
    return total + wrap_to_pi(current - previous)


def total_rotation(quats: torch.Tensor) -> torch.Tensor:
    """Unwrapped pitch rotation ``(N,)`` [rad] over a sequence of base quaternions ``(T, N, 4)``."""
    pitch = pitch_of(quats)
    total = torch.zeros_like(pitch[0])
    for k in range(1, len(pitch)):
        total = unwrap_pitch(pitch[k - 1], pitch[k], total)
    return total


def _ranges(speed: float) -> list[tuple[str, float, float]]:
    """(name, low, high) of each profile entry."""
    n, h = JOINTS["q_n"], JOINTS["q_h"]
    rows = [("speed", *(SPEED_RANGE if speed <= 0.0 else (speed, speed))), ("start", *START_S)]
    for k in range(KNOTS):
        rows += [
            (f"seconds{k}", *SEGMENT_S),
            (f"neck{k}", n.lower - PAST_STOP, n.upper + PAST_STOP),
            (f"head{k}", h.lower - PAST_STOP, h.upper + PAST_STOP),
            (f"wheel{k}", -WHEEL_LIMIT, WHEEL_LIMIT),
        ]
    return rows


def decode(params: torch.Tensor, speed: float = 0.0) -> dict[str, torch.Tensor]:
    """Physical values ``(N,)`` of each entry of profiles ``(N, dim)`` in [-1, 1]."""
    rows = _ranges(speed)
    if params.shape[-1] != len(rows):
        raise ConfigError(
            f"flip profiles have {len(rows)} entries ({', '.join(r[0] for r in rows)}), got {params.shape[-1]}"
        )
    return {name: lo + (params[:, i] + 1.0) * 0.5 * (hi - lo) for i, (name, lo, hi) in enumerate(rows)}


def encode(values: dict[str, float], speed: float = 0.0) -> torch.Tensor:
    """The profile ``(dim,)`` in [-1, 1] of physical ``values`` (``decode``'s inverse; an entry not given: the low end
    of its range)."""
    out = [2.0 * (values.get(n, lo) - lo) / (hi - lo) - 1.0 if hi > lo else 0.0 for n, lo, hi in _ranges(speed)]
    return torch.tensor(out).clamp(-1.0, 1.0)


def knot_setpoints(p: dict[str, torch.Tensor], t: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Neck and head position [rad] and rear-wheel speed [rad/s] setpoints ``(N,)`` of decoded profiles ``p`` at
    time ``t`` [s] after the start: rolling at the approach speed with the joints at 0 until ``start``, then knot
    ``k`` from the end of knot ``k - 1``, the last one held."""
    neck = head = torch.zeros_like(p["speed"])
    wheel = p["speed"] / robot_params.UMV.wheel_radius
    end = p["start"]
    for k in range(KNOTS):
        on = t > end
        neck = torch.where(on, p[f"neck{k}"], neck)
        head = torch.where(on, p[f"head{k}"], head)
        wheel = torch.where(on, p[f"wheel{k}"], wheel)
        end = end + p[f"seconds{k}"]
    return neck, head, wheel


def rsi_events(cfg: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The ``reference_state_init`` events of a composed task configuration, by name."""
    events = cfg["env"].get("events") or {}
    return {name: term for name, term in events.items() if term.get("func") == "reference_state_init"}


def start_joints(task: str, joint_names: tuple[str, ...], num_envs: int, repeats: int = 1) -> torch.Tensor:
    """Start joint positions ``(num_envs, J)``: 0, or with a ``task`` the draws of its RSI start "from scratch"
    (``joint_pos_absolute``): world ``w`` takes start ``w % repeats``, start 0 the middle of every range, the others
    uniform draws (seeded: the same for every call)."""
    out = torch.zeros(num_envs, len(joint_names))
    if not task:
        return out
    from umv_lab.config.loader import compose_task

    rsi = [term.get("params") or {} for term in rsi_events(compose_task(task)).values()]
    if not rsi or not rsi[0].get("joint_pos_absolute"):
        raise ConfigError(f"flip probe: task {task} has no RSI start joints (reference_state_init joint_pos_absolute)")
    ranges = rsi[0]["joint_pos_absolute"]
    gen = torch.Generator().manual_seed(0)
    draws = torch.rand(max(repeats - 1, 0), len(joint_names), generator=gen)
    u = torch.cat([torch.full((1, len(joint_names)), 0.5), draws])
    for j, (lo, hi) in ranges.items():
        k = joint_names.index(j)
        out[:, k] = (lo + u[:, k] * (hi - lo))[torch.arange(num_envs) % repeats]
    return out


class FlipRig:
    """``num_envs`` worlds of the locked robot (box head, imitation PD gains) for open-loop flips; ``limits``: a task
    whose state terminations are scored, ``starts``: a task whose RSI start joints the worlds take, ``repeats`` of
    them per profile (module doc)."""

    def __init__(
        self,
        num_envs: int,
        device: str = "cpu",
        table: float = 0.0,
        log: bool = False,
        limits: str = "",
        starts: str = "",
        repeats: int = 1,
    ) -> None:
        from umv_lab.capability.task_limits import TaskLimits
        from umv_lab.sim.config import SimCfg
        from umv_lab.sim.simulation import Simulation

        if table < 0.0:
            raise ConfigError(f"flip probe: table must be >= 0 m (0: flat ground), got {table}")
        if num_envs % repeats:
            raise ConfigError(f"flip probe: {num_envs} worlds do not hold {repeats} starts per profile")
        cfg = SimCfg(num_envs=num_envs, device=device, formulation="imitation", head="box", num_obstacles=1)
        self.sim = Simulation(cfg, log=log)
        self.num_envs, self.table, self.dev = num_envs, table, self.sim.torch_device
        act = self.sim.actuator
        self._col = {j: act.joint_names.index(j) for j in act.joint_names}
        c = self.sim.contacts
        self._wheels = torch.tensor([c.column("front_wheel"), c.column("rear_wheel")], device=self.dev)
        self._body = torch.tensor([c.column("bike"), c.column("head")], device=self.dev)
        self.repeats = repeats
        self.limits = TaskLimits(self.sim, limits) if limits else None  # a task's state terminations, kept inside
        self.start_joints = start_joints(starts, tuple(self.sim.robot.joint_names), num_envs, repeats).to(self.dev)

    def place(self, speed: torch.Tensor) -> None:
        """Every world rolling at ``speed (N,)`` m/s, crouched; on the table (edge ``TABLE_LEAD_S`` ahead) if any."""
        n, sim, umv = self.num_envs, self.sim, robot_params.UMV
        everyone = torch.ones(n, dtype=torch.bool, device=self.dev)
        center = torch.zeros(n, 1, 3, device=self.dev)
        half = torch.full((n, 1, 3), 0.5, device=self.dev)
        if self.table > 0.0:
            edge = umv.wheelbase + umv.wheel_radius + speed * TABLE_LEAD_S  # front tyre's front reaches it then
            center[:, 0, 0], center[:, 0, 2] = edge - 2.0, (self.table - 0.5) / 2.0  # 4 m long, down to z = -0.5
            half[:, 0, 0], half[:, 0, 1], half[:, 0, 2] = 2.0, 1.0, (self.table + 0.5) / 2.0
        else:
            center[:, 0, 2] = -20.0  # buried
        sim.obstacles.set_boxes(everyone, center, half)
        pos = torch.zeros(n, 3, device=self.dev)
        pos[:, 2] = umv.spawn_height + self.table
        quat = torch.tensor([0.0, 0.0, 0.0, 1.0], device=self.dev).expand(n, 4)
        vel = torch.zeros(n, 3, device=self.dev)
        vel[:, 0] = speed
        joint_vel = torch.zeros(n, len(sim.robot.joint_names), device=self.dev)
        for j in ("q_w", "q_f"):
            joint_vel[:, sim.robot.joint_index(j)] = speed / umv.wheel_radius
        sim.reset_envs(everyone, pos, quat, root_lin_vel=vel, joint_pos=self.start_joints, joint_vel=joint_vel)

    def state(self, world: int) -> dict[str, torch.Tensor]:
        """World ``world``'s root (origin position, orientation, COM velocity, angular velocity: world frame) and
        joint positions and velocities (``sim.robot.joint_names``), copied."""
        r = self.sim.robot
        return {
            "pos": r.root_pos[world].clone(),
            "quat": r.root_quat[world].clone(),
            "lin_vel_com": r.root_lin_vel_w[world].clone(),
            "ang_vel": r.root_ang_vel_w[world].clone(),
            "joint_pos": r.joint_pos[world].clone(),
            "joint_vel": r.joint_vel[world].clone(),
        }

    def rollout(
        self,
        params: torch.Tensor,
        speed: float = 0.0,
        trace: list | None = None,
        max_flight: float = 0.0,
        frames: list | None = None,
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Run profiles ``params (N, dim)`` in [-1, 1]; scores ``(N,)`` and per-world figures (``trace``: world 0's
        time, rotation, pitch rate, CoM height, phase and contact forces per step are appended to it; ``frames``:
        world 0's :meth:`state` at the start and after every step; ``max_flight`` > 0: flight time past it costs 3
        per s instead of scoring)."""
        sim, r, act, c = self.sim, self.sim.robot, self.sim.actuator, self.sim.contacts
        n, dt = self.num_envs, sim.step_dt
        p = decode(params.to(self.dev), speed)
        self.place(p["speed"])
        pos = torch.zeros(n, len(act.joint_names), device=self.dev)
        vel = torch.zeros_like(pos)
        zeros = torch.zeros(n, device=self.dev)
        f = {
            k: zeros.clone()
            for k in ("rotation", "rate", "elec", "mech", "apex", "flight", "check_gz", "check_rot", "impact")
        }
        f["start_z"] = sim.whole_body.com(r.body_q)[:, 2].clone()
        f["apex"] = f["start_z"].clone()
        phase = torch.zeros(n, dtype=torch.long, device=self.dev)  # 0 ground, 1 flight, 2 landed, 3 judged
        off_at = torch.full((n,), math.inf, device=self.dev)  # s: the latest loss of every contact
        land_at = torch.full((n,), math.inf, device=self.dev)
        take_off = torch.zeros(n, device=self.dev)
        upright = torch.zeros(n, dtype=torch.bool, device=self.dev)
        touched = torch.zeros(n, dtype=torch.bool, device=self.dev)  # head or bike on the ground after take-off
        violated = torch.zeros(n, len(self.limits.names) if self.limits else 0, dtype=torch.bool, device=self.dev)
        pitch = pitch_of(r.root_quat)
        total = zeros.clone()
        if frames is not None:
            frames.append(self.state(0))
        for s in range(round(SECONDS / dt)):
            t = (s + 1) * dt
            neck, head, wheel = knot_setpoints(p, t)
            pos[:, self._col["q_n"]], pos[:, self._col["q_h"]] = neck, head
            vel[:, self._col["q_w"]] = wheel
            sim.set_joint_targets(pos, vel)
            sim.step()
            now = pitch_of(r.root_quat)
            total = unwrap_pitch(pitch, now, total)
            pitch = now
            free = c.peak.amax(1) <= CONTACT_N
            off_at = torch.where(free & torch.isinf(off_at), t, torch.where(free, off_at, math.inf))
            flying = (phase == 0) & free & (t - off_at >= MIN_FLIGHT_S - 1e-6)
            take_off = torch.where(flying, off_at, take_off)
            phase = torch.where(flying, 1, phase)
            landed = (phase == 1) & ~free
            land_at = torch.where(landed, t, land_at)
            f["flight"] = torch.where(landed, t - take_off, f["flight"])
            f["rotation"] = torch.where(landed, total, f["rotation"])
            phase = torch.where(landed, 2, phase)
            pre_landing = phase <= 1
            f["rate"] = torch.where(pre_landing, torch.maximum(f["rate"], r.root_ang_vel_b[:, 1]), f["rate"])
            com_z = sim.whole_body.com(r.body_q)[:, 2]
            f["apex"] = torch.where(phase == 1, torch.maximum(f["apex"], com_z), f["apex"])
            f["elec"] = torch.where(pre_landing, torch.maximum(f["elec"], act.peak_power), f["elec"])
            f["mech"] = torch.where(pre_landing, torch.maximum(f["mech"], act.mechanical_power), f["mech"])
            impact = c.peak[:, self._wheels].amax(1)
            f["impact"] = torch.where(phase == 2, torch.maximum(f["impact"], impact), f["impact"])
            judge = (phase == 2) & (t >= land_at + CHECK_S - 1e-6)
            wheels_down = (c.peak[:, self._wheels] > CONTACT_N).all(1) & (c.peak[:, self._body] <= CONTACT_N).all(1)
            up = (r.projected_gravity[:, 2] < UPRIGHT_GZ) & wheels_down
            touched |= (phase >= 1) & (phase <= 2) & (c.peak[:, self._body] > CONTACT_N).any(1)
            upright = torch.where(judge, up, upright)
            f["check_gz"] = torch.where(judge, r.projected_gravity[:, 2], f["check_gz"])
            f["check_rot"] = torch.where(judge, total, f["check_rot"])
            phase = torch.where(judge, 3, phase)
            if self.limits is not None:
                violated |= self.limits() & (phase < 3).unsqueeze(1)  # up to the check
            if frames is not None:
                frames.append(self.state(0))
            if trace is not None:
                row = (t, total[0], r.root_ang_vel_b[0, 1], com_z[0], phase[0], *c.peak[0])
                trace.append([round(float(v), 3) for v in row])
        unlanded = phase <= 1  # still on the ground or in the air at the end: the rotation so far
        f["rotation"] = torch.where(unlanded, total, f["rotation"])
        f["flight"] = torch.where(phase == 1, SECONDS - take_off, f["flight"])
        f["touched"] = touched
        f["land_at"] = land_at
        f["flip_landed"] = upright & ~touched & ((f["check_rot"] - 2.0 * math.pi).abs() < TURN_TOLERANCE)
        f["apex"] = f["apex"] - f["start_z"]
        f["end_rotation"] = total
        cap = 2.0 * math.pi + TURN_TOLERANCE
        air = (
            f["flight"]
            if max_flight <= 0.0
            else f["flight"].clamp(max=max_flight) - 3.0 * (f["flight"] - max_flight).clamp(min=0.0)
        )
        score = f["rotation"].clamp(min=-cap, max=cap) / math.pi + air + 3.0 * f["flip_landed"].float()
        score = score - LIMIT_COST * violated.any(1).float()
        f["violated"] = violated
        broken = ~torch.isfinite(score) | sim.nonfinite_envs()
        score = torch.where(broken, torch.full_like(score, -10.0), score)
        return score, {**f, **p, "broken": broken}


@dataclass
class FlipResult:
    """The best open-loop flip found and its figures."""

    score: float
    rotation_at_landing: float  # rad, nose-down positive (2 pi: a full front flip)
    rotation_at_check: float  # rad, 1 s after landing
    peak_pitch_rate: float  # rad/s, body y, up to the landing
    apex_com_rise: float  # m: CoM apex in flight above its start
    flight_time: float  # s
    peak_electrical_kw: float  # up to the landing
    peak_mechanical_kw: float
    landing_impact_n: float  # N: peak tyre contact force from the landing to the check
    check_g_z: float  # projected gravity z 1 s after landing
    landed_upright: bool  # a full turn, upright on both wheels 1 s after landing, head and bike never down
    head_or_bike_touched: bool  # from take-off to the check
    limits_passed: list[str]  # with ``limits=<task>``: that task's state terminations the flip set off (start 0)
    starts_landed: float  # the fraction of the rig's starts from which it landed upright inside the limits
    profile: dict[str, float]  # the best profile's physical values
    seconds: float  # wall time of the search
    evaluations: int  # profiles rolled out (each from ``repeats`` starts)
    params: list[float]  # the best profile in the search's [-1, 1] coordinates (``rollout`` replays it exactly)


def probe(
    population: int = 128,
    iterations: int = 15,
    speed: float = 0.0,
    table: float = 0.0,
    seed: int = 0,
    rig: FlipRig | None = None,
    max_flight: float = 0.0,
) -> FlipResult:
    """Search open-loop flips (module doc); the best one, rolled out again for its figures (those of the rig's
    start 0). ``population`` profiles per iteration: ``population * rig.repeats`` worlds."""
    from umv_lab.capability.cem import cross_entropy_search

    rig = rig or FlipRig(population, table=table)
    m = rig.repeats
    t0 = time.perf_counter()

    def log(it: int, best: torch.Tensor) -> None:
        print(f"  iteration {it}: best score {best.item():.3f} ({time.perf_counter() - t0:.0f} s)", flush=True)

    def mean_score(x: torch.Tensor) -> torch.Tensor:
        return rig.rollout(x.repeat_interleave(m, 0), speed, max_flight=max_flight)[0].view(-1, m).mean(1)

    profiles = rig.num_envs // m
    res = cross_entropy_search(
        mean_score,
        designs=1,
        dim=len(_ranges(speed)),
        population=profiles,
        iterations=iterations,
        elites=max(2, profiles // 16),
        init_std=0.7,
        seed=seed,
        device=rig.dev,
        log=log,
    )
    seconds = time.perf_counter() - t0
    best = res.best_params[0]
    score, f = rig.rollout(best.expand(rig.num_envs, -1).contiguous(), speed, max_flight=max_flight)
    clean = f["flip_landed"][:m] & ~f["violated"][:m].any(1)
    return FlipResult(
        score=float(score[0]),
        rotation_at_landing=float(f["rotation"][0]),
        rotation_at_check=float(f["check_rot"][0]),
        peak_pitch_rate=float(f["rate"][0]),
        apex_com_rise=float(f["apex"][0]),
        flight_time=float(f["flight"][0]),
        peak_electrical_kw=float(f["elec"][0]) / 1e3,
        peak_mechanical_kw=float(f["mech"][0]) / 1e3,
        landing_impact_n=float(f["impact"][0]),
        check_g_z=float(f["check_gz"][0]),
        landed_upright=bool(f["flip_landed"][0]),
        head_or_bike_touched=bool(f["touched"][0]),
        limits_passed=[name for name, hit in zip(rig.limits.names, f["violated"][0].tolist()) if hit]
        if rig.limits
        else [],
        starts_landed=float(clean.float().mean()),
        profile={name: round(float(f[name][0]), 3) for name, _, _ in _ranges(speed)},
        seconds=seconds,
        evaluations=profiles * iterations,
        params=best.tolist(),
    )


OPTIONS = Command(
    "flip probe",
    (
        Option("population", "int", 128, "worlds of the search", positive=True),
        Option("iterations", "int", 15, "search iterations", positive=True),
        Option("speed", "float", 0.0, "approach speed [m/s]; 0: searched over 0.5-4"),
        Option("table", "float", 0.0, "take off from a table this high [m]; 0: flat ground"),
        Option("flight", "float", 0.0, "longest flight time that scores [s]; 0: no limit"),
        Option("limits", default="", help="a task whose state terminations the flip must not set off (e.g. flip)"),
        Option("starts", default="", help="a task whose RSI start joints the robots take (e.g. flip)"),
        Option("repeats", "int", 1, "start states per profile (with starts=)", positive=True),
        Option("out", help="also write the best flip's figures to this JSON file"),
        Option("reference", help="also write the best flip as a reference motion (.npz, flat ground only)"),
    ),
    usage="[name=value ...]",
    program="python -m umv_lab.capability.flip",
)


OPTIONS_ZERO = {"speed": "searched", "table": "flat ground", "flight": "no limit"}  # what 0 means


def main(argv: list[str]) -> int:
    """Print the best open-loop flip found (options: :data:`OPTIONS`)."""
    opts = OPTIONS.parse_or_usage(argv)
    if opts is None:
        return 2
    for name, unit in (("speed", "m/s"), ("table", "m"), ("flight", "s")):
        if opts[name] < 0.0:
            print(
                f"flip probe: {name} must be >= 0 {unit} (0: {OPTIONS_ZERO[name]}), got {opts[name]}", file=sys.stderr
            )
            return 2
    if opts["reference"] and opts["table"] > 0.0:
        print("flip probe: reference= needs flat ground (table=0)", file=sys.stderr)
        return 2
    if opts["repeats"] > 1 and not opts["starts"]:
        print("flip probe: repeats= needs starts=<task> (without it every start is the same)", file=sys.stderr)
        return 2
    try:
        rig = FlipRig(
            opts["population"] * opts["repeats"],
            table=opts["table"],
            limits=opts["limits"],
            starts=opts["starts"],
            repeats=opts["repeats"],
        )
    except ConfigError as e:
        print(f"flip probe: {e}", file=sys.stderr)
        return 2
    result = probe(iterations=opts["iterations"], speed=opts["speed"], rig=rig, max_flight=opts["flight"])
    print_json(asdict(result), opts["out"])
    if opts["reference"]:
        from umv_lab.capability.flip_reference import record_flip

        motion = record_flip(rig, torch.tensor(result.params), opts["speed"], opts["flight"])
        print(f"reference: {motion.save(opts['reference'])} ({motion.summary()})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
