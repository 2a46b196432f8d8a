"""A reference motion on the device, sampled for every env at once at its own phase (no loops over envs).

Phase ``phi`` in [0, 1] maps to time ``phi * duration``; between two frames positions, velocities and joints are
interpolated linearly and the orientation by spherical interpolation (the frames' quaternions are made
sign-continuous once, so neighbours are never more than half a turn apart on the sphere).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from umv_lab.motion.reference import ReferenceFormatError, ReferenceMotion


@dataclass
class ReferenceSample:
    """The reference at one phase per env: base ``pos``, ``quat`` (xyzw), ``lin_vel`` (origin), ``ang_vel``
    (world) ``(N, 3|4)``, and ``joint_pos``, ``joint_vel`` ``(N, J)`` in the env's joint order (0 where the
    reference has none)."""

    pos: torch.Tensor
    quat: torch.Tensor
    lin_vel: torch.Tensor
    ang_vel: torch.Tensor
    joint_pos: torch.Tensor
    joint_vel: torch.Tensor


def _continuous(quat: np.ndarray) -> np.ndarray:
    """Quaternions ``(T, 4)`` with signs flipped so that consecutive ones have a non-negative dot product."""
    q = quat.astype(np.float64).copy()
    for i in range(1, q.shape[0]):
        if float(np.dot(q[i - 1], q[i])) < 0.0:
            q[i] = -q[i]
    return q.astype(np.float32)


def slerp(q0: torch.Tensor, q1: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """Spherical interpolation ``(N, 4)`` from ``q0`` to ``q1`` (dot >= 0 assumed) at ``w (N,)`` in [0, 1]."""
    dot = (q0 * q1).sum(-1).clamp(-1.0, 1.0)
    theta = torch.acos(dot)
    s = torch.sin(theta)
    small = s < 1e-5
    s = torch.where(small, torch.ones_like(s), s)
    a = torch.where(small, 1.0 - w, torch.sin((1.0 - w) * theta) / s)
    b = torch.where(small, w, torch.sin(w * theta) / s)
    q = a[:, None] * q0 + b[:, None] * q1
    return q / torch.linalg.vector_norm(q, dim=-1, keepdim=True).clamp(min=1e-9)


class ReferenceTrack:
    """``motion`` on ``device`` for a robot with joints ``joint_names`` (env order): :meth:`sample` at phases ``(N,)``.

    ``present (J,)`` marks the env joints the reference has; :meth:`columns` checks a list of joints against it.
    """

    def __init__(self, motion: ReferenceMotion, joint_names: tuple[str, ...] | list[str], device: torch.device | str):
        dev = torch.device(device)
        self.motion = motion
        self.duration = motion.duration
        self.dt = motion.dt
        self.num_frames = motion.num_frames
        self.joint_names = tuple(joint_names)
        unknown = [j for j in motion.joint_names if j not in self.joint_names]
        if unknown:
            raise ReferenceFormatError(
                f"reference '{motion.meta.get('name', '?')}' names joints {unknown} that the robot lacks; "
                f"robot joints: {', '.join(self.joint_names)}"
            )

        def tensor(a: np.ndarray) -> torch.Tensor:
            return torch.as_tensor(np.ascontiguousarray(a), dtype=torch.float32, device=dev)

        self.pos = tensor(motion.base_pos)
        self.quat = tensor(_continuous(motion.base_quat))
        self.lin_vel = tensor(motion.base_lin_vel)
        self.ang_vel = tensor(motion.base_ang_vel)
        t, j = self.num_frames, len(self.joint_names)
        jp, jv = np.zeros((t, j), np.float32), np.zeros((t, j), np.float32)
        present = np.zeros(j, bool)
        for k, name in enumerate(motion.joint_names):
            col = self.joint_names.index(name)
            jp[:, col], jv[:, col], present[col] = motion.joint_pos[:, k], motion.joint_vel[:, k], True
        self.joint_pos, self.joint_vel = tensor(jp), tensor(jv)
        self.present = torch.as_tensor(present, device=dev)
        self._present_names = tuple(n for n, p in zip(self.joint_names, present) if p)

    def columns(self, joints: list[str] | tuple[str, ...], where: str) -> list[int]:
        """Env columns of ``joints``; a ReferenceFormatError if the robot or the reference lacks one."""
        missing = [j for j in joints if j not in self._present_names]
        if missing:
            raise ReferenceFormatError(
                f"{where}: reference '{self.motion.meta.get('name', '?')}' has no joints {missing}; "
                f"it has {', '.join(self._present_names)}"
            )
        return [self.joint_names.index(j) for j in joints]

    def frame_weights(self, phase: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Lower frame index, upper frame index ``(N,)`` long and the weight ``(N,)`` of the upper one at ``phase``."""
        f = phase.clamp(0.0, 1.0) * (self.duration / self.dt)
        lo = f.floor().long().clamp(0, self.num_frames - 2)
        return lo, lo + 1, (f - lo.float()).clamp(0.0, 1.0)

    def sample(self, phase: torch.Tensor) -> ReferenceSample:
        """The reference at ``phase (N,)`` (clamped to [0, 1])."""
        lo, hi, w = self.frame_weights(phase)
        wc = w[:, None]

        def lerp(x: torch.Tensor) -> torch.Tensor:
            return x[lo] + wc * (x[hi] - x[lo])

        return ReferenceSample(
            pos=lerp(self.pos),
            quat=slerp(self.quat[lo], self.quat[hi], w),
            lin_vel=lerp(self.lin_vel),
            ang_vel=lerp(self.ang_vel),
            joint_pos=lerp(self.joint_pos),
            joint_vel=lerp(self.joint_vel),
        )
