"""Evaluations of the imitation policies: ``umv eval suite=flip|flip_table`` (and the episode loop that
``suite=lateral_jump`` and the IMI rollouts share). Definitions: docs/imitation_tasks.md.

Every episode starts at the reference's start (RSI's absolute start with its noise; every termination on, no pushes,
no time-outs: the evaluation mode) and is scored once:

- **flip**: the phase reaches 1 with no termination, the base turned a full 2 pi of pitch (the body-frame pitch rate
  integrated: more than ``1.5 pi``, which with an upright end means one full turn), then both wheels came down (on
  the table's top when the reference lands on a table, else on the ground), and 1 s after that touch-down the
  robot is upright (within 0.5 rad), still with no termination. The peak pitch rate is reported beside the
  hardware's ~19 rad/s.
- **flip_table**: the flip's success for a policy trained on one table, against the table's height (Fig. S2(H),
  0-70 cm) and its offset (Fig. S2(G), -20..+20 cm at the trained height; positive: the table moved toward the
  robot, which lands farther onto it), plotted beside the paper's stated points; with several checkpoints
  (``checkpoint=<a>,<b>,...``), each on its own training table: success against the training height (Fig. S2(F)).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from umv_lab.eval.waypoints import wheels_on_ground, wheels_on_tables
from umv_lab.mdp.imitation import imitation_state
from umv_lab.mdp.imitation_scene import table_override
from umv_lab.mdp.terrain import MIN_HEIGHT
from umv_lab.rl.policy import act
from umv_lab.utils.math import quat_angle_between

HOLD_S = 1.0  # s: upright this long after the touch-down
UPRIGHT_TILT = 0.5  # rad from upright
FULL_TURN = 1.5 * math.pi  # rad of integrated pitch that, with an upright end, make a full 2 pi turn
HARDWARE_PITCH_RATE = 19.0  # rad/s: the flip on the hardware [P, Discussion]
# The paper's Fig. S2 (F-H) as its text (Section S4) states it (the figure itself is not in the source): trainable
# up to 40 cm ("dramatic deterioration" above, no number); the 40 cm policy 100 % up to 50 cm, ~10 % at 70 cm;
# 100 % within +-5 cm of offset, 0 % at -20 cm, ~70 % at +15 cm.
PAPER_STATED = {
    "training": ((0.0, 1.0), (0.4, 1.0)),
    "height": ((0.0, 1.0), (0.5, 1.0), (0.7, 0.1)),
    "offset": ((-0.2, 0.0), (-0.05, 1.0), (0.0, 1.0), (0.05, 1.0), (0.15, 0.7)),
}
DEFAULT_HEIGHTS = tuple(round(0.1 * i, 2) for i in range(8))  # 0-70 cm
DEFAULT_OFFSETS = tuple(round(-0.2 + 0.05 * i, 2) for i in range(9))  # -20..+20 cm

StepHook = Callable[[Any, torch.Tensor, dict[str, Any]], None]


@dataclass
class Outcome:
    """Per-env verdicts ``(N,)`` of one batch of episodes, and what the summaries report."""

    success: torch.Tensor
    terminated: torch.Tensor  # before the verdict
    completed: torch.Tensor  # the phase reached 1 with no termination
    turned: torch.Tensor  # integrated pitch [rad]
    landed: torch.Tensor  # touched down on the target surface (after the turn, for a flip)
    peak_pitch_rate: torch.Tensor  # rad/s
    position_error: torch.Tensor  # mean |p - p_ref| [m] while phase < 1
    orientation_error: torch.Tensor  # mean angle to q_ref [rad] while phase < 1
    termination_counts: dict[str, int] = field(default_factory=dict)

    def reasons(self, flip: bool) -> dict[str, int]:
        """The first failed condition of each failed episode."""
        t, c, lnd = self.terminated, self.completed, self.landed
        full = self.turned >= FULL_TURN if flip else torch.ones_like(t)
        out = {
            "terminated": int(t.sum()),
            "phase not completed": int((~t & ~c).sum()),
            "no full turn": int((~t & c & ~full).sum()),
            "no landing": int((~t & c & full & ~lnd).sum()),
            "not upright 1 s later": int((~t & c & full & lnd & ~self.success).sum()),
        }
        return {k: v for k, v in out.items() if v or k == "terminated"}

    def summary(self, flip: bool) -> dict[str, Any]:
        n = int(self.success.numel())
        return {
            "episodes": n,
            "success": float(self.success.float().mean()),
            "failures": self.reasons(flip),
            "peak_pitch_rate": float(self.peak_pitch_rate.max()),
            "mean_peak_pitch_rate": float(self.peak_pitch_rate.mean()),
            "hardware_pitch_rate": HARDWARE_PITCH_RATE,
            "mean_position_error": float(self.position_error.mean()),
            "mean_orientation_error": float(self.orientation_error.mean()),
            "terminations": self.termination_counts,
        }


def _target_landing(env: Any) -> torch.Tensor:
    """``(N,)``: both wheels down on the target surface: the first table's top where it is raised, else the ground."""
    obs = env.sim.obstacles
    if obs.count == 0:
        return wheels_on_ground(env)
    raised = (obs.center[:, 0, 2] + obs.half_extents[:, 0, 2]) >= MIN_HEIGHT
    return torch.where(raised, wheels_on_tables(env, 1)[:, 0], wheels_on_ground(env))


