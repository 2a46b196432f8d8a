"""``umv eval suite=wheelie``: the wheelie policies on the Yoll robot (definitions in docs/wheelie_tasks.md).

Both run in evaluation mode (every termination on, no pushes, no curriculum, no time-outs).

- Steerable wheelie (twist): the drive's tracking grid, ``eval/tracking.py``'s ``evaluate_tracking`` unchanged (the
  grid, episode length, settling and errors of ``eval/tracking_grid.py``), every episode started on the rear wheel
  (the reset event's ``wheelie_ratio`` set to 1; override ``env.events.reset_state.params.wheelie_ratio=0`` to start
  from driving, the lift-up included). Watched at every step after settling: the fraction of time on the rear wheel
  alone before the env's first termination (the grid's later episodes keep counting tracking errors, not wheelie
  time), and per env whether an episode ended by a front-wheel touchdown, by a fall (any other termination), or
  not at all (stayed in the wheelie).
- Autonomous wheelie (waypoint): one episode per env from the task's own resets (on the rear wheel or driving),
  ``seconds`` long: success when, before any termination, the robot is in the wheelie (the rear tyre down, the
  front off the ground for ``IN_WHEELIE_S``) within ``REACH_RADIUS`` of the goal with its heading along the table
  edge within ``HEADING_TOL`` (the orchestrator's trigger of the lateral jump).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.eval import tracking_grid
from umv_lab.eval.report import report
from umv_lab.eval.tracking import TrackingResult, evaluate_tracking
from umv_lab.mdp.wheelie import CONTACT_N, on_rear_wheel, wheel_forces
from umv_lab.rl.policy import act

REACH_RADIUS = 0.3  # m: the aligned pose's position tolerance
HEADING_TOL = 0.2  # rad: heading along the table edge (the paper's flip/jump trigger alignment)
IN_WHEELIE_S = 0.2  # s: the front wheel off the ground this long counts as in the wheelie (the tasks' arm_s)
TOUCHDOWN_TERM = "front_touchdown"  # the tasks' name of the front-wheel touchdown termination
NOT_FALLS = ("time_out", TOUCHDOWN_TERM)
WHEELIE_START = "env.events.reset_state.params.wheelie_ratio=1.0"


# ------------------------------------------------------------------------------------------ steerable
class _WatchedEnv:
    """The env as ``evaluate_tracking`` uses it, with a hook after every step that accumulates the wheelie's
    figures (every attribute but ``step`` is the env's own)."""

    def __init__(self, env: Any, settle_steps: int) -> None:
        self._env, self._settle, self._k = env, settle_steps, 0
        n, dev = env.num_envs, env.device
        self.one_wheel = torch.zeros(n, device=dev)
        self.counted = torch.zeros(n, device=dev)
        self.alive = torch.ones(n, dtype=torch.bool, device=dev)  # no termination yet
        self.touchdown = torch.zeros(n, dtype=torch.bool, device=dev)
        self.fell = torch.zeros(n, dtype=torch.bool, device=dev)
        names = env.termination_manager.names
        self._falls = torch.tensor([name not in NOT_FALLS for name in names], device=dev)
        self._touch = torch.tensor([name == TOUCHDOWN_TERM for name in names], device=dev)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._env, name)

    def step(self, action: torch.Tensor) -> Any:
        out = self._env.step(action)
        ended = out[3]["terminated"]
        table = self._env.termination_manager.table & ended.unsqueeze(1)
        self.touchdown |= (table & self._touch).any(1)
        self.fell |= (table & self._falls).any(1)
        self.alive &= ~ended
        if self._k >= self._settle:
            self.one_wheel += (on_rear_wheel(self._env) & self.alive).float()
            self.counted += 1
        self._k += 1
        return out


