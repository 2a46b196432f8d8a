"""Reference motions: the file format and its errors, the device interpolator, the keyframe generators and the
conversion of a recorded episode (no simulation here)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from umv_lab.motion.flip import FlipKeyframes, flip_reference
from umv_lab.motion.from_episode import reference_from_episode, root_com_offset
from umv_lab.motion.generators import generate, load_reference
from umv_lab.motion.keyframes import rotation_matrices
from umv_lab.motion.reference import ReferenceFormatError, ReferenceMotion
from umv_lab.motion.rollout import is_flip
from umv_lab.motion.track import ReferenceTrack
from umv_lab.replay.episode import Episode
from umv_lab.robot import params as robot_params

R = robot_params.UMV.wheel_radius


def test_file_round_trips_and_bad_files_say_what_is_wrong(tmp_path):
    m = flip_reference()
    path = m.save(tmp_path / "flip.npz")
    back = ReferenceMotion.load(path)
    assert back.digest() == m.digest() and back.joint_names == m.joint_names and back.meta["name"] == "flip"
    np.testing.assert_array_equal(back.base_quat, m.base_quat)
    with pytest.raises(ReferenceFormatError, match="does not exist"):
        ReferenceMotion.load(tmp_path / "missing.npz")
    np.savez(tmp_path / "partial.npz", time=m.time)
    with pytest.raises(ReferenceFormatError, match="lacks base_pos"):
        ReferenceMotion.load(tmp_path / "partial.npz")
    bad = flip_reference()
    bad.base_pos = bad.base_pos[:, :2]
    with pytest.raises(ReferenceFormatError, match=r"base_pos must be \(111, 3\)"):
        bad.validate()
    bad = flip_reference()
    bad.time = bad.time.copy()
    bad.time[5] += 0.005
    with pytest.raises(ReferenceFormatError, match="uniform in time"):
        bad.validate()
    bad = flip_reference()
    bad.joint_pos[3, 1] = np.nan
    with pytest.raises(ReferenceFormatError, match="joint_pos is not finite at frame 3"):
        bad.validate()


def test_flip_generator_turns_once_ballistically_and_lands_on_its_wheels():
    m = flip_reference(FlipKeyframes(table_height=0.4))
    keys = m.meta["keyframes_s"]
    i_to, i_land = round(keys["take_off"] / m.dt), round(keys["landing"] / m.dt)
    # wheels on the take-off surface before, on the table after (root = rear axle, pitch 0 mod 2 pi)
    assert np.allclose(m.base_pos[: i_to + 1, 2], R) and np.allclose(m.base_pos[i_land:, 2], R + 0.4, atol=1e-6)
    # a full turn nose-first: the world pitch rate integrates to 2 pi, peaks at 1.875 * 2 pi / flight_s
    rate = m.base_ang_vel[:, 1]
    assert float(np.sum(rate) * m.dt) == pytest.approx(2 * math.pi, rel=0.02)
    assert float(rate.max()) == pytest.approx(1.875 * 2 * math.pi / 0.6, rel=0.01) and is_flip(m)
    # the stored base velocity is the derivative of the stored position (the frame origin's)
    np.testing.assert_allclose(np.gradient(m.base_pos, m.dt, axis=0)[1:-1], m.base_lin_vel[1:-1], atol=0.6)
    # the table's near edge lies table_margin behind the landing point; the rotation centre flies a parabola
    table = m.scene["table"]
    assert table["center"][0] - table["half"][0] == pytest.approx(m.base_pos[i_land, 0] - 0.25)
    lateral = generate("lateral_jump", {}, "yoll")
    assert not is_flip(lateral) and "q_y" in lateral.joint_names and lateral.scene["table"]["height"] == 0.3


def test_tasks_name_exactly_one_reference():
    from umv_lab.errors import ConfigError

    with pytest.raises(ConfigError, match="exactly one"):
        load_reference(None, None, "locked", "here")
    with pytest.raises(ConfigError, match="unknown setting 'hight'"):
        load_reference(None, {"name": "flip", "hight": 1.0}, "locked", "here")
    with pytest.raises(ConfigError, match="unknown reference generator 'flop'"):
        load_reference(None, {"name": "flop"}, "locked", "here")


def test_track_interpolates_batched_and_slerps_through_the_flip():
    m = flip_reference()
    names = robot_params.joint_names("locked")
    track = ReferenceTrack(m, names, "cpu")
    frames = torch.tensor([0, 17, 60, m.num_frames - 1])
    on_frames = track.sample(frames.float() * m.dt / m.duration)
    torch.testing.assert_close(on_frames.pos, torch.as_tensor(m.base_pos)[frames], atol=1e-5, rtol=0)
    q_h = names.index("q_h")
    torch.testing.assert_close(
        on_frames.joint_pos[:, q_h], torch.as_tensor(m.joint_pos[:, 0])[frames], atol=1e-5, rtol=0
    )
    # half way between two frames: positions midway, orientation at half the rotation between them
    k = 50
    mid = track.sample(torch.tensor([(k + 0.5) * m.dt / m.duration]))
    torch.testing.assert_close(
        mid.pos[0], torch.as_tensor(0.5 * (m.base_pos[k] + m.base_pos[k + 1])), atol=1e-5, rtol=0
    )
    q0, q1 = (torch.as_tensor(m.base_quat[i]) for i in (k, k + 1))
    half = 2 * torch.acos((q0 * q1).sum().abs().clamp(max=1))
    to0 = 2 * torch.acos((mid.quat[0] * q0).sum().abs().clamp(max=1))
    assert float(half) > 0.3 and float(to0) == pytest.approx(float(half) / 2, rel=1e-3)  # fast rotation there
    # phases are clamped; joints the reference lacks stay zero and are refused by name
    assert torch.equal(track.sample(torch.tensor([1.7])).pos, track.sample(torch.tensor([1.0])).pos)
    with pytest.raises(ReferenceFormatError, match="no joints"):
        ReferenceTrack(generate("lateral_jump", {}, "yoll"), robot_params.joint_names("yoll"), "cpu").columns(
            ["q_x"], "here"
        )
    with pytest.raises(ReferenceFormatError, match="robot lacks"):
        ReferenceTrack(generate("lateral_jump", {}, "yoll"), names, "cpu")


def _episode_of(m: ReferenceMotion, done_at: int | None = None) -> Episode:
    """What the episode recorder would have written for a robot that moved exactly as ``m`` (one env)."""
    bodies = ["bike", "fork", "front_wheel", "rear_wheel", "neck", "head"]
    t = m.num_frames
    rot = rotation_matrices(m.base_quat.astype(np.float64))
    lever = np.einsum("tij,j->ti", rot, root_com_offset("locked"))
    v_com = m.base_lin_vel + np.cross(m.base_ang_vel, lever)
    body_pos = np.zeros((t, 1, len(bodies), 3), np.float32)
    body_quat = np.zeros((t, 1, len(bodies), 4), np.float32)
    body_pos[:, 0, 0], body_quat[:, 0, 0] = m.base_pos, m.base_quat
    joints = ["q_s", "q_w", "q_h", "q_n"]
    cols = [m.joint_names.index(j) for j in joints]
    done = np.zeros((t, 1), bool)
    if done_at is not None:
        done[done_at] = True
    arrays = {
        "body_pos": body_pos,
        "body_quat": body_quat,
        "root_lin_vel_b": np.einsum("tji,tj->ti", rot, v_com)[:, None].astype(np.float32),
        "root_ang_vel_w": m.base_ang_vel[:, None],
        "joint_pos": m.joint_pos[:, cols][:, None],
        "joint_vel": m.joint_vel[:, cols][:, None],
        "done": done,
        "time": m.time + m.dt,
    }
    meta = {"task": "flip", "robot_version": "locked", "step_dt": m.dt, "env_ids": [0], "body_names": bodies}
    return Episode(arrays, {**meta, "joint_names": joints})


def test_a_recorded_episode_becomes_the_same_reference():
    m = flip_reference()
    back = reference_from_episode(_episode_of(m))
    np.testing.assert_allclose(back.base_pos, m.base_pos, atol=1e-5)
    np.testing.assert_allclose(back.base_lin_vel, m.base_lin_vel, atol=1e-4)  # the COM velocity turned back
    np.testing.assert_allclose(back.joint("q_n")[0], m.joint("q_n")[0], atol=1e-6)
    np.testing.assert_allclose(back.joint("q_f")[1], m.joint("q_w")[1], atol=1e-6)  # filled from q_w
    assert back.meta["filled"] == ["q_f from q_w"] and back.duration == pytest.approx(m.duration)
    cut = reference_from_episode(_episode_of(m, done_at=40))  # a done frame already shows the reset state
    assert cut.num_frames == 40 and cut.duration == pytest.approx(39 * m.dt)


@pytest.mark.parametrize(
    ("args", "expect"),
    [
        (["imi"], "imi: missing task=<imitation task>"),
        (["imi", "task=drive", "rounds=1", "iterations=1"], "imi: task drive is not an imitation task"),
        (["imi", "task=flip", "keep=all"], "imi: unknown keep 'all'"),
        (["motion", "flip", "out=x.npz", "generator.hight=1"], "generator flip: unknown setting 'hight' (did you mean"),
        (["motion", "record", "out=x.npz"], "motion record: missing checkpoint="),
        (["motion", "onto_table", "x.npz", "out=y.npz"], "motion onto_table: give the reference file, take_off="),
        (["motion", "settle", "x.npz", "out=y.npz"], "motion settle: give the reference file and start="),
    ],
)
def test_imi_and_motion_errors_are_one_line(args, expect, capsys):
    from umv_lab.cli.main import main

    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert expect in err and len(err.splitlines()) == 1


def test_umv_motion_converts_a_recorded_episode_file(tmp_path):
    from umv_lab.cli.main import main

    episode = _episode_of(flip_reference(), done_at=60).save(tmp_path / "episode.npz")
    assert main(["motion", "convert", str(episode), f"out={tmp_path / 'ref.npz'}"]) == 0
    ref = ReferenceMotion.load(tmp_path / "ref.npz")
    assert ref.num_frames == 60 and ref.meta["source"].startswith("episode: task flip")


def test_a_flat_flip_made_to_land_on_a_table_rises_by_its_height_in_flight_only(tmp_path):
    """``onto_table`` (``umv motion onto_table``): the base is unchanged up to take-off, ``height`` higher from the
    landing on, its stored vertical velocity still the derivative of its height, the joints and orientation the flat
    flip's, and the scene's table edge ``margin`` behind the landing point."""
    from umv_lab.cli.main import main
    from umv_lab.motion.retarget import onto_table

    flat = flip_reference()
    keys = flat.meta["keyframes_s"]
    table = onto_table(flat, 0.4, keys["take_off"], keys["landing"])
    i_to, i_land = round(keys["take_off"] / flat.dt), round(keys["landing"] / flat.dt)
    rise = table.base_pos[:, 2] - flat.base_pos[:, 2]
    assert np.allclose(rise[: i_to + 1], 0.0, atol=1e-6) and np.allclose(rise[i_land:], 0.4, atol=1e-6)
    assert np.all(np.diff(rise) >= -1e-6), "the step only rises"
    added = table.base_lin_vel[:, 2] - flat.base_lin_vel[:, 2]
    np.testing.assert_allclose(np.gradient(rise, flat.dt)[1:-1], added[1:-1], atol=0.05)
    assert np.array_equal(table.joint_pos, flat.joint_pos) and np.array_equal(table.base_quat, flat.base_quat)
    edge = table.scene["table"]["center"][0] - table.scene["table"]["half"][0]
    assert edge == pytest.approx(float(np.interp(keys["landing"], flat.time, flat.base_pos[:, 0])) - 0.25)
    assert table.scene["table"]["height"] == 0.4
    with pytest.raises(ValueError, match="take_off"):
        onto_table(flat, 0.4, keys["landing"], keys["take_off"])
    src = flat.save(tmp_path / "flat.npz")
    out = tmp_path / "table.npz"
    times = [f"take_off={keys['take_off']}", f"landing={keys['landing']}"]
    args = ["motion", "onto_table", str(src), "height=0.4", *times]
    assert main([*args, f"out={out}"]) == 0
    assert ReferenceMotion.load(out).scene["table"]["height"] == 0.4


def test_settle_brings_the_body_joints_to_the_default_pose_by_the_end_only_after_its_start():
    """``settle``: unchanged before ``start``, every body joint at 0 at the end, continuous at ``start``, its
    velocity the rate of its position; the base and the wheels untouched."""
    from umv_lab.motion.retarget import settle

    flat = flip_reference()
    start = flat.meta["keyframes_s"]["landing"]
    out = settle(flat, start)
    before = flat.time < start
    assert np.array_equal(out.joint_pos[before], flat.joint_pos[before])
    body = [flat.joint_names.index(j) for j in ("q_h", "q_n", "q_s")]
    assert np.allclose(out.joint_pos[-1, body], 0.0, atol=1e-6)
    i = int(np.searchsorted(flat.time, start))
    assert np.allclose(out.joint_pos[i, body], flat.joint_pos[i, body], atol=0.02)
    np.testing.assert_allclose(
        np.gradient(out.joint_pos[i:, body], flat.dt, axis=0)[1:-1], out.joint_vel[i + 1 : -1, body], atol=0.05
    )
    wheels = [flat.joint_names.index(j) for j in ("q_w", "q_f")]
    assert np.array_equal(out.joint_pos[:, wheels], flat.joint_pos[:, wheels])
    assert np.array_equal(out.base_pos, flat.base_pos)
    with pytest.raises(ValueError, match="start"):
        settle(flat, flat.duration + 1.0)
