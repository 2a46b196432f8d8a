"""Waypoint-following jump tasks: ring world, height maps, terrain curriculum, goals, jump evaluations (CPU)."""

from __future__ import annotations

import math

import pytest
import torch

from umv_lab.eval import jump_ablation
from umv_lab.eval.waypoints import set_tables, wheels_on_tables
from umv_lab.mdp.terrain import MIN_HEIGHT, num_boxes, place_robot, reset_ring_world, ring_world
from umv_lab.mdp.terrain_curriculum import terrain_levels
from umv_lab.robot.params import UMV
from umv_lab.utils.math import yaw_from_quat

N = 8
LEVELS = torch.tensor([0, 3, 6, 9, 0, 3, 6, 9])


@pytest.fixture(scope="module")
def trained():
    """``(cfg, env, actor)`` of an untrained jump policy with 8 envs (one simulation for the whole file)."""
    from umv_lab.rl.policy import load_trained

    return load_trained("untrained:jump", [f"env.num_envs={N}"])


@pytest.fixture()
def env(trained):
    return trained[1]


def _everyone() -> torch.Tensor:
    return torch.ones(N, dtype=torch.bool)


def _layout(env, **overrides) -> None:
    params = dict(env.cfg["events"]["ring_world"]["params"], flat_ratio=0.0, height_jitter=0.0)
    params.update(overrides)
    ring_world(env).level.copy_(LEVELS)
    reset_ring_world(env, _everyone(), **params)


def _term(env, group: str, name: str):
    return next(t.func for t in env.observation_manager.groups[group] if t.name == name)


def test_ring_world_boxes_sit_where_the_layout_says_and_grow_with_the_level(env):
    assert env.sim.obstacles.count == num_boxes(2) == 9
    _layout(env)
    rw, obs = ring_world(env), env.sim.obstacles
    assert torch.allclose(rw.ring_height, (LEVELS.float() / 9)[:, None].expand(N, 2))  # jitter 0: h = l/(L-1) m
    p, w, g = rw.platform_half, rw.ring_width, rw.gap[:, 0]
    assert ((p >= 1.0) & (p <= 2.0)).all() and ((w >= 1.0) & (w <= 3.0)).all() and ((g >= 0) & (g <= 1)).all()
    assert torch.allclose(rw.ring_inner[:, 1], p + w[:, 0] + g)
    for k in range(2):  # box 1 + 4k: the +x side of ring k, spanning the ring's full length
        a, wk, box = rw.ring_inner[:, k], w[:, k], 1 + 4 * k
        assert torch.allclose(obs.center[:, box, 0], a + wk / 2) and torch.allclose(obs.center[:, box, 1], 0 * a)
        assert torch.allclose(obs.half_extents[:, box, :2], torch.stack((wk / 2, a + wk), 1))
        raised = rw.ring_height[:, k] >= MIN_HEIGHT
        top = obs.center[:, box, 2] + obs.half_extents[:, box, 2]
        assert torch.allclose(top[raised], rw.ring_height[raised, k], atol=1e-5) and (top[~raised] < -1).all()
    # analytic heights: platform, inner ring (+x and -y sides), gap, outer ring (+y side), beyond
    a1 = rw.ring_inner[:, 1]
    pts = torch.stack(
        (
            torch.stack((p / 2, 0 * p), 1),
            torch.stack((p + w[:, 0] / 2, 0 * p), 1),
            torch.stack((0 * p, -(p + w[:, 0] / 2)), 1),
            torch.stack((p + w[:, 0] + g / 2, 0 * p), 1),
            torch.stack((0 * p, a1 + w[:, 1] / 2), 1),
            torch.stack((a1 + w[:, 1] + 0.5, 0 * p), 1),
        ),
        1,
    )
    h = obs.height_at(pts)
    h0, h1 = rw.ring_height[:, 0], rw.ring_height[:, 1]
    expect = torch.stack((0 * h0, h0, h0, 0 * h0, h1, 0 * h0), 1)
    expect = torch.where(expect >= MIN_HEIGHT, expect, torch.zeros_like(expect))
    assert torch.allclose(h[g > 0.02], expect[g > 0.02], atol=1e-5)
    assert h[LEVELS == 9, 1].tolist() == pytest.approx([1.0, 1.0]) and (h[LEVELS == 0] == 0).all()
    assert len(set(p.tolist())) == N, "every world draws its own sizes"
    _layout(env, gap_by_level=True)  # pi_mj: the gap grows with the level
    assert torch.allclose(ring_world(env).gap[:, 0], LEVELS.float() / 9)
    _layout(env, flat_ratio=1.0)
    assert (env.sim.obstacles.height_at(pts) == 0).all() and ring_world(env).flat.all()


