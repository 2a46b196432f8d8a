"""Iterative motion imitation (IMI, paper: Methods "Motion Imitation", after Kim et al.): ``umv imi task=flip
rounds=K``, one resumable command.

Round ``k`` trains the task against ``round_<k>/reference.npz`` with the existing trainer
(:func:`umv_lab.rl.train.train`, run directory ``round_<k>/run``), rolls the trained policy out deterministically
(:func:`umv_lab.motion.rollout.rollout_reference`), keeps the best successful rollout and writes it as
``round_<k+1>/reference.npz``; without a successful rollout the reference is kept. Round 0's reference is the
task's own (its generator or file). With ``warm_start`` (default) a round starts from the previous round's last
checkpoint and trains ``iterations`` more, so K rounds of N iterations cost what one round of K x N does (the
equal-budget comparison of the issue) and the iteration-based schedules (Table S10) run on.

``imi.json`` in the output folder records the plan and every round (its reference and digest, run directory,
success rate of its rollouts, which rollout became the next reference); ``umv imi resume=<dir>`` goes on from the
last finished step: a round's training resumes from its latest checkpoint, a round trained but not rolled out is
rolled out. ``init=<run dir | model_<it>.pt>`` makes an earlier training of the task round 0: its configuration
and latest checkpoint are copied in as round 0's, trained, so the loop begins with its rollouts.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from umv_lab.config.loader import apply_overrides, compose_task
from umv_lab.config.paths import LOGS_DIR
from umv_lab.errors import ConfigError
from umv_lab.motion.generators import load_reference
from umv_lab.motion.reference import ReferenceMotion

STATE_FILE = "imi.json"


@dataclass
class ImiPlan:
    """What ``umv imi`` runs: ``rounds`` rounds of ``iterations`` PPO iterations of ``task`` (with ``overrides``),
    ``rollouts`` deterministic rollouts after each, ``keep`` success|best (rollout.py); ``init``: a trained run of the
    task that stands for round 0."""

    task: str
    rounds: int
    iterations: int
    rollouts: int = 64
    keep: str = "success"
    warm_start: bool = True
    seconds: float | None = None
    overrides: list[str] = field(default_factory=list)
    init: str | None = None


def phase_command(cfg: dict[str, Any]) -> str:
    """The name of the task's ``reference_phase`` command; a ConfigError if it has none."""
    for name, term in (cfg["env"].get("commands") or {}).items():
        if (term or {}).get("func") == "reference_phase":
            return name
    raise ConfigError(f"imi: task {cfg['task']} is not an imitation task (no command with func: reference_phase)")


def _round_dir(out: Path, k: int) -> Path:
    return out / f"round_{k:02d}"


def _save(out: Path, state: dict[str, Any]) -> None:
    tmp = out / (STATE_FILE + ".tmp")
    tmp.write_text(json.dumps(state, indent=2))
    tmp.replace(out / STATE_FILE)  # atomic: an interruption leaves the previous record


def task_config(plan: ImiPlan) -> dict[str, Any]:
    """The rounds' configuration: the task's, or the ``init`` run's (the training it goes on with), then overrides."""
    if plan.init:
        from umv_lab.rl.checkpoints import resolve_checkpoint
        from umv_lab.rl.policy import run_config_of

        cfg = run_config_of(resolve_checkpoint(plan.init))
    else:
        cfg = compose_task(plan.task)
    return apply_overrides(cfg, list(plan.overrides))


def _adopt(out: Path, plan: ImiPlan, reference: Path) -> tuple[dict[str, Any], int]:
    """Round 0's record for ``plan.init``: its checkpoint and config copied into ``round_00/run``; and the iterations
    it had done (``model_<it>.pt`` holds iteration ``it``, the ``it + 1``-th)."""
    from umv_lab.rl.checkpoints import load_checkpoint, resolve_checkpoint, run_dir_of

    ckpt = resolve_checkpoint(plan.init)  # its config.yaml was read by task_config
    done = int(load_checkpoint(ckpt)["iter"]) + 1
    run_dir = _round_dir(out, 0) / "run"
    run_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy2(run_dir_of(ckpt) / "config.yaml", run_dir / "config.yaml")
    shutil.copy2(ckpt, run_dir / ckpt.name)
    motion = ReferenceMotion.load(reference)
    entry = {"round": 0, "reference": str(reference), "digest": motion.digest(), "status": "trained"}
    return entry | {"run_dir": str(run_dir), "init": str(ckpt)}, done


