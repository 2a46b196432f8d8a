"""Pose reaching (kip up, kip down; paper Table 1 rows 8-9, Tables S1, S4, S8-S10): every term of the feature.

- ``stunt_trigger``: the command ``c_stunt`` (Table S1(B)), 0 before and 1 after a trigger time drawn per episode.
- Rewards of Table S4, each gated by the trigger (``active``: ``before`` weights the term by ``1 - c``, ``after``
  by ``c``, ``always`` not at all): contact indicators from the head and wheel contact forces (peak over the
  step's substeps), the signed orientation terms (projected gravity's z of the base and of the head: +1 inverted,
  -1 upright; the paper's ``|g_z|`` is 1 in both poses), zero forward speed and zero yaw rate kernels.
- Terminations of Table S9's pose column that the kind modules lack: the inverted roll limit, the motor
  velocity limit and the neck/head joint torque limit (their Table S10 ramps use ``termination_param_ramp``).

Readings and thresholds: ``docs/kip_tasks.md``.
"""

from __future__ import annotations

import math
from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.registry import register
from umv_lab.mdp import kernels
from umv_lab.mdp.indexing import actuator_columns, cached_tensor, contact_columns
from umv_lab.mdp.rewards import contact_force_above
from umv_lab.mdp.sampling import uniform
from umv_lab.utils.math import quat_rotate_inverse

ACTIVE = ("before", "after", "always")
WHEELS = ("front_wheel", "rear_wheel")


@register("command", "stunt_trigger")
class StuntTrigger:
    """``c_stunt (N, 1)``: 0 until a trigger time drawn from ``U[trigger_s]`` at each reset, 1 from then on.

    ``elapsed`` is the episode time [s] as of the latest step; ``trigger_time`` the episode's draw;
    ``time_since_trigger = elapsed - trigger_time`` (negative before the trigger).
    """

    def __init__(self, env: Any, trigger_s: list | tuple = (0.5, 2.0)) -> None:
        if len(trigger_s) != 2 or float(trigger_s[0]) > float(trigger_s[1]) or float(trigger_s[0]) < 0.0:
            raise ConfigError(f"commands: stunt_trigger trigger_s must be [lo, hi] with 0 <= lo <= hi, got {trigger_s}")
        self.env = env
        n, dev = env.num_envs, env.device
        self.trigger_s = (float(trigger_s[0]), float(trigger_s[1]))
        self.elapsed = torch.zeros(n, device=dev)
        self.trigger_time = torch.zeros(n, device=dev)
        self.command = torch.zeros(n, 1, device=dev)
        self._fired = torch.zeros(n, dtype=torch.bool, device=dev)  # start the next episode already triggered
        self._fired_since = torch.zeros(n, device=dev)  # ... this long [s] ago
        self.reset(torch.ones(n, dtype=torch.bool, device=dev))

    @property
    def time_since_trigger(self) -> torch.Tensor:
        """``elapsed - trigger_time`` ``(N,)`` [s]."""
        return self.elapsed - self.trigger_time

    def set_trigger_range(self, trigger_s: tuple[float, float]) -> None:
        """Draw later episodes' trigger times from ``U[trigger_s]`` (an evaluation fixes them)."""
        self.trigger_s = (float(trigger_s[0]), float(trigger_s[1]))

    def start_fired(self, env_mask: torch.Tensor, since: torch.Tensor) -> None:
        """Start the worlds in ``env_mask (N,)`` (being reset: events run before the commands' reset) with the
        trigger fired ``since (N,)`` seconds ago, as if their episode began mid-stunt (``recorded_state_init``)."""
        self._fired |= env_mask
        self._fired_since.copy_(torch.where(env_mask, since, self._fired_since))

    def _refresh(self) -> None:
        self.command[:, 0] = (self.elapsed >= self.trigger_time).float()

    def update(self, dt: float) -> None:
        self.elapsed += dt
        self._refresh()

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        draw = uniform(self.env.num_envs, self.trigger_s, self.env.device)
        draw = torch.where(self._fired, -self._fired_since, draw)
        self.trigger_time.copy_(torch.where(env_mask, draw, self.trigger_time))
        self._fired &= ~env_mask
        self.elapsed.masked_fill_(env_mask, 0.0)
        self._refresh()
        return {}

    def describe(self) -> dict[str, Any]:
        return {"layout": ["c_stunt (0 before the trigger, 1 after)"], "trigger_s": list(self.trigger_s)}


def stunt_gate(env: Any, command: str, active: str) -> torch.Tensor | float:
    """The weight ``(N,)`` of a term active ``before`` or ``after`` the trigger of ``command`` (1.0 for ``always``)."""
    if active == "always":
        return 1.0
    c = env.command_manager.get(command)[:, 0]
    if active == "after":
        return c
    if active == "before":
        return 1.0 - c
    raise ConfigError(f"rewards: active must be one of {', '.join(ACTIVE)}, got '{active}'")


def _forces(env: Any) -> tuple[torch.Tensor, torch.Tensor]:
    """Head contact force ``(N,)`` and the two wheels' ``(N, 2)`` [N] (peak over the step's substeps)."""
    peak = env.sim.contacts.peak
    return peak[:, env.sim.contacts.column("head")], peak[:, contact_columns(env, WHEELS)]


