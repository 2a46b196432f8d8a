"""Jump ablation of the paper (S3, Fig. S2 A, B): success rate of JumpUp, JumpDown and JumpUpDown against table
height (0-160 cm) and of JumpGap against the gap (0-100 cm) between two 40 cm tables, for a waypoint policy.

Every (variant, value) point and its repeats run as parallel envs of one batch. Course frame: the robot starts
at the origin heading +x (approach yaw and lateral offset randomised), the first table edge lies ``d0`` ahead;
the goal is 2.5 m past the obstacle. Success (docs/jump_tasks.md): the robot reaches each target surface in
order with both wheels down on it, has no terminating contact (any termination of the task), and keeps driving
upright for ``hold_s`` after the last touch-down. Every episode also gets an outcome (:data:`OUTCOMES`): what
stopped it, so that a failing policy can be read (it falls, it stops in front of the table, it drives around it).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from umv_lab.eval.ended_by import EndedBy
from umv_lab.eval.waypoints import on_surface, set_tables, wheel_state
from umv_lab.mdp.terrain import place_robot
from umv_lab.rl.policy import act

HEIGHT_VARIANTS = ("JumpUp", "JumpDown", "JumpUpDown")
VARIANTS = (*HEIGHT_VARIANTS, "JumpGap")
DEFAULT_HEIGHTS = tuple(round(0.2 * i, 2) for i in range(9))  # 0-160 cm
DEFAULT_GAPS = tuple(round(0.2 * i, 2) for i in range(6))  # 0-100 cm
GAP_TABLE_HEIGHT = 0.4  # m
TERMINATIONS = ("all", "task")  # every termination on (the deployed policy), or as the task file sets them
OUTCOMES = ("success", "terminated: <terms>", "on the target, not held", "beside the table", "short of the target")
TABLE_HALF_WIDTH = 2.0  # m, across the approach
FAR = 50.0  # m: "to infinity" for ground regions
# The paper's Fig. S2 (A, B) as its text (Section S4) states it (the figure itself is not in the source):
# 100 % for every variant up to 100 cm of height or gap; "most variants ... failing completely at 160 cm",
# JumpDown "retaining a 50 % success rate" there. Points between 100 and 160 cm are not stated.
PAPER_STATED = {
    "JumpUp": ((0.0, 1.0), (1.0, 1.0), (1.6, 0.0)),
    "JumpDown": ((0.0, 1.0), (1.0, 1.0), (1.6, 0.5)),
    "JumpUpDown": ((0.0, 1.0), (1.0, 1.0), (1.6, 0.0)),
    "JumpGap": ((0.0, 1.0), (1.0, 1.0)),
}


@dataclass
class AblationResult:
    """Success rate per point: ``points`` is the list of ``(variant, value [m])``, ``success`` ``(P,)``."""

    points: tuple[tuple[str, float], ...]
    success: torch.Tensor
    repeats: int
    outcomes: list[Counter] = field(default_factory=list)  # per point: episodes per outcome (:data:`OUTCOMES`)

    def rate(self, variant: str) -> list[tuple[float, float]]:
        """``(value, success rate)`` of one variant."""
        return [(v, float(self.success[i])) for i, (name, v) in enumerate(self.points) if name == variant]

    def table(self) -> str:
        lines = []
        for group, label in ((HEIGHT_VARIANTS, "table height"), (("JumpGap",), "gap")):
            values = sorted({v for name, v in self.points if name in group})
            if not values:
                continue
            lines.append(f"| {label} [cm] | " + " | ".join(f"{100 * v:.0f}" for v in values) + " |")
            lines.append("|---" * (len(values) + 1) + "|")
            for name in group:
                rates = dict(self.rate(name))
                if rates:
                    cells = [f"{rates[v]:.2f}" if v in rates else "-" for v in values]
                    lines.append(f"| {name} | " + " | ".join(cells) + " |")
            lines.append("")
        lines.append(f"({self.repeats} randomised episodes per point)")
        if self.outcomes:
            lines.append("")
            lines.append("| point | outcomes (episodes) |")
            lines.append("|---|---|")
            for (name, v), c in zip(self.points, self.outcomes):
                lines.append(f"| {name} {100 * v:.0f} cm | " + ", ".join(f"{k} {m}" for k, m in c.most_common()) + " |")
        return "\n".join(lines)

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {name: self.rate(name) for name in VARIANTS if self.rate(name)}
        if self.outcomes:
            out["outcomes"] = [[name, v, dict(c)] for (name, v), c in zip(self.points, self.outcomes)]
        return out

    def plot(self, path: str | Path) -> Path:
        """Write the success curves (Fig. S2 A, B layout) as a PNG, with the paper's stated figures
        (:data:`PAPER_STATED`) as open markers of the same colour."""
        from umv_lab.eval import success_plot as sp

        fig, axes = sp.pyplot().subplots(1, 2, figsize=(10, 3.8), sharey=True)
        for ax, group, label in ((axes[0], HEIGHT_VARIANTS, "table height [cm]"), (axes[1], ("JumpGap",), "gap [cm]")):
            for name in group:
                r = self.rate(name)
                if r:
                    line = sp.plot_rates(ax, r, name)
                    sp.plot_stated(ax, PAPER_STATED[name], f"{name}, paper (S4 text)", color=line.get_color())
            sp.style_axes(ax, label)
        axes[0].set_ylabel("success rate [%]")
        axes[0].set_ylim(-5, 105)
        axes[1].set_title(f"two {100 * GAP_TABLE_HEIGHT:.0f} cm tables")
        fig.suptitle(f"jump ablation ({self.repeats} episodes per point)")
        return sp.save(fig, path)


def grid(
    heights: tuple[float, ...] = DEFAULT_HEIGHTS,
    gaps: tuple[float, ...] = DEFAULT_GAPS,
    variants: tuple[str, ...] = VARIANTS,
) -> tuple[tuple[str, float], ...]:
    """The ``(variant, value)`` points of an ablation."""
    unknown = set(variants) - set(VARIANTS)
    if unknown:
        raise ValueError(f"unknown variants {sorted(unknown)}; valid: {', '.join(VARIANTS)}")
    return tuple((v, x) for v in variants for x in (gaps if v == "JumpGap" else heights))


def _layouts(points: tuple[tuple[str, float], ...], n: int, device: torch.device) -> dict[str, torch.Tensor]:
    """Per-env tables ``(N, 2)`` as x ranges and tops, start/goal, and up to 2 target stages ``(N, 2, 3)``
    of ``(x_lo, x_hi, surface)``; ``d0`` ~ U(1.2, 2.0) m."""
    reps = n // len(points)
    kind = torch.tensor([VARIANTS.index(v) for v, _ in points], device=device).repeat(reps)
    value = torch.tensor([x for _, x in points], device=device).repeat(reps)
    d0 = torch.empty(n, device=device).uniform_(1.2, 2.0)
    z = torch.zeros(n, device=device)
    up, down, updown, gap = (kind == i for i in range(4))
    h = torch.where(gap, torch.full_like(value, GAP_TABLE_HEIGHT), value)
    g = torch.where(gap, value, z)
    # table 0: ahead (up, up-down), under the start (down, gap); table 1: the far table of the gap
    t0_lo = torch.where(down | gap, torch.full_like(d0, -3.0), d0)
    t0_hi = torch.where(updown, d0 + 1.5, torch.where(up, d0 + 4.0, d0))
    t1_lo, t1_hi = d0 + g, d0 + g + 4.0
    x_lo = torch.stack((t0_lo, t1_lo), 1)
    x_hi = torch.stack((t0_hi, t1_hi), 1)
    top = torch.stack((h, torch.where(gap, h, z)), 1)
    far_edge = torch.where(gap, t1_lo, t0_hi)
    goal_x = torch.where(up, d0 + 2.5, torch.where(down, d0 + 2.5, far_edge + 2.5))
    stage0 = torch.stack(
        (
            torch.where(down, d0, torch.where(gap, t1_lo, t0_lo)),
            torch.where(down, z + FAR, torch.where(gap, t1_hi, t0_hi)),
            torch.where(down, z, h),
        ),
        1,
    )
    stage1 = torch.stack((t0_hi, z + FAR, z), 1)  # up-down: the ground past the table
    return {
        "x_lo": x_lo,
        "x_hi": x_hi,
        "top": top,
        "goal": torch.stack((goal_x, z), 1),
        "stages": torch.stack((stage0, stage1), 1),
        "num_stages": torch.where(updown, 2, 1),
    }


def _in_stage(env: Any, stage: torch.Tensor) -> torch.Tensor:
    """Both wheels down inside the stage's region ``(x_lo, x_hi, surface)`` ``(N, 3)`` and on its surface."""
    wheels, down = wheel_state(env)
    x, y = wheels[..., 0], wheels[..., 1]
    inside = (x >= stage[:, None, 0]) & (x <= stage[:, None, 1]) & (y.abs() <= TABLE_HALF_WIDTH)
    return (inside & on_surface(wheels[..., 2], stage[:, None, 2].expand_as(x)) & down).all(1)


