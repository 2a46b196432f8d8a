"""A policy's raw observation for all robots at once, rebuilt from its metadata's observation terms.

The terms of ``umv_lab/deploy/observations.py`` (what the deploy runtime builds for one robot), vectorised over
the robots, plus ``guideline_position`` (the bike's root in the guideline's anchor frame: the guided-tracking
policies, hop and three-point turn, read it; the anchor is the robot's pose when the orchestrator fires the
stunt trigger). Noise is off, as at deployment. Each term is checked against the metadata (func, parameters,
dim, slice) when the policy is loaded: an unknown func is one :class:`ContractError` naming the known ones.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from umv_lab.deploy.contract import Contract, ContractError
from umv_lab.deploy.observations import grid_points, terrain_height
from umv_lab.orchestrator.state import Frame


@dataclass
class ObsInputs:
    """What the terms read for all robots: the frame, each robot's previous raw action of this policy
    ``(N, A)``, the command values ``{name: (N, dim)}``, and the guideline anchors ``{command: (pos (N, 3),
    yaw (N,))}``."""

    frame: Frame
    last_action: np.ndarray
    commands: dict[str, np.ndarray]
    anchors: dict[str, tuple[np.ndarray, np.ndarray]]


Term = Callable[[ObsInputs], np.ndarray]


def _height_map(params: dict[str, Any]) -> tuple[int, Term]:
    points = grid_points(params.get("size", [1.5, 0.6]), params.get("resolution", 0.1), params.get("offset", [0.5, 0]))

    def build(x: ObsInputs) -> np.ndarray:
        f = x.frame
        c, s = np.cos(f.yaw)[:, None], np.sin(f.yaw)[:, None]
        px = c * points[:, 0] - s * points[:, 1] + f.state.root_pos[:, :1]
        py = s * points[:, 0] + c * points[:, 1] + f.state.root_pos[:, 1:2]
        flat = np.stack((px.reshape(-1), py.reshape(-1)), 1)
        heights = terrain_height(flat, f.boxes).reshape(px.shape)
        return heights - (f.state.root_pos[:, 2:3] - f.spawn_height)

    return len(points), build


def _guideline_position(command: str) -> Term:
    def build(x: ObsInputs) -> np.ndarray:
        pos, yaw = x.anchors[command]
        d = x.frame.state.root_pos[:, :2] - pos[:, :2]
        c, s = np.cos(yaw), np.sin(yaw)
        return np.stack((c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]), 1)

    return build


PARAMS: dict[str, tuple[str, ...]] = {
    "base_ang_vel": (),
    "base_lin_vel": (),
    "projected_gravity": (),
    "joint_pos": ("joint",),
    "joint_vel": ("joint",),
    "last_action": (),
    "generated_command": ("command",),
    "base_height": (),
    "height_map": ("size", "resolution", "offset", "bias", "drift"),
    "guideline_position": ("command",),
}


def _make(term: dict[str, Any], contract: Contract, joints: tuple[str, ...]) -> tuple[int, Term]:
    name, func, params = term["name"], term["func"], dict(term.get("params") or {})
    if func not in PARAMS:
        known = ", ".join(PARAMS)
        raise ContractError(
            f"observation term '{name}': func '{func}' is not known to the orchestrator; known: {known}"
        )
    extra = sorted(set(params) - set(PARAMS[func]))
    if extra:
        raise ContractError(f"observation term '{name}' ({func}): unknown parameters {', '.join(extra)}")
    if func == "base_ang_vel":
        return 3, lambda x: x.frame.ang_vel_b
    if func == "base_lin_vel":
        return 3, lambda x: x.frame.lin_vel_b
    if func == "projected_gravity":
        return 3, lambda x: x.frame.projected_gravity
    if func in ("joint_pos", "joint_vel"):
        joint = params.get("joint")
        if joint not in joints:
            raise ContractError(f"observation term '{name}': joint {joint!r} is not a joint of the robot ({joints})")
        col = joints.index(joint)
        if func == "joint_pos":
            return 1, lambda x: x.frame.state.joint_pos[:, col : col + 1]
        return 1, lambda x: x.frame.state.joint_vel[:, col : col + 1]
    if func == "last_action":
        return int(contract["action_dim"]), lambda x: x.last_action
    if func == "generated_command":
        cmd = contract.command(params.get("command"))
        key = cmd["name"]
        return int(cmd["dim"]), lambda x: x.commands[key]
    if func == "base_height":
        return 1, lambda x: x.frame.state.root_pos[:, 2:3]
    if func == "height_map":
        return _height_map(params)
    contract.command(params.get("command", "guide"))  # the anchor belongs to a command of this policy
    return 2, _guideline_position(params.get("command", "guide"))


@dataclass
class _Slot:
    name: str
    start: int
    end: int
    build: Term
    clip: list | None
    scale: Any


class BatchObservation:
    """Fills ``(N, obs_dim)`` raw observations of one policy: each term, then clip and scale (no noise)."""

    def __init__(self, contract: Contract, joints: tuple[str, ...], input_dim: int | None = None) -> None:
        declared = int(contract["obs_dim"])
        if input_dim is not None and input_dim != declared:
            raise ContractError(f"{contract.path}: obs_dim {declared} in the metadata, the policy's input {input_dim}")
        self.obs_dim = declared
        self.slots: list[_Slot] = []
        covered = np.zeros(declared, dtype=int)
        for term in contract["observation_terms"]:
            dim, build = _make(term, contract, joints)
            start, end = (int(v) for v in term["slice"])
            if int(term["dim"]) != dim or end - start != dim:
                raise ContractError(
                    f"observation term '{term['name']}' ({term['func']}): dim {term['dim']} and slice [{start}, "
                    f"{end}) in the metadata, the orchestrator builds {dim} values"
                )
            covered[start:end] += 1
            self.slots.append(_Slot(term["name"], start, end, build, term.get("clip"), term.get("scale")))
        if (covered != 1).any():
            i = int(np.flatnonzero(covered != 1)[0])
            raise ContractError(f"{contract.path}: obs[{i}] is covered by {covered[i]} observation terms, not one")
        self.command_terms = [
            (t.get("params") or {}).get("command")
            for t in contract["observation_terms"]
            if t["func"] == "guideline_position"
        ]

    def __call__(self, x: ObsInputs) -> np.ndarray:
        """The raw observations ``(N, obs_dim)`` float32 of every robot."""
        out = np.zeros((x.frame.num_envs, self.obs_dim))
        for s in self.slots:
            v = np.asarray(s.build(x), dtype=np.float64).reshape(x.frame.num_envs, -1)
            if s.clip is not None:
                v = np.clip(v, s.clip[0], s.clip[1])
            if s.scale is not None:
                v = v * np.asarray(s.scale, dtype=np.float64)
            out[:, s.start : s.end] = v
        return out.astype(np.float32)
