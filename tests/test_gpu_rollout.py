"""The training rollout on CUDA: a policy step (act, env step, storage, episode book-keeping) that never
waits for the GPU, so the host can queue the next step while the last one runs. Needs CUDA."""

from __future__ import annotations

import pytest
import torch

needs_cuda = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a GPU")


@needs_cuda
def test_a_rollout_step_makes_no_host_synchronisation(tmp_path):
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import build_env
    from umv_lab.envs.step_graph import StepGraph
    from umv_lab.rl.train import make_runner

    cfg = compose_task("drive")
    env = build_env(cfg, ["env.num_envs=16", "sim.device=cuda"])
    runner = make_runner(env, cfg, tmp_path)
    runner.logger.init_logging_writer()
    alg, vec = runner.alg, runner.env
    obs = vec.get_observations()

    def policy_step() -> None:  # the body of rsl-rl's rollout loop (OnPolicyRunner.learn)
        nonlocal obs
        actions = alg.act(obs)
        obs, rewards, dones, extras = vec.step(actions)
        alg.process_env_step(obs, rewards, dones, extras)
        runner.logger.process_env_step(rewards, dones, extras, None)

    with torch.inference_mode():
        for _ in range(StepGraph.WARMUP_STEPS + 3):  # eager steps, compilation, the capture
            policy_step()
        assert env.step_graph.graphs is not None, env.step_graph.failed
        torch.cuda.synchronize()
        torch.cuda.set_sync_debug_mode("error")
        try:
            for _ in range(4):
                policy_step()
        finally:
            torch.cuda.set_sync_debug_mode("default")
    torch.cuda.synchronize()
    assert torch.isfinite(obs["actor"]).all()
