"""``umv play checkpoint=<run dir|model.pt> | policy=<file.onnx> [task=<name|file.yaml>] [env.num_envs=16]
[seconds=20] [record=<file.rrd|file.npz>] [record_envs=2] [evaluation=false] [overrides]``: run a policy and print
episode metrics (``umv play --help`` lists the options)."""

from __future__ import annotations

import contextlib
import importlib.util
import io
from pathlib import Path
from typing import Any

from umv_lab.cli.options import Command, Option, num_envs_option
from umv_lab.errors import ConfigError

OPTIONS = Command(
    "play",
    (
        Option("checkpoint", help="a run directory, a model_<it>.pt or untrained:<task>"),
        Option("policy", help="an ONNX file written by umv export (instead of checkpoint=)"),
        Option("task", help="the task of policy= (default: the one in its metadata): a name or a YAML file"),
        num_envs_option("environments", default=16, positive=True),
        Option("seconds", "float", 20.0, "simulated time", positive=True),
        Option("record", help="record the first record_envs envs to a .rrd (rerun) or .npz file"),
        Option("record_envs", "int", 2, "environments recorded", positive=True),
        Option(
            "evaluation",
            "bool",
            False,
            "evaluation mode: no curriculum, pushes or time-outs, every termination on (as umv eval)",
        ),
    ),
    overrides=True,
    usage="play checkpoint=<run dir|model.pt> | policy=<file.onnx> [options] [overrides]",
)
RECORD_SUFFIXES = (".rrd", ".npz")


def parse_play_args(args: list[str]) -> tuple[dict[str, Any], list[str]]:
    """Split play options from config overrides and validate them."""
    opts, rest = OPTIONS.parse(args)
    if bool(opts["checkpoint"]) == bool(opts["policy"]):
        raise ConfigError("give exactly one of checkpoint=<run dir | model_<it>.pt> or policy=<file.onnx>")
    if opts["checkpoint"] and opts["task"]:
        raise ConfigError("task= applies to policy=<file.onnx> only; a checkpoint's task comes from its run")
    if opts["record"]:
        if Path(opts["record"]).suffix not in RECORD_SUFFIXES:
            raise ConfigError(f"record= must end in {' or '.join(RECORD_SUFFIXES)}, got '{opts['record']}'")
        if opts["record_envs"] > opts["env.num_envs"]:
            raise ConfigError(f"record_envs ({opts['record_envs']}) exceeds env.num_envs ({opts['env.num_envs']})")
        if Path(opts["record"]).suffix == ".rrd" and importlib.util.find_spec("rerun") is None:
            raise ConfigError(
                "rerun is not installed here: record=<file>.npz, then build the .rrd elsewhere with umv replay"
            )
    return opts, rest


def _torch_setup(opts: dict[str, Any], overrides: list[str]) -> tuple[dict, Any, Any]:
    from umv_lab.rl.policy import act, load_trained

    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints its models
        cfg, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={opts['env.num_envs']}", *overrides])
    n = env.num_envs
    return cfg, env, lambda obs: act(actor, obs, n)


def check_layout(metadata: dict[str, Any], env: Any) -> None:
    """Raise ConfigError unless the env's actor observation terms are the ones the ONNX policy expects."""
    om = env.observation_manager
    want = [(t["name"], t["dim"]) for t in metadata.get("observation_terms", [])]
    have = []
    for g in metadata.get("obs_groups", ["actor"]):
        if g not in om.groups:
            raise ConfigError(f"the policy reads observation group '{g}'; the env has {', '.join(om.groups)}")
        have += [(t["name"], int(t["dim"])) for t in om.layout(g)]
    if want != have:
        raise ConfigError(f"the policy expects observation terms {want}, the env gives {have}")
    joints = [j for t in env.action_manager.describe() for j in t["joints"]]
    if metadata.get("joint_names", joints) != joints:
        raise ConfigError(f"the policy acts on {metadata['joint_names']}, the env on {joints}")


def _onnx_setup(opts: dict[str, Any], overrides: list[str]) -> tuple[dict, Any, Any]:
    from umv_lab.config.loader import compose_task
    from umv_lab.envs.factory import build_env
    from umv_lab.export.onnx_policy import OnnxPolicy

    path = Path(opts["policy"])
    if not path.is_file():
        raise ConfigError(f"policy file '{path}' does not exist")
    policy = OnnxPolicy(path)
    task = opts["task"] or policy.metadata.get("task")
    if not task:
        raise ConfigError(f"'{path}' names no task in its metadata; give task=<name | file.yaml>")
    cfg = compose_task(task)
    env = build_env(cfg, [f"env.num_envs={opts['env.num_envs']}", *overrides])
    check_layout(policy.metadata, env)
    return cfg, env, policy


def run_play(args: list[str]) -> int:
    """Play a torch checkpoint or an ONNX file, print metrics and optionally record ``record_envs`` envs."""
    from umv_lab.play.loop import play
    from umv_lab.replay.episode import EpisodeRecorder

    opts, overrides = parse_play_args(args)
    cfg, env, policy = (_onnx_setup if opts["policy"] else _torch_setup)(opts, overrides)
    if opts["evaluation"]:
        env.set_evaluation_mode()
    recorder = None
    if opts["record"]:
        recorder = EpisodeRecorder(env, list(range(opts["record_envs"])), task=cfg["task"])
    source = opts["policy"] or opts["checkpoint"]
    mode = ", evaluation mode" if opts["evaluation"] else ""
    print(f"playing {source} on task {cfg['task']} ({env.num_envs} envs, {opts['seconds']:g} s, {env.device}{mode})")
    result = play(env, policy, opts["seconds"], recorder)
    print(result.table())
    print(result.json_line())
    if recorder is not None:
        from umv_lab.replay.cli import save_recording

        path = save_recording(recorder.episode(), opts["record"])
        print(f"recorded envs {recorder.env_ids} to {path}")
    return 0
