"""``umv eval checkpoint=<run dir|model.pt|untrained:<task>> [options] [overrides]``.

Twist policies (drive): ``env.num_envs=50 seconds=8 out=<file.json>``: tracking errors on a command grid.
Waypoint policies (jump, multi_jump): ``suite=ablation|courses|laps repeats=<n> seconds=<s> out=<dir>``:
the jump ablation (``heights=0,0.4,... gaps=0,0.2,... variants=JumpUp,JumpGap,...``), the table courses
driven along waypoint lists, or laps of an oval with two 75 cm tables (consecutive jumps without a reset);
``out`` receives ``<suite>.json`` and, for the ablation, ``jump_ablation.png``.
Pose policies (kip_up, kip_down): ``suite=kip repeats=<episodes> out=<dir>``: success rate, peak base height and
peak motor power (``umv_lab/eval/kip.py``); ``suite=kip_loop start_from=<kip down>``: the kip up from the kip
down's recorded end states; ``suite=kip_reach start_from=<states.npz>``: the kip (up or down) from states recorded
along one (``python -m umv_lab.capability.kip [task=kip_down] record=``), by their time after the trigger.
``umv eval --help`` lists the options.
Imitation policies (flip, flip_table, lateral_jump; also pi_lj0): ``suite=flip|flip_table|lateral_jump``
(``umv_lab/eval/flip.py``, ``umv_lab/eval/lateral_jump.py``).
Wheelie policies (steerable_wheelie, autonomous_wheelie): ``suite=wheelie`` (``umv_lab/eval/wheelie.py``).
The hop-height sweep (Fig. S2 C, D): ``suite=hop_sweep checkpoint=<folder of hop runs>`` (``eval/hop_sweep.py``).
Any policy: ``suite=effort repeats=<envs> seconds=<s>``: when and on which joints its PD commands leave the task's
motor-effort limit (``umv_lab/eval/effort.py``).
"""

from __future__ import annotations

import json
from typing import Any

from umv_lab.cli.options import Command, Option, num_envs_option
from umv_lab.errors import ConfigError
from umv_lab.eval.report import report

SUITES = (
    *("ablation", "courses", "laps"),  # waypoint (jump, multi_jump)
    *("kip", "kip_loop", "kip_reach"),  # pose (kip_up, kip_down)
    *("hop", "turn", "hop_sweep"),  # guided (hop, three_point_turn; the sweep: a folder of hop runs)
    *("flip", "flip_table", "lateral_jump"),  # imitation (and pi_lj0)
    "wheelie",  # steerable_wheelie, autonomous_wheelie
    "effort",  # any task: when the PD commands leave the motor-effort limit
)
IMITATION_SUITES = ("flip", "flip_table", "lateral_jump")  # docs/imitation_tasks.md
OPTIONS = Command(
    "eval",
    (
        Option("checkpoint", help="a run directory, a model_<it>.pt or untrained:<task>"),
        num_envs_option("twist: environments, a multiple of the 25 grid cells [default 50]", positive=True),
        Option(
            "seconds",
            "float",
            positive=True,
            help="simulated time [default: twist 8, ablation 8, courses 25, laps 180]",
        ),
        Option("out", help="twist: a JSON file; waypoint: a directory for <suite>.json (and the ablation's plot)"),
        Option(
            "suite",
            help="waypoint: which evaluation [default ablation]; pose: kip, kip_loop; guided: hop, turn",
            choices=SUITES,
        ),
        Option(
            "repeats",
            "int",
            positive=True,
            help="waypoint: episodes per point [default: ablation 20, courses 4, laps 8]; kip: episodes [default 500]",
        ),
        Option(
            "heights",
            "floats",
            help="ablation: table heights [m] [default 0-1.6 every 0.2]; hop_sweep of untrained:hop: the apexes [m]",
        ),
        Option("gaps", "floats", help="ablation: gaps [m] between two 40 cm tables [default 0-1 every 0.2]"),
        Option("variants", "strs", help="ablation: JumpUp, JumpDown, JumpUpDown, JumpGap [default all]"),
        Option(
            "terminations",
            help="ablation, effort: all (every term on, the deployed policy) or task (as the task file sets them:"
            " what a checkpoint before Table S10's switches trained with) [default all]",
            choices=("all", "task"),
        ),
        Option(
            "start_from",
            help="kip_loop: the kip-down checkpoint whose end states start the kip up; kip_reach: a file of states"
            " recorded along a kip (python -m umv_lab.capability.kip record=<file>)",
        ),
    ),
    overrides=True,
    usage="eval checkpoint=<run dir|model.pt|untrained:<task>> [options] [overrides]",
)
GRID_CELLS = 25  # twist: the speeds x yaw rates of umv_lab.eval.tracking_grid


