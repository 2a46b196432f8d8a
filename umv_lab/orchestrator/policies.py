"""A node's policy: the exported ONNX file and everything its metadata says about running it, for N robots.

On a switch the orchestrator uses what is here: the observation builder of the policy's own terms, its action
scales and offsets (raw action -> setpoint, and back to re-seed ``last_action``), its PD gains in the motor
model's joint order, and its termination terms (what counts as a failure while it runs).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.deploy.contract import Contract, ContractError, load_contract
from umv_lab.export.onnx_policy import OnnxPolicy
from umv_lab.orchestrator.observations import BatchObservation, ObsInputs
from umv_lab.orchestrator.state import Frame

# termination funcs the orchestrator evaluates (any other enabled one is named once at load and not evaluated)
TERMINATIONS = (
    "joint_pos_limit",
    "joint_vel_limit",
    "body_contact",
    "base_ang_vel_limit",
    "base_roll_limit",
    "wheel_contact_force_limit",
    "motor_effort_limit",
)


@dataclass
class NodePolicy:
    """One loaded policy (``key``: its name in the repertoire's ``policies``)."""

    key: str
    contract: Contract
    policy: OnnxPolicy
    observation: BatchObservation
    joints: list[str]  # action order
    motor_columns: np.ndarray  # (A,) column of each action joint in the motor joints
    scales: np.ndarray
    offsets: np.ndarray
    is_velocity: np.ndarray  # (A,) bool
    kp: np.ndarray  # (M,) in motor joint order (0 for a motor joint the policy does not drive)
    kd: np.ndarray
    terminations: list[tuple[str, str, dict[str, Any]]]
    skipped: list[str]  # enabled termination terms that the orchestrator does not evaluate

    @property
    def action_dim(self) -> int:
        return len(self.joints)

    def act(self, x: ObsInputs, rows: np.ndarray) -> np.ndarray:
        """Raw actions ``(rows.sum(), A)`` for the robots in ``rows``."""
        return self.policy.actions(self.observation(x)[rows])

    def reseed(self, q_des: np.ndarray, qd_des: np.ndarray) -> np.ndarray:
        """The raw actions ``(N, A)`` that give the setpoints now applied (motor order ``(N, M)``) under this policy's
        scales: its ``last_action`` on entry, continuous with what the previous policy commanded."""
        setpoint = np.where(self.is_velocity, qd_des[:, self.motor_columns], q_des[:, self.motor_columns])
        return (setpoint - self.offsets) / self.scales

    def terminated(self, frame: Frame, tau_cmd: np.ndarray) -> np.ndarray:
        """``(N, T)``: each termination term of the policy fired this step (columns: ``terminations``)."""
        n = frame.num_envs
        out = np.zeros((n, len(self.terminations)), dtype=bool)
        limits, motor = self.contract["joint_limits"], self.contract.get("motor_limits", {})
        st = frame.state
        for k, (_, func, p) in enumerate(self.terminations):
            if func == "joint_pos_limit":
                lo, hi = limits[p["joint"]]
                q, m = st.joint_pos[:, frame.joint(p["joint"])], float(p.get("margin", 0.0))
                out[:, k] = (q < lo - m) | (q > hi + m)
            elif func == "joint_vel_limit":
                limit = p.get("limit") or motor[p["joint"]]["velocity_limit"]
                out[:, k] = np.abs(st.joint_vel[:, frame.joint(p["joint"])]) > limit
            elif func == "body_contact":
                out[:, k] = np.any([frame.contact[b] > float(p.get("threshold", 1.0)) for b in p["bodies"]], axis=0)
            elif func == "base_ang_vel_limit":
                out[:, k] = np.linalg.norm(st.ang_vel_w, axis=1) > float(p.get("limit", 10.0))
            elif func == "base_roll_limit":
                out[:, k] = np.abs(frame.projected_gravity[:, 1]) > np.sin(min(float(p.get("limit", 1.0)), np.pi / 2))
            elif func == "wheel_contact_force_limit":
                limit = float(p.get("threshold", 2000.0))
                out[:, k] = (frame.contact["rear_wheel"] > limit) | (frame.contact["front_wheel"] > limit)
            elif func == "motor_effort_limit":
                stall = np.array(
                    [motor.get(j, {}).get("stall_torque", np.inf) for j in self.contract["motor"]["joints"]]
                )
                out[:, k] = np.any(np.abs(tau_cmd) > float(p.get("ratio", 1.0)) * stall + 1e-6, axis=1)
        return out


def load_policy(key: str, path: str | Path, joints: tuple[str, ...], motor_joints: tuple[str, ...]) -> NodePolicy:
    """Load ``path`` for a robot model with ``joints``, driven through the motor model's ``motor_joints``."""
    c = load_contract(path)
    policy = OnnxPolicy(c.path, single_thread=True)
    obs = BatchObservation(c, joints, policy.input_dim)
    action_joints = list(c["joint_names"])
    if tuple(c["motor"]["joints"]) != tuple(motor_joints):
        raise ContractError(
            f"{path}: its motor joints {c['motor']['joints']} differ from the repertoire robot's {list(motor_joints)}"
        )
    gains = c["pd_gains"]
    terms, skipped = [], []
    for t in c["terminations"]:
        if not t.get("enabled", True) or t.get("time_out"):
            continue
        if t["func"] in TERMINATIONS:
            terms.append((t["name"], t["func"], dict(t.get("params") or {})))
        else:
            skipped.append(f"{t['name']} ({t['func']})")
    return NodePolicy(
        key=key,
        contract=c,
        policy=policy,
        observation=obs,
        joints=action_joints,
        motor_columns=np.array([motor_joints.index(j) for j in action_joints]),
        scales=np.asarray(c["action_scales"], dtype=np.float64),
        offsets=np.asarray(c["action_offsets"], dtype=np.float64),
        is_velocity=np.array([k == "velocity" for k in c["setpoint_kind"]]),
        kp=np.array([gains.get(j, {}).get("kp", 0.0) for j in motor_joints]),
        kd=np.array([gains.get(j, {}).get("kd", 0.0) for j in motor_joints]),
        terminations=terms,
        skipped=skipped,
    )
