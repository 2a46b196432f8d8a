"""Data-parallel training over several processes (torchrun): ranks, devices, process group.

Every rank simulates its own ``env.num_envs`` environments on its own device and keeps a full copy of
the actor and critic; rsl-rl's PPO broadcasts rank 0's parameters when learning starts and averages
the gradients (and the KL divergence, the learning rate and the observation-normaliser statistics)
over all ranks at every mini-batch, so the copies stay identical. CUDA ranks use NCCL, CPU ranks gloo
(the runner's set-up: ``UmvRunner._configure_multi_gpu`` in ``umv_lab/rl/runner.py``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import torch
import torch.distributed as dist


@dataclass(frozen=True)
class DistInfo:
    """Where this process stands in the job (from torchrun's ``WORLD_SIZE``, ``RANK``, ``LOCAL_RANK``)."""

    world_size: int = 1
    rank: int = 0
    local_rank: int = 0

    @property
    def is_distributed(self) -> bool:
        """More than one process takes part."""
        return self.world_size > 1

    @property
    def is_main(self) -> bool:
        """Rank 0: the process that writes the run directory, logs and checkpoints."""
        return self.rank == 0

    @classmethod
    def from_env(cls) -> DistInfo:
        """The torchrun environment variables (a single process when they are absent)."""
        world_size = int(os.environ.get("WORLD_SIZE", "1"))
        rank = int(os.environ.get("RANK", "0"))
        local_rank = int(os.environ.get("LOCAL_RANK", "0"))
        if not 0 <= rank < world_size or not 0 <= local_rank < world_size:
            raise ValueError(f"bad torchrun environment: RANK={rank} LOCAL_RANK={local_rank} WORLD_SIZE={world_size}")
        return cls(world_size, rank, local_rank)


def device_for_rank(requested: str, info: DistInfo | None = None) -> str:
    """The device of this rank: ``cuda`` (or ``cuda:N``) becomes ``cuda:<local_rank>`` under torchrun; ``cpu`` stays.

    A single process keeps ``requested`` as it is.
    """
    info = info or DistInfo.from_env()
    if not info.is_distributed or not requested.startswith("cuda"):
        return requested
    return f"cuda:{info.local_rank}"


def backend_for(device: str) -> str:
    """The collective backend for ``device``: NCCL for CUDA, gloo otherwise."""
    return "nccl" if torch.device(device).type == "cuda" else "gloo"


def init_process_group(device: str, info: DistInfo | None = None) -> bool:
    """Join the process group of a torchrun job (once); returns whether this call created it.

    On CUDA the current device is set to ``device`` first, as NCCL needs.
    """
    info = info or DistInfo.from_env()
    if not info.is_distributed or dist.is_initialized():
        return False
    if torch.device(device).type == "cuda":
        torch.cuda.set_device(torch.device(device))
    dist.init_process_group(backend=backend_for(device), rank=info.rank, world_size=info.world_size)
    return True


def broadcast_object(obj: Any, src: int = 0) -> Any:
    """``obj`` of rank ``src`` on every rank (picklable objects; a no-op without a process group)."""
    if not dist.is_initialized():
        return obj
    box = [obj]
    dist.broadcast_object_list(box, src=src)
    return box[0]


def barrier() -> None:
    """Wait for all ranks (a no-op without a process group)."""
    if dist.is_initialized():
        dist.barrier()
