"""The deployment contract written into an exported ONNX file's metadata (every value JSON-encoded)."""

from __future__ import annotations

import subprocess
import time
from typing import Any

import numpy as np
import torch

import umv_lab
from umv_lab.config.paths import REPO_ROOT
from umv_lab.export.onnx_policy import INPUT_NAME, OUTPUT_NAMES
from umv_lab.sim.simulation import SOLVER_OPTIONS

# 2: adds ``motor`` (drive groups, linkage, battery: the motor model of umv_lab/sim/actuator.py),
# ``joint_limits``, ``terminations``, ``reset_events`` and ``sim`` (solver options). A runtime reads
# version 1 with the locked robot's constants of that time (umv_lab/deploy/contract.py, V1_DEFAULTS).
FORMAT_VERSION = 2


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


def motor_constants(env: Any) -> dict[str, Any]:
    """The actuator model's constants: drive groups, the linkage ``L (G, A)`` over ``joints``, the battery."""
    act = env.sim.actuator
    return {
        "joints": list(act.joint_names),
        "groups": [
            {
                "name": g.name,
                "count": int(g.count),
                "gear_ratio": float(g.gear_ratio),
                "torque_constant": float(g.motor.torque_constant),
                "resistance": float(g.motor.resistance),
                "current_limit": float(g.motor.current_limit),
            }
            for g in act.groups
        ],
        "linkage": act.linkage.cpu().double().tolist(),
        "battery": {
            "open_circuit_voltage": float(act.battery.open_circuit_voltage),
            "source_resistance": float(act.battery.source_resistance),
            "base_load": float(act.battery.base_load),
        },
    }


def joint_limits(cfg: dict[str, Any]) -> dict[str, list[float | None]]:
    """``{joint: [lower, upper]}`` of every limited joint of the robot version (rad)."""
    from umv_lab.robot import params as robot_params

    out = {}
    for name, jp in robot_params.joint_params(cfg["sim"].get("robot_version", "locked")).items():
        if np.isfinite(jp.lower) and np.isfinite(jp.upper):
            out[name] = [float(jp.lower), float(jp.upper)]
    return out


def termination_terms(env: Any) -> list[dict[str, Any]]:
    """Termination terms as configured: ``name``, ``func``, ``params``, ``time_out``, ``enabled``."""
    tm = env.termination_manager
    return [
        {
            "name": t.name,
            "func": t.func_name,
            "params": dict(t.params),
            "time_out": bool(t.settings["time_out"]),
            "enabled": bool(tm.enabled[t.name]),
        }
        for t in tm.terms
    ]


def reset_events(env: Any) -> list[dict[str, Any]]:
    """Event terms applied at reset (initial state and physics randomisation): ``name``, ``func``, ``params``."""
    return [{"name": t.name, "func": t.func_name, "params": dict(t.params)} for t in env.event_manager.by_mode["reset"]]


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
        "motor": motor_constants(env),
        "joint_limits": joint_limits(cfg),
        "terminations": termination_terms(env),
        "reset_events": reset_events(env),
        "sim": {
            "physics_dt": float(env.physics_dt),
            "solver_iterations": int(env.sim.cfg.solver_iterations),
            "ls_iterations": int(env.sim.cfg.ls_iterations),
            "ground_friction": float(env.sim.cfg.ground_friction),
            **SOLVER_OPTIONS,
        },
        "package_version": umv_lab.__version__,
        "git_revision": git_revision(),
        "export_time": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
