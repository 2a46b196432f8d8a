"""The manager-based RL environment: decimation, auto-reset, time-outs, all batched on the device."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import torch

from umv_lab.envs.step_graph import StepGraph, StepPhases, StepResult
from umv_lab.envs.task_state import TaskState
from umv_lab.managers.action_manager import ActionManager
from umv_lab.managers.command_manager import CommandManager
from umv_lab.managers.curriculum_manager import CurriculumManager
from umv_lab.managers.event_manager import EventManager
from umv_lab.managers.observation_manager import ObservationManager
from umv_lab.managers.reward_manager import RewardManager
from umv_lab.managers.termination_manager import TerminationManager
from umv_lab.sim.simulation import Simulation
from umv_lab.utils.compile import compile_after_first_call, use_compile

NO_TIME_OUT = 10**9  # steps: the episode length of the evaluation mode (episodes end only by termination)


class ManagerBasedRlEnv:
    """N robots, one policy step per :meth:`step`, resets of finished episodes done in place.

    ``cfg`` is a task config (see ``tasks/*.yaml``) resolved to plain Python containers. The step
    order follows Isaac Lab: actions -> physics (decimation substeps) -> terminations -> rewards ->
    curriculum and resets of finished environments -> interval events -> commands -> observations.
    No step involves a per-environment Python loop or a host synchronisation.
    """

    def __init__(self, cfg: dict[str, Any], sim: Simulation, num_steps_per_env: int = 24, log: bool = True) -> None:
        self.cfg = cfg
        self.sim = sim
        self.num_envs = sim.num_envs
        self.device = sim.torch_device
        self.step_dt = sim.step_dt
        self.physics_dt = sim.physics_dt
        self.decimation = sim.cfg.decimation
        self.max_episode_length_s = float(cfg["episode_length_s"])
        self.max_episode_length = math.ceil(self.max_episode_length_s / self.step_dt)
        self.num_steps_per_env = num_steps_per_env
        self.common_step_counter = 0
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.randomizer = sim.randomizer
        self.nonfinite_count = torch.zeros((), dtype=torch.long, device=self.device)
        self.tensor_cache: dict = {}  # constant tensors of the terms (``mdp/indexing.cached_tensor``)
        self.extras: dict[str, Any] = {}
        self.step_graph: StepGraph | None = None  # the CUDA-graph replay of the step (CUDA only)
        self.task_state = TaskState()  # the terms' state that checkpoints keep (terrain levels, ...)
        # managers (commands first: observations and rewards read them)
        self.command_manager = CommandManager(self, cfg.get("commands") or {})
        self.action_manager = ActionManager(self, cfg["actions"])
        self.event_manager = EventManager(self, cfg.get("events") or {})
        self.termination_manager = TerminationManager(self, cfg.get("terminations") or {})
        self.reward_manager = RewardManager(self, cfg.get("rewards") or {})
        self.curriculum_manager = CurriculumManager(self, cfg.get("curriculum") or {})
        self.compiled = use_compile(cfg.get("compile", "auto"), self.device)
        self._section_fns = self._section_functions(self.compiled)
        everyone = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        self.event_manager.apply("startup", everyone)
        self._reset(everyone)
        self.observation_manager = ObservationManager(self, cfg["observations"])
        self.obs = self.observation_manager.compute()
        if log:
            print(self.summary(), flush=True)
        if self.device.type == "cuda" and cfg.get("cuda_graph", True):
            self.step_graph = StepGraph(sim, (self.num_envs, self.action_manager.action_dim), self.phases())

    def _section_functions(self, compiled: bool) -> dict[str, Callable[..., None]]:
        """The step's manager sections, the pure-torch ones ``torch.compile``d (elementwise chains fused) if
        ``compiled``. Resets stay eager: their Warp launches would split them into pieces that dynamo
        recompiles on every call (seen on an H200)."""
        pure: dict[str, Callable[..., None]] = {
            "actions": self._process_actions,
            "terminations": self._compute_terminations,
            "rewards": self._compute_rewards,
            "interval_events": self._interval_events,
            "commands": self._update_commands,
            "observations": self._compute_observations,
        }
        if compiled:
            pure = {k: compile_after_first_call(f) for k, f in pure.items()}
        return {**pure, "resets": self._reset_finished}

    # ------------------------------------------------------------------------------------- helpers
    @property
    def learning_iteration(self) -> int:
        """PPO iterations done so far (policy steps / steps per iteration)."""
        return self.common_step_counter // self.num_steps_per_env

    @property
    def robot(self) -> Any:
        return self.sim.robot

    def summary(self) -> str:
        managers = (
            self.action_manager,
            self.command_manager,
            self.observation_manager,
            self.reward_manager,
            self.termination_manager,
            self.event_manager,
            self.curriculum_manager,
        )
        return "\n".join(m.summary() for m in managers)

    # ---------------------------------------------------------------------------------------- step
    def step(self, action: torch.Tensor) -> StepResult:
        """Apply ``action (N, A)``; returns observations, reward, dones and extras.

        On CUDA the two device phases of the step replay as CUDA graphs (see ``envs/step_graph.py``);
        the curriculum, which makes Python decisions, runs eagerly between them.
        """
        if self.step_graph is not None:
            return self.step_graph.step(action)
        return self.eager_step(action)

    def eager_step(self, action: torch.Tensor) -> StepResult:
        """The step without graphs: the one composition of its phases (the graph replays the same phases)."""
        self.physics_phase(action.to(self.device))
        self.between_phases()
        return self.step_result(self.reset_phase())

    def phases(self) -> StepPhases:
        """The step's phases, for :class:`StepGraph`."""
        return StepPhases(
            physics=self.physics_phase,
            between=self.between_phases,
            reset=self.reset_phase,
            result=self.step_result,
            eager=self.eager_step,
        )

    def physics_phase(self, action: torch.Tensor) -> None:
        """Actions, physics substeps, terminations, rewards (device work only: capturable)."""
        for _, run in self.physics_sections(action):
            run()

    def between_phases(self) -> None:
        """The step's Python decisions between the two device phases: the step counter and the curriculum."""
        self.common_step_counter += 1
        self.curriculum_manager.compute(self._dones)

    def reset_phase(self) -> dict[str, torch.Tensor]:
        """Resets of finished episodes, interval events, commands, observations (capturable); the episode logs."""
        for _, run in self.reset_sections():
            run()
        return self._reset_logs

    def step_result(self, reset_logs: dict[str, Any]) -> StepResult:
        """Observations, reward, dones and extras (episode logs ``reset_logs``, curriculum, diagnostics)."""
        return self.obs, self._reward, self._dones, self._extras(reset_logs)

    def physics_sections(self, action: torch.Tensor) -> list[tuple[str, Callable[[], None]]]:
        """The physics phase as named pieces, in order: actions, physics substeps, terminations, rewards.

        Device work only (capturable); ``umv bench env profile=true`` times each piece on its own.
        """
        fns = self._section_fns
        return [
            ("actions", lambda: fns["actions"](action)),
            ("physics", self.sim.step),
            ("terminations", fns["terminations"]),
            ("rewards", fns["rewards"]),
        ]

    def reset_sections(self) -> list[tuple[str, Callable[[], None]]]:
        """The reset phase as named pieces, in order: resets of finished episodes, interval events,
        commands, observations (capturable)."""
        fns = self._section_fns
        return [
            ("resets", fns["resets"]),
            ("interval_events", fns["interval_events"]),
            ("commands", fns["commands"]),
            ("observations", fns["observations"]),
        ]

    def _process_actions(self, action: torch.Tensor) -> None:
        self.action_manager.process(action)

    def _interval_events(self) -> None:
        self.event_manager.apply("interval", self._dones, self.step_dt)

    def _update_commands(self) -> None:
        self.command_manager.update(self.step_dt)

    def _compute_terminations(self) -> None:
        self.episode_length_buf += 1
        nonfinite = self.sim.nonfinite_envs()
        self._nonfinite = nonfinite
        self._dones = self.termination_manager.compute() | nonfinite
        self._terminated = self.termination_manager.terminated | nonfinite
        self._time_outs = self.termination_manager.time_outs & ~nonfinite

    def _compute_rewards(self) -> None:
        nonfinite = self._nonfinite
        reward = self.reward_manager.compute(self.step_dt)
        self._reward = torch.where(nonfinite, torch.zeros_like(reward), torch.nan_to_num(reward))
        self.nonfinite_count += nonfinite.sum()

    def _reset_finished(self) -> None:
        # On the CPU a host check is free: skip the reset work in the (most) steps where nothing ended.
        # On CUDA the masked reset always runs, without synchronising, inside the step graph.
        if self.device.type != "cpu" or bool(self._dones.any()) or not hasattr(self, "_reset_logs"):
            self._reset_logs = self._reset(self._dones)

    def _compute_observations(self) -> None:
        self.obs = self.observation_manager.compute()

    def _extras(self, reset_logs: dict[str, Any]) -> dict[str, Any]:
        log = dict(reset_logs)
        log.update(self.curriculum_manager.logs())
        log["Diagnostics/nonfinite_resets"] = self.nonfinite_count.float()
        self.extras = {"log": log, "time_outs": self._time_outs, "terminated": self._terminated}
        return self.extras

    def _reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        """Reset the environments in ``env_mask``; returns the managers' episode logs."""
        logs: dict[str, torch.Tensor] = {}
        for m in (self.reward_manager, self.termination_manager):
            logs.update(m.reset(env_mask))
        self.event_manager.apply("reset", env_mask)
        logs.update(self.command_manager.reset(env_mask))
        self.action_manager.reset(env_mask)
        if hasattr(self, "observation_manager"):
            self.observation_manager.reset(env_mask)
        self.episode_length_buf.masked_fill_(env_mask, 0)
        return logs

    def reset(self) -> dict[str, torch.Tensor]:
        """Reset every environment and return the observations."""
        everyone = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        self._reset(everyone)
        self.obs = self.observation_manager.compute()
        return self.obs

    def set_evaluation_mode(self) -> None:
        """Run as a deployed policy: no curriculum, no interval events (pushes), no training-only events (starts
        that are not the task's), no time-outs, every termination term on (the state at the end of training: Table
        S10's switches have all been made)."""
        self.curriculum_manager.disable()
        self.event_manager.disable_mode("interval")
        self.event_manager.disable_training_only()
        self.termination_manager.enable_all()
        self.max_episode_length = NO_TIME_OUT
        self.invalidate_step_graph()  # the time-out length is baked into a captured step

    def invalidate_step_graph(self) -> None:
        """Note that a Python-side setting changed (a reward weight, an enabled term, a parameter), so a
        captured step must be captured again before its next replay."""
        if self.step_graph is not None:
            self.step_graph.invalidate()
