"""Joint actuators: PD at the physics rate through the drive groups' motors and a sagging battery.

Per world, every physics substep (paper, Joint and Action Spaces; S7; ``robot/transmission.py``)::

    tau_cmd = kp (q_des - q) + kd (qd_des - qd)                       serial joints j (PD, Table S2)
    tau_g   = (L^-T tau_cmd)_g,  w_g = G_wg (L qd)_g,  i_cmd = tau_g / (n_g kt_g G_wg)     drive groups g
    i_g     = clamp(i_cmd, -cap_g, cap_g),  cap_g = I_max                 braking (i w <= 0)
                                            cap_g = clamp((V - kt w) / R, 0, I_max)   motoring
    P       = base + sum_g n_g (i_g kt w_g + R i_g^2),   V = V_oc - R_s P / V            battery
    tau     = s (L^T (n kt G i))                                      serial torques, motor strength s

The bus voltage V is solved by bisection each substep (the motors' envelope shrinks as V sags). A
demand beyond the battery's largest power (V = V_oc / 2) scales the motoring currents down until it
fits. ``G_wg`` is a per-world gear ratio (nominal unless a design study changes it). The law runs as
a Warp kernel inside the captured substep graph; its state lives in torch tensors read zero-copy.
"""

from __future__ import annotations

import newton
import torch
import warp as wp

from umv_lab.robot import transmission
from umv_lab.robot.types import Battery, DriveGroup, PDGains

BISECTION_STEPS = 14  # bus-voltage bisection: (1.5 - 0.5) V_oc / 2^14 ~ 3 mV


@wp.func
def _cap(i_cmd: float, omega: float, voltage: float, kt: float, res: float, i_max: float) -> float:
    """Current available to a motor commanded ``i_cmd`` at shaft speed ``omega``."""
    if i_cmd * omega > 0.0:
        return wp.clamp((voltage - kt * wp.abs(omega)) / res, 0.0, i_max)
    return i_max


@wp.func
def _group_power(
    w: int,
    num_groups: int,
    voltage: float,
    motoring_scale: float,
    i_cmd: wp.array2d(dtype=float),
    omega: wp.array2d(dtype=float),
    count: wp.array(dtype=float),
    kt: wp.array(dtype=float),
    res: wp.array(dtype=float),
    i_max: wp.array(dtype=float),
) -> float:
    """Electrical power of all motors at bus ``voltage`` [W], motoring caps scaled by ``motoring_scale``."""
    total = wp.float32(0.0)
    for g in range(num_groups):
        cap = _cap(i_cmd[w, g], omega[w, g], voltage, kt[g], res[g], i_max[g])
        if i_cmd[w, g] * omega[w, g] > 0.0:
            cap = cap * motoring_scale
        i = wp.clamp(i_cmd[w, g], -cap, cap)
        total += count[g] * (i * kt[g] * omega[w, g] + res[g] * i * i)
    return total