def head_projected_gravity(env: Any) -> torch.Tensor:
    """Gravity direction in the head frame ``(N, 3)`` (z is -1 with the head level and upright)."""
    # a Python int: indexing with a 0-dim CUDA tensor reads it back to the host (.item()), which a CUDA-graph
    # capture forbids (the kip tasks' env step fell back to eager stepping on the GPU until 2026-12-25)
    quat = env.robot.body_quat[:, env.robot.body_index("head")]
    return quat_rotate_inverse(quat, env.robot.gravity_w)


@register("reward")
def upside_down_contacts(
    env: Any,
    head_threshold: float = 5.0,
    wheel_threshold: float = 5.0,
    command: str = "stunt",
    active: str = "before",
) -> torch.Tensor:
    """``I(F_head > eps1) I(F_wheels <= eps2)``: the head on the ground, neither wheel (Table S4(A))."""
    return _contact_state(env, True, head_threshold, wheel_threshold) * stunt_gate(env, command, active)


@register("reward")
def upright_contacts(
    env: Any,
    head_threshold: float = 5.0,
    wheel_threshold: float = 5.0,
    command: str = "stunt",
    active: str = "after",
) -> torch.Tensor:
    """``I(F_head <= eps3) I(F_wheels > eps4)``: both wheels on the ground, the head off it (Table S4(B))."""
    return _contact_state(env, False, head_threshold, wheel_threshold) * stunt_gate(env, command, active)


def _contact_state(env: Any, on_head: bool, head_threshold: float, wheel_threshold: float) -> torch.Tensor:
    """1 where the robot rests on its head with no wheel down (``on_head``) or on both wheels with the head
    up, else 0 ``(N,)``."""
    head, wheels = _forces(env)
    if on_head:
        return ((head > head_threshold) & (wheels <= wheel_threshold).all(1)).float()
    return ((head <= head_threshold) & (wheels > wheel_threshold).all(1)).float()


@register("reward")
def head_contact_above(
    env: Any, threshold: float = 100.0, command: str = "stunt", active: str = "after"
) -> torch.Tensor:
    """``I(F_head > eps5)``: a hard head contact (Table S4(B) penalty, negative weight)."""
    return contact_force_above(env, ["head"], threshold) * stunt_gate(env, command, active)


@register("reward")
def base_gravity_z(env: Any, sign: float = 1.0, command: str = "stunt", active: str = "before") -> torch.Tensor:
    """``sign * g_z`` of the base: ``sign=1`` rewards the inverted pose (+1), ``-1`` the upright one (Table S4)."""
    return sign * env.robot.projected_gravity[:, 2] * stunt_gate(env, command, active)


@register("reward")
def head_gravity_z(env: Any, sign: float = -1.0, command: str = "stunt", active: str = "after") -> torch.Tensor:
    """``sign * g_head,z``: ``sign=-1`` rewards the head upright and level (Table S4(B))."""
    return sign * head_projected_gravity(env)[:, 2] * stunt_gate(env, command, active)


@register("reward")
def lin_vel_x_zero_exp(env: Any, sigma: float = 1.0, command: str = "stunt", active: str = "after") -> torch.Tensor:
    """``exp(-|v_x| / sigma^2)``: zero forward speed of the base (Table S4(B))."""
    return kernels.exp_kernel(env.robot.root_lin_vel_b[:, 0], sigma) * stunt_gate(env, command, active)


@register("reward")
def yaw_rate_zero_exp(env: Any, sigma: float = 1.0, command: str = "stunt", active: str = "after") -> torch.Tensor:
    """``exp(-|omega_z| / sigma^2)``: zero yaw rate of the base (Table S4(B) "heading tracking")."""
    return kernels.exp_kernel(env.robot.root_ang_vel_w[:, 2], sigma) * stunt_gate(env, command, active)


@register("termination")
def base_roll_limit(env: Any, limit: float = 1.0) -> torch.Tensor:
    """The base rolled sideways beyond ``limit`` [rad] (``|g_y| > sin(limit)``): Table S9's inverted roll limit,
    which holds upright as well (``g_y`` does not depend on being upside down)."""
    return env.robot.projected_gravity[:, 1].abs() > math.sin(min(limit, math.pi / 2))


def no_load_speed(env: Any) -> torch.Tensor:
    """No-load speed ``(G,)`` [rad/s] of each drive group's motor at the battery's open-circuit voltage."""
    act = env.sim.actuator
    return cached_tensor(
        env,
        ("no_load_speed",),
        lambda: (act.battery.open_circuit_voltage / act.torque_constant).tolist(),
        torch.float,
    )


@register("termination")
def motor_velocity_limit(env: Any, ratio: float = 1.0) -> torch.Tensor:
    """A motor shaft faster than ``ratio`` times its no-load speed (Table S9(c) motor velocity limit)."""
    return (env.sim.actuator.motor_speed.abs() > ratio * no_load_speed(env)).any(1)


@register("termination")
def joint_torque_limit(env: Any, joints: list, ratio: float = 1.0) -> torch.Tensor:
    """An applied torque of ``joints`` beyond ``ratio`` times the joint's stall torque (all its motors at their
    current limit): Table S9(c) neck and head joint torque limits."""
    act = env.sim.actuator
    cols = actuator_columns(env, joints)
    return (act.tau[:, cols].abs() > ratio * act.stall_torque[cols]).any(1)
