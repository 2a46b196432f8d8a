"""Many robots in plain MuJoCo at once: a batched motor model and N worlds of one compiled model.

The deploy runtime (:mod:`umv_lab.deploy.runtime`) drives one robot; the orchestrator runs many. Everything
that is arithmetic is vectorised over the robots here (the motor law, the state conversions); only what
MuJoCo does per ``MjData`` (``mj_step``, its contact list) loops over the worlds, because each world is its own
``MjData``. numpy and the ``mujoco`` bindings only, like the rest of ``umv_lab.deploy``.

:class:`BatchedMotorModel` is :class:`~umv_lab.deploy.motor.MotorModel`'s law for ``(N, A)`` arrays, with
per-robot PD gains (the orchestrator gives each robot the gains of the policy it runs).
:class:`MujocoBatch` holds N worlds of one model (the same boxes in each): batched state out, per-robot
placement in, torques applied every physics substep, and the peak contact force of a few bodies per step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from umv_lab.deploy.motor import BISECTION_STEPS, MotorConstants
from umv_lab.deploy.mujoco_model import MujocoWorld


class BatchedMotorModel(MotorConstants):
    """The actuator law of ``motor.py`` for N robots: ``torques`` of ``(N, A)`` states with ``(N, A)`` gains."""

    def __init__(self, motor: dict[str, Any], num_envs: int) -> None:
        super().__init__(motor)
        n, a, g = num_envs, len(self.joints), len(self.group_names)
        self.kp = np.zeros((n, a))
        self.kd = np.zeros((n, a))
        self.bus_voltage = np.full(n, self.v_oc)
        self.current = np.zeros((n, g))
        self.motor_speed = np.zeros((n, g))
        self.electrical_power = np.zeros(n)
        self.tau_cmd = np.zeros((n, a))

    def _power(
        self, i_cmd: np.ndarray, omega: np.ndarray, volt: np.ndarray, scale: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        motoring = i_cmd * omega > 0.0
        headroom = np.minimum(np.maximum((volt[:, None] - self.kt * np.abs(omega)) / self.res, 0.0), self.i_max)
        cap = np.where(motoring, headroom * scale[:, None], self.i_max)
        i = np.minimum(np.maximum(i_cmd, -cap), cap)
        return self.base_load + np.sum(self.count * (i * self.kt * omega + self.res * i * i), axis=1), i

    def torques(self, q: np.ndarray, qd: np.ndarray, q_des: np.ndarray, qd_des: np.ndarray) -> np.ndarray:
        """Joint torques ``(N, A)`` for positions, velocities and setpoints ``(N, A)`` in ``joints`` order."""
        tau_cmd = self.kp * (q_des - q) + self.kd * (qd_des - qd)
        omega = self.gear * (qd @ self.linkage.T)
        i_cmd = (tau_cmd @ self.torque_map.T) / (self.count * self.kt * self.gear)
        n = q.shape[0]
        ones = np.ones(n)
        lo = np.full(n, 0.5 * self.v_oc)

        def h(volt: np.ndarray, s: np.ndarray) -> np.ndarray:
            return volt - self.v_oc + self.r_source * self._power(i_cmd, omega, volt, s)[0] / volt

        overloaded = h(lo, ones) > 0.0  # beyond the battery's largest power: scale the motoring currents down
        s_lo, s_hi = np.zeros(n), np.ones(n)
        v_lo, v_hi = lo.copy(), np.full(n, 1.5 * self.v_oc)
        for _ in range(BISECTION_STEPS if overloaded.any() else 0):  # rare: skipped when no robot needs it
            s_mid = 0.5 * (s_lo + s_hi)
            above = h(lo, s_mid) > 0.0
            s_hi, s_lo = np.where(above, s_mid, s_hi), np.where(above, s_lo, s_mid)
        for _ in range(BISECTION_STEPS):
            v_mid = 0.5 * (v_lo + v_hi)
            above = h(v_mid, ones) > 0.0
            v_hi, v_lo = np.where(above, v_mid, v_hi), np.where(above, v_lo, v_mid)
        volt = np.where(overloaded, lo, v_lo)
        scale = np.where(overloaded, s_lo, 1.0)
        power, current = self._power(i_cmd, omega, volt, scale)
        self.bus_voltage, self.current, self.electrical_power = volt, current, power
        self.motor_speed, self.tau_cmd = omega, tau_cmd
        return (self.count * self.kt * self.gear * current) @ self.linkage


@dataclass
class BatchState:
    """The robots' states in training conventions, ``(N, ...)`` arrays (see ``mujoco_model.py``)."""

    root_pos: np.ndarray  # (N, 3) bike frame origin (rear axle)
    root_quat: np.ndarray  # (N, 4) xyzw
    lin_vel_w: np.ndarray  # (N, 3) bike COM velocity, world frame
    ang_vel_w: np.ndarray  # (N, 3) world frame
    joint_pos: np.ndarray  # (N, J) in ``joint_names`` order
    joint_vel: np.ndarray  # (N, J)
    body_pos: np.ndarray  # (N, B, 3) in ``body_names`` order
    body_quat: np.ndarray  # (N, B, 4) xyzw


