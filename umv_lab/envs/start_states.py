"""Recorded robot states as the start of an evaluation (loop closure: kip up from kip-down end states) or of
training episodes (``recorded_state_init``: a kip up started along an open-loop kip).

A :class:`StartStates` holds the generalised coordinates and velocities of some worlds, exactly as the simulator
stores them (root pose and twist, then every joint), so writing them back through ``Simulation.reset_envs``
restores those worlds bit for bit. Every world of the simulator shares one origin (replicated with zero
spacing), so a state recorded in one world may start any world of an env of the same robot version.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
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

    def save(self, path: str, **extra: Any) -> None:
        """Write the states (and ``extra`` per-state arrays, such as ``time_since_trigger``) to an ``.npz`` file."""
        np.savez(
            path,
            joint_q=self.joint_q.numpy(),
            joint_qd=self.joint_qd.numpy(),
            joint_names=np.array(self.joint_names),
            **{k: np.asarray(v) for k, v in extra.items()},
        )

    @classmethod
    def load(cls, path: str) -> tuple[StartStates, dict[str, np.ndarray]]:
        """The states of an ``.npz`` file written by :meth:`save`, and its extra arrays."""
        try:
            data = np.load(path)
        except FileNotFoundError:
            raise FileNotFoundError(f"recorded start states: no file '{path}'") from None
        extra = {k: data[k] for k in data.files if k not in ("joint_q", "joint_qd", "joint_names")}
        states = cls(
            torch.from_numpy(data["joint_q"]),
            torch.from_numpy(data["joint_qd"]),
            tuple(str(n) for n in data["joint_names"]),
        )
        return states, extra

    @classmethod
    def load_along_stunt(cls, path: str) -> tuple[StartStates, torch.Tensor]:
        """The states of a file recorded along a stunt (``python -m umv_lab.capability.kip record=``) and each one's
        ``time_since_trigger (M,)`` [s]; ``ValueError`` for a file without those times."""
        states, extra = cls.load(path)
        if "time_since_trigger" not in extra:
            raise ValueError(f"recorded start states '{path}': no 'time_since_trigger' array (not written by record=)")
        return states, torch.as_tensor(extra["time_since_trigger"], dtype=torch.float32)

    def check_robot(self, env: Any) -> None:
        """Raise ``ValueError`` unless these states cover ``env``'s robot (same joints, same coordinates)."""
        robot = env.robot
        if tuple(robot.joint_names) != self.joint_names or robot.joint_q.shape[1] != self.joint_q.shape[1]:
            raise ValueError(
                f"recorded states cover joints {', '.join(self.joint_names)}; this env's robot has "
                f"{', '.join(robot.joint_names)}"
            )

    def apply(self, env: Any) -> dict[str, torch.Tensor]:
        """Put every world of ``env`` in one of these states (world i takes state ``i mod M``), clear the action
        history, and return the observations of that state."""
        if self.count == 0:
            raise ValueError("no recorded states to start from")
        self.check_robot(env)
        n, dev = env.num_envs, env.robot.joint_q.device
        everyone = torch.ones(n, dtype=torch.bool, device=dev)
        pick = torch.arange(n, device=dev) % self.count
        write_states(env, everyone, pick, self.joint_q.to(dev), self.joint_qd.to(dev))
        env.action_manager.reset(everyone)
        env.obs = env.observation_manager.compute()
        return env.obs


def write_states(env: Any, env_mask: torch.Tensor, pick: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> None:
    """Put the worlds in ``env_mask (N,)`` in the states ``pick (N,)`` indexes in ``q (M, coords)``, ``qd (M, dofs)``
    (recorded states on the env's device); the other worlds stay untouched. No host synchronisation."""
    robot = env.robot
    q, qd = q[pick], qd[pick]
    env.sim.reset_envs(
        env_mask, q[:, 0:3], q[:, 3:7], qd[:, 0:3], qd[:, 3:6], q[:, robot.coord_idx], qd[:, robot.dof_idx]
    )
