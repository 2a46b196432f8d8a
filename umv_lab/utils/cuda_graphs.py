"""CUDA-graph capture that leaves torch usable when it fails, and a way to find what breaks a capture.

``torch.cuda.graph`` does not clean up after a failed capture: when ``capture_begin`` or
``capture_end`` raises, torch's CUDA random generators stay in capture mode (every later random op
then fails with "Offset increment outside graph capture encountered unexpectedly") and, if
``capture_begin`` raised, the capture stream stays current. Both were seen on an H200 on
2026-12-15 and turned a recoverable capture failure into a crash. :func:`capture` restores both.
"""

from __future__ import annotations

import traceback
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


def describe_failure(error: BaseException) -> str:
    """The first error of a failed capture, with the source line that raised it.

    When an operation inside the capture fails, ``capture_end`` raises a second, generic error ("operation
    failed due to a previous error during capture") whose context is the first one; this names that first one.
    """
    first = error
    while (first.__cause__ or first.__context__) is not None:
        first = first.__cause__ or first.__context__
    frames = traceback.extract_tb(first.__traceback__)
    where = f" (at {frames[-1].filename}:{frames[-1].lineno}: {frames[-1].line})" if frames else ""
    text = f"{type(first).__name__}: {str(first).splitlines()[0] if str(first) else ''}{where}"
    return text if first is error else f"{text}; then {type(error).__name__}: {str(error).splitlines()[0]}"
