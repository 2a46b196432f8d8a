"""The tracking evaluation's definition, shared by ``umv eval`` (training simulator) and ``umv sim2sim`` (MuJoCo).

No torch here: the deploy runtime imports it. A twist policy holds each command of the grid
``SPEEDS x YAW_RATES`` for ``SECONDS``; from ``SETTLE_S`` on, every policy step adds
``|v_x - v_c|`` (bike COM velocity along the bike's x axis) and ``|w_z - w_c|`` (yaw rate in the world
frame) to the episode's error sums, whatever happens: an episode that terminates (falls) is reset and
keeps being measured, so a fall costs tracking error; the fall rate of a cell is the fraction of its
episodes that terminated at least once. Interval events (pushes) are off.
"""

from __future__ import annotations

SPEEDS = (0.5, 1.0, 1.5, 2.0, 2.5)  # commanded forward speed [m/s]
YAW_RATES = (-0.8, -0.4, 0.0, 0.4, 0.8)  # commanded yaw rate [rad/s]
SECONDS = 8.0  # episode length [s]
SETTLE_S = 2.0  # errors count from here on [s]
EPISODES_PER_CELL = 2  # umv eval's default: 50 environments over the 25 cells


def grid(speeds: tuple[float, ...] = SPEEDS, yaw_rates: tuple[float, ...] = YAW_RATES) -> list[tuple[float, float]]:
    """The commands ``(v_c, w_c)`` of the grid, speed-major (the order of ``umv eval``'s environments)."""
    return [(v, w) for v in speeds for w in yaw_rates]


def step_counts(step_dt: float, seconds: float = SECONDS, settle_s: float = SETTLE_S) -> tuple[int, int]:
    """``(steps, settle_steps)`` of an episode at policy period ``step_dt``."""
    return int(seconds / step_dt), int(settle_s / step_dt)


def twist_errors(lin_vel_x_b: float, yaw_rate_w: float, command: tuple[float, float]) -> tuple[float, float]:
    """The two per-step errors of the definition above."""
    return abs(lin_vel_x_b - command[0]), abs(yaw_rate_w - command[1])
