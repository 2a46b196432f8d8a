"""The linear map between the serial joints and the drive groups that move them (A0..A5).

With ``L[g, j] = d theta_g / d q_j`` (drive group g, actuated serial joint j; square and invertible),
group torques ``tau_g`` give joint torques ``tau = L^T tau_g``, so a joint-space command needs
``tau_g = L^{-T} tau``, and each motor of group g turns at ``gear_ratio_g * (L qd)_g``. The functions
below give the single-joint envelopes (the other joints at rest and unloaded) that the tests, the
docs and the export metadata quote; the simulator applies the full coupled model (``sim/actuator.py``).
"""

from __future__ import annotations

import numpy as np

from umv_lab.robot.types import DriveGroup


def linkage_matrix(groups: tuple[DriveGroup, ...], joints: tuple[str, ...]) -> np.ndarray:
    """``L (G, A)``; raises unless every joint is driven and the map is invertible."""
    matrix = np.array([[g.ratio(j) for j in joints] for g in groups], dtype=np.float64)
    if matrix.shape[0] != matrix.shape[1] or abs(np.linalg.det(matrix)) < 1e-9:
        raise ValueError(
            f"drive groups {[g.name for g in groups]} cannot drive joints {list(joints)} independently "
            "(the linkage matrix must be square and invertible)"
        )
    return matrix


def group_torque_map(groups: tuple[DriveGroup, ...], joints: tuple[str, ...]) -> np.ndarray:
    """``L^{-T} (G, A)``: group torques from joint torques."""
    return np.linalg.inv(linkage_matrix(groups, joints).T)


def stall_torque(groups: tuple[DriveGroup, ...], joints: tuple[str, ...], joint: str) -> float:
    """Largest torque on ``joint`` alone at rest: the first of its groups to reach its current limit."""
    col = group_torque_map(groups, joints)[:, joints.index(joint)]
    per_amp = [abs(c) / (g.torque_per_amp * g.motor.current_limit) for c, g in zip(col, groups) if c != 0.0]
    return 1.0 / max(per_amp)


def no_load_speed(groups: tuple[DriveGroup, ...], joint: str, voltage: float) -> float:
    """Speed of ``joint`` alone at which the fastest of its motors' back-EMF reaches ``voltage`` [rad/s]."""
    rates = [abs(g.ratio(joint)) * g.gear_ratio * g.motor.torque_constant for g in groups if g.ratio(joint) != 0.0]
    return voltage / max(rates)


def torque_limit(groups: tuple[DriveGroup, ...], joints: tuple[str, ...], joint: str, speed, voltage: float):
    """Motoring torque available on ``joint`` alone at ``speed`` [rad/s] and bus ``voltage`` (floats or arrays).

    Each group g carries ``L^{-T}[g, j]`` of the joint torque and turns its motors at
    ``gear * L[g, j] * speed``; its current is capped by ``I_max`` and, when motoring, by
    ``(V - kt * w) / R``; the joint gets what the most constrained group allows.
    """
    j = joints.index(joint)
    col = group_torque_map(groups, joints)[:, j]
    speed = np.abs(np.asarray(speed, dtype=np.float64))
    limit = np.full(speed.shape, np.inf)
    for c, g in zip(col, groups):
        if c == 0.0:
            continue
        motor = g.motor
        omega = g.gear_ratio * g.ratio(joint) * speed
        motoring = c * g.ratio(joint) > 0.0  # the group's torque and speed share a sign
        cap = np.full(speed.shape, motor.current_limit)
        if motoring:
            cap = np.clip((voltage - motor.torque_constant * omega) / motor.resistance, 0.0, motor.current_limit)
        limit = np.minimum(limit, g.torque_per_amp * cap / abs(c))
    return limit if limit.shape else float(limit)


def reflected_inertia(groups: tuple[DriveGroup, ...], joint: str, gear_ratios: dict[str, float] | None = None) -> float:
    """Rotor inertia seen at ``joint`` alone [kg m^2]: ``sum_g count J_r (gear * L[g, j])^2``."""
    total = 0.0
    for g in groups:
        gear = g.gear_ratio if gear_ratios is None else gear_ratios.get(g.name, g.gear_ratio)
        total += g.count * g.motor.rotor_inertia * (gear * g.ratio(joint)) ** 2
    return total