def test_robot_rests_on_a_raised_platform_that_its_height_map_shows(env):
    _layout(env, platform_height=[0.3, 0.3])
    env.event_manager.term("reset_state")(env, _everyone())  # S8(B, C) on top of the platform
    assert (env.robot.root_pos[:, 2] >= 0.3 + UMV.spawn_height - 1e-5).all()
    env.sim.set_joint_targets(torch.zeros(N, 4), torch.zeros(N, 4))
    for _ in range(20):
        env.sim.step()
    assert env.robot.root_pos[:, 2] == pytest.approx([0.3 + UMV.spawn_height] * N, abs=0.03)
    h1 = _term(env, "critic", "height_map_h1")(env).view(N, 16, 7)
    rear = h1[:, :4]  # cells 0.25 m behind to 0.05 m ahead of the rear axle: on the platform (half size >= 1 m)
    assert rear.abs().max() < 0.04, "a robot on the platform sees the platform level with its wheels"


def test_height_maps_put_a_known_box_in_the_right_cells(env):
    set_tables(
        env,
        torch.tensor([[[1.9, 0.0]]]).expand(N, 1, 2),
        torch.tensor([[[1.08, 2.0]]]).expand(N, 1, 2),
        torch.full((N, 1), 0.4),
    )  # x in [0.82, 2.98], top 0.4 m
    yaw = torch.zeros(N)
    place_robot(env, _everyone(), torch.zeros(N, 2), yaw)
    h1 = _term(env, "critic", "height_map_h1")(env).view(N, 16, 7)  # x = 0.25 + 0.1 i
    h2 = _term(env, "critic", "height_map_h2")(env).view(N, 16, 7)  # x = -0.5 + 0.2 i
    assert torch.allclose(h1[:, 6:], torch.tensor(0.4), atol=1e-4) and h1[:, :6].abs().max() < 1e-4
    assert torch.allclose(h2[:, 7:], torch.tensor(0.4), atol=1e-4) and h2[:, :7].abs().max() < 1e-4
    # turned around, 0.4 m up in the air, facing a box behind the origin: same cells, height relative to the bike
    set_tables(
        env,
        torch.tensor([[[-1.9, 0.0]]]).expand(N, 1, 2),
        torch.tensor([[[1.08, 2.0]]]).expand(N, 1, 2),
        torch.full((N, 1), 0.4),
    )
    place_robot(env, _everyone(), torch.zeros(N, 2), yaw + math.pi, z_offset=torch.full((N,), 0.4))
    h1 = _term(env, "critic", "height_map_h1")(env).view(N, 16, 7)
    assert torch.allclose(h1[:, 6:], torch.tensor(0.0), atol=1e-4) and torch.allclose(h1[:, :6], torch.tensor(-0.4))


def test_h1_noise_is_drawn_per_episode_and_constant_within_it(env):
    set_tables(env, torch.zeros(N, 1, 2), torch.ones(N, 1, 2), torch.zeros(N, 1))  # flat: only the bias shows
    place_robot(env, _everyone(), torch.zeros(N, 2), torch.zeros(N))
    noisy, clean = _term(env, "actor", "height_map_h1"), _term(env, "critic", "height_map_h1")
    first = noisy(env) - clean(env)
    assert torch.equal(noisy(env) - clean(env), first), "constant within an episode"
    assert torch.allclose(first, first[:, :1].expand_as(first)) and first.abs().max() <= 0.05
    assert (noisy.drift.abs() <= 0.1).all() and noisy.drift.std() > 0 and first[:, 0].std() > 0
    drift = noisy.drift.clone()
    mask = torch.zeros(N, dtype=torch.bool)
    mask[0] = True
    noisy.reset(mask)
    second = noisy(env) - clean(env)
    assert not torch.allclose(second[0], first[0]) and torch.equal(second[1:], first[1:])
    assert not torch.equal(noisy.drift[0], drift[0]) and torch.equal(noisy.drift[1:], drift[1:])


def test_curriculum_moves_a_level_up_after_a_success_and_down_after_a_failure(env):
    place_robot(env, _everyone(), torch.zeros(N, 2), torch.zeros(N))
    goal = env.command_manager.term("goal")
    far = torch.tensor([5.0, 0.0]).expand(N, 2).clone()
    far[[0, 2, 4]] = torch.tensor([0.3, 0.0])  # within 1 m: success
    goal.set_goal(_everyone(), far)
    rw = ring_world(env)
    rw.level.copy_(torch.tensor([3, 3, 9, 0, 5, 5, 5, 5]))
    mask = torch.tensor([True, True, True, True, False, False, False, False])
    logs = terrain_levels(env, mask, command="goal", radius=1.0)
    assert rw.level.tolist() == [4, 2, 9, 0, 5, 5, 5, 5]  # up, down, clipped at L-1 and at 0, unmasked kept
    assert float(logs["mean"]) == pytest.approx(rw.level.float().mean().item())
    assert sum(float(logs[f"level_{k}"]) for k in range(10)) == pytest.approx(1.0)
    assert float(logs["max"]) == 9 and float(logs["min"]) == 0


