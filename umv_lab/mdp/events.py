"""Event terms: initial-state and physics randomisation (Table S8) and pushes.

Each takes ``env_mask (N,)``, samples values for all N environments and applies them to the masked
ones only (no host synchronisation). Ranges are ``[lo, hi]`` of uniform distributions.
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp.indexing import axis_indices, cached_tensor
from umv_lab.mdp.sampling import uniform, uniform_columns
from umv_lab.robot import params as robot_params
from umv_lab.utils.math import quat_from_euler_xyz, quat_rotate


def place_robot(
    env: Any,
    env_mask: torch.Tensor,
    xy: torch.Tensor,
    yaw: torch.Tensor,
    z_offset: torch.Tensor | None = None,
    roll: torch.Tensor | None = None,
    pitch: torch.Tensor | None = None,
    lin_vel_x: torch.Tensor | None = None,
    joint_pos: torch.Tensor | None = None,
) -> None:
    """Reset the masked robots at rear-axle position ``xy (N, 2)`` and heading ``yaw (N,)``, wheels on top of
    the terrain under both axles (plus ``z_offset``), with forward speed ``lin_vel_x`` along the heading."""
    n, dev = env.num_envs, env.device
    heading = torch.stack((torch.cos(yaw), torch.sin(yaw)), 1)
    axles = torch.stack((xy, xy + robot_params.UMV.wheelbase * heading), 1)  # (N, 2, 2) rear, front
    ground = env.sim.obstacles.height_at(axles).amax(1)
    zero = torch.zeros(n, device=dev)
    z = ground + robot_params.UMV.spawn_height + (zero if z_offset is None else z_offset)
    pos = torch.cat((xy, z[:, None]), 1)
    quat = quat_from_euler_xyz(zero if roll is None else roll, zero if pitch is None else pitch, yaw)
    vel_b = torch.zeros(n, 3, device=dev)
    if lin_vel_x is not None:
        vel_b[:, 0] = lin_vel_x
    env.sim.reset_envs(env_mask, pos, quat, root_lin_vel=quat_rotate(quat, vel_b), joint_pos=joint_pos)


@register("event")
def reset_robot_state(
    env: Any,
    env_mask: torch.Tensor,
    x: list | None = None,
    y: list | None = None,
    z: list | None = None,
    roll: list | None = None,
    pitch: list | None = None,
    yaw: list | None = None,
    lin_vel_x: list | None = None,
    joint_pos: dict | None = None,
) -> None:
    """Place the robot per Table S8(B, C): position offsets [m] from the world origin (z above the wheels
    resting on whatever lies under them: ground or an obstacle box), roll/pitch/yaw [rad], forward speed
    [m/s] along the heading, and per-joint position ranges ``{joint: [lo, hi]}`` (other joints at zero).
    Run it after any event that moves the obstacles.
    """
    n, dev = env.num_envs, env.device
    joints = list((joint_pos or {}).items())
    draws = uniform_columns(env, [x, y, z, roll, pitch, yaw, lin_vel_x] + [rng for _, rng in joints])
    dx, dy, dz, droll, dpitch, dyaw, dvel = draws[:7]
    q = torch.zeros(n, len(env.robot.joint_names), device=dev)
    for (joint, _), value in zip(joints, draws[7:]):
        q[:, env.robot.joint_index(joint)] = value
    place_robot(
        env,
        env_mask,
        torch.stack((dx, dy), 1),
        dyaw,
        z_offset=dz,
        roll=droll,
        pitch=dpitch,
        lin_vel_x=dvel,
        joint_pos=q,
    )


@register("event")
def randomize_friction(env: Any, env_mask: torch.Tensor, range: list) -> None:
    """Friction coefficient of the robot's contact shapes."""
    env.randomizer.set_friction(env_mask, uniform(env.num_envs, range, env.device))


