"""Configuration of the simulation layer."""

from __future__ import annotations

from dataclasses import dataclass

TYRE_SHAPES = ("mesh", "cylinder", "capsules")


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
    # The tyre's collision shape (``sim/tyre_shapes.py``): the asset's convex mesh (the paper's choice), a
    # cylinder, or a ring of ``tyre_capsules`` capsules standing in for a torus.
    tyre_shape: str = "mesh"  # one of TYRE_SHAPES
    tyre_capsules: int = 32
    # A coarser or finer tyre mesh than the asset's (64 sections x 9 profile points): 0 keeps the asset's.
    tyre_sections: int = 0
    tyre_profile_points: int = 0

    def __post_init__(self) -> None:
        if self.tyre_shape not in TYRE_SHAPES:
            raise ValueError(f"unknown sim.tyre_shape '{self.tyre_shape}'; valid: {', '.join(TYRE_SHAPES)}")
        if self.tyre_shape == "capsules" and self.tyre_capsules < 8:
            raise ValueError(f"sim.tyre_capsules must be at least 8, got {self.tyre_capsules}")
        if (self.tyre_sections or self.tyre_profile_points) and self.tyre_shape != "mesh":
            raise ValueError("sim.tyre_sections and sim.tyre_profile_points set a mesh tyre: give sim.tyre_shape=mesh")
        too_coarse = (self.tyre_sections != 0 and self.tyre_sections < 8) or (
            self.tyre_profile_points != 0 and self.tyre_profile_points < 3
        )
        if too_coarse:
            raise ValueError(
                f"a tyre mesh needs at least 8 sections and 3 profile points, got {self.tyre_sections} and "
                f"{self.tyre_profile_points}"
            )