def _formulation_of(checkpoint: str) -> str:
    """The formulation of a checkpoint's task, read from its configuration without building anything."""
    from umv_lab.rl.policy import checkpoint_config

    return checkpoint_config(checkpoint)[0]["formulation"]


def run_eval(args: list[str]) -> int:
    """Dispatch on the checkpoint's formulation: tracking (twist) or jump evaluations (waypoint)."""
    opts, overrides = OPTIONS.parse(args)
    if not opts["checkpoint"]:
        raise ConfigError("eval: missing checkpoint=<run dir | model_<it>.pt | untrained:<task>>")
    if opts["suite"] in IMITATION_SUITES:  # also pi_lj0 (waypoint) and several checkpoints (flip_table)
        return _run_imitation(opts, overrides)
    if opts["suite"] == "hop_sweep":  # a folder of hop runs, one per apex: docs/guided_tasks.md
        from umv_lab.eval.hop_sweep import run_hop_sweep

        return run_hop_sweep(opts, overrides)
    if opts["suite"] == "effort":  # any formulation
        return _run_effort(opts, overrides)
    if opts["suite"] == "wheelie":  # steerable_wheelie (twist), autonomous_wheelie (waypoint): docs/wheelie_tasks.md
        return _run_wheelie(opts, overrides)
    formulation = _formulation_of(opts["checkpoint"])
    if formulation == "imitation":
        return _run_imitation(opts, overrides)
    if formulation == "waypoint":
        return _run_waypoint(opts, overrides)
    if formulation == "guided":
        return _run_guided(opts, overrides)
    if formulation == "pose":
        return _run_kip(opts, overrides)
    if formulation != "twist":
        raise ConfigError(
            f"eval: formulation '{formulation}' has no evaluation yet; available for: twist, waypoint, pose, guided"
        )
    return _run_twist(opts, overrides)


def _run_twist(opts: dict[str, Any], overrides: list[str]) -> int:
    from umv_lab.eval import tracking_grid
    from umv_lab.eval.tracking import evaluate_tracking
    from umv_lab.rl.policy import load_trained

    n = opts["env.num_envs"] or 50
    if n % GRID_CELLS:
        raise ConfigError(f"eval: env.num_envs ({n}) must be a multiple of the grid's {GRID_CELLS} commands")
    _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={n}", *overrides])
    result = evaluate_tracking(env, actor, seconds=opts["seconds"] or tracking_grid.SECONDS)
    print(f"tracking error |v_x - v_c| [m/s] / |w_z - w_c| [rad/s] of {opts['checkpoint']}")
    print(result.table())
    summary = result.summary()
    print(json.dumps(summary))
    if opts["out"]:
        with open(opts["out"], "w") as f:
            json.dump(
                {
                    "checkpoint": opts["checkpoint"],
                    **summary,
                    "lin_vel_error": result.lin_vel_error.tolist(),
                    "yaw_rate_error": result.yaw_rate_error.tolist(),
                    "fall_rate_cells": result.fall_rate.tolist(),
                    "speeds": list(result.speeds),
                    "yaw_rates": list(result.yaw_rates),
                    "num_envs": n,
                    "seconds": opts["seconds"] or tracking_grid.SECONDS,
                },
                f,
                indent=2,
            )
    return 0


