"""Column indices of named joints, actuators and contact bodies as cached device tensors.

Indexing a tensor with a Python list makes torch copy the list to the device on every call, which
costs a host-to-device transfer per term and breaks CUDA-graph capture; these helpers build each
index tensor once per environment.
"""

from __future__ import annotations

from typing import Any

import torch


def _cached(env: Any, key: tuple, build: Any) -> torch.Tensor:
    cache = env.__dict__.setdefault("_index_cache", {})
    if key not in cache:
        cache[key] = torch.tensor(build(), dtype=torch.long, device=env.device)
    return cache[key]


def joint_columns(env: Any, joints: list | tuple) -> torch.Tensor:
    """Columns of ``joints`` in ``env.robot.joint_pos``/``joint_vel``."""
    return _cached(env, ("joint", *joints), lambda: [env.robot.joint_index(j) for j in joints])


def actuator_columns(env: Any, joints: list | tuple) -> torch.Tensor:
    """Columns of ``joints`` in the actuator tensors and the processed actions (action order)."""
    names = env.sim.actuator.joint_names
    return _cached(env, ("actuator", *joints), lambda: [names.index(j) for j in joints])


def contact_columns(env: Any, bodies: list | tuple) -> torch.Tensor:
    """Columns of ``bodies`` in ``env.sim.contacts.peak``."""
    return _cached(env, ("contact", *bodies), lambda: [env.sim.contacts.column(b) for b in bodies])
