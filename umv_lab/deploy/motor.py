"""PD + drive-group motors + sagging battery of one robot, in numpy: ``umv_lab/sim/actuator.py``'s law.

Per physics substep, for the actuated joints j and drive groups g (``L = motor.linkage``, ``(G, A)``)::

    tau_cmd = kp (q_des - q) + kd (qd_des - qd)
    tau_g = (L^-T tau_cmd)_g,  w_g = G_g (L qd)_g,  i_cmd = tau_g / (n_g kt_g G_g)
    i_g = clamp(i_cmd, +-cap_g),  cap_g = I_max (braking), clamp((V - kt |w|) / R, 0, I_max) (motoring)
    V = V_oc - R_s P(V) / V  (bisection, 14 steps, on [V_oc / 2, 1.5 V_oc]; beyond the battery's
        largest power the motoring currents are scaled down until it fits)
    tau = L^T (n kt G i)
"""

from __future__ import annotations

from typing import Any

import numpy as np

BISECTION_STEPS = 14  # as umv_lab/sim/actuator.py


class MotorConstants:
    """The metadata's ``motor`` block read into arrays: joints, drive groups (linkage, counts, gears, motor
    constants, current limits) and the battery; shared by the one-robot and the batched motor models."""

    def __init__(self, motor: dict[str, Any]) -> None:
        self.joints = tuple(motor["joints"])
        groups = motor["groups"]
        self.group_names = tuple(g["name"] for g in groups)
        self.linkage = np.asarray(motor["linkage"], dtype=np.float64)
        if self.linkage.shape != (len(groups), len(self.joints)):
            raise ValueError(f"motor.linkage is {self.linkage.shape}, expected ({len(groups)}, {len(self.joints)})")
        self.torque_map = np.linalg.inv(self.linkage.T)
        self.count = np.array([g["count"] for g in groups], dtype=np.float64)
        self.gear = np.array([g["gear_ratio"] for g in groups], dtype=np.float64)
        self.kt = np.array([g["torque_constant"] for g in groups], dtype=np.float64)
        self.res = np.array([g["resistance"] for g in groups], dtype=np.float64)
        self.i_max = np.array([g["current_limit"] for g in groups], dtype=np.float64)
        bat = motor["battery"]
        self.v_oc = float(bat["open_circuit_voltage"])
        self.r_source = float(bat["source_resistance"])
        self.base_load = float(bat["base_load"])


class MotorModel(MotorConstants):
    """The actuator law for the joints ``joints`` (the metadata's ``motor`` block) with given PD gains."""

    def __init__(self, motor: dict[str, Any], kp: np.ndarray, kd: np.ndarray) -> None:
        super().__init__(motor)
        self.kp = np.asarray(kp, dtype=np.float64)
        self.kd = np.asarray(kd, dtype=np.float64)
        self.bus_voltage = self.v_oc
        self.current = np.zeros(len(self.group_names))
        self.electrical_power = 0.0
        self.tau_cmd = np.zeros(len(self.joints))

    def _power(self, i_cmd: np.ndarray, omega: np.ndarray, volt: float, scale: float) -> tuple[float, np.ndarray]:
        motoring = i_cmd * omega > 0.0
        cap = np.where(motoring, np.clip((volt - self.kt * np.abs(omega)) / self.res, 0.0, self.i_max), self.i_max)
        cap = np.where(motoring, cap * scale, cap)
        i = np.clip(i_cmd, -cap, cap)
        return self.base_load + float(np.sum(self.count * (i * self.kt * omega + self.res * i * i))), i

    def torques(self, q: np.ndarray, qd: np.ndarray, q_des: np.ndarray, qd_des: np.ndarray) -> np.ndarray:
        """Joint torques ``(A,)`` for positions/velocities and setpoints ``(A,)`` in ``joints`` order."""
        tau_cmd = self.kp * (q_des - q) + self.kd * (qd_des - qd)
        omega = self.gear * (self.linkage @ qd)
        i_cmd = (self.torque_map @ tau_cmd) / (self.count * self.kt * self.gear)
        lo, hi, scale = 0.5 * self.v_oc, 1.5 * self.v_oc, 1.0

        def h(volt: float, s: float) -> float:
            return volt - self.v_oc + self.r_source * self._power(i_cmd, omega, volt, s)[0] / volt

        volt = lo
        if h(lo, 1.0) > 0.0:  # beyond the battery's largest power: scale the motoring currents down
            s_lo, s_hi = 0.0, 1.0
            for _ in range(BISECTION_STEPS):
                mid = 0.5 * (s_lo + s_hi)
                if h(lo, mid) > 0.0:
                    s_hi = mid
                else:
                    s_lo = mid
            scale = s_lo
        else:
            for _ in range(BISECTION_STEPS):
                mid = 0.5 * (lo + hi)
                if h(mid, 1.0) > 0.0:
                    hi = mid
                else:
                    lo = mid
            volt = lo
        power, current = self._power(i_cmd, omega, volt, scale)
        self.bus_voltage, self.current, self.electrical_power, self.tau_cmd = volt, current, power, tau_cmd
        return self.linkage.T @ (self.count * self.kt * self.gear * current)
