"""Build a task's environment from its run configuration (and overrides)."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

from umv_lab.config.loader import apply_overrides, sim_cfg
from umv_lab.envs.manager_based_rl_env import ManagerBasedRlEnv
from umv_lab.sim.simulation import Simulation
from umv_lab.utils.seeding import seed_everything


def make_env(cfg: dict[str, Any], log: bool = True) -> ManagerBasedRlEnv:
    """Simulation plus managers for ``cfg`` (a composed run configuration)."""
    sim = Simulation(sim_cfg(cfg), log=log)
    env_cfg = copy.deepcopy(cfg["env"])
    return ManagerBasedRlEnv(env_cfg, sim, num_steps_per_env=int(cfg["agent"]["num_steps_per_env"]), log=log)


def build_env(cfg: dict[str, Any], overrides: Sequence[str] = (), log: bool = False) -> ManagerBasedRlEnv:
    """The env of run configuration ``cfg`` (a task's, ``compose_task``, or a checkpoint's, ``run_config_of``)
    with ``overrides`` applied to ``cfg`` in place (a saved resume directory dropped), after seeding every
    generator with ``agent.seed``: what play, eval and export run a policy in."""
    cfg["run"].pop("resume_dir", None)
    apply_overrides(cfg, list(overrides))
    seed_everything(int(cfg["agent"].get("seed", 0)))
    return make_env(cfg, log=log)
