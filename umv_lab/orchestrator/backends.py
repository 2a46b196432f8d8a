"""The two simulators the orchestrator runs on, behind one interface: plain MuJoCo (the deploy runtime's model and
motor law, ``umv_lab.deploy.batch``) and the training simulator (Newton/MuJoCo-Warp, ``umv_lab.sim``).

A backend holds N robots in one world layout (the repertoire's boxes in every world). Each policy step the
orchestrator reads a :class:`~umv_lab.orchestrator.state.Frame`, writes setpoints and per-robot PD gains (the
gains of the policy each robot runs) and steps ``decimation`` physics substeps. The Newton backend copies the
state to numpy once per step: the policies run in onnxruntime on the CPU, as deployed (on a CPU device the
copy is a view).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from umv_lab.deploy.batch import BatchState, MujocoBatch
from umv_lab.deploy.mujoco_model import ModelOptions, build_model, mjcf_path
from umv_lab.deploy.observations import terrain_height
from umv_lab.deploy.quat import quat_from_euler_xyz, quat_rotate
from umv_lab.errors import ConfigError
from umv_lab.orchestrator.state import SENSED, Frame
from umv_lab.robot import params as robot_params

BACKENDS = ("mujoco", "newton")


class Backend:
    """What both simulators offer the orchestrator (see the module docstring)."""

    num_envs: int
    policy_dt: float
    joint_names: tuple[str, ...]
    body_names: tuple[str, ...]
    motor_joints: tuple[str, ...]
    spawn_height: float
    boxes: np.ndarray

    def frame(self) -> Frame:
        raise NotImplementedError

    def place_states(
        self, mask: np.ndarray, pos: np.ndarray, quat: np.ndarray, lin_w: np.ndarray, ang_w: np.ndarray, q: np.ndarray
    ) -> None:
        raise NotImplementedError

    def step(self, q_des: np.ndarray, qd_des: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> None:
        raise NotImplementedError

    def telemetry(self) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def finite(self) -> np.ndarray:
        raise NotImplementedError

    def place(
        self,
        mask: np.ndarray,
        xy: np.ndarray,
        yaw: np.ndarray,
        z_offset: np.ndarray | None = None,
        roll: np.ndarray | None = None,
        pitch: np.ndarray | None = None,
        lin_vel_x: np.ndarray | None = None,
        joint_pos: np.ndarray | None = None,
        ang_vel_w: np.ndarray | None = None,
    ) -> None:
        """Put the masked robots with the rear axle at ``xy (N, 2)``, heading ``yaw``, wheels on the terrain under both
        axles plus ``z_offset`` (``umv_lab.mdp.events.place_robot``), forward speed ``lin_vel_x`` along the heading."""
        n = self.num_envs
        zero = np.zeros(n)
        heading = np.stack((np.cos(yaw), np.sin(yaw)), 1)
        axles = np.concatenate((xy, xy + robot_params.UMV.wheelbase * heading))
        ground = terrain_height(axles, self.boxes).reshape(2, n).max(0)
        z = ground + self.spawn_height + (zero if z_offset is None else z_offset)
        quat = quat_from_euler_xyz(zero if roll is None else roll, zero if pitch is None else pitch, yaw)
        vel_b = np.zeros((n, 3))
        vel_b[:, 0] = zero if lin_vel_x is None else lin_vel_x
        q = np.zeros((n, len(self.joint_names))) if joint_pos is None else joint_pos
        ang = np.zeros((n, 3)) if ang_vel_w is None else ang_vel_w
        self.place_states(mask, np.concatenate((xy, z[:, None]), 1), quat, quat_rotate(quat, vel_b), ang, q)


def _close(a: Any, b: Any) -> bool:
    """Equal structures, numbers within float32 rounding (a format-1 file's constants are float64)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, int | float) and isinstance(b, int | float):
        return abs(a - b) <= 1e-6 * max(1.0, abs(a), abs(b))
    return a == b


def _same(contracts: list[Any], key: str) -> Any:
    """The value of ``key`` that every policy's metadata shares; a ConfigError naming the policy that differs."""
    for c in contracts[1:]:
        if not _close(c[key], contracts[0][key]):
            raise ConfigError(
                f"policies {contracts[0].path.name} and {c.path.name} disagree on '{key}': "
                "they were exported for different robots or simulators"
            )
    return contracts[0][key]


class MujocoBackend(Backend):
    """N MuJoCo worlds of the generated MJCF (``assets/mjcf``) with the repertoire's boxes."""

    def __init__(self, num_envs: int, robot: tuple[str, str], boxes: np.ndarray, contracts: list[Any]) -> None:
        physics_dt, decimation = float(_same(contracts, "physics_dt")), int(_same(contracts, "decimation"))
        motor = _same(contracts, "motor")
        model = build_model(mjcf_path(*robot), boxes, ModelOptions(timestep=physics_dt))
        self.batch = MujocoBatch(model, num_envs, motor, SENSED)
        self.num_envs, self.boxes, self.substeps = num_envs, np.asarray(boxes).reshape(-1, 7), decimation
        self.policy_dt = physics_dt * decimation
        self.joint_names, self.body_names = self.batch.joint_names, self.batch.body_names
        self.motor_joints, self.spawn_height = self.batch.motor_joints, self.batch.spawn_height

    def frame(self) -> Frame:
        contact = {b: self.batch.peak_contact[:, k] for k, b in enumerate(self.batch.contact_bodies)}
        return Frame(
            self.batch.state(),
            self.joint_names,
            self.body_names,
            contact,
            self.boxes,
            self.spawn_height,
            self.telemetry(),
        )

    def place_states(self, mask, pos, quat, lin_w, ang_w, q) -> None:
        self.batch.place(mask, pos, quat, lin_w, ang_w, q)

    def step(self, q_des: np.ndarray, qd_des: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> None:
        self.batch.motor.kp[:], self.batch.motor.kd[:] = kp, kd
        self.batch.step(q_des, qd_des, self.substeps)

    def telemetry(self) -> dict[str, np.ndarray]:
        m = self.batch.motor
        return {
            "torque": self.batch.torque.copy(),
            "tau_cmd": m.tau_cmd.copy(),
            "current": m.current.copy(),
            "motor_speed": m.motor_speed.copy(),
            "bus_voltage": m.bus_voltage.copy(),
            "electrical_power": m.electrical_power.copy(),
            "peak_electrical_power": self.batch.peak_electrical_power.copy(),
            "peak_bus_current": self.batch.peak_bus_current.copy(),
        }

    def finite(self) -> np.ndarray:
        return self.batch.finite()


class NewtonBackend(Backend):
    """N worlds of the training simulator (``umv_lab.sim.Simulation``) with the repertoire's boxes."""

    def __init__(
        self, num_envs: int, robot: tuple[str, str], boxes: np.ndarray, contracts: list[Any], device: str = "cpu"
    ) -> None:
        import torch

        from umv_lab.sim.config import SimCfg
        from umv_lab.sim.simulation import Simulation

        self.torch = torch
        physics_dt, decimation = float(_same(contracts, "physics_dt")), int(_same(contracts, "decimation"))
        boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
        mesh = robot[1] == "mesh"
        cfg = SimCfg(
            num_envs=num_envs,
            device=device,
            physics_dt=physics_dt,
            decimation=decimation,
            robot_version=robot[0],
            head=robot[1],
            num_obstacles=len(boxes),
            nconmax=96 if mesh else 32,  # as tasks/kip_up.yaml for the cage head's convex parts
            njmax=320 if mesh else 64,
        )
        self.sim = Simulation(cfg, log=False)
        self.dev = self.sim.torch_device
        self.num_envs, self.boxes, self.policy_dt = num_envs, boxes, physics_dt * decimation
        self.joint_names = tuple(self.sim.robot.joint_names)
        self.body_names = tuple(self.sim.layout.body_names)
        self.motor_joints = tuple(self.sim.actuator.joint_names)
        self.spawn_height = robot_params.UMV.spawn_height
        motor = _same(contracts, "motor")
        if tuple(motor["joints"]) != self.motor_joints:
            raise ConfigError(f"policies drive {motor['joints']}, the training simulator's motors {self.motor_joints}")
        if len(boxes):
            t = lambda a: torch.as_tensor(a, dtype=torch.float32, device=self.dev)  # noqa: E731
            rep = lambda a: t(a)[None].expand(num_envs, *a.shape).clone()  # noqa: E731
            everyone = torch.ones(num_envs, dtype=torch.bool, device=self.dev)
            self.sim.obstacles.set_boxes(everyone, rep(boxes[:, :3]), rep(boxes[:, 3:6]), rep(boxes[:, 6]))

    def _np(self, x: Any) -> np.ndarray:
        return x.detach().to("cpu").numpy().astype(np.float64)

    def frame(self) -> Frame:
        r = self.sim.robot
        body_pos = self._np(r.body_pos)
        state = BatchState(
            root_pos=self._np(r.root_pos),
            root_quat=self._np(r.root_quat),
            lin_vel_w=self._np(r.root_lin_vel_w),
            ang_vel_w=self._np(r.root_ang_vel_w),
            joint_pos=self._np(r.joint_pos),
            joint_vel=self._np(r.joint_vel),
            body_pos=body_pos,
            body_quat=self._np(r.body_quat),
        )
        c = self.sim.contacts
        peak = self._np(c.peak)
        contact = {b: peak[:, c.column(b)] for b in c.bodies}
        return Frame(state, self.joint_names, self.body_names, contact, self.boxes, self.spawn_height, self.telemetry())

    def place_states(self, mask, pos, quat, lin_w, ang_w, q) -> None:
        t = lambda a: self.torch.as_tensor(np.asarray(a), dtype=self.torch.float32, device=self.dev)  # noqa: E731
        m = self.torch.as_tensor(np.asarray(mask, dtype=bool), device=self.dev)
        self.sim.reset_envs(m, t(pos), t(quat), root_lin_vel=t(lin_w), root_ang_vel=t(ang_w), joint_pos=t(q))

    def step(self, q_des: np.ndarray, qd_des: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> None:
        t = lambda a: self.torch.as_tensor(a, dtype=self.torch.float32, device=self.dev)  # noqa: E731
        act = self.sim.actuator
        act.kp.copy_(t(kp))
        act.kd.copy_(t(kd))
        self.sim.set_joint_targets(t(q_des), t(qd_des))
        self.sim.step()

    def telemetry(self) -> dict[str, np.ndarray]:
        a = self.sim.actuator
        return {
            "torque": self._np(a.tau),
            "tau_cmd": self._np(a.tau_cmd),
            "current": self._np(a.current),
            "motor_speed": self._np(a.motor_speed),
            "bus_voltage": self._np(a.bus_voltage),
            "electrical_power": self._np(a.electrical_power),
            "peak_electrical_power": self._np(a.peak_power),
            "peak_bus_current": self._np(a.peak_power / a.min_voltage),  # peak power over the lowest voltage: a bound
        }

    def finite(self) -> np.ndarray:
        return ~self._np(self.sim.nonfinite_envs()).astype(bool)


def make_backend(
    kind: str, num_envs: int, robot: tuple[str, str], boxes: np.ndarray, contracts: list[Any], device: str = "cpu"
) -> Backend:
    """The ``mujoco`` or ``newton`` backend for ``num_envs`` robots."""
    if kind == "mujoco":
        return MujocoBackend(num_envs, robot, boxes, contracts)
    if kind == "newton":
        return NewtonBackend(num_envs, robot, boxes, contracts, device)
    raise ConfigError(f"unknown backend '{kind}'; valid: {', '.join(BACKENDS)}")
