"""Run a policy in N environments and gather episode statistics, all batched on the env's device."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import torch

Policy = Callable[[dict[str, torch.Tensor]], torch.Tensor]


@dataclass
class PlayResult:
    """Statistics of the episodes that finished while playing (and of those still running at the end)."""

    num_envs: int
    steps: int
    step_dt: float
    episodes: int
    mean_return: float
    mean_length_s: float
    terminations: dict[str, float]  # term -> fraction of finished episodes it ended
    reward_terms: dict[str, float]  # term -> mean per-episode sum over finished episodes
    metrics: dict[str, float]  # extras["log"] Metrics/<command>/<metric>: each env's latest episode (cut at the end)
    running_mean_return: float  # partial returns of the episodes still running
    running_mean_length_s: float
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "extra"} | self.extra

    def table(self) -> str:
        """Human-readable summary."""
        lines = [
            f"played {self.num_envs} envs x {self.steps} steps ({self.steps * self.step_dt:.1f} s): "
            f"{self.episodes} episodes finished",
        ]
        if self.episodes:
            lines.append(f"  mean return        {self.mean_return:10.3f}")
            lines.append(f"  mean length        {self.mean_length_s:10.2f} s")
        else:
            lines.append("  no episode finished; partial returns of the running episodes:")
        lines.append(
            f"  running episodes   return {self.running_mean_return:.3f}, length {self.running_mean_length_s:.2f} s"
        )
        if self.episodes:
            lines.append("  terminations (fraction of finished episodes):")
            lines += [f"    {k:<22} {v:6.3f}" for k, v in self.terminations.items()]
            lines.append("  reward terms (mean sum per finished episode):")
            lines += [f"    {k:<22} {v:10.4f}" for k, v in self.reward_terms.items()]
        if self.metrics:
            lines.append("  task metrics (extras['log'], each env's latest episode, running ones cut at the end):")
            lines += [f"    {k:<36} {v:8.4f}" for k, v in self.metrics.items()]
        return "\n".join(lines)

    def json_line(self) -> str:
        return json.dumps(self.as_dict())


@torch.no_grad()
def play(env: Any, policy: Policy, seconds: float, recorder: Any | None = None) -> PlayResult:
    """Reset every env, step ``seconds`` of policy time with ``policy(obs) -> action``, return statistics.

    ``recorder.capture(reward, dones, extras)`` (an :class:`~umv_lab.replay.episode.EpisodeRecorder`) runs
    after each step. Counters live on the device; the host reads them once at the end.
    """
    n, dev = env.num_envs, env.device
    steps = max(1, round(seconds / env.step_dt))
    term_names = list(env.termination_manager.names)
    reward_names = list(env.reward_manager.names)
    ret = torch.zeros(n, device=dev)
    length = torch.zeros(n, device=dev)
    term_sums = torch.zeros(n, len(reward_names), device=dev)
    finished = torch.zeros((), device=dev)
    fin_return = torch.zeros((), device=dev)
    fin_length = torch.zeros((), device=dev)
    fin_terms = torch.zeros(len(reward_names), device=dev)
    fin_ends = torch.zeros(len(term_names), device=dev)
    extras: dict[str, Any] = {"log": {}}
    obs = env.reset()
    for _ in range(steps):
        obs, reward, dones, extras = env.step(policy(obs))
        ret += reward
        length += 1
        term_sums += env.reward_manager.step_table
        done = dones.float()
        finished += done.sum()
        fin_return += (ret * done).sum()
        fin_length += (length * done).sum()
        fin_terms += (term_sums * done.unsqueeze(1)).sum(0)
        if term_names:
            ends = env.termination_manager.table & dones.unsqueeze(1)
            fin_ends += ends.float().sum(0)
        if recorder is not None:
            recorder.capture(reward, dones, extras)
        keep = 1.0 - done
        ret *= keep
        length *= keep
        term_sums *= keep.unsqueeze(1)
    # close the running episodes of the command terms: their logs (the extras["log"] "Metrics/..." entries of
    # an episode end) then cover every env's latest episode; then reset the env to leave it consistent.
    # Episodes that began in the very last step (one step old) are not closed: they would report the error
    # of a robot at rest under a fresh command.
    running_long = env.episode_length_buf > 1
    closing = env.command_manager.reset(running_long)
    metrics = {k: float(v) for k, v in {**extras.get("log", {}), **closing}.items() if k.startswith("Metrics/")}
    env.reset()
    count = max(float(finished), 1.0)
    running = (length > 0).float()
    n_running = max(float(running.sum()), 1.0)
    return PlayResult(
        num_envs=n,
        steps=steps,
        step_dt=float(env.step_dt),
        episodes=int(finished),
        mean_return=float(fin_return) / count,
        mean_length_s=float(fin_length) / count * env.step_dt,
        terminations={k: float(v) / count for k, v in zip(term_names, fin_ends)},
        reward_terms={k: float(v) / count for k, v in zip(reward_names, fin_terms)},
        metrics=metrics,
        running_mean_return=float((ret * running).sum()) / n_running,
        running_mean_length_s=float((length * running).sum()) / n_running * env.step_dt,
    )
