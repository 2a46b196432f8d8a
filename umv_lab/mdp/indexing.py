"""Constant device tensors built once per environment: column indices of named joints, actuators and
contact bodies, and any other per-term constant (``cached_tensor``).

Indexing a tensor with a Python list makes torch copy the list to the device on every call, which
costs a host-to-device transfer per term and breaks CUDA-graph capture; these helpers build each
tensor once per environment.
"""

from __future__ import annotations

from typing import Any

import torch


def cached_tensor(env: Any, key: tuple, build: Any, dtype: torch.dtype = torch.long) -> torch.Tensor:
    """``torch.tensor(build())`` on ``env.device``, built on the first call with ``key`` and kept in
    ``env.tensor_cache`` (a plain attribute, which torch.compile traces without a graph break)."""
    cache = env.tensor_cache
    if key not in cache:
        cache[key] = torch.tensor(build(), dtype=dtype, device=env.device)
    return cache[key]


def is_cached(env: Any, key: tuple) -> bool:
    """Whether ``cached_tensor`` already holds ``key`` (building one inside a CUDA-graph capture would fail)."""
    return key in env.tensor_cache


def joint_columns(env: Any, joints: list | tuple) -> torch.Tensor:
    """Columns of ``joints`` in ``env.robot.joint_pos``/``joint_vel``."""
    return cached_tensor(env, ("joint", *joints), lambda: [env.robot.joint_index(j) for j in joints])


def actuator_columns(env: Any, joints: list | tuple) -> torch.Tensor:
    """Columns of ``joints`` in the actuator tensors and the processed actions (action order)."""
    names = env.sim.actuator.joint_names
    return cached_tensor(env, ("actuator", *joints), lambda: [names.index(j) for j in joints])


def contact_columns(env: Any, bodies: list | tuple) -> torch.Tensor:
    """Columns of ``bodies`` in ``env.sim.contacts.peak``."""
    return cached_tensor(env, ("contact", *bodies), lambda: [env.sim.contacts.column(b) for b in bodies])


def body_columns(env: Any, bodies: list | tuple) -> torch.Tensor:
    """Indices of ``bodies`` within a world (the order of ``env.sim.layout.body_names``)."""
    return cached_tensor(env, ("body", *bodies), lambda: [env.robot.body_index(b) for b in bodies])


def axis_indices(axes: list | tuple) -> list[int]:
    """Positions of the named axes (of ``x, y, z``) in a 3-vector; ``ValueError`` for any other name or none."""
    unknown = [a for a in axes if a not in ("x", "y", "z")]
    if unknown or not axes:
        raise ValueError(f"axes {list(axes)}: choose from x, y, z")
    return ["xyz".index(a) for a in axes]


def axis_columns(env: Any, axes: list | tuple) -> torch.Tensor:
    """Columns of the named axes (``x, y, z``) of a position or offset."""
    return cached_tensor(env, ("axis", *axes), lambda: axis_indices(axes))
