"""What the flip task pays for part of the push: its return along the line from no push to the probe's flip.

Each env plays the flip probe's open-loop setpoints (``flip_replay.OpenLoopActor``) with its head and neck setpoints
scaled by a gain (0: the joints held at the fold, the rear wheel as the probe; 1: the probe's flip), from the
reference's own start (the probe's start joints, no randomisation, no RSI noise) or, with ``start_phase=u``, from
RSI's start at phase ``u`` of the reference (its joints and velocities). The env is as at the first training
iteration (Table S10's switches not yet made), so the figures are what a new policy's episodes earn: the return
(the sum of the step rewards to the first termination or time-out), its discounted value (the agent's gamma),
the episode's length, the highest phase reached and the terminations that ended it. A return flat in the gain
near 0 means no gradient for an action noise of a few units to follow.

``python -m umv_lab.capability.flip_landscape [gains=0,0.1,0.25,0.5,0.75,1] [start_phase=0] [repeats=2]
[profile=assets/references/flip_open_loop.json] [reference=assets/references/flip_open_loop.npz] [task override ...]``
"""

from __future__ import annotations

import sys
from typing import Any

import torch

from umv_lab.capability.flip_replay import OWN_START, OpenLoopActor, replay_env
from umv_lab.cli.options import Command, Option
from umv_lab.config.paths import REPO_ROOT
from umv_lab.errors import ConfigError

SHIPPED = REPO_ROOT / "assets" / "references" / "flip_open_loop"
OPTIONS = Command(
    "flip landscape",
    (
        Option("gains", default="0,0.1,0.25,0.5,0.75,1", help="head/neck setpoint gains, comma-separated"),
        Option("start_phase", "float", 0.0, "RSI's start phase u in [0, 1) (0: the reference's own start)"),
        Option("repeats", "int", 2, "episodes per gain", positive=True),
        Option("profile", default=str(SHIPPED.with_suffix(".json")), help="the flip probe's out= JSON"),
        Option("reference", default=str(SHIPPED.with_suffix(".npz")), help="the probe's reference (.npz)"),
        Option("sim.device", default="cpu", help="cpu or cuda"),
    ),
    usage="[gains=0,0.5,1] [start_phase=u] [repeats=N] [profile=..] [reference=..] [task override ...]",
    program="python -m umv_lab.capability.flip_landscape",
    overrides=True,
)


def parse_gains(text: str) -> list[float]:
    """``"0,0.5,1"`` -> ``[0.0, 0.5, 1.0]``; a clear error for anything else."""
    try:
        gains = [float(g) for g in text.split(",") if g.strip()]
    except ValueError:
        raise ConfigError(f"flip landscape: gains={text}: comma-separated numbers expected") from None
    if not gains:
        raise ConfigError("flip landscape: gains= is empty")
    return gains


@torch.no_grad()
def landscape(opts: dict[str, Any], overrides: list[str]) -> list[dict[str, Any]]:
    """One row per gain (module doc): mean return, discounted return, episode length [s], phase reached, endings."""
    from umv_lab.mdp.imitation import imitation_state
    from umv_lab.rl.policy import act

    gains, u = parse_gains(opts["gains"]), float(opts["start_phase"])
    if not 0.0 <= u < 1.0:
        raise ConfigError(f"flip landscape: start_phase={u}: a phase in [0, 1) expected")
    reps = int(opts["repeats"])
    at_phase = [f"env.events.rsi.params.phase_range=[{u},{u}]"]
    env_opts = {**opts, "num_envs": len(gains) * reps, "randomize": False}
    env, profile, term, cfg = replay_env(env_opts, [*OWN_START, *at_phase, *overrides])
    state = imitation_state(env)
    state.absolute_ratio = 1.0 if u == 0.0 else 0.0
    gamma = float(cfg["agent"]["algorithm"]["gamma"])
    n, dev = env.num_envs, env.device
    gain = torch.tensor(gains, device=dev).repeat_interleave(reps)
    obs = env.reset()
    actor = OpenLoopActor(profile, term.joints, term.scales, env.step_dt, start_s=u * state.duration, gain=gain)
    ret, disc, steps = torch.zeros(n, device=dev), torch.zeros(n, device=dev), torch.zeros(n, device=dev)
    phase = state.current_phase().clone()
    alive = torch.ones(n, dtype=torch.bool, device=dev)
    ended = torch.zeros(n, len(env.termination_manager.names), dtype=torch.bool, device=dev)
    for k in range(env.max_episode_length):
        obs, reward, dones, _ = env.step(act(actor, obs, n))
        ret += reward * alive
        disc += gamma**k * reward * alive
        steps += alive.float()
        phase = torch.where(alive, torch.maximum(phase, state.current_phase()), phase)
        ended |= env.termination_manager.table & (alive & dones).unsqueeze(1)
        alive &= ~dones
        if not alive.any():
            break
    rows = []
    for i, g in enumerate(gains):
        s = slice(i * reps, (i + 1) * reps)
        counts = ended[s].sum(0).tolist()
        rows.append(
            {
                "gain": g,
                "return": round(float(ret[s].mean()), 3),
                "discounted": round(float(disc[s].mean()), 3),
                "length_s": round(float(steps[s].mean()) * env.step_dt, 2),
                "phase": round(float(phase[s].mean()), 3),
                "ended_by": {nm: int(c) for nm, c in zip(env.termination_manager.names, counts) if c},
            }
        )
    return rows


def main(argv: list[str]) -> int:
    """Print one line per gain (options: :data:`OPTIONS`)."""
    try:
        opts, overrides = OPTIONS.parse(argv)
        rows = landscape(opts, overrides)
    except ConfigError as e:
        print(f"{e}\n{OPTIONS.help()}", file=sys.stderr)
        return 2
    print(f"start phase {opts['start_phase']}: gain | return | discounted | length [s] | phase reached | ended by")
    for r in rows:
        print(
            f"{r['gain']:5.2f} | {r['return']:8.3f} | {r['discounted']:8.3f} | {r['length_s']:5.2f} | "
            f"{r['phase']:.3f} | {r['ended_by'] or 'time-out'}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
