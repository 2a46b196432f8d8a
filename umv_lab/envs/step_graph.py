"""CUDA-graph replay of the environment step: the manager layer at the cost of two graph launches.

A step has two device phases around the (eager, Python-deciding) curriculum: physics phase (actions,
substeps, terminations, rewards) and reset phase (resets, events, commands, observations). Each is
captured once with ``torch.cuda.graph``; Warp's launches (the solver substeps, resets, model
notifications) are captured inline in the same graph because Warp launches on torch's stream and is
told about the external capture. A Python-side change of the task (a reward weight, a termination
switched on) invalidates the graphs, which are captured again before the next step.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch
import warp as wp

from umv_lab.utils.cuda_graphs import capture, describe_failure


def capture_env_graph(env: Any, fn: Callable[[], None], pool: Any = None) -> torch.cuda.CUDAGraph:
    """Capture ``fn`` (torch ops and Warp launches of ``env``) as one CUDA graph on the simulation's stream."""
    graph = torch.cuda.CUDAGraph()
    env.sim.inline_launches = True
    try:
        with capture(graph, pool=pool, stream=env.sim.torch_stream):
            wp.capture_begin(device=env.sim.device, stream=env.sim.warp_stream, external=True)
            try:
                fn()
            finally:
                wp.capture_end(device=env.sim.device, stream=env.sim.warp_stream)
    finally:
        env.sim.inline_launches = False
    return graph


class StepGraph:
    """Captures and replays ``env._physics_phase`` and ``env._reset_phase`` on CUDA."""

    WARMUP_STEPS = 3  # eager steps before the first capture (cuBLAS/cuRAND handles, lazy inits)

    def __init__(self, env: Any) -> None:
        self.env = env
        self.action = torch.zeros(env.num_envs, env.action_manager.action_dim, device=env.device)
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
        env = self.env
        env._reset_phase()
        self.log_keys = list(env._reset_logs)
        self.log_vec = torch.stack([v.float().reshape(()) for v in env._reset_logs.values()])

    def _capture(self) -> None:
        env = self.env
        torch.cuda.synchronize(env.device)
        # A new pool each time: once the previous graphs are released their pool is gone, and capturing
        # into its handle again trips an allocator assertion (it did after a reward-curriculum change).
        pool = torch.cuda.graph_pool_handle()
        physics = capture_env_graph(env, lambda: env._physics_phase(self.action), pool)
        reset = capture_env_graph(env, self._reset_and_pack, pool)
        self.graphs = (physics, reset)
        self.captures += 1

    def step(self, action: torch.Tensor) -> tuple[dict[str, torch.Tensor], torch.Tensor, torch.Tensor, dict]:
        env = self.env
        if self._warmup > 0 or self.failed is not None:
            self._warmup -= 1
            env._step_graph, saved = None, self
            try:
                return env.step(action)
            finally:
                env._step_graph = saved
        self.action.copy_(action)
        if self.graphs is None:
            try:
                self._capture()
            except Exception as e:  # keep training: fall back to the eager step, say why once
                self.failed = describe_failure(e)
                print(f"[umv_lab] CUDA-graph capture of the env step failed, stepping eagerly: {self.failed}")
                env.sim.inline_launches = False
                return self.step(action)
        physics, reset = self.graphs
        physics.replay()
        env.common_step_counter += 1
        env.curriculum_manager.compute(env._dones)
        reset.replay()
        values = self.log_vec.clone()
        logs = dict(zip(self.log_keys, values.unbind()))
        obs = {k: v.clone() for k, v in env.obs.items()}
        extras = env._extras(logs)
        extras["time_outs"] = extras["time_outs"].clone()
        extras["terminated"] = extras["terminated"].clone()
        return obs, env._reward.clone(), env._dones.clone(), extras
