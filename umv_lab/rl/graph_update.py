"""One PPO mini-batch step (gather, forward, loss, backward, clip, Adam) replayed as a CUDA graph.

The networks are small, so on a GPU the update is bound by kernel launches, not arithmetic: rsl-rl's
mini-batch loop launches a few hundred kernels per mini-batch from Python. :class:`GraphedMiniBatch`
captures the whole step of :class:`~umv_lab.rl.fast_ppo.FastPPO` once and replays it per mini-batch;
only the mini-batch indices are copied in between. The mathematics is FastPPO's (same code): one
``randperm`` per update shared by all epochs, as in ``RolloutStorage.mini_batch_generator``.

What a replay reads must live at fixed addresses, so three things are watched:

- the rollout storage, allocated once by rsl-rl, except the advantages, which ``PPO.compute_returns``
  re-assigns every iteration: the graph gathers from the tensors it was captured with, and before each
  update any storage tensor rsl-rl has replaced is copied into its captured one (without this the
  update after the capture trained on the capture iteration's advantages; seen on an H100);
- the optimizer state (the graph is captured after the first, eager update has created it, and
  captured again after a checkpoint load);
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
        self._sources: dict[str, torch.Tensor] = {}

    def _storage_tensors(self) -> dict[str, torch.Tensor]:
        """The rollout storage's current tensors that a mini-batch gathers from, by name."""
        st = self.alg.storage
        out = {f"obs/{k}": v for k, v in st.observations.items()}
        out |= {n: getattr(st, n) for n in ("actions", "values", "advantages", "returns", "actions_log_prob")}
        out |= {f"distribution/{i}": p for i, p in enumerate(st.distribution_params)}
        return out

    def _refresh_sources(self) -> None:
        """Copy every storage tensor that rsl-rl has re-assigned since the capture into the captured one."""
        with torch.inference_mode():  # the storage's tensors are made in the rollout's inference mode
            for name, current in self._storage_tensors().items():
                captured = self._sources.get(name)
                if captured is not None and current is not captured:
                    captured.copy_(current)

    def invalidate(self) -> None:
        """Capture again before the next replay (the optimizer state or the storage was replaced)."""
        self.graph = None

    def _batch(self) -> RolloutStorage.Batch:
        """The mini-batch ``idx`` gathered from the captured storage tensors."""
        src, idx = self._sources, self.idx
        obs = {k.split("/", 1)[1]: v.flatten(0, 1)[idx] for k, v in src.items() if k.startswith("obs/")}
        dist = [v for k, v in src.items() if k.startswith("distribution/")]
        return RolloutStorage.Batch(
            observations=TensorDict(obs, batch_size=[idx.numel()], device=idx.device),
            actions=src["actions"].flatten(0, 1)[idx],
            values=src["values"].flatten(0, 1)[idx],
            advantages=src["advantages"].flatten(0, 1)[idx],
            returns=src["returns"].flatten(0, 1)[idx],
            old_actions_log_prob=src["actions_log_prob"].flatten(0, 1)[idx],
            old_distribution_params=tuple(p.flatten(0, 1)[idx] for p in dist),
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
        self._sources = self._storage_tensors()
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
        else:
            self._refresh_sources()
        self.sums.zero_()
        for _ in range(alg.num_learning_epochs):
            for i in range(alg.num_mini_batches):
                self.idx.copy_(perm[i * mini : (i + 1) * mini])
                self.graph.replay()
        return self.sums / (alg.num_learning_epochs * alg.num_mini_batches)
