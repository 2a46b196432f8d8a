"""Roll a policy out deterministically, keep its successful rollouts, and write the best one as a reference:
``umv motion record`` and each round of ``umv imi``.

The rollouts are the evaluation's episodes (``umv_lab/eval/flip.py``, ``umv_lab/eval/lateral_jump.py``: every
termination on, the training randomisation, from the reference's start), recorded by the episode recorder
(``umv_lab/replay/episode.py``) and converted by :func:`~umv_lab.motion.from_episode.reference_from_episode`.

- An imitation policy: the span of the reference (phase 0 to 1) of the successful rollout that tracked its reference
  best (least mean position + orientation error while phi < 1); a flip reference (a full pitch turn) asks for the
  flip's success. ``keep="best"`` (a bootstrap when nothing succeeds yet) takes the rollout that got furthest along
  the reference, cut at its end: a shorter reference.
- A waypoint policy on the side table (pi_lj0): from the start to the upright check 1 s after its landing, of the
  successful rollout that landed first.

A real rollout, unlike an averaged one, is dynamically feasible: that is why one rollout is kept, not a mean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from umv_lab.errors import ConfigError
from umv_lab.motion.from_episode import episode_end, reference_from_episode
from umv_lab.motion.reference import ReferenceMotion

KEEP = ("success", "best")


def is_flip(motion: ReferenceMotion) -> bool:
    """Whether a reference turns a full pitch rotation (its body-frame pitch rate integrated beyond 1.5 pi)."""
    from umv_lab.eval.flip import FULL_TURN
    from umv_lab.motion.keyframes import rotation_matrices

    rot = rotation_matrices(motion.base_quat.astype(np.float64))
    pitch_rate = np.einsum("tji,tj->ti", rot, motion.base_ang_vel.astype(np.float64))[:, 1]
    return abs(float(np.sum(pitch_rate[:-1]) * motion.dt)) >= FULL_TURN


@dataclass
class Choice:
    """What a batch of rollouts gave: the kept reference (or None), the recorded env it came from, the success rate."""

    motion: ReferenceMotion | None
    slot: int | None
    success_rate: float
    episodes: int
    note: str
    summary: dict[str, Any] = field(default_factory=dict)


def _pick(candidates: torch.Tensor, score: torch.Tensor) -> int | None:
    """The candidate (bool ``(N,)``) with the lowest ``score``, or None."""
    if not bool(candidates.any()):
        return None
    return int(torch.where(candidates, score, torch.full_like(score, math.inf)).argmin())


def rollout_reference(
    checkpoint: str, overrides: list[str], rollouts: int = 64, keep: str = "success", seconds: float | None = None
) -> Choice:
    """Roll ``checkpoint`` out in ``rollouts`` envs and keep one rollout as a reference (module doc)."""
    from umv_lab.mdp.imitation import imitation_state
    from umv_lab.replay.episode import EpisodeRecorder
    from umv_lab.rl.policy import load_trained

    if keep not in KEEP:
        raise ConfigError(f"keep must be one of {', '.join(KEEP)}, got '{keep}'")
    cfg, env, actor = load_trained(checkpoint, [*overrides, f"env.num_envs={rollouts}"])  # rollouts win
    recorder = EpisodeRecorder(env, list(range(env.num_envs)), task=cfg["task"])

    def hook(env: Any, dones: torch.Tensor, extras: dict[str, Any]) -> None:
        recorder.capture(env.reward_manager.reward, dones, extras)

    if cfg["formulation"] == "imitation":
        from umv_lab.eval.flip import evaluate_imitation

        motion = imitation_state(env).motion
        flip = is_flip(motion)
        out = evaluate_imitation(env, actor, flip=flip, seconds=seconds, on_step=hook)
        episode = recorder.episode()
        span = round(motion.duration / env.step_dt)
        ends = torch.tensor([min(span, episode_end(episode, s)) for s in range(env.num_envs)])
        error = out.position_error + out.orientation_error
        success = out.success
        slot = _pick(success, error)
        if slot is None and keep == "best":
            slot = _pick(torch.ones_like(success), -ends.float() + 1e-3 * error)
        scene, summary = motion.scene, out.summary(flip)
    elif cfg["formulation"] == "waypoint" and env.task_state.get("side_table") is not None:
        from umv_lab.eval.lateral_jump import evaluate_side_table

        res = evaluate_side_table(env, actor, seconds=seconds or 5.0, on_step=hook)
        episode = recorder.episode()
        ends = torch.tensor([episode_end(episode, s) for s in range(env.num_envs)])
        ends = torch.where(res.success, res.verdict_step + 1, ends)  # frame k + 1 is the state after step k
        success = res.success
        slot = _pick(success, res.verdict_step.float())
        if slot is None and keep == "best":
            slot = _pick(torch.ones_like(success), -ends.float())
        scene, summary = None, res.summary()
    else:
        raise ConfigError(
            f"record: {cfg['task']} is neither an imitation policy nor pi_lj0 (waypoint onto a side table)"
        )
    n, rate = env.num_envs, float(success.float().mean())
    if slot is None:
        return Choice(None, None, rate, n, f"no successful rollout of {n}", summary)
    end = int(ends[slot])
    if end < 2:
        return Choice(None, None, rate, n, f"the best rollout (env {slot}) lasted {end} frames: too short", summary)
    name = f"{cfg['task']}_rollout"
    ref = reference_from_episode(episode, slot, 0, end, name=name, scene=scene)
    kind = "successful" if bool(success[slot]) else "best (unsuccessful)"
    return Choice(ref, slot, rate, n, f"{kind} rollout env {slot}, frames 0-{end}", summary)
