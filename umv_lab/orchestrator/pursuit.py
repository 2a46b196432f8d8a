"""Pure pursuit for all robots at once: a path ``(N, P, 2)`` turned into twist commands ``(v, yaw rate)`` for pi_d.

The point that follows the path is the middle of the wheelbase (``ref_offset`` ahead of the rear axle), so that
the occupancy grid's inflation covers the bike's length symmetrically. Each step the progress moves to the
nearest path point ahead of it (within a window, never back), the target
is the point ``lookahead`` [m] further along the path, and the yaw rate is the pure-pursuit curvature
``2 sin(alpha) / d`` times the speed, clipped to the drive policy's trained range. The speed falls with the
heading error and near the end of the path (to zero at the goal), so the drive policy stops there and holds a
track stand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from umv_lab.orchestrator.state import wrap_angle


@dataclass(frozen=True)
class PursuitParams:
    """Speeds [m/s], yaw-rate limit [rad/s], lookahead and slow-down radius [m] of the follower."""

    speed: float = 1.0
    min_speed: float = 0.5  # while turning towards the path: the slowest corner of the drive evaluation's grid
    max_yaw_rate: float = 1.0  # the drive task's command range (tasks/drive.yaml: yaw_rate [-1, 1])
    turn_yaw_rate: float = 0.8  # facing away from the path: the grid's largest yaw rate, well tracked at 0.5 m/s
    lookahead: float = 1.5
    slow_radius: float = 1.5
    window: float = 2.0  # m of path searched ahead of the progress for the nearest point
    extend: float = 2.0  # m: the path continues straight past its end for the target point only
    ref_offset: float = 0.3  # m ahead of the rear axle: the point that follows the path (the wheelbase's middle)


def arc_lengths(path: np.ndarray) -> np.ndarray:
    """Cumulative arc length ``(N, P)`` along paths ``(N, P, 2)``."""
    seg = np.linalg.norm(np.diff(path, axis=1), axis=2)
    return np.concatenate((np.zeros((path.shape[0], 1)), np.cumsum(seg, axis=1)), axis=1)


class Pursuit:
    """Per-robot paths and progress; :meth:`twist` gives the command ``(N, 2)`` from the robots' poses."""

    def __init__(self, num_envs: int, params: PursuitParams) -> None:
        self.params = params
        self.path = np.zeros((num_envs, 1, 2))
        self.s = np.zeros((num_envs, 1))
        self.end_s = np.zeros(num_envs)  # arc length of the path's end (the extension lies beyond)
        self.progress = np.zeros(num_envs, dtype=int)

    def set_paths(self, env_mask: np.ndarray, path: np.ndarray) -> None:
        """New paths ``(N, P, 2)`` for the masked robots (rows of the others are ignored); progress restarts.

        A row may end with repeats of its last point (padding). The stored path continues straight along the
        final direction for ``extend`` m, so that near its end the target stays ahead of the robot (a target
        inside the turning circle would be circled forever) while the speed falls to zero at the end."""
        end_s = arc_lengths(path)[:, -1]
        ext = _extension(path, self.params.extend)
        full = np.concatenate((path, ext), axis=1)
        p = max(full.shape[1], self.path.shape[1])
        self.path = np.where(env_mask[:, None, None], _pad(full, p), _pad(self.path, p))
        self.s = arc_lengths(self.path)
        self.end_s = np.where(env_mask, end_s, self.end_s)
        self.progress = np.where(env_mask, 0, self.progress)

    def remaining(self, xy: np.ndarray) -> np.ndarray:
        """Path length [m] ``(N,)`` left from the progress point to the path's end (negative once past it), plus
        the distance to the progress point."""
        rows = np.arange(len(xy))
        here = self.path[rows, self.progress]
        return self.end_s - self.s[rows, self.progress] + np.linalg.norm(xy - here, axis=1)

    def reference(self, root_xy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """The following point ``(N, 2)`` of robots with rear axles at ``root_xy`` heading ``yaw``."""
        return root_xy + self.params.ref_offset * np.stack((np.cos(yaw), np.sin(yaw)), 1)

    def twist(self, root_xy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """Commands ``(N, 2)``: forward speed [m/s], yaw rate [rad/s]; advances the progress."""
        p, rows = self.params, np.arange(len(root_xy))
        xy = self.reference(root_xy, yaw)
        d = np.linalg.norm(self.path - xy[:, None], axis=2)
        ahead = (self.s >= self.s[rows, self.progress][:, None]) & (
            self.s <= self.s[rows, self.progress][:, None] + p.window
        )
        nearest = np.argmin(np.where(ahead, d, np.inf), axis=1)
        self.progress = np.maximum(self.progress, nearest)
        target_s = self.s[rows, self.progress] + p.lookahead
        idx = np.argmax(self.s >= target_s[:, None], axis=1)
        idx = np.where(self.s[:, -1] >= target_s, idx, self.s.shape[1] - 1)
        delta = self.path[rows, idx] - xy
        dist = np.maximum(np.linalg.norm(delta, axis=1), 1e-3)
        alpha = wrap_angle(np.arctan2(delta[:, 1], delta[:, 0]) - yaw)
        left = self.remaining(xy)
        v = p.speed * np.clip(np.cos(alpha), 0.0, 1.0) * np.clip(left / p.slow_radius, 0.0, 1.0)
        # ``left`` is negative past the end: stop
        turning = np.abs(alpha) > np.pi / 2
        v = np.where(turning, p.min_speed, np.maximum(v, np.where(left > 0.2, p.min_speed, 0.0)))
        w = np.where(turning, np.sign(alpha) * p.turn_yaw_rate, v * 2.0 * np.sin(alpha) / dist)
        return np.stack((v, np.clip(w, -p.max_yaw_rate, p.max_yaw_rate)), 1)


def _extension(path: np.ndarray, length: float, step: float = 0.1) -> np.ndarray:
    """Points ``(N, K, 2)`` continuing each path straight past its last point along its final direction."""
    end = path[:, -1]
    far = np.linalg.norm(path - end[:, None], axis=2) > 0.05
    last = path.shape[1] - 1 - np.argmax(far[:, ::-1], axis=1)  # the last point away from the end
    d = end - path[np.arange(len(path)), np.where(far.any(1), last, 0)]
    norm = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(norm > 1e-9, d / np.maximum(norm, 1e-9), np.array([1.0, 0.0]))
    k = np.arange(1, round(length / step) + 1) * step
    return end[:, None] + k[None, :, None] * d[:, None]


def _pad(path: np.ndarray, p: int) -> np.ndarray:
    if path.shape[1] >= p:
        return path
    return np.concatenate((path, np.repeat(path[:, -1:], p - path.shape[1], axis=1)), axis=1)
