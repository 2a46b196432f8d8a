"""Joint actuators: PD at the physics rate with a torque-speed limited motor, applied via ``joint_f``.

Per actuated joint j and world w (paper, Joint and Action Spaces; S7)::

    tau_cmd = s_wj * (kp_wj * (q_des - q) + kd_wj * (qd_des - qd))
    i_avail = I_max                                      if tau_cmd * qd <= 0  (braking / regenerating)
            = clamp((V - k_j |qd|) / R, 0, I_max)         otherwise           (motoring: back-EMF)
    tau     = clamp(tau_cmd, -s_wj k_j i_avail, s_wj k_j i_avail)

with ``k_j = gear_ratio * torque_constant`` the joint torque per amp and ``s`` the per-world motor
strength. The law runs as a Warp kernel inside the captured substep graph (torch code cannot be
replayed by a CPU graph); its state lives in torch tensors that the kernel reads zero-copy.
"""

from __future__ import annotations

import newton
import torch
import warp as wp

from umv_lab.robot.params import MotorParams, PDGains


@wp.kernel
def _pd_motor_kernel(
    joint_q: wp.array(dtype=float),
    joint_qd: wp.array(dtype=float),
    coord_index: wp.array(dtype=int),
    dof_index: wp.array(dtype=int),
    coords_per_world: int,
    dofs_per_world: int,
    pos_target: wp.array2d(dtype=float),
    vel_target: wp.array2d(dtype=float),
    kp: wp.array2d(dtype=float),
    kd: wp.array2d(dtype=float),
    strength: wp.array2d(dtype=float),
    torque_per_amp: wp.array(dtype=float),
    current_limit: wp.array(dtype=float),
    bus_voltage: wp.array(dtype=float),
    resistance: wp.array(dtype=float),
    joint_f: wp.array(dtype=float),
    tau_cmd_out: wp.array2d(dtype=float),
    tau_out: wp.array2d(dtype=float),
    limit_out: wp.array2d(dtype=float),
):
    w, j = wp.tid()
    q = joint_q[w * coords_per_world + coord_index[j]]
    qd = joint_qd[w * dofs_per_world + dof_index[j]]
    s = strength[w, j]
    tau_cmd = s * (kp[w, j] * (pos_target[w, j] - q) + kd[w, j] * (vel_target[w, j] - qd))
    k = torque_per_amp[j]
    i_avail = current_limit[j]
    if tau_cmd * qd > 0.0:
        i_avail = wp.clamp((bus_voltage[j] - k * wp.abs(qd)) / resistance[j], 0.0, current_limit[j])
    limit = s * k * i_avail
    tau = wp.clamp(tau_cmd, -limit, limit)
    joint_f[w * dofs_per_world + dof_index[j]] = tau
    tau_cmd_out[w, j] = tau_cmd
    tau_out[w, j] = tau
    limit_out[w, j] = limit


class ActuatorModel:
    """PD + torque-speed motor model of the actuated joints of every world.

    Tensors of shape ``(num_envs, num_actuated)`` in action order: ``pos_target``, ``vel_target``,
    ``kp``, ``kd``, ``strength`` (inputs, write in place) and ``tau_cmd`` (PD torque before the limit),
    ``tau`` (applied torque of the latest substep) and ``tau_limit`` (the torque-speed envelope at the
    latest substep, in the direction of ``tau_cmd``) as outputs.
    """

    def __init__(
        self,
        joint_names: tuple[str, ...],
        coord_index: dict[str, int],
        dof_index: dict[str, int],
        coords_per_world: int,
        dofs_per_world: int,
        motors: dict[str, MotorParams],
        gains: dict[str, PDGains],
        num_envs: int,
        device: str,
    ) -> None:
        self.joint_names = joint_names
        self.num_envs = num_envs
        self.device = torch.device(device)
        n = len(joint_names)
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
        m = [motors[j] for j in joint_names]
        self.torque_per_amp = torch.tensor([p.gear_ratio * p.torque_constant for p in m], **td)
        self.current_limit = torch.tensor([p.current_limit for p in m], **td)
        self.bus_voltage = torch.tensor([p.bus_voltage for p in m], **td)
        self.resistance = torch.tensor([p.resistance for p in m], **td)
        self.velocity_limit = torch.tensor([p.velocity_limit for p in m], **td)
        ti = {"device": self.device, "dtype": torch.int32}
        self._coord = torch.tensor([coord_index[j] for j in joint_names], **ti)
        self._dof = torch.tensor([dof_index[j] for j in joint_names], **ti)
        self._coords_per_world = coords_per_world
        self._dofs_per_world = dofs_per_world
        self._wp = {
            name: wp.from_torch(getattr(self, name))
            for name in (
                "pos_target",
                "vel_target",
                "kp",
                "kd",
                "strength",
                "tau_cmd",
                "tau",
                "tau_limit",
                "torque_per_amp",
                "current_limit",
                "bus_voltage",
                "resistance",
                "_coord",
                "_dof",
            )
        }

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

    def launch(self, state: newton.State, control: newton.Control) -> None:
        """Compute and write this substep's joint torques (graph-capturable)."""
        a = self._wp
        wp.launch(
            _pd_motor_kernel,
            dim=(self.num_envs, len(self.joint_names)),
            inputs=[
                state.joint_q,
                state.joint_qd,
                a["_coord"],
                a["_dof"],
                self._coords_per_world,
                self._dofs_per_world,
                a["pos_target"],
                a["vel_target"],
                a["kp"],
                a["kd"],
                a["strength"],
                a["torque_per_amp"],
                a["current_limit"],
                a["bus_voltage"],
                a["resistance"],
            ],
            outputs=[control.joint_f, a["tau_cmd"], a["tau"], a["tau_limit"]],
            device=str(self.device) if self.device.type == "cuda" else "cpu",
        )