def _run_waypoint(opts: dict[str, Any], overrides: list[str]) -> int:
    from umv_lab.eval import jump_ablation, waypoints
    from umv_lab.rl.policy import load_trained

    suite = opts["suite"] or "ablation"
    if suite == "kip":
        raise ConfigError("eval: suite=kip is for pose policies (kip_up, kip_down)")
    if opts["env.num_envs"]:
        raise ConfigError("eval: waypoint suites size the batch themselves; use repeats=<episodes per point>")
    if suite == "ablation":
        variants = tuple(opts["variants"] or jump_ablation.VARIANTS)
        try:
            points = jump_ablation.grid(
                tuple(opts["heights"] or jump_ablation.DEFAULT_HEIGHTS),
                tuple(opts["gaps"] or jump_ablation.DEFAULT_GAPS),
                variants,
            )
        except ValueError as e:
            raise ConfigError(f"eval: {e}") from None
        cells, repeats = len(points), opts["repeats"] or 20
    elif suite == "courses":
        cells, repeats = len(waypoints.COURSES) * len(waypoints.APPROACH_DEG), opts["repeats"] or 4
    else:
        cells, repeats = 1, opts["repeats"] or 8
    _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={cells * repeats}", *overrides])
    if suite == "ablation":
        result = jump_ablation.evaluate_jump_ablation(
            env, actor, points, seconds=opts["seconds"] or 8.0, terminations=opts["terminations"] or "all"
        )
        print(f"jump ablation success rates of {opts['checkpoint']}")
    elif suite == "courses":
        result = waypoints.evaluate_courses(env, actor, seconds=opts["seconds"] or 25.0)
        print(f"table courses of {opts['checkpoint']}: success (waypoints reached, time to the last, jumps)")
    else:
        seconds = opts["seconds"] or 180.0
        result = waypoints.evaluate_courses(env, actor, (waypoints.LAPS,), (0.0,), seconds=seconds)
        print(f"laps of {opts['checkpoint']}: success (waypoints reached, time to the last, jumps)")
    out = report(result, opts["checkpoint"], suite, opts["out"])
    if out is not None and suite == "ablation":
        print(f"plot: {result.plot(out / 'jump_ablation.png')}")
    return 0


def _run_kip(opts: dict[str, Any], overrides: list[str]) -> int:
    from umv_lab.eval import kip
    from umv_lab.rl.policy import load_trained

    suite = opts["suite"] or "kip"
    if suite not in ("kip", "kip_loop", "kip_reach"):
        raise ConfigError(f"eval: pose policies have suite=kip, kip_loop or kip_reach, not '{suite}'")
    if opts["env.num_envs"]:
        raise ConfigError(f"eval: suite={suite} sizes the batch itself; use repeats=<episodes>")
    if suite == "kip_loop" and not opts["start_from"]:
        raise ConfigError(
            "eval: suite=kip_loop needs start_from=<kip-down run dir | model_<it>.pt | untrained:kip_down>"
        )
    if suite == "kip_reach" and not opts["start_from"]:
        raise ConfigError(
            "eval: suite=kip_reach needs start_from=<states.npz> (python -m umv_lab.capability.kip record=)"
        )
    episodes = opts["repeats"] or 500
    cfg, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={episodes}", *overrides])
    if suite == "kip_reach":
        from umv_lab.envs.start_states import StartStates

        try:
            states, since = StartStates.load_along_stunt(opts["start_from"])
        except ValueError as e:
            raise ConfigError(f"eval: start_from: {e}") from None
        reach = kip.evaluate_kip_reach(env, actor, states, since, kip.goal_of(cfg))
        print(f"kip reach of {opts['checkpoint']} ({cfg['task']}) from {opts['start_from']}, {episodes} worlds a bin:")
        report(reach, opts["checkpoint"], "kip_reach", opts["out"])
        return 0
    if suite == "kip_loop":
        return _run_kip_loop(opts, overrides, (cfg, env, actor), episodes)
    result = kip.evaluate_kip(env, actor, kip.goal_of(cfg))
    print(f"kip evaluation of {opts['checkpoint']} ({cfg['task']}): verdict {result.verdict_s:.1f} s after the reset")
    report(result, opts["checkpoint"], "kip", opts["out"])
    return 0


