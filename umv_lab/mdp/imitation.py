"""Motion imitation (flip pi_f, lateral jump pi_lj; paper Table 1 rows 14-15, Tables S1, S7-S10): the phase
command and the reference's per-env clock. Rewards, terminations, RSI and the tables live in
``imitation_rewards.py``, ``imitation_terminations.py``, ``imitation_events.py``, ``imitation_scene.py``.

- ``reference_phase``: the command ``phi (N, 1)`` (Table S1(B) "phase clock"), rising linearly from the episode's
  start phase to 1 over the reference's duration, then held at 1 (the episode lasts longer: Table S7(B)). The
  reference is a file or a generator (``umv_lab/motion/generators.py``), on the device as a
  :class:`~umv_lab.motion.track.ReferenceTrack`.
- :class:`ImitationState` (``env.task_state["imitation"]``): the track and every env's clock (start phase,
  elapsed time, whether the episode started at the reference's start). Terms read the reference at the current
  physics time through :meth:`ImitationState.reference` (one step ahead of the last command update, so a reward
  compares the state after the physics step with the reference at that instant).

Readings and thresholds: ``docs/imitation_tasks.md``.
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.registry import register
from umv_lab.managers.term import LastEpisodeStat
from umv_lab.motion.generators import load_reference
from umv_lab.motion.reference import ReferenceMotion
from umv_lab.motion.track import ReferenceSample, ReferenceTrack

IMITATION = "imitation"  # the name of the state in ``env.task_state``
GATES = ("during", "after", "always")


class ImitationState:
    """The reference on the device and every env's clock (persistent tensors, written in place: capturable).

    ``start_phase (N,)`` is where the env's episode began on the reference (set by RSI, 0 without it),
    ``elapsed (N,)`` [s] the time since its reset as of the last command update, ``absolute (N,)`` whether the
    episode began at the reference's start. ``absolute_ratio`` overrides RSI's ratio when set (an evaluation sets
    1.0: every episode from the start).
    """

    def __init__(self, env: Any, motion: ReferenceMotion) -> None:
        n, dev = env.num_envs, env.device
        self.motion = motion
        self.track = ReferenceTrack(motion, env.robot.joint_names, dev)
        self.duration = motion.duration
        self.step_dt = float(env.step_dt)
        self.start_phase = torch.zeros(n, device=dev)
        self.elapsed = torch.zeros(n, device=dev)
        self.absolute = torch.ones(n, dtype=torch.bool, device=dev)
        self.absolute_ratio: float | None = None
        self.digest = motion.digest()

    def phase(self, ahead_s: float = 0.0) -> torch.Tensor:
        """``clamp(start + (elapsed + ahead_s) / duration, 0, 1)`` ``(N,)``."""
        return (self.start_phase + (self.elapsed + ahead_s) / self.duration).clamp(0.0, 1.0)

    def current_phase(self) -> torch.Tensor:
        """The phase at the current physics time (one policy step after the last command update) ``(N,)``."""
        return self.phase(self.step_dt)

    def reference(self) -> ReferenceSample:
        """The reference at :meth:`current_phase` for every env."""
        return self.track.sample(self.current_phase())

    def state_dict(self) -> dict[str, Any]:
        """The clocks (CPU tensors) and which reference they run on."""
        return {
            "start_phase": self.start_phase.detach().cpu().clone(),
            "elapsed": self.elapsed.detach().cpu().clone(),
            "absolute": self.absolute.detach().cpu().clone(),
            "reference": self.digest,
            "name": str(self.motion.meta.get("name", "?")),
            "duration": self.duration,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Check that a resumed run tracks the reference it was trained on (a warning naming both otherwise).

        The saved clocks are not put back: they belong to episodes whose robot states a checkpoint does not
        keep; each env goes on with the episode RSI gave it when the env was built (docs/imitation_tasks.md).
        """
        saved = state.get("reference")
        if saved is not None and saved != self.digest:
            print(
                f"[umv_lab] warning: the checkpoint was trained on reference {state.get('name')} ({saved}); this run "
                f"tracks {self.motion.meta.get('name', '?')} ({self.digest})",
                flush=True,
            )


