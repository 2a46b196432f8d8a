"""The deployment contract written into an exported ONNX file's metadata (every value JSON-encoded)."""

from __future__ import annotations

import subprocess
import time
from typing import Any

import numpy as np
import torch

import umv_lab
from umv_lab.config.paths import REPO_ROOT
from umv_lab.export.onnx_export import INPUT_NAME, OUTPUT_NAMES

FORMAT_VERSION = 1


def _f32(x: float) -> float:
    """A float32 value as the shortest decimal that round-trips (0.1, not 0.10000000149011612)."""
    return float(str(np.float32(x)))


def git_revision() -> str:
    """``git rev-parse HEAD`` of the repository, or ``"unknown"`` (no git, not a checkout)."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10, check=True
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def actor_group_dims(env: Any, actor: Any) -> dict[str, int]:
    """Observation groups the actor reads, in its concatenation order, with their dims."""
    groups = list(getattr(actor, "obs_groups", ["actor"]))
    return {g: int(sum(env.observation_manager.dims[g])) for g in groups}


def action_scaling(env: Any) -> tuple[torch.Tensor, torch.Tensor]:
    """``(scales, offsets)`` ``(A,)`` of all action terms in action order: setpoint = action * scale + offset."""
    terms = env.action_manager.describe()
    scales = [float(s) for t in terms for s in t["scales"]]
    offsets = [float(o) for t in terms for o in t["offsets"]]
    return torch.tensor(scales), torch.tensor(offsets)


def observation_terms(env: Any, groups: list[str]) -> list[dict[str, Any]]:
    """Actor observation terms in input order, each with its slice of the input vector."""
    out, start = [], 0
    for g in groups:
        for term in env.observation_manager.layout(g):
            dim = int(term["dim"])
            out.append(
                {
                    "group": g,
                    "name": term["name"],
                    "func": term["func"],
                    "params": term["params"],
                    "dim": dim,
                    "slice": [start, start + dim],
                    "noise": None,  # none at deployment: the real sensors bring their own
                    "training_noise": term["noise"],
                    "clip": term["clip"],
                    "scale": term["scale"],
                }
            )
            start += dim
    return out


def command_terms(env: Any, obs_terms: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Command terms with their dims, component layout, sampling ranges and slice in the input vector."""
    out = []
    for desc in env.command_manager.describe():
        name = desc["name"]
        where = [t["slice"] for t in obs_terms if (t["params"] or {}).get("command") == name]
        out.append(
            {
                **desc,
                "dim": int(env.command_manager.get(name).shape[1]),
                "obs_slice": where[0] if where else None,
            }
        )
    return out


def build_metadata(cfg: dict[str, Any], env: Any, actor: Any, checkpoint: str) -> dict[str, Any]:
    """Everything a runtime needs to deploy the policy without this package (see docs/export_play_replay.md)."""
    groups = list(actor_group_dims(env, actor))
    obs_terms = observation_terms(env, groups)
    action_terms = [
        {**t, "scales": [_f32(v) for v in t["scales"]], "offsets": [_f32(v) for v in t["offsets"]]}
        for t in env.action_manager.describe()
    ]
    joints = [j for t in action_terms for j in t["joints"]]
    kinds = [k for t in action_terms for k in t["setpoint_kind"]]
    scales, offsets = action_scaling(env)
    act = env.sim.actuator
    gains = {j: {"kp": float(act.kp_nominal[i]), "kd": float(act.kd_nominal[i])} for i, j in enumerate(act.joint_names)}
    limits = {
        j: {"velocity_limit": _f32(act.velocity_limit[i]), "stall_torque": _f32(act.stall_torque[i])}
        for i, j in enumerate(act.joint_names)
    }
    norm = actor.obs_normalizer
    obs_dim = sum(t["dim"] for t in obs_terms)
    return {
        "format_version": FORMAT_VERSION,
        "task": cfg["task"],
        "formulation": cfg["formulation"],
        "description": cfg.get("description", ""),
        "robot": {"version": cfg["sim"].get("robot_version"), "head": cfg["sim"].get("head")},
        "checkpoint": checkpoint,
        "inputs": {INPUT_NAME: ["batch", obs_dim]},
        "outputs": {name: ["batch", len(joints)] for name in OUTPUT_NAMES},
        "normalization": {
            "baked_in": bool(getattr(actor, "obs_normalization", False)),
            "formula": "(obs - mean) / (std + eps)",
            "eps": float(getattr(norm, "eps", 0.0)),
        },
        "obs_groups": groups,
        "obs_dim": obs_dim,
        "observation_terms": obs_terms,
        "action_dim": len(joints),
        "action_terms": action_terms,
        "joint_names": joints,
        "setpoint_kind": kinds,
        "action_scales": [_f32(v) for v in scales.tolist()],
        "action_offsets": [_f32(v) for v in offsets.tolist()],
        "pd_gains": {j: gains[j] for j in joints},
        "motor_limits": {j: limits[j] for j in joints},
        "decimation": int(env.decimation),
        "physics_dt": float(env.physics_dt),
        "policy_dt": float(env.step_dt),
        "commands": command_terms(env, obs_terms),
        "package_version": umv_lab.__version__,
        "git_revision": git_revision(),
        "export_time": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