@dataclass
class WheelieTrackingResult:
    """The drive's tracking result on one wheel and, per grid cell, the wheelie's rates."""

    tracking: TrackingResult
    one_wheel_fraction: torch.Tensor  # (speeds, yaw rates): time after settling on the rear wheel alone, not yet ended
    touchdown_rate: torch.Tensor  # episodes that ended by a front-wheel touchdown
    fall_rate: torch.Tensor  # episodes that ended by any other termination
    stayed_rate: torch.Tensor  # episodes with neither: stayed in the wheelie throughout
    episodes: int

    def summary(self) -> dict[str, Any]:
        t = self.tracking.summary()
        return {
            "episodes": self.episodes,
            "mean_lin_vel_error": t["mean_lin_vel_error"],
            "mean_yaw_rate_error": t["mean_yaw_rate_error"],
            "one_wheel_fraction": float(self.one_wheel_fraction.mean()),
            "front_touchdown_rate": float(self.touchdown_rate.mean()),
            "fall_rate": float(self.fall_rate.mean()),
            "stayed_in_wheelie_rate": float(self.stayed_rate.mean()),
            "lin_vel_error": self.tracking.lin_vel_error.tolist(),
            "yaw_rate_error": self.tracking.yaw_rate_error.tolist(),
            "one_wheel_fraction_cells": self.one_wheel_fraction.tolist(),
            "speeds": list(self.tracking.speeds),
            "yaw_rates": list(self.tracking.yaw_rates),
        }

    def table(self) -> str:
        t = self.tracking
        head = "| v_x \\ yaw rate | " + " | ".join(f"{w:+.1f}" for w in t.yaw_rates) + " |"
        lines = ["error |v_x - v_c| [m/s] / |w_z - w_c| [rad/s] / time on one wheel", head]
        lines.append("|---" * (len(t.yaw_rates) + 1) + "|")
        for i, v in enumerate(t.speeds):
            cells = [
                f"{t.lin_vel_error[i, j]:.2f} / {t.yaw_rate_error[i, j]:.2f} / {self.one_wheel_fraction[i, j]:.2f}"
                for j in range(len(t.yaw_rates))
            ]
            lines.append(f"| {v:.1f} m/s | " + " | ".join(cells) + " |")
        s = self.summary()
        lines.append(
            f"stayed in the wheelie {s['stayed_in_wheelie_rate']:.3f}, "
            f"front touchdowns {s['front_touchdown_rate']:.3f}, falls {s['fall_rate']:.3f} of {self.episodes} episodes"
        )
        return "\n".join(lines)


@torch.no_grad()
def evaluate_steerable(env: Any, actor: Any, seconds: float = tracking_grid.SECONDS) -> WheelieTrackingResult:
    """The tracking grid (``evaluate_tracking``) in evaluation mode, watched for the wheelie's rates."""
    env.set_evaluation_mode()
    _, settle = tracking_grid.step_counts(env.step_dt, seconds, tracking_grid.SETTLE_S)
    watched = _WatchedEnv(env, settle)
    result = evaluate_tracking(watched, actor, seconds=seconds)
    shape = result.lin_vel_error.shape
    cells = shape[0] * shape[1]

    def per_cell(x: torch.Tensor) -> torch.Tensor:
        return x.float().view(-1, cells).mean(0).view(shape).cpu()

    frac = watched.one_wheel / watched.counted.clamp(min=1)
    return WheelieTrackingResult(
        tracking=result,
        one_wheel_fraction=per_cell(frac),
        touchdown_rate=per_cell(watched.touchdown),
        fall_rate=per_cell(watched.fell),
        stayed_rate=per_cell(~(watched.touchdown | watched.fell)),
        episodes=env.num_envs,
    )


# ------------------------------------------------------------------------------------------ autonomous
def aligned_in_wheelie(
    distance: torch.Tensor, heading_error: torch.Tensor, in_wheelie: torch.Tensor, alive: torch.Tensor
) -> torch.Tensor:
    """``(N,)`` bool: within :data:`REACH_RADIUS` of the goal, heading within :data:`HEADING_TOL` of the table
    edge, in the wheelie, no termination so far."""
    return (distance <= REACH_RADIUS) & (heading_error.abs() <= HEADING_TOL) & in_wheelie & alive


@dataclass
class AlignedReachResult:
    """One episode per env: ``success (N,)``, the first failed condition per env, the closest approach."""

    success: torch.Tensor
    reasons: dict[str, int]
    started_driving: torch.Tensor  # (N,) bool: the episode started on both wheels
    one_wheel_fraction: float
    closest: torch.Tensor  # (N,) m

    def summary(self) -> dict[str, Any]:
        drive = self.started_driving
        return {
            "episodes": int(self.success.numel()),
            "success": float(self.success.float().mean()),
            "success_from_wheelie": float(self.success[~drive].float().mean()) if (~drive).any() else None,
            "success_from_driving": float(self.success[drive].float().mean()) if drive.any() else None,
            "failures": self.reasons,
            "one_wheel_fraction": self.one_wheel_fraction,
            "mean_closest_distance_m": float(self.closest.mean()),
            "reach_radius_m": REACH_RADIUS,
            "heading_tol_rad": HEADING_TOL,
        }

    def table(self) -> str:
        s = self.summary()
        lines = [
            "| autonomous wheelie | episodes | success | from the wheelie | from driving | time on one wheel |",
            "|---|---|---|---|---|---|",
            f"| | {s['episodes']} | {s['success']:.3f} | {s['success_from_wheelie']} | {s['success_from_driving']} "
            f"| {s['one_wheel_fraction']:.3f} |",
            "",
        ]
        lines += [f"- {k}: {v}" for k, v in self.reasons.items() if v]
        return "\n".join(lines)


