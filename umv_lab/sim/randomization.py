"""Per-world domain randomisation of the physics (Table S8(A)), written where the solver reads it.

Each setter changes only the worlds in ``env_mask (N,)`` (values cover all N worlds; rows of other
worlds are ignored, so no host synchronisation is needed) and notifies the solver with the right
``newton.ModelFlags``, so the change reaches MuJoCo-Warp's per-world model and the captured graph,
which reads the same arrays. Mass and CoM changes skip MuJoCo's derived constants unless
``SimCfg.recompute_inertial_constants`` (see ``Simulation.notify_inertial``). Nominal values are
kept so that scales never compound across resets.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import newton
import torch
import warp as wp

if TYPE_CHECKING:
    from umv_lab.sim.simulation import Simulation


def _where(mask: torch.Tensor, new: torch.Tensor, old: torch.Tensor) -> torch.Tensor:
    return torch.where(mask.view(-1, *([1] * (old.dim() - 1))), new, old)


class PhysicsRandomizer:
    """Setters for friction, link masses, CoM offsets, motor strength, PD gains, joint friction, delay, gear ratios."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        m, lay, n = sim.model, sim.layout, sim.num_envs
        dev = sim.torch_device
        self._mu = wp.to_torch(m.shape_material_mu)
        shapes = torch.arange(n, device=dev).unsqueeze(1) * lay.shapes_per_world
        self.robot_shapes = shapes + torch.as_tensor(lay.robot_shape_local, device=dev).unsqueeze(0)  # (N, S)
        self._mass = wp.to_torch(m.body_mass).view(n, lay.bodies_per_world)
        self._inv_mass = wp.to_torch(m.body_inv_mass).view(n, lay.bodies_per_world)
        self._inertia = wp.to_torch(m.body_inertia).view(n, lay.bodies_per_world, 3, 3)
        self._inv_inertia = wp.to_torch(m.body_inv_inertia).view(n, lay.bodies_per_world, 3, 3)
        self._com = wp.to_torch(m.body_com).view(n, lay.bodies_per_world, 3)
        self._friction = wp.to_torch(m.joint_friction).view(n, lay.dofs_per_world)
        self._armature = wp.to_torch(m.joint_armature).view(n, lay.dofs_per_world)
        self.nominal_mass = self._mass.clone()
        self.nominal_inertia = self._inertia.clone()
        self.nominal_com = self._com.clone()
        self.nominal_mu = self._mu[self.robot_shapes].clone()
        self.dof_idx = sim.robot.dof_idx

    def set_friction(self, env_mask: torch.Tensor, mu: torch.Tensor) -> None:
        """Friction coefficient ``(N,)`` of the robot's collision shapes (tyres take priority on contact)."""
        current = self._mu[self.robot_shapes]
        self._mu[self.robot_shapes] = _where(env_mask, mu.unsqueeze(1).expand_as(current), current)
        self.sim.notify(newton.ModelFlags.SHAPE_PROPERTIES)

    def set_mass_scale(self, env_mask: torch.Tensor, scale: torch.Tensor) -> None:
        """Scale link masses and inertias by ``scale (N, B)`` (or ``(N, 1)``) from their nominal values."""
        scale = scale.expand_as(self.nominal_mass)
        mass = self.nominal_mass * scale
        inertia = self.nominal_inertia * scale[..., None, None]
        inv_mass = torch.where(mass > 0, 1.0 / mass.clamp(min=1e-9), torch.zeros_like(mass))
        self._mass.copy_(_where(env_mask, mass, self._mass))
        self._inv_mass.copy_(_where(env_mask, inv_mass, self._inv_mass))
        self._inertia.copy_(_where(env_mask, inertia, self._inertia))
        self._inv_inertia.copy_(_where(env_mask, torch.linalg.inv_ex(inertia).inverse, self._inv_inertia))
        self.sim.notify_inertial()

    @property
    def com_offset(self) -> torch.Tensor:
        """``(N, B, 3)`` [m]: each link's centre of mass from its nominal position (what ``set_com_offset`` drew)."""
        return self._com - self.nominal_com

    def set_com_offset(self, env_mask: torch.Tensor, offset: torch.Tensor) -> None:
        """Shift link centres of mass by ``offset (N, B, 3)`` [m] from their nominal positions."""
        self._com.copy_(_where(env_mask, self.nominal_com + offset, self._com))
        self.sim.notify_inertial()

    def set_motor_strength(self, env_mask: torch.Tensor, scale: torch.Tensor) -> None:
        """Scale actuator torque (command and limit) by ``scale (N, A)``."""
        act = self.sim.actuator
        act.strength.copy_(_where(env_mask, scale, act.strength))

    def set_pd_gain_scale(self, env_mask: torch.Tensor, kp_scale: torch.Tensor, kd_scale: torch.Tensor) -> None:
        """Scale the PD gains ``(N, A)`` from the formulation's nominal gains."""
        act = self.sim.actuator
        act.kp.copy_(_where(env_mask, act.kp_nominal * kp_scale, act.kp))
        act.kd.copy_(_where(env_mask, act.kd_nominal * kd_scale, act.kd))

    def set_joint_friction(self, env_mask: torch.Tensor, friction: torch.Tensor) -> None:
        """Coulomb friction torque ``(N, J)`` [Nm] of every joint (MuJoCo frictionloss)."""
        rows = self._friction.clone()
        rows[:, self.dof_idx] = friction
        self._friction.copy_(_where(env_mask, rows, self._friction))
        self.sim.notify(newton.ModelFlags.JOINT_DOF_FORCE_PROPERTIES)

    def set_gear_ratios(self, env_mask: torch.Tensor, gear: torch.Tensor) -> None:
        """Gear ratios ``(N, G)`` of the drive groups (design studies): motor envelope and reflected rotor inertia."""
        act = self.sim.actuator
        act.gear_ratio.copy_(_where(env_mask, gear, act.gear_ratio))
        dofs = torch.tensor([self.sim.layout.dof_index[j] for j in act.joint_names], device=gear.device)
        rows = self._armature.clone()
        rows[:, dofs] = act.reflected_inertia(act.gear_ratio)
        self._armature.copy_(_where(env_mask, rows, self._armature))
        self.sim.notify(newton.ModelFlags.JOINT_DOF_INERTIAL_PROPERTIES)

    def set_action_delay(self, env_mask: torch.Tensor, steps: torch.Tensor) -> None:
        """Delay (in policy steps, 0 or 1) between a policy action and the setpoint it produces."""
        act = self.sim.actuator
        act.delay_steps.copy_(_where(env_mask, steps.long().clamp(0, 1), act.delay_steps))
