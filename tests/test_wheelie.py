"""Wheelies on the Yoll robot: q_y in the twist tasks' actions and observations, the wheelie start, the wheelie's
terminations and rewards on constructed states, the table world of the autonomous wheelie, ``umv eval suite=wheelie``
on untrained policies, and the jump on the Yoll robot with its ablation."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import pytest
import torch

from umv_lab.errors import ConfigError
from umv_lab.mdp import wheelie, wheelie_table
from umv_lab.robot import params as robot_params

CELLS = 25  # the tracking grid's


@pytest.fixture(scope="module")
def steerable():
    """``(cfg, env, actor)`` of an untrained steerable wheelie, 25 envs, every start on the rear wheel."""
    from umv_lab.eval.wheelie import WHEELIE_START
    from umv_lab.rl.policy import load_trained

    return load_trained("untrained:steerable_wheelie", [WHEELIE_START, f"env.num_envs={CELLS}"])


@pytest.fixture(scope="module")
def autonomous():
    """``(cfg, env, actor)`` of an untrained autonomous wheelie, 8 envs."""
    from umv_lab.rl.policy import load_trained

    return load_trained("untrained:autonomous_wheelie", ["env.num_envs=8"])


def _all(env) -> torch.Tensor:
    return torch.ones(env.num_envs, dtype=torch.bool)


def _reset(env, **params) -> None:
    spec = env.cfg["events"]["reset_state"]["params"]
    wheelie.reset_wheelie_state(env, _all(env), **{**spec, **params})


def test_yoll_joint_is_observed_and_actuated_last(steerable):
    _, env, _ = steerable
    describe = env.action_manager.terms[0].func.describe()
    assert describe["joints"] == list(robot_params.actuated_joints("yoll")) and describe["joints"][-1] == "q_y"
    assert describe["scales"][-1] == pytest.approx(robot_params.ACTION_SCALES["twist"]["q_y"])
    # on both wheels at rest, a q_y action holds the Yoll joint at scale x action, and the observation reads it
    _reset(env, wheelie_ratio=0.0, lin_vel_x=[0.0, 0.0], roll=[0.0, 0.0], joint_pos={})
    action = torch.zeros(env.num_envs, env.action_manager.action_dim)
    action[:, -1] = 2.5  # 0.25 rad
    for _ in range(25):
        obs, *_ = env.step(action)
    q_y = env.robot.joint_pos[:, env.robot.joint_index("q_y")]
    assert torch.allclose(q_y, torch.full_like(q_y, 0.25), atol=0.04)
    layout = env.observation_manager.layout("actor")
    start = {t["name"]: sum(u["dim"] for u in layout[:i]) for i, t in enumerate(layout)}
    assert torch.allclose(obs["actor"][:, start["yoll_pos"]], q_y, atol=0.01), "q_y observed (noise std 0.001)"
    assert {"yoll_pos", "yoll_vel"} <= {t["name"] for t in env.observation_manager.layout("critic")}


def test_wheelie_start_rests_on_the_rear_wheel_inside_the_band(steerable):
    _, env, _ = steerable
    _reset(env, wheelie_ratio=1.0, pitch=[0.5, 0.6], lin_vel_x=[1.5, 1.5])
    pitch = wheelie.nose_up_pitch(env)
    assert ((pitch > 0.5 - 1e-3) & (pitch < 0.6 + 1e-3)).all()
    assert torch.allclose(env.robot.root_pos[:, 2], torch.full((env.num_envs,), robot_params.UMV.spawn_height))
    r = env.robot
    assert torch.allclose(
        r.joint_vel[:, r.joint_index("q_w")] * robot_params.UMV.wheel_radius, torch.full((25,), 1.5), atol=1e-3
    )
    speed = torch.linalg.vector_norm(r.root_lin_vel_w[:, :2], dim=1)
    assert torch.allclose(speed, torch.full((25,), 1.5), atol=1e-3) and (r.root_lin_vel_w[:, 2].abs() < 1e-3).all()
    hold = torch.zeros(env.num_envs, env.action_manager.action_dim)
    hold[:, 1] = 1.5 / robot_params.UMV.wheel_radius / robot_params.ACTION_SCALES["twist"]["q_w"]  # keep rolling
    for _ in range(3):  # the tyre starts just touching: its contact force builds up over the first substeps
        env.step(hold)
    assert wheelie.on_rear_wheel(env).all(), "rear tyre down, front tyre up"
    _reset(env, wheelie_ratio=0.0, drive_z=[0.0, 0.0], drive_pitch=[0.0, 0.0], lin_vel_x=[1.5, 1.5], joint_pos={})
    for _ in range(3):
        env.step(hold)
    front, rear = wheelie.wheel_forces(env)
    assert (front > wheelie.CONTACT_N).all() and (rear > wheelie.CONTACT_N).all(), "a driving start is on both wheels"
    assert (wheelie.nose_up_pitch(env).abs() < 0.1).all()


def _fake_env(front: torch.Tensor, rear: torch.Tensor, g: torch.Tensor | None = None):
    cols = {"front_wheel": 0, "rear_wheel": 1}
    contacts = SimpleNamespace(peak=torch.stack((front, rear), 1), column=lambda body: cols[body])
    n = front.shape[0]
    return SimpleNamespace(
        num_envs=n,
        device=torch.device("cpu"),
        step_dt=0.02,
        tensor_cache={},
        sim=SimpleNamespace(contacts=contacts),
        robot=SimpleNamespace(projected_gravity=g if g is not None else torch.tensor([[0.0, 0.0, -1.0]]).repeat(n, 1)),
    )


def test_front_touchdown_fires_only_once_the_wheelie_was_reached():
    # env 0: front up 0.3 s then down (a lost wheelie); env 1: up 0.1 s then down (a bounce in the lift-up);
    # env 2: always down (driving); each step's forces per env
    n, steps = 3, 40
    up_until = torch.tensor([15, 5, 0])
    down_value, rear = torch.tensor(200.0), torch.full((n,), 200.0)
    touch = env = None
    fired = torch.zeros(steps, n, dtype=torch.bool)
    late = torch.zeros(steps, n, dtype=torch.bool)
    deadline = None
    for k in range(steps):
        front = torch.where(torch.tensor(k) < up_until, torch.zeros(n), down_value.expand(n))
        env = _fake_env(front, rear)
        if touch is None:
            touch = wheelie.FrontWheelTouchdown(env, arm_s=0.2)
            deadline = wheelie.WheelieLiftDeadline(env, lift_s=0.6, arm_s=0.2)
        touch.timer.env = deadline.timer.env = env
        fired[k] = touch(env)
        late[k] = deadline(env)
    assert fired[:, 0].any() and int(fired[:, 0].float().argmax()) == 15, "env 0 fails when its front wheel lands"
    assert not fired[:, 1].any() and not fired[:, 2].any(), "no wheelie yet: front contact is allowed"
    assert not late[:, 0].any(), "env 0 reached the wheelie in time"
    assert late[29:, 1].all() and late[29:, 2].all() and not late[:29].any(), "no wheelie 0.6 s after the reset"
    touch.reset(torch.tensor([True, False, False]))
    assert not touch.timer.armed[0] and touch.timer.up_time[0] == 0.0 and touch.timer.elapsed[0] == 0.0
    deadline.reset(torch.tensor([False, True, False]))
    assert not deadline(env)[1] and deadline(env)[2], "the deadline counts from each env's own reset"


def test_pitch_band_and_gated_tracking_rewards():
    pitch = torch.tensor([0.0, 0.3, 0.55, 0.8, 1.1])
    g = torch.stack((-torch.sin(pitch), torch.zeros(5), -torch.cos(pitch)), 1)
    env = _fake_env(torch.zeros(5), torch.full((5,), 100.0), g)
    band = wheelie.pitch_band_exp(env, band=(0.3, 0.8), sigma=0.5)
    assert torch.allclose(band[1:4], torch.ones(3), atol=1e-5), "1 inside the band"
    assert band[0] == pytest.approx(math.exp(-0.3 / 0.25), rel=1e-4) and band[4] == pytest.approx(
        math.exp(-0.3 / 0.25), rel=1e-4
    )
    # tracking pays only on the rear wheel alone: the same command and motion, front down or up
    env.command_manager = SimpleNamespace(get=lambda name: torch.tensor([[1.0, 0.0]]).repeat(5, 1))
    env.robot.root_lin_vel_b = torch.tensor([[1.0, 0.0, 0.0]]).repeat(5, 1)
    env.robot.root_ang_vel_w = torch.zeros(5, 3)
    up = wheelie.wheelie_track_lin_vel_x_exp(env)
    env.sim.contacts.peak[:, 0] = 50.0
    assert torch.allclose(up, torch.ones(5)) and (wheelie.wheelie_track_yaw_rate_exp(env) == 0).all()


def test_table_world_puts_the_goal_beside_the_edge_clear_of_the_start(autonomous):
    _, env, _ = autonomous
    spec = env.cfg["events"]["table"]["params"]
    wheelie_table.reset_table_side(env, _all(env), **{**spec, "offset": [0.4, 0.4]})
    state = wheelie_table.table_side(env)
    heights = env.sim.obstacles.height_at
    n = env.num_envs
    left = torch.stack((-torch.sin(state.edge_yaw), torch.cos(state.edge_yaw)), 1)  # of the target heading
    assert (state.side == 1).all(), "side: left"
    beside = state.goal + left * 0.45  # 5 cm past the near edge, on the table
    short = state.goal + left * 0.35  # 5 cm before it
    assert torch.allclose(heights(beside[:, None])[:, 0], state.height)
    assert (heights(short[:, None])[:, 0] == 0).all() and (heights(state.goal[:, None])[:, 0] == 0).all()
    line = torch.linspace(0, 1, 50)[None, :, None] * state.goal[:, None]  # the start (origin) to the goal
    assert (heights(line) == 0).all(), "the straight way to the goal never crosses the table"
    env.command_manager.reset(_all(env))
    goal = env.command_manager.term("goal")
    assert torch.allclose(goal.goal_w, state.goal)
    e = wheelie_table.edge_heading_error
    yaw = state.edge_yaw
    assert torch.allclose(e(yaw + math.pi, yaw), torch.zeros(n), atol=1e-5), "either way along the edge"
    assert torch.allclose(e(yaw + math.pi - 0.1, yaw), torch.full((n,), -0.1), atol=1e-5)
    assert torch.allclose(e(yaw + 0.3, yaw, either=False), torch.full((n,), 0.3), atol=1e-5)
    assert torch.allclose(e(yaw + math.pi - 0.1, yaw, either=False).abs(), torch.full((n,), math.pi - 0.1), atol=1e-5)


def test_aligned_reach_definition():
    from umv_lab.eval.wheelie import aligned_in_wheelie

    ok = dict(distance=torch.tensor([0.25]), heading_error=torch.tensor([0.15]), in_wheelie=torch.tensor([True]))
    alive = torch.tensor([True])
    assert aligned_in_wheelie(**ok, alive=alive).all()
    for why, change in {
        "too far": {"distance": torch.tensor([0.35])},
        "heading off": {"heading_error": torch.tensor([-0.25])},
        "on both wheels": {"in_wheelie": torch.tensor([False])},
    }.items():
        assert not aligned_in_wheelie(**{**ok, **change}, alive=alive).any(), why
    assert not aligned_in_wheelie(**ok, alive=torch.tensor([False])).any(), "terminated"


def test_eval_autonomous_runs_an_untrained_policy(autonomous, tmp_path):
    from umv_lab.eval.report import report
    from umv_lab.eval.wheelie import evaluate_autonomous

    _, env, actor = autonomous
    result = evaluate_autonomous(env, actor, seconds=2.0)
    report(result, "untrained:autonomous_wheelie", "wheelie", str(tmp_path))
    s = json.loads((tmp_path / "wheelie.json").read_text())
    assert s["episodes"] == 8 and 0.0 <= s["success"] <= 1.0
    assert sum(s["failures"].values()) + round(s["success"] * 8) == 8
    assert 0.0 <= s["one_wheel_fraction"] <= 1.0 and s["mean_closest_distance_m"] > 0.0


def test_eval_suite_wheelie_runs_an_untrained_steerable_policy(tmp_path):
    from umv_lab.eval.cli import run_eval

    args = ["checkpoint=untrained:steerable_wheelie", "suite=wheelie", f"env.num_envs={CELLS}", "seconds=2.5"]
    assert run_eval([*args, f"out={tmp_path}"]) == 0
    s = json.loads((tmp_path / "wheelie.json").read_text())
    assert s["episodes"] == CELLS and len(s["lin_vel_error"]) == 5 and len(s["yaw_rate_error"][0]) == 5
    for key in ("one_wheel_fraction", "front_touchdown_rate", "fall_rate", "stayed_in_wheelie_rate"):
        assert 0.0 <= s[key] <= 1.0, key
    assert s["stayed_in_wheelie_rate"] <= 1.0 - max(s["front_touchdown_rate"], s["fall_rate"]) + 1e-6
    assert s["mean_lin_vel_error"] > 0.0
    with pytest.raises(ConfigError, match="wheelie tasks"):
        run_eval(["checkpoint=untrained:drive", "suite=wheelie"])


def test_jump_yoll_is_the_jump_with_q_y_and_its_ablation_runs(tmp_path):
    from umv_lab.config.loader import compose_task
    from umv_lab.eval.cli import run_eval

    jump, yoll = compose_task("jump"), compose_task("jump_yoll")
    assert yoll["sim"]["robot_version"] == "yoll" and yoll["curriculum"] == jump["curriculum"]
    assert yoll["env"]["actions"]["joints"]["params"]["joints"][-1] == "q_y"
    for group in ("actor", "critic"):
        terms = yoll["env"]["observations"][group]["terms"]
        assert list(terms)[: len(jump["env"]["observations"][group]["terms"])] == list(
            jump["env"]["observations"][group]["terms"]
        ), "the jump's terms first, in its order"
        assert {"yoll_pos", "yoll_vel"} <= set(terms)
    assert yoll["env"]["rewards"]["goal_distance"] == jump["env"]["rewards"]["goal_distance"]
    args = ["checkpoint=untrained:jump_yoll", "suite=ablation", "repeats=1", "heights=0,0.4", "variants=JumpUp"]
    assert run_eval([*args, "seconds=2", f"out={tmp_path}"]) == 0
    result = json.loads((tmp_path / "ablation.json").read_text())
    assert [h for h, _ in result["JumpUp"]] == [0.0, 0.4]


def test_probe_head_swing_lifts_the_front_wheel_and_q_y_rolls_the_bike():
    from umv_lab.capability import wheelie as probe

    rig = probe.WheelieRig(len(probe.LIFT_SPEEDS) * len(probe.MANEUVERS))
    rows = {(r["speed"], r["maneuver"]): r for r in probe.lift(rig)}
    for v in probe.LIFT_SPEEDS:
        swing = rows[(v, "neck 2.0 + head back -3.0")]
        assert swing["peak_pitch_deg"] > 20.0 and swing["rear_wheel_only_s"] > 0.3 and not swing["body_or_head_hit"]
        assert rows[(v, "wheel +4 m/s")]["front_up_at_s"] < 0, "a mild speed-up does not lift the front wheel"
    pitch0 = math.radians(probe.statics(rig)[0]["pitch_deg"])
    assert 0.5 < pitch0 < 0.7, "the crouched balance point"
    steps = probe.yoll_step(rig, pitch0)
    rolls = [abs(s["roll_deg"]) for s in steps]
    assert rolls == sorted(rolls) and rolls[0] > 0.2, "a bigger q_y step rolls the bike more"
