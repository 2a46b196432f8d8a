"""``umv imi`` (the IMI loop, ``imi.py``) and ``umv motion`` (reference files: generate, record, convert, inspect)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from umv_lab.cli.options import Command, Option
from umv_lab.errors import ConfigError

IMI_OPTIONS = Command(
    "imi",
    (
        Option("task", help="an imitation task (flip, flip_table, lateral_jump) or a task YAML file"),
        Option("rounds", "int", 3, "IMI rounds (train, roll out, next reference)", positive=True),
        Option("iterations", "int", help="PPO iterations per round [default: the task's max_iterations / rounds]"),
        Option("rollouts", "int", 64, "deterministic rollouts after each round", positive=True),
        Option("keep", default="success", help="which rollout becomes the next reference", choices=("success", "best")),
        Option("warm_start", "bool", True, "each round starts from the previous round's last checkpoint"),
        Option("seconds", "float", help="length of a rollout [default: the reference + 2 s]", positive=True),
        Option("out", help="the output folder [default logs/imi/<task>/<time>]"),
        Option("resume", help="an IMI folder to go on with (its imi.json); rounds= may extend it"),
        Option("init", help="a trained run (or model_<it>.pt) of the task to stand for round 0 [task= from it]"),
    ),
    overrides=True,
    usage="imi task=<name|file.yaml> [rounds=3 iterations=<n> ...] [init=<run>] [overrides] | resume=<dir>",
)
MOTION_OPTIONS = Command(
    "motion",
    (
        Option(
            "action",
            help="what to do",
            choices=("flip", "lateral_jump", "record", "convert", "onto_table", "settle", "info"),
            positional=True,
        ),
        Option("file", help="info, onto_table: a reference file; convert: a recorded episode (.npz)", positional=True),
        Option("height", "float", 0.4, "onto_table: the table's height [m]"),
        Option("take_off", "float", help="onto_table: the reference's take-off time [s]"),
        Option("landing", "float", help="onto_table: the reference's landing time [s]"),
        Option("start", "float", help="settle: when the body joints start moving to 0 [s]"),
        Option("slot", "int", 0, "convert: which recorded env (its position in the recording)"),
        Option("out", help="flip, lateral_jump, record: the reference file to write (.npz)"),
        Option("robot_version", default="locked", help="flip: the robot", choices=("locked", "yoll")),
        Option("checkpoint", help="record: a run directory or model_<it>.pt (an imitation policy or pi_lj0)"),
        Option("rollouts", "int", 64, "record: deterministic rollouts", positive=True),
        Option("keep", default="success", help="record: which rollout to keep", choices=("success", "best")),
        Option("seconds", "float", help="record: length of a rollout", positive=True),
    ),
    overrides=True,
    usage="motion flip|lateral_jump out=<file.npz> [generator.<setting>=<value> ...] | record checkpoint=<run> "
    "out=<file.npz> [overrides] | convert <episode.npz> out=<file.npz> [slot=0] | onto_table <ref.npz> height=0.4 "
    "take_off=<s> landing=<s> out=<file.npz> | settle <ref.npz> start=<s> out=<file.npz> | info <file.npz>",
)


def run_imi(args: list[str]) -> int:
    """``umv imi``: start (``task=``) or go on with (``resume=``) an IMI run; prints each round."""
    from umv_lab.motion import imi

    opts, overrides = IMI_OPTIONS.parse(args)
    if opts["resume"]:
        if opts["task"] or opts["init"]:
            raise ConfigError("imi: give task= (or init=) to start a run or resume= to go on with one, not both")
        rounds = opts["rounds"] if any(a.startswith("rounds=") for a in args) else None
        imi.resume(Path(opts["resume"]), rounds)
        return 0
    if not opts["task"] and not opts["init"]:
        raise ConfigError("imi: missing task=<imitation task> (or init=<trained run>, or resume=<IMI folder>)")
    plan = imi.ImiPlan(
        task=opts["task"] or "",
        rounds=opts["rounds"],
        iterations=opts["iterations"],
        rollouts=opts["rollouts"],
        keep=opts["keep"],
        warm_start=opts["warm_start"],
        seconds=opts["seconds"],
        overrides=overrides,
        init=opts["init"],
    )
    cfg = imi.task_config(plan)
    plan.task = plan.task or cfg["task"]
    if plan.iterations is None:
        plan.iterations = max(1, int(cfg["agent"]["max_iterations"]) // plan.rounds)
    out = imi.start(plan, Path(opts["out"]) if opts["out"] else None)
    print(f"[umv imi] {plan.rounds} rounds of {plan.iterations} iterations of {plan.task} in {out}", flush=True)
    imi.resume(out)
    return 0


def _generator_settings(overrides: list[str]) -> dict[str, Any]:
    settings = {}
    for ov in overrides:
        key, _, text = ov.partition("=")
        if not key.startswith("generator.") or not text:
            raise ConfigError(f"motion: '{ov}' is not a generator setting (generator.<setting>=<value>)")
        settings[key.split(".", 1)[1]] = yaml.safe_load(text)
    return settings


def run_motion(args: list[str]) -> int:
    """``umv motion``: write a generated reference, record one from a policy's rollouts, convert a recorded episode
    (``umv play record=<file.npz>``), or describe a reference file."""
    from umv_lab.motion.generators import generate
    from umv_lab.motion.reference import ReferenceMotion

    opts, overrides = MOTION_OPTIONS.parse(args)
    action = opts["action"]
    if action is None:
        raise ConfigError(f"motion: missing the action; usage: {MOTION_OPTIONS.usage}")
    if action == "info":
        if not opts["file"]:
            raise ConfigError("motion info: missing the reference file")
        print(ReferenceMotion.load(opts["file"]).summary())
        return 0
    if not opts["out"]:
        raise ConfigError(f"motion {action}: missing out=<file.npz>")
    if action == "convert":
        from umv_lab.motion.from_episode import reference_from_episode
        from umv_lab.replay.episode import Episode

        if not opts["file"] or not Path(opts["file"]).is_file():
            raise ConfigError(f"motion convert: missing or unreadable episode file '{opts['file']}'")
        motion = reference_from_episode(Episode.load(opts["file"]), opts["slot"])
    elif action == "onto_table":
        from umv_lab.motion.retarget import onto_table

        if not opts["file"] or opts["take_off"] is None or opts["landing"] is None:
            raise ConfigError("motion onto_table: give the reference file, take_off=<s> and landing=<s>")
        try:
            motion = onto_table(ReferenceMotion.load(opts["file"]), opts["height"], opts["take_off"], opts["landing"])
        except ValueError as e:
            raise ConfigError(f"motion {e}") from None
    elif action == "settle":
        from umv_lab.motion.retarget import settle

        if not opts["file"] or opts["start"] is None:
            raise ConfigError("motion settle: give the reference file and start=<s>")
        try:
            motion = settle(ReferenceMotion.load(opts["file"]), opts["start"])
        except ValueError as e:
            raise ConfigError(f"motion {e}") from None
    elif action in ("flip", "lateral_jump"):
        version = "yoll" if action == "lateral_jump" else opts["robot_version"]
        motion = generate(action, _generator_settings(overrides), version)
    else:
        from umv_lab.motion.rollout import rollout_reference

        if not opts["checkpoint"]:
            raise ConfigError("motion record: missing checkpoint=<run dir | model_<it>.pt>")
        choice = rollout_reference(opts["checkpoint"], overrides, opts["rollouts"], opts["keep"], opts["seconds"])
        print(f"[umv motion] success {choice.success_rate:.3f} of {choice.episodes} rollouts; {choice.note}")
        if choice.motion is None:
            return 1
        motion = choice.motion
    path = motion.save(opts["out"])
    print(f"{path}: {motion.summary()}")
    return 0
