"""``umv eval suite=lateral_jump`` (docs/imitation_tasks.md): one episode per env, in evaluation mode.

- pi_lj (imitation): from the reference's start; success when the phase reaches 1 with no termination, both wheels
  come down on the table's top, and 1 s later the robot is upright (:func:`umv_lab.eval.flip.evaluate_imitation`
  without the full-turn condition).
- pi_lj0 (waypoint following onto the side table): success when both wheels come down on the table's top with no
  termination and the robot is upright 1 s later, within ``seconds`` (default 5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.eval.flip import HOLD_S, UPRIGHT_TILT, ImitationResult, StepHook, evaluate_imitation
from umv_lab.eval.waypoints import wheels_on_tables
from umv_lab.rl.policy import act


@dataclass
class SideTableResult:
    """pi_lj0's outcome per env."""

    success: torch.Tensor
    terminated: torch.Tensor
    landed: torch.Tensor
    verdict_step: torch.Tensor  # (N,) long: the step (0-based) of the upright check, -1 where none

    def summary(self) -> dict[str, Any]:
        t, lnd = self.terminated, self.landed
        return {
            "suite": "lateral_jump",
            "policy": "waypoint (pi_lj0)",
            "episodes": int(self.success.numel()),
            "success": float(self.success.float().mean()),
            "failures": {
                "terminated": int(t.sum()),
                "not on the table": int((~t & ~lnd).sum()),
                "not upright 1 s later": int((~t & lnd & ~self.success).sum()),
            },
        }

    def table(self) -> str:
        s = self.summary()
        lines = ["| lateral_jump (pi_lj0) | episodes | success |", "|---|---|---|"]
        lines.append(f"| | {s['episodes']} | {s['success']:.3f} |")
        return "\n".join(lines + [f"- {k}: {v}" for k, v in s["failures"].items()])


@torch.no_grad()
def evaluate_side_table(env: Any, actor: Any, seconds: float = 5.0, on_step: StepHook | None = None) -> SideTableResult:
    """pi_lj0: one episode per env onto its side table (module doc); ``on_step(env, dones, extras)`` runs after
    the reset and after every step (a recorder)."""
    env.set_evaluation_mode()
    obs = env.reset()
    n, dev = env.num_envs, env.device
    false = torch.zeros(n, dtype=torch.bool, device=dev)
    if on_step is not None:
        on_step(env, false, {"terminated": false})
    verdict = torch.full((n,), -1, dtype=torch.long, device=dev)
    alive, landed, success, decided = ~false, false.clone(), false.clone(), false.clone()
    landed_at = torch.full((n,), -1, dtype=torch.long, device=dev)
    hold = round(HOLD_S / env.step_dt)
    for k in range(round(seconds / env.step_dt)):
        obs, _, dones, extras = env.step(act(actor, obs, n))
        if on_step is not None:
            on_step(env, dones, extras)
        alive &= ~extras["terminated"] | decided
        live = alive & ~decided
        down = live & wheels_on_tables(env, 1)[:, 0] & (landed_at < 0)
        landed_at = torch.where(down, torch.full_like(landed_at, k), landed_at)
        landed |= down
        tilt = torch.acos((-env.robot.projected_gravity[:, 2]).clamp(-1.0, 1.0))
        due = live & landed & (k - landed_at >= hold)
        success |= due & (tilt < UPRIGHT_TILT)
        verdict = torch.where(due, torch.full_like(verdict, k), verdict)
        decided |= due
        if k % 25 == 24 and not (alive & ~decided).any():
            break
    return SideTableResult(success.cpu(), (~alive).cpu(), landed.cpu(), verdict.cpu())


def run_lateral_jump_suite(opts: dict[str, Any], overrides: list[str]) -> int:
    """``umv eval suite=lateral_jump``: ``repeats`` episodes (default 500, one per env) of pi_lj or pi_lj0."""
    from umv_lab.errors import ConfigError
    from umv_lab.eval.report import report
    from umv_lab.rl.policy import checkpoint_config, load_trained

    if opts["env.num_envs"]:
        raise ConfigError("eval: suite=lateral_jump runs one episode per env; use repeats=<episodes>")
    formulation = checkpoint_config(opts["checkpoint"])[0]["formulation"]
    if formulation not in ("imitation", "waypoint"):
        raise ConfigError(f"eval: suite=lateral_jump is for pi_lj (imitation) or pi_lj0 (waypoint), not {formulation}")
    n = opts["repeats"] or 500
    _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={n}", *overrides])
    if formulation == "imitation":
        outcome = evaluate_imitation(env, actor, flip=False, seconds=opts["seconds"])
        result: Any = ImitationResult("lateral_jump", outcome, False, {"policy": "imitation (pi_lj)"})
    else:
        if env.task_state.get("side_table") is None:
            raise ConfigError(
                "eval: suite=lateral_jump for a waypoint policy needs the reset_side_table event (pi_lj0)"
            )
        result = evaluate_side_table(env, actor, seconds=opts["seconds"] or 5.0)
    print(f"lateral jump evaluation of {opts['checkpoint']}")
    report(result, opts["checkpoint"], "lateral_jump", opts["out"])
    return 0
