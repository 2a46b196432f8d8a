"""Recorded robot states as the start of another evaluation (loop closure: kip up from kip-down end states).

A :class:`StartStates` holds the generalised coordinates and velocities of some worlds, exactly as the simulator
stores them (root pose and twist, then every joint), so writing them back through ``Simulation.reset_envs``
restores those worlds bit for bit. Every world of the simulator shares one origin (replicated with zero
spacing), so a state recorded in one world may start any world of an env of the same robot version.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch


@dataclass
class StartStates:
    """``joint_q (M, coords)`` and ``joint_qd (M, dofs)`` of M recorded worlds, and the joint names they cover."""

    joint_q: torch.Tensor
    joint_qd: torch.Tensor
    joint_names: tuple[str, ...]

    @property
    def count(self) -> int:
        return int(self.joint_q.shape[0])

    @classmethod
    def capture(cls, env: Any, env_mask: torch.Tensor | None = None) -> StartStates:
        """The current state of the worlds in ``env_mask (N,)`` (all when None), on the host."""
        robot = env.robot
        rows = slice(None) if env_mask is None else env_mask.to(robot.joint_q.device)
        return cls(
            robot.joint_q[rows].detach().cpu().clone(),
            robot.joint_qd[rows].detach().cpu().clone(),
            tuple(robot.joint_names),
        )

    def apply(self, env: Any) -> dict[str, torch.Tensor]:
        """Put every world of ``env`` in one of these states (world i takes state ``i mod M``), clear the action
        history, and return the observations of that state."""
        if self.count == 0:
            raise ValueError("no recorded states to start from")
        robot = env.robot
        if tuple(robot.joint_names) != self.joint_names or robot.joint_q.shape[1] != self.joint_q.shape[1]:
            raise ValueError(
                f"recorded states cover joints {', '.join(self.joint_names)}; this env's robot has "
                f"{', '.join(robot.joint_names)}"
            )
        n, dev = env.num_envs, robot.joint_q.device
        pick = torch.arange(n) % self.count
        q, qd = self.joint_q[pick].to(dev), self.joint_qd[pick].to(dev)
        everyone = torch.ones(n, dtype=torch.bool, device=dev)
        env.sim.reset_envs(
            everyone,
            q[:, 0:3],
            q[:, 3:7],
            qd[:, 0:3],
            qd[:, 3:6],
            q[:, robot.coord_idx],
            qd[:, robot.dof_idx],
        )
        env.action_manager.reset(everyone)
        env.obs = env.observation_manager.compute()
        return env.obs
