"""Wheelies on the Yoll robot (steerable pi_sw, autonomous pi_aw; paper Table 1 rows 7 and 11): every term of the
feature. The paper gives no wheelie reward (it refers to the companion system-design paper); the design, its
readings and the probe figures behind its numbers are ``docs/wheelie_tasks.md``.

- State: the robot is *on its rear wheel* while the rear tyre touches something and the front tyre does not (peak
  contact forces over the step's substeps, ``threshold`` [N]); the *nose-up pitch* is ``asin(-g_x)`` of the base's
  projected gravity (0 on both wheels, ~0.6 rad at the crouched balance point).
- Rewards: on the rear wheel alone; the pitch inside a band (1 inside, an exponential kernel of the distance to the
  band outside); the drive's speed and yaw-rate tracking kernels (``rewards.py``), paid only on the rear wheel.
- Terminations: the front wheel touching down once the robot has been in the wheelie (its front wheel off the
  ground for ``arm_s``); no wheelie by ``lift_s`` after the reset (the lift-up is part of the task); falling back
  (the nose-up pitch past a limit). Roll and falls use the kind modules' and ``pose.py``'s terms.
- Events: ``reset_wheelie_state``, a share of the resets on the rear wheel at a pitch inside the band, rolling, the
  rest on both wheels, driving, as the drive task starts.
- Observation: the two wheels' contact states (critic).

The autonomous wheelie's table world (goal beside a table, heading along its edge) is ``wheelie_table.py``.
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.mdp import rewards
from umv_lab.mdp.indexing import contact_columns
from umv_lab.mdp.sampling import uniform_columns
from umv_lab.robot import params as robot_params
from umv_lab.utils.math import quat_from_euler_xyz

WHEELS = ("front_wheel", "rear_wheel")
CONTACT_N = 1.0  # N: a tyre touches something above this peak force


# ------------------------------------------------------------------------------------------------- state
def wheel_forces(env: Any) -> tuple[torch.Tensor, torch.Tensor]:
    """Peak contact forces of the front and rear tyres over the step's substeps ``(N,)``, ``(N,)`` [N]."""
    peak = env.sim.contacts.peak[:, contact_columns(env, WHEELS)]
    return peak[:, 0], peak[:, 1]


def on_rear_wheel(env: Any, threshold: float = CONTACT_N) -> torch.Tensor:
    """``(N,)`` bool: the rear tyre touches something, the front tyre does not."""
    front, rear = wheel_forces(env)
    return (front <= threshold) & (rear > threshold)


def nose_up_pitch(env: Any) -> torch.Tensor:
    """Nose-up pitch of the base ``asin(-g_x)`` ``(N,)`` [rad] (positive with the front wheel up)."""
    return torch.asin((-env.robot.projected_gravity[:, 0]).clamp(-1.0, 1.0))


def band_distance(value: torch.Tensor, band: list | tuple) -> torch.Tensor:
    """Distance of ``value`` to the interval ``band = [lo, hi]`` (0 inside) ``(N,)``."""
    return (float(band[0]) - value).clamp(min=0.0) + (value - float(band[1])).clamp(min=0.0)


# ----------------------------------------------------------------------------------------------- rewards
@register("reward")
def rear_wheel_only(env: Any, threshold: float = CONTACT_N) -> torch.Tensor:
    """``I(F_rear > eps) I(F_front <= eps)``: on the rear wheel alone."""
    return on_rear_wheel(env, threshold).float()


@register("reward")
def pitch_band_exp(env: Any, band: list | tuple = (0.3, 0.8), sigma: float = 0.5) -> torch.Tensor:
    """``exp(-d / sigma^2)`` with ``d`` the nose-up pitch's distance to ``band`` [rad]: 1 inside the band."""
    return torch.exp(-band_distance(nose_up_pitch(env), band) / sigma**2)


@register("reward")
def wheelie_track_lin_vel_x_exp(
    env: Any, command: str = "twist", sigma: float = 1.0, threshold: float = CONTACT_N
) -> torch.Tensor:
    """The drive's ``track_lin_vel_x_exp`` (bike-frame forward speed), paid only on the rear wheel alone."""
    return rewards.track_lin_vel_x_exp(env, command, sigma) * on_rear_wheel(env, threshold)


@register("reward")
def wheelie_track_yaw_rate_exp(
    env: Any, command: str = "twist", sigma: float = 1.0, threshold: float = CONTACT_N
) -> torch.Tensor:
    """The drive's ``track_yaw_rate_exp`` (world yaw rate), paid only on the rear wheel alone."""
    return rewards.track_yaw_rate_exp(env, command, sigma) * on_rear_wheel(env, threshold)


# ------------------------------------------------------------------------------------------ terminations
class _FrontWheelTimer:
    """Per env: the time since the reset, how long the front tyre has been off the ground without a break, and
    whether it has been off for ``arm_s`` since the reset (the robot has been in the wheelie). Advanced once per
    call, reset per env. Its own clock, not ``env.episode_length_buf``: rsl-rl draws random episode lengths at
    the start of training."""

    def __init__(self, env: Any, arm_s: float, threshold: float) -> None:
        self.env, self.arm_s, self.threshold = env, float(arm_s), float(threshold)
        self.elapsed = torch.zeros(env.num_envs, device=env.device)
        self.up_time = torch.zeros(env.num_envs, device=env.device)
        self.armed = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)

    def advance(self) -> torch.Tensor:
        """Advance one policy step; returns whether the front tyre touches now ``(N,)``."""
        front, _ = wheel_forces(self.env)
        down = front > self.threshold
        self.elapsed += self.env.step_dt
        self.up_time.copy_(torch.where(down, torch.zeros_like(self.up_time), self.up_time + self.env.step_dt))
        self.armed |= self.up_time >= self.arm_s - 1e-6
        return down

    def reset(self, env_mask: torch.Tensor) -> None:
        self.elapsed.masked_fill_(env_mask, 0.0)
        self.up_time.masked_fill_(env_mask, 0.0)
        self.armed.masked_fill_(env_mask, False)


