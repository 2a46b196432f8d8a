"""One PPO mini-batch step (gather, forward, loss, backward, clip, Adam) replayed as a CUDA graph.

The networks are small, so on a GPU the update is bound by kernel launches, not arithmetic: rsl-rl's
mini-batch loop launches a few hundred kernels per mini-batch from Python. :class:`GraphedMiniBatch`
captures the whole step of :class:`~umv_lab.rl.fast_ppo.FastPPO` once and replays it per mini-batch;
only the mini-batch indices are copied in between. The mathematics is FastPPO's (same code): one
``randperm`` per update shared by all epochs, as in ``RolloutStorage.mini_batch_generator``.

What a replay reads must live at fixed addresses, so three things are watched:

- the rollout storage (allocated once by rsl-rl) and the optimizer state (the graph is captured after
  the first, eager update has created it, and captured again after a checkpoint load);
- the gradients, which belong to the graph after capture (they are never set to None again);
- buffers that rsl-rl re-assigns instead of updating in place (``EmpiricalNormalization._std``): after
  each normaliser update their new values are copied back into the captured tensors.
"""

from __future__ import annotations

from typing import Any

import torch
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from umv_lab.utils.cuda_graphs import capture


class GraphedMiniBatch:
    """Captures ``alg``'s mini-batch step on first use and replays it for every mini-batch."""

    def __init__(self, alg: Any) -> None:
        self.alg = alg
        self.graph: torch.cuda.CUDAGraph | None = None
        self.idx: torch.Tensor | None = None
        self.sums = torch.zeros(3, device=alg.device)
        self._buffers: list[tuple[torch.nn.Module, str, torch.Tensor]] = []

    def invalidate(self) -> None:
        """Capture again before the next replay (the optimizer state or the storage was replaced)."""
        self.graph = None

    def _batch(self) -> RolloutStorage.Batch:
        st, idx = self.alg.storage, self.idx
        obs = st.observations.flatten(0, 1)
        return RolloutStorage.Batch(
            observations=TensorDict({k: v[idx] for k, v in obs.items()}, batch_size=[idx.numel()], device=idx.device),
            actions=st.actions.flatten(0, 1)[idx],
            values=st.values.flatten(0, 1)[idx],
            advantages=st.advantages.flatten(0, 1)[idx],
            returns=st.returns.flatten(0, 1)[idx],
            old_actions_log_prob=st.actions_log_prob.flatten(0, 1)[idx],
            old_distribution_params=tuple(p.flatten(0, 1)[idx] for p in st.distribution_params),
        )

    def _capture(self, adaptive: bool) -> None:
        alg = self.alg
        alg.optimizer.zero_grad(set_to_none=True)  # backward inside the capture allocates graph-owned grads
        self._buffers = [
            (m, name, buf)
            for net in (alg.actor, alg.critic)
            for m in net.modules()
            for name, buf in m._buffers.items()
            if buf is not None
        ]
        graph = torch.cuda.CUDAGraph()
        with capture(graph):
            self.sums += alg.train_mini_batch(self._batch(), adaptive)
        self.graph = graph

    def restore_buffers(self) -> None:
        """Copy re-assigned module buffers back into the tensors the graph reads."""
        for module, name, captured in self._buffers:
            current = module._buffers.get(name)
            if current is not None and current is not captured:
                captured.copy_(current)
                module._buffers[name] = captured

    def run(self, adaptive: bool) -> torch.Tensor:
        """All epochs over all mini-batches; returns the mean (value, surrogate, entropy) losses ``(3,)``."""
        alg, st = self.alg, self.alg.storage
        mini = st.num_envs * st.num_transitions_per_env // alg.num_mini_batches
        if self.idx is None or self.idx.numel() != mini:
            self.idx = torch.zeros(mini, dtype=torch.long, device=alg.device)
            self.graph = None
        perm = torch.randperm(alg.num_mini_batches * mini, device=alg.device)
        if self.graph is None:
            self._capture(adaptive)
        self.sums.zero_()
        for _ in range(alg.num_learning_epochs):
            for i in range(alg.num_mini_batches):
                self.idx.copy_(perm[i * mini : (i + 1) * mini])
                self.graph.replay()
        return self.sums / (alg.num_learning_epochs * alg.num_mini_batches)