@torch.no_grad()
def evaluate_jump_ablation(
    env: Any,
    actor: Any,
    points: tuple[tuple[str, float], ...] | None = None,
    seconds: float = 8.0,
    hold_s: float = 1.0,
    command: str = "goal",
    terminations: str = "all",
) -> AblationResult:
    """Run every point of ``points`` (default: :func:`grid`) in ``env.num_envs / len(points)`` parallel envs.
    ``terminations``: ``all`` (every term on, the deployed policy) or ``task`` (as the task file sets them, the
    state of training before Table S10's switches: what an early checkpoint was trained with)."""
    if terminations not in TERMINATIONS:
        raise ValueError(f"unknown terminations '{terminations}'; valid: {', '.join(TERMINATIONS)}")
    points = tuple(points or grid())
    n, dev = env.num_envs, env.device
    if n % len(points):
        raise ValueError(f"num_envs ({n}) must be a multiple of the number of points ({len(points)})")
    env.set_evaluation_mode()
    if terminations == "task":
        env.termination_manager.restore_configured()
    env.reset()
    lay = _layouts(points, n, dev)
    center = torch.stack(((lay["x_lo"] + lay["x_hi"]) / 2, torch.zeros_like(lay["x_lo"])), -1)
    half = torch.stack(((lay["x_hi"] - lay["x_lo"]) / 2, torch.full_like(lay["x_lo"], TABLE_HALF_WIDTH)), -1)
    set_tables(env, center, half, lay["top"])
    everyone = torch.ones(n, dtype=torch.bool, device=dev)
    xy = torch.stack((torch.zeros(n, device=dev), torch.empty(n, device=dev).uniform_(-0.2, 0.2)), 1)
    place_robot(env, everyone, xy, torch.empty(n, device=dev).uniform_(-0.2, 0.2))
    env.command_manager.term(command).set_goal(everyone, lay["goal"])
    obs = env.obs = env.observation_manager.compute()
    stage = torch.zeros(n, dtype=torch.long, device=dev)
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    landed_at = torch.full((n,), -1, dtype=torch.long, device=dev)
    success = torch.zeros(n, dtype=torch.bool, device=dev)
    arange, hold = torch.arange(n, device=dev), int(hold_s / env.step_dt)
    ended_by = EndedBy(env)
    for k in range(int(seconds / env.step_dt)):
        obs, _, _, extras = env.step(act(actor, obs, n))
        ended_by.update(alive, extras["terminated"])
        alive &= ~extras["terminated"]
        current = lay["stages"][arange, stage.clamp(max=1)]
        stage = stage + (alive & (stage < lay["num_stages"]) & _in_stage(env, current)).long()
        newly = (stage >= lay["num_stages"]) & (landed_at < 0)
        landed_at = torch.where(newly, torch.full_like(landed_at, k), landed_at)
        upright = env.robot.projected_gravity[:, 2] < -0.7
        success |= alive & upright & (landed_at >= 0) & (k - landed_at >= hold)
        if k % 50 == 49 and not (alive & ~success).any():
            break
    outcomes = _outcomes(env, lay, success, ended_by, landed_at >= 0, len(points))
    return AblationResult(points, success.float().view(-1, len(points)).mean(0).cpu(), n // len(points), outcomes)


def _outcomes(
    env: Any, lay: dict[str, torch.Tensor], success: torch.Tensor, ended_by: EndedBy, landed: torch.Tensor, p: int
) -> list[Counter]:
    """Episodes per outcome (:data:`OUTCOMES`) of each of the ``p`` points, from the end of the evaluation."""
    wheels, _ = wheel_state(env)
    beside = wheels[:, 0, 1].abs() > TABLE_HALF_WIDTH  # the rear wheel
    success, landed, beside = (t.cpu() for t in (success, landed, beside))
    out = [Counter() for _ in range(p)]
    for i in range(len(success)):  # once per evaluation, after the episodes: not in any step path
        terminated = ended_by.label(i)
        if success[i]:
            what = "success"
        elif terminated:
            what = terminated
        elif landed[i]:
            what = "on the target, not held"
        else:
            what = "beside the table" if beside[i] else "short of the target"
        out[i % p][what] += 1
    return out