@wp.kernel
def _drive_kernel(
    joint_q: wp.array(dtype=float),
    joint_qd: wp.array(dtype=float),
    coord_index: wp.array(dtype=int),
    dof_index: wp.array(dtype=int),
    coords_per_world: int,
    dofs_per_world: int,
    num_joints: int,
    num_groups: int,
    pos_target: wp.array2d(dtype=float),
    vel_target: wp.array2d(dtype=float),
    kp: wp.array2d(dtype=float),
    kd: wp.array2d(dtype=float),
    strength: wp.array2d(dtype=float),
    linkage: wp.array2d(dtype=float),
    torque_map: wp.array2d(dtype=float),
    count: wp.array(dtype=float),
    kt: wp.array(dtype=float),
    res: wp.array(dtype=float),
    i_max: wp.array(dtype=float),
    gear: wp.array2d(dtype=float),
    v_oc: float,
    r_source: float,
    base_load: float,
    joint_f: wp.array(dtype=float),
    tau_cmd: wp.array2d(dtype=float),
    tau: wp.array2d(dtype=float),
    tau_limit: wp.array2d(dtype=float),
    omega: wp.array2d(dtype=float),
    i_cmd: wp.array2d(dtype=float),
    current: wp.array2d(dtype=float),
    demand: wp.array2d(dtype=float),
    bus_voltage: wp.array(dtype=float),
    electrical_power: wp.array(dtype=float),
    mechanical_power: wp.array(dtype=float),
    peak_power: wp.array(dtype=float),
    min_voltage: wp.array(dtype=float),
):
    w = wp.tid()
    for j in range(num_joints):
        q = joint_q[w * coords_per_world + coord_index[j]]
        qd = joint_qd[w * dofs_per_world + dof_index[j]]
        tau_cmd[w, j] = kp[w, j] * (pos_target[w, j] - q) + kd[w, j] * (vel_target[w, j] - qd)
    for g in range(num_groups):
        tg = wp.float32(0.0)
        speed = wp.float32(0.0)
        for j in range(num_joints):
            tg += torque_map[g, j] * tau_cmd[w, j]
            speed += linkage[g, j] * joint_qd[w * dofs_per_world + dof_index[j]]
        omega[w, g] = gear[w, g] * speed
        i_cmd[w, g] = tg / (count[g] * kt[g] * gear[w, g])
    # bus voltage: h(V) = V - V_oc + R_s P(V) / V = 0 on [V_oc / 2, 1.5 V_oc] (1.5: regeneration headroom)
    lo = 0.5 * v_oc
    scale = wp.float32(1.0)
    p_lo = base_load + _group_power(w, num_groups, lo, 1.0, i_cmd, omega, count, kt, res, i_max)
    volt = lo
    if lo - v_oc + r_source * p_lo / lo > 0.0:  # beyond the battery's largest power: scale motoring currents
        s_lo = wp.float32(0.0)
        s_hi = wp.float32(1.0)
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (s_lo + s_hi)
            p = base_load + _group_power(w, num_groups, lo, mid, i_cmd, omega, count, kt, res, i_max)
            if lo - v_oc + r_source * p / lo > 0.0:
                s_hi = mid
            else:
                s_lo = mid
        scale = s_lo
    else:
        hi = 1.5 * v_oc
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            p = base_load + _group_power(w, num_groups, mid, 1.0, i_cmd, omega, count, kt, res, i_max)
            if mid - v_oc + r_source * p / mid > 0.0:
                hi = mid
            else:
                lo = mid
        volt = lo
    power = float(base_load)
    for g in range(num_groups):
        cap = _cap(i_cmd[w, g], omega[w, g], volt, kt[g], res[g], i_max[g])
        if i_cmd[w, g] * omega[w, g] > 0.0:
            cap = cap * scale
        i = wp.clamp(i_cmd[w, g], -cap, cap)
        current[w, g] = i
        demand[w, g] = wp.abs(i_cmd[w, g]) / wp.max(cap, 1e-6)
        power += count[g] * (i * kt[g] * omega[w, g] + res[g] * i * i)
    mech = wp.float32(0.0)
    for j in range(num_joints):
        t = wp.float32(0.0)
        worst = wp.float32(0.0)  # most saturated group carrying this joint's torque (command / available)
        for g in range(num_groups):
            t += linkage[g, j] * count[g] * kt[g] * gear[w, g] * current[w, g]
            if torque_map[g, j] != 0.0:
                worst = wp.max(worst, demand[w, g])
        t = strength[w, j] * t
        qd = joint_qd[w * dofs_per_world + dof_index[j]]
        joint_f[w * dofs_per_world + dof_index[j]] = t
        tau[w, j] = t
        tau_cmd[w, j] = strength[w, j] * tau_cmd[w, j]
        # the command scaled back to what its most saturated group allows (the envelope along the command)
        tau_limit[w, j] = wp.abs(tau_cmd[w, j]) / wp.max(worst, 1e-6)
        mech += t * qd
    bus_voltage[w] = volt
    electrical_power[w] = power
    mechanical_power[w] = mech
    peak_power[w] = wp.max(peak_power[w], power)
    min_voltage[w] = wp.min(min_voltage[w], volt)