class MujocoBatch:
    """N MuJoCo worlds of one model; ``step(q_des, qd_des)`` runs ``substeps`` physics steps under the motors."""

    def __init__(self, model: mujoco.MjModel, num_envs: int, motor: dict[str, Any], contact_bodies: tuple[str, ...]):
        self.model = model
        self.num_envs = num_envs
        self.worlds = [MujocoWorld(model) for _ in range(num_envs)]
        w0 = self.worlds[0]
        self.joint_names = w0.joint_names
        self.body_names = w0.body_names
        self.spawn_height = w0.spawn_height
        self.motor = BatchedMotorModel(motor, num_envs)
        self.motor_joints = self.motor.joints
        missing = [j for j in self.motor_joints if j not in w0.qpos_adr]
        if missing:
            raise ValueError(f"motor joints {missing} are not in the MuJoCo model ({', '.join(self.joint_names)})")
        self._mq, self._mv = w0.joint_columns(self.motor_joints)
        self._jq, self._jv = w0.joint_columns(self.joint_names)
        self._rq, self._rv = w0._root_q, w0._root_v
        self._com_local = w0._com_local
        self.contact_bodies = tuple(b for b in contact_bodies if b in self.body_names)
        self.peak_contact = np.zeros((num_envs, len(self.contact_bodies)))
        self.torque = np.zeros((num_envs, len(self.motor_joints)))
        self.peak_electrical_power = np.zeros(num_envs)
        self.peak_bus_current = np.zeros(num_envs)
        self.min_bus_voltage = np.full(num_envs, self.motor.v_oc)

    # ------------------------------------------------------------------------------------------- state
    def _stack(self, attr: str) -> np.ndarray:
        return np.stack([getattr(w.data, attr) for w in self.worlds])

    def state(self) -> BatchState:
        """Every robot's state now (one gather per MuJoCo array, the conversions vectorised)."""
        qpos, qvel = self._stack("qpos"), self._stack("qvel")
        rq, rv = self._rq, self._rv
        wxyz = qpos[:, rq + 3 : rq + 7]
        quat = np.concatenate((wxyz[:, 1:], wxyz[:, :1]), axis=1)
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        rot = quat_to_matrix(quat)
        ang_w = np.einsum("nij,nj->ni", rot, qvel[:, rv + 3 : rv + 6])
        lin_w = qvel[:, rv : rv + 3] + np.cross(ang_w, rot @ self._com_local)
        xquat = self._stack("xquat")[:, 1:]
        return BatchState(
            root_pos=qpos[:, rq : rq + 3].copy(),
            root_quat=quat,
            lin_vel_w=lin_w,
            ang_vel_w=ang_w,
            joint_pos=qpos[:, self._jq],
            joint_vel=qvel[:, self._jv],
            body_pos=self._stack("xpos")[:, 1:],
            body_quat=np.concatenate((xquat[..., 1:], xquat[..., :1]), axis=-1),
        )

    def place(
        self,
        env_mask: np.ndarray,
        root_pos: np.ndarray,
        root_quat: np.ndarray,
        lin_vel_w: np.ndarray | None = None,
        ang_vel_w: np.ndarray | None = None,
        joint_pos: np.ndarray | None = None,
    ) -> None:
        """Put the masked robots in the given states (``(N, ...)`` arrays; rows of other robots are ignored;
        ``joint_pos (N, J)`` in ``joint_names`` order)."""
        n = self.num_envs
        lin = np.zeros((n, 3)) if lin_vel_w is None else lin_vel_w
        ang = np.zeros((n, 3)) if ang_vel_w is None else ang_vel_w
        for i in np.flatnonzero(env_mask):  # a reset, not the step: one MjData each
            joints = None if joint_pos is None else dict(zip(self.joint_names, joint_pos[i].tolist()))
            self.worlds[i].set_state(root_pos[i], root_quat[i], lin[i], ang[i], joint_pos=joints)
        self.peak_contact[env_mask] = 0.0
        self.torque[env_mask] = 0.0

    # -------------------------------------------------------------------------------------------- step
    def step(self, q_des: np.ndarray, qd_des: np.ndarray, substeps: int) -> None:
        """``substeps`` physics steps, the motor torques recomputed before each from every robot's joints."""
        peak = np.zeros_like(self.peak_contact)
        self.peak_electrical_power[:] = -math.inf
        self.peak_bus_current[:] = -math.inf
        self.min_bus_voltage[:] = math.inf
        for _ in range(substeps):
            qpos, qvel = self._stack("qpos"), self._stack("qvel")
            tau = self.motor.torques(qpos[:, self._mq], qvel[:, self._mv], q_des, qd_des)
            for i, w in enumerate(self.worlds):  # MuJoCo steps one MjData at a time
                w.data.qfrc_applied[:] = 0.0
                w.data.qfrc_applied[self._mv] = tau[i]
                mujoco.mj_step(self.model, w.data)
                if self.contact_bodies:
                    peak[i] = np.maximum(peak[i], w.contact_forces(self.contact_bodies))
            self.peak_electrical_power = np.maximum(self.peak_electrical_power, self.motor.electrical_power)
            self.peak_bus_current = np.maximum(
                self.peak_bus_current, self.motor.electrical_power / self.motor.bus_voltage
            )
            self.min_bus_voltage = np.minimum(self.min_bus_voltage, self.motor.bus_voltage)
        self.torque = tau
        self.peak_contact = peak

    def finite(self) -> np.ndarray:
        """``(N,)``: the robot's MuJoCo state is finite."""
        return np.array([bool(np.isfinite(w.data.qpos).all() and np.isfinite(w.data.qvel).all()) for w in self.worlds])


def quat_to_matrix(q_xyzw: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(N, 3, 3)`` of unit quaternions ``(N, 4)`` (x, y, z, w)."""
    x, y, z, w = (q_xyzw[:, k] for k in range(4))
    return np.stack(
        (
            np.stack((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)), -1),
            np.stack((2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)), -1),
            np.stack((2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)), -1),
        ),
        axis=1,
    )
