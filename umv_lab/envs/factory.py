"""Build a task's environment from its run configuration."""

from __future__ import annotations

import copy
from typing import Any

from umv_lab.config.loader import sim_cfg
from umv_lab.envs.manager_based_rl_env import ManagerBasedRlEnv
from umv_lab.sim.simulation import Simulation


def make_env(cfg: dict[str, Any], log: bool = True) -> ManagerBasedRlEnv:
    """Simulation plus managers for ``cfg`` (a composed run configuration)."""
    sim = Simulation(sim_cfg(cfg), log=log)
    env_cfg = copy.deepcopy(cfg["env"])
    return ManagerBasedRlEnv(env_cfg, sim, num_steps_per_env=int(cfg["agent"]["num_steps_per_env"]), log=log)
