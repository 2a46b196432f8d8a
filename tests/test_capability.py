"""What the robot model can do: whole-body statics, the batched search, and jumps on the simulator (CPU)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch

from umv_lab.capability.cem import cross_entropy_search
from umv_lab.errors import ConfigError
from umv_lab.robot import params
from umv_lab.robot.params import UMV


def test_cross_entropy_search_finds_each_designs_optimum():
    targets = torch.tensor([[0.5, -0.3, 0.1], [-0.7, 0.2, 0.9]])

    def evaluate(p: torch.Tensor) -> torch.Tensor:  # one quadratic bowl per design
        return -((p.view(2, -1, 3) - targets.unsqueeze(1)) ** 2).sum(-1).reshape(-1)

    result = cross_entropy_search(evaluate, designs=2, dim=3, population=64, iterations=30, elites=8, seed=1)
    assert result.best_params == pytest.approx(targets, abs=0.05)
    assert (result.history[1:] >= result.history[:-1] - 1e-7).all(), "the kept best never gets worse"


def test_whole_body_statics_match_the_parameters(sim3):
    """The simulator's CoM and crouched inertia are the parameter file's (the USD round trip loses nothing)."""
    from umv_lab.capability.statics import _robot_top

    sim3.reset_all_to_default()
    wb, r = sim3.whole_body, sim3.robot
    com = wb.com(r.body_q)[0].numpy() - np.array([0.0, 0.0, UMV.spawn_height - UMV.wheel_radius])
    assert com == pytest.approx(UMV.com, abs=2e-3)
    links = UMV.links_for("locked")
    expected = sum(
        link.inertia
        + link.mass
        * (
            float((link.com - UMV.com) @ (link.com - UMV.com)) * np.eye(3)
            - np.outer(link.com - UMV.com, link.com - UMV.com)
        )
        for link in links
    )
    assert wb.inertia(r.body_q)[0].numpy() == pytest.approx(expected, abs=2e-3)
    assert _robot_top(sim3) == pytest.approx(UMV.head_top, abs=1e-3)
    assert float(wb.mass[0].sum()) == pytest.approx(23.5, abs=1e-3)


@pytest.fixture(scope="module")
def rig():
    from umv_lab.capability.jumps import JumpRig

    return JumpRig(2, "cpu", log=False)


def _full_push() -> torch.Tensor:
    """Push at once to past the upper stop for 0.5 s with the head level, then fold (profile units)."""
    from umv_lab.capability.jumps import PHASES

    chosen = {"start": -1.0, "speed": -1.0, "push_neck": 1.0, "push_seconds": 1.0, "tuck_neck": -1.0}
    return torch.tensor([chosen.get(name, 0.0) for name, _, _ in PHASES]).expand(2, -1).contiguous()


def test_a_full_push_leaves_the_ground_and_the_weak_fins_cannot(rig):
    """The model jumps (well over 20 cm of clearance, within the battery's power); with the fin motors at
    gear 1 (the design study's alpha = 1) the same push does not lift the robot (<= 5 cm)."""
    from umv_lab.capability.jumps import STANDING, summary

    sim = rig.sim
    everyone = torch.ones(2, dtype=torch.bool)
    sim.randomizer.set_gear_ratios(everyone, sim.actuator.gear_nominal.repeat(2, 1))
    profile = _full_push()
    strong = summary(rig.rollout(profile, STANDING), STANDING)
    assert strong["clearance_max"] > 0.2 and strong["com_apex"] > 1.2
    assert strong["liftoff_vz"] > 2.0
    assert 1.0 < strong["peak_electrical_kw"] <= UMV.battery.max_power / 1e3 + 1e-3
    assert strong["min_bus_voltage"] < UMV.battery.open_circuit_voltage - 5.0, "the push sags the bus"
    gear = sim.actuator.gear_nominal.repeat(2, 1)
    gear[:, sim.actuator.group_names.index("A0+A1")] = 1.0
    sim.randomizer.set_gear_ratios(everyone, gear)
    weak = summary(rig.rollout(profile, STANDING), STANDING)
    sim.randomizer.set_gear_ratios(everyone, sim.actuator.gear_nominal.repeat(2, 1))
    assert weak["clearance_max"] < 0.05 and weak["com_apex"] < 0.75


def test_robot_command_rejects_bad_input(capsys):
    from umv_lab.cli.main import main

    assert main(["robot", "chek"]) == 2
    assert "did you mean 'check'" in capsys.readouterr().err
    assert main(["robot", "check", "popluation=8"]) == 2
    err = capsys.readouterr().err
    assert "unknown option 'popluation'" in err and "population" in err
    assert main(["robot", "check", "scenarios=flip"]) == 2
    assert "valid: standing, table, clearance" in capsys.readouterr().err
    assert main(["robot", "bandwidth", "gains=140"]) == 2
    assert "kp:kd pairs" in capsys.readouterr().err


def test_published_design_study_data_loads():
    from umv_lab.capability.design_study import designs, published

    pub = published()
    assert len(pub["gear"]) == 100 and {r["gr_alpha"] for r in pub["gear"] if r["h_com_star"] < 0.43} == {1.0}
    assert {r["varied"] for r in pub["mass"]} == {"m_0", "m_1", "m_2", "default"}
    plan = designs()
    assert {d.varied for d in plan} == {"gear", "m_0", "m_1", "m_2"}
    assert any(d.alpha == 1.0 for d in plan) and any(d.alpha == params.FIN_GEAR for d in plan)


def test_in_flight_the_angular_momentum_is_kept_and_the_rear_wheel_pitches_the_bike(rig):
    """Swinging the neck in the air turns the bike but keeps the bodies' angular momentum (the check's
    lift-off figure is the flight's); spinning the rear wheel up forward turns the bike nose-up.

    While a joint moves, the motors' reflected rotor inertia (joint armature, which belongs to no body)
    holds a little momentum, ~0.02 N m s per rad/s of neck speed: the bodies' sum returns to its start
    once the neck is at rest again."""
    from umv_lab.capability.jumps import STANDING, bike_pitch

    sim, r, act = rig.sim, rig.sim.robot, rig.sim.actuator
    rig.place(STANDING)
    everyone = torch.ones(2, dtype=torch.bool)
    pos = torch.zeros(2, 3)
    pos[:, 2] = 3.0
    sim.reset_envs(everyone, pos, torch.tensor([0.0, 0.0, 0.0, 1.0]).expand(2, 4))
    targets, vel = torch.zeros(2, len(act.joint_names)), torch.zeros(2, len(act.joint_names))
    targets[:, act.joint_names.index("q_n")] = 1.8  # both worlds raise the neck
    vel[1, act.joint_names.index("q_w")] = 70.0  # world 1 also spins the rear wheel up
    start = sim.whole_body.angular_momentum(r.body_q, r.body_qd)[:, 1].clone()
    during = torch.zeros(2)
    for _ in range(13):  # 0.26 s of free fall, far above the ground: the neck swings up to its stop
        sim.set_joint_targets(targets, vel)
        sim.step()
        now = sim.whole_body.angular_momentum(r.body_q, r.body_qd)[:, 1]
        during = torch.maximum(during, (now - start).abs())
    pitch, neck_speed = bike_pitch(r), r.joint_vel[:, r.joint_index("q_n")]
    assert float(r.joint_pos[0, r.joint_index("q_n")]) > 1.8 and float(neck_speed.abs().max()) < 1.0, "swung, at rest"
    assert float(pitch[0].abs()) > 0.3, "the swing turned the bike"
    assert float((now - start).abs().max()) < 0.02, f"angular momentum {now.tolist()} after, {start.tolist()} before"
    assert float(during.max()) < 0.4, "the armature's share while the neck moves at ~13 rad/s"
    assert float(pitch[1]) < float(pitch[0]) - 0.02, "the wheel's spin-up turned the bike nose-up"


def test_a_somersault_onto_the_table_is_not_a_jump_onto_it():
    """Landing on the top counts as the table jump only if the bike never turned past 60 deg on the way."""
    from umv_lab.capability.jumps import TABLE_1M, Rollout, landed_on_top, table_scores, table_success

    steps, face = 5, 1.75
    bottom = torch.tensor([0.0, 0.5, 1.3, 1.1, 1.0]).view(steps, 1, 1).expand(steps, 2, 2).clone()
    wheel_x = torch.tensor([0.6, 1.2, 1.8, 2.2, 2.5]).view(steps, 1, 1).expand(steps, 2, 2).clone()
    wheel_x[..., 1] -= 0.6  # the rear axle a wheelbase behind
    upright = torch.ones(steps, 2)
    upright[2, 1] = -0.9  # world 1 is upside down over the face
    zeros = torch.zeros(steps, 2)
    ro = Rollout(
        time=torch.arange(steps) * 0.1,
        com_z=zeros,
        com_vz=zeros,
        com_vx=zeros,
        clearance=bottom.min(-1).values,
        upright=upright,
        pitch=zeros,
        pitch_momentum=zeros,
        electrical_power=zeros,
        mechanical_power=zeros,
        bus_voltage=zeros,
        neck=zeros,
        head=zeros,
        wheel_bottom=bottom,
        wheel_x=wheel_x,
        table_face=face,
    )
    assert landed_on_top(ro, 1.0).tolist() == [True, True]
    assert table_success(ro, 1.0).tolist() == [True, False]
    score = table_scores(ro, TABLE_1M.table_height)
    assert float(score[1]) < 0.5 * float(score[0])


def test_an_earlier_profile_widens_to_the_rolling_scenario_unchanged():
    """A profile without wheel phases or pitch gains (an earlier check's) keeps its approach speed in
    every phase and no feedback when searched on in the table scenario."""
    from umv_lab.capability.jumps import PROFILE_DIM, TABLE_1M, decode, widen

    old = torch.rand(3, PROFILE_DIM) * 2.0 - 1.0
    values = decode(widen(old, TABLE_1M), TABLE_1M)
    for phase in ("push", "tuck", "land"):
        assert values[f"{phase}_wheel"] == pytest.approx(values["speed"], abs=1e-5)
    for gain in ("neck_pitch_gain", "neck_rate_gain", "head_pitch_gain", "head_rate_gain"):
        assert values[gain] == pytest.approx(torch.zeros(3), abs=1e-6)
    with pytest.raises(ValueError, match="entries"):
        decode(old, TABLE_1M)


def test_a_wheel_pop_pitches_the_bike_up_starts_the_push_and_leaves_less_pitch_momentum(rig):
    """Spinning the rear wheel up before the push wheelies the bike; the push starts once it is pitched
    up by ``pop_pitch`` and, the CoM now over the rear tyre, leaves far less nose-down momentum at
    lift-off than the same push from level (the hardware pitches up just before take-off)."""
    from dataclasses import replace

    from umv_lab.capability.jumps import AIRBORNE, TABLE_1M

    flat = replace(TABLE_1M, table_height=0.0, seconds=1.4)
    held = {"start": 1.0, "speed": 1.3, "push_neck": 3.5, "push_seconds": 0.5, "tuck_neck": 1.5, "land_neck": 1.5}
    held.update({f"{p}_wheel": 1.3 for p in ("push", "tuck", "land", "pop")})
    pops = ({"pop_seconds": 0.0}, {"pop_seconds": 0.8, "pop_wheel": 9.0, "pop_pitch": 0.35})
    profiles = torch.stack([replace(flat, seed=tuple({**held, **pop}.items())).seed_profile() for pop in pops])
    ro = rig.rollout(profiles, flat)
    pushed = ro.extra["pushed_at"]
    assert float(pushed[0]) == pytest.approx(1.0, abs=0.03), "no pop: the push starts on time"
    assert float(pushed[1]) < 0.9, "the wheelie reached the trigger pitch before the start"
    at = int(torch.searchsorted(ro.time, pushed[1]))
    assert float(ro.pitch[at, 1]) < -0.3, "nose-up when the push began"
    air = (ro.clearance > AIRBORNE) & (ro.time.view(-1, 1) > pushed.view(1, -1))
    assert bool(air.any(0).all()), "both pushes leave the ground"
    lift = air.float().argmax(0)
    momentum = ro.pitch_momentum[lift, torch.arange(2)]
    assert float(momentum[0]) > 10.0, f"a push from level turns the robot nose-down ({momentum.tolist()})"
    assert float(momentum[1]) < 0.6 * float(momentum[0]), f"the pop leaves less ({momentum.tolist()})"


def test_flip_pitch_rotation_unwraps_across_pi_nose_down_positive():
    """A base turned nose-down in 0.3 rad steps past a full turn counts 2 pi + 0.3 (the +-pi wrap of the pitch
    does not reset it), whatever the heading; the same turn backwards counts minus that."""
    from umv_lab.capability.flip import pitch_of, total_rotation
    from umv_lab.utils.math import quat_from_euler_xyz, quat_rotate

    angles = torch.arange(0, 22) * 0.3  # 0 .. 6.3 rad
    for yaw in (0.0, 1.2):
        quats = quat_from_euler_xyz(torch.zeros(22), angles, torch.full((22,), yaw)).unsqueeze(1)  # (T, 1, 4)
        assert float(total_rotation(quats)[0]) == pytest.approx(float(angles[-1]), abs=1e-4)
        assert float(total_rotation(quats.flip(0))[0]) == pytest.approx(-float(angles[-1]), abs=1e-4)
        wrapped = pitch_of(quats[:, 0])
        assert float(wrapped.abs().max()) <= math.pi + 1e-6 and float(wrapped.min()) < -2.5, "pitch itself wraps"
    nose = quat_rotate(quat_from_euler_xyz(*torch.tensor([[0.0], [0.3], [0.0]])), torch.tensor([[1.0, 0.0, 0.0]]))
    assert float(nose[0, 2]) < 0.0, "positive pitch points the nose down (motion/flip.py's sign)"


@pytest.fixture(scope="module")
def flip_rig():
    from umv_lab.capability.flip import FlipRig

    return FlipRig(4, limits="flip")  # the flip task's state terminations as search limits


def test_flip_starts_take_the_tasks_rsi_start_joints_the_same_for_every_profile():
    from umv_lab.capability.flip import start_joints

    names = ("q_h", "q_n", "q_s", "q_w", "q_f")
    q = start_joints("flip", names, num_envs=12, repeats=3)  # flip.yaml: q_n [0.05, 0.2], q_h [-0.2, -0.05]
    torch.testing.assert_close(q[0, :2], torch.tensor([-0.125, 0.125]))  # start 0: the middle of the ranges
    assert (q[:, 1] >= 0.05).all() and (q[:, 1] <= 0.2).all() and (q[:, 0] <= -0.05).all() and (q[:, 0] >= -0.2).all()
    torch.testing.assert_close(q[3:6], q[0:3])  # world w takes start w % repeats
    assert q[1, 1] != q[2, 1] and (q[:, 3:] == 0.0).all()
    assert not start_joints("", names, 4).any()
    with pytest.raises(ConfigError, match="no RSI start joints"):
        start_joints("drive", names, 4)


def test_a_flip_profile_that_overdrives_the_head_sets_off_the_tasks_effort_limit_and_loses_its_cost(flip_rig):
    from umv_lab.capability.flip import JOINTS, KNOTS, LIMIT_COST, PAST_STOP, encode

    idle = {f"{joint}{k}": 0.0 for joint in ("neck", "head") for k in range(KNOTS)} | {"start": 0.2}
    idle |= {f"wheel{k}": 2.0 / UMV.wheel_radius for k in range(KNOTS)}
    # the head commanded 2.5 rad past its lower stop from 0: a PD command of 200 * 5.3 Nm, over 2x its 311 Nm stall
    slam = idle | {f"head{k}": JOINTS["q_h"].lower - PAST_STOP for k in range(KNOTS)}
    profiles = torch.stack([encode(idle, 2.0), encode(slam, 2.0), encode(idle, 2.0), encode(slam, 2.0)])
    score, f = flip_rig.rollout(profiles, 2.0)
    hit = dict(zip(flip_rig.limits.names, f["violated"].T))
    assert "ref_position" not in hit, "terms that read the reference are no state limits"
    assert not f["violated"][0::2].any(), "rolling crouched passes no limit"
    assert hit["motor_effort"][1::2].all() and not hit["neck_pos_limit"].any(), f["violated"]
    limits, flip_rig.limits = flip_rig.limits, None
    try:
        unlimited, _ = flip_rig.rollout(profiles, 2.0)
    finally:
        flip_rig.limits = limits
    torch.testing.assert_close(score, unlimited - LIMIT_COST * f["violated"].any(1).float())


def test_flip_probe_runs_and_rolling_crouched_is_no_flip(flip_rig, monkeypatch):
    """A tiny search (two profiles, each from two starts) gives finite figures; a profile that only keeps rolling
    crouched never flies, turns or lands."""
    from umv_lab.capability.flip import KNOTS, encode, probe

    monkeypatch.setattr(flip_rig, "repeats", 2)
    result = probe(population=4, iterations=1, speed=2.0, rig=flip_rig)
    monkeypatch.undo()
    figures = (result.score, result.rotation_at_landing, result.peak_pitch_rate, result.apex_com_rise)
    assert all(math.isfinite(v) for v in (*figures, result.flight_time, result.peak_electrical_kw))
    assert result.evaluations == 2 and result.flight_time >= 0.0 and result.starts_landed in (0.0, 0.5, 1.0)
    assert not result.landed_upright or abs(result.rotation_at_check - 2.0 * math.pi) < 0.5
    idle = {f"wheel{k}": 2.0 / UMV.wheel_radius for k in range(KNOTS)} | {f"neck{k}": 0.0 for k in range(KNOTS)}
    idle |= {f"head{k}": 0.0 for k in range(KNOTS)}
    score, f = flip_rig.rollout(encode(idle, 2.0).expand(4, -1).contiguous(), 2.0)
    assert f["flight"].abs().max() < 1e-6 and f["rotation"].abs().max() < 0.1
    assert not f["flip_landed"].any() and not f["broken"].any()
    assert score.max() < 0.1


def test_steering_into_the_fall_holds_the_slow_robot_up_and_steering_away_drops_it():
    from umv_lab.capability.slow_balance import hold_times

    # +0.6 m/s, neck raised: into the fall (negative gains forwards), none, away from the fall
    run = hold_times([(0.6, -16.0, -1.0), (0.6, 0.0, 0.0), (0.6, 16.0, 1.0)], neck=2.0, seconds=5.0)
    into, none, away = run.held_s.tolist()
    assert into >= 4.95 and none < 2.0 and away < none, run.held_s


def test_an_open_loop_flip_rollout_becomes_a_reference_whose_origin_velocity_matches_its_path(tmp_path):
    from umv_lab.capability.flip import FlipRig, _ranges
    from umv_lab.capability.flip_reference import record_flip
    from umv_lab.motion.from_episode import root_com_offset
    from umv_lab.motion.keyframes import rotation_matrices
    from umv_lab.motion.reference import ReferenceMotion

    rig = FlipRig(2)
    motion = ReferenceMotion.load(record_flip(rig, torch.zeros(len(_ranges(2.0))), speed=2.0).save(tmp_path / "f.npz"))
    assert motion.num_frames >= 100 and motion.dt == pytest.approx(rig.sim.step_dt)
    np.testing.assert_allclose(motion.base_lin_vel[0], [2.0, 0.0, 0.0], atol=1e-3)
    # the file holds the root origin's velocity: the path's central differences, not the simulator's COM velocity
    path = (motion.base_pos[2:] - motion.base_pos[:-2]) / (2.0 * motion.dt)
    lever = np.einsum("tij,j->ti", rotation_matrices(motion.base_quat.astype(float)), root_com_offset("locked"))
    com = motion.base_lin_vel + np.cross(motion.base_ang_vel, lever)
    origin_error = np.linalg.norm(path - motion.base_lin_vel[1:-1], axis=1).mean()
    com_error = np.linalg.norm(path - com[1:-1], axis=1).mean()
    assert origin_error < 0.05 and origin_error < com_error / 4.0, (origin_error, com_error)


def test_the_shipped_flip_reference_is_its_profile_replayed_inside_the_flip_tasks_limits(flip_rig, tmp_path):
    """``assets/references/flip_open_loop.{json,npz}``: the probe's profile still lands a flip upright with none of the
    flip task's state terminations set off, and recording it again gives the shipped reference."""
    from umv_lab.capability.flip_reference import record_flip
    from umv_lab.config.paths import REPO_ROOT
    from umv_lab.motion.reference import ReferenceMotion

    folder = REPO_ROOT / "assets" / "references"
    figures = json.loads((folder / "flip_open_loop.json").read_text())
    params = torch.tensor(figures["params"])
    score, f = flip_rig.rollout(params.expand(4, -1).contiguous(), 2.0, max_flight=0.6)
    assert f["flip_landed"].all() and not f["violated"].any(), f["violated"]
    assert float(score[0]) == pytest.approx(figures["score"], abs=1e-3)
    shipped = ReferenceMotion.load(folder / "flip_open_loop.npz")
    again = ReferenceMotion.load(record_flip(flip_rig, params, 2.0, 0.6).save(tmp_path / "again.npz"))
    assert again.num_frames == shipped.num_frames
    np.testing.assert_allclose(again.base_pos, shipped.base_pos, atol=1e-3)
    np.testing.assert_allclose(again.joint_pos, shipped.joint_pos, atol=1e-3)


def test_the_flip_task_replays_the_probes_flip_from_the_references_own_start():
    """``flip_replay``: the shipped profile's setpoints, as the flip task's actions from the reference's own start
    (no randomisation, every termination on), pass the flip evaluation: the task's env and action scales are the
    probe's (a one-step shift of the setpoints' timing still passes; the start joints of Table S8(C) do not)."""
    from umv_lab.capability.flip_replay import OWN_START, replay
    from umv_lab.config.paths import REPO_ROOT

    folder = REPO_ROOT / "assets" / "references"
    opts = {
        "profile": str(folder / "flip_open_loop.json"),
        "reference": str(folder / "flip_open_loop.npz"),
        "num_envs": 2,
        "randomize": False,
        "sim.device": "cpu",
    }
    figures = replay(opts, list(OWN_START))
    assert figures["success"] == 1.0 and not figures["terminations"], figures
    neck_setpoint = figures["peak_action"]["q_n"] * figures["action_scales"]["q_n"]
    assert figures["peak_pitch_rate"] > 15.0 and neck_setpoint > 2.0, figures


def test_the_flip_tasks_return_grows_from_no_push_to_the_probes_push():
    """``flip_landscape``: from the reference's own start, the probe's full push completes the reference and earns
    far more than holding the joints folded, which the task ends by the position deviation at the take-off."""
    from umv_lab.capability.flip_landscape import OPTIONS, landscape

    opts, overrides = OPTIONS.parse(["gains=0,1", "repeats=1"])
    held, pushed = landscape(opts, overrides)
    assert pushed["phase"] == 1.0 and pushed["return"] > 1.5 * held["return"], (held, pushed)
    assert held["phase"] < 0.5 and "ref_position" in held["ended_by"], held
    with pytest.raises(ConfigError):
        landscape({**opts, "gains": "0,x"}, overrides)
