"""umv_lab's runner: every change to rsl-rl's OnPolicyRunner, in one subclass.

- process groups on CUDA (NCCL) or on the CPU (gloo), reusing one that exists (``umv_lab/rl/distributed.py``);
- the deferred episode logger (``umv_lab/rl/logger.py``: one device-to-host transfer per iteration);
- checkpoints that carry the env's task state (``infos["task_state"]``, ``umv_lab/envs/task_state.py``), so a
  resumed run goes on where it stopped, and the terms each model reads (``infos["model_inputs"]``), so a resumed
  run may add observation terms (``umv_lab/rl/widen.py``);
- loading only through the ``weights_only`` reader (``umv_lab/rl/checkpoints.py``), never rsl-rl's
  ``torch.load(weights_only=False)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
import torch.distributed as dist
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner

from umv_lab.envs.task_state import TaskState, from_legacy_env_state
from umv_lab.rl.checkpoints import load_checkpoint
from umv_lab.rl.distributed import DistInfo, backend_for, device_for_rank, init_process_group
from umv_lab.rl.logger import DeferredEpisodeLogger
from umv_lab.rl.widen import MODEL_INPUTS, model_inputs

TASK_STATE = "task_state"  # key of the env's task state in a checkpoint's infos
LEGACY_ENV_STATE = "env_state"  # the key that checkpoints written before it used


def task_state_of(infos: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The task state saved in a checkpoint's ``infos``, in today's layout or the old ``env_state`` one."""
    if TASK_STATE in infos:
        return infos[TASK_STATE] or {}
    return from_legacy_env_state(infos.get(LEGACY_ENV_STATE) or {})


class UmvRunner(OnPolicyRunner):
    """rsl-rl's OnPolicyRunner with umv_lab's process groups, logger and checkpoints (module doc).

    ``task_state`` is the env's (``env.task_state``): saved with every checkpoint, restored by :meth:`resume`.
    A single process behaves like the base class.
    """

    def __init__(
        self,
        env: VecEnv,
        train_cfg: dict,
        log_dir: str | None = None,
        device: str = "cpu",
        *,
        task_state: TaskState,
        observation_layout: dict[str, list[tuple[str, int]]] | None = None,
    ) -> None:
        self.task_state = task_state
        self.observation_layout = observation_layout
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        # rsl-rl 5.5.1 builds its Logger inline in __init__ (no hook): the same one, deferred, replaces it
        self.logger = DeferredEpisodeLogger(
            log_dir=log_dir,
            cfg=self.cfg,
            env_cfg=self.env.cfg,
            num_envs=self.env.num_envs,
            is_distributed=self.is_distributed,
            gpu_world_size=self.gpu_world_size,
            gpu_global_rank=self.gpu_global_rank,
            device=self.device,
        )

    def _configure_multi_gpu(self) -> None:
        """rsl-rl's set-up, on CUDA (NCCL) or the CPU (gloo), joining the process group if it exists.

        rsl-rl 5.5.1 hard-codes NCCL and a ``cuda:<local_rank>`` device. The ``cfg["multi_gpu"]`` dict handed
        to PPO is the same as rsl-rl's.
        """
        info = DistInfo.from_env()
        self.gpu_world_size = info.world_size
        self.is_distributed = info.is_distributed
        self.gpu_local_rank = info.local_rank if self.is_distributed else 0
        self.gpu_global_rank = info.rank if self.is_distributed else 0
        if not self.is_distributed:
            self.cfg["multi_gpu"] = None
            return
        self.cfg["multi_gpu"] = {
            "global_rank": self.gpu_global_rank,
            "local_rank": self.gpu_local_rank,
            "world_size": self.gpu_world_size,
        }
        expected = device_for_rank(str(self.device), info)
        if str(self.device) != expected or torch.device(self.device).type not in ("cpu", "cuda"):
            raise ValueError(f"device '{self.device}' of rank {info.rank}: expected 'cpu' or '{expected}'")
        init_process_group(str(self.device), info)
        if backend_for(str(self.device)) not in str(dist.get_backend()):
            raise ValueError(f"process group backend '{dist.get_backend()}' cannot serve device '{self.device}'")

    def save(self, path: str, infos: dict | None = None) -> None:
        """rsl-rl's checkpoint, with the env's task state in ``infos["task_state"]`` (CPU tensors, plain data) and
        the terms each model reads in ``infos["model_inputs"]`` (``umv_lab/rl/widen.py``)."""
        extra: dict[str, Any] = {TASK_STATE: self.task_state.state_dict()}
        if self.observation_layout is not None:
            extra[MODEL_INPUTS] = model_inputs(self.alg, self.observation_layout)
        super().save(path, {**(infos or {}), **extra})

    def restore(self, loaded: dict[str, Any], load_cfg: dict | None = None, strict: bool = True) -> dict[str, Any]:
        """Put a :func:`load_checkpoint` result into the runner (models, optimizer, iteration); its ``infos``."""
        if self.alg.load(loaded, load_cfg, strict):
            self.current_learning_iteration = loaded["iter"]
        return loaded.get("infos") or {}

    def load(
        self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None
    ) -> dict:
        """rsl-rl's ``load`` (models, optimizer, iteration; returns the infos), read with ``weights_only``."""
        return self.restore(load_checkpoint(Path(path), map_location), load_cfg, strict)

    def resume(self, loaded: dict[str, Any]) -> list[str]:
        """:meth:`restore` and put the saved task state back into the env; the names of the restored states."""
        return self.task_state.load_state_dict(task_state_of(self.restore(loaded)))

    def load_checkpoint_file(self, path: str | Path) -> list[str]:
        """:meth:`resume` from checkpoint file ``path`` (read with ``weights_only`` onto the runner's device)."""
        return self.resume(load_checkpoint(Path(path), str(self.device)))
