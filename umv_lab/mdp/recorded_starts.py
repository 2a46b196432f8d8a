"""Episodes started from recorded states: a kip up started part-way along an open-loop kip.

The paper starts every pose-reaching episode at rest (Table S8(B, C)). Our kip up stalled there: by iteration 564
its head and neck exploration had collapsed (std 0.01-0.04 of the action) in a pose resting on the head, never
having found the kip (``docs/kip_tasks.md``). ``recorded_state_init`` starts a fraction of the episodes from the
states of a kip that works (``python -m umv_lab.capability.kip record=<file>``), with the stunt trigger already
fired, so the policy meets the states of a kip and of standing up before it can reach them on its own: reference
state initialisation, with a physics rollout as the reference.
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.envs.start_states import StartStates, write_states
from umv_lab.managers.registry import register


def _recorded(env: Any, path: str, until_s: float | None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """The file's ``joint_q (M, C)``, ``joint_qd (M, D)`` and ``time_since_trigger (M,)`` on the env's device, the
    states recorded later than ``until_s`` after the trigger left out."""
    key = ("recorded_states", path, until_s)
    if key not in env.tensor_cache:
        states, since = StartStates.load_along_stunt(path)
        states.check_robot(env)
        dev = env.robot.joint_q.device
        keep = since <= until_s if until_s is not None else torch.ones_like(since, dtype=torch.bool)
        if not keep.any():
            raise ValueError(f"recorded start states '{path}': none recorded within {until_s} s of the trigger")
        env.tensor_cache[key] = (states.joint_q[keep].to(dev), states.joint_qd[keep].to(dev), since[keep].to(dev))
    return env.tensor_cache[key]


@register("event")
def recorded_state_init(
    env: Any,
    env_mask: torch.Tensor,
    path: str,
    fraction: float = 0.5,
    until_s: float | None = None,
    command: str = "stunt",
) -> None:
    """Start each masked world with probability ``fraction`` in one of the states of ``path`` (drawn uniformly
    from those recorded at most ``until_s`` after the trigger, all when None), its ``command`` (a
    ``stunt_trigger``) fired as long ago as the state was recorded after the trigger. Run it after the reset
    event it overrides (``reset_robot_state``) and the randomisations."""
    q, qd, since = _recorded(env, path, until_s)
    n, dev = env.num_envs, env.device
    chosen = env_mask & (torch.rand(n, device=dev) < fraction)
    pick = (torch.rand(n, device=dev) * q.shape[0]).long().clamp(max=q.shape[0] - 1)
    write_states(env, chosen, pick, q, qd)
    env.command_manager.term(command).start_fired(chosen, since[pick])
