"""Guided tracking: the Hermite guideline, its arc-length table and anchoring, the guideline command, and the
hop / turn evaluations on an untrained policy."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import pytest
import torch

from umv_lab.mdp.guideline import Anchor, Guideline, hermite, hop_guideline, three_point_turn_guideline
from umv_lab.mdp.guideline_command import GuidelineCommand
from umv_lab.utils.math import quat_from_euler_xyz, yaw_from_quat


def _random_guideline(seed: int = 0) -> tuple[Guideline, torch.Tensor, torch.Tensor, torch.Tensor]:
    gen = torch.Generator().manual_seed(seed)
    knots = torch.cumsum(torch.rand(5, 3, generator=gen) + 0.2, 0)
    t_out = torch.randn(5, 3, generator=gen)
    t_in = torch.randn(5, 3, generator=gen)
    return Guideline(knots, t_out, t_in), knots, t_out, t_in


def test_curve_passes_through_its_knots_with_its_tangents():
    g, knots, t_out, t_in = _random_guideline()
    ks = torch.arange(5, dtype=torch.float32)
    torch.testing.assert_close(g.point_at_g(ks), knots, atol=1e-5, rtol=0)
    # leaving knot i (i < 4) with its out-tangent, arriving at knot i + 1 with its in-tangent
    torch.testing.assert_close(g.tangent_at_g(ks[:-1]), t_out[:-1], atol=1e-5, rtol=0)
    arrive = g.tangent_at_g(ks[1:] - 1e-6)
    torch.testing.assert_close(arrive, t_in[1:], atol=1e-4, rtol=0)


def test_arc_length_matches_a_fine_polyline():
    g, knots, t_out, t_in = _random_guideline(1)
    u = torch.linspace(0, 1, 20001)
    total = 0.0
    for i in range(4):
        p = hermite(
            knots[i].expand(len(u), 3),
            t_out[i].expand(len(u), 3),
            knots[i + 1].expand(len(u), 3),
            t_in[i + 1].expand(len(u), 3),
            u,
        )
        total += float(torch.linalg.vector_norm(p[1:] - p[:-1], dim=1).sum())
    assert g.length == pytest.approx(total, rel=2e-3)
    # the table is consistent: arc length between two table points equals the distance along the points
    s = torch.linspace(0, g.length, 50)
    torch.testing.assert_close(g.s_of_g(g.g_of_s(s)), s, atol=1e-4, rtol=0)
    pts = g.point(torch.linspace(0, g.length, 4001))
    assert float(torch.linalg.vector_norm(pts[1:] - pts[:-1], dim=1).sum()) == pytest.approx(g.length, rel=2e-3)


def test_anchoring_maps_points_and_orientations():
    n = 3
    anchor = Anchor(n, "cpu")
    pos = torch.tensor([[1.0, 2.0, 0.3], [0.0, 0.0, 0.0], [-1.0, 5.0, 0.1]])
    yaw = torch.tensor([math.pi / 2, 0.0, -2.5])
    anchor.set(torch.tensor([True, True, True]), pos, yaw)
    forward = torch.tensor([[1.0, 0.0, 0.5]]).expand(n, 3)
    world = anchor.to_world(forward)
    torch.testing.assert_close(world[0], torch.tensor([1.0, 3.0, 0.8]), atol=1e-6, rtol=0)  # x turned onto +y
    torch.testing.assert_close(world[1], torch.tensor([1.0, 0.0, 0.5]), atol=1e-6, rtol=0)
    torch.testing.assert_close(anchor.to_local(world), forward, atol=1e-5, rtol=0)
    local_q = quat_from_euler_xyz(torch.zeros(n), torch.zeros(n), torch.full((n,), 0.3))
    torch.testing.assert_close(
        yaw_from_quat(anchor.quat_to_world(local_q)),
        torch.atan2(torch.sin(yaw + 0.3), torch.cos(yaw + 0.3)),
        atol=1e-5,
        rtol=0,
    )
    # a masked set leaves the others alone
    anchor.set(torch.tensor([False, True, False]), pos + 1.0, yaw + 1.0)
    assert torch.equal(anchor.pos[0], pos[0]) and torch.equal(anchor.pos[1], pos[1] + 1.0)


def test_hop_guideline_reaches_its_apex_and_turn_reverses_the_heading():
    hop = hop_guideline(apex=0.6, speed=2.0, lead_in=0.5, lead_out=1.0)
    z = hop.points[:, 2]
    assert float(z.max()) == pytest.approx(0.6, abs=1e-4) and float(z.min()) >= -1e-6
    top = hop.points[int(z.argmax())]
    assert float(top[0]) == pytest.approx(0.5 + (hop.knots[3, 0].item() - 0.5) / 2, abs=0.02)  # mid-hop
    turn = three_point_turn_guideline(radius=1.2, reverse_radius=1.0)
    end_yaw = turn.euler(torch.tensor([turn.length]))[0, 2]
    assert float(end_yaw) == pytest.approx(math.pi, abs=1e-5)
    torch.testing.assert_close(
        turn.direction(torch.tensor([turn.length])), torch.tensor([[-1.0, 0.0, 0.0]]), atol=1e-4, rtol=0
    )
    # the cusps: the direction of travel flips at knots 1 and 2
    for k in (1, 2):
        s = turn.s_of_g(torch.tensor([k - 1e-3, k + 1e-3]))
        d = turn.direction(s)
        assert float((d[0] * d[1]).sum()) < -0.9


def _fake_env(n: int) -> SimpleNamespace:
    robot = SimpleNamespace(root_pos=torch.zeros(n, 3), root_quat=torch.tensor([[0.0, 0.0, 0.0, 1.0]]).repeat(n, 1))
    return SimpleNamespace(num_envs=n, device=torch.device("cpu"), robot=robot)


def test_command_anchors_at_the_trigger_tracks_progress_and_completes():
    n = 2
    env = _fake_env(n)
    guide = hop_guideline(apex=0.4)
    cmd = GuidelineCommand(env, guide, trigger_s=(100.0, 100.0), lookahead=0.3, min_speed=0.5)
    env.robot.root_pos[:] = torch.tensor([[2.0, 3.0, 0.1], [0.0, 0.0, 0.1]])
    yaw = torch.tensor([math.pi / 2, 0.0])
    env.robot.root_quat[:] = quat_from_euler_xyz(torch.zeros(n), torch.zeros(n), yaw)
    cmd.update(0.02)
    assert not cmd.active.any() and torch.equal(cmd.command, torch.zeros(n, 1))
    torch.testing.assert_close(cmd.local_position(), torch.zeros(n, 3))  # the anchor follows before the trigger
    cmd.fire(torch.tensor([True, False]))
    cmd.update(0.02)
    assert cmd.active.tolist() == [True, False] and cmd.command[:, 0].tolist() == [1.0, 0.0]
    torch.testing.assert_close(cmd.p_goal[0], torch.tensor([2.0, 3.3, 0.1]), atol=1e-3, rtol=0)  # 0.3 m ahead, +y
    # walk the bike along the anchored guideline: progress grows, the reward d_{t-1} - d_t is positive
    last = 0.0
    for s in torch.linspace(0.05, guide.length, 60):
        world = cmd.anchor.to_world(guide.point(s.expand(n)))
        env.robot.root_pos[0] = world[0]
        closing = float(cmd.goal_distance[0] - cmd.distance_to_goal()[0])
        assert closing > 0.0
        cmd.update(0.02)
        assert float(cmd.progress[0]) >= last
        last = float(cmd.progress[0])
        if cmd.done[0]:
            break
    assert bool(cmd.done[0]) and not bool(cmd.active[0]) and float(cmd.command[0, 0]) == 0.0
    cmd.reset(torch.tensor([True, True]))
    assert cmd.metric("success").tolist() == [1.0, 0.0] and cmd.metric("triggered").tolist() == [1.0, 0.0]


def _tracking_paid(
    guide: Guideline, speed: float, steps: int, on_ground: bool = False, max_speed: float | None = None
) -> list[float]:
    """``guideline_progress`` of each step of a bike moved along ``guide`` at ``speed`` (its root dropped to the
    ground with ``on_ground``) from the trigger, for ``steps`` steps or until the guideline completes."""
    from umv_lab.mdp.guideline_rewards import guideline_progress

    dt, env = 0.02, _fake_env(1)
    cmd = GuidelineCommand(env, guide, trigger_s=(0.0, 0.0), lookahead=0.3)
    env.step_dt = dt
    env.command_manager = SimpleNamespace(term=lambda name: cmd)
    cmd.update(dt)
    paid, s = [], 0.0
    while not bool(cmd.done[0]) and len(paid) < steps:
        s = min(s + speed * dt, float(guide.length))
        p = cmd.anchor.to_world(guide.point(torch.tensor([s])))[0]
        if on_ground:
            p[2] = 0.0
        env.robot.root_pos[0] = p
        paid.append(float(guideline_progress(env, max_speed=max_speed)[0]))
        cmd.update(dt)
    return paid


def test_tracking_pays_the_closing_speed_on_the_path_and_less_on_the_ground_under_a_hop():
    """guideline_progress is a rate: a bike moving along the guideline at v earns ~v per step (then x weight x
    dt like every term), so Table S6's weight 200 is on the scale of the orientation term's 150; rolling on the
    ground under the hop earns less than following the arc."""
    speed, guide = 2.0, hop_guideline(apex=0.4)
    on_path, grounded = _tracking_paid(guide, speed, 1000), _tracking_paid(guide, speed, 1000, on_ground=True)
    assert sum(on_path) / len(on_path) == pytest.approx(speed, rel=0.1)  # m/s of closing, not m per step
    assert min(on_path) > 0.0
    assert sum(grounded) < 0.95 * sum(on_path)


def test_tracking_rate_is_capped_at_the_guidelines_pace():
    """With ``max_speed`` a bike racing along the turn's first arc earns no more than one at the pace,
    so speed cannot buy what the key orientation (level, no lean) takes away."""
    guide = three_point_turn_guideline()

    def rate(speed: float, max_speed: float | None) -> float:
        paid = _tracking_paid(guide, speed, 25, max_speed=max_speed)  # half a second, on the first arc (1.9 m)
        return sum(paid) / len(paid)

    assert rate(3.0, None) == pytest.approx(3.0, rel=0.15)  # uncapped: paid the racing speed
    assert rate(3.0, 0.6) <= 0.6 + 1e-6
    assert rate(0.6, 0.6) == pytest.approx(rate(3.0, 0.6), rel=0.1)  # at the pace nothing is lost


def test_orientation_progress_pays_turning_towards_the_key_and_nothing_for_holding():
    """keyframe_orientation_progress (Table S6's second form): turning towards the key orientation pays its rate,
    holding any orientation pays 0, turning away costs."""
    from umv_lab.mdp.guideline_rewards import keyframe_orientation_progress

    dt, env = 0.02, _fake_env(3)
    cmd = GuidelineCommand(env, three_point_turn_guideline(), trigger_s=(0.0, 0.0))
    env.step_dt = dt
    env.command_manager = SimpleNamespace(term=lambda name: cmd)
    cmd.update(dt)  # anchored at heading 0: the key is level, heading 0
    zeros = torch.zeros(3)

    def set_yaw(yaw: list[float]) -> None:
        env.robot.root_quat[:] = quat_from_euler_xyz(zeros, zeros, torch.tensor(yaw))

    set_yaw([0.3, 0.3, 0.3])
    cmd.update(dt)
    set_yaw([0.2, 0.3, 0.4])  # towards the key, held, away
    paid = keyframe_orientation_progress(env)
    torch.testing.assert_close(paid, torch.tensor([0.1, 0.0, -0.1]) / dt, atol=1e-3, rtol=1e-3)


def test_progress_does_not_jump_across_a_cusp():
    n = 1
    env = _fake_env(n)
    turn = three_point_turn_guideline()
    cmd = GuidelineCommand(env, turn, trigger_s=(0.0, 0.0), window=0.6)
    cmd.update(0.02)
    # a point on the reverse leg close to the first leg's start: with progress 0 it is outside the window
    s_rev = torch.tensor([turn.s_of_g(torch.tensor([1.9])).item()])
    env.robot.root_pos[:] = turn.point(s_rev)
    cmd.update(0.02)
    assert float(cmd.progress[0]) <= 0.6 + 1e-6
    assert float(cmd.lag()[0]) == pytest.approx(0.0, abs=1e-6)


def test_progress_only_advances_when_moving_the_guidelines_way():
    """A bike that swings wide on the turn's first arc and crosses the reverse leg going forward (the way a CPU
    policy gamed the window) gains no progress past the cusp; reversing down the same leg does."""
    env = _fake_env(1)
    turn = three_point_turn_guideline()
    cmd = GuidelineCommand(env, turn, trigger_s=(0.0, 0.0), window=0.6)
    cmd.update(0.02)
    s_cusp = float(turn.s_of_g(torch.tensor([1.0])))

    def walk(s_from: float, s_to: float, steps: int = 20) -> None:
        for s in torch.linspace(s_from, s_to, steps):
            env.robot.root_pos[:] = cmd.anchor.to_world(turn.point(s.reshape(1)))
            cmd.update(0.02)

    walk(0.0, s_cusp - 0.3)
    before = float(cmd.progress[0])
    assert before == pytest.approx(s_cusp - 0.3, abs=0.05)
    walk(s_cusp + 0.25, s_cusp + 0.05)  # through the reverse leg's points, against its direction
    assert float(cmd.progress[0]) <= s_cusp + 0.05
    walk(s_cusp - 0.3, s_cusp)  # back on the first leg, up to the cusp
    walk(s_cusp, s_cusp + 0.4)  # and down the reverse leg the guideline's way
    assert float(cmd.progress[0]) == pytest.approx(s_cusp + 0.4, abs=0.05)


@pytest.mark.parametrize("task, suite", [("hop", "hop"), ("three_point_turn", "turn")])
def test_guided_eval_runs_on_an_untrained_policy(task, suite, tmp_path, capsys):
    from umv_lab.eval.cli import run_eval

    out = tmp_path / "eval"
    code = run_eval(
        [
            f"checkpoint=untrained:{task}",
            f"suite={suite}",
            "repeats=4",
            "seconds=1.0",
            "sim.device=cpu",
            f"out={out}",
            "env.commands.guide.params.trigger_s=[0.1,0.2]",
        ]
    )
    assert code == 0
    result = json.loads((out / f"{suite}.json").read_text())
    assert result["suite"] == suite and result["episodes"] == 4 and 0.0 <= result["success"] <= 1.0
    assert sum(result["failures"].values()) == 4 - round(4 * result["success"])
    # the terminated episodes are named by the terms that ended them, each once
    assert sum(result["terminated_by"].values()) == result["failures"]["terminated"]


def test_the_hop_adds_its_margin_ramp_to_the_guided_curriculum():
    from umv_lab.config.loader import compose_task

    hop, turn = (compose_task(t)["env"]["curriculum"] for t in ("hop", "three_point_turn"))
    assert set(hop) == set(turn) | {"guideline_margin"}  # the shared file's terms, and the task's own
    ramp = hop["guideline_margin"]["params"]
    assert ramp["term"] == "guideline_deviation" and ramp["end"] < ramp["start"]


def test_hop_sweep_finds_one_run_per_apex_and_refuses_duplicates(tmp_path):
    from umv_lab.errors import ConfigError
    from umv_lab.eval.hop_sweep import sweep_runs

    for name, apex in (("h06", 0.6), ("h02", 0.2), ("h04", 0.4)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "config.yaml").write_text(f"env:\n  commands:\n    guide:\n      params: {{apex: {apex}}}\n")
    (tmp_path / "notes").mkdir()  # not a run: ignored
    assert [(a, d.name) for a, d in sweep_runs(tmp_path)] == [(0.2, "h02"), (0.4, "h04"), (0.6, "h06")]
    (tmp_path / "h04b").mkdir()
    (tmp_path / "h04b" / "config.yaml").write_text("env:\n  commands:\n    guide:\n      params: {apex: 0.4}\n")
    with pytest.raises(ConfigError, match="share an apex"):
        sweep_runs(tmp_path)


def test_hop_sweep_evaluates_each_height_with_its_own_guideline(tmp_path):
    """The untrained baseline over two apexes: each point's episodes run the guideline of its height, and the
    JSON and the plot are written."""
    from umv_lab.eval.cli import run_eval

    out = tmp_path / "sweep"
    args = ["checkpoint=untrained:hop", "suite=hop_sweep", "heights=0.2,0.6", "repeats=4", "seconds=1.0"]
    code = run_eval([*args, "sim.device=cpu", f"out={out}", "env.commands.guide.params.trigger_s=[0.1,0.2]"])
    assert code == 0
    points = json.loads((out / "hop_sweep.json").read_text())["points"]
    assert [p["apex"] for p in points] == [0.2, 0.6]
    assert all(p["episodes"] == 4 and 0.0 <= p["success"] <= 1.0 for p in points)
    assert (out / "hop_sweep.png").stat().st_size > 0