@torch.no_grad()
def evaluate_autonomous(env: Any, actor: Any, seconds: float = 10.0, command: str = "goal") -> AlignedReachResult:
    """One episode per env in evaluation mode: success at the first step the robot is aligned in the wheelie
    (:func:`aligned_in_wheelie`); an env that terminates before that fails."""
    env.set_evaluation_mode()
    obs = env.reset()
    goal = env.command_manager.term(command)
    n, dev = env.num_envs, env.device
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    success = torch.zeros_like(alive)
    near = torch.zeros_like(alive)  # was within the radius at some step
    near_aligned = torch.zeros_like(alive)  # ... with the heading along the edge
    up_time = torch.zeros(n, device=dev)
    one_wheel = torch.zeros(n, device=dev)
    counted = torch.zeros(n, device=dev)
    closest = goal.distance().clone()
    started_driving = torch.zeros_like(alive)
    steps = round(seconds / env.step_dt)
    for k in range(steps):
        obs, _, _, extras = env.step(act(actor, obs, n))
        alive &= ~extras["terminated"] | success
        front, _ = wheel_forces(env)
        if k == 0:
            started_driving = front > CONTACT_N
        up_time = torch.where(front > CONTACT_N, torch.zeros_like(up_time), up_time + env.step_dt)
        rear_only = on_rear_wheel(env)
        in_wheelie = rear_only & (up_time >= IN_WHEELIE_S - 1e-6)
        d, e = goal.distance(), goal.heading_error()
        live = alive & ~success
        one_wheel += (rear_only & live).float()
        counted += live.float()
        closest = torch.where(live, torch.minimum(closest, d), closest)
        near |= live & (d <= REACH_RADIUS)
        near_aligned |= live & (d <= REACH_RADIUS) & (e.abs() <= HEADING_TOL)
        success |= aligned_in_wheelie(d, e, in_wheelie, alive)
        if k % 50 == 49 and not (alive & ~success).any():
            break
    reasons = {
        "terminated": int((~alive).sum()),
        "never within the radius": int((alive & ~near).sum()),
        "within the radius, heading off": int((alive & near & ~near_aligned).sum()),
        "aligned, not in the wheelie": int((alive & near_aligned & ~success).sum()),
    }
    fraction = float(one_wheel.sum() / counted.sum().clamp(min=1))
    return AlignedReachResult(success.cpu(), reasons, started_driving.cpu(), fraction, closest.cpu())


# ------------------------------------------------------------------------------------------------ cli
def run_wheelie_suite(opts: dict[str, Any], overrides: list[str]) -> int:
    """``umv eval suite=wheelie``: the steerable wheelie's grid (``env.num_envs``, a multiple of the 25 cells,
    default 50; ``seconds`` default 8) or the autonomous wheelie's aligned reach (``repeats`` episodes, default 500;
    ``seconds`` default 10), by the checkpoint's formulation; ``out=<dir>`` gets ``wheelie.json``."""
    from umv_lab.errors import ConfigError
    from umv_lab.rl.policy import checkpoint_config, load_trained

    cfg0 = checkpoint_config(opts["checkpoint"])[0]
    if TOUCHDOWN_TERM not in (cfg0["env"].get("terminations") or {}):
        raise ConfigError("eval: suite=wheelie is for the wheelie tasks (steerable_wheelie, autonomous_wheelie)")
    formulation = cfg0["formulation"]
    cells = len(tracking_grid.SPEEDS) * len(tracking_grid.YAW_RATES)
    if formulation == "twist":
        n = opts["env.num_envs"] or cells * tracking_grid.EPISODES_PER_CELL
        if n % cells:
            raise ConfigError(f"eval: env.num_envs ({n}) must be a multiple of the grid's {cells} commands")
        _, env, actor = load_trained(opts["checkpoint"], [WHEELIE_START, f"env.num_envs={n}", *overrides])
        result: Any = evaluate_steerable(env, actor, seconds=opts["seconds"] or tracking_grid.SECONDS)
        print(f"steerable wheelie on the tracking grid: {opts['checkpoint']}")
    elif formulation == "waypoint":
        if opts["env.num_envs"]:
            raise ConfigError("eval: suite=wheelie runs one autonomous episode per env; use repeats=<episodes>")
        n = opts["repeats"] or 500
        _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={n}", *overrides])
        result = evaluate_autonomous(env, actor, seconds=opts["seconds"] or 10.0)
        print(f"autonomous wheelie, aligned reach (<= {REACH_RADIUS} m, <= {HEADING_TOL} rad): {opts['checkpoint']}")
    else:
        raise ConfigError(f"eval: suite=wheelie has no evaluation for formulation '{formulation}'; twist, waypoint")
    report(result, opts["checkpoint"], "wheelie", opts["out"])
    return 0
