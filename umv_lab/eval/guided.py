"""Evaluations of the guided-tracking policies (bunny hop, three-point turn).

``umv eval checkpoint=<run|untrained:hop> suite=hop`` and ``suite=turn``: each episode starts driving, the stunt
trigger fires, and the episode is scored by the success definition of ``docs/guided_tasks.md``.
The scripted (not learnt) hop probe of the same document: ``python -m umv_lab.capability.hop``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.eval.ended_by import EndedBy
from umv_lab.eval.report import report
from umv_lab.utils.math import wrap_to_pi, yaw_from_quat

# ------------------------------------------------------------------------------------------- evaluations
HOLD_S = 1.0  # s of driving upright (hop) or standing (turn) after the guideline that a success needs
HOP_CLEARANCE_SLACK = 0.05  # m: both tyres must clear the apex less this
HEADING_TOL = 0.2  # rad: the turn's heading change is pi within this
STILL_SPEED = 0.25  # m/s: "still" at the end of a turn
UPRIGHT_TILT = 0.5  # rad from upright: "upright"
DRIVING_SPEED = 0.5  # m/s: "keeps driving" after a hop


@dataclass
class GuidedResult:
    """Outcome of one episode per env: ``success (N,)`` and the first failed condition ``reason (N,)``."""

    suite: str
    success: torch.Tensor
    reasons: dict[str, int]
    extra: dict[str, Any]  # figures, and ``terminated_by``: episodes per set of terms that ended them

    @property
    def rate(self) -> float:
        return float(self.success.float().mean())

    def table(self) -> str:
        n = int(self.success.numel())
        lines = [f"| {self.suite} | episodes | success |", "|---|---|---|", f"| | {n} | {self.rate:.3f} |", ""]
        lines += [f"- {k}: {v}" for k, v in self.reasons.items() if v]
        lines += [f"- {k}: {v:.3f}" if isinstance(v, float) else f"- {k}: {v}" for k, v in self.extra.items()]
        return "\n".join(lines)

    def summary(self) -> dict[str, Any]:
        return {
            "suite": self.suite,
            "episodes": int(self.success.numel()),
            "success": self.rate,
            "failures": self.reasons,
            **self.extra,
        }


def _tilt(env: Any) -> torch.Tensor:
    return torch.acos((-env.robot.projected_gravity[:, 2]).clamp(-1.0, 1.0))


def _tyre_clearance(env: Any) -> tuple[torch.Tensor, torch.Tensor]:
    """Lowest tyre bottom above the ground ``(N,)`` and whether both tyres touch something ``(N,)``."""
    from umv_lab.eval.waypoints import wheel_state
    from umv_lab.robot import params as robot_params

    wheels, down = wheel_state(env)
    return (wheels[..., 2] - robot_params.UMV.wheel_radius).amin(1), down.all(1)


def _guideline_speed(env: Any, cmd: Any, alive: torch.Tensor, peak: torch.Tensor) -> torch.Tensor:
    """``peak (N,)`` raised to the bike's forward speed [m/s] where the guideline runs and the episode lives: a
    policy that races along its guideline shows here (``docs/guided_tasks.md``)."""
    speed = env.robot.root_lin_vel_b[:, 0].abs()
    return torch.where(cmd.active & alive, torch.maximum(peak, speed), peak)


def _start(env: Any, command: str) -> Any:
    env.set_evaluation_mode()
    env.reset()
    return env.command_manager.term(command)


@torch.no_grad()
def evaluate_hop(env: Any, actor: Any, seconds: float = 8.0, command: str = "guide") -> GuidedResult:
    """One hop per env from a fresh episode (training randomisation, every termination on, no pushes): success
    when the guideline is completed without any termination, both tyres cleared ``apex - 5 cm`` at one instant,
    the robot came down on both tyres and then drove on (forward speed above 0.5 m/s) upright for 1 s."""
    from umv_lab.rl.policy import act

    cmd = _start(env, command)
    n, dev = env.num_envs, env.device
    apex = float(getattr(cmd, "apex", 0.0))
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    best = torch.full((n,), -1.0, device=dev)
    landed = torch.zeros(n, dtype=torch.bool, device=dev)
    upright_for = torch.zeros(n, dtype=torch.long, device=dev)
    success = torch.zeros(n, dtype=torch.bool, device=dev)
    peak_speed = torch.zeros(n, device=dev)
    hold = round(HOLD_S / env.step_dt)
    obs, ended_by = env.obs, EndedBy(env)
    for k in range(round(seconds / env.step_dt)):
        peak_speed = _guideline_speed(env, cmd, alive, peak_speed)
        obs, _, _, extras = env.step(act(actor, obs, n))
        ended_by.update(alive & ~success, extras["terminated"])
        alive &= ~extras["terminated"] | success
        clearance, down = _tyre_clearance(env)
        best = torch.where(cmd.triggered & alive, torch.maximum(best, clearance), best)
        cleared = best >= apex - HOP_CLEARANCE_SLACK
        landed |= cmd.done & cleared & down
        ok = landed & (_tilt(env) < UPRIGHT_TILT) & (env.robot.root_lin_vel_b[:, 0] > DRIVING_SPEED)
        upright_for = torch.where(ok, upright_for + 1, torch.zeros_like(upright_for))
        success |= alive & (upright_for >= hold)
        if k % 50 == 49 and not (alive & ~success).any():
            break
    cleared = best >= apex - HOP_CLEARANCE_SLACK
    reasons = {
        "terminated": int((~alive).sum()),
        "not completed": int((alive & ~cmd.done).sum()),
        "too low": int((alive & cmd.done & ~cleared).sum()),
        "no landing / drive-on": int((alive & cmd.done & cleared & ~success).sum()),
    }
    extra = {
        "apex": apex,
        "mean_best_clearance": float(best.clamp(min=0.0).mean()),
        "mean_peak_speed": float(peak_speed.mean()),
        "terminated_by": ended_by.counts(~alive),
    }
    return GuidedResult("hop", success.cpu(), reasons, extra)


@torch.no_grad()
def evaluate_turn(
    env: Any, actor: Any, seconds: float = 20.0, command: str = "guide", margin: float = 0.5
) -> GuidedResult:
    """One three-point turn per env from a standstill command (v_c = 0): success when the guideline is completed
    without any termination and, ``HOLD_S`` after completion, the heading has changed by pi +- 0.2 rad since the
    trigger, the bike's root lies within ``margin`` [m] of the guideline's end, upright and still (< 0.25 m/s)."""
    from umv_lab.rl.policy import act

    cmd = _start(env, command)
    env.command_manager.get("twist").zero_()  # stand still before the trigger and after the turn
    n, dev = env.num_envs, env.device
    end = cmd.guideline.point(torch.full((n,), cmd.guideline.length, device=dev))
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    since = torch.zeros(n, dtype=torch.long, device=dev)
    decided = torch.zeros(n, dtype=torch.bool, device=dev)
    success = torch.zeros(n, dtype=torch.bool, device=dev)
    heading_ok = torch.zeros_like(success)
    near = torch.zeros_like(success)
    still = torch.zeros_like(success)
    peak_speed = torch.zeros(n, device=dev)
    hold = round(HOLD_S / env.step_dt)
    obs, ended_by = env.obs, EndedBy(env)
    for k in range(round(seconds / env.step_dt)):
        peak_speed = _guideline_speed(env, cmd, alive, peak_speed)
        obs, _, _, extras = env.step(act(actor, obs, n))
        ended_by.update(alive & ~decided, extras["terminated"])
        alive &= ~extras["terminated"] | decided
        since = since + cmd.done.long()
        now = alive & ~decided & (since >= hold)
        robot = env.robot
        turned = wrap_to_pi(yaw_from_quat(robot.root_quat) - cmd.anchor.yaw)
        h_ok = (turned.abs() - math.pi).abs() <= HEADING_TOL
        d_ok = torch.linalg.vector_norm(cmd.local_position() - end, dim=1) <= margin
        s_ok = (torch.linalg.vector_norm(robot.root_lin_vel_w[:, :2], dim=1) < STILL_SPEED) & (
            _tilt(env) < UPRIGHT_TILT
        )
        for flag, value in ((heading_ok, h_ok), (near, d_ok), (still, s_ok)):
            flag.copy_(torch.where(now, value, flag))
        success |= now & h_ok & d_ok & s_ok
        decided |= now
        if k % 50 == 49 and not (alive & ~decided).any():
            break
    reasons = {
        "terminated": int((~alive).sum()),
        "not completed": int((alive & ~decided).sum()),
        "heading off": int((decided & ~heading_ok).sum()),
        "off the end": int((decided & heading_ok & ~near).sum()),
        "not upright and still": int((decided & heading_ok & near & ~still).sum()),
    }
    extra = {"margin": margin, "mean_peak_speed": float(peak_speed.mean()), "terminated_by": ended_by.counts(~alive)}
    return GuidedResult("turn", success.cpu(), reasons, extra)


def run_guided_suite(opts: dict[str, Any], overrides: list[str]) -> int:
    """``umv eval suite=hop|turn``: ``repeats`` episodes (default 500), one per env; ``out=<dir>`` gets
    ``<suite>.json``. The suite defaults to the task's (hop for hop, turn for three_point_turn)."""

    from umv_lab.errors import ConfigError
    from umv_lab.rl.policy import checkpoint_config, load_trained

    cfg0 = checkpoint_config(opts["checkpoint"])[0]
    name = str(cfg0.get("task") or cfg0.get("name") or cfg0["agent"]["experiment_name"])
    suite = opts["suite"] or ("turn" if "turn" in name else "hop")
    if suite not in ("hop", "turn"):
        raise ConfigError(f"eval: guided policies have the suites hop, turn; got '{suite}'")
    if opts["env.num_envs"]:
        raise ConfigError("eval: guided suites run one episode per env; use repeats=<episodes>")
    n = opts["repeats"] or 500
    _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={n}", *overrides])
    if suite == "hop":
        result = evaluate_hop(env, actor, seconds=opts["seconds"] or 8.0)
    else:
        margin = float(env.termination_manager.term("guideline_deviation").params.get("margin", 0.5))
        result = evaluate_turn(env, actor, seconds=opts["seconds"] or 20.0, margin=margin)
    print(f"{suite} evaluation of {opts['checkpoint']}")
    report(result, opts["checkpoint"], suite, opts["out"])
    return 0
