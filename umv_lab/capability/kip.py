"""Kip feasibility on the simulator, before any training: the inverted start pose at rest, and open-loop kips.

``settle``: reset the kip_up task's worlds, hold zero actions and report what the robot rests on.
``probe``: a cross-entropy search (``cem.py``) over open-loop setpoint profiles from the inverted start: ``KNOTS``
segments of ``SEGMENT_S`` each, a neck, head and rear-wheel setpoint per segment, then the last one held for
``SETTLE_S``. Head and neck setpoints reach ``FULL_EFFORT`` rad past zero, far beyond the joint stops, so the
PD law asks for full torque and the motor model decides what the robot gets (as a policy's actions would).
Score (kip up): the base's height rise, plus 2 when the robot ends upright on both wheels with the head off the
ground. With ``task=kip_down`` the same search starts upright on the wheels and scores the kip down: 2 when it ends
at rest upside down on the head with both wheels free (the ``suite=kip`` verdict), plus the base's projected gravity z.

With ``rules=true`` every termination of the task is on at its final threshold and a world that breaks one fails.

``python -m umv_lab.capability.kip [task=kip_up|kip_down] [population=64] [iterations=12] [rules=false]
[out=<file.json>] [record=<states.npz>] [audit=false]`` (2-core CPU: under a minute per 12 iterations of 64).
``record`` keeps the states along the best kip, which ``recorded_state_init`` starts episodes from; ``audit=true``
prints the task's per-term returns of resting in the start pose and of that kip (``reward_audit``).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from typing import Any

import torch

from umv_lab.capability.cli import print_json
from umv_lab.cli.options import Command, Option
from umv_lab.envs.start_states import StartStates

KNOTS = 6
SEGMENT_S = 0.15  # s per knot: the whole profile spans 0.9 s (hardware kip up: about 0.8 s [P orchestrator])
HOLD_S = 0.2  # s at rest on the head before the profile starts
SETTLE_S = 1.0  # s with the last knot held
FULL_EFFORT = 4.5  # rad: |setpoint| of head and neck at the ends of the search range (action 3 x scale 1.5)
WHEEL_SPEED = 15.0  # rad/s: rear-wheel speed setpoint range (action 1 x scale 15)
GOALS = {"kip_up": "upright", "kip_down": "inverted"}  # the task's goal pose (``umv_lab.eval.kip``)


def kip_env(
    num_envs: int, task: str = "kip_up", randomise: bool = False, rules: bool = False, log: bool = False
) -> Any:
    """The task's env on the CPU with every termination off (the probe watches the physics) or, with ``rules``,
    every one on at its final threshold (a world that breaks one fails); unless ``randomise``, nominal physics
    (no Table S8(A) events, no pushes)."""
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import build_env

    cfg = compose_task(task)
    if not randomise:
        cfg["env"]["events"] = {"reset_state": cfg["env"]["events"]["reset_state"]}
    cfg["env"]["curriculum"] = {}
    env = build_env(cfg, [f"env.num_envs={num_envs}", "sim.device=cpu"], log=log)
    for name in env.termination_manager.names:
        env.termination_manager.set_enabled(name, rules and name != "time_out")
    env.max_episode_length = 10**9
    env.reset()
    return env


def _state(env: Any) -> dict[str, torch.Tensor]:
    """Per-world root height, base g_z, head and wheel contact forces."""
    c = env.sim.contacts
    return {
        "root_z": env.robot.root_pos[:, 2].clone(),
        "g_z": env.robot.projected_gravity[:, 2].clone(),
        "head_force": c.peak[:, c.column("head")].clone(),
        "front_wheel_force": c.peak[:, c.column("front_wheel")].clone(),
        "rear_wheel_force": c.peak[:, c.column("rear_wheel")].clone(),
        "bike_force": c.peak[:, c.column("bike")].clone(),
    }


def settle(seconds: float = 2.0, task: str = "kip_up", num_envs: int = 4) -> dict[str, float]:
    """Reset to the task's start pose, hold zero actions for ``seconds``; world 0's state at the end."""
    env = kip_env(num_envs, task)
    start = env.robot.root_pos[0, 2].item()
    head = env.robot.body_index("head")
    action = torch.zeros(num_envs, env.action_manager.action_dim)
    for _ in range(round(seconds / env.step_dt)):
        env.step(action)
    s = {k: float(v[0]) for k, v in _state(env).items()}
    s["root_z_at_reset"] = start
    s["head_origin_z"] = float(env.robot.body_pos[0, head, 2])
    return s


@dataclass
class ProbeResult:
    """The best open-loop kip found: its score, rise of the base, final pose and peaks."""

    score: float
    rise: float  # m: peak root height minus the start's
    peak_root_z: float  # m
    start_root_z: float  # m
    goal: str  # the task's goal pose: upright (kip up) or inverted (kip down)
    reached: bool  # ends in it as ``suite=kip`` judges (and, with rules, nothing terminated)
    terminated_by: list[str]  # with rules: the terminations the best profile broke
    final_g_z: float
    final_forces: dict[str, float]
    peak_ang_vel: float  # rad/s: base angular speed
    peak_mech_power: float  # W: sum of joint torque x speed (latest substep of each policy step)
    peak_elec_power: float  # W: from the battery, over the substeps
    peak_effort_ratio: float  # max |tau_cmd| / tau_limit (the envelope at the current speed)
    peak_command_stall_ratio: float  # max |tau_cmd| / stall torque (current-limited, speed-independent)
    peak_torque_ratio: dict[str, float]  # max |tau| / stall torque of q_h, q_n
    peak_motor_speed_ratio: float  # max motor speed / no-load speed
    profile: list[float]  # the knots: (neck, head, wheel) setpoints per segment
    seconds: float  # wall time of the search
    evaluations: int


def rollout(
    env: Any, params: torch.Tensor, trace: list | None = None, goal: str = "upright"
) -> tuple[torch.Tensor, dict[str, Any]]:
    """Run profiles ``params (N, 3 * KNOTS)`` in [-1, 1] from the start pose; scores ``(N,)`` and per-world records
    (``reached``: the ``goal`` pose of ``suite=kip`` at the end). With ``trace`` (a list), world 0's state after each
    step from the profile's start on is appended to it."""
    from umv_lab.eval.kip import goal_reached
    from umv_lab.mdp.pose import no_load_speed

    n = env.num_envs
    env.reset()
    robot, act = env.robot, env.sim.actuator
    cols = {j: act.joint_names.index(j) for j in ("q_s", "q_w", "q_h", "q_n")}
    actions = profile_actions(env, params)
    hold, seg, tail = (round(s / env.step_dt) for s in (HOLD_S, SEGMENT_S, SETTLE_S))
    start_z = robot.root_pos[:, 2].clone()
    peak_z = start_z.clone()
    rec = {k: torch.zeros(n) for k in ("ang_vel", "mech", "elec", "effort", "command_stall", "speed")}
    rec["torque"] = torch.zeros(n, 2)
    failed = torch.zeros(n, dtype=torch.bool)
    ended_by = torch.zeros(n, len(env.termination_manager.names), dtype=torch.bool)
    tq = torch.tensor([cols["q_h"], cols["q_n"]])
    zero = torch.zeros(n, 4)
    plan = [zero] * hold + [actions[:, k] for k in range(KNOTS) for _ in range(seg)] + [actions[:, -1]] * tail
    for step, a in enumerate(plan):
        _, _, dones, _ = env.step(a)
        if trace is not None and step >= hold:
            trace.append(StartStates.capture(env, torch.arange(n) == 0))
        ended_by |= env.termination_manager.table & (dones & ~failed).unsqueeze(1)
        failed |= dones
        peak_z = torch.maximum(peak_z, robot.root_pos[:, 2])
        rec["ang_vel"] = torch.maximum(rec["ang_vel"], torch.linalg.vector_norm(robot.root_ang_vel_w, dim=1))
        rec["mech"] = torch.maximum(rec["mech"], act.mechanical_power)
        rec["elec"] = torch.maximum(rec["elec"], act.peak_power)
        rec["effort"] = torch.maximum(rec["effort"], (act.tau_cmd.abs() / act.tau_limit.clamp(min=1e-6)).amax(1))
        rec["command_stall"] = torch.maximum(rec["command_stall"], (act.tau_cmd.abs() / act.stall_torque).amax(1))
        rec["speed"] = torch.maximum(rec["speed"], (act.motor_speed.abs() / no_load_speed(env)).amax(1))
        rec["torque"] = torch.maximum(rec["torque"], act.tau[:, tq].abs() / act.stall_torque[tq])
    s = _state(env)
    rise = peak_z - start_z
    reached = goal_reached(env, goal, failed)
    if goal == "upright":
        score = rise.clamp(max=1.5) + 2.0 * reached.float() - 0.5 * s["g_z"] - 3.0 * failed.float()
    else:
        score = 2.0 * reached.float() + s["g_z"] - 3.0 * failed.float()
    return score, {
        "failed": failed,
        "ended_by": ended_by,
        "rise": rise,
        "peak_z": peak_z,
        "start_z": start_z,
        "reached": reached,
        "final": s,
        **rec,
    }