@torch.no_grad()
def evaluate_imitation(
    env: Any, actor: Any, flip: bool, seconds: float | None = None, on_step: StepHook | None = None
) -> Outcome:
    """One episode per env from the reference's start (module doc); ``flip`` adds the full-turn condition.
    ``on_step(env, dones, extras)`` runs after the reset and after every step (a recorder)."""
    state = imitation_state(env)
    state.absolute_ratio = 1.0
    env.set_evaluation_mode()
    obs = env.reset()
    n, dev = env.num_envs, env.device
    names = env.termination_manager.names
    false = torch.zeros(n, dtype=torch.bool, device=dev)
    if on_step is not None:
        on_step(env, false, {"terminated": false})
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    ended_by = torch.zeros(n, len(names), dtype=torch.bool, device=dev)
    completed, landed, success, decided = false.clone(), false.clone(), false.clone(), false.clone()
    turned, peak_rate = torch.zeros(n, device=dev), torch.zeros(n, device=dev)
    err_p, err_q, tracked = torch.zeros(n, device=dev), torch.zeros(n, device=dev), torch.zeros(n, device=dev)
    landed_at = torch.full((n,), -1, dtype=torch.long, device=dev)
    hold = round(HOLD_S / env.step_dt)
    steps = round((seconds or state.duration + HOLD_S + 1.0) / env.step_dt)
    for k in range(steps):
        ref = state.reference()  # the reference at the time the coming step reaches
        tracking = alive & ~decided & (state.current_phase() < 1.0)
        obs, _, dones, extras = env.step(act(actor, obs, n))
        if on_step is not None:
            on_step(env, dones, extras)
        robot = env.robot
        live = alive & ~decided & ~extras["terminated"]
        ended_by |= env.termination_manager.table & (alive & ~decided & extras["terminated"]).unsqueeze(1)
        alive &= ~extras["terminated"] | decided
        err_p += torch.linalg.vector_norm(robot.root_pos - ref.pos, dim=1) * tracking
        err_q += quat_angle_between(robot.root_quat, ref.quat) * tracking
        tracked += tracking.float()
        rate = robot.root_ang_vel_b[:, 1]
        turned = torch.where(live, turned + rate * env.step_dt, turned)
        peak_rate = torch.where(live, torch.maximum(peak_rate, rate.abs()), peak_rate)
        completed |= live & (state.phase() >= 1.0)
        ready = turned.abs() >= FULL_TURN if flip else torch.ones_like(live)
        down = live & ready & _target_landing(env) & (landed_at < 0)
        landed_at = torch.where(down, torch.full_like(landed_at, k), landed_at)
        landed |= down
        tilt = torch.acos((-robot.projected_gravity[:, 2]).clamp(-1.0, 1.0))
        due = live & landed & completed & (k - landed_at >= hold)
        success |= due & (tilt < UPRIGHT_TILT)
        decided |= due
        if k % 25 == 24 and not (alive & ~decided).any():
            break
    counts = {name: int(c) for name, c in zip(names, ended_by.sum(0).tolist()) if c}
    return Outcome(
        success=success.cpu(),
        terminated=(~alive).cpu(),
        completed=completed.cpu(),
        turned=turned.abs().cpu(),
        landed=landed.cpu(),
        peak_pitch_rate=peak_rate.cpu(),
        position_error=(err_p / tracked.clamp(min=1)).cpu(),
        orientation_error=(err_q / tracked.clamp(min=1)).cpu(),
        termination_counts=counts,
    )


