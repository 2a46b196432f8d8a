"""``umv eval suite=effort``: when and on which joints a policy's PD commands leave the motor-effort limit.

Any task: ``repeats`` envs (default 64) play the deterministic policy for ``seconds`` (default 3) from the task's
own starts, with every termination on (``terminations=task``: as the task file sets them) except the effort
term itself, whose threshold is only measured: each step, per actuated joint, ``|tau_cmd|`` over the limit the
task's ``motor_effort`` term applies (its ``ratio`` times the stall torque or the present torque envelope; without
such a term: 1x the envelope), read after the step as the term reads it. Per 0.1 s of episode time: the
fraction of live env-steps over the limit and each joint's peak and mean ratio; and the fraction of episodes that
the term would have ended. Episodes that end re-start (auto-reset) and are counted again from their time 0. A
step whose motors still hold the previous setpoints (Table S8's action delay, after a reset) reads those.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.mdp.terminations import motor_effort_threshold

BIN_S = 0.1  # [s] of episode time per row
EFFORT_TERM = "motor_effort"


@dataclass
class EffortProfile:
    """Per bin of episode time: env-steps seen, the fraction over the limit, each joint's peak and mean ratio."""

    joint_names: tuple[str, ...]
    ratio: float
    reference: str
    steps: torch.Tensor  # (B,)
    over: torch.Tensor  # (B,) fraction of env-steps with some joint over the limit
    peak: torch.Tensor  # (B, J)
    mean: torch.Tensor  # (B, J)
    episodes: int
    episodes_over: int

    def summary(self) -> dict[str, Any]:
        seen = self.steps > 0
        over_steps = float((self.over * self.steps).sum() / self.steps.sum().clamp(min=1))
        return {
            "suite": "effort",
            "limit": f"{self.ratio:g}x {self.reference}",
            "episodes": self.episodes,
            "episodes_over": self.episodes_over,
            "fraction_of_episodes_over": self.episodes_over / max(self.episodes, 1),
            "fraction_of_steps_over": over_steps,
            "peak_ratio": {j: float(self.peak[seen, i].max()) for i, j in enumerate(self.joint_names)},
        }

    def table(self) -> str:
        names = " | ".join(f"{j} peak / mean" for j in self.joint_names)
        lines = [f"| t [s] | env-steps | over the limit | {names} |", "|---" * (3 + len(self.joint_names)) + "|"]
        for b in torch.nonzero(self.steps > 0).flatten().tolist():
            cells = " | ".join(
                f"{float(self.peak[b, i]):.2f} / {float(self.mean[b, i]):.2f}" for i in range(len(self.joint_names))
            )
            lines.append(f"| {b * BIN_S:.1f} | {int(self.steps[b])} | {float(self.over[b]):.2f} | {cells} |")
        lines.append(f"- limit: {self.ratio:g}x the {self.reference} torque; ratios are |tau_cmd| over that limit")
        return "\n".join(lines)


def _effort_setting(env: Any) -> tuple[float, str]:
    """The ``ratio`` and ``reference`` of the task's effort term (or 1x the envelope), the term then switched off."""
    tm = env.termination_manager
    if EFFORT_TERM not in tm.names:
        return 1.0, "envelope"
    params = tm.term(EFFORT_TERM).params
    tm.set_enabled(EFFORT_TERM, False)
    return float(params.get("ratio", 1.0)), str(params.get("reference", "envelope"))


def effort_ratios(env: Any, ratio: float, reference: str) -> torch.Tensor:
    """``(N, J)`` |PD command| over the effort limit (``mdp.terminations.motor_effort_limit``'s) per joint."""
    return env.sim.actuator.tau_cmd.abs() / motor_effort_threshold(env, ratio, reference).clamp(min=1e-6)


@torch.no_grad()
def effort_profile(env: Any, actor: Any, seconds: float = 3.0, task_terminations: bool = False) -> EffortProfile:
    """Play ``actor`` for ``seconds`` in ``env`` (module doc) and bin the effort ratios by episode time."""
    from umv_lab.rl.policy import act

    env.set_evaluation_mode()
    if task_terminations:
        env.termination_manager.restore_configured()
    ratio, reference = _effort_setting(env)
    motor_effort_threshold(env, ratio, reference)  # a bad reference fails here, before the loop
    n, dev = env.num_envs, env.device
    bins = max(1, round(seconds / BIN_S))
    joints = len(env.sim.actuator.joint_names)
    steps = torch.zeros(bins, device=dev)
    over = torch.zeros(bins, device=dev)
    peak = torch.zeros(bins * joints, device=dev)
    total = torch.zeros(bins, joints, device=dev)
    hit = torch.zeros(n, dtype=torch.bool, device=dev)
    episodes = torch.zeros((), dtype=torch.long, device=dev)
    episodes_over = torch.zeros((), dtype=torch.long, device=dev)
    cols = torch.arange(joints, device=dev)
    ones = torch.ones(n, device=dev)
    obs = env.reset()
    for _ in range(round(seconds / env.step_dt)):
        b = (env.episode_length_buf * env.step_dt / BIN_S).long().clamp(max=bins - 1)
        obs, _, dones, _ = env.step(act(actor, obs, n))
        r = effort_ratios(env, ratio, reference)
        beyond = (r > 1.0).any(1)
        steps.index_add_(0, b, ones)
        over.index_add_(0, b, beyond.float())
        total.index_add_(0, b, r)
        peak.scatter_reduce_(0, (b.unsqueeze(1) * joints + cols).flatten(), r.flatten(), "amax")
        hit |= beyond
        episodes += dones.sum()
        episodes_over += (hit & dones).sum()
        hit &= ~dones
    episodes += (env.episode_length_buf > 0).sum()  # those still running at the end (not one just reset)
    episodes_over += hit.sum()
    seen = steps.clamp(min=1)
    return EffortProfile(
        joint_names=tuple(env.sim.actuator.joint_names),
        ratio=ratio,
        reference=reference,
        steps=steps.cpu(),
        over=(over / seen).cpu(),
        peak=peak.view(bins, joints).cpu(),
        mean=(total / seen.unsqueeze(1)).cpu(),
        episodes=int(episodes),
        episodes_over=int(episodes_over),
    )