def profile_actions(env: Any, params: torch.Tensor) -> torch.Tensor:
    """The raw actions ``(N, KNOTS, A)`` whose setpoints are the profiles ``params (N, 3 * KNOTS)`` in [-1, 1]: per
    knot a neck and a head setpoint up to ``FULL_EFFORT`` rad and a rear-wheel speed up to ``WHEEL_SPEED``."""
    names = env.sim.actuator.joint_names
    knots = params.view(-1, KNOTS, 3)
    setpoints = torch.zeros(knots.shape[0], KNOTS, len(names))
    for c, (joint, full) in enumerate((("q_n", FULL_EFFORT), ("q_h", FULL_EFFORT), ("q_w", WHEEL_SPEED))):
        setpoints[..., names.index(joint)] = knots[..., c] * full
    return setpoints / _scales(env)


def _save_trace(trace: list[StartStates], step_dt: float, path: str) -> None:
    """One state per policy step of the profile and its settle, the trigger taken at the profile's start."""
    states = StartStates(
        torch.cat([t.joint_q for t in trace]), torch.cat([t.joint_qd for t in trace]), trace[0].joint_names
    )
    states.save(path, time_since_trigger=[(i + 1) * step_dt for i in range(states.count)])
    print(f"wrote {states.count} states along the kip to {path}", flush=True)


