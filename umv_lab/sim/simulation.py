"""N worlds of the UMV robot on Newton's SolverMuJoCo, stepped at the policy rate."""

from __future__ import annotations

import time
from collections.abc import Callable

import mujoco_warp
import newton
import torch
import warp as wp

from umv_lab.robot import params as robot_params
from umv_lab.sim.actuator import ActuatorModel
from umv_lab.sim.backend import configure_warp, resolve_device
from umv_lab.sim.config import SimCfg
from umv_lab.sim.contacts import ContactForces
from umv_lab.sim.obstacles import Obstacles
from umv_lab.sim.randomization import PhysicsRandomizer
from umv_lab.sim.robot_data import RobotData
from umv_lab.sim.scene import build_scene
from umv_lab.sim.whole_body import WholeBody

# MuJoCo options of the training solver (also written into the MJCF for plain MuJoCo: umv_lab/robot/mjcf.py)
SOLVER_OPTIONS = {"integrator": "implicitfast", "cone": "elliptic"}


class Simulation:
    """Owns the Newton model, solver, actuators, contact sensing and the captured substep graph.

    One :meth:`step` runs ``cfg.decimation`` physics substeps (200 Hz) for all worlds. Everything the
    step reads or writes is a device tensor: set ``actuator.pos_target``/``vel_target`` (or use
    :meth:`set_joint_targets`), call :meth:`step`, read ``robot``, ``contacts`` and ``whole_body``.
    """

    def __init__(self, cfg: SimCfg, log: bool = True) -> None:
        t0 = time.perf_counter()
        configure_warp()
        self.cfg = cfg
        self.device = resolve_device(cfg.device)
        self.torch_device = torch.device(self.device)
        self.num_envs = cfg.num_envs
        self.physics_dt = cfg.physics_dt
        self.step_dt = cfg.physics_dt * cfg.decimation
        self._log = log
        self._say(f"building {cfg.num_envs} worlds ({cfg.robot_version} robot, {cfg.head} head) on {self.device}")
        self.inline_launches = False  # set while an outer (torch) CUDA graph captures a whole env step
        self.warp_stream = self.torch_stream = None
        if self.device.startswith("cuda"):
            # One stream for Warp and torch: their work is ordered without syncs and capturable together.
            self.warp_stream = wp.get_stream(self.device)
            self.torch_stream = wp.stream_to_torch(self.warp_stream)
            torch.cuda.set_stream(self.torch_stream)
        with wp.ScopedDevice(self.device):
            self.model, self.layout = build_scene(cfg, self.device)
            self.solver = newton.solvers.SolverMuJoCo(
                self.model,
                njmax=cfg.njmax,
                nconmax=cfg.nconmax,
                iterations=cfg.solver_iterations,
                ls_iterations=cfg.ls_iterations,
                **SOLVER_OPTIONS,
            )
            # The line search may stop at ``ls_iterations`` (a speed/accuracy choice of SimCfg); MuJoCo-Warp
            # would print a warning from the device on every such step. Other overflows stay reported.
            opt = self.solver.mjw_model.opt
            opt.warn_overflow = int(opt.warn_overflow) & ~int(mujoco_warp.OverflowType.LS_ITERATIONS)
            self.state_0 = self.model.state()
            self.state_1 = self.model.state()
            self.control = self.model.control()
            self.contacts_buffer = newton.CollisionPipeline(
                self.model, rigid_contact_max=self.solver.get_max_contact_count(), soft_contact_max=0
            ).contacts()
            self.contacts = ContactForces(self.model, cfg.num_envs, self.layout.body_names)
            self._observables = self.solver.observables(
                contacts=self.contacts_buffer, kinds=self.contacts.sensor.solver_observable_kinds
            )
            names = robot_params.actuated_joints(cfg.robot_version)
            joints = robot_params.joint_params(cfg.robot_version)
            self.actuator = ActuatorModel(
                joint_names=names,
                coord_index=self.layout.coord_index,
                dof_index=self.layout.dof_index,
                coords_per_world=self.layout.coords_per_world,
                dofs_per_world=self.layout.dofs_per_world,
                groups=robot_params.drive_groups(cfg.robot_version),
                battery=robot_params.UMV.battery,
                gains=robot_params.pd_gains(cfg.formulation, names),
                velocity_limits={j: joints[j].velocity_limit for j in names},
                num_envs=cfg.num_envs,
                device=self.device,
            )
            self.robot = RobotData(self.state_0, self.layout, cfg.num_envs, self.device)
            self.whole_body = WholeBody(self.model, cfg.num_envs, self.layout.bodies_per_world)
            self.obstacles = Obstacles(self.model, self.notify, self.layout, cfg.num_envs, self.device)
            self._default_joint_q = wp.to_torch(self.model.joint_q).view(cfg.num_envs, -1).clone()
            # solver.reset takes a mask over worlds plus the global world; eval_fk one per articulation
            self._world_mask = torch.zeros(cfg.num_envs + 1, dtype=torch.bool, device=self.torch_device)
            self._world_mask_wp = wp.from_torch(self._world_mask, dtype=wp.bool)
            self._reset_mask = self._world_mask[: cfg.num_envs]
            self._reset_mask_wp = wp.from_torch(self._reset_mask, dtype=wp.bool)
            newton.eval_fk(self.model, self.state_0.joint_q, self.state_0.joint_qd, self.state_0)
            self.graph = None
            self._graphs: dict[object, object] = {}  # captured notify/reset launches, replayed cheaply
            self._substeps()  # warm-up: compiles or loads kernels before capture
            if cfg.use_graph:
                self._say("capturing the substep graph")
                with wp.ScopedCapture(device=self.device) as capture:
                    self._substeps()
                self.graph = capture.graph
        self.randomizer = PhysicsRandomizer(self)  # records the nominal model before any change
        self.reset_all_to_default()
        self._say(f"simulation ready in {time.perf_counter() - t0:.1f} s")

    def _say(self, msg: str) -> None:
        if self._log:
            print(f"[umv_lab.sim] {msg}", flush=True)

    # ----------------------------------------------------------------------------------------- step
    def _substeps(self) -> None:
        self.contacts.begin_step()
        self.actuator.begin_step()
        state_in, state_out = self.state_0, self.state_1
        for _ in range(self.cfg.decimation):
            self.actuator.launch(state_in, self.control)
            self.solver.step(
                state_in,
                state_out,
                self.control,
                self.contacts_buffer,
                self.physics_dt,
                observables=self._observables,
            )
            self.contacts.update(state_out, self.contacts_buffer, self._observables)
            state_in, state_out = state_out, state_in
        if state_in is not self.state_0:  # odd substep count: bring the result home
            self.state_0.assign(state_in)

    def step(self) -> None:
        """Advance every world by one policy step (``decimation`` physics substeps)."""
        with wp.ScopedDevice(self.device):
            if self.graph is not None and not self.inline_launches:
                wp.capture_launch(self.graph)
            else:
                self._substeps()
        self.robot.refresh()

    def set_joint_targets(self, pos_target: torch.Tensor, vel_target: torch.Tensor) -> None:
        """Set the actuators' position and velocity setpoints ``(num_envs, num_actuated)``.

        Worlds with an actuation delay of one policy step receive the previous call's setpoints.
        """
        self.actuator.set_setpoints(pos_target, vel_target)

    # ---------------------------------------------------------------------------------------- reset
    def reset_envs(
        self,
        env_mask: torch.Tensor,
        root_pos: torch.Tensor,
        root_quat: torch.Tensor,
        root_lin_vel: torch.Tensor | None = None,
        root_ang_vel: torch.Tensor | None = None,
        joint_pos: torch.Tensor | None = None,
        joint_vel: torch.Tensor | None = None,
    ) -> None:
        """Put the worlds where ``env_mask (N,)`` is true in the given state; others stay untouched.

        All inputs cover every world (rows of unmasked worlds are ignored), so no host synchronisation
        is needed: ``root_pos (N, 3)``, ``root_quat (N, 4)`` xyzw, ``root_lin_vel``/``root_ang_vel``
        ``(N, 3)`` world frame (zero if None), ``joint_pos``/``joint_vel`` ``(N, J)`` in
        ``robot.joint_names`` order (default pose / zero if None). Also clears MuJoCo's warm start
        and the actuator setpoints of those worlds.
        """
        q, qd = self.robot.joint_q, self.robot.joint_qd
        q_new = self._default_joint_q.clone()
        q_new[:, 0:3] = root_pos
        q_new[:, 3:7] = root_quat
        if joint_pos is not None:
            q_new[:, self.robot.coord_idx] = joint_pos
        qd_new = torch.zeros_like(qd)
        if root_lin_vel is not None:
            qd_new[:, 0:3] = root_lin_vel
        if root_ang_vel is not None:
            qd_new[:, 3:6] = root_ang_vel
        if joint_vel is not None:
            qd_new[:, self.robot.dof_idx] = joint_vel
        m = env_mask.unsqueeze(1)
        q.copy_(torch.where(m, q_new, q))
        qd.copy_(torch.where(m, qd_new, qd))
        self.actuator.clear(env_mask)
        self._reset_mask.copy_(env_mask)
        self._launch_captured("reset", self._reset_solver_and_kinematics)
        self.robot.refresh()

    def _reset_solver_and_kinematics(self) -> None:
        self.solver.reset(self.state_0, world_mask=self._world_mask_wp, flags=newton.StateFlags.NONE)
        newton.eval_fk(self.model, self.state_0.joint_q, self.state_0.joint_qd, self.state_0, mask=self._reset_mask_wp)

    def _launch_captured(self, key: object, fn: Callable[[], None]) -> None:
        """Run ``fn`` (idempotent Warp launches reading device arrays) through a graph captured on first use.

        Resets and model-change notifications run every policy step for the (masked) environments being
        reset; replaying them as graphs removes their Python launch overhead.
        """
        with wp.ScopedDevice(self.device):
            if self.inline_launches:
                fn()
                return
            graph = self._graphs.get(key)
            if graph is not None:
                wp.capture_launch(graph)
                return
            fn()  # eager once: loads the kernels (capture cannot compile) and does this call's work
            if self.cfg.use_graph:
                with wp.ScopedCapture(device=self.device) as capture:
                    fn()
                self._graphs[key] = capture.graph

    def reset_all_to_default(self) -> None:
        """Place every robot in its default pose at rest, wheels on the ground."""
        everyone = torch.ones(self.num_envs, dtype=torch.bool, device=self.torch_device)
        pos = self._default_joint_q[:, 0:3].clone()
        pos[:, 2] = robot_params.UMV.spawn_height
        quat = torch.tensor([0.0, 0.0, 0.0, 1.0], device=self.torch_device).expand(self.num_envs, 4)
        self.reset_envs(everyone, pos, quat)

    def nonfinite_envs(self) -> torch.Tensor:
        """Bool mask ``(num_envs,)`` of worlds whose state holds NaN or Inf."""
        return ~torch.isfinite(self.robot.joint_q.sum(1) + self.robot.joint_qd.sum(1))  # NaN/Inf survive a sum

    def notify_inertial(self) -> None:
        """Push changed body masses, CoMs and inertias (``model.body_*``) to the solver.

        Unless ``cfg.recompute_inertial_constants``, only the per-world mass, CoM and inertia are copied
        (Newton's own two kernels); MuJoCo's derived constants keep their nominal values (see SimCfg).
        """
        fast = getattr(self.solver, "_update_model_inertial_properties", None)  # newton 1.8 (pinned)
        if self.cfg.recompute_inertial_constants or fast is None:
            self.notify(newton.ModelFlags.BODY_INERTIAL_PROPERTIES)
        else:
            self._launch_captured("inertial", fast)

    def notify(self, flags: int) -> None:
        """Tell the solver that model arrays changed (``newton.ModelFlags``)."""
        self._launch_captured(("notify", int(flags)), lambda: self.solver.notify_model_changed(flags))
