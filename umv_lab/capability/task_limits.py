"""A task's limits on the robot's own state, evaluated on a bare ``Simulation`` for the open-loop probes.

The terminations of Table S9 that read only the robot (joint ranges and speeds, motor effort, joint power, tyre
impact, bike or head on the ground), taken from the task's YAML with their parameters and run through the same
registered term functions the task's env runs, so that a probe can search inside what the task allows (its late
switch-ons included: the evaluation runs every termination). Terms that read a command or a reference (deviation
from it, time-outs) are left out: a probe has neither.
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError

STATE_TERMS = (
    "joint_pos_limit",
    "joint_vel_limit",
    "motor_effort_limit",
    "mechanical_power_limit",
    "wheel_contact_force_limit",
    "body_contact",
)


class SimView:
    """What the state terminations read of an env (``sim``, ``robot``, ``device``, ``tensor_cache``), for a bare
    simulation."""

    def __init__(self, sim: Any) -> None:
        self.sim, self.robot = sim, sim.robot
        self.num_envs, self.device = sim.num_envs, sim.torch_device
        self.tensor_cache: dict = {}


class TaskLimits:
    """The state terminations of ``task`` on ``sim``: ``names`` and ``__call__() -> (N, len(names))`` bool."""

    def __init__(self, sim: Any, task: str) -> None:
        from umv_lab.config.loader import compose_task
        from umv_lab.managers.registry import registered

        terms = compose_task(task)["env"].get("terminations") or {}
        library = registered("termination")
        self.terms = [
            (name, library[term["func"]], dict(term.get("params") or {}))
            for name, term in terms.items()
            if term.get("func") in STATE_TERMS
        ]
        if not self.terms:
            raise ConfigError(f"task {task} has no state terminations ({', '.join(STATE_TERMS)}) to keep inside")
        self.names = tuple(name for name, _, _ in self.terms)
        self.view = SimView(sim)

    def __call__(self) -> torch.Tensor:
        return torch.stack([func(self.view, **params) for _, func, params in self.terms], 1)
