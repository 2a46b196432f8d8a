"""Statics of the simulated robot: mass, CoM, crouched height and whole-body inertia over its poses."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg
from umv_lab.sim.simulation import Simulation

# [D] hardware, whole-body inertia near the crouched pose while driving and the flip's Iyy range
HARDWARE_INERTIA = (0.81, 1.16, 0.62)
HARDWARE_IYY_RANGE = (0.65, 3.6)


@dataclass
class Statics:
    """Figures of the robot at rest in its crouched pose, and its pitch inertia over the joint ranges."""

    mass: float
    com: tuple[float, float, float]
    height: float  # top of the collision geometry, crouched [m]
    inertia: tuple[float, float, float]  # about the CoM, crouched, bike axes [kg m^2]
    iyy_min: float
    iyy_min_pose: tuple[float, float]  # (q_n, q_h)
    iyy_extended: float  # neck vertical, head level
    extended_com_height: float

    def lines(self) -> list[str]:
        """Human-readable report with the hardware's values beside ours."""
        ix, iy, iz = self.inertia
        hx, hy, hz = HARDWARE_INERTIA
        return [
            f"mass                 {self.mass:.3f} kg (hardware 23.5)",
            f"CoM at rest          x {self.com[0]:.3f}  z {self.com[2]:.3f} m (hardware z 0.52)",
            f"crouched height      {self.height:.3f} m (hardware 0.80)",
            f"inertia, crouched    Ixx {ix:.3f}  Iyy {iy:.3f}  Izz {iz:.3f} kg m^2 "
            f"(hardware {hx}, {hy}, {hz}: {ix / hx - 1:+.0%}, {iy / hy - 1:+.0%}, {iz / hz - 1:+.0%})",
            f"Iyy over the poses   {self.iyy_min:.2f} (q_n {self.iyy_min_pose[0]:.2f}, q_h {self.iyy_min_pose[1]:.2f})"
            f" .. {self.iyy_extended:.2f} extended (hardware {HARDWARE_IYY_RANGE[0]} tucked .. "
            f"{HARDWARE_IYY_RANGE[1]} extended)",
            f"CoM, neck vertical   z {self.extended_com_height:.3f} m (hardware ~0.94 at lift-off)",
        ]


def _robot_top(sim: Simulation) -> float:
    """Highest point of world 0's robot collision shapes (box corners, mesh vertices) [m]."""
    from scipy.spatial.transform import Rotation

    m = sim.model
    body_q = sim.robot.body_q[0].cpu().numpy()
    shape_body = m.shape_body.numpy()
    scale, xform = m.shape_scale.numpy(), m.shape_transform.numpy()
    top = -math.inf
    for s in sim.layout.robot_shape_local:
        src = m.shape_source[s]
        if src is not None and hasattr(src, "vertices"):
            local = np.asarray(src.vertices) * scale[s]
        else:  # a box: half extents in shape_scale
            local = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * scale[s]
        pose = body_q[shape_body[s]]
        pts = Rotation.from_quat(pose[3:]).apply(Rotation.from_quat(xform[s, 3:]).apply(local) + xform[s, :3])
        top = max(top, float((pts + pose[:3])[:, 2].max()))
    return top


def measure_statics(device: str = "cpu", grid: int = 9) -> Statics:
    """Build a small simulation, let the crouched robot settle, and pose it over a ``grid`` of (q_n, q_h)."""
    joints = robot_params.joint_params("locked")
    qn, qh = joints["q_n"], joints["q_h"]
    n_pose = grid * grid
    sim = Simulation(
        SimCfg(num_envs=n_pose + 2, device=device, formulation=robot_params.NOMINAL_FORMULATION), log=False
    )
    dev = sim.torch_device
    n = sim.num_envs
    for _ in range(25):  # settle on the tyres (0.5 s)
        sim.step()
    wb, r = sim.whole_body, sim.robot
    com = wb.com(r.body_q)[0].tolist()
    inertia = torch.diagonal(wb.inertia(r.body_q)[0]).tolist()
    height = _robot_top(sim) - float(r.body_pos[0, r.body_index("rear_wheel"), 2] - robot_params.UMV.wheel_radius)
    # poses: a grid over the neck range and the head about level, plus the extended pose (neck vertical)
    vertical = math.pi / 2 + math.atan2(
        robot_params.UMV.link("neck").origin[2] - joints["q_h"].anchor[2],
        robot_params.UMV.link("neck").origin[0] - joints["q_h"].anchor[0],
    )
    q_n = torch.linspace(qn.lower, qn.upper, grid, device=dev).repeat_interleave(grid)
    rel = torch.linspace(-0.7, 0.7, grid, device=dev).repeat(grid)
    q_n = torch.cat((q_n, torch.tensor([vertical, 0.0], device=dev)))
    q_h = (-q_n + torch.cat((rel, torch.zeros(2, device=dev)))).clamp(qh.lower, qh.upper)
    pose = torch.zeros(n, len(r.joint_names), device=dev)
    pose[:, r.joint_index("q_n")], pose[:, r.joint_index("q_h")] = q_n, q_h
    pos = torch.zeros(n, 3, device=dev)
    pos[:, 2] = 2.0
    quat = torch.tensor([0.0, 0.0, 0.0, 1.0], device=dev).expand(n, 4)
    sim.reset_envs(torch.ones(n, dtype=torch.bool, device=dev), pos, quat, joint_pos=pose)
    iyy = wb.inertia(r.body_q)[:, 1, 1]
    k = int(iyy[:n_pose].argmin())
    com_z = wb.com(r.body_q)[:, 2] - 2.0 + robot_params.UMV.spawn_height
    return Statics(
        mass=float(wb.mass[0].sum()),
        com=(com[0], com[1], com[2]),
        height=height,
        inertia=(inertia[0], inertia[1], inertia[2]),
        iyy_min=float(iyy[k]),
        iyy_min_pose=(float(q_n[k]), float(q_h[k])),
        iyy_extended=float(iyy[n_pose]),
        extended_com_height=float(com_z[n_pose]),
    )
