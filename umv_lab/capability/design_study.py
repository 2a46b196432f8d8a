"""The companion paper's design study on the simulator: best standing jump against gear ratios and masses.

Every design (fin and head gear ratios, head/neck/bike masses) gets its own population of worlds
in one simulation and its own cross-entropy search over the same jump profiles as ``umv robot
check``; the CoM apex of each design's best jump is set beside the published one
(``umv_lab/robot/data``).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import torch

from umv_lab.capability.cem import cross_entropy_search
from umv_lab.capability.jumps import PROFILE_DIM, STANDING, JumpRig, Rollout, standing_scores
from umv_lab.robot import params as robot_params

DATA_DIR = Path(robot_params.__file__).parent / "data"
FIN_GROUP, HEAD_GROUP = "A0+A1", "A2+A3"  # the locked robot's fin and head drive groups
MASS_LINKS = {"m_0": "head", "m_1": "neck", "m_2": "bike"}  # the study's masses and our links
GEAR_GRID = {  # a coarse grid of the published 10 x 10 (linspace(1, 30, 10)), plus the selected ratios
    "alpha": (1.0, 4.222, 7.444, robot_params.FIN_GEAR, 20.333, 30.0),
    "beta": (1.0, 7.444, robot_params.HEAD_GEAR, 30.0),
}
JUMP_CLEARANCE = 0.05  # m: a best "jump" whose tyres never clear this is no jump (a hop from a head swing)
MASS_STEPS = {"m_0": (11.943, 16.443), "m_1": (1.315, 3.315), "m_2": (2.69, 8.69)}  # the published end points


@dataclass(frozen=True)
class Design:
    """One point of the study: fin (alpha) and head (beta) gear ratios, and the three masses [kg]."""

    alpha: float
    beta: float
    m_0: float
    m_1: float
    m_2: float
    varied: str  # "gear", "m_0", "m_1", "m_2" or "default"


def nominal_masses() -> dict[str, float]:
    """The locked robot's head, neck and bike masses (the study's m_0, m_1, m_2)."""
    links = {link.name: link.mass for link in robot_params.UMV.links_for("locked")}
    return {m: links[name] for m, name in MASS_LINKS.items()}


def designs() -> list[Design]:
    """The gear-ratio grid at nominal masses, then each mass at its published end points."""
    m = nominal_masses()
    out = [Design(a, b, m["m_0"], m["m_1"], m["m_2"], "gear") for a in GEAR_GRID["alpha"] for b in GEAR_GRID["beta"]]
    for name, values in MASS_STEPS.items():
        for v in values:
            out.append(Design(robot_params.FIN_GEAR, robot_params.HEAD_GEAR, **{**m, name: v}, varied=name))
    return out


def _apply(rig: JumpRig, plan: list[Design], population: int) -> None:
    """Write each design's gear ratios and masses into its block of ``population`` worlds."""
    sim = rig.sim
    act, lay, dev = sim.actuator, sim.layout, sim.torch_device
    everyone = torch.ones(rig.num_envs, dtype=torch.bool, device=dev)
    gear = act.gear_nominal.repeat(rig.num_envs, 1)
    scale = torch.ones(rig.num_envs, lay.bodies_per_world, device=dev)
    nominal = nominal_masses()
    fin, head = act.group_names.index(FIN_GROUP), act.group_names.index(HEAD_GROUP)
    for k, d in enumerate(plan):
        rows = slice(k * population, (k + 1) * population)
        gear[rows, fin], gear[rows, head] = d.alpha, d.beta
        for m, link in MASS_LINKS.items():
            scale[rows, lay.body_names.index(link)] = getattr(d, m) / nominal[m]
    sim.randomizer.set_gear_ratios(everyone, gear)
    sim.randomizer.set_mass_scale(everyone, scale)


def run_design_study(
    device: str = "cpu", population: int = 32, iterations: int = 16, seed: int = 0, log: bool = True
) -> list[dict]:
    """Optimise a standing jump for every design; one row per design with its apex and clearance."""
    plan = designs()
    rig = JumpRig(len(plan) * population, device, log=log)
    _apply(rig, plan, population)
    scenario = STANDING

    def evaluate(p: torch.Tensor) -> torch.Tensor:
        return standing_scores(rig.rollout(p, scenario))

    def say(it: int, best: torch.Tensor) -> None:
        if log:
            print(f"[design study] iteration {it + 1}/{iterations}: best apex median {float(best.median()):.3f} m")

    result = cross_entropy_search(
        evaluate,
        designs=len(plan),
        dim=PROFILE_DIM,
        population=population,
        iterations=iterations,
        elites=max(4, population // 8),
        seed=seed,
        device=rig.dev,
        log=say,
    )
    best = result.best_params.repeat_interleave(population, 0)
    ro: Rollout = rig.rollout(best, scenario)
    first = torch.arange(len(plan), device=rig.dev) * population
    apex = ro.com_z[:, first].max(0).values
    clearance = ro.clearance[:, first].max(0).values
    rest = ro.com_z[0, first]
    rows = []
    for k, d in enumerate(plan):
        rows.append(
            {
                **d.__dict__,
                "com_apex": round(float(apex[k]), 4),
                "com_rest": round(float(rest[k]), 4),
                "clearance": round(float(clearance[k]), 4),
                "jumps": bool(clearance[k] >= JUMP_CLEARANCE),
            }
        )
    return rows


def published() -> dict[str, list[dict[str, float]]]:
    """The published study: ``gear`` rows (h_com_star, gr_alpha, gr_beta) and ``mass`` rows (varied, ...)."""
    with (DATA_DIR / "design_study_gear_ratios.csv").open() as f:
        gear = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    with (DATA_DIR / "design_study_masses.csv").open() as f:
        mass = [{k: (v if k == "varied" else float(v)) for k, v in row.items()} for row in csv.DictReader(f)]
    return {"gear": gear, "mass": mass}
