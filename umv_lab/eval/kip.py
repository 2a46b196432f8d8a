"""Success rates of the pose-reaching kip policies (``umv eval suite=kip``; definitions in docs/kip_tasks.md).

Every world starts from the task's reset (its randomisation included), in evaluation mode (every termination on,
no pushes, no time-outs), with the stunt trigger fixed at ``trigger_s``. The verdict is taken once, at
``trigger_s + WINDOW_S + SETTLE_S`` (the orchestrator's 0.8 s plus a 1 s settle), on the state then, and a world
that terminated before that counts as a failure.

- kip up (goal ``upright``): both wheels in contact, the head not, base projected gravity z < -0.9, |v_x| < 0.3 m/s.
- kip down (goal ``inverted``): the head in contact, neither wheel, base projected gravity z > 0.7 (within ~45 deg of
  upside down), base speed < 0.3 m/s (at rest).

Also reported, over the episode up to the verdict (worlds still running): the peak base (root) height and the
peak mechanical motor power (sum of joint torque x speed at each policy step's last substep; the electrical peak
over all substeps beside it).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.envs.start_states import StartStates
from umv_lab.rl.policy import act

WINDOW_S = 0.8  # s: the orchestrator's time for a kip [P]
SETTLE_S = 1.0  # s: then the robot must rest in the goal pose
TRIGGER_S = 0.5  # s: the trigger fires this long after the reset (the start pose settled)
CONTACT_N = 5.0  # N: a body counts as in contact above this peak force (the rewards' eps)
UPRIGHT_GZ = -0.9  # base projected gravity z below this: upright
INVERTED_GZ = 0.7  # above this: upside down
MAX_SPEED = 0.3  # m/s
GOALS = ("upright", "inverted")


def kip_up_success(
    g_z: torch.Tensor, head_force: torch.Tensor, wheel_forces: torch.Tensor, v_x: torch.Tensor, failed: torch.Tensor
) -> torch.Tensor:
    """``(N,)`` bool: upright on both wheels (``wheel_forces (N, 2)``), the head off the ground, |v_x| < 0.3 m/s,
    no failure."""
    return (
        (g_z < UPRIGHT_GZ)
        & (wheel_forces > CONTACT_N).all(1)
        & (head_force <= CONTACT_N)
        & (v_x.abs() < MAX_SPEED)
        & ~failed
    )


def kip_down_success(
    g_z: torch.Tensor, head_force: torch.Tensor, wheel_forces: torch.Tensor, speed: torch.Tensor, failed: torch.Tensor
) -> torch.Tensor:
    """``(N,)`` bool: at rest upside down on the head, neither wheel on the ground, no failure."""
    return (
        (g_z > INVERTED_GZ)
        & (head_force > CONTACT_N)
        & (wheel_forces <= CONTACT_N).all(1)
        & (speed < MAX_SPEED)
        & ~failed
    )


def goal_reached(env: Any, goal: str, failed: torch.Tensor) -> torch.Tensor:
    """``(N,)`` bool: each world in the ``goal`` pose now (``upright``: :func:`kip_up_success`, ``inverted``:
    :func:`kip_down_success`), from its latest policy step's peak contact forces."""
    robot, contacts = env.robot, env.sim.contacts
    head = contacts.peak[:, contacts.column("head")]
    wheels = contacts.peak[:, [contacts.column("front_wheel"), contacts.column("rear_wheel")]]
    g_z = robot.projected_gravity[:, 2]
    if goal == "upright":
        return kip_up_success(g_z, head, wheels, robot.root_lin_vel_b[:, 0], failed)
    return kip_down_success(g_z, head, wheels, torch.linalg.vector_norm(robot.root_lin_vel_w, dim=1), failed)


def goal_of(cfg: dict[str, Any]) -> str:
    """``upright`` when the task's upright contact reward is active after the trigger (kip up), else ``inverted``."""
    term = (cfg["env"].get("rewards") or {}).get("upright_contacts")
    if term is None:
        raise ValueError("not a kip task: it has no 'upright_contacts' reward")
    return "upright" if (term.get("params") or {}).get("active", "after") == "after" else "inverted"


