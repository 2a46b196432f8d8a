"""Observation terms of the metadata built from one robot's state, as ``umv_lab/mdp`` computes them in training.

Each known ``func`` (:data:`TERMS`) has a builder that checks the term's parameters and dim against the
metadata and returns a callable ``(ObsInputs) -> (dim,)`` array. :func:`build_observation` checks the whole
list (unknown func, wrong dim, a term missing from the input vector: one :class:`ContractError` each,
naming the term) and returns an :class:`Observation` that fills the raw ``obs`` vector: each term, then
(noise, if switched on) clip and scale, as the training's observation manager does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from umv_lab.deploy.contract import Contract, ContractError
from umv_lab.deploy.quat import quat_rotate_inverse, yaw_from_quat


@dataclass
class RobotState:
    """The state a term reads: bike pose (xyzw), COM velocity and angular velocity (world), joints by name."""

    root_pos: np.ndarray
    root_quat: np.ndarray
    lin_vel_w: np.ndarray
    ang_vel_w: np.ndarray
    joint_pos: dict[str, float]
    joint_vel: dict[str, float]

    @property
    def lin_vel_b(self) -> np.ndarray:
        return quat_rotate_inverse(self.root_quat, self.lin_vel_w)

    @property
    def ang_vel_b(self) -> np.ndarray:
        return quat_rotate_inverse(self.root_quat, self.ang_vel_w)

    @property
    def projected_gravity(self) -> np.ndarray:
        return quat_rotate_inverse(self.root_quat, np.array([0.0, 0.0, -1.0]))


@dataclass
class ObsInputs:
    """Everything the terms read at one policy step.

    ``state``: what the policy's estimator reports (the true state unless a perturbation changes it);
    ``last_action`` the previous raw action ``(A,)``; ``commands`` by name; ``boxes`` ``(K, 7)`` obstacle
    centre xyz, half extents xyz and yaw; ``spawn_height`` the bike root's height on flat ground [m].
    """

    state: RobotState
    last_action: np.ndarray
    commands: dict[str, np.ndarray]
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))
    spawn_height: float = 0.15
    height_map_offset: np.ndarray = field(default_factory=lambda: np.zeros(2))  # state-estimation drift [m]


Builder = Callable[[ObsInputs], np.ndarray]


def terrain_height(points_xy: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Height ``(P,)`` of ground (0) and box tops under world points ``(P, 2)``, as ``sim/obstacles.height_at``."""
    if len(boxes) == 0:
        return np.zeros(len(points_xy))
    d = points_xy[:, None, :] - boxes[None, :, :2]
    c, s = np.cos(boxes[:, 6]), np.sin(boxes[:, 6])
    local_x = c * d[..., 0] + s * d[..., 1]
    local_y = -s * d[..., 0] + c * d[..., 1]
    inside = (np.abs(local_x) <= boxes[:, 3]) & (np.abs(local_y) <= boxes[:, 4])
    top = boxes[:, 2] + boxes[:, 5]
    return np.where(inside, top, 0.0).max(axis=1).clip(min=0.0)


def grid_points(size: list, resolution: float, offset: list) -> np.ndarray:
    """Heading-frame points ``(P, 2)``, x-major, both edges included (``umv_lab.mdp.waypoint.grid_points``)."""
    nx = round(size[0] / resolution) + 1
    ny = round(size[1] / resolution) + 1
    xs = np.linspace(-size[0] / 2, size[0] / 2, nx, dtype=np.float32).astype(np.float64) + offset[0]
    ys = np.linspace(-size[1] / 2, size[1] / 2, ny, dtype=np.float32).astype(np.float64) + offset[1]
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.stack((gx.reshape(-1), gy.reshape(-1)), 1)


class HeightMap:
    """``height_map``: terrain minus the wheel-contact height on a yaw-aligned grid, per-episode bias/drift."""

    def __init__(self, size: list, resolution: float, offset: list, bias: list | None, drift: list | None) -> None:
        self.points = grid_points(size, resolution, offset)
        self.bias_range, self.drift_range = bias, drift
        self.bias, self.drift = 0.0, np.zeros(2)

    def reset(self, rng: np.random.Generator, noise: bool) -> None:
        """Draw the episode's bias and drift (Table S8(E)) when training noise is on, else none."""
        self.bias = float(rng.uniform(*self.bias_range)) if noise and self.bias_range else 0.0
        self.drift = rng.uniform(*self.drift_range, size=2) if noise and self.drift_range else np.zeros(2)

    def __call__(self, x: ObsInputs) -> np.ndarray:
        st = x.state
        yaw = yaw_from_quat(st.root_quat)
        c, s = np.cos(yaw), np.sin(yaw)
        p = self.points
        pts = np.stack((c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]), 1)
        pts = pts + st.root_pos[:2] + self.drift + x.height_map_offset
        return terrain_height(pts, x.boxes) - (st.root_pos[2] - x.spawn_height) + self.bias


def _joint(name: str, params: dict[str, Any], contract: Contract, joints: tuple[str, ...]) -> str:
    joint = params.get("joint")
    if joint not in joints:
        raise ContractError(
            f"observation term '{name}': joint {joint!r} is not a joint of the robot model ({', '.join(joints)})"
        )
    return joint


def _no_params(name: str, func: str, params: dict[str, Any], allowed: tuple[str, ...] = ()) -> None:
    extra = sorted(set(params) - set(allowed))
    if extra:
        raise ContractError(f"observation term '{name}' ({func}): unknown parameters {', '.join(extra)}")