def imitation_state(env: Any) -> ImitationState:
    """The env's :class:`ImitationState`; a ConfigError if the task has no ``reference_phase`` command."""
    state = env.task_state.get(IMITATION)
    if state is None:
        raise ConfigError("this term needs the imitation reference: add a command with func: reference_phase")
    return state


def gate(env: Any, active: str) -> torch.Tensor | float:
    """Weight ``(N,)`` of a term active ``during`` the reference (phase < 1), ``after`` it, or ``always`` (1.0)."""
    if active == "always":
        return 1.0
    phase = imitation_state(env).current_phase()
    if active == "during":
        return (phase < 1.0).float()
    if active == "after":
        return (phase >= 1.0).float()
    raise ConfigError(f"imitation: active must be one of {', '.join(GATES)}, got '{active}'")


@register("command", "reference_phase")
class ReferencePhase:
    """The phase clock ``phi (N, 1)`` over a reference: a file ``reference`` (.npz) or a ``generator``
    (``{name: flip|lateral_jump, <setting>: <value>}``, made at task start); exactly one of them.

    The episode must last longer than the reference (Table S7(B) rewards apply after it): ``env.episode_length_s``
    greater than its duration. Metrics of each finished episode (``Metrics/<command>/...``): ``success`` (it began
    at the reference's start and its phase reached 1: "completed the reference", what Table S7's footnote and the
    curriculum count), ``phase`` (the phase reached), ``absolute`` (began at the start).
    """

    def __init__(self, env: Any, reference: str | None = None, generator: dict | None = None) -> None:
        motion = load_reference(reference, generator, env.sim.cfg.robot_version, "commands: reference_phase")
        if env.max_episode_length_s <= motion.duration:
            raise ConfigError(
                f"commands: reference_phase: env.episode_length_s ({env.max_episode_length_s:g} s) must exceed the "
                f"reference's duration ({motion.duration:.2f} s): the post-imitation rewards (Table S7 B) need time "
                "after it"
            )
        self.env = env
        self.source = reference if reference is not None else f"generator:{(generator or {}).get('name')}"
        self.state = env.task_state.get_or_create(IMITATION, lambda: ImitationState(env, motion))
        n, dev = env.num_envs, env.device
        self.command = torch.zeros(n, 1, device=dev)
        self.reached = torch.zeros(n, device=dev)  # highest phase of the running episode
        # whether the running episode began at the reference's start: RSI (a reset event, run before the commands'
        # reset) has already overwritten ``state.absolute`` with the next episode's draw when :meth:`reset` counts
        self.began_at_start = torch.zeros(n, dtype=torch.bool, device=dev)
        self._steps = torch.zeros(n, dtype=torch.long, device=dev)
        self._stats = LastEpisodeStat(["success", "phase", "absolute"], n, dev)
        self.reset(torch.ones(n, dtype=torch.bool, device=dev))

    @property
    def motion(self) -> ReferenceMotion:
        return self.state.motion

    def _refresh(self) -> None:
        phase = self.state.phase()
        self.command[:, 0] = phase
        torch.maximum(self.reached, phase, out=self.reached)

    def update(self, dt: float) -> None:
        self.state.elapsed += dt
        self._steps += 1
        self._refresh()

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        state = self.state
        finished = env_mask & (self._steps > 0)
        success = self.began_at_start & (self.reached >= 1.0)
        self._stats.record(finished, {"success": success, "phase": self.reached, "absolute": self.began_at_start})
        self.began_at_start.copy_(torch.where(env_mask, state.absolute, self.began_at_start))
        state.elapsed.masked_fill_(env_mask, 0.0)
        self._steps.masked_fill_(env_mask, 0)
        self.reached.copy_(torch.where(env_mask, state.start_phase, self.reached))
        self._refresh()
        return self._stats.means()

    def metric(self, name: str) -> torch.Tensor:
        """Per-env ``name`` (success, phase, absolute) of each env's latest finished episode ``(N,)``."""
        return self._stats.values[name]

    def describe(self) -> dict[str, Any]:
        m = self.motion
        return {
            "layout": ["phi (0 at the reference's start, 1 at its end and after)"],
            "reference": self.source,
            "reference_name": m.meta.get("name"),
            "digest": self.state.digest,
            "duration_s": m.duration,
            "frames": m.num_frames,
        }
