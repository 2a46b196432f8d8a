"""Configuration of the simulation layer."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class SimCfg:
    """How to build and step the N-world simulation.

    ``physics_dt * decimation`` is the policy period: 200 Hz physics under a 50 Hz policy by default
    (paper, Simulation and Control Loop).
    """

    num_envs: int = 64
    device: str = "cpu"
    physics_dt: float = 0.005
    decimation: int = 4
    robot_version: str = "locked"  # "locked" or "yoll"
    head: str = "box"  # "box" (most tasks) or "mesh" (kips)
    formulation: str = "twist"  # selects PD gains and action scales of Table S2
    num_obstacles: int = 0  # static boxes per world (tables, ring segments); sizes set at reset
    use_graph: bool = True  # capture the decimation loop in a Warp graph (CPU and CUDA)
    nconmax: int = 32  # contacts per world (a buffer shared by all worlds: nconmax x worlds)
    njmax: int = 64  # constraint rows per world
    solver_iterations: int = 20
    ls_iterations: int = 10
    ground_friction: float = 1.0
    # Mass/CoM randomisation: false pushes only the per-world masses, CoMs and inertias to MuJoCo-Warp and
    # keeps its derived constants (invweight0, subtree mass: constraint regularisation) at their nominal
    # values; true recomputes them (set_const) on every reset, which costs ~150 kernel launches a step.
    recompute_inertial_constants: bool = False
