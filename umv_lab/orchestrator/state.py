"""What the orchestrator reads each policy step: every robot's state as ``(N, ...)`` arrays, from either backend.

:class:`Frame` holds the backend's :class:`~umv_lab.deploy.batch.BatchState` (training conventions: bike frame
origin at the rear axle, xyzw quaternion, COM velocity and angular velocity in the world frame), the peak
contact force of the sensed bodies over the step's substeps, the motor telemetry, and the quantities the
predicates and observation terms derive from them, each computed once per step for all robots.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from umv_lab.deploy.batch import BatchState
from umv_lab.deploy.observations import terrain_height
from umv_lab.deploy.quat import quat_rotate_inverse

WHEELS = ("rear_wheel", "front_wheel")
SENSED = ("bike", "head", "rear_wheel", "front_wheel")


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-pi, pi)``."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@dataclass
class Frame:
    """One step's view of all robots (rows: environments) and of the world's boxes."""

    state: BatchState
    joint_names: tuple[str, ...]
    body_names: tuple[str, ...]
    contact: dict[str, np.ndarray]  # body -> (N,) peak contact force over the step [N]
    boxes: np.ndarray  # (K, 7) centre xyz, half extents xyz, yaw
    spawn_height: float
    telemetry: dict[str, np.ndarray] = field(default_factory=dict)  # motor readings, see the backends

    @property
    def num_envs(self) -> int:
        return int(self.state.root_pos.shape[0])

    def joint(self, name: str) -> int:
        """Column of joint ``name`` in ``state.joint_pos``."""
        return self.joint_names.index(name)

    @cached_property
    def lin_vel_b(self) -> np.ndarray:
        return quat_rotate_inverse(self.state.root_quat, self.state.lin_vel_w)

    @cached_property
    def ang_vel_b(self) -> np.ndarray:
        return quat_rotate_inverse(self.state.root_quat, self.state.ang_vel_w)

    @cached_property
    def projected_gravity(self) -> np.ndarray:
        down = np.broadcast_to(np.array([0.0, 0.0, -1.0]), self.state.root_pos.shape)
        return quat_rotate_inverse(self.state.root_quat, down)

    @cached_property
    def yaw(self) -> np.ndarray:
        x, y, z, w = (self.state.root_quat[:, k] for k in range(4))
        return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    @cached_property
    def roll(self) -> np.ndarray:
        """Roll [rad] of the bike about its own x axis, from projected gravity (0 upright, +-pi inverted)."""
        g = self.projected_gravity
        return np.arctan2(-g[:, 1], -g[:, 2])

    @cached_property
    def pitch(self) -> np.ndarray:
        """Pitch [rad] (nose down positive, as a rotation about y), from projected gravity."""
        g = self.projected_gravity
        return np.arcsin(np.clip(g[:, 0], -1.0, 1.0))

    @cached_property
    def tilt(self) -> np.ndarray:
        """Angle [rad] between the bike's z axis and the world's (0 upright, pi upside down)."""
        return np.arccos(np.clip(-self.projected_gravity[:, 2], -1.0, 1.0))

    @cached_property
    def terrain_below(self) -> np.ndarray:
        """Ground or box top under the rear axle ``(N,)`` [m]."""
        return terrain_height(self.state.root_pos[:, :2], self.boxes)

    @cached_property
    def height(self) -> np.ndarray:
        """Root height above the terrain below it, minus its height standing on flat ground ``(N,)`` [m]."""
        return self.state.root_pos[:, 2] - self.terrain_below - self.spawn_height

    def wheels_down(self, threshold: float = 1.0) -> np.ndarray:
        """``(N,)``: both wheels touched something with more than ``threshold`` N during the step."""
        return (self.contact["rear_wheel"] > threshold) & (self.contact["front_wheel"] > threshold)