@dataclass
class KipResult:
    """Per-world verdicts and peaks of one evaluation."""

    goal: str
    success: torch.Tensor  # (N,) bool
    failed: torch.Tensor  # (N,) bool: terminated before the verdict
    peak_root_z: torch.Tensor  # (N,) m
    start_root_z: torch.Tensor  # (N,) m
    peak_mech_power: torch.Tensor  # (N,) W
    peak_elec_power: torch.Tensor  # (N,) W
    termination_counts: dict[str, int]
    trigger_s: float
    verdict_s: float
    end_states: StartStates | None = None  # every world's state at the verdict
    start_count: int = 0  # recorded start states (0: the task's own reset)

    def summary(self) -> dict[str, Any]:
        n = self.success.numel()
        return {
            "goal": self.goal,
            "episodes": n,
            "success_rate": float(self.success.float().mean()),
            "terminated_rate": float(self.failed.float().mean()),
            "peak_base_height_m": float(self.peak_root_z.max()),
            "mean_peak_base_height_m": float(self.peak_root_z.mean()),
            "mean_start_base_height_m": float(self.start_root_z.mean()),
            "peak_mech_power_w": float(self.peak_mech_power.max()),
            "mean_peak_mech_power_w": float(self.peak_mech_power.mean()),
            "peak_elec_power_w": float(self.peak_elec_power.max()),
            "terminations": self.termination_counts,
            "trigger_s": self.trigger_s,
            "verdict_s": self.verdict_s,
            "recorded_start_states": self.start_count,
        }

    def table(self) -> str:
        s = self.summary()
        return "\n".join(
            [
                "| goal | episodes | success | terminated | peak base height [m] | peak mech. power [W] |",
                "|---|---|---|---|---|---|",
                f"| {s['goal']} | {s['episodes']} | {s['success_rate']:.3f} | {s['terminated_rate']:.3f} "
                f"| {s['peak_base_height_m']:.3f} (mean {s['mean_peak_base_height_m']:.3f}) "
                f"| {s['peak_mech_power_w']:.0f} (mean {s['mean_peak_mech_power_w']:.0f}) |",
            ]
        )


@torch.no_grad()
def evaluate_kip(
    env: Any,
    actor: Any,
    goal: str,
    command: str = "stunt",
    trigger_s: float = TRIGGER_S,
    start: StartStates | None = None,
) -> KipResult:
    """Run every world once to the verdict at ``trigger_s + WINDOW_S + SETTLE_S`` under ``actor``, from the
    task's reset or, given ``start``, from those recorded states (world i from state ``i mod M``)."""
    if goal not in GOALS:
        raise ValueError(f"goal must be one of {', '.join(GOALS)}, got '{goal}'")
    env.set_evaluation_mode()
    env.command_manager.term(command).set_trigger_range((trigger_s, trigger_s))
    obs = env.reset()
    if start is not None:
        obs = start.apply(env)
    n, dev = env.num_envs, env.device
    robot, act_model = env.robot, env.sim.actuator
    names = env.termination_manager.names
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    ended_by = torch.zeros(n, len(names), dtype=torch.bool, device=dev)
    start_z = robot.root_pos[:, 2].clone()
    peak_z = start_z.clone()
    peak_mech = torch.zeros(n, device=dev)
    peak_elec = torch.zeros(n, device=dev)
    verdict_s = trigger_s + WINDOW_S + SETTLE_S
    for _ in range(math.ceil(verdict_s / env.step_dt - 1e-9)):
        obs, _, dones, _ = env.step(act(actor, obs, n))
        ended_by |= env.termination_manager.table & (alive & dones).unsqueeze(1)
        alive &= ~dones
        peak_z = torch.where(alive, torch.maximum(peak_z, robot.root_pos[:, 2]), peak_z)
        peak_mech = torch.where(alive, torch.maximum(peak_mech, act_model.mechanical_power), peak_mech)
        peak_elec = torch.where(alive, torch.maximum(peak_elec, act_model.peak_power), peak_elec)
    failed = ~alive
    success = goal_reached(env, goal, failed)
    counts = {name: int(c) for name, c in zip(names, ended_by.sum(0).tolist()) if c}
    return KipResult(
        goal=goal,
        success=success.cpu(),
        failed=failed.cpu(),
        peak_root_z=peak_z.cpu(),
        start_root_z=start_z.cpu(),
        peak_mech_power=peak_mech.cpu(),
        peak_elec_power=peak_elec.cpu(),
        termination_counts=counts,
        trigger_s=trigger_s,
        verdict_s=verdict_s,
        end_states=StartStates.capture(env),
        start_count=start.count if start is not None else 0,
    )


