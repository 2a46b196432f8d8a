"""Motion imitation in the simulator: RSI, the phase clock, the Table S7 rewards and S9 deviation terminations on
constructed states, the reference table, the evaluations on an untrained policy, ``umv motion record`` and a
two-round ``umv imi`` on the CPU."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import pytest
import torch

from umv_lab.mdp import imitation_observations as observations
from umv_lab.mdp import imitation_rewards as rewards
from umv_lab.mdp import imitation_terminations as terminations
from umv_lab.mdp.imitation import imitation_state
from umv_lab.mdp.imitation_events import root_com
from umv_lab.utils.math import quat_angle_between, quat_from_euler_xyz, quat_mul, quat_rotate

N = 8


@pytest.fixture(scope="module")
def flip_env():
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import build_env

    # the keyframe flip, whose pose at each phase the placements below were chosen for (the task's own reference is
    # the open-loop probe's flip)
    keyframes = ["env.commands.phase.params.reference=null", f"env.commands.phase.params.generator={KEYFRAME_FLIP}"]
    return build_env(compose_task("flip"), [f"env.num_envs={N}", "sim.device=cpu", *keyframes])


KEYFRAME_FLIP = "{name: flip, speed: 2.0, flight_s: 0.6, table_height: 0.0}"


def _all(n: int = N) -> torch.Tensor:
    return torch.ones(n, dtype=torch.bool)


def test_rsi_starts_along_the_reference_with_its_velocities(flip_env):
    env, state = flip_env, imitation_state(flip_env)
    state.absolute_ratio = 0.0  # every episode at a random phase: mid-flight starts, 19 rad/s
    env.reset()
    phase = state.start_phase
    assert bool((phase >= 0).all() & (phase <= 0.9).all()) and not bool(state.absolute.any())
    ref = state.track.sample(phase)
    robot = env.robot
    d = robot.root_pos - ref.pos
    assert (
        float(d[:, :2].abs().max()) <= 0.02 + 1e-5
        and float(d[:, 2].min()) >= -1e-5
        and float(d[:, 2].max()) <= 0.02 + 1e-5
    )
    assert float(quat_angle_between(robot.root_quat, ref.quat).max()) < 0.16
    # the simulator holds the COM velocity: back at the frame origin it is the reference's (+ the 0.1 m/s noise)
    omega = robot.root_ang_vel_w
    v_origin = robot.root_lin_vel_w - torch.linalg.cross(omega, quat_rotate(robot.root_quat, root_com(env)), dim=1)
    assert float(torch.linalg.vector_norm(v_origin - ref.lin_vel, dim=1).max()) < 0.3
    assert float(torch.linalg.vector_norm(omega - ref.ang_vel, dim=1).max()) < 0.2
    assert float(ref.ang_vel[:, 1].abs().max()) > 2.0  # some env does start in the turn
    q_h = robot.joint_index("q_h")
    assert float((robot.joint_pos[:, q_h] - ref.joint_pos[:, q_h]).abs().max()) <= 0.1 + 1e-5
    state.absolute_ratio = 1.0  # every episode at the start: joints "from scratch", the wheels rolling
    env.reset()
    q_n = robot.joint_pos[:, robot.joint_index("q_n")]
    assert torch.equal(state.start_phase, torch.zeros(N)) and bool(((q_n >= 0.05) & (q_n <= 0.2)).all())
    wheel = robot.joint_vel[:, robot.joint_index("q_w")]
    torch.testing.assert_close(wheel, torch.full((N,), 2.0 / 0.15), atol=1e-3, rtol=0)
    state.absolute_ratio = None


def test_phase_clock_rises_to_one_and_counts_completed_references(flip_env):
    env, state = flip_env, imitation_state(flip_env)
    cmd = env.command_manager.term("phase")
    state.absolute_ratio = 1.0
    env.reset()
    for k in range(1, 4):
        env.step(torch.zeros(N, 4))
        torch.testing.assert_close(cmd.command[:, 0], torch.full((N,), k * env.step_dt / state.duration))
    # the clock alone (no physics): half the envs run past the end of the reference, then all reset
    state.elapsed.copy_(torch.where(torch.arange(N) < N // 2, state.duration - 0.5 * env.step_dt, 0.0))
    cmd.update(env.step_dt)
    assert cmd.command[: N // 2, 0].eq(1.0).all() and cmd.command[N // 2 :, 0].lt(1.0).all()
    cmd.reset(_all())
    assert cmd.metric("success").tolist() == [1.0] * (N // 2) + [0.0] * (N // 2)
    saved = state.state_dict()
    assert saved["reference"] == state.digest and saved["start_phase"].shape == (N,)
    state.absolute_ratio = None


def test_success_counts_the_finished_episodes_start_not_the_next_draw(flip_env):
    env, state = flip_env, imitation_state(flip_env)
    cmd = env.command_manager.term("phase")
    state.absolute_ratio = 0.0  # episodes along the reference: completing them is no success
    env.reset()
    state.elapsed.fill_(state.duration)
    cmd.update(env.step_dt)
    state.absolute_ratio = 1.0  # RSI draws the next episodes at the start before the command counts the last ones
    env.reset()
    assert cmd.metric("success").eq(0.0).all() and cmd.metric("absolute").eq(0.0).all()
    state.elapsed.fill_(state.duration)
    cmd.update(env.step_dt)
    state.absolute_ratio = 0.0
    env.reset()
    assert cmd.metric("success").eq(1.0).all()
    state.absolute_ratio = None


def _place(
    env, phase: torch.Tensor, shift: torch.Tensor, tilt: torch.Tensor, dq_h: torch.Tensor, heading: float = 0.0
) -> None:
    """Robots exactly on the reference at ``phase`` (its current-phase convention), moved by ``shift`` [m] along
    y, tilted by ``tilt`` [rad] of roll, turned by ``heading`` [rad] about the world's z and with q_h off by
    ``dq_h``."""
    state = imitation_state(env)
    ref = state.track.sample(phase)
    zero = torch.zeros_like(tilt)
    quat = quat_mul(ref.quat, quat_from_euler_xyz(tilt, zero, zero))
    quat = quat_mul(quat_from_euler_xyz(zero, zero, torch.full_like(tilt, heading)), quat)
    q = ref.joint_pos.clone()
    q[:, env.robot.joint_index("q_h")] += dq_h
    pos = ref.pos + torch.stack((zero, shift, zero), 1)
    env.sim.reset_envs(_all(), pos, quat, joint_pos=q)
    state.elapsed.zero_()
    state.start_phase.copy_(phase - env.step_dt / state.duration)


def test_tracking_rewards_peak_on_the_reference_and_deviations_terminate(flip_env):
    env = flip_env
    phase = torch.tensor([0.3, 0.3, 0.3, 0.3, 0.6, 0.6, 1.2, 1.2])
    shift = torch.tensor([0.0, 0.4, 0.6, 0.0, 0.0, 0.0, 0.0, 0.6])
    tilt = torch.tensor([0.0, 0.0, 0.0, 0.8, 1.1, 0.0, 0.0, 0.0])
    dq = torch.tensor([0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0])
    _place(env, phase, shift, tilt, dq)
    on, after = slice(0, 1), slice(6, 8)
    pos = rewards.reference_position_exp(env)
    torch.testing.assert_close(pos[on], torch.ones(1), atol=1e-5, rtol=0)
    torch.testing.assert_close(pos[1:3], torch.exp(-(shift[1:3] ** 2)), atol=1e-4, rtol=0)
    ori = rewards.reference_orientation_exp(env)
    torch.testing.assert_close(ori[3:5], torch.exp(-(tilt[3:5] ** 2)), atol=1e-3, rtol=0)
    joints = rewards.reference_joint_pos_exp(env, joints=["q_h", "q_n", "q_s"])
    torch.testing.assert_close(joints[5], torch.exp(torch.tensor(-0.25)), atol=1e-4, rtol=0)
    assert float(joints[on]) == pytest.approx(1.0, abs=1e-5)
    # (A) is off once the reference is done, (B) only then
    assert pos[after].eq(0).all() and ori[after].eq(0).all()
    post = rewards.base_lin_vel_l2(env)
    assert post[:6].eq(0).all()
    deviated = terminations.reference_position_deviation(env, limit=0.5)
    assert deviated.tolist() == [False, False, True, False, False, False, False, False]  # not after phi = 1
    # measured along named axes: the sideways shift counts along y, not along the height
    assert terminations.reference_position_deviation(env, limit=0.5, axes=["y"]).tolist() == deviated.tolist()
    assert not terminations.reference_position_deviation(env, limit=0.25, axes=["z"]).any()
    turned = terminations.reference_orientation_deviation(env, limit=1.0)
    assert turned.tolist() == [False, False, False, False, True, False, False, False]
    # the critic's reference error: the shift along y, the roll about the reference's own (mid-flip) x axis
    error = observations.reference_error(env)
    during = slice(0, 6)
    torch.testing.assert_close(error[during, 1], shift[during], atol=1e-4, rtol=0)
    torch.testing.assert_close(error[during, 3], tilt[during], atol=1e-4, rtol=0)
    assert error[during, [0, 2, 4, 5]].abs().max() < 1e-4


def test_orientation_deviation_by_tilt_ignores_the_heading(flip_env):
    """``measure: tilt`` ends on the base's tilt away from the reference's, not on a turn about the world's z
    (mid-flip too, where the base is pitched far from upright); ``rotation`` ends on both."""
    env = flip_env
    phase = torch.tensor([0.3, 0.3, 0.3, 0.3, 0.6, 0.6, 1.2, 1.2])
    tilt = torch.tensor([0.0, 0.0, 0.0, 0.8, 1.1, 0.0, 0.0, 0.0])
    zero = torch.zeros(8)
    _place(env, phase, zero, tilt, zero, heading=1.2)
    rotation = terminations.reference_orientation_deviation(env, limit=1.0)
    by_tilt = terminations.reference_orientation_deviation(env, limit=1.0, measure="tilt")
    assert rotation.tolist() == [True, True, True, True, True, True, False, False]  # not after phi = 1
    assert by_tilt.tolist() == [False, False, False, False, True, False, False, False]
    with pytest.raises(ValueError, match="valid: rotation, tilt"):
        terminations.reference_orientation_deviation(env, measure="yaw")


def test_com_offset_observation_reads_the_offsets_drawn_for_the_named_links(flip_env):
    """The privileged ``com_offset`` critic term: the offsets ``set_com_offset`` gave the masked worlds, in the order
    of the named links; the other worlds keep theirs."""
    from umv_lab.mdp.observations import com_offset

    env = flip_env
    saved = env.randomizer.com_offset.clone()
    n_b = env.sim.layout.bodies_per_world
    before = com_offset(env, bodies=["head", "bike"]).clone()
    offset = torch.linspace(-0.02, 0.02, N * n_b * 3).view(N, n_b, 3)
    mask = torch.arange(N) % 2 == 0
    env.randomizer.set_com_offset(mask, offset)
    got = com_offset(env, bodies=["head", "bike"])
    head, bike = env.robot.body_index("head"), env.robot.body_index("bike")
    torch.testing.assert_close(got[mask], torch.cat((offset[:, head], offset[:, bike]), 1)[mask], atol=1e-6, rtol=0)
    torch.testing.assert_close(got[~mask], before[~mask], atol=1e-6, rtol=0)
    env.randomizer.set_com_offset(_all(), saved)


def test_randomize_com_keeps_only_the_named_links_and_axes(flip_env):
    """``randomize_com`` with ``bodies``/``axes``: the head's y offset drawn within the range, every other link and
    axis at its nominal CoM; an unknown link is refused with the valid names."""
    from umv_lab.mdp.events import randomize_com

    env = flip_env
    saved = env.randomizer.com_offset.clone()
    randomize_com(env, _all(), offset=[-0.02, 0.02], bodies=["head"], axes=["y"])
    got = env.randomizer.com_offset
    head = env.robot.body_index("head")
    assert got[:, head, 1].abs().max() <= 0.02 + 1e-6 and got[:, head, 1].abs().min() > 0.0
    others = torch.ones_like(got, dtype=torch.bool)
    others[:, head, 1] = False
    assert got[others].abs().max() < 1e-6
    with pytest.raises(ValueError, match="links are"):
        randomize_com(env, _all(), offset=[-0.02, 0.02], bodies=["helmet"])
    env.randomizer.set_com_offset(_all(), saved)


class _Boxes:
    """The part of ``sim.obstacles`` that ``reference_table`` uses, recording what it was given."""

    count = 1

    def __init__(self, n: int) -> None:
        self.n = n

    def buried(self):
        return torch.full((self.n, 1, 3), -20.0), torch.full((self.n, 1, 3), 0.5)

    def set_boxes(self, mask, center, half):
        self.center, self.half = center, half


def test_effort_profile_finds_setpoints_past_the_effort_limit_and_none_for_held_joints(flip_env):
    """``umv eval suite=effort``: a head setpoint 10 rad past the fold is over the flip task's 2x-stall limit at every
    step once the action delay (Table S8) has passed it to the motors (the measured ratio is the one its termination
    reads); the default setpoints never are."""
    from umv_lab.eval.effort import effort_profile, effort_ratios
    from umv_lab.mdp.terminations import motor_effort_limit

    env = flip_env
    pushed = torch.zeros(N, 4)
    pushed[:, 2] = 10.0  # a_h: q_h's setpoint 10 rad above its stop at the fold
    over = effort_profile(env, lambda obs: pushed, seconds=0.3)
    s = over.summary()
    assert s["limit"] == "2x stall" and s["fraction_of_steps_over"] > 0.9 and s["peak_ratio"]["q_h"] > 2.0, s
    assert float(over.over[1:][over.steps[1:] > 0].min()) == 1.0, over.table()  # every step from 0.1 s on
    assert bool((effort_ratios(env, 2.0, "stall") > 1).any(1).eq(motor_effort_limit(env, 2.0, "stall")).all())
    assert not env.termination_manager.enabled["motor_effort"]  # measured, not ending the episodes
    held = effort_profile(env, lambda obs: torch.zeros(N, 4), seconds=0.3).summary()
    assert held["fraction_of_steps_over"] == 0.0 and held["episodes_over"] == 0, held


def test_reference_table_follows_the_reference_with_height_and_offset_overrides():
    from umv_lab.envs.task_state import TaskState
    from umv_lab.mdp.imitation_scene import reference_table, table_override
    from umv_lab.motion.flip import FlipKeyframes, flip_reference

    n = 3
    motion = flip_reference(FlipKeyframes(table_height=0.4))
    env = SimpleNamespace(num_envs=n, device=torch.device("cpu"), tensor_cache={}, task_state=TaskState())
    env.sim = SimpleNamespace(obstacles=_Boxes(n))
    env.task_state.get_or_create("imitation", lambda: SimpleNamespace(motion=motion))
    over = table_override(env)
    over.height.copy_(torch.tensor([math.nan, 0.7, 0.0]))
    over.offset.copy_(torch.tensor([0.0, 0.15, -0.2]))
    reference_table(env, torch.ones(n, dtype=torch.bool))
    c, h = env.sim.obstacles.center[:, 0], env.sim.obstacles.half[:, 0]
    edge = c[:, 0] - h[:, 0]
    nominal = motion.scene["table"]["center"][0] - motion.scene["table"]["half"][0]
    torch.testing.assert_close(edge[:2], torch.tensor([nominal, nominal - 0.15]))  # +: toward the robot
    torch.testing.assert_close(c[:2, 2] + h[:2, 2], torch.tensor([0.4, 0.7]))
    assert float(c[2, 2]) == -20.0  # a 0 cm table is buried


def test_flip_flip_table_and_lateral_jump_evaluations_run_on_untrained_policies(tmp_path):
    from umv_lab.eval.cli import run_eval

    out = tmp_path / "eval"
    args = ["sim.device=cpu", f"out={out}", "seconds=0.3", "repeats=1"]
    assert run_eval(["checkpoint=untrained:flip", *args[:-1], "repeats=2"]) == 0  # the suite defaults to the task's
    flip = json.loads((out / "flip.json").read_text())
    assert flip["suite"] == "flip" and flip["episodes"] == 2 and flip["hardware_pitch_rate"] == 19.0
    assert sum(flip["failures"].values()) == 2 - round(2 * flip["success"])
    assert run_eval(["checkpoint=untrained:flip_table", "suite=flip_table", "heights=0,0.7", *args]) == 0
    result = json.loads((out / "flip_table.json").read_text())
    assert [v for v, _ in result["height"]] == [0.0, 0.7] and len(result["offset"]) == 9
    assert all(0.0 <= s <= 1.0 for _, s in result["height"] + result["offset"])
    assert result["trained_height"] == 0.4 and (out / "flip_table.png").stat().st_size > 10_000
    assert run_eval(["checkpoint=untrained:lateral_jump0", "suite=lateral_jump", *args[:-1], "repeats=2"]) == 0
    lateral = json.loads((out / "lateral_jump.json").read_text())
    assert lateral["episodes"] == 2 and sum(lateral["failures"].values()) == 2 - round(2 * lateral["success"])


def test_a_rollout_of_pi_lj0_becomes_a_reference_with_its_table(tmp_path):
    from umv_lab.motion.cli import run_motion
    from umv_lab.motion.reference import ReferenceMotion

    path = tmp_path / "lj.npz"
    args = ["record", "checkpoint=untrained:lateral_jump0", f"out={path}", "rollouts=2", "keep=best", "seconds=0.4"]
    assert run_motion([*args, "sim.device=cpu"]) == 0
    m = ReferenceMotion.load(path)
    table = m.scene["table"]
    assert m.num_frames >= 3 and "q_y" in m.joint_names and m.meta["filled"] == ["q_f from q_w"]
    assert table["center"][1] - table["half"][1] >= 0.3 - 1e-5 and 0.0 <= table["height"] <= 0.4  # beside, on the left


def test_imi_runs_two_rounds_the_second_against_the_first_rounds_rollout(tmp_path):
    from umv_lab.motion.cli import run_imi
    from umv_lab.motion.reference import ReferenceMotion

    out = tmp_path / "imi"
    small = ["env.num_envs=4", "agent.num_steps_per_env=8", "sim.device=cpu"]
    args = ["task=flip", "rounds=2", "iterations=1", "rollouts=2", "keep=best", "seconds=0.6", f"out={out}"]
    assert run_imi([*args, *small]) == 0
    state = json.loads((out / "imi.json").read_text())
    rounds = state["rounds"]
    assert [r["status"] for r in rounds] == ["done", "done"]
    refs = [ReferenceMotion.load(out / f"round_{k:02d}" / "reference.npz") for k in range(3)]
    assert refs[0].meta["name"] == "flip_open_loop" and refs[1].meta["source"].startswith("imi round 0")  # the task's
    assert rounds[0]["next_digest"] == refs[1].digest() == rounds[1]["digest"] != rounds[0]["digest"]
    import yaml

    cfg = yaml.safe_load((out / "round_01" / "run" / "config.yaml").read_text())
    assert cfg["env"]["commands"]["phase"]["params"]["reference"] == str((out / "round_01" / "reference.npz").resolve())
    assert cfg["agent"]["max_iterations"] == 2  # warm start: round 1 went on from round 0's checkpoint
    assert [p.name for p in sorted((out / "round_01" / "run").glob("model_*.pt"))] == ["model_0.pt", "model_1.pt"]
    assert run_imi([f"resume={out}"]) == 0  # nothing left to do: the finished rounds are kept
    assert json.loads((out / "imi.json").read_text())["rounds"] == rounds
    # an interruption in round 1's training: its last checkpoint lost, the record still "training"
    (out / "round_01" / "run" / "model_1.pt").unlink()
    state["rounds"][1] = {k: rounds[1][k] for k in ("round", "reference", "digest")} | {"status": "training"}
    (out / "imi.json").write_text(json.dumps(state))
    assert run_imi([f"resume={out}"]) == 0
    again = json.loads((out / "imi.json").read_text())["rounds"]
    assert again[0] == rounds[0] and again[1]["status"] == "done" and again[1]["digest"] == rounds[1]["digest"]
    assert (out / "round_01" / "run" / "model_1.pt").is_file()  # trained on from model_0.pt
    # init=: that training stands for round 0 of a new IMI run, which rolls it out first and trains on from it
    second = tmp_path / "imi_init"
    args = ["rounds=2", "iterations=1", "rollouts=2", "keep=best", "seconds=0.6", f"out={second}"]
    assert run_imi([f"init={out / 'round_01' / 'run'}", *args, *small]) == 0
    rounds = json.loads((second / "imi.json").read_text())["rounds"]
    assert rounds[0]["init"].endswith("model_1.pt") and rounds[0]["digest"] == again[1]["digest"]
    assert [p.name for p in (second / "round_00" / "run").glob("model_*.pt")] == ["model_1.pt"], "not retrained"
    assert rounds[1]["digest"] == rounds[0]["next_digest"] and rounds[1]["status"] == "done"
    assert sorted(p.name for p in (second / "round_01" / "run").glob("model_*.pt")) == ["model_1.pt", "model_2.pt"]
