"""``umv <command> [key=value ...]``: list, train, eval, play, export, sim2sim, replay, bench, robot, assets."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

USAGE = """usage: umv <command> [name=value ...]   (umv <command> --help: the command's options)

commands:
  list                               registered tasks and curricula
  train   task=<name|file.yaml> [overrides]   train a task (or resume=<run dir>)
  eval    checkpoint=<run|model.pt>  tracking error / success of a policy over a grid
  play    checkpoint=<..>|policy=<.onnx> [record=<file.rrd>]   run a policy and print metrics
  export  <run dir or model.pt>      write <run dir>/<task>.onnx with metadata and check parity
  sim2sim policy=<.onnx> [suite=tracking] [perturbations=..]  the exported policy in plain MuJoCo vs training
  replay  <episode.npz> [out=<file.rrd>]                        build a rerun recording
  bench   physics|env|ppo|contacts|train [sim.device=cpu ...]   throughput, physics counts, time to a skill
  robot   check|study|bandwidth [sim.device=cpu ...]           what the robot model can do (statics, jumps)
  assets  [out_dir]                  regenerate the robot USD files and their MJCF (assets/mjcf)
  orchestrate <repertoire> [runs=10] [record=<file.rrd>] | list | check=.. | demand=..   chained policies (rows 16-26)
  imi     task=<imitation task> rounds=<K>   iterative motion imitation: train, roll out, next reference
  motion  flip|lateral_jump|record|convert|info   reference motions: generate, record, convert an episode, describe

one grammar for every command: name=value sets one of the command's options; train, eval, play, export and
bench also take configuration overrides: a.b=value sets a key, +a.b=value adds one, ~a.b removes one.
The same setting is spelt the same everywhere: env.num_envs=<n> (alias num_envs=<n>), sim.device=<cpu|cuda>,
task=<name|file.yaml>.
examples:
  umv train task=drive env.num_envs=64 agent.max_iterations=50 sim.device=cpu
  umv train resume=logs/drive/2026-12-14_10-00-00
  umv play checkpoint=logs/drive/2026-12-14_10-00-00 env.num_envs=16 sim.device=cpu
"""
# where each command declares its options (umv_lab.cli.options.Command), for ``umv <command> --help``
OPTION_SPECS = {
    "train": ("umv_lab.config.loader", "TRAIN_OPTIONS"),
    "eval": ("umv_lab.eval.cli", "OPTIONS"),
    "play": ("umv_lab.play.cli", "OPTIONS"),
    "export": ("umv_lab.export.cli", "OPTIONS"),
    "replay": ("umv_lab.replay.cli", "OPTIONS"),
    "sim2sim": ("umv_lab.deploy.cli", "OPTIONS"),
    "bench": ("umv_lab.bench.cli", "OPTIONS"),
    "orchestrate": ("umv_lab.orchestrator.cli", "OPTIONS"),
    "imi": ("umv_lab.motion.cli", "IMI_OPTIONS"),
    "motion": ("umv_lab.motion.cli", "MOTION_OPTIONS"),
}


def command_help(command: str) -> str:
    """The usage and options of ``command``."""
    import importlib

    if command in OPTION_SPECS:
        module, name = OPTION_SPECS[command]
        return getattr(importlib.import_module(module), name).help()
    if command == "robot":  # options by sub-command (umv_lab.capability.cli.OPTIONS)
        robot = importlib.import_module("umv_lab.capability.cli")
        defaults = [f"  {sub}: {robot.defaults_line(sub)}" for sub in robot.OPTIONS]
        return "\n".join([str(robot.__doc__).strip(), "defaults:", *defaults])
    return next(line.strip() for line in USAGE.splitlines() if line.strip().startswith(command + " "))


def _cmd_list(args: list[str]) -> int:
    from umv_lab.config.loader import available
    from umv_lab.config.paths import CURRICULA_DIR
    from umv_lab.tasks_table import task_rows

    print("tasks:")
    for name, formulation, description in task_rows():
        print(f"  {name:<12} {formulation:<10} {description}")
    print("curricula:", ", ".join(available(CURRICULA_DIR)))
    return 0


def _cmd_train(args: list[str]) -> int:
    from umv_lab.config.loader import load_run_config
    from umv_lab.rl.train import train

    train(load_run_config(args))
    return 0


def _cmd_bench(args: list[str]) -> int:
    from umv_lab.bench.cli import run_bench

    return run_bench(args)


def _cmd_assets(args: list[str]) -> int:
    from pathlib import Path

    from umv_lab.robot.usd_writer import write_assets

    out = Path(args[0]) if args else None
    for p in write_assets(out) if out else write_assets():
        print(p)
    if out is None:  # the MJCF are compiled from the committed USD files (through the training scene)
        from umv_lab.robot.mjcf import write_mjcf

        for p in write_mjcf():
            print(p)
    return 0


def _lazy(module: str, func: str) -> Callable[[list[str]], int]:
    def run(args: list[str]) -> int:
        import importlib

        return getattr(importlib.import_module(module), func)(args)

    return run


COMMANDS: dict[str, Callable[[list[str]], int]] = {
    "list": _cmd_list,
    "train": _cmd_train,
    "eval": _lazy("umv_lab.eval.cli", "run_eval"),
    "play": _lazy("umv_lab.play.cli", "run_play"),
    "export": _lazy("umv_lab.export.cli", "run_export"),
    "replay": _lazy("umv_lab.replay.cli", "run_replay"),
    "sim2sim": _lazy("umv_lab.deploy.cli", "run_sim2sim"),
    "bench": _cmd_bench,
    "robot": _lazy("umv_lab.capability.cli", "run_robot"),
    "assets": _cmd_assets,
    "orchestrate": _lazy("umv_lab.orchestrator.cli", "run_orchestrate"),
    "imi": _lazy("umv_lab.motion.cli", "run_imi"),
    "motion": _lazy("umv_lab.motion.cli", "run_motion"),
}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``umv`` console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault("GIT_PYTHON_REFRESH", "quiet")
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(USAGE)
        return 0
    command, args = argv[0], argv[1:]
    if command not in COMMANDS:
        from umv_lab.errors import did_you_mean

        print(
            f"umv: unknown command '{command}'{did_you_mean(command, list(COMMANDS))}; valid: {', '.join(COMMANDS)}",
            file=sys.stderr,
        )
        return 2
    if args and args[0] in ("-h", "--help"):
        print(command_help(command))
        return 0
    from umv_lab.errors import ConfigError

    try:
        return COMMANDS[command](args)
    except (ConfigError, FileNotFoundError) as e:
        if os.environ.get("UMV_DEBUG"):
            raise
        print(f"umv {command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