class ActuatorModel:
    """PD + drive-group motors + battery of the actuated joints of every world.

    Joint tensors ``(num_envs, A)`` in action order: inputs ``pos_target``, ``vel_target``, ``kp``,
    ``kd``, ``strength`` (write in place); outputs ``tau_cmd`` (PD torque before the motors),
    ``tau`` (applied torque of the latest substep) and ``tau_limit`` (the command scaled to the
    envelope of the most saturated drive group carrying that joint's torque: ``|tau_cmd| >
    tau_limit`` means a motor cannot give what the PD asks). Group tensors ``(num_envs, G)`` in
    ``group_names`` order: ``gear_ratio`` (input), ``motor_speed`` [rad/s], ``current`` [A per
    motor], ``demand`` (commanded over available current). World tensors ``(num_envs,)`` of the
    latest substep: ``bus_voltage`` [V], ``electrical_power`` (from the battery, base load included)
    and ``mechanical_power`` (sum of joint torque x speed) [W]; over the substeps of the latest
    policy step: ``peak_power`` [W] and ``min_voltage`` [V].
    """

    def __init__(
        self,
        joint_names: tuple[str, ...],
        coord_index: dict[str, int],
        dof_index: dict[str, int],
        coords_per_world: int,
        dofs_per_world: int,
        groups: tuple[DriveGroup, ...],
        battery: Battery,
        gains: dict[str, PDGains],
        velocity_limits: dict[str, float],
        num_envs: int,
        device: str,
    ) -> None:
        self.joint_names = joint_names
        self.groups = groups
        self.group_names = tuple(g.name for g in groups)
        self.battery = battery
        self.num_envs = num_envs
        self.device = torch.device(device)
        n, ng = len(joint_names), len(groups)
        td = {"device": self.device, "dtype": torch.float32}
        self.kp_nominal = torch.tensor([gains[j].stiffness for j in joint_names], **td)
        self.kd_nominal = torch.tensor([gains[j].damping for j in joint_names], **td)
        self.pos_target = torch.zeros(num_envs, n, **td)
        self.vel_target = torch.zeros(num_envs, n, **td)
        self.kp = self.kp_nominal.repeat(num_envs, 1)
        self.kd = self.kd_nominal.repeat(num_envs, 1)
        self.strength = torch.ones(num_envs, n, **td)
        self.tau_cmd = torch.zeros(num_envs, n, **td)
        self.tau = torch.zeros(num_envs, n, **td)
        self.tau_limit = torch.zeros(num_envs, n, **td)
        self.delay_steps = torch.zeros(num_envs, dtype=torch.long, device=self.device)
        self._prev_pos = torch.zeros(num_envs, n, **td)
        self._prev_vel = torch.zeros(num_envs, n, **td)
        self.velocity_limit = torch.tensor([velocity_limits[j] for j in joint_names], **td)
        self.stall_torque = torch.tensor([transmission.stall_torque(groups, joint_names, j) for j in joint_names], **td)
        self.linkage = torch.tensor(transmission.linkage_matrix(groups, joint_names), **td)
        self.torque_map = torch.tensor(transmission.group_torque_map(groups, joint_names), **td)
        self.count = torch.tensor([float(g.count) for g in groups], **td)
        self.torque_constant = torch.tensor([g.motor.torque_constant for g in groups], **td)
        self.resistance = torch.tensor([g.motor.resistance for g in groups], **td)
        self.current_limit = torch.tensor([g.motor.current_limit for g in groups], **td)
        self.gear_nominal = torch.tensor([g.gear_ratio for g in groups], **td)
        self.gear_ratio = self.gear_nominal.repeat(num_envs, 1)
        self.motor_speed = torch.zeros(num_envs, ng, **td)
        self._i_cmd = torch.zeros(num_envs, ng, **td)
        self.current = torch.zeros(num_envs, ng, **td)
        self.demand = torch.zeros(num_envs, ng, **td)
        self.bus_voltage = torch.full((num_envs,), battery.open_circuit_voltage, **td)
        self.electrical_power = torch.zeros(num_envs, **td)
        self.mechanical_power = torch.zeros(num_envs, **td)
        self.peak_power = torch.zeros(num_envs, **td)
        self.min_voltage = torch.zeros(num_envs, **td)
        ti = {"device": self.device, "dtype": torch.int32}
        self._coord = torch.tensor([coord_index[j] for j in joint_names], **ti)
        self._dof = torch.tensor([dof_index[j] for j in joint_names], **ti)
        self._coords_per_world = coords_per_world
        self._dofs_per_world = dofs_per_world
        self._wp = {
            name: wp.from_torch(getattr(self, name))
            for name in (
                "_coord",
                "_dof",
                "pos_target",
                "vel_target",
                "kp",
                "kd",
                "strength",
                "linkage",
                "torque_map",
                "count",
                "torque_constant",
                "resistance",
                "current_limit",
                "gear_ratio",
                "tau_cmd",
                "tau",
                "tau_limit",
                "motor_speed",
                "_i_cmd",
                "current",
                "demand",
                "bus_voltage",
                "electrical_power",
                "mechanical_power",
                "peak_power",
                "min_voltage",
            )
        }

    def reflected_inertia(self, gear_ratio: torch.Tensor) -> torch.Tensor:
        """Rotor inertia seen at each joint ``(N, A)`` for per-world gear ratios ``(N, G)`` [kg m^2]."""
        rotor = torch.tensor([g.count * g.motor.rotor_inertia for g in self.groups], device=self.device)
        return torch.einsum("ng,ga->na", rotor * gear_ratio.square(), self.linkage.square())

    def set_setpoints(self, pos_target: torch.Tensor, vel_target: torch.Tensor) -> None:
        """Take new setpoints ``(num_envs, A)``; worlds with ``delay_steps == 1`` get the previous ones."""
        delayed = (self.delay_steps == 1).unsqueeze(1)
        self.pos_target.copy_(torch.where(delayed, self._prev_pos, pos_target))
        self.vel_target.copy_(torch.where(delayed, self._prev_vel, vel_target))
        self._prev_pos.copy_(pos_target)
        self._prev_vel.copy_(vel_target)

    def clear(self, env_mask: torch.Tensor) -> None:
        """Zero the setpoints (current and delayed) of the worlds in ``env_mask (N,)``."""
        keep = (~env_mask).unsqueeze(1).to(self.pos_target.dtype)
        for t in (self.pos_target, self.vel_target, self._prev_pos, self._prev_vel):
            t.mul_(keep)

    def begin_step(self) -> None:
        """Restart the per-policy-step peak power and minimum voltage (graph-capturable)."""
        self._wp["peak_power"].fill_(-1.0e9)
        self._wp["min_voltage"].fill_(1.0e9)

    def launch(self, state: newton.State, control: newton.Control) -> None:
        """Compute and write this substep's joint torques (graph-capturable)."""
        a = self._wp
        b = self.battery
        wp.launch(
            _drive_kernel,
            dim=self.num_envs,
            inputs=[
                state.joint_q,
                state.joint_qd,
                a["_coord"],
                a["_dof"],
                self._coords_per_world,
                self._dofs_per_world,
                len(self.joint_names),
                len(self.groups),
                a["pos_target"],
                a["vel_target"],
                a["kp"],
                a["kd"],
                a["strength"],
                a["linkage"],
                a["torque_map"],
                a["count"],
                a["torque_constant"],
                a["resistance"],
                a["current_limit"],
                a["gear_ratio"],
                float(b.open_circuit_voltage),
                float(b.source_resistance),
                float(b.base_load),
            ],
            outputs=[
                control.joint_f,
                a["tau_cmd"],
                a["tau"],
                a["tau_limit"],
                a["motor_speed"],
                a["_i_cmd"],
                a["current"],
                a["demand"],
                a["bus_voltage"],
                a["electrical_power"],
                a["mechanical_power"],
                a["peak_power"],
                a["min_voltage"],
            ],
            device=str(self.device) if self.device.type == "cuda" else "cpu",
        )
