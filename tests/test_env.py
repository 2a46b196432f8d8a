"""The manager-based environment on the real simulation (drive task, CPU)."""

from __future__ import annotations

import pytest
import torch

from umv_lab.config.loader import compose_task
from umv_lab.envs.factory import build_env
from umv_lab.robot.params import UMV


@pytest.fixture(scope="module")
def env():
    return build_env(compose_task("drive"), ["env.num_envs=8", "env.episode_length_s=0.5"])


def test_step_shapes_and_asymmetric_observations(env):
    obs, rew, dones, extras = env.step(torch.zeros(8, 4))
    assert obs["actor"].shape == (8, 19) and obs["critic"].shape == (8, 22)
    assert rew.shape == (8,) and dones.dtype == torch.bool
    assert {"time_outs", "terminated", "log"} <= set(extras)
    assert torch.isfinite(obs["actor"]).all() and torch.isfinite(rew).all()


def test_time_out_is_reported_and_resets_in_place(env):
    env.reset()
    seen_timeout = False
    for k in range(env.max_episode_length):
        _, _, _, extras = env.step(torch.zeros(8, 4))
        if k < env.max_episode_length - 1:
            assert not extras["time_outs"].any()
    seen_timeout = extras["time_outs"] | extras["terminated"]
    assert seen_timeout.all(), "every episode ends by the 0.5 s limit"
    assert extras["time_outs"].any()
    assert (env.episode_length_buf == 0).all(), "finished environments restart at step 0"
    assert (env.robot.root_pos[:, 2] > UMV.spawn_height).all(), "reset spawns above the ground (S8(B) z offset)"


def test_nonfinite_world_is_reset_and_counted(env):
    env.reset()
    before = float(env.nonfinite_count)
    env.step(torch.zeros(8, 4))
    env.robot.joint_qd[3, 0] = float("nan")
    _, rew, dones, extras = env.step(torch.zeros(8, 4))
    assert dones[3] and extras["terminated"][3] and not extras["time_outs"][3]
    assert torch.isfinite(rew).all()
    assert float(env.nonfinite_count) == before + 1
    assert torch.isfinite(env.robot.joint_qd).all(), "the poisoned world must be reset"
    obs, *_ = env.step(torch.zeros(8, 4))
    assert torch.isfinite(obs["actor"]).all()


def test_actions_reach_the_actuators_with_table_s2_scales(env):
    env.reset()
    env.step(torch.tensor([[0.5, 1.0, -1.0, 2.0]]).expand(8, 4))
    act = env.sim.actuator
    cols = {j: act.joint_names.index(j) for j in ("q_s", "q_w", "q_h", "q_n")}
    assert torch.allclose(act.pos_target[:, cols["q_s"]], torch.tensor(0.5))  # steering scale 1
    assert torch.allclose(act.vel_target[:, cols["q_w"]], torch.tensor(15.0))  # rear wheel scale 15
    assert torch.allclose(act.pos_target[:, cols["q_h"]], torch.tensor(-0.1))  # head scale 0.1
    assert torch.allclose(act.pos_target[:, cols["q_n"]], torch.tensor(0.2))
    assert (act.kp[:, cols["q_h"]] == 120.0).all() and (act.kd[:, cols["q_h"]] == 5.0).all()  # SE2 gains


def test_reset_randomises_friction_and_mass_per_world(env):
    env.reset()
    rnd = env.randomizer
    mu = rnd._mu[rnd.robot_shapes][:, 0]
    assert mu.min() >= 0.7 and mu.max() <= 1.6 and mu.std() > 0
    mass = rnd._mass.sum(1)
    assert mass.std() > 0 and ((mass > 23.5 * 0.9) & (mass < 23.5 * 1.1)).all()


def test_vecenv_reports_nan_observations_once_per_iteration(env):
    from umv_lab.rl.vecenv import RslRlVecEnv

    vec = RslRlVecEnv(env, {"agent": {"num_steps_per_env": 3}})
    vec.step(torch.zeros(8, 4))
    original = env.observation_manager.compute
    env.observation_manager.compute = lambda: {**original(), "critic": torch.full((8, 22), float("nan"))}
    try:
        vec.step(torch.zeros(8, 4))  # the NaN is seen on the device; the host reads the verdict at step 3
        with pytest.raises(ValueError, match="observation group 'critic'"):
            vec.step(torch.zeros(8, 4))
    finally:
        env.observation_manager.compute = original


def test_compiled_step_matches_the_eager_step():
    """env.compile=true (torch.compile of the manager sections) computes what the eager step computes.

    Noise off and no reset, push or command change in the window: the two envs then draw no random number
    that matters, so their outputs must agree although compiled code draws from other random streams.
    """

    def build(compiled: bool):
        cfg = compose_task("drive")
        cfg["env"].update(num_envs=8, compile=compiled)
        cfg["env"]["observations"]["actor"]["enable_noise"] = False
        cfg["env"]["commands"]["twist"]["params"]["resampling_s"] = [100.0, 100.0]
        cfg["env"]["events"]["push"]["interval_s"] = [100.0, 100.0]
        return build_env(cfg)  # seeded with agent.seed: both envs draw the same numbers

    eager, compiled = build(False), build(True)
    assert compiled.compiled and not eager.compiled
    gen = torch.Generator().manual_seed(1)
    for _ in range(12):
        action = torch.rand(8, 4, generator=gen) * 2 - 1
        obs_e, rew_e, done_e, _ = eager.step(action)
        obs_c, rew_c, done_c, _ = compiled.step(action)
        assert not done_e.any()
        torch.testing.assert_close(obs_c, obs_e, rtol=1e-4, atol=1e-5)
        torch.testing.assert_close(rew_c, rew_e, rtol=1e-4, atol=1e-5)
        assert torch.equal(done_c, done_e)
