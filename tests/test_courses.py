"""Table courses of the jump evaluations: their geometry and the jump counter (CPU, no simulation)."""

from __future__ import annotations

import itertools
import math

import torch

from umv_lab.eval.waypoints import COURSES, LAPS, JumpCounter


def _turns(points: list[tuple[float, float]]) -> list[float]:
    """Heading change [rad] at each intermediate waypoint of a path that starts at the origin heading +x."""
    path = [(0.0, 0.0), *points]
    headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in itertools.pairwise(path)]
    return [abs(math.remainder(b - a, 2 * math.pi)) for a, b in zip([0.0, *headings], headings)]


def test_every_next_waypoint_lies_within_the_training_goal_sector():
    # pi_j is trained on goals within +-90 deg of its heading (S5): a course must never ask for more
    for course in (*COURSES, LAPS):
        assert max(_turns(list(course.waypoints))) < math.pi / 2, course.name
        steps = [math.dist(a, b) for a, b in itertools.pairwise(course.waypoints)]
        assert max(steps) <= 8.0, course.name  # the farthest training goal


def test_laps_cross_each_table_once_per_lap_on_its_centre_line():
    lap = len(LAPS.waypoints) // 8
    for table in LAPS.tables:
        on = [p for p in LAPS.waypoints[:lap] if abs(p[0] - table.x) < 1e-6 and abs(p[1] - table.y) < 1e-6]
        assert len(on) == 1
    assert math.dist(LAPS.waypoints[lap - 1], (0.0, 0.0)) < 1e-6  # a lap ends where the robot started


def test_steerable_courses_turn_the_way_they_say_after_the_table():
    left, right = (c for c in COURSES if c.name.startswith("steer_"))
    table = left.tables[0]
    assert left.waypoints[-1][1] > 2.0 and right.waypoints[-1][1] < -2.0
    assert all(abs(y) < 1e-6 for x, y in left.waypoints if x <= table.x + table.length / 2 + 1.0)


def test_jump_counter_counts_landings_on_a_table_after_the_ground_only():
    counter = JumpCounter(3, "cpu")
    t, f = True, False
    # env 0: ground, table, table, ground, table -> 2; env 1: table, air, table (a bounce) -> 1;
    # env 2: table, in the air, ground, table -> 2
    steps = [
        ((f, t, t), (t, f, f)),
        ((t, f, f), (f, f, f)),
        ((t, f, f), (f, f, f)),
        ((f, t, f), (t, f, t)),
        ((t, f, t), (f, f, f)),
    ]
    for on_table, on_ground in steps:
        counter.update(torch.tensor(on_table), torch.tensor(on_ground))
    assert counter.count.tolist() == [2, 1, 2]
