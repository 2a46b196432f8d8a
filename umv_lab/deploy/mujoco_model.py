"""The robot's MuJoCo model (``assets/mjcf/``), a course's boxes added per episode, and its state in and out.

Conventions as the training simulator's (``umv_lab/sim/robot_data.py``): the root pose is the bike frame's
origin (rear axle) with an xyzw quaternion; linear velocity is the bike's COM velocity in the world frame;
angular velocity is in the world frame. MuJoCo's free joint holds the origin's velocity (world) and the
angular velocity in the body frame; :class:`MujocoWorld` converts both ways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from umv_lab.deploy.observations import RobotState
from umv_lab.robot import assets

ROOT_BODY = "bike"
ROOT_JOINT = "root"


def mjcf_path(version: str = "locked", head: str = "box") -> Path:
    """The generated MJCF of ``version``/``head`` (``python -m umv_lab.robot.mjcf`` writes them)."""
    path = assets.mjcf_path(version, head)
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `umv assets` (python -m umv_lab.robot.mjcf)")
    return path


@dataclass
class ModelOptions:
    """What a perturbation may change in the model (None: as generated, i.e. as in training)."""

    timestep: float | None = None
    integrator: str | None = None  # "euler", "implicit", "implicitfast", "rk4"
    cone: str | None = None  # "pyramidal", "elliptic"
    friction_scale: float = 1.0  # every geom's sliding friction
    solref: tuple[float, float] | None = None  # every geom's contact solref (timeconst, dampratio)
    solimp: tuple[float, ...] | None = None  # every geom's contact solimp


INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


def build_model(
    path: str | Path, boxes: np.ndarray | None = None, options: ModelOptions | None = None
) -> mujoco.MjModel:
    """Compile the MJCF at ``path`` with static ``boxes (K, 7)`` (centre xyz, half extents xyz, yaw) added.

    Boxes collide with the robot as the ground does (its contype, no conaffinity) and with its friction.
    """
    spec = mujoco.MjSpec.from_file(str(path))
    ground = next(g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE)
    for k, b in enumerate(np.zeros((0, 7)) if boxes is None else np.asarray(boxes, dtype=np.float64)):
        yaw = float(b[6])
        spec.worldbody.add_geom(
            name=f"obstacle_{k}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=b[:3].tolist(),
            size=b[3:6].tolist(),
            quat=[math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)],
            contype=ground.contype,
            conaffinity=0,
            friction=list(ground.friction),
            solref=list(ground.solref),
            solimp=list(ground.solimp),
            gap=ground.gap,
            rgba=[0.6, 0.47, 0.35, 1.0],
        )
    model = spec.compile()
    apply_options(model, options or ModelOptions())
    return model


def apply_options(model: mujoco.MjModel, opt: ModelOptions) -> None:
    """Apply :class:`ModelOptions` to a compiled model in place."""
    if opt.timestep is not None:
        model.opt.timestep = opt.timestep
    if opt.integrator is not None:
        model.opt.integrator = INTEGRATORS[opt.integrator]
    if opt.cone is not None:
        model.opt.cone = CONES[opt.cone]
    model.geom_friction[:, 0] *= opt.friction_scale
    if opt.solref is not None:
        model.geom_solref[:] = opt.solref
    if opt.solimp is not None:
        model.geom_solimp[:] = opt.solimp


class MujocoWorld:
    """One MuJoCo world of the robot: joint maps by name, state conversion, torques, contact forces."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        m = model
        self.root_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
        root_joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, ROOT_JOINT)
        if self.root_body < 0 or root_joint < 0:
            raise ValueError(f"MuJoCo model lacks body '{ROOT_BODY}' or free joint '{ROOT_JOINT}'")
        self._root_q = int(m.jnt_qposadr[root_joint])
        self._root_v = int(m.jnt_dofadr[root_joint])
        self.joint_names: tuple[str, ...] = tuple(
            mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt) if j != root_joint
        )
        self.qpos_adr = {n: int(m.jnt_qposadr[m.joint(n).id]) for n in self.joint_names}
        self.dof_adr = {n: int(m.jnt_dofadr[m.joint(n).id]) for n in self.joint_names}
        self.body_names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, m.nbody))
        self.spawn_height = float(m.body_pos[self.root_body][2])  # the root on flat ground, default pose
        self._com_local = m.body_ipos[self.root_body].copy()

    # ---------------------------------------------------------------------------------------- state
    def joint_columns(self, joints: tuple[str, ...] | list[str]) -> tuple[np.ndarray, np.ndarray]:
        """qpos and dof indices of ``joints`` (KeyError naming the model's joints)."""
        missing = [j for j in joints if j not in self.qpos_adr]
        if missing:
            raise KeyError(f"joints {missing} are not in the MuJoCo model ({', '.join(self.joint_names)})")
        return np.array([self.qpos_adr[j] for j in joints]), np.array([self.dof_adr[j] for j in joints])

    def state(self) -> RobotState:
        """The bike's pose and velocities and every joint's position and velocity (training conventions)."""
        d = self.data
        q, v = d.qpos, d.qvel
        pos = q[self._root_q : self._root_q + 3].copy()
        w, x, y, z = q[self._root_q + 3 : self._root_q + 7]
        quat = np.array([x, y, z, w]) / math.sqrt(w * w + x * x + y * y + z * z)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, np.array([quat[3], *quat[:3]]))
        rot = rot.reshape(3, 3)
        ang_w = rot @ v[self._root_v + 3 : self._root_v + 6]
        lin_w = v[self._root_v : self._root_v + 3] + np.cross(ang_w, rot @ self._com_local)
        return RobotState(
            root_pos=pos,
            root_quat=quat,
            lin_vel_w=lin_w,
            ang_vel_w=ang_w,
            joint_pos={n: float(q[a]) for n, a in self.qpos_adr.items()},
            joint_vel={n: float(v[a]) for n, a in self.dof_adr.items()},
        )

    def set_state(
        self,
        root_pos: np.ndarray,
        root_quat_xyzw: np.ndarray,
        lin_vel_w: np.ndarray | None = None,
        ang_vel_w: np.ndarray | None = None,
        joint_pos: dict[str, float] | None = None,
        joint_vel: dict[str, float] | None = None,
    ) -> None:
        """Put the robot in a state given in training conventions (COM velocity, world angular velocity)."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        quat = np.asarray(root_quat_xyzw, dtype=np.float64)
        quat = quat / np.linalg.norm(quat)
        d.qpos[self._root_q : self._root_q + 3] = root_pos
        d.qpos[self._root_q + 3 : self._root_q + 7] = [quat[3], quat[0], quat[1], quat[2]]
        for n, val in (joint_pos or {}).items():
            d.qpos[self.qpos_adr[n]] = val
        for n, val in (joint_vel or {}).items():
            d.qvel[self.dof_adr[n]] = val
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, d.qpos[self._root_q + 3 : self._root_q + 7])
        rot = rot.reshape(3, 3)
        w = np.zeros(3) if ang_vel_w is None else np.asarray(ang_vel_w, dtype=np.float64)
        v_com = np.zeros(3) if lin_vel_w is None else np.asarray(lin_vel_w, dtype=np.float64)
        d.qvel[self._root_v : self._root_v + 3] = v_com - np.cross(w, rot @ self._com_local)
        d.qvel[self._root_v + 3 : self._root_v + 6] = rot.T @ w
        mujoco.mj_forward(m, d)

    # ------------------------------------------------------------------------------------- contacts
    def contact_forces(self, bodies: tuple[str, ...]) -> np.ndarray:
        """Magnitude of the total contact force on each of ``bodies`` ``(len(bodies),)`` [N] this step."""
        m, d = self.model, self.data
        ids = [m.body(b).id for b in bodies]
        total = np.zeros((len(bodies), 3))
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.efc_address < 0:
                continue
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if b1 not in ids and b2 not in ids:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            world = c.frame.reshape(3, 3).T @ f6[:3]
            for k, b in enumerate(ids):
                if b == b1:
                    total[k] -= world
                elif b == b2:
                    total[k] += world
        return np.linalg.norm(total, axis=1)
