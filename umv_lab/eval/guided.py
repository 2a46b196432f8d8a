"""Evaluations of the guided-tracking policies (bunny hop, three-point turn) and the hop capability probe.

``umv eval checkpoint=<run|untrained:hop> suite=hop`` and ``suite=turn``: each episode starts driving, the stunt
trigger fires, and the episode is scored by the success definition of ``docs/guided_tasks.md``.
``python -m umv_lab.eval.guided probe``: the scripted (not learnt) hop probe of the same document.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass
from typing import Any

import torch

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
    extra: dict[str, float]

    @property
    def rate(self) -> float:
        return float(self.success.float().mean())

    def table(self) -> str:
        n = int(self.success.numel())
        lines = [f"| {self.suite} | episodes | success |", "|---|---|---|", f"| | {n} | {self.rate:.3f} |", ""]
        lines += [f"- {k}: {v}" for k, v in self.reasons.items() if v]
        lines += [f"- {k}: {v:.3f}" for k, v in self.extra.items()]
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
    hold = round(HOLD_S / env.step_dt)
    obs = env.obs
    for k in range(round(seconds / env.step_dt)):
        obs, _, _, extras = env.step(act(actor, obs, n))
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
    extra = {"apex": apex, "mean_best_clearance": float(best.clamp(min=0.0).mean())}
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
    hold = round(HOLD_S / env.step_dt)
    obs = env.obs
    for k in range(round(seconds / env.step_dt)):
        obs, _, _, extras = env.step(act(actor, obs, n))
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
    return GuidedResult("turn", success.cpu(), reasons, {"margin": margin})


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


# ------------------------------------------------------------------------------------------------ probe
PROBE_SPEED = 2.0  # m/s: the approach speed of the probe (a hop while driving)
PROBE_TARGETS = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8)  # m: the Fig. S2(C, D) hop heights


def probe_scenario(speed: float = PROBE_SPEED) -> Any:
    """A rolling jump on flat ground at constant wheel speed: the open-loop neck/head profile of
    ``capability/jumps.py`` (push, tuck, land; no pitch feedback, no pop, no wheel phases)."""
    from umv_lab.capability.jumps import Scenario

    return Scenario("hop_probe", seconds=2.2, start_window=(0.1, 0.6), start_speed=speed, top_speed=speed)


def landed_upright(ro: Any) -> torch.Tensor:
    """Worlds ``(N,)`` that end with both tyres on the ground (bottoms below 5 cm), the bike within 30 deg of
    upright, and that never tipped past 60 deg on the way."""
    from umv_lab.capability.jumps import kept_upright

    down = (ro.wheel_bottom[-1] < 0.05).all(1)
    return down & (ro.upright[-1] > math.cos(math.radians(30.0))) & kept_upright(ro)


def run_probe(population: int = 256, iterations: int = 25, seed: int = 0, device: str = "cpu") -> dict[str, Any]:
    """How high both tyres get (bike within 20 deg of level) in a hop at :data:`PROBE_SPEED`, landing upright.

    Two batched cross-entropy searches (``capability/cem.py``) on the guided formulation's PD gains: (1) the
    highest level clearance with an upright landing; (2) one search per height of :data:`PROBE_TARGETS`
    (``population // len(PROBE_TARGETS)`` worlds each, all in one simulation) for a landed hop whose level
    clearance is at least that height. Returns the figures (printed as JSON by ``__main__``).
    """
    from umv_lab.capability.cem import cross_entropy_search
    from umv_lab.capability.jumps import JumpRig, level_clearance, summary

    scen = probe_scenario()
    t0 = time.time()
    rig = JumpRig(population, device, formulation="guided", log=False)

    def clear_and_land(p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, Any]:
        ro = rig.rollout(p, scen)
        return level_clearance(ro), landed_upright(ro), ro

    def best_height(p: torch.Tensor) -> torch.Tensor:
        c, ok, _ = clear_and_land(p)
        return c - 2.0 * (~ok).float()

    res = cross_entropy_search(
        best_height, 1, scen.profile_dim, population, iterations, max(4, population // 16), seed=seed, device=rig.dev
    )
    c, ok, ro = clear_and_land(res.best_params.expand(population, -1).contiguous())
    best = summary(ro, scen, 0)
    out: dict[str, Any] = {
        "speed": PROBE_SPEED,
        "population": population,
        "iterations": iterations,
        "max_level_clearance_landed": float(c[0]) if bool(ok[0]) else None,
        "best": best,
    }
    per = population // len(PROBE_TARGETS)
    targets = torch.tensor(PROBE_TARGETS, device=rig.dev)
    rig_t = (
        rig if per * len(PROBE_TARGETS) == population else JumpRig(per * len(PROBE_TARGETS), device, "guided", False)
    )

    def reach(p: torch.Tensor) -> torch.Tensor:
        ro = rig_t.rollout(p, scen)
        c, ok = level_clearance(ro), landed_upright(ro)
        h = targets.repeat_interleave(per)
        return torch.minimum(c, h) - 2.0 * (~ok).float() - 0.1 * (c - h).clamp(min=0.0)  # reach h, not beyond

    res_t = cross_entropy_search(
        reach,
        len(PROBE_TARGETS),
        scen.profile_dim,
        per,
        iterations,
        min(per, max(4, per // 8)),
        seed=seed,
        device=rig.dev,
    )
    ro = rig_t.rollout(res_t.best_params.repeat_interleave(per, 0).contiguous(), scen)
    c, ok = level_clearance(ro)[::per], landed_upright(ro)[::per]
    power = ro.electrical_power.max(0).values[::per]
    out["targets"] = [
        {"height": h, "level_clearance": round(float(ci), 3), "landed_upright": bool(oi), "peak_kw": float(pw) / 1e3}
        for h, ci, oi, pw in zip(PROBE_TARGETS, c, ok, power)
    ]
    out["seconds"] = round(time.time() - t0, 1)
    return out


# ------------------------------------------------------------------------------------------------- main
@dataclass
class _Args:
    population: int = 256
    iterations: int = 25


def main(argv: list[str]) -> int:
    """``python -m umv_lab.eval.guided probe [population=256] [iterations=25]``."""
    if not argv or argv[0] != "probe":
        print(main.__doc__)
        return 2
    args = _Args()
    for a in argv[1:]:
        k, _, v = a.partition("=")
        setattr(args, k, int(v))
    print(json.dumps(run_probe(args.population, args.iterations), indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