def _make(term: dict[str, Any], contract: Contract, joints: tuple[str, ...]) -> tuple[int, Builder]:
    """``(dim, builder)`` of one metadata term; ContractError if its func or parameters are unknown."""
    name, func, params = term["name"], term["func"], dict(term.get("params") or {})
    if func in ("base_ang_vel", "base_lin_vel", "projected_gravity"):
        _no_params(name, func, params)
        attr = {"base_ang_vel": "ang_vel_b", "base_lin_vel": "lin_vel_b", "projected_gravity": "projected_gravity"}
        key = attr[func]
        return 3, lambda x: getattr(x.state, key)
    if func in ("joint_pos", "joint_vel"):
        _no_params(name, func, params, ("joint",))
        joint = _joint(name, params, contract, joints)
        if func == "joint_pos":
            return 1, lambda x: np.array([x.state.joint_pos[joint]])
        return 1, lambda x: np.array([x.state.joint_vel[joint]])
    if func == "last_action":
        _no_params(name, func, params)
        return int(contract["action_dim"]), lambda x: x.last_action
    if func == "generated_command":
        _no_params(name, func, params, ("command",))
        cmd = contract.command(params.get("command"))
        key = cmd["name"]
        return int(cmd["dim"]), lambda x: x.commands[key]
    if func == "base_height":
        _no_params(name, func, params)
        return 1, lambda x: x.state.root_pos[2:3]
    if func == "height_map":
        _no_params(name, func, params, ("size", "resolution", "offset", "bias", "drift"))
        hm = HeightMap(
            params.get("size", [1.5, 0.6]),
            params.get("resolution", 0.1),
            params.get("offset", [0.5, 0.0]),
            params.get("bias"),
            params.get("drift"),
        )
        builder: Any = hm
        return len(hm.points), builder
    known = ", ".join(sorted(KNOWN_FUNCS))
    raise ContractError(f"observation term '{name}': func '{func}' is not known to the deploy runtime; known: {known}")


KNOWN_FUNCS = (
    "base_ang_vel",
    "base_lin_vel",
    "projected_gravity",
    "joint_pos",
    "joint_vel",
    "last_action",
    "generated_command",
    "base_height",
    "height_map",
)


@dataclass
class _Term:
    name: str
    start: int
    end: int
    build: Builder
    noise: dict[str, Any] | None
    clip: list | None
    scale: Any


class Observation:
    """Fills the raw observation vector of a policy from :class:`ObsInputs`."""

    def __init__(self, terms: list[_Term], obs_dim: int) -> None:
        self.terms = terms
        self.obs_dim = obs_dim
        self.noise = False

    def reset(self, rng: np.random.Generator) -> None:
        """Start an episode: stateful terms (height maps) draw their per-episode noise if noise is on."""
        for t in self.terms:
            if hasattr(t.build, "reset"):
                t.build.reset(rng, self.noise)

    def __call__(self, x: ObsInputs, rng: np.random.Generator | None = None) -> np.ndarray:
        """The raw observation ``(obs_dim,)`` float32; training noise is added when ``self.noise``."""
        out = np.zeros(self.obs_dim, dtype=np.float64)
        for t in self.terms:
            v = np.asarray(t.build(x), dtype=np.float64).reshape(-1)
            if v.shape[0] != t.end - t.start:
                raise ContractError(f"observation term '{t.name}' gave {v.shape[0]} values, expected {t.end - t.start}")
            if self.noise and t.noise and rng is not None:
                v = v + _noise(t.noise, v.shape[0], rng)
            if t.clip is not None:
                v = np.clip(v, t.clip[0], t.clip[1])
            if t.scale is not None:
                v = v * np.asarray(t.scale, dtype=np.float64)
            out[t.start : t.end] = v
        return out.astype(np.float32)


def _noise(spec: dict[str, Any], n: int, rng: np.random.Generator) -> np.ndarray:
    if spec.get("type") == "gaussian":
        return spec.get("mean", 0.0) + spec.get("std", 0.0) * rng.standard_normal(n)
    if spec.get("type") == "uniform":
        return rng.uniform(spec["low"], spec["high"], size=n)
    raise ContractError(f"observation noise type {spec.get('type')!r} is not known; known: gaussian, uniform")


def build_observation(contract: Contract, joints: tuple[str, ...], input_dim: int | None = None) -> Observation:
    """Check the metadata's observation terms against the runtime and the policy's input; build them.

    ``joints``: the joints of the MuJoCo model; ``input_dim``: the ONNX input's width (None: not checked).
    """
    path = contract.path
    declared = int(contract["obs_dim"])
    if input_dim is not None and input_dim != declared:
        raise ContractError(f"{path}: obs_dim {declared} in the metadata, but the policy's input has {input_dim}")
    terms, covered = [], np.zeros(declared, dtype=int)
    for term in contract["observation_terms"]:
        name = term.get("name", "?")
        dim, build = _make(term, contract, joints)
        start, end = (int(v) for v in term["slice"])
        if int(term["dim"]) != dim:
            raise ContractError(
                f"observation term '{name}' ({term['func']}): dim {term['dim']} in the metadata, "
                f"but the runtime builds {dim} values"
            )
        if end - start != dim or start < 0 or end > declared:
            raise ContractError(f"observation term '{name}': slice [{start}, {end}) does not hold its {dim} values")
        covered[start:end] += 1
        terms.append(_Term(name, start, end, build, term.get("training_noise"), term.get("clip"), term.get("scale")))
    if (covered > 1).any():
        i = int(np.flatnonzero(covered > 1)[0])
        raise ContractError(f"{path}: observation terms overlap at obs[{i}]")
    if (covered == 0).any():
        gap = np.flatnonzero(covered == 0)
        raise ContractError(
            f"{path}: obs[{gap[0]}:{gap[-1] + 1}] of the policy's {declared} inputs has no observation term "
            "(a term is missing from the metadata)"
        )
    return Observation(terms, declared)
