"""Reward manager: weighted sum of reward terms times the policy step, with per-episode sums."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.errors import ConfigError
from umv_lab.managers.term import LastEpisodeStat, format_table, parse_terms


class RewardManager:
    """``r = sum_i w_i * f_i(env) * dt`` (Isaac Lab's convention, which the paper's weights assume).

    Logged per term: the episode sum divided by the maximum episode length in seconds, for each
    environment's latest finished episode (``Episode_Reward/<term>``). Weights can change at run
    time (reward curricula) through :meth:`set_weight`; terms of weight 0 are not computed.
    """

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        self.terms = parse_terms("reward", cfg, "rewards", {"weight": None}, env)
        for t in self.terms:
            if not isinstance(t.settings["weight"], (int, float)):
                raise ConfigError(f"rewards.{t.name}: 'weight' must be a number, got {t.settings['weight']!r}")
        n, dev = env.num_envs, env.device
        self.names = [t.name for t in self.terms]
        self.weights = {t.name: float(t.settings["weight"]) for t in self.terms}
        self.episode_sums = {name: torch.zeros(n, device=dev) for name in self.names}
        self.step_values = {name: torch.zeros(n, device=dev) for name in self.names}
        self.reward = torch.zeros(n, device=dev)
        self._stats = LastEpisodeStat(self.names, n, dev)

    def set_weight(self, name: str, weight: float) -> None:
        if name not in self.weights:
            raise KeyError(f"unknown reward term '{name}'; valid: {', '.join(self.names)}")
        if self.weights[name] != float(weight):
            self.weights[name] = float(weight)
            _invalidate(self.env)

    def compute(self, dt: float) -> torch.Tensor:
        """This step's reward ``(N,)``; also accumulates each term's episode sum."""
        self.reward.zero_()
        for t in self.terms:
            w = self.weights[t.name]
            if w == 0.0:
                self.step_values[t.name].zero_()
                continue
            value = t(self.env).float() * (w * dt)
            self.step_values[t.name].copy_(value)
            self.episode_sums[t.name] += value
            self.reward += value
        return self.reward

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        length_s = self.env.max_episode_length_s
        self._stats.record(env_mask, {n: s / length_s for n, s in self.episode_sums.items()})
        keep = (~env_mask).float()
        for s in self.episode_sums.values():
            s.mul_(keep)
        for t in self.terms:
            t.reset(env_mask)
        return {f"Episode_Reward/{n}": v for n, v in self._stats.means().items()}

    def summary(self) -> str:
        rows = [(t.name, t.func_name, f"{self.weights[t.name]:g}") for t in self.terms]
        return format_table("rewards", ("term", "func", "weight"), rows)


def _invalidate(env: Any) -> None:
    """Weights are Python numbers baked into a captured step: ask for a new capture."""
    hook = getattr(env, "invalidate_step_graph", None)
    if hook is not None:
        hook()
