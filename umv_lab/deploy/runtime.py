"""One robot in plain MuJoCo under an exported policy: observe, act, run the motors at the physics rate.

A policy step, as in training (``ManagerBasedRlEnv.step``): build the raw observation from the state the
estimator reports, run the ONNX policy, turn its action into setpoints with the metadata's scales and
offsets, then ``decimation`` physics substeps, each computing the motor torques (``motor.MotorModel``)
from the current joint state and writing them to ``qfrc_applied`` before ``mj_step``; finally the
terminations of the metadata, on the true state.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.deploy.contract import Contract, ContractError, load_contract
from umv_lab.deploy.motor import MotorModel
from umv_lab.deploy.mujoco_model import MujocoWorld, build_model, mjcf_path
from umv_lab.deploy.observations import (
    ObsInputs,
    RobotState,
    build_observation,
    terrain_height,
)
from umv_lab.deploy.perturbations import PERTURBATIONS, Perturbation, with_physics_rate
from umv_lab.deploy.quat import quat_from_euler_xyz, quat_rotate, quat_rotate_inverse
from umv_lab.export.onnx_policy import OnnxPolicy

TERMINATION_FUNCS = ("time_out", "joint_pos_limit", "joint_vel_limit", "body_contact", "base_ang_vel_limit")


@dataclass
class StepInfo:
    """What one policy step did: the raw action, the setpoints applied, the terminations that fired."""

    action: np.ndarray
    setpoints: np.ndarray
    terminated: bool
    terms: list[str] = field(default_factory=list)


class Runtime:
    """An exported policy driving one MuJoCo world; ``commands[name]`` holds each command's value."""

    def __init__(
        self,
        policy: str | Path | Contract,
        boxes: np.ndarray | None = None,
        perturbation: Perturbation | None = None,
        mjcf: str | Path | None = None,
    ) -> None:
        self.contract = policy if isinstance(policy, Contract) else load_contract(policy)
        c = self.contract
        self.policy = OnnxPolicy(c.path, single_thread=True)
        self.perturbation = perturbation or PERTURBATIONS["nominal"]
        self.boxes = np.zeros((0, 7)) if boxes is None else np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
        self.mjcf = Path(mjcf) if mjcf else mjcf_path(*c.robot)
        self.policy_dt = float(c["physics_dt"]) * int(c["decimation"])
        self.substeps = int(c["decimation"]) * self.perturbation.physics_rate_factor
        model = build_model(self.mjcf, self.boxes, with_physics_rate(self.perturbation, float(c["physics_dt"])))
        self.world = MujocoWorld(model)
        self.observation = build_observation(c, self.world.joint_names, self.policy.input_dim)
        self.observation.noise = self.perturbation.obs_noise
        # actions -> setpoints (action order), and the motor model's joints (possibly more, in their order)
        self.action_joints = list(c["joint_names"])
        self.scales = np.asarray(c["action_scales"], dtype=np.float64)
        self.offsets = np.asarray(c["action_offsets"], dtype=np.float64)
        self.is_velocity = np.array([k == "velocity" for k in c["setpoint_kind"]])
        motor = c["motor"]
        self.motor_joints = list(motor["joints"])
        missing = [j for j in self.motor_joints if j not in self.world.qpos_adr]
        if missing:
            raise ContractError(f"{c.path}: motor joints {missing} are not in the MuJoCo model {self.mjcf.name}")
        self._q_idx, self._v_idx = self.world.joint_columns(self.motor_joints)
        self._to_motor = np.array([self.motor_joints.index(j) for j in self.action_joints])
        gains = c["pd_gains"]
        kp = np.array([gains.get(j, {}).get("kp", 0.0) for j in self.motor_joints])
        kd = np.array([gains.get(j, {}).get("kd", 0.0) for j in self.motor_joints])
        self.motor = MotorModel(motor, kp, kd)
        self.terminations = self._terminations()
        self.commands = {cmd["name"]: np.zeros(int(cmd["dim"])) for cmd in c["commands"]}
        self.last_action = np.zeros(int(c["action_dim"]))
        self.setpoints = np.zeros(len(self.action_joints))
        self.torque = np.zeros(len(self.motor_joints))
        self.peak_contact: dict[str, float] = {}
        self._pending: deque[np.ndarray] = deque()
        self.time = 0.0
        self.rng = np.random.default_rng(0)
        self._mocap_pos = np.zeros(3)
        self._mocap_time = -math.inf
        self._map_offset = np.zeros(2)
        self._front_axle = self._front_axle_offset()
        m = self.world.model
        self._nominal = (m.body_mass.copy(), m.body_inertia.copy(), m.geom_friction.copy())

    # -------------------------------------------------------------------------------- terminations
    def _terminations(self) -> list[tuple[str, str, dict[str, Any]]]:
        out = []
        limits = self.contract["joint_limits"]
        for t in self.contract["terminations"]:
            if not t.get("enabled", True) or t.get("time_out"):
                continue
            func, params = t["func"], dict(t.get("params") or {})
            if func not in TERMINATION_FUNCS:
                raise ContractError(
                    f"termination term '{t['name']}': func '{func}' is not known to the deploy runtime; "
                    f"known: {', '.join(TERMINATION_FUNCS)}"
                )
            if func == "joint_pos_limit" and params.get("joint") not in limits:
                raise ContractError(f"termination term '{t['name']}': no joint_limits for {params.get('joint')!r}")
            out.append((t["name"], func, params))
        return out

    def _terminated(self, st: RobotState) -> list[str]:
        fired = []
        limits, vel = self.contract["joint_limits"], self.contract.get("motor_limits", {})
        for name, func, p in self.terminations:
            if func == "joint_pos_limit":
                lo, hi = limits[p["joint"]]
                q, m = st.joint_pos[p["joint"]], float(p.get("margin", 0.0))
                hit = q < lo - m or q > hi + m
            elif func == "joint_vel_limit":
                limit = p.get("limit") or vel[p["joint"]]["velocity_limit"]
                hit = abs(st.joint_vel[p["joint"]]) > limit
            elif func == "body_contact":
                hit = any(self.peak_contact.get(b, 0.0) > float(p.get("threshold", 1.0)) for b in p["bodies"])
            elif func == "base_ang_vel_limit":
                hit = float(np.linalg.norm(st.ang_vel_w)) > float(p.get("limit", 10.0))
            else:
                hit = False
            if hit:
                fired.append(name)
        return fired

    def _contact_bodies(self) -> tuple[str, ...]:
        return tuple(sorted({b for _, f, p in self.terminations if f == "body_contact" for b in p["bodies"]}))

    # ---------------------------------------------------------------------------------------- reset
    def _front_axle_offset(self) -> np.ndarray:
        w = self.world
        w.set_state(np.array([0.0, 0.0, w.spawn_height]), np.array([0.0, 0.0, 0.0, 1.0]))
        front = w.model.body("front_wheel").id
        return (w.data.xpos[front] - w.data.xpos[w.root_body])[:2].copy()

    def reset(self, rng: np.random.Generator | None = None) -> None:
        """A new episode: the initial state of the metadata's ``reset_robot_state`` event, drawn from ``rng``."""
        if rng is not None:
            self.rng = rng
        params: dict[str, Any] = {}
        for ev in self.contract.get("reset_events") or []:
            if ev["func"] == "reset_robot_state":
                params = ev.get("params") or {}

        def draw(key: str) -> float:
            rng_ = params.get(key)
            return float(self.rng.uniform(*rng_)) if rng_ else 0.0

        dx, dy, dz, roll, pitch, yaw, vx = (draw(k) for k in ("x", "y", "z", "roll", "pitch", "yaw", "lin_vel_x"))
        joints = {j: float(self.rng.uniform(*r)) for j, r in (params.get("joint_pos") or {}).items()}
        if self.perturbation.randomize:
            self.randomize_physics()
        self.place(np.array([dx, dy]), yaw, dz, roll, pitch, vx, joints)

    def randomize_physics(self) -> None:
        """The metadata's reset randomisation: robot friction ``U(range)``, each link's mass and inertia scaled."""
        m = self.world.model
        mass, inertia, friction = self._nominal
        m.body_mass[:], m.body_inertia[:], m.geom_friction[:] = mass, inertia, friction
        robot_geoms = m.geom_bodyid > 0
        for ev in self.contract.get("reset_events") or []:
            p = ev.get("params") or {}
            if ev["func"] == "randomize_friction":
                m.geom_friction[robot_geoms, 0] = self.rng.uniform(*p["range"])
            elif ev["func"] == "randomize_mass":
                scale = self.rng.uniform(*p["scale"], size=m.nbody - 1)
                m.body_mass[1:] = mass[1:] * scale
                m.body_inertia[1:] = inertia[1:] * scale[:, None]

    def place(
        self,
        xy: np.ndarray,
        yaw: float,
        z_offset: float = 0.0,
        roll: float = 0.0,
        pitch: float = 0.0,
        lin_vel_x: float = 0.0,
        joint_pos: dict[str, float] | None = None,
    ) -> None:
        """Put the rear axle at ``xy`` heading ``yaw``, wheels on the terrain under both axles (``place_robot``)."""
        c, s = math.cos(yaw), math.sin(yaw)
        fx, fy = self._front_axle
        front = xy + np.array([c * fx - s * fy, s * fx + c * fy])
        ground = float(terrain_height(np.stack((xy, front)), self.boxes).max())
        quat = quat_from_euler_xyz(roll, pitch, yaw)
        pos = np.array([xy[0], xy[1], ground + self.world.spawn_height + z_offset])
        self.world.set_state(
            pos, quat, lin_vel_w=quat_rotate(quat, np.array([lin_vel_x, 0.0, 0.0])), joint_pos=joint_pos
        )
        self.last_action[:] = 0.0
        self.setpoints[:] = 0.0
        self._pending.clear()
        self.peak_contact = {}
        self.observation.reset(self.rng)
        self._mocap_time = -math.inf
        self._map_offset = np.zeros(2)

    # ------------------------------------------------------------------------------------- observe
    def estimated_state(self) -> RobotState:
        """The state the policy sees: the true one through this runtime's state-estimation perturbations."""
        st = self.world.state()
        p = self.perturbation
        if p.mocap_hz:
            if self.time - self._mocap_time >= 1.0 / p.mocap_hz - 1e-9:
                self._mocap_pos, self._mocap_time = st.root_pos.copy(), self.time
            st.root_pos = self._mocap_pos.copy()
        if p.gyro_limit is not None:
            w_b = np.clip(quat_rotate_inverse(st.root_quat, st.ang_vel_w), -p.gyro_limit, p.gyro_limit)
            st.ang_vel_w = quat_rotate(st.root_quat, w_b)
        return st

    def observe(self) -> np.ndarray:
        """The raw observation vector of this step."""
        x = ObsInputs(
            state=self.estimated_state(),
            last_action=self.last_action,
            commands=self.commands,
            boxes=self.boxes,
            spawn_height=self.world.spawn_height,
            height_map_offset=self._map_offset,
        )
        return self.observation(x, self.rng)

    # ---------------------------------------------------------------------------------------- step
    def step(self) -> StepInfo:
        """One policy step: observe, act, ``substeps`` physics steps under the motor model, terminations."""
        import mujoco

        action = self.policy.actions(self.observe()[None])[0]
        self.last_action = action
        setpoints = action * self.scales + self.offsets
        self._pending.append(setpoints)
        while len(self._pending) > self.perturbation.latency_steps + 1:
            self._pending.popleft()
        applied = self._pending[0] if len(self._pending) > self.perturbation.latency_steps else np.zeros_like(setpoints)
        self.setpoints = applied
        n = len(self.motor_joints)
        q_des, qd_des = np.zeros(n), np.zeros(n)
        q_des[self._to_motor] = np.where(self.is_velocity, 0.0, applied)
        qd_des[self._to_motor] = np.where(self.is_velocity, applied, 0.0)
        m, d = self.world.model, self.world.data
        bodies = self._contact_bodies()
        peak = np.zeros(len(bodies))
        for _ in range(self.substeps):
            tau = self.motor.torques(d.qpos[self._q_idx], d.qvel[self._v_idx], q_des, qd_des)
            d.qfrc_applied[:] = 0.0
            d.qfrc_applied[self._v_idx] = tau
            mujoco.mj_step(m, d)
            if bodies:
                peak = np.maximum(peak, self.world.contact_forces(bodies))
        self.torque = tau
        self.peak_contact = dict(zip(bodies, peak.tolist()))
        self.time += self.policy_dt
        if self.perturbation.height_map_drift:
            sigma = self.perturbation.height_map_drift * math.sqrt(self.policy_dt)
            self._map_offset = self._map_offset + sigma * self.rng.standard_normal(2)
        fired = self._terminated(self.world.state())
        return StepInfo(action=action, setpoints=applied, terminated=bool(fired), terms=fired)
