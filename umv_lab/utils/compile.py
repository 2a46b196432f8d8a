"""Whether to ``torch.compile`` the manager layer: on CUDA its hundreds of tiny kernels are the cost.

Each manager section of the env step (rewards, terminations, resets, observations, ...) is a chain of
small elementwise torch ops on ``(N, k)`` tensors; on a GPU each op is one kernel whose launch latency,
not its arithmetic, is what the step pays. Inductor fuses such chains into a few Triton kernels. The
resets, which launch Warp kernels, stay eager (see ``ManagerBasedRlEnv._section_functions``).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from typing import Any

import torch

from umv_lab.errors import ConfigError

CHOICES = ("auto", True, False)


def use_compile(setting: object, device: torch.device) -> bool:
    """Resolve ``env.compile`` (``auto``: on CUDA when Triton is installed; ``true``; ``false``)."""
    if setting not in CHOICES:
        raise ConfigError(f"env.compile must be one of auto, true, false; got {setting!r}")
    if setting == "auto":
        return device.type == "cuda" and importlib.util.find_spec("triton") is not None
    return bool(setting)


def compile_after_first_call(fn: Callable[..., None]) -> Callable[..., None]:
    """``fn`` (returning nothing) run eagerly once, then through ``torch.compile``: the eager call builds the
    cached constant tensors and lazy state, so the compiled trace finds them and needs no graph break."""
    compiled: Callable[..., None] | None = None

    def run(*args: Any) -> None:
        nonlocal compiled
        if compiled is None:
            fn(*args)
            compiled = torch.compile(fn, dynamic=False)
        else:
            compiled(*args)

    return run
