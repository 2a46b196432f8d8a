"""Environment state carried by checkpoints, so that a resumed run goes on where it stopped.

Today that is the terrain curriculum's level per environment (``env.ring_world.level``): without it a
resumed jump run restarted every environment at level 0 (seen on an H200 on 2026-12-15: the mean level
fell from 0.99 to 0 and took about 50 iterations to climb back). The levels are stored in rsl-rl's
checkpoint under ``infos["env_state"]``.
"""

from __future__ import annotations

from typing import Any

import torch


def env_state(env: Any) -> dict[str, torch.Tensor]:
    """What a checkpoint should keep of ``env`` (CPU tensors); empty for tasks without such state."""
    world = getattr(env, "ring_world", None)
    return {} if world is None else {"terrain_level": world.level.detach().cpu().clone()}


def restore_env_state(env: Any, state: dict[str, torch.Tensor] | None) -> bool:
    """Put a saved state back into ``env``; returns whether anything was restored.

    With a different number of environments (a CPU run resumed on a GPU), the saved levels are repeated
    over the new environments, which keeps their distribution. A level takes effect at each
    environment's next reset, when its terrain is laid out again.
    """
    world = getattr(env, "ring_world", None)
    saved = (state or {}).get("terrain_level")
    if world is None or saved is None or saved.numel() == 0:
        return False
    n = world.level.numel()
    levels = saved.to(world.level.device, world.level.dtype)[torch.arange(n, device=world.level.device) % saved.numel()]
    world.level.copy_(levels.clamp(0, world.num_levels - 1))
    return True


def save_env_state_with_checkpoints(runner: Any, env: Any) -> None:
    """Make every ``runner.save`` (the periodic, final and interrupt checkpoints) include ``env_state(env)``."""
    save = runner.save

    def save_with_env_state(path: str, infos: dict | None = None) -> None:
        save(path, {**(infos or {}), "env_state": env_state(env)})

    runner.save = save_with_env_state