def _scales(env: Any) -> torch.Tensor:
    """The action term's scales ``(A,)`` (Table S2(A), pose column)."""
    from umv_lab.robot import params as robot_params

    return torch.tensor([robot_params.ACTION_SCALES["pose"][j] for j in env.sim.actuator.joint_names])


def probe(
    task: str = "kip_up",
    population: int = 64,
    iterations: int = 12,
    elites: int = 8,
    seed: int = 0,
    rules: bool = False,
    record: str | None = None,
) -> ProbeResult:
    """Search open-loop kips from the ``task``'s start pose (kip up: on the head; kip down: on the wheels); the
    best one, rolled out again for its figures. With ``record``, the states of that rollout from the profile's start
    to its end are written to this ``.npz`` file (``StartStates``, with ``time_since_trigger``: the task's
    ``recorded_state_init`` starts episodes there)."""
    from umv_lab.capability.cem import cross_entropy_search

    if task not in GOALS:
        raise ValueError(f"kip probe: task must be one of {', '.join(GOALS)}, got '{task}'")
    goal = GOALS[task]
    env = kip_env(population, task, rules=rules)
    t0 = time.perf_counter()

    def log(it: int, best: torch.Tensor) -> None:
        print(f"  iteration {it}: best score {best.item():.3f} ({time.perf_counter() - t0:.0f} s)", flush=True)

    res = cross_entropy_search(
        lambda p: rollout(env, p, goal=goal)[0],
        designs=1,
        dim=3 * KNOTS,
        population=population,
        iterations=iterations,
        elites=min(elites, population),
        init_std=0.7,
        seed=seed,
        log=log,
    )
    seconds = time.perf_counter() - t0
    best = res.best_params[0]
    trace: list[StartStates] = []
    score, rec = rollout(env, best.expand(population, -1).contiguous(), trace, goal)
    if record:
        _save_trace(trace, env.step_dt, record)
    f = rec["final"]
    return ProbeResult(
        score=float(score[0]),
        rise=float(rec["rise"][0]),
        peak_root_z=float(rec["peak_z"][0]),
        start_root_z=float(rec["start_z"][0]),
        goal=goal,
        reached=bool(rec["reached"][0]),
        terminated_by=[m for m, e in zip(env.termination_manager.names, rec["ended_by"][0].tolist()) if e],
        final_g_z=float(f["g_z"][0]),
        final_forces={k: float(v[0]) for k, v in f.items() if k.endswith("_force")},
        peak_ang_vel=float(rec["ang_vel"][0]),
        peak_mech_power=float(rec["mech"][0]),
        peak_elec_power=float(rec["elec"][0]),
        peak_effort_ratio=float(rec["effort"][0]),
        peak_command_stall_ratio=float(rec["command_stall"][0]),
        peak_torque_ratio={"q_h": float(rec["torque"][0, 0]), "q_n": float(rec["torque"][0, 1])},
        peak_motor_speed_ratio=float(rec["speed"][0]),
        profile=[round(float(x), 4) for x in best],
        seconds=seconds,
        evaluations=population * iterations,
    )


