"""CUDA-graph capture that leaves torch usable when it fails, and a way to find what breaks a capture.

``torch.cuda.graph`` does not clean up after a failed capture: when ``capture_begin`` or
``capture_end`` raises, torch's CUDA random generators stay in capture mode (every later random op
then fails with "Offset increment outside graph capture encountered unexpectedly") and, if
``capture_begin`` raised, the capture stream stays current. Both were seen on an H200 on
2026-12-15 and turned a recoverable capture failure into a crash. :func:`capture` restores both.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import torch


@contextmanager
def capture(graph: torch.cuda.CUDAGraph, pool: Any = None, stream: torch.cuda.Stream | None = None) -> Iterator[None]:
    """``torch.cuda.graph(graph, pool, stream)`` in thread-local mode; on failure, the current stream
    and the random generators are put back before the error propagates."""
    previous = torch.cuda.current_stream()
    try:
        with torch.cuda.graph(graph, pool=pool, stream=stream, capture_error_mode="thread_local"):
            yield
    except BaseException:
        torch.cuda.set_stream(previous)
        _leave_generator_capture_mode(previous.device)
        raise


def _leave_generator_capture_mode(device: torch.device) -> None:
    """Run one tiny, valid capture: its prologue and epilogue take the generators out of capture mode."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with torch.cuda.graph(torch.cuda.CUDAGraph(), capture_error_mode="thread_local"):
                torch.zeros(1, device=device)
    except RuntimeError:
        pass  # the original error is the one worth reporting


@contextmanager
def report_host_syncs(enabled: bool = True) -> Iterator[None]:
    """Warn (once per call site, with the source line) at every host synchronisation inside the block:
    each one would invalidate a CUDA-graph capture of the same code. A no-op when disabled or off CUDA."""
    if not (enabled and torch.cuda.is_available()):
        yield
        return
    old = torch.cuda.get_sync_debug_mode()
    torch.cuda.set_sync_debug_mode("warn")
    try:
        yield
    finally:
        torch.cuda.set_sync_debug_mode(old)
