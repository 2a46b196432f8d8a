"""The reference-motion file format of the imitation tasks: one ``.npz`` (numpy only, no pickles).

Arrays, ``T >= 2`` frames at a uniform step (the policy rate, 50 Hz, by convention):

- ``time (T,)`` [s], from 0, uniform;
- ``base_pos (T, 3)`` [m]: the root body's origin (the bike frame at the rear axle), world frame of the env;
- ``base_quat (T, 4)``: its orientation, xyzw (Newton's order), unit;
- ``base_lin_vel (T, 3)`` [m/s]: the velocity of that origin (``d base_pos / dt``), world frame;
- ``base_ang_vel (T, 3)`` [rad/s]: angular velocity, world frame;
- ``joint_pos``, ``joint_vel (T, J)`` [rad, rad/s] of the joints named by ``joint_names`` (any subset of the robot's,
  any order: the env maps them by name).

``meta`` (JSON) holds ``format_version``, ``name``, ``source`` (what made it), ``robot_version`` and ``scene`` (the
obstacle the motion needs, e.g. ``{"table": {"center": [x, y], "half": [hx, hy], "height": h}}``, or ``{}``).
Reading checks every array and says what is wrong in one line (:class:`ReferenceFormatError`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.errors import ConfigError

FORMAT_VERSION = 1
VECTORS = ("base_pos", "base_quat", "base_lin_vel", "base_ang_vel")
WIDTH = {"base_pos": 3, "base_quat": 4, "base_lin_vel": 3, "base_ang_vel": 3}
ARRAYS = ("time", *VECTORS, "joint_pos", "joint_vel")


class ReferenceFormatError(ConfigError):
    """A reference file or array that breaks the format (the message names the array and what is wrong)."""


@dataclass
class ReferenceMotion:
    """One reference motion (arrays on the host, float64 time, float32 states); see the module doc."""

    time: np.ndarray
    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    joint_names: tuple[str, ...]
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def num_frames(self) -> int:
        return int(self.time.shape[0])

    @property
    def dt(self) -> float:
        """The frame step [s]."""
        return float(self.time[1] - self.time[0])

    @property
    def duration(self) -> float:
        """Time of the last frame [s] (phase 1)."""
        return float(self.time[-1])

    @property
    def scene(self) -> dict[str, Any]:
        """The obstacles the motion needs (``meta["scene"]``, ``{}`` for flat ground)."""
        return dict(self.meta.get("scene") or {})

    def joint(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity ``(T,)`` of joint ``name``; a ReferenceFormatError naming the joints it has."""
        if name not in self.joint_names:
            raise ReferenceFormatError(
                f"reference '{self.meta.get('name', '?')}' has no joint '{name}'; it has {', '.join(self.joint_names)}"
            )
        j = self.joint_names.index(name)
        return self.joint_pos[:, j], self.joint_vel[:, j]

    def validate(self, where: str = "reference") -> ReferenceMotion:
        """Check shapes, finiteness, the uniform time axis and unit quaternions; returns ``self`` with the arrays
        cast (float64 time, float32 states) and the quaternions renormalised. Raises ReferenceFormatError."""
        self.time = np.asarray(self.time, dtype=np.float64)
        if self.time.ndim != 1 or self.time.shape[0] < 2:
            raise ReferenceFormatError(f"{where}: time must be (T,) with T >= 2 frames, got {self.time.shape}")
        t = self.time.shape[0]
        for name in VECTORS:
            value = np.asarray(getattr(self, name), dtype=np.float32)
            if value.shape != (t, WIDTH[name]):
                raise ReferenceFormatError(f"{where}: {name} must be ({t}, {WIDTH[name]}), got {value.shape}")
            setattr(self, name, value)
        names = tuple(str(n) for n in self.joint_names)
        if len(set(names)) != len(names):
            raise ReferenceFormatError(f"{where}: joint_names repeat a name: {', '.join(names)}")
        self.joint_names = names
        for name in ("joint_pos", "joint_vel"):
            value = np.asarray(getattr(self, name), dtype=np.float32)
            if value.shape != (t, len(names)):
                raise ReferenceFormatError(
                    f"{where}: {name} must be ({t}, {len(names)}) for {names}, got {value.shape}"
                )
            setattr(self, name, value)
        for name in ARRAYS:
            bad = ~np.isfinite(getattr(self, name))
            if bad.any():
                frame = int(np.argwhere(bad)[0][0])
                raise ReferenceFormatError(f"{where}: {name} is not finite at frame {frame}")
        steps = np.diff(self.time)
        if abs(self.time[0]) > 1e-9 or (steps <= 0).any():
            raise ReferenceFormatError(f"{where}: time must start at 0 and increase, got {self.time[:3].tolist()}...")
        if np.abs(steps - steps[0]).max() > 1e-6 * max(1.0, steps[0]):
            raise ReferenceFormatError(
                f"{where}: frames must be uniform in time (step {steps[0]:.6f} s; found {steps.min():.6f}-"
                f"{steps.max():.6f} s): resample it"
            )
        norm = np.linalg.norm(self.base_quat, axis=1)
        if np.abs(norm - 1.0).max() > 1e-2:
            frame = int(np.abs(norm - 1.0).argmax())
            raise ReferenceFormatError(f"{where}: base_quat is not unit at frame {frame} (|q| = {norm[frame]:.4f})")
        self.base_quat = (self.base_quat / norm[:, None]).astype(np.float32)
        self.meta = {"format_version": FORMAT_VERSION, **dict(self.meta)}
        return self

    def digest(self) -> str:
        """A short content hash of the arrays and joint names (which reference a checkpoint was trained on)."""
        h = hashlib.sha1()
        for name in ARRAYS:
            h.update(np.ascontiguousarray(getattr(self, name)).tobytes())
        h.update(",".join(self.joint_names).encode())
        return h.hexdigest()[:12]

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (a compressed ``.npz``) after :meth:`validate`."""
        self.validate(str(path))
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name) for name in ARRAYS}
        names = np.array(list(self.joint_names), dtype="<U16")
        with open(path, "wb") as f:  # an open file: numpy keeps the name (no ".npz" appended)
            np.savez_compressed(f, meta_json=np.array(json.dumps(self.meta)), joint_names=names, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> ReferenceMotion:
        """Read and validate a file written by :meth:`save`; a one-line ReferenceFormatError if it is not one."""
        path = Path(path)
        if not path.is_file():
            raise ReferenceFormatError(f"reference file '{path}' does not exist")
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except Exception as e:  # not a zip / npz, or pickled content
            raise ReferenceFormatError(f"reference file '{path}' is not a readable .npz: {type(e).__name__}") from None
        missing = [k for k in (*ARRAYS, "joint_names", "meta_json") if k not in arrays]
        if missing:
            raise ReferenceFormatError(f"reference file '{path}' lacks {', '.join(missing)}; it has {sorted(arrays)}")
        try:
            meta = json.loads(str(arrays["meta_json"]))
        except json.JSONDecodeError:
            raise ReferenceFormatError(f"reference file '{path}': meta_json is not JSON") from None
        version = meta.get("format_version")
        if version != FORMAT_VERSION:
            raise ReferenceFormatError(f"reference file '{path}': format_version {version}, expected {FORMAT_VERSION}")
        motion = cls(
            time=arrays["time"],
            **{name: arrays[name] for name in VECTORS},
            joint_names=tuple(str(n) for n in arrays["joint_names"].tolist()),
            joint_pos=arrays["joint_pos"],
            joint_vel=arrays["joint_vel"],
            meta=meta,
        )
        return motion.validate(str(path))

    def summary(self) -> str:
        """One line: name, frames, duration, joints, scene."""
        scene = json.dumps(self.scene) if self.scene else "flat ground"
        return (
            f"{self.meta.get('name', '?')}: {self.num_frames} frames over {self.duration:.2f} s (dt {self.dt:.3f} s), "
            f"joints {', '.join(self.joint_names)}; scene {scene}; source {self.meta.get('source', '?')}"
        )