@dataclass
class ImitationResult:
    """One suite's outcome: ``summary()``/``table()`` for ``umv eval`` (``umv_lab/eval/report.py``)."""

    suite: str
    outcome: Outcome
    flip: bool
    extra: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        return {"suite": self.suite, **self.outcome.summary(self.flip), **self.extra}

    def table(self) -> str:
        s = self.summary()
        lines = [
            f"| {self.suite} | episodes | success | peak pitch rate [rad/s] (hardware ~{HARDWARE_PITCH_RATE:.0f}) |",
            "|---|---|---|---|",
            f"| | {s['episodes']} | {s['success']:.3f} | {s['peak_pitch_rate']:.1f} "
            f"(mean {s['mean_peak_pitch_rate']:.1f}) |",
            "",
        ]
        lines += [f"- {k}: {v}" for k, v in s["failures"].items()]
        lines.append(
            f"- mean tracking error while phi < 1: {s['mean_position_error']:.3f} m, "
            f"{s['mean_orientation_error']:.3f} rad"
        )
        return "\n".join(lines)


# ------------------------------------------------------------------------------------------- flip on a table
@dataclass
class FlipTableResult:
    """Success per point of the table sweeps (``kind`` height or offset, ``value`` [m]) and of the training sweep."""

    points: tuple[tuple[str, float], ...]
    success: list[float]
    repeats: int
    trained_height: float
    training: list[tuple[float, float]] = field(default_factory=list)  # (training table height, success)
    peak_pitch_rate: float = 0.0

    def rate(self, kind: str) -> list[tuple[float, float]]:
        if kind == "training":
            return sorted(self.training)
        return [(v, s) for (k, v), s in zip(self.points, self.success) if k == kind]

    def summary(self) -> dict[str, Any]:
        return {
            "trained_height": self.trained_height,
            "repeats": self.repeats,
            "height": self.rate("height"),
            "offset": self.rate("offset"),
            "training": self.rate("training"),
            "peak_pitch_rate": self.peak_pitch_rate,
            "paper_stated": {k: list(v) for k, v in PAPER_STATED.items()},
        }

    def table(self) -> str:
        lines = []
        for kind, label in (("height", "table height"), ("offset", "table offset"), ("training", "training height")):
            r = self.rate(kind)
            if r:
                lines.append(f"| {label} [cm] | " + " | ".join(f"{100 * v:.0f}" for v, _ in r) + " |")
                lines.append("|---" * (len(r) + 1) + "|")
                lines.append("| success | " + " | ".join(f"{s:.2f}" for _, s in r) + " |")
                lines.append("")
        lines.append(
            f"({self.repeats} episodes per point; policy trained on a {100 * self.trained_height:.0f} cm table)"
        )
        return "\n".join(lines)

    def plot(self, path: str | Path) -> Path:
        """Fig. S2 (F, G, H) layout as a PNG: the measured curves, the paper's stated points as open markers."""
        from umv_lab.eval import success_plot as sp

        panels = (("training", "F: training table height [cm]"), ("offset", "G: table offset [cm]"))
        panels += (("height", "H: table height [cm]"),)
        fig, axes = sp.pyplot().subplots(1, 3, figsize=(13, 3.8), sharey=True)
        for ax, (kind, label) in zip(axes, panels):
            r = self.rate(kind)
            if r:
                sp.plot_rates(ax, r, "measured")
            sp.plot_stated(ax, PAPER_STATED[kind], "paper (S4 text)", color="k")
            sp.style_axes(ax, label)
            if not r:
                ax.set_title("not measured", fontsize=8)
        axes[0].set_ylabel("success rate [%]")
        axes[0].set_ylim(-5, 105)
        fig.suptitle(f"flip on a table ({self.repeats} episodes per point, {100 * self.trained_height:.0f} cm policy)")
        return sp.save(fig, path)


