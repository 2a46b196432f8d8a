"""CUDA-graph replay of the environment step: the manager layer at the cost of two graph launches.

A step has two device phases around the (eager, Python-deciding) curriculum: physics phase (actions,
substeps, terminations, rewards) and reset phase (resets, events, commands, observations). Each is
captured once with ``torch.cuda.graph``; Warp's launches (the solver substeps, resets, model
notifications) are captured inline in the same graph because Warp launches on torch's stream and is
told about the external capture. A Python-side change of the task (a reward weight, a termination
switched on) invalidates the graphs, which are captured again before the next step.

The env hands its phases over as :class:`StepPhases`; this module knows nothing else of the env.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import torch
import warp as wp

from umv_lab.utils.cuda_graphs import capture, describe_failure

StepResult = tuple[dict[str, torch.Tensor], torch.Tensor, torch.Tensor, dict[str, Any]]


@dataclass(frozen=True)
class StepPhases:
    """The env's step as phases: ``eager(action)`` is ``physics(action)``, ``between()``, ``result(reset())``.

    ``physics`` and ``reset`` are device work only (capturable); ``reset`` returns the episode logs (0-d
    tensors); ``between`` makes the step's Python decisions (step counter, curriculum); ``result(logs)``
    gives observations, reward, dones and extras from the env's buffers.
    """

    physics: Callable[[torch.Tensor], None]
    between: Callable[[], None]
    reset: Callable[[], dict[str, torch.Tensor]]
    result: Callable[[dict[str, Any]], StepResult]
    eager: Callable[[torch.Tensor], StepResult]


def capture_env_graph(sim: Any, fn: Callable[[], None], pool: Any = None) -> torch.cuda.CUDAGraph:
    """Capture ``fn`` (torch ops and Warp launches of simulation ``sim``) as one CUDA graph on its stream."""
    graph = torch.cuda.CUDAGraph()
    sim.inline_launches = True
    try:
        with capture(graph, pool=pool, stream=sim.torch_stream):
            wp.capture_begin(device=sim.device, stream=sim.warp_stream, external=True)
            try:
                fn()
            finally:
                wp.capture_end(device=sim.device, stream=sim.warp_stream)
    finally:
        sim.inline_launches = False
    return graph


class StepGraph:
    """Captures and replays the physics and reset phases of a step on CUDA; the rest runs eagerly."""

    WARMUP_STEPS = 3  # eager steps before the first capture (cuBLAS/cuRAND handles, lazy inits)

    def __init__(self, sim: Any, action_shape: tuple[int, int], phases: StepPhases) -> None:
        self.sim = sim
        self.phases = phases
        self.action = torch.zeros(action_shape, device=sim.torch_device)
        self.graphs: tuple[torch.cuda.CUDAGraph, torch.cuda.CUDAGraph] | None = None
        self.log_keys: list[str] = []
        self.log_vec: torch.Tensor | None = None
        self.captures = 0
        self._warmup = self.WARMUP_STEPS
        self.failed: str | None = None

    def invalidate(self) -> None:
        """Capture again, after one eager step (a compiled section may recompile; capture cannot compile)."""
        self.graphs = None
        self._warmup = max(self._warmup, 1)

    def _reset_and_pack(self) -> None:
        logs = self.phases.reset()
        self.log_keys = list(logs)
        self.log_vec = torch.stack([v.float().reshape(()) for v in logs.values()])

    def _capture(self) -> None:
        torch.cuda.synchronize(self.sim.torch_device)
        # A new pool each time: once the previous graphs are released their pool is gone, and capturing
        # into its handle again trips an allocator assertion (it did after a reward-curriculum change).
        pool = torch.cuda.graph_pool_handle()
        physics = capture_env_graph(self.sim, lambda: self.phases.physics(self.action), pool)
        reset = capture_env_graph(self.sim, self._reset_and_pack, pool)
        self.graphs = (physics, reset)
        self.captures += 1

    def step(self, action: torch.Tensor) -> StepResult:
        """One env step: eager while warming up (or after a failed capture), else two graph replays."""
        if self._warmup > 0 or self.failed is not None:
            self._warmup -= 1
            return self.phases.eager(action)
        self.action.copy_(action)
        if self.graphs is None:
            try:
                self._capture()
            except Exception as e:  # keep training: fall back to the eager step, say why once
                self.failed = describe_failure(e)
                print(f"[umv_lab] CUDA-graph capture of the env step failed, stepping eagerly: {self.failed}")
                self.sim.inline_launches = False
                return self.step(action)
        physics, reset = self.graphs
        physics.replay()
        self.phases.between()
        reset.replay()
        logs = dict(zip(self.log_keys, self.log_vec.clone().unbind()))
        obs, reward, dones, extras = self.phases.result(logs)
        extras["time_outs"] = extras["time_outs"].clone()
        extras["terminated"] = extras["terminated"].clone()
        return {k: v.clone() for k, v in obs.items()}, reward.clone(), dones.clone(), extras
