"""Builds the Newton model: N copies of the UMV robot from USD, per-world obstacle boxes, ground."""

from __future__ import annotations

from dataclasses import dataclass

import newton
import numpy as np
import warp as wp

from umv_lab.robot import params as robot_params
from umv_lab.robot.assets import asset_path
from umv_lab.sim.config import SimCfg
from umv_lab.sim.tyre_shapes import replace_tyres

BURIED_Z = -20.0  # obstacles start buried far below the ground plane
OBSTACLE_HALF_EXTENT = 2.0  # initial half extent of obstacle boxes (their broad-phase bound)


@dataclass
class RobotLayout:
    """Per-world index maps of one robot (identical in every world)."""

    joint_names: tuple[str, ...]  # non-root joints, e.g. ("q_w", "q_s", ...)
    coord_index: dict[str, int]  # joint name -> coordinate index within a world's joint_q block
    dof_index: dict[str, int]  # joint name -> dof index within a world's joint_qd block
    coords_per_world: int
    dofs_per_world: int
    body_names: tuple[str, ...]  # body order within a world
    bodies_per_world: int
    root_body: int  # index of "bike" within a world's bodies
    shapes_per_world: int
    robot_shape_local: np.ndarray  # robot collision shape indices within a world's shape block
    tyre_shape_local: np.ndarray  # tyre shapes within a world's shape block
    obstacle_shape_local: np.ndarray  # obstacle boxes within a world's shape block


def _short(label: str) -> str:
    return label.rsplit("/", 1)[-1]


def _robot_builder(cfg: SimCfg) -> newton.ModelBuilder:
    """One robot (plus its world's obstacle boxes) as a builder ready to be replicated."""
    builder = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)
    builder.add_usd(
        str(asset_path(cfg.robot_version, cfg.head)),
        enable_self_collisions=False,  # a bike's links never collide with each other
        mesh_maxhullvert=-1,  # keep the tyre hull's vertices (MuJoCo otherwise cuts it to 64)
        load_visual_shapes=False,
    )
    replace_tyres(
        builder, robot_params.UMV.tyre, cfg.tyre_shape, cfg.tyre_capsules, cfg.tyre_sections, cfg.tyre_profile_points
    )
    joints = robot_params.joint_params(cfg.robot_version)
    for j, label in enumerate(builder.joint_label):
        name = _short(label)
        if name not in joints:
            continue
        jp = joints[name]
        dof = builder.joint_qd_start[j]
        # Torques come from the torch/warp actuator model through joint_f: no MuJoCo actuator.
        builder.joint_target_mode[dof] = int(newton.JointTargetMode.NONE)
        builder.joint_target_ke[dof] = 0.0
        builder.joint_target_kd[dof] = 0.0
        builder.joint_armature[dof] = jp.armature
        builder.joint_friction[dof] = jp.friction
    obstacle_cfg = newton.ModelBuilder.ShapeConfig(mu=cfg.ground_friction)
    for k in range(cfg.num_obstacles):
        builder.add_shape_box(
            -1,
            xform=wp.transform((0.0, 0.0, BURIED_Z - 3.0 * k), wp.quat_identity()),
            hx=OBSTACLE_HALF_EXTENT,
            hy=OBSTACLE_HALF_EXTENT,
            hz=OBSTACLE_HALF_EXTENT,
            cfg=obstacle_cfg,
            label=f"obstacle_{k}",
        )
    return builder


def build_scene(cfg: SimCfg, device: str) -> tuple[newton.Model, RobotLayout]:
    """Finalize a model with ``cfg.num_envs`` worlds on ``device`` and return it with its layout."""
    robot = _robot_builder(cfg)
    scene = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(scene)
    scene.replicate(robot, cfg.num_envs)
    scene.add_ground_plane(cfg=newton.ModelBuilder.ShapeConfig(mu=cfg.ground_friction))
    model = scene.finalize(device=device)
    return model, _layout(robot, cfg)


def _layout(robot: newton.ModelBuilder, cfg: SimCfg) -> RobotLayout:
    names = robot_params.joint_names(cfg.robot_version)
    coord, dof = {}, {}
    for j, label in enumerate(robot.joint_label):
        name = _short(label)
        if name in names:
            coord[name] = robot.joint_q_start[j]
            dof[name] = robot.joint_qd_start[j]
    missing = set(names) - set(coord)
    if missing:
        raise RuntimeError(f"robot asset lacks joints {sorted(missing)}")
    body_names = tuple(_short(b) for b in robot.body_label)
    shape_labels = [_short(s) for s in robot.shape_label]
    shape_body = list(robot.shape_body)
    obstacles = [i for i, s in enumerate(shape_labels) if s.startswith("obstacle_")]
    robot_shapes = [i for i, b in enumerate(shape_body) if b >= 0]
    tyres = [i for i in robot_shapes if body_names[shape_body[i]] in ("front_wheel", "rear_wheel")]
    return RobotLayout(
        joint_names=names,
        coord_index=coord,
        dof_index=dof,
        coords_per_world=robot.joint_coord_count,
        dofs_per_world=robot.joint_dof_count,
        body_names=body_names,
        bodies_per_world=robot.body_count,
        root_body=body_names.index("bike"),
        shapes_per_world=robot.shape_count,
        robot_shape_local=np.asarray(robot_shapes, dtype=np.int64),
        tyre_shape_local=np.asarray(tyres, dtype=np.int64),
        obstacle_shape_local=np.asarray(obstacles, dtype=np.int64),
    )