def sweep_points(
    heights: tuple[float, ...] = DEFAULT_HEIGHTS, offsets: tuple[float, ...] = DEFAULT_OFFSETS
) -> tuple[tuple[str, float], ...]:
    """The ``(kind, value)`` points of the H (height) and G (offset) sweeps."""
    return tuple(("height", h) for h in heights) + tuple(("offset", o) for o in offsets)


@torch.no_grad()
def evaluate_flip_table(env: Any, actor: Any, points: tuple[tuple[str, float], ...], seconds: float | None = None):
    """Each point in ``env.num_envs / len(points)`` envs: heights at offset 0, offsets at the trained height."""
    n, dev = env.num_envs, env.device
    if n % len(points):
        raise ValueError(f"num_envs ({n}) must be a multiple of the number of points ({len(points)})")
    table = imitation_state(env).motion.scene.get("table")
    if table is None:
        raise ValueError("suite=flip_table needs a policy trained on a table (its reference's scene has none)")
    trained = float(table["height"])
    heights = torch.tensor([v if k == "height" else trained for k, v in points], device=dev).repeat(n // len(points))
    offsets = torch.tensor([v if k == "offset" else 0.0 for k, v in points], device=dev).repeat(n // len(points))
    over = table_override(env)
    over.height.copy_(heights)
    over.offset.copy_(offsets)
    out = evaluate_imitation(env, actor, flip=True, seconds=seconds)
    rates = out.success.float().view(-1, len(points)).mean(0).tolist()
    return FlipTableResult(points, rates, n // len(points), trained, peak_pitch_rate=float(out.peak_pitch_rate.max()))


# -------------------------------------------------------------------------------------------------- umv eval
def run_flip_suite(opts: dict[str, Any], overrides: list[str]) -> int:
    """``umv eval suite=flip|flip_table``: ``repeats`` episodes (flip: default 500, one per env; flip_table: per
    point, default 20); ``heights=``/``gaps=`` are not used, the sweeps are :data:`DEFAULT_HEIGHTS` and
    :data:`DEFAULT_OFFSETS`. ``checkpoint=<a>,<b>,...`` (flip_table): the training sweep, each on its own table."""
    from umv_lab.errors import ConfigError
    from umv_lab.eval.report import report
    from umv_lab.rl.policy import load_trained

    suite = opts["suite"] or "flip"
    if opts["env.num_envs"]:
        raise ConfigError(f"eval: suite={suite} sizes the batch itself; use repeats=<episodes>")
    checkpoints = [c for c in str(opts["checkpoint"]).split(",") if c]
    if suite == "flip":
        if len(checkpoints) != 1:
            raise ConfigError("eval: suite=flip takes one checkpoint")
        n = opts["repeats"] or 500
        _, env, actor = load_trained(checkpoints[0], [f"env.num_envs={n}", *overrides])
        result = ImitationResult("flip", evaluate_imitation(env, actor, flip=True, seconds=opts["seconds"]), True)
        print(f"flip evaluation of {opts['checkpoint']}")
        report(result, opts["checkpoint"], suite, opts["out"])
        return 0
    repeats = opts["repeats"] or 20
    points = sweep_points(tuple(opts["heights"] or DEFAULT_HEIGHTS))
    _, env, actor = load_trained(checkpoints[0], [f"env.num_envs={len(points) * repeats}", *overrides])
    try:
        result = evaluate_flip_table(env, actor, points, seconds=opts["seconds"])
    except ValueError as e:
        raise ConfigError(f"eval: {e}") from None
    for ckpt in checkpoints if len(checkpoints) > 1 else ():
        _, env_k, actor_k = load_trained(ckpt, [f"env.num_envs={repeats}", *overrides])
        out = evaluate_imitation(env_k, actor_k, flip=True, seconds=opts["seconds"])
        table = imitation_state(env_k).motion.scene.get("table") or {"height": 0.0}
        result.training.append((float(table["height"]), float(out.success.float().mean())))
    print(f"flip-on-table evaluation of {opts['checkpoint']}")
    folder = report(result, opts["checkpoint"], suite, opts["out"])
    if folder is not None:
        print(f"plot: {result.plot(folder / 'flip_table.png')}")
    return 0
