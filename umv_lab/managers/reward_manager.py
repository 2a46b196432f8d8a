"""Reward manager: weighted sum of reward terms times the policy step, with per-episode sums."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError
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
        self._dt = float(getattr(env, "step_dt", 0.0))  # weights * dt are cached for this dt
        # one column per term: the step's weighted values and their episode sums (dicts are column views)
        self._weighted = torch.zeros(n, len(self.names), device=dev)
        self._sums = torch.zeros(n, len(self.names), device=dev)
        self._w_dt = self._weights_times(self._dt)
        self._zero = torch.zeros(n, device=dev)
        self.step_values = dict(zip(self.names, self._weighted.unbind(1)))
        self.episode_sums = dict(zip(self.names, self._sums.unbind(1)))
        self.reward = torch.zeros(n, device=dev)
        self._stats = LastEpisodeStat(self.names, n, dev)

    def _weights_times(self, dt: float) -> torch.Tensor:
        return torch.tensor([self.weights[k] * dt for k in self.names], device=self.env.device)

    @property
    def step_table(self) -> torch.Tensor:
        """This step's weighted term values ``(N, K)`` in ``names`` order (overwritten by the next step)."""
        return self._weighted

    def set_weight(self, name: str, weight: float) -> None:
        if name not in self.weights:
            raise KeyError(f"unknown reward term '{name}'; valid: {', '.join(self.names)}")
        if self.weights[name] != float(weight):
            self.weights[name] = float(weight)
            self._w_dt[self.names.index(name)] = float(weight) * self._dt
            self.env.invalidate_step_graph()  # weights are baked into a captured step

    def compute(self, dt: float) -> torch.Tensor:
        """This step's reward ``(N,)``; also accumulates each term's episode sum.

        Terms of weight 0 are not evaluated (their column is zero); the rest are stacked and weighted
        in one go, so the manager adds a handful of kernels whatever the number of terms.
        """
        if not self.terms:
            return self.reward
        cols = [t(self.env).float() if self.weights[t.name] != 0.0 else self._zero for t in self.terms]
        if dt != self._dt:  # a new step length (never inside a captured step)
            self._dt = float(dt)
            self._w_dt = self._weights_times(self._dt)
        torch.mul(torch.stack(cols, 1), self._w_dt, out=self._weighted)
        self._sums += self._weighted
        torch.sum(self._weighted, 1, out=self.reward)
        return self.reward

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        self._stats.record(env_mask, self._sums / self.env.max_episode_length_s)
        self._sums.mul_((~env_mask).float().unsqueeze(1))
        for t in self.terms:
            t.reset(env_mask)
        return {f"Episode_Reward/{n}": v for n, v in self._stats.means().items()}

    def summary(self) -> str:
        rows = [(t.name, t.func_name, f"{self.weights[t.name]:g}") for t in self.terms]
        return format_table("rewards", ("term", "func", "weight"), rows)