def start(plan: ImiPlan, out: Path | None = None) -> Path:
    """Create the output folder with round 0's reference (the task's) and ``imi.json``; returns the folder."""
    if plan.rounds < 1 or plan.iterations < 1 or plan.rollouts < 1:
        raise ConfigError("imi: rounds, iterations and rollouts must be positive")
    cfg = task_config(plan)
    if plan.init and plan.task and compose_task(plan.task)["task"] != cfg["task"]:
        raise ConfigError(f"imi: init: '{plan.init}' trained task {cfg['task']}, not {plan.task}")
    params = cfg["env"]["commands"][phase_command(cfg)].get("params") or {}
    motion = load_reference(params.get("reference"), params.get("generator"), cfg["sim"]["robot_version"], "imi")
    out = Path(out) if out else LOGS_DIR / "imi" / plan.task / time.strftime("%Y-%m-%d_%H-%M-%S")
    if (out / STATE_FILE).exists():
        raise ConfigError(f"imi: {out} already holds an IMI run; continue it with resume={out}")
    out.mkdir(parents=True, exist_ok=True)
    reference = _round_dir(out, 0) / "reference.npz"
    motion.save(reference)
    post = float(cfg["env"]["episode_length_s"]) - motion.duration
    rounds, base = [], 0
    if plan.init:
        entry, base = _adopt(out, plan, reference)
        rounds.append(entry)
    _save(out, {"plan": asdict(plan), "post_s": post, "base_iteration": base, "rounds": rounds})
    return out


def _train_round(out: Path, state: dict[str, Any], plan: ImiPlan, k: int, reference: Path) -> Path:
    """Train round ``k`` against ``reference`` in ``round_<k>/run`` (resuming its checkpoints if any)."""
    from umv_lab.rl.checkpoints import checkpoints
    from umv_lab.rl.train import train

    cfg = task_config(plan)
    motion = ReferenceMotion.load(reference)
    cfg["env"]["commands"][phase_command(cfg)]["params"] = {"reference": str(reference.resolve()), "generator": None}
    cfg["env"]["episode_length_s"] = round(motion.duration + float(state["post_s"]), 4)
    trained = k if plan.init else k + 1  # rounds trained by the end of this one (an init run is round 0's)
    base = int(state.get("base_iteration", 0))
    cfg["agent"]["max_iterations"] = base + plan.iterations * trained if plan.warm_start else plan.iterations
    run_dir = _round_dir(out, k) / "run"
    run_dir.mkdir(parents=True, exist_ok=True)
    if plan.warm_start and k > 0 and not checkpoints(run_dir):
        previous = checkpoints(_round_dir(out, k - 1) / "run")
        if previous:
            shutil.copy2(previous[-1], run_dir / previous[-1].name)  # the policy goes on from where it was
    cfg["run"]["resume_dir"] = str(run_dir)  # train() writes into this folder (from scratch while it is empty)
    return train(cfg)


def resume(out: Path, rounds: int | None = None) -> Path:
    """Run (or go on with) the IMI rounds recorded in ``out/imi.json``; ``rounds`` may extend the plan."""
    from umv_lab.motion.rollout import rollout_reference

    out = Path(out)
    if not (out / STATE_FILE).is_file():
        raise ConfigError(f"imi: resume: '{out}' holds no {STATE_FILE}")
    state = json.loads((out / STATE_FILE).read_text())
    plan = ImiPlan(**state["plan"])
    if rounds is not None and rounds != plan.rounds:
        plan.rounds = rounds
        state["plan"]["rounds"] = rounds
        _save(out, state)
    for k in range(plan.rounds):
        if k < len(state["rounds"]) and state["rounds"][k]["status"] == "done":
            continue
        reference = _round_dir(out, k) / "reference.npz"
        if k == len(state["rounds"]):
            motion = ReferenceMotion.load(reference)
            state["rounds"].append(
                {"round": k, "reference": str(reference), "digest": motion.digest(), "status": "training"}
            )
            _save(out, state)
        entry = state["rounds"][k]
        if entry["status"] == "training":
            print(f"[umv imi] round {k}: training against {reference}", flush=True)
            entry["run_dir"] = str(_train_round(out, state, plan, k, reference))
            entry["status"] = "trained"
            _save(out, state)
        print(f"[umv imi] round {k}: {plan.rollouts} deterministic rollouts", flush=True)
        choice = rollout_reference(entry["run_dir"], list(plan.overrides), plan.rollouts, plan.keep, plan.seconds)
        following = _round_dir(out, k + 1) / "reference.npz"
        if choice.motion is not None:
            choice.motion.meta["source"] = f"imi round {k}: {choice.note} of {entry['run_dir']}"
            choice.motion.meta["name"] = f"{plan.task}_imi_{k + 1}"
            choice.motion.save(following)
        else:
            following.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(reference, following)
        entry.update(
            status="done",
            success_rate=choice.success_rate,
            episodes=choice.episodes,
            kept=choice.slot,
            note=choice.note if choice.motion is not None else f"{choice.note}: reference kept",
            next_reference=str(following),
            next_digest=ReferenceMotion.load(following).digest(),
            evaluation=choice.summary,
        )
        _save(out, state)
        rate = f"success {choice.success_rate:.3f} of {choice.episodes}"
        print(f"[umv imi] round {k}: {rate}; {entry['note']}", flush=True)
    print(table(state))
    return out


def table(state: dict[str, Any]) -> str:
    """The rounds as a markdown table."""
    lines = ["| round | reference | success of rollouts | next reference |", "|---|---|---|---|"]
    for e in state["rounds"]:
        rate = f"{e['success_rate']:.3f} of {e['episodes']}" if "success_rate" in e else e["status"]
        lines.append(f"| {e['round']} | {e['digest']} | {rate} | {e.get('next_digest', '-')}: {e.get('note', '')} |")
    return "\n".join(lines)
