"""Shared fixtures: simulations are expensive to build (graph capture), so tests share them."""

from __future__ import annotations

import os

import pytest
import torch

os.environ.setdefault("GIT_PYTHON_REFRESH", "quiet")


@pytest.fixture(scope="session")
def sim3():
    """Three worlds of the locked robot on the CPU (graph-captured), reset to rest before each use."""
    from umv_lab.sim.config import SimCfg
    from umv_lab.sim.simulation import Simulation

    return Simulation(SimCfg(num_envs=3, device="cpu", formulation="twist"), log=False)


@pytest.fixture()
def fresh_sim(sim3):
    """``sim3`` with every world at rest in its default pose and nominal physics."""
    everyone = torch.ones(3, dtype=torch.bool)
    restore_nominal(sim3.randomizer, everyone)
    sim3.reset_all_to_default()
    sim3.set_joint_targets(torch.zeros(3, 4), torch.zeros(3, 4))
    return sim3


def restore_nominal(rnd, mask) -> None:
    """Undo every randomisation of the worlds in ``mask``."""
    n = mask.shape[0]
    n_b = rnd.nominal_mass.shape[1]
    n_a = len(rnd.sim.actuator.joint_names)
    rnd.set_friction(mask, rnd.nominal_mu[:, 0].clone())
    rnd.set_mass_scale(mask, torch.ones(n, n_b))
    rnd.set_com_offset(mask, torch.zeros(n, n_b, 3))
    rnd.set_motor_strength(mask, torch.ones(n, n_a))
    rnd.set_pd_gain_scale(mask, torch.ones(n, n_a), torch.ones(n, n_a))
    rnd.set_joint_friction(mask, torch.zeros(n, len(rnd.sim.robot.joint_names)))
    rnd.set_action_delay(mask, torch.zeros(n, dtype=torch.long))
    rnd.set_gear_ratios(mask, rnd.sim.actuator.gear_nominal.repeat(n, 1))