def evaluate_kip_loop(
    down: tuple[Any, Any], up: tuple[Any, Any], trigger_s: float = TRIGGER_S
) -> tuple[KipResult, KipResult]:
    """Loop closure: kip down from its task's reset, then kip up started from the recorded end states of the
    successful kip downs (``down``, ``up``: ``(env, actor)``; every kip-up world takes one of them in turn).
    Returns both results: the kip down's, and the kip up's from its end states."""
    first = evaluate_kip(*down, "inverted", trigger_s=trigger_s)
    assert first.end_states is not None
    ok = first.success
    if not bool(ok.any()):
        raise ValueError(
            f"kip down succeeded in none of {ok.numel()} episodes: there is no end state to start a kip up from"
        )
    ends = StartStates(first.end_states.joint_q[ok], first.end_states.joint_qd[ok], first.end_states.joint_names)
    return first, evaluate_kip(*up, "upright", trigger_s=trigger_s, start=ends)


REACH_BINS_S = (0.0, 0.1, 0.2, 0.3, 0.45, 0.6, 0.9, 2.0)  # s after the trigger: the probe's kip pushes for ~0.9 s


@dataclass
class KipReach:
    """Success of a kip (up or down) started from recorded states along one, per bin of their time since the
    trigger."""

    bins: list[tuple[float, float]]
    states: list[int]  # recorded states in each bin
    success: list[float]
    terminated: list[float]
    terminations: list[dict[str, int]]

    def summary(self) -> dict[str, Any]:
        return {
            "bins_s": [list(b) for b in self.bins],
            "states": self.states,
            "success_rate": self.success,
            "terminated_rate": self.terminated,
            "terminations": self.terminations,
        }

    def table(self) -> str:
        rows = [
            f"| {lo:.2f}-{hi:.2f} | {m} | {s:.2f} | {t:.2f} {c or ''} |"
            for (lo, hi), m, s, t, c in zip(self.bins, self.states, self.success, self.terminated, self.terminations)
        ]
        head = "| s after the trigger | states | success | terminated |\n|---|---|---|---|"
        return "\n".join([head, *rows])


def evaluate_kip_reach(
    env: Any, actor: Any, states: StartStates, since: torch.Tensor, goal: str = "upright"
) -> KipReach:
    """How far back along a recorded kip the policy completes it: for each bin of ``REACH_BINS_S``, every world
    starts from one of the bin's states (``since (M,)``: each state's time after the trigger) with the trigger
    firing at once, and the ``goal`` verdict (the kip up's ``upright``, the kip down's ``inverted``) is taken 1.8 s
    later (``evaluate_kip``)."""
    out = KipReach([], [], [], [], [])
    for lo, hi in itertools.pairwise(REACH_BINS_S):
        rows = ((since > lo) & (since <= hi)).nonzero().flatten()
        if len(rows) == 0:
            continue
        sub = StartStates(states.joint_q[rows], states.joint_qd[rows], states.joint_names)
        r = evaluate_kip(env, actor, goal, trigger_s=0.0, start=sub)
        out.bins.append((lo, hi))
        out.states.append(len(rows))
        out.success.append(round(float(r.success.float().mean()), 3))
        out.terminated.append(round(float(r.failed.float().mean()), 3))
        out.terminations.append(r.termination_counts)
    return out