@register("termination", "front_wheel_touchdown")
class FrontWheelTouchdown:
    """The front tyre touches down (peak force above ``threshold`` [N]) after it has been off the ground for
    ``arm_s`` [s] without a break since the reset: the wheelie is lost. Before that (a reset on both wheels, the
    lift-up) front contact is allowed. The timer advances when the term is evaluated (keep it enabled)."""

    def __init__(self, env: Any, arm_s: float = 0.2, threshold: float = CONTACT_N) -> None:
        self.timer = _FrontWheelTimer(env, arm_s, threshold)

    def __call__(self, env: Any) -> torch.Tensor:
        down = self.timer.advance()
        return self.timer.armed & down

    def reset(self, env_mask: torch.Tensor) -> None:
        self.timer.reset(env_mask)


@register("termination", "wheelie_lift_deadline")
class WheelieLiftDeadline:
    """No wheelie by ``lift_s`` [s] after the reset: the front tyre has not yet been off the ground for ``arm_s``
    without a break. A reset on both wheels must lift the front wheel in time (the lift-up is part of the task)."""

    def __init__(self, env: Any, lift_s: float = 2.0, arm_s: float = 0.2, threshold: float = CONTACT_N) -> None:
        self.lift_s = float(lift_s)
        self.timer = _FrontWheelTimer(env, arm_s, threshold)

    def __call__(self, env: Any) -> torch.Tensor:
        self.timer.advance()
        return ~self.timer.armed & (self.timer.elapsed >= self.lift_s - 1e-6)

    def reset(self, env_mask: torch.Tensor) -> None:
        self.timer.reset(env_mask)


@register("termination")
def pitch_above(env: Any, limit: float = 1.2) -> torch.Tensor:
    """Nose-up pitch beyond ``limit`` [rad]: fallen back past what the rear wheel's torque can recover."""
    return nose_up_pitch(env) > limit


# -------------------------------------------------------------------------------------------- observation
@register("observation")
def wheel_contacts(env: Any, threshold: float = CONTACT_N) -> torch.Tensor:
    """Front and rear tyre contact indicators ``(N, 2)`` (critic: privileged)."""
    front, rear = wheel_forces(env)
    return torch.stack((front > threshold, rear > threshold), 1).float()


# ----------------------------------------------------------------------------------------------- events
@register("event")
def reset_wheelie_state(
    env: Any,
    env_mask: torch.Tensor,
    wheelie_ratio: float = 0.7,
    pitch: list | tuple = (0.45, 0.7),
    lin_vel_x: list | tuple = (0.5, 2.5),
    x: list | None = None,
    y: list | None = None,
    yaw: list | None = None,
    roll: list | None = None,
    drive_pitch: list | None = None,
    drive_z: list | None = None,
    joint_pos: dict | None = None,
) -> None:
    """Reset ``wheelie_ratio`` of the masked robots on the rear wheel at nose-up ``pitch`` [rad] (inside the
    reward's band), the rest on both wheels (pitch ``drive_pitch``, ``drive_z`` [m] above their wheels, as the
    drive task starts), all rolling at ``lin_vel_x`` [m/s] along the heading with the wheels spinning at that
    speed (a wheelie start's front wheel still). Rear axle at ``(x, y)`` [m] from the world origin, heading
    ``yaw``, ``roll`` [rad], joints ``{joint: [lo, hi]}`` (others at zero); wheels on the terrain under them."""
    n, dev = env.num_envs, env.device
    joints = list((joint_pos or {}).items())
    ranges = [x, y, yaw, roll, pitch, drive_pitch, drive_z, lin_vel_x, (0.0, 1.0)] + [r for _, r in joints]
    draws = uniform_columns(env, ranges)
    dx, dy, dyaw, droll, up, dpitch, dz, speed, u = draws[:9]
    wheelie = u < wheelie_ratio
    robot = env.robot
    q = torch.zeros(n, len(robot.joint_names), device=dev)
    for (joint, _), value in zip(joints, draws[9:]):
        q[:, robot.joint_index(joint)] = value
    qd = torch.zeros_like(q)
    qd[:, robot.joint_index("q_w")] = speed / robot_params.UMV.wheel_radius
    qd[:, robot.joint_index("q_f")] = torch.where(
        wheelie, torch.zeros_like(speed), speed / robot_params.UMV.wheel_radius
    )
    heading = torch.stack((torch.cos(dyaw), torch.sin(dyaw)), 1)
    xy = torch.stack((dx, dy), 1)
    axles = torch.stack((xy, xy + robot_params.UMV.wheelbase * heading), 1)
    ground = env.sim.obstacles.height_at(axles)  # (N, 2) rear, front
    z = torch.where(wheelie, ground[:, 0], ground.amax(1) + dz) + robot_params.UMV.spawn_height
    quat = quat_from_euler_xyz(droll, torch.where(wheelie, -up, dpitch), dyaw)  # nose-up is a negative pitch
    vel = torch.cat((heading * speed[:, None], torch.zeros(n, 1, device=dev)), 1)
    env.sim.reset_envs(env_mask, torch.cat((xy, z[:, None]), 1), quat, root_lin_vel=vel, joint_pos=q, joint_vel=qd)
