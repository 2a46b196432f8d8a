"""The flip probe's open-loop profile played in the flip task's own env: does the task let a reachable flip through?

A probe reference (``flip_reference.py``) is a rollout of the simulated robot itself, with nominal physics and no
noise. The task adds Table S8's randomisation (masses, CoM, friction, motor strength, PD gains, action delay, joint
friction), RSI's noise on the start state and Table S9's terminations. This plays the probe's setpoints, as the
task's actions (``a = q_des / k_a`` with Table S2's scales; the steering held at 0), through the flip evaluation
(``eval/flip.py``: every episode from the reference's start, every termination on, no pushes) and prints its
verdicts, the terminations that ended the episodes, and the largest action each joint needed (the policy starts
with an action noise of std 1 about a mean near 0). ``randomize=false`` removes every event but RSI and RSI's noise:
the probe's own conditions inside the task.

``python -m umv_lab.capability.flip_replay profile=<probe.json> reference=<probe.npz> [num_envs=64]
[randomize=true] [sim.device=cpu] [override ...]`` (the shipped pair: ``assets/references/flip_open_loop.json`` and
``.npz``, from ``python -m umv_lab.capability.flip speed=2 flight=0.6 limits=flip out=<probe.json>
reference=<probe.npz>``; overrides: the task's, e.g. ``~env.terminations.wheel_impact``)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import torch

from umv_lab.capability.flip import decode, knot_setpoints, rsi_events
from umv_lab.cli.options import Command, Option
from umv_lab.errors import ConfigError

OPTIONS = Command(
    "flip replay",
    (
        Option("profile", help="the flip probe's out= JSON (its params are replayed)"),
        Option("reference", help="the probe's reference= file (.npz) that the task imitates"),
        Option("num_envs", "int", 64, "episodes", positive=True),
        Option("randomize", "bool", True, "the task's events as configured (false: RSI alone, without noise)"),
        Option("sim.device", default="cpu", help="cpu or cuda"),
    ),
    usage="profile=<probe.json> reference=<probe.npz> [name=value ...] [task override ...]",
    program="python -m umv_lab.capability.flip_replay",
    overrides=True,
)
RSI_NOISE_KEYS = ("base", "joint_pos_noise", "joint_vel_noise")
# The reference's own start: the probe's joints (0) instead of RSI's "from scratch" draws (task overrides).
OWN_START = tuple(f"env.events.rsi.params.joint_pos_absolute.{j}=[0.0,0.0]" for j in ("q_n", "q_h", "q_s"))


class OpenLoopActor:
    """A stand-in for a policy: the probe's setpoints ``start_s + k dt`` after the reference's start (``k`` steps
    after the reset), as the task's actions; ``gain (N,)`` scales each env's head and neck setpoints (1: the
    probe's)."""

    def __init__(
        self,
        profile: dict[str, torch.Tensor],
        joints: tuple[str, ...],
        scales: torch.Tensor,
        dt: float,
        start_s: float = 0.0,
        gain: torch.Tensor | None = None,
    ):
        unknown = set(joints) - {"q_n", "q_h", "q_w", "q_s"}
        if unknown:
            raise ConfigError(f"flip replay: the probe sets q_n, q_h, q_w (q_s held at 0), not {sorted(unknown)}")
        self.profile, self.joints, self.scales, self.dt = profile, joints, scales, dt
        self.start_s, self.gain = start_s, gain
        self.steps = 0
        self.peak = torch.zeros_like(scales)  # the largest |action| per joint

    def __call__(self, obs: Any) -> torch.Tensor:
        self.steps += 1
        neck, head, wheel = knot_setpoints(self.profile, self.start_s + self.steps * self.dt)
        if self.gain is not None:
            neck, head = neck * self.gain, head * self.gain
        setpoint = {"q_n": neck, "q_h": head, "q_w": wheel, "q_s": torch.zeros_like(neck)}
        action = torch.stack([setpoint[j] for j in self.joints], 1) / self.scales
        self.peak = torch.maximum(self.peak, action.abs().amax(0))
        return action


def nominal(cfg: dict[str, Any]) -> None:
    """Drop every event of ``cfg`` but RSI, and RSI's noise (the start's joints drawn "from scratch" stay)."""
    rsi = rsi_events(cfg)
    if not rsi:
        raise ConfigError("flip replay: the task has no reference_state_init event")
    cfg["env"]["events"] = rsi
    for term in rsi.values():
        for key in RSI_NOISE_KEYS:
            term["params"].pop(key, None)


def replay_env(opts: dict[str, Any], overrides: list[str]) -> tuple[Any, dict[str, torch.Tensor], Any, dict]:
    """The flip task's env on the probe's reference (``opts``: profile, reference, num_envs, randomize,
    sim.device), the probe's decoded profile (one per env), the task's joint action term and the run config."""
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import build_env

    for key in ("profile", "reference"):
        if not Path(opts[key]).is_file():
            raise ConfigError(f"flip replay: {key}={opts[key]}: no such file")
    figures = json.loads(Path(opts["profile"]).read_text())
    if "params" not in figures or "profile" not in figures:
        raise ConfigError(f"flip replay: {opts['profile']} is not a flip probe's out= file (no params/profile)")
    cfg = compose_task("flip")
    base = [
        f"env.num_envs={opts['num_envs']}",
        f"sim.device={opts['sim.device']}",
        f"env.commands.phase.params.reference={opts['reference']}",
        "env.commands.phase.params.generator=null",
    ]
    if not opts["randomize"]:
        nominal(cfg)
    env = build_env(cfg, base + overrides)
    params = torch.tensor(figures["params"], device=env.device).expand(env.num_envs, -1)
    return env, decode(params, float(figures["profile"]["speed"])), env.action_manager.terms[0].func, cfg


def replay(opts: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Run the replay (module doc); the evaluation's summary plus the peak actions."""
    from umv_lab.eval.flip import evaluate_imitation

    env, profile, term, _ = replay_env(opts, overrides)
    actor = OpenLoopActor(profile, term.joints, term.scales, env.step_dt)
    outcome = evaluate_imitation(env, actor, flip=True)
    return {
        **outcome.summary(flip=True),
        "randomize": opts["randomize"],
        "peak_action": dict(zip(term.joints, [round(float(v), 1) for v in actor.peak])),
        "action_scales": dict(zip(term.joints, term.scales.tolist())),
    }


def main(argv: list[str]) -> int:
    """Print the replay's figures as JSON (options: :data:`OPTIONS`)."""
    try:
        opts, overrides = OPTIONS.parse(argv)
        missing = [key for key in ("profile", "reference") if not opts[key]]
        if missing:
            raise ConfigError(f"flip replay: {' and '.join(k + '=' for k in missing)} required")
        print(json.dumps(replay(opts, overrides), indent=1))
    except ConfigError as e:
        print(f"{e}\n{OPTIONS.help()}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