@register("event")
def randomize_mass(env: Any, env_mask: torch.Tensor, scale: list) -> None:
    """Scale of every link's mass and inertia, drawn per link."""
    n_b = env.sim.layout.bodies_per_world
    env.randomizer.set_mass_scale(env_mask, uniform(env.num_envs, scale, env.device, (n_b,)))


@register("event")
def randomize_com(
    env: Any, env_mask: torch.Tensor, offset: list, bodies: list | None = None, axes: list | None = None
) -> None:
    """Offset [m] of each link's centre of mass, per axis, from ``U[offset]`` (Table S8(A): "center of mass
    coordinates of each link"). ``bodies`` (link names) and ``axes`` (of ``x, y, z``, link frame) keep the offsets
    of those only, the others at their nominal CoM: a probe of which offsets matter, not a training reading."""
    n_b = env.sim.layout.bodies_per_world
    drawn = uniform(env.num_envs, offset, env.device, (n_b, 3))
    if bodies is not None or axes is not None:
        drawn = drawn * _com_mask(env, bodies, axes)
    env.randomizer.set_com_offset(env_mask, drawn)


def _com_mask(env: Any, bodies: list | None, axes: list | None) -> torch.Tensor:
    """``(B, 3)`` ones at the named links' named axes (all links / axes where ``None``), zeros elsewhere."""
    names = env.sim.layout.body_names
    unknown = sorted(set(bodies or []) - set(names))
    if unknown:
        raise ValueError(f"randomize_com: unknown links {unknown}; links are {list(names)}")
    rows = [b in bodies if bodies is not None else True for b in names]
    cols = [True] * 3 if axes is None else [i in axis_indices(axes) for i in range(3)]
    key = ("com_mask", tuple(bodies or ()), tuple(axes or ()), bodies is None, axes is None)
    return cached_tensor(env, key, lambda: [[float(r and c) for c in cols] for r in rows], dtype=torch.float32)


@register("event")
def randomize_motor_strength(env: Any, env_mask: torch.Tensor, scale: list) -> None:
    """Per-actuator torque scale."""
    n_a = len(env.sim.actuator.joint_names)
    env.randomizer.set_motor_strength(env_mask, uniform(env.num_envs, scale, env.device, (n_a,)))


@register("event")
def randomize_pd_gains(env: Any, env_mask: torch.Tensor, scale: list) -> None:
    """Per-actuator scale of stiffness and damping (drawn independently)."""
    n_a = len(env.sim.actuator.joint_names)
    kp = uniform(env.num_envs, scale, env.device, (n_a,))
    kd = uniform(env.num_envs, scale, env.device, (n_a,))
    env.randomizer.set_pd_gain_scale(env_mask, kp, kd)


@register("event")
def randomize_joint_friction(env: Any, env_mask: torch.Tensor, range: list) -> None:
    """Coulomb friction [Nm] of every joint."""
    n_j = len(env.robot.joint_names)
    env.randomizer.set_joint_friction(env_mask, uniform(env.num_envs, range, env.device, (n_j,)))


@register("event")
def randomize_action_delay(env: Any, env_mask: torch.Tensor, steps: list) -> None:
    """Actuation delay of 0 or 1 policy steps (an integer drawn from ``[lo, hi]``)."""
    lo, hi = int(steps[0]), int(steps[1])
    delay = torch.randint(lo, hi + 1, (env.num_envs,), device=env.device)
    env.randomizer.set_action_delay(env_mask, delay)


@register("event")
def push_robot(
    env: Any, env_mask: torch.Tensor, lin_vel_x: list, lin_vel_y: list, lin_vel_z: list | None = None
) -> None:
    """Add a velocity kick [m/s] in the bike's heading frame to the bike base (Table S8(D))."""
    kick_b = torch.stack(uniform_columns(env, [lin_vel_x, lin_vel_y, lin_vel_z]), 1)
    kick_w = quat_rotate(env.robot.root_quat, kick_b)
    qd = env.robot.joint_qd
    qd[:, 0:3] += kick_w * env_mask.unsqueeze(1)
