"""The exported policy's metadata, read with onnxruntime and checked before anything runs.

Format versions: 1 (``export/drive.onnx``) lacks the motor constants, joint limits, terminations and
reset events; they are taken from :data:`V1_DEFAULTS`, the locked robot and drive task as they were when
version 1 was written (``tests/test_deploy.py`` checks them against ``umv_lab/robot/params.py`` and
``tasks/drive.yaml``). Version 2 (``umv_lab/export/metadata.py``) carries them itself.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from umv_lab.errors import ConfigError
from umv_lab.export.onnx_policy import read_metadata

SUPPORTED_FORMATS = (1, 2)
REQUIRED_KEYS = (
    "format_version",
    "obs_dim",
    "observation_terms",
    "action_dim",
    "joint_names",
    "setpoint_kind",
    "action_scales",
    "action_offsets",
    "pd_gains",
    "decimation",
    "physics_dt",
    "commands",
)

# The locked robot (umv_lab/robot/params.py) and the drive task (tasks/drive.yaml) of 2026-12-16, when
# export/drive.onnx (format 1) was written: what a version-1 file does not say itself.
V1_DEFAULTS: dict[str, Any] = {
    "motor": {
        "joints": ["q_s", "q_w", "q_h", "q_n"],
        "groups": [
            {"name": "A0+A1", "count": 2, "gear_ratio": 13.5, "torque_constant": 0.095, "resistance": 0.05,
             "current_limit": 80.0},
            {"name": "A2+A3", "count": 2, "gear_ratio": 450.0 / 22.0, "torque_constant": 0.095, "resistance": 0.05,
             "current_limit": 80.0},
            {"name": "A4", "count": 1, "gear_ratio": 25.0, "torque_constant": 0.02, "resistance": 0.30,
             "current_limit": 20.0},
            {"name": "A5", "count": 1, "gear_ratio": 12.0, "torque_constant": 0.055, "resistance": 0.10,
             "current_limit": 50.0},
        ],
        "linkage": [[0.0, 0.0, 0.7, 2.0], [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]],
        "battery": {"open_circuit_voltage": 56.85, "source_resistance": 0.16, "base_load": 160.0},
    },
    "joint_limits": {"q_h": [-2.8, 0.0], "q_n": [0.0, 2.2], "q_s": [-0.8, 0.8]},
    "terminations": [
        {"name": "time_out", "func": "time_out", "params": {}, "time_out": True, "enabled": True},
        {"name": "steer_pos_limit", "func": "joint_pos_limit", "params": {"joint": "q_s", "margin": 0.05},
         "time_out": False, "enabled": True},
        {"name": "steer_vel_limit", "func": "joint_vel_limit", "params": {"joint": "q_s"}, "time_out": False,
         "enabled": True},
        {"name": "wheel_vel_limit", "func": "joint_vel_limit", "params": {"joint": "q_w"}, "time_out": False,
         "enabled": True},
        {"name": "neck_pos_limit", "func": "joint_pos_limit", "params": {"joint": "q_n", "margin": 0.05},
         "time_out": False, "enabled": True},
        {"name": "base_head_contact", "func": "body_contact", "params": {"bodies": ["bike", "head"], "threshold": 1.0},
         "time_out": False, "enabled": True},
    ],
    "reset_events": [
        {
            "name": "reset_state",
            "func": "reset_robot_state",
            "params": {
                "x": [-0.1, 0.1], "y": [-0.1, 0.1], "z": [0.05, 0.15], "roll": [-0.1, 0.1], "pitch": [-0.05, 0.05],
                "yaw": [-3.14159, 3.14159], "lin_vel_x": [-0.1, 0.1],
                "joint_pos": {"q_n": [0.0, 1.2], "q_h": [-1.2, 0.0], "q_s": [-0.5, 0.5]},
            },
        },
        {"name": "friction", "func": "randomize_friction", "params": {"range": [0.7, 1.6]}},
        {"name": "added_mass", "func": "randomize_mass", "params": {"scale": [0.9, 1.1]}},
    ],
    "sim": {"physics_dt": 0.005, "solver_iterations": 20, "ls_iterations": 10, "ground_friction": 1.0,
            "integrator": "implicitfast", "cone": "elliptic"},
}  # fmt: skip


class ContractError(ConfigError):
    """The metadata of a policy file does not describe something the runtime can deploy (one line, naming it)."""


@dataclass
class Contract:
    """The decoded metadata of one policy file, completed for its format version."""

    path: Path
    meta: dict[str, Any]

    def __getitem__(self, key: str) -> Any:
        return self.meta[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.meta.get(key, default)

    @property
    def version(self) -> int:
        return int(self.meta["format_version"])

    @property
    def robot(self) -> tuple[str, str]:
        """``(version, head)`` of the robot the policy was trained on."""
        robot = self.meta.get("robot") or {}
        return robot.get("version") or "locked", robot.get("head") or "box"

    def command(self, name: str) -> dict[str, Any]:
        """The command term ``name``; a ContractError naming the known ones otherwise."""
        for c in self.meta["commands"]:
            if c["name"] == name:
                return c
        known = ", ".join(c["name"] for c in self.meta["commands"]) or "none"
        raise ContractError(f"{self.path}: command '{name}' is not in the metadata's commands ({known})")


def complete(path: str | Path, meta: dict[str, Any]) -> Contract:
    """Check the metadata's version and keys and fill in what its version lacks (:data:`V1_DEFAULTS`)."""
    path = Path(path)
    if "format_version" not in meta:
        raise ContractError(f"{path}: no 'format_version' in the metadata (not written by umv export?)")
    version = meta["format_version"]
    if version not in SUPPORTED_FORMATS:
        raise ContractError(
            f"{path}: metadata format_version {version} is not supported; supported: "
            f"{', '.join(map(str, SUPPORTED_FORMATS))}"
        )
    missing = [k for k in REQUIRED_KEYS if k not in meta]
    if missing:
        raise ContractError(f"{path}: metadata lacks {', '.join(missing)}")
    full = dict(meta)
    if version == 1:
        robot = (meta.get("robot") or {}).get("version") or "locked"
        if robot != "locked":
            raise ContractError(f"{path}: a format-1 file of the '{robot}' robot: its motor constants are unknown")
        for key, value in V1_DEFAULTS.items():
            full.setdefault(key, json.loads(json.dumps(value)))
    _check_actions(path, full)
    return Contract(path, full)


def _check_actions(path: Path, meta: dict[str, Any]) -> None:
    n = int(meta["action_dim"])
    for key in ("joint_names", "setpoint_kind", "action_scales", "action_offsets"):
        if len(meta[key]) != n:
            raise ContractError(f"{path}: '{key}' has {len(meta[key])} entries, action_dim is {n}")
    for joint, kind in zip(meta["joint_names"], meta["setpoint_kind"]):
        if kind not in ("position", "velocity"):
            raise ContractError(f"{path}: joint '{joint}' has setpoint kind '{kind}'; known: position, velocity")
        if joint not in meta["pd_gains"]:
            raise ContractError(f"{path}: no PD gains for joint '{joint}' in pd_gains")
    motor = meta["motor"]
    unknown = [j for j in meta["joint_names"] if j not in motor["joints"]]
    if unknown:
        raise ContractError(f"{path}: motor model does not drive {', '.join(unknown)} (motor.joints)")


def load_contract(path: str | Path) -> Contract:
    """Read and complete the metadata of ``path`` (observation terms are checked by the runtime)."""
    return complete(path, read_metadata(path))