def reward_audit(env: Any, profile: torch.Tensor, seconds: float = 5.0) -> dict[str, dict[str, float]]:
    """The task's per-term returns (weight x dt summed, mean over the worlds, nominal physics, terminations off)
    over ``seconds`` with the trigger at ``HOLD_S``, for zero actions (resting in the start pose), for the open-loop
    kip ``profile`` with its last knot held, and for that kip followed by zero setpoints."""
    n, steps = env.num_envs, round(seconds / env.step_dt)
    env.command_manager.term("stunt").set_trigger_range((HOLD_S, HOLD_S))
    for name in env.termination_manager.names:
        env.termination_manager.set_enabled(name, False)
    actions = profile_actions(env, profile)[0]
    hold, seg = round(HOLD_S / env.step_dt), round(SEGMENT_S / env.step_dt)
    zero = torch.zeros(n, actions.shape[1])

    def kip(t: int, then: torch.Tensor | None) -> torch.Tensor:
        if t < hold:
            return zero
        k = (t - hold) // seg
        if k >= KNOTS and then is not None:
            return then
        return actions[min(k, KNOTS - 1)].expand(n, -1)

    plans = {
        "zero_actions": lambda t: zero,
        "kip_last_knot_held": lambda t: kip(t, None),
        "kip_then_zero": lambda t: kip(t, zero),
    }
    rm, out = env.reward_manager, {}
    for label, plan in plans.items():
        env.reset()
        sums = torch.zeros(n, len(rm.names))
        for t in range(steps):
            env.step(plan(t))
            sums += rm.step_table
        means = sums.mean(0)
        out[label] = {"return": float(means.sum()), **{k: round(float(v), 3) for k, v in zip(rm.names, means)}}
    return out


OPTIONS = Command(
    "kip probe",
    (
        Option("task", "str", "kip_up", "kip_up (from the head) or kip_down (from the wheels)", choices=tuple(GOALS)),
        Option("population", "int", 64, "worlds of the search", positive=True),
        Option("iterations", "int", 12, "search iterations", positive=True),
        Option("rules", "bool", False, "every termination of the task on at its final threshold"),
        Option("out", help="also write the best kip's figures to this JSON file"),
        Option("record", help="write the states along the best kip to this .npz file (recorded_state_init)"),
        Option("audit", "bool", False, "also print the task's per-term returns of resting and of the best kip"),
    ),
    usage="[name=value ...]",
    program="python -m umv_lab.capability.kip",
)


def main(argv: list[str]) -> int:
    """Print the settled start pose and the best open-loop kip (options: :data:`OPTIONS`)."""
    opts = OPTIONS.parse_or_usage(argv)
    if opts is None:
        return 2
    task = opts["task"]
    print("start pose at rest (zero actions, 2 s):", json.dumps(settle(task=task), indent=1), flush=True)
    result = probe(task, opts["population"], opts["iterations"], rules=opts["rules"], record=opts["record"])
    print_json(asdict(result), opts["out"])
    if opts["audit"]:
        audit = reward_audit(kip_env(8, task), torch.tensor(result.profile))
        print("reward audit (5 s, trigger at 0.2 s):", json.dumps(audit, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