def test_curriculum_keeps_the_level_of_a_flat_world_and_of_an_episode_that_got_half_way(env):
    place_robot(env, _everyone(), torch.zeros(N, 2), torch.zeros(N))
    goal = env.command_manager.term("goal")
    goal.set_goal(_everyone(), torch.tensor([6.0, 0.0]).expand(N, 2).clone())  # 6 m from where the episode started
    ended = torch.tensor([[5.8, 0.0], [1.0, 0.0], [4.0, 0.0], [4.0, 0.0], [1.0, 0.0], [0, 0], [0, 0], [0, 0]])
    place_robot(env, _everyone(), ended, torch.zeros(N))  # 0.2, 5.0, 2.0, 2.0, 5.0 m short of the goal
    rw = ring_world(env)
    rw.level.fill_(5)
    rw.flat.copy_(torch.tensor([False, False, False, True, True, False, False, False]))
    mask = torch.tensor([True, True, True, True, True, False, False, False])
    terrain_levels(env, mask, command="goal", radius=1.0, demote_fraction=0.5, hold_flat=True)
    # up (near the goal), down (not half way), kept (past half way), kept twice (flat worlds)
    assert rw.level.tolist() == [6, 4, 5, 5, 5, 5, 5, 5]
    rw.flat.zero_()


def test_success_at_the_top_level_counts_only_the_latest_episodes_run_there_with_tables(env):
    place_robot(env, _everyone(), torch.zeros(N, 2), torch.zeros(N))
    goal = env.command_manager.term("goal")
    rw = ring_world(env)
    rw.top_outcome.fill_(float("nan"))
    rw.flat.copy_(torch.tensor([False, False, False, True, False, False, False, False]))
    rw.level.copy_(torch.tensor([9, 9, 9, 9, 5, 9, 9, 9]))
    ends = torch.tensor([[0.3, 0.0], [0.3, 0.0], [5.0, 0.0], [0.3, 0.0], [0.3, 0.0], [5.0, 0.0], [0, 0], [0, 0]])
    goal.set_goal(_everyone(), ends)  # within the 0.5 m success radius: 0, 1, 3, 4
    mask = torch.tensor([True, True, True, True, True, False, False, False])
    logs = terrain_levels(env, mask, command="goal", radius=1.0)
    # at the top with tables: 0, 1 reached, 2 not; 3 is flat, 4 below the top, 5-7 not reset
    assert float(logs["success_top"]) == pytest.approx(2 / 3)
    rw.level.copy_(torch.tensor([9, 3, 9, 9, 5, 9, 9, 9]))
    only_first_two = torch.tensor([True, True, False, False, False, False, False, False])
    logs = terrain_levels(env, only_first_two, command="goal", radius=1.0)  # env 1 ran its latest one lower
    assert float(logs["success_top"]) == pytest.approx(1 / 2)
    rw.flat.zero_()


def test_goals_lie_outside_the_platform_within_8_m_and_the_forward_sector(env):
    _layout(env)
    yaw0 = torch.linspace(-0.1, 0.1, N)
    start = torch.rand(N, 2) * 0.2 - 0.1
    place_robot(env, _everyone(), start, yaw0)
    goal = env.command_manager.term("goal")
    p = ring_world(env).platform_half
    for _ in range(25):
        goal.resample(_everyone())
        rel = goal.goal_w - start
        chebyshev = torch.maximum(goal.goal_w[:, 0].abs(), goal.goal_w[:, 1].abs())
        assert (chebyshev > p + 0.2).all()  # 0.3 m margin along the goal direction: >= 0.3 / sqrt(2) per axis
        assert (torch.linalg.vector_norm(rel, dim=1) <= 8.0 + 1e-4).all()
        heading = torch.atan2(rel[:, 1], rel[:, 0]) - yaw_from_quat(env.robot.root_quat)
        assert (torch.remainder(heading + math.pi, 2 * math.pi) - math.pi).abs().max() <= math.pi / 2 + 1e-4
        assert (goal.command[:, 0] >= -1e-4).all()  # the heading-frame observation is ahead of the bike
        assert torch.allclose(torch.linalg.vector_norm(goal.command, dim=1), goal.distance(), atol=1e-4)


