"""PPO with rsl-rl's mathematics and an update that never waits for the GPU.

rsl-rl's ``PPO.update`` reads five scalars back to the host per mini-batch (the KL test of the
adaptive learning rate and three losses), so the CPU waits for the GPU 100 times per iteration and
cannot queue work ahead. ``FastPPO`` computes the same losses with the learning rate as a device
tensor (the adaptive rule evaluated with ``torch.where``), keeps the loss sums on the device, and
uses the fused Adam kernel; the only host reads happen once, after the last mini-batch. Acting draws
its Gaussian sample as ``randn * std + mean`` (the same numbers as rsl-rl's ``torch.normal``, without
its host-side check of ``std``: one synchronisation per policy step less); storage is rsl-rl's own.
Select it with ``agent.algorithm.class_name: umv_lab.rl.fast_ppo:FastPPO``. With
``cuda_graph_update: true`` (the task files' setting; the constructor's default is off) every mini-batch
step after the first update replays on CUDA as one CUDA graph (``umv_lab/rl/graph_update.py``).
Recurrent models, RND, symmetry, mixed precision, multi-GPU runs and actors other than rsl-rl's MLP/CNN
models fall back to rsl-rl's act and update.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from itertools import chain
from typing import Any

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.modules import GaussianDistribution
from tensordict import TensorDict
from torch import nn

from umv_lab.rl.graph_update import GraphedMiniBatch
from umv_lab.utils.cuda_graphs import describe_failure, report_host_syncs


class FastPPO(PPO):
    """rsl-rl PPO with a host-sync-free mini-batch loop (same losses, gradients and schedule)."""

    def __init__(self, *args: Any, cuda_graph_update: bool = False, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._lr = torch.tensor(float(self.learning_rate), device=self.device)
        self._graphed: GraphedMiniBatch | None = None
        use_graph = cuda_graph_update and torch.device(self.device).type == "cuda" and self._fast_path()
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
                capturable=use_graph,
            )
        else:
            for group in self.optimizer.param_groups:
                group["lr"] = self._lr
            use_graph = False  # a foreign optimizer may not be capturable
        self._use_graph = use_graph
        self._updates = 0

    def _fast_path(self) -> bool:
        actor = self.actor
        mlp_actor = hasattr(actor, "get_latent") and hasattr(actor, "mlp") and actor.distribution is not None
        return mlp_actor and not (
            actor.is_recurrent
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

    def _update_action_distribution(self, obs: Any) -> None:
        """Set the actor's action distribution for ``obs``: ``actor(obs, stochastic_output=True)`` (rsl-rl's
        MLP and CNN models) without its sample."""
        actor = self.actor
        actor.distribution.update(actor.mlp(actor.get_latent(obs)))

    def _sample_actions(self) -> torch.Tensor:
        """A sample of the current action distribution, drawn without synchronising.

        ``torch.normal(mean, std)`` (rsl-rl's Gaussian sample) checks ``std >= 0`` on the host, a
        synchronisation every policy step and the op that broke the CUDA-graph capture of the update on
        an H200. It computes ``normal(0, 1) * std + mean``; so does this, from the same generator, so the
        numbers are the same. Other distributions sample as rsl-rl does.
        """
        dist = self.actor.distribution
        if isinstance(dist, GaussianDistribution):
            mean = dist.mean
            return torch.randn_like(mean) * dist.std + mean
        return dist.sample()

    def act(self, obs: TensorDict) -> torch.Tensor:
        """rsl-rl's ``PPO.act`` (sample actions, record the transition) with the sync-free sample."""
        if not self._fast_path():
            return super().act(obs)
        self.transition.hidden_states = (None, None)
        self._update_action_distribution(obs)
        self.transition.actions = self._sample_actions().detach()
        self.transition.values = self.critic(obs).detach()
        self.transition.actions_log_prob = self.actor.get_output_log_prob(self.transition.actions).detach()
        self.transition.distribution_params = tuple(p.detach() for p in self.actor.output_distribution_params)
        self.transition.observations = obs
        return self.transition.actions

    def train_mini_batch(self, batch: Any, adaptive: bool) -> torch.Tensor:
        """One optimisation step on ``batch`` with rsl-rl's PPO loss (and the adaptive learning-rate step);
        gradients must be zero or None. Returns ``(value_loss, surrogate, entropy)`` ``(3,)``, detached."""
        self._update_action_distribution(batch.observations)
        self._sample_actions()  # rsl-rl draws (and discards) a sample here: same random stream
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
        loss.backward()
        nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
        nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
        self.optimizer.step()
        return torch.stack((value_loss.detach(), surrogate.detach(), entropy.detach()))

    def _eager_losses(self, adaptive: bool) -> torch.Tensor:
        sums = torch.zeros(3, device=self.device)
        count = 0
        # Before the first capture, name any host synchronisation in the step (it would break the capture).
        watch = self._use_graph and self._updates == 0
        for batch in self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs):
            self.optimizer.zero_grad()
            with report_host_syncs(watch):
                sums += self.train_mini_batch(batch, adaptive)
            count += 1
        return sums / max(count, 1)

    @contextmanager
    def _warmup_stream(self) -> Iterator[None]:
        """Where the eager update runs: a side stream before a CUDA-graph capture (as capture asks), else here."""
        if not (self._use_graph and torch.device(self.device).type == "cuda"):
            yield
            return
        side = torch.cuda.Stream(device=self.device)
        side.wait_stream(torch.cuda.current_stream(self.device))
        with torch.cuda.stream(side):
            yield
        torch.cuda.current_stream(self.device).wait_stream(side)

    def _graphed_losses(self, adaptive: bool) -> torch.Tensor | None:
        """The update as CUDA-graph replays (after the first, eager update has created the optimizer state);
        None if the capture fails, which then switches the graph off for good."""
        if self._graphed is None:
            self._graphed = GraphedMiniBatch(self)
        try:
            return self._graphed.run(adaptive)
        except RuntimeError as e:  # keep training: a failed capture has changed nothing
            if self._graphed.graph is not None:
                raise
            print(f"[umv_lab] CUDA-graph capture of the PPO update failed, updating eagerly: {describe_failure(e)}")
            self._use_graph, self._graphed = False, None
            self.optimizer.zero_grad(set_to_none=True)
            return None

    def update(self) -> dict[str, float]:
        """One PPO update over the stored rollout; returns the mean losses."""
        if not self._fast_path():
            self.learning_rate = float(self._lr)
            out = super().update()
            self._lr.fill_(float(self.learning_rate))
            return out
        adaptive = self.desired_kl is not None and self.schedule == "adaptive"
        means = self._graphed_losses(adaptive) if self._use_graph and self._updates > 0 else None
        if means is None:
            with self._warmup_stream():
                means = self._eager_losses(adaptive)
        self._updates += 1
        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        if self._graphed is not None:
            self._graphed.restore_buffers()
        self.storage.clear()
        value, surrogate_mean, entropy_mean = means.tolist()  # the one host read
        self.learning_rate = float(self._lr)
        return {"value": value, "surrogate": surrogate_mean, "entropy": entropy_mean}

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        """Load as rsl-rl does, then put the (possibly float) loaded learning rate back into the tensor and
        keep this run's ``capturable`` setting: ``load_state_dict`` takes the saved run's, and a checkpoint
        written on the CPU would otherwise switch a GPU run's graphed update off (seen on an H200)."""
        out = super().load(loaded_dict, load_cfg, strict)
        lr = self.optimizer.param_groups[0]["lr"]
        self._lr.fill_(float(lr))
        for group in self.optimizer.param_groups:
            group["lr"] = self._lr
            if "capturable" in group:
                group["capturable"] = self._use_graph
            if self._use_graph:  # a capturable Adam keeps its step counts on the parameters' device
                for param in group["params"]:
                    state = self.optimizer.state.get(param, {})
                    if "step" in state:
                        state["step"] = state["step"].to(device=param.device, dtype=torch.float32)
        self.learning_rate = float(self._lr)
        if self._graphed is not None:  # new optimizer state tensors: capture again
            self._graphed.invalidate()
        return out
