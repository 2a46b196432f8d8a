"""Warp start-up: device resolution, kernel cache and log level, done once per process."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator

import torch

from umv_lab.errors import ConfigError

_configured = False


class DeviceError(ConfigError):
    """Raised for a device string that this machine cannot run."""


def configure_warp() -> None:
    """Initialise Warp quietly with a persistent kernel cache.

    The cache lives in ``$WARP_CACHE_PATH/<warp version>`` if set (Warp reads the variable itself), else
    Warp's default (``~/.cache/warp``): the solver's kernels compile once (about a minute on two cores)
    and load in seconds afterwards. Setting ``wp.config.kernel_cache_dir`` here instead would, in a
    process where something had already initialised Warp, send later kernels to the unversioned base
    directory, where every later process warns about "artifacts from a previous Warp version".
    """
    global _configured
    if _configured:
        return
    import warp as wp

    wp.config.log_level = 30  # warnings and errors only; "module loaded" lines are noise
    wp.config.enable_backward = False  # no differentiable simulation here: halves compile time
    with _drop_native_stderr("Could not find or load the NVIDIA CUDA driver"):
        wp.init()
    _configured = True


@contextlib.contextmanager
def _drop_native_stderr(pattern: str) -> Iterator[None]:
    """Swallow lines containing ``pattern`` that native code writes to stderr (Warp's missing-driver note
    on CPU-only machines); every other line is passed through."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            for line in tmp.read().decode(errors="replace").splitlines(keepends=True):
                if pattern not in line:
                    sys.stderr.write(line)


def resolve_device(device: str) -> str:
    """Validate a device string (``cpu``, ``cuda``, ``cuda:N``) and return its canonical form."""
    if device != "cpu" and not device.startswith("cuda"):
        raise DeviceError(f"unknown device '{device}'; valid: cpu, cuda, cuda:<index>")
    configure_warp()
    import warp as wp

    if device == "cpu":
        return "cpu"
    if device.startswith("cuda"):
        if not torch.cuda.is_available() or not wp.is_cuda_available():
            raise DeviceError(f"device '{device}' requested but no CUDA GPU is available; use sim.device=cpu")
        index = int(device.split(":")[1]) if ":" in device else torch.cuda.current_device()
        if index >= torch.cuda.device_count():
            raise DeviceError(
                f"device '{device}' does not exist; this machine has cuda:0..cuda:{torch.cuda.device_count() - 1}"
            )
        return f"cuda:{index}"
    raise DeviceError(f"unknown device '{device}'; valid: cpu, cuda, cuda:<index>")
