"""``umv bench fidelity``: what a change to the physics does to the contacts, in scripted motions without a policy.

Two probes, one simulation (one world each), the PD law holding the crouched pose and the steering straight:
- **drop**: the robot level, released with both tyres ``heights`` above the ground: the peak contact force on
  the wheels (the "350 N" and impact terms read it) and the root height once settled;
- **roll**: the robot on the ground, given ``roll_speed`` forward and the rear wheel's velocity setpoint at that
  speed, for ``roll_seconds``; upright: the speed it keeps and the rear axle's height jitter (a faceted tyre
  bumps it); started leaning ``ROLL_LEAN``: how far it has leant by then (it capsizes without steering; the
  tyre's section decides how the contact of a leaning bike moves).

Each probe prints its figures; ``docs/benchmarks.md`` compares tyre shapes with them. Any ``sim.*`` override
(``sim.tyre_shape=cylinder``, ``sim.solver_iterations=5``, ...) applies.
"""

from __future__ import annotations

import math
from typing import Any

import torch

from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg

DROP_HEIGHTS = (0.5, 1.0)  # m, tyre bottoms above the ground at release
ROLL_SPEED = 3.0  # m/s
ROLL_SECONDS = 1.0
ROLL_LEAN = 0.05  # rad: the rolling bike starts leaning this much, so its capsize shows how the tyre's section acts


def _quat_roll(angle: torch.Tensor) -> torch.Tensor:
    """xyzw quaternions ``(N, 4)`` of a roll of ``angle (N,)`` about x."""
    zero = torch.zeros_like(angle)
    return torch.stack((torch.sin(angle / 2), zero, zero, torch.cos(angle / 2)), dim=1)


def tyre_description(cfg: SimCfg) -> str:
    """The tyre collision model of ``cfg`` in words: ``mesh 64 x 9``, ``cylinder``, ``32 capsules``."""
    if cfg.tyre_shape == "capsules":
        return f"{cfg.tyre_capsules} capsules"
    if cfg.tyre_shape == "mesh":
        t = robot_params.UMV.tyre
        return f"mesh {cfg.tyre_sections or t.sections} x {cfg.tyre_profile_points or t.profile_points}"
    return cfg.tyre_shape


def run_fidelity(
    sim_cfg: dict[str, Any] | None = None,
    heights: tuple[float, ...] = DROP_HEIGHTS,
    roll_speed: float = ROLL_SPEED,
    roll_seconds: float = ROLL_SECONDS,
    device: str = "cpu",
) -> dict[str, Any]:
    """Drop and roll probes on a simulation built from ``sim_cfg`` (SimCfg fields); returns their figures."""
    from umv_lab.sim.simulation import Simulation

    fields = dict(sim_cfg or {})
    fields.update(num_envs=len(heights) + 2, device=device, num_obstacles=0)
    fields.setdefault("formulation", robot_params.NOMINAL_FORMULATION)
    sim = Simulation(SimCfg(**fields), log=False)
    r, dev, n = sim.robot, sim.torch_device, sim.num_envs
    dt = sim.cfg.physics_dt * sim.cfg.decimation
    drops = len(heights)
    roll, lean_w = drops, drops + 1  # the two last worlds roll (upright, leaning), the others drop
    rolling = slice(drops, n)
    pos = torch.zeros(n, 3, device=dev)
    pos[:, 2] = robot_params.UMV.spawn_height
    pos[:drops, 2] += torch.tensor(heights, device=dev)
    vel = torch.zeros(n, 3, device=dev)
    vel[rolling, 0] = roll_speed
    joint_vel = torch.zeros(n, len(r.joint_names), device=dev)
    omega = roll_speed / robot_params.UMV.wheel_radius
    for wheel in ("q_w", "q_f"):
        if wheel in r.joint_names:
            joint_vel[rolling, r.joint_index(wheel)] = omega
    lean0 = torch.zeros(n, device=dev)
    lean0[lean_w] = ROLL_LEAN
    sim.reset_envs(torch.ones(n, dtype=torch.bool, device=dev), pos, _quat_roll(lean0), vel, joint_vel=joint_vel)
    pos_target = torch.zeros(n, len(sim.actuator.joint_names), device=dev)
    vel_target = torch.zeros_like(pos_target)
    vel_target[rolling, sim.actuator.joint_names.index("q_w")] = omega
    wheels = [sim.contacts.column(b) for b in ("front_wheel", "rear_wheel")]
    rear = r.body_index("rear_wheel")
    steps = max(round(max(2.0, roll_seconds) / dt), 1)
    peak = torch.zeros(n, device=dev)
    axle, speed, lean = [], [], []
    for k in range(steps):
        sim.set_joint_targets(pos_target, vel_target)
        sim.step()
        peak = torch.maximum(peak, sim.contacts.peak[:, wheels].sum(1))
        if k * dt < roll_seconds:
            axle.append(r.body_pos[roll, rear, 2].clone())
            speed.append(r.root_lin_vel_w[roll, 0].clone())
            g = r.projected_gravity[lean_w]
            lean.append(torch.atan2(g[1], -g[2]).abs())
    settled = r.root_pos[:drops, 2] - robot_params.UMV.spawn_height
    axle_t, speed_t = torch.stack(axle), torch.stack(speed)
    return {
        "tyre": tyre_description(sim.cfg),
        "drop": [
            {"height_m": h, "peak_wheel_force_n": float(peak[i]), "settled_root_offset_m": float(settled[i])}
            for i, h in enumerate(heights)
        ],
        "roll": {
            "speed_m_s": roll_speed,
            "seconds": roll_seconds,
            "end_speed_m_s": float(speed_t[-1]),
            "axle_height_std_mm": 1000.0 * float(axle_t.std()),
            "axle_height_range_mm": 1000.0 * float(axle_t.max() - axle_t.min()),
            "start_lean_deg": math.degrees(ROLL_LEAN),
            "end_lean_deg": math.degrees(float(lean[-1])),
        },
    }


def format_fidelity(result: dict[str, Any]) -> str:
    """The probes' figures as a few lines of text."""
    lines = [f"fidelity probes, tyre {result['tyre']}:"]
    for d in result["drop"]:
        lines.append(
            f"  drop from {d['height_m']:.2f} m: peak wheel force {d['peak_wheel_force_n']:.0f} N, "
            f"settled root {1000.0 * d['settled_root_offset_m']:+.1f} mm"
        )
    r = result["roll"]
    lines.append(
        f"  roll at {r['speed_m_s']:.1f} m/s for {r['seconds']:.1f} s: end speed {r['end_speed_m_s']:.3f} m/s, "
        f"rear axle height std {r['axle_height_std_mm']:.2f} mm (range {r['axle_height_range_mm']:.2f} mm), "
        f"lean {r['start_lean_deg']:.1f} -> {r['end_lean_deg']:.1f} deg"
    )
    return "\n".join(lines)
