"""``umv bench contacts``: MuJoCo-Warp's counters read per world and contacts named by their geom pair."""

from __future__ import annotations

import pytest

from umv_lab.bench.cli import _cfg
from umv_lab.bench.physics_counts import format_counts, physics_counts
from umv_lab.envs.factory import make_env


def test_counts_of_the_drive_env_name_the_tyres_on_the_ground_and_fit_their_buffers():
    env = make_env(_cfg("drive", "cpu", 8), log=False)
    counts = physics_counts(env, steps=10, warmup=2)
    pairs = counts["contact_pairs"]
    assert sum(pairs.values()) == pytest.approx(1.0)
    tyre_ground = sum(share for pair, share in pairs.items() if "tyre" in pair and "ground" in pair)
    assert tyre_ground > 0.5  # most contacts are the two tyres on the ground plane
    assert counts["worlds"] == 8 and counts["geoms_per_world"] >= 6  # ground, tyres, frame, housing, head
    assert 0 < counts["contacts_per_world_mean"] <= counts["contacts_per_world_max"] <= 8 * 32
    assert counts["constraint_rows_max"] <= counts["njmax"] == env.sim.cfg.njmax
    assert 1 <= counts["solver_iterations_max"] <= counts["solver_iteration_cap"]
    assert "contacts by geom pair" in format_counts(counts, "drive")
