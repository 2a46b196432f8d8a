"""PPO with rsl-rl's mathematics and an update that never waits for the GPU.

rsl-rl's ``PPO.update`` reads five scalars back to the host per mini-batch (the KL test of the
adaptive learning rate and three losses), so the CPU waits for the GPU 100 times per iteration and
cannot queue work ahead. ``FastPPO`` computes the same losses with the learning rate as a device
tensor (the adaptive rule evaluated with ``torch.where``), keeps the loss sums on the device, and
uses the fused Adam kernel; the only host reads happen once, after the last mini-batch. Acting and
storage are rsl-rl's own. Select it with ``agent.algorithm.class_name: umv_lab.rl.fast_ppo:FastPPO``.
Recurrent models, RND, symmetry, mixed precision and multi-GPU runs fall back to rsl-rl's update.
"""

from __future__ import annotations

from itertools import chain
from typing import Any

import torch
from rsl_rl.algorithms import PPO
from torch import nn


class FastPPO(PPO):
    """rsl-rl PPO with a host-sync-free mini-batch loop (same losses, gradients and schedule)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._lr = torch.tensor(float(self.learning_rate), device=self.device)
        params = list(chain(self.actor.parameters(), self.critic.parameters()))
        if isinstance(self.optimizer, torch.optim.Adam) and type(self.optimizer) is torch.optim.Adam:
            defaults = self.optimizer.defaults
            self.optimizer = torch.optim.Adam(
                params,
                lr=self._lr,
                betas=defaults["betas"],
                eps=defaults["eps"],
                weight_decay=defaults["weight_decay"],
                fused=True,
            )
        else:
            for group in self.optimizer.param_groups:
                group["lr"] = self._lr

    def _fast_path(self) -> bool:
        return not (
            self.actor.is_recurrent
            or self.critic.is_recurrent
            or self.rnd
            or self.symmetry
            or self.is_multi_gpu
            or self.use_mixed_precision
            or self.normalize_advantage_per_mini_batch
        )

    def _adapt_learning_rate(self, kl_mean: torch.Tensor) -> None:
        """rsl-rl's adaptive rule (divide by 1.5 above 2x the target KL, multiply below half) on the device."""
        lr = self._lr
        lower = torch.clamp(lr / 1.5, min=1e-5)
        higher = torch.clamp(lr * 1.5, max=1e-2)
        new = torch.where(
            kl_mean > self.desired_kl * 2.0,
            lower,
            torch.where((kl_mean < self.desired_kl / 2.0) & (kl_mean > 0.0), higher, lr),
        )
        lr.copy_(new)

    def update(self) -> dict[str, float]:
        """One PPO update over the stored rollout; returns the mean losses."""
        if not self._fast_path():
            self.learning_rate = float(self._lr)
            out = super().update()
            self._lr.fill_(float(self.learning_rate))
            return out
        sums = torch.zeros(3, device=self.device)
        count = 0
        adaptive = self.desired_kl is not None and self.schedule == "adaptive"
        for batch in self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs):
            self.actor(batch.observations, stochastic_output=True)
            log_prob = self.actor.get_output_log_prob(batch.actions)
            values = self.critic(batch.observations)
            entropy = self.actor.output_entropy.mean()
            if adaptive:
                with torch.no_grad():
                    new_params = self.actor.output_distribution_params
                    kl = self.actor.get_kl_divergence(batch.old_distribution_params, new_params)
                    self._adapt_learning_rate(kl.mean())
            advantages = batch.advantages.squeeze()
            ratio = torch.exp(log_prob - batch.old_actions_log_prob.squeeze())
            clipped_ratio = ratio.clamp(1.0 - self.clip_param, 1.0 + self.clip_param)
            surrogate = torch.maximum(-advantages * ratio, -advantages * clipped_ratio).mean()
            if self.use_clipped_value_loss:
                clipped = batch.values + (values - batch.values).clamp(-self.clip_param, self.clip_param)
                value_loss = torch.maximum((values - batch.returns).square(), (clipped - batch.returns).square()).mean()
            else:
                value_loss = (batch.returns - values).square().mean()
            loss = surrogate + self.value_loss_coef * value_loss - self.entropy_coef * entropy
            self.optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
            nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
            self.optimizer.step()
            sums += torch.stack((value_loss.detach(), surrogate.detach(), entropy.detach()))
            count += 1
        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        self.storage.clear()
        value, surrogate_mean, entropy_mean = (sums / max(count, 1)).tolist()  # the one host read
        self.learning_rate = float(self._lr)
        return {"value": value, "surrogate": surrogate_mean, "entropy": entropy_mean}

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        """Load as rsl-rl does, then put the (possibly float) loaded learning rate back into the tensor."""
        out = super().load(loaded_dict, load_cfg, strict)
        lr = self.optimizer.param_groups[0]["lr"]
        self._lr.fill_(float(lr))
        for group in self.optimizer.param_groups:
            group["lr"] = self._lr
        self.learning_rate = float(self._lr)
        return out
