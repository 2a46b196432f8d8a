"""Action terms: scaled joint setpoints (paper, Joint and Action Spaces; Table S2)."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.registry import register
from umv_lab.robot import params as robot_params


@register("action", "joint_setpoints")
class JointSetpointAction:
    """``q_des = k_a * a`` for position joints (steering, head, neck), ``qd_des = k_a * a`` for velocity
    joints (rear wheel). Scales default to the formulation's row of Table S2(A); ``scales`` overrides.
    """

    def __init__(self, env: Any, joints: list | None = None, scales: dict | None = None) -> None:
        self.sim = env.sim
        act = self.sim.actuator
        self.joints = tuple(joints or act.joint_names)
        unknown = [j for j in self.joints if j not in act.joint_names]
        if unknown:
            raise ConfigError(f"actions: unknown joints {unknown}; actuated joints: {', '.join(act.joint_names)}")
        table = {j: robot_params.ACTION_SCALES[self.sim.cfg.formulation][j] for j in self.joints}
        for j in scales or {}:
            if j not in self.joints:
                raise ConfigError(f"actions: scale given for '{j}', which is not among {', '.join(self.joints)}")
        table.update({j: float(v) for j, v in (scales or {}).items()})
        dev = self.sim.torch_device
        self.action_dim = len(self.joints)
        self.scales = torch.tensor([table[j] for j in self.joints], device=dev)
        self.columns = torch.tensor([act.joint_names.index(j) for j in self.joints], device=dev)
        is_vel = [j in robot_params.VELOCITY_JOINTS for j in self.joints]
        self.velocity_mask = torch.tensor(is_vel, device=dev)
        self._pos = torch.zeros(env.num_envs, len(act.joint_names), device=dev)
        self._vel = torch.zeros_like(self._pos)

    def apply(self, action: torch.Tensor) -> torch.Tensor:
        """Write setpoints to the actuators; returns the processed setpoints ``(N, dim)``."""
        setpoint = action * self.scales
        zero = torch.zeros_like(setpoint)
        self._pos[:, self.columns] = torch.where(self.velocity_mask, zero, setpoint)
        self._vel[:, self.columns] = torch.where(self.velocity_mask, setpoint, zero)
        self.sim.set_joint_targets(self._pos, self._vel)
        return setpoint

    def describe(self) -> dict[str, Any]:
        kinds = ["velocity" if j in robot_params.VELOCITY_JOINTS else "position" for j in self.joints]
        return {
            "joints": list(self.joints),
            "scales": self.scales.tolist(),
            "offsets": [0.0] * self.action_dim,
            "setpoint_kind": kinds,
        }
