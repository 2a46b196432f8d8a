"""Uniform draws for all environments at once (masked by the caller), in as few kernels as possible."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.mdp.indexing import cached_tensor, is_cached


def uniform(n: int, rng: list | tuple, device: torch.device, dims: tuple[int, ...] = ()) -> torch.Tensor:
    """``(n, *dims)`` draws from ``U[rng[0], rng[1]]``."""
    return torch.empty(n, *dims, device=device).uniform_(float(rng[0]), float(rng[1]))


def uniform_columns(env: Any, ranges: list) -> list[torch.Tensor]:
    """One uniform draw ``(N,)`` per ``[lo, hi]`` in ``ranges`` (``None`` gives zeros), in two kernels.

    The bounds are a cached device tensor (``cached_tensor``), built on first use outside a CUDA-graph capture.
    """
    n, dev = env.num_envs, env.device
    bounds = tuple((0.0, 0.0) if r is None else (float(r[0]), float(r[1])) for r in ranges)
    key = ("uniform", bounds)
    if not is_cached(env, key) and dev.type == "cuda" and torch.cuda.is_current_stream_capturing():
        # no host-to-device copy inside a capture: draw column by column (new ranges after a curriculum step)
        return [uniform(n, b, dev) for b in bounds]
    lo_width = cached_tensor(env, key, lambda: [[lo for lo, _ in bounds], [hi - lo for lo, hi in bounds]], torch.float)
    return list(torch.addcmul(lo_width[0], torch.rand(n, len(bounds), device=dev), lo_width[1]).unbind(1))
