"""Deployment perturbations: each a named switch of the MuJoCo runtime, reported as its own sim2sim column.

Model switches change the MuJoCo model (contact softness, friction cone, integrator, friction, the physics
rate); runtime switches change what the policy sees or when its setpoints arrive (latency, training
observation noise, state-estimation errors after Section S8 of the paper).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from umv_lab.deploy.mujoco_model import ModelOptions
from umv_lab.errors import ConfigError, did_you_mean

GYRO_RANGE_DEG_S = 2000.0  # [E] full scale of common MEMS gyroscopes (e.g. Bosch BMI088); the paper gives none
MOCAP_HZ = 30.0  # Section S8: motion capture fused at 30 Hz


@dataclass(frozen=True)
class Perturbation:
    """One deployment condition (the defaults: the training simulator's, as far as MuJoCo allows)."""

    name: str
    description: str
    model: ModelOptions = field(default_factory=ModelOptions)
    physics_rate_factor: int = 1  # physics and PD this many times faster (same policy rate)
    latency_steps: int = 0  # policy steps between an observation and its setpoints reaching the PD
    obs_noise: bool = False  # the training config's observation noise (training_noise of each term)
    mocap_hz: float | None = None  # bike position/height seen through a held motion-capture stream
    height_map_drift: float | None = None  # random walk of the height-map offset [m / sqrt(s)]
    gyro_limit: float | None = None  # saturation of base_ang_vel [rad/s]
    randomize: bool = False  # the training's reset randomisation of friction and link masses, per episode


PERTURBATIONS: dict[str, Perturbation] = {
    p.name: p
    for p in (
        Perturbation("nominal", "the generated model and the training's solver options"),
        Perturbation(
            "training_dr",
            "the training's per-episode friction and link-mass randomisation (reset events), as umv eval has it",
            randomize=True,
        ),
        Perturbation(
            "soft_contact",
            "all contacts solref (0.08, 1.0), solimp (0.8, 0.95, 0.01): twice the tyres' time constant",
            ModelOptions(solref=(0.08, 1.0), solimp=(0.8, 0.95, 0.01, 0.5, 2.0)),
        ),
        Perturbation(
            "stiff_contact",
            "all contacts MuJoCo's defaults solref (0.02, 1.0), solimp (0.9, 0.95, 0.001)",
            ModelOptions(solref=(0.02, 1.0), solimp=(0.9, 0.95, 0.001, 0.5, 2.0)),
        ),
        Perturbation("pyramidal", "pyramidal friction cone (training: elliptic)", ModelOptions(cone="pyramidal")),
        Perturbation(
            "euler", "semi-implicit Euler integrator (training: implicitfast)", ModelOptions(integrator="euler")
        ),
        Perturbation("rk4", "RK4 integrator (training: implicitfast)", ModelOptions(integrator="rk4")),
        Perturbation("friction_0.5", "every geom's sliding friction x0.5", ModelOptions(friction_scale=0.5)),
        Perturbation("friction_1.6", "every geom's sliding friction x1.6", ModelOptions(friction_scale=1.6)),
        Perturbation("latency_1", "setpoints one policy step (20 ms) late", latency_steps=1),
        Perturbation("latency_2", "setpoints two policy steps (40 ms) late", latency_steps=2),
        Perturbation("obs_noise", "the training config's observation noise", obs_noise=True),
        Perturbation("physics_1khz", "physics and PD at 1 kHz (training: 200 Hz)", physics_rate_factor=5),
        Perturbation(
            "mocap_30hz", "bike position and height from a 30 Hz motion-capture stream, held", mocap_hz=MOCAP_HZ
        ),
        Perturbation("height_map_drift", "height-map offset drifting 0.05 m/sqrt(s)", height_map_drift=0.05),
        Perturbation(
            "gyro_saturation",
            f"gyro saturating at +-{GYRO_RANGE_DEG_S:.0f} deg/s",
            gyro_limit=GYRO_RANGE_DEG_S * 3.141592653589793 / 180.0,
        ),
        Perturbation("gyro_500dps", "gyro saturating at +-500 deg/s", gyro_limit=500.0 * 3.141592653589793 / 180.0),
    )
}


def perturbation(name: str) -> Perturbation:
    """The perturbation ``name``; a ConfigError naming the valid ones otherwise."""
    if name not in PERTURBATIONS:
        raise ConfigError(
            f"unknown perturbation '{name}'{did_you_mean(name, list(PERTURBATIONS))}; valid: {', '.join(PERTURBATIONS)}"
        )
    return PERTURBATIONS[name]


def with_physics_rate(p: Perturbation, physics_dt: float) -> ModelOptions:
    """The model options of ``p`` with the timestep of its physics rate."""
    return replace(p.model, timestep=physics_dt / p.physics_rate_factor)
