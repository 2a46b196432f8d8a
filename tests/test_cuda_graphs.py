"""CUDA-graph capture on the GPU: recovery from a failed capture, and re-capture of the env step.

Both reproduce failures seen on an H200 on 2026-12-15 (a reward-curriculum change at iteration 300
crashed a drive run). All but the last need CUDA and are skipped elsewhere.
"""

from __future__ import annotations

import pytest
import torch

from umv_lab.utils.cuda_graphs import capture, describe_failure

needs_cuda = pytest.mark.skipif(not torch.cuda.is_available(), reason="CUDA graphs need a GPU")


@needs_cuda
def test_a_failed_capture_leaves_random_ops_and_the_stream_usable():
    x = torch.ones(4, device="cuda")
    stream = torch.cuda.current_stream()
    with pytest.raises(RuntimeError), capture(torch.cuda.CUDAGraph()):
        torch.rand(4, device="cuda")
        float(x.sum())  # a host read: invalidates the capture
    assert torch.cuda.current_stream() == stream
    assert torch.rand(4, device="cuda").shape == (4,)  # no "Offset increment outside graph capture"
    graph, out = torch.cuda.CUDAGraph(), None
    with capture(graph):
        out = x * 2.0
    graph.replay()
    assert torch.equal(out, torch.full((4,), 2.0, device="cuda"))


@needs_cuda
def test_env_step_is_captured_again_after_a_reward_weight_change():
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import build_env

    env = build_env(compose_task("drive"), ["env.num_envs=16", "sim.device=cuda"])
    env.reset()
    action = torch.zeros(16, 4, device="cuda")
    for _ in range(6):
        env.step(action)
    graph = env.step_graph
    assert graph is not None and graph.captures == 1 and graph.failed is None
    env.reward_manager.set_weight("track_yaw_rate", 1.5)  # the drive curriculum's switch
    for _ in range(3):
        _, reward, _, _ = env.step(action)
    assert graph.failed is None, graph.failed
    assert graph.captures == 2
    assert torch.isfinite(reward).all()
    env.set_evaluation_mode()  # no pushes, no time-outs: both live inside the captured step
    env.reset()
    for _ in range(3):
        env.step(action)
    assert graph.captures == 3 and graph.failed is None
    env.episode_length_buf.fill_(round(env.max_episode_length_s / env.step_dt) + 1)  # past the training time-out
    env.step(action)
    assert graph.captures == 3
    assert not env.termination_manager.values["time_out"].any(), "the replay uses the evaluation episode length"


def _unsupported_in_capture() -> None:
    raise RuntimeError("operation not permitted when stream is capturing")


def test_a_capture_failure_is_described_by_its_first_error():
    """capture_end's generic error hides the one that broke the capture; the description leads with that."""
    try:
        try:
            _unsupported_in_capture()
        finally:
            raise RuntimeError("CUDA error: operation failed due to a previous error during capture")
    except RuntimeError as e:
        text = describe_failure(e)
    assert text.startswith("RuntimeError: operation not permitted when stream is capturing (at ")
    assert "test_cuda_graphs.py" in text and "raise RuntimeError" in text
    assert text.endswith("then RuntimeError: CUDA error: operation failed due to a previous error during capture")
