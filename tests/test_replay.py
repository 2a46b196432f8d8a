"""Replay: record with ``umv play record=...npz``, build the ``.rrd`` and read it back with rerun's own API."""

from __future__ import annotations

import subprocess
import sys
from collections import defaultdict

import numpy as np
import pytest

from umv_lab.cli.main import main
from umv_lab.replay.episode import Episode

STEPS = 50  # 1 s at 50 Hz
BODIES = ("bike", "neck", "head", "fork", "front_wheel", "rear_wheel")


@pytest.fixture(scope="module")
def episode_file(tmp_path_factory):
    """Two envs of an untrained drive policy, 1 s, episodes of 0.5 s (so one reset happens)."""
    path = tmp_path_factory.mktemp("replay") / "episode.npz"
    args = ["play", "checkpoint=untrained:drive", "num_envs=3", "seconds=1", f"record={path}", "record_envs=2"]
    assert main([*args, "env.episode_length_s=0.5", "sim.device=cpu"]) == 0
    return path


@pytest.fixture(scope="module")
def rrd_file(episode_file):
    out = episode_file.with_name("episode.rrd")
    png = episode_file.with_name("episode.png")
    assert main(["replay", str(episode_file), f"out={out}", f"snapshot={png}"]) == 0
    assert png.stat().st_size > 10_000
    return out


def _rows_on_time(path) -> dict[str, int]:
    """Entity path -> number of distinct values of the ``time`` index, from the file's chunks."""
    from rerun.chunk import RrdReader

    times: dict[str, set] = defaultdict(set)
    for chunk in RrdReader(path).store().stream():
        if "time" in chunk.timeline_names:
            times[chunk.entity_path].update(chunk.to_record_batch().column("time").to_pylist())
    return {k: len(v) for k, v in times.items()}


def test_episode_npz_round_trip(episode_file, tmp_path):
    ep = Episode.load(episode_file)
    assert ep.num_steps == STEPS and ep.meta["env_ids"] == [0, 1]
    assert ep["body_pos"].shape == (STEPS, 2, len(BODIES), 3) and tuple(ep.meta["body_names"]) == BODIES
    assert ep["done"][:, 0].sum() >= 1, "the 0.5 s episodes end inside the 1 s recording"
    np.testing.assert_allclose(ep.time, np.arange(1, STEPS + 1) * 0.02)
    np.testing.assert_allclose(ep["power"], ep["torque"] * ep["joint_vel"], rtol=1e-6)
    again = Episode.load(ep.save(tmp_path / "copy.npz"))
    assert again.meta == ep.meta and all(np.array_equal(again[k], v) for k, v in ep.arrays.items())
    kinds = {(ep.meta["body_names"][b], str(k)) for b, k in zip(ep["geom_body"], ep["geom_kind"])}
    assert {("front_wheel", "mesh"), ("rear_wheel", "mesh"), ("head", "box"), ("bike", "box")} <= kinds


def test_recording_and_play_need_no_rerun():
    code = (
        "import sys; sys.modules['rerun'] = None\n"
        "import umv_lab.replay.episode, umv_lab.replay.cli, umv_lab.play.cli, umv_lab.play.loop, umv_lab.export\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr


def test_rrd_has_bodies_plots_and_the_time_index(rrd_file):
    from rerun.chunk import RrdReader

    schema = RrdReader(rrd_file).store().schema()
    assert "time" in [c.name for c in schema.index_columns()]
    entities = set(schema.entity_paths())
    rows = _rows_on_time(rrd_file)
    static = {(c.entity_path, c.archetype.rsplit(".", 1)[-1]) for c in schema.component_columns() if c.is_static}
    for env in (0, 1):
        for body in BODIES:
            assert rows[f"/env_{env}/robot/{body}"] == STEPS, body
        # geometry once, static, below the moving body entities
        assert (f"/env_{env}/robot/front_wheel/collision_0", "Mesh3D") in static
        assert (f"/env_{env}/robot/rear_wheel/collision_0", "Mesh3D") in static
        assert (f"/env_{env}/robot/head/collision_0", "Boxes3D") in static
        assert (f"/env_{env}/robot/bike/collision_0", "Boxes3D") in static
        plots = f"/env_{env}/plots"
        expected = [
            "commands/twist/lin_vel_x/command",
            "commands/twist/lin_vel_x/measured",
            "commands/twist/yaw_rate/command",
            "commands/twist/yaw_rate/measured",
            "rewards/track_lin_vel",
            "rewards/stay_alive",
            "rewards/total",
            "joints/q_s/position",
            "joints/q_s/setpoint",
            "joints/q_w/velocity",
            "joints/q_w/setpoint",
            "torques/q_h",
            "power/q_w",
            "power/total",
            "contacts/front_wheel",
            "contacts/rear_wheel",
        ]
        for name in expected:
            assert rows[f"{plots}/{name}"] == STEPS, name
            assert f"{plots}/{name}:Scalars:scalars" in schema.column_names()
            assert f"{plots}/{name}:SeriesLines:names" in schema.column_names()
    assert "/env_2/robot/bike" not in entities, "only record_envs environments are recorded"


def test_save_recording_picks_the_format_by_suffix(episode_file, tmp_path):
    from umv_lab.errors import ConfigError
    from umv_lab.replay.cli import save_recording

    ep = Episode.load(episode_file)
    assert _rows_on_time(save_recording(ep, tmp_path / "direct.rrd"))["/env_1/robot/head"] == STEPS
    assert Episode.load(save_recording(ep, tmp_path / "direct.npz")).num_steps == STEPS
    with pytest.raises(ConfigError, match=r"\.rrd"):
        save_recording(ep, tmp_path / "movie.mp4")