def _run_kip_loop(opts: dict[str, Any], overrides: list[str], up: tuple[Any, Any, Any], episodes: int) -> int:
    """``suite=kip_loop start_from=<kip down>``: the kip down from its reset, then the kip up (``checkpoint``)
    from the kip down's recorded end states (Deliver 6 of the kip issue)."""
    from umv_lab.eval import kip
    from umv_lab.rl.policy import load_trained

    up_cfg, up_env, up_actor = up
    if kip.goal_of(up_cfg) != "upright":
        raise ConfigError(f"eval: suite=kip_loop evaluates a kip up; {opts['checkpoint']} is '{up_cfg['task']}'")
    down_cfg, down_env, down_actor = load_trained(opts["start_from"], [f"env.num_envs={episodes}", *overrides])
    if kip.goal_of(down_cfg) != "inverted":
        raise ConfigError(f"eval: start_from must be a kip down; {opts['start_from']} is '{down_cfg['task']}'")
    try:
        down, result = kip.evaluate_kip_loop((down_env, down_actor), (up_env, up_actor))
    except ValueError as e:
        raise ConfigError(f"eval: {e}") from None
    print(f"kip down {opts['start_from']} ({down_cfg['task']}) from its reset:")
    print(down.table())
    print(f"kip up {opts['checkpoint']} from the {result.start_count} recorded kip-down end states:")
    report(result, opts["checkpoint"], "kip_loop", opts["out"])
    return 0


def _run_guided(opts: dict[str, Any], overrides: list[str]) -> int:
    """``suite=hop|turn``: one episode per env (``env.num_envs``, default 500), docs/guided_tasks.md."""
    from umv_lab.eval.guided import run_guided_suite

    return run_guided_suite(opts, overrides)


def _run_imitation(opts: dict[str, Any], overrides: list[str]) -> int:
    """``suite=flip|flip_table|lateral_jump`` (default: the task's), docs/imitation_tasks.md."""
    from umv_lab.eval.flip import run_flip_suite
    from umv_lab.eval.lateral_jump import run_lateral_jump_suite
    from umv_lab.rl.policy import checkpoint_config

    if not opts["suite"]:
        task = str(checkpoint_config(opts["checkpoint"].split(",")[0])[0].get("task", ""))
        opts["suite"] = task if task in IMITATION_SUITES else "flip"
    if opts["suite"] not in IMITATION_SUITES:
        raise ConfigError(
            f"eval: imitation policies have the suites {', '.join(IMITATION_SUITES)}; got '{opts['suite']}'"
        )
    if opts["suite"] == "lateral_jump":
        return run_lateral_jump_suite(opts, overrides)
    return run_flip_suite(opts, overrides)


def _run_effort(opts: dict[str, Any], overrides: list[str]) -> int:
    """``suite=effort``: the effort profile of any policy (``umv_lab/eval/effort.py``)."""
    from umv_lab.eval.effort import effort_profile
    from umv_lab.rl.policy import load_trained

    if opts["env.num_envs"]:
        raise ConfigError("eval: suite=effort sizes the batch itself; use repeats=<envs>")
    _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={opts['repeats'] or 64}", *overrides])
    result = effort_profile(env, actor, opts["seconds"] or 3.0, task_terminations=opts["terminations"] == "task")
    print(f"effort profile of {opts['checkpoint']}")
    report(result, opts["checkpoint"], "effort", opts["out"])
    return 0


def _run_wheelie(opts: dict[str, Any], overrides: list[str]) -> int:
    """``suite=wheelie``: the tracking grid on one wheel (twist) or the aligned reach (waypoint)."""
    from umv_lab.eval.wheelie import run_wheelie_suite

    return run_wheelie_suite(opts, overrides)