def test_wheels_on_a_table_are_detected(env):
    set_tables(
        env,
        torch.zeros(N, 2, 2),
        torch.tensor([[[1.5, 1.0], [0.2, 0.2]]]).expand(N, 2, 2),
        torch.tensor([[0.3, 0.0]]).expand(N, 2),
    )
    place_robot(env, _everyone(), torch.tensor([[-0.3, 0.0]]).expand(N, 2), torch.zeros(N))
    env.sim.step()
    on = wheels_on_tables(env, 2)
    assert on[:, 0].all() and not on[:, 1].any()


def test_evaluation_mode_freezes_the_training_machinery(env):
    from umv_lab.envs.manager_based_rl_env import NO_TIME_OUT

    tm = env.termination_manager
    assert not all(tm.enabled.values()), "jump starts with Table S10's terminations off"
    env.set_evaluation_mode()  # what every jump evaluation runs in (it cannot be undone: the ablation below uses it)
    assert all(tm.enabled.values()) and env.max_episode_length == NO_TIME_OUT
    env.episode_length_buf.fill_(round(env.max_episode_length_s / env.step_dt))  # the training time-out is due
    for _ in range(3):
        env.step(torch.zeros(N, 4))
    assert not tm.values["time_out"].any()
    ring_world(env).level.copy_(LEVELS)
    env.curriculum_manager.compute(_everyone())  # as if every episode ended: no terrain curriculum any more
    assert torch.equal(ring_world(env).level, LEVELS) and not env.curriculum_manager.enabled
    assert "interval" in env.event_manager.disabled


def test_jump_ablation_runs_on_an_untrained_policy(trained, tmp_path):
    _, env, actor = trained
    points = jump_ablation.grid(heights=(0.0, 0.4), gaps=(0.2, 0.6))
    assert len(points) == N
    result = jump_ablation.evaluate_jump_ablation(env, actor, points, seconds=1.0, hold_s=0.2)
    assert result.success.shape == (N,) and ((result.success >= 0) & (result.success <= 1)).all()
    assert "JumpGap" in result.table() and set(result.summary()) == {*jump_ablation.VARIANTS, "outcomes"}
    # every episode has one outcome, and the successes among them are the success rate
    assert [sum(c.values()) for c in result.outcomes] == [result.repeats] * N
    assert [c["success"] / result.repeats for c in result.outcomes] == pytest.approx(result.success.tolist())
    assert result.plot(tmp_path / "ablation.png").stat().st_size > 1000


@pytest.fixture()
def runner(trained):
    from umv_lab.rl.train import make_runner

    cfg, env, _ = trained
    return make_runner(env, cfg, log_dir=None)


def test_checkpoints_carry_the_terrain_levels_to_a_resumed_run(env, runner, tmp_path):
    ring_world(env).level.copy_(LEVELS)
    runner.save(str(tmp_path / "model_0.pt"))
    saved = torch.load(tmp_path / "model_0.pt", weights_only=True)["infos"]["task_state"]
    assert torch.equal(saved["ring_world"]["level"], LEVELS) and saved["ring_world"]["level"].device.type == "cpu"
    ring_world(env).level.zero_()  # a fresh run starts every env at level 0
    assert runner.load_checkpoint_file(tmp_path / "model_0.pt") == ["ring_world"]
    assert torch.equal(ring_world(env).level, LEVELS)
    # a run resumed with more environments repeats the saved levels over them, clipped to [0, L - 1]
    env.task_state.load_state_dict({"ring_world": {"level": torch.tensor([2, 12])}})
    assert ring_world(env).level.tolist() == [2, 9] * (N // 2)


def test_a_checkpoint_of_the_old_layout_still_restores_the_terrain_levels(env, runner, tmp_path):
    runner.save(str(tmp_path / "model_0.pt"))
    old = torch.load(tmp_path / "model_0.pt", weights_only=True)
    old["infos"] = {"env_state": {"terrain_level": torch.tensor([2, 9])}}  # as checkpoints before task_state
    torch.save(old, tmp_path / "model_1.pt")
    ring_world(env).level.zero_()
    assert runner.load_checkpoint_file(tmp_path / "model_1.pt") == ["ring_world"]
    assert ring_world(env).level.tolist() == [2, 9] * (N // 2)
    old["infos"] = {"env_state": {}}  # a task without terrain state restores nothing
    torch.save(old, tmp_path / "model_2.pt")
    assert runner.load_checkpoint_file(tmp_path / "model_2.pt") == []
    assert ring_world(env).level.tolist() == [2, 9] * (N // 2)
