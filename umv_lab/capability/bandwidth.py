"""Closed-loop bandwidth of the head and neck PD under sinusoidal setpoints with the base held (paper S7).

The paper tuned its nominal gains with the bicycle base fixed, sinusoidal position and velocity
setpoints on each joint, reading amplitude attenuation and phase lag over frequency. Here the base
is held by making the bike link 1000 times heavier (it rests on its tyres and cannot pitch or
slide) between two walls that touch its frame (a bicycle at rest falls over sideways in ~2 s);
every world runs one (joint, frequency, gains) case, and each response is fitted by least squares.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from umv_lab.robot import params as robot_params
from umv_lab.sim.config import SimCfg
from umv_lab.sim.simulation import Simulation

FREQUENCIES = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)  # Hz
JOINTS = ("q_n", "q_h")
CENTER = {"q_n": 0.9, "q_h": -0.9}  # rad: neck half raised, head level; off the stops
AMPLITUDE = 0.1  # rad: small enough to stay inside the motors' envelope
SECONDS, FIT_FROM = 6.0, 2.0  # s: fit the last four seconds


@dataclass
class BandwidthRow:
    """Response of one joint under one gain pair: per-frequency gain and phase, -3 dB point, static sag."""

    joint: str
    gains: tuple[float, float]
    gain_db: list[float]
    phase_deg: list[float]
    bandwidth_hz: float  # first frequency where the gain falls below -3 dB (interpolated), nan if none
    sag: float  # mean position minus the setpoint's centre [rad]


def _minus_3db(freqs: tuple[float, ...], gain_db: list[float]) -> float:
    for k in range(1, len(freqs)):
        if gain_db[k] < -3.0 <= gain_db[k - 1]:
            f = (gain_db[k - 1] + 3.0) / (gain_db[k - 1] - gain_db[k])
            return freqs[k - 1] + f * (freqs[k] - freqs[k - 1])
    return math.nan


def measure_bandwidth(gain_sets: list[tuple[float, float]], device: str = "cpu") -> list[BandwidthRow]:
    """Sinusoidal tracking of q_n and q_h for each ``(kp, kd)`` in ``gain_sets`` (the base held)."""
    cases = [(j, g, f) for j in JOINTS for g in gain_sets for f in FREQUENCIES]
    n = len(cases)
    cfg = SimCfg(
        num_envs=n,
        device=device,
        formulation=robot_params.NOMINAL_FORMULATION,
        num_obstacles=2,
        recompute_inertial_constants=True,
    )
    sim = Simulation(cfg, log=False)  # derived constants follow the heavy bike (its tyres would sink otherwise)
    dev, act, r = sim.torch_device, sim.actuator, sim.robot
    everyone = torch.ones(n, dtype=torch.bool, device=dev)
    scale = torch.ones(n, r.layout.bodies_per_world, device=dev)
    scale[:, r.body_index("bike")] = 1000.0
    sim.randomizer.set_mass_scale(everyone, scale)
    col = {j: act.joint_names.index(j) for j in JOINTS}
    pose = torch.zeros(n, len(r.joint_names), device=dev)
    for j in JOINTS:
        pose[:, r.joint_index(j)] = CENTER[j]
    pos0 = torch.zeros(n, 3, device=dev)
    pos0[:, 2] = robot_params.UMV.spawn_height
    quat = torch.tensor([0.0, 0.0, 0.0, 1.0], device=dev).expand(n, 4)
    sim.reset_envs(everyone, pos0, quat, joint_pos=pose)
    frame = next(b for b in robot_params.UMV.frame_boxes if b.name == "frame")
    side = max(b.size[1] for b in robot_params.UMV.frame_boxes) / 2.0 + 0.001  # widest frame box
    half = torch.tensor([frame.size[0] / 2.0, 0.2, frame.size[2] / 2.0], device=dev).expand(n, 2, 3)
    centers = torch.tensor(  # beside the frame, no higher than its top (the head passes above)
        [[frame.center[0], s * (side + 0.2), frame.center[2]] for s in (1.0, -1.0)], device=dev
    ).expand(n, 2, 3)
    sim.obstacles.set_boxes(everyone, centers, half)
    for i, (_, (kp, kd), _) in enumerate(cases):
        for name in JOINTS:
            act.kp[i, col[name]], act.kd[i, col[name]] = kp, kd
    moving = torch.tensor([col[j] for j, _, _ in cases], device=dev)
    omega = torch.tensor([2.0 * math.pi * f for _, _, f in cases], device=dev)
    centre = torch.tensor([[CENTER[j] for j in JOINTS]], device=dev)
    steps = round(SECONDS / sim.step_dt)
    rows = torch.arange(n, device=dev)
    joint_col = torch.tensor([r.joint_index(j) for j, _, _ in cases], device=dev)
    samples, times = [], []
    pos = torch.zeros(n, len(act.joint_names), device=dev)
    vel = torch.zeros_like(pos)
    for s in range(steps):
        t = s * sim.step_dt
        pos[:, [col[j] for j in JOINTS]] = centre
        vel.zero_()
        pos[rows, moving] += AMPLITUDE * torch.sin(omega * t)
        vel[rows, moving] = AMPLITUDE * omega * torch.cos(omega * t)
        sim.set_joint_targets(pos, vel)
        sim.step()
        times.append(t + sim.step_dt)
        samples.append(r.joint_pos[rows, joint_col].clone())
    q = torch.stack(samples)  # (T, n)
    tt = torch.tensor(times, device=dev)
    keep = tt >= FIT_FROM
    q, tt = q[keep], tt[keep]
    # the setpoint at time t was applied from t - dt: fit the response against the setpoint's own clock
    t_set = (tt - sim.step_dt).unsqueeze(1)
    basis = torch.stack((torch.sin(omega * t_set), torch.cos(omega * t_set), torch.ones_like(t_set * omega)), -1)
    coef = torch.linalg.lstsq(basis.transpose(0, 1), q.transpose(0, 1).unsqueeze(-1)).solution.squeeze(-1)
    amp = torch.hypot(coef[:, 0], coef[:, 1]) / AMPLITUDE
    phase = torch.rad2deg(torch.atan2(coef[:, 1], coef[:, 0]))
    out = []
    for j in JOINTS:
        for g in gain_sets:
            idx = [i for i, c in enumerate(cases) if c[0] == j and c[1] == g]
            gain_db = [float(20.0 * torch.log10(amp[i])) for i in idx]
            sag = float(coef[idx[0], 2]) - CENTER[j]
            out.append(
                BandwidthRow(j, g, gain_db, [float(phase[i]) for i in idx], _minus_3db(FREQUENCIES, gain_db), sag)
            )
    return out


def table(rows: list[BandwidthRow]) -> list[str]:
    """Gain [dB] / phase [deg] per frequency, -3 dB bandwidth and static sag, one line per joint and gains."""
    head = "joint  kp    kd   " + " ".join(f"{f:>11.1f}Hz" for f in FREQUENCIES) + "   -3dB [Hz]  sag [rad]"
    lines = [head]
    for row in rows:
        cells = " ".join(f"{g:+6.1f}/{p:+5.0f}" for g, p in zip(row.gain_db, row.phase_deg))
        lines.append(
            f"{row.joint:<5} {row.gains[0]:>5.0f} {row.gains[1]:>4.0f}  {cells}"
            f"   {row.bandwidth_hz:>8.2f}  {row.sag:+.3f}"
        )
    return lines
