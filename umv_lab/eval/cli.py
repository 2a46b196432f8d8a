"""``umv eval checkpoint=<run dir|model.pt|untrained:<task>> [options] [overrides]``.

Twist policies (drive): ``num_envs=50 seconds=8 out=<file.json>``: tracking errors on a command grid.
Waypoint policies (jump, multi_jump): ``suite=ablation|courses|laps repeats=<n> seconds=<s> out=<dir>``:
the jump ablation (``heights=0,0.4,... gaps=0,0.2,... variants=JumpUp,JumpGap,...``), the table courses
driven along waypoint lists, or laps of an oval with two 75 cm tables (consecutive jumps without a reset);
``out`` receives ``<suite>.json`` and, for the ablation, ``jump_ablation.png``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from umv_lab.config.loader import parse_cli, positive, split_options
from umv_lab.errors import ConfigError

OPTIONS = ("checkpoint", "num_envs", "seconds", "out", "suite", "repeats", "heights", "gaps", "variants")


def _formulation_of(checkpoint: str) -> str:
    """The formulation of a checkpoint's task, read from its configuration without building anything."""
    from umv_lab.config.loader import compose_task
    from umv_lab.rl.checkpoints import resolve_checkpoint
    from umv_lab.rl.policy import run_config_of

    if checkpoint.startswith("untrained:"):
        return compose_task(checkpoint.split(":", 1)[1])["formulation"]
    return run_config_of(resolve_checkpoint(checkpoint))["formulation"]


def _floats(text: str | None) -> tuple[float, ...] | None:
    return None if text is None else tuple(float(x) for x in text.split(",") if x)


def run_eval(args: list[str]) -> int:
    """Dispatch on the checkpoint's formulation: tracking (twist) or jump evaluations (waypoint)."""
    opts, rest = split_options(args, dict.fromkeys(OPTIONS))
    groups, overrides = parse_cli(rest)
    if groups:
        raise ConfigError(f"eval: {', '.join(groups)}= is not an eval option; use checkpoint=<run dir>")
    if not opts["checkpoint"]:
        raise ConfigError("eval: missing checkpoint=<run dir | model_<it>.pt | untrained:<task>>")
    for name, kind in (("num_envs", int), ("repeats", int), ("seconds", float)):
        if opts[name] is not None:
            opts[name] = positive("eval", name, opts[name], kind)
    formulation = _formulation_of(opts["checkpoint"])
    if formulation == "waypoint":
        return _run_waypoint(opts, overrides)
    if formulation != "twist":
        raise ConfigError(f"eval: formulation '{formulation}' has no evaluation yet; available for: twist, waypoint")
    return _run_twist(opts, overrides)


def _run_twist(opts: dict[str, Any], overrides: list[str]) -> int:
    from umv_lab.eval.tracking import evaluate_tracking
    from umv_lab.rl.policy import load_trained

    overrides = [f"env.num_envs={int(opts['num_envs'] or 50)}", *overrides]
    _, env, actor = load_trained(opts["checkpoint"], overrides)
    result = evaluate_tracking(env, actor, seconds=float(opts["seconds"] or 8))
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
                },
                f,
                indent=2,
            )
    return 0


def _run_waypoint(opts: dict[str, Any], overrides: list[str]) -> int:
    from umv_lab.eval import jump_ablation, waypoints
    from umv_lab.rl.policy import load_trained

    suite = opts["suite"] or "ablation"
    if suite not in ("ablation", "courses", "laps"):
        raise ConfigError(f"eval: unknown suite '{suite}'; valid: ablation, courses, laps")
    if opts["num_envs"]:
        raise ConfigError("eval: waypoint suites size the batch themselves; use repeats=<episodes per point>")
    if suite == "ablation":
        variants = tuple(opts["variants"].split(",")) if opts["variants"] else jump_ablation.VARIANTS
        try:
            points = jump_ablation.grid(
                _floats(opts["heights"]) or jump_ablation.DEFAULT_HEIGHTS,
                _floats(opts["gaps"]) or jump_ablation.DEFAULT_GAPS,
                variants,
            )
        except ValueError as e:
            raise ConfigError(f"eval: {e}") from None
        cells, repeats = len(points), int(opts["repeats"] or 20)
    elif suite == "courses":
        cells, repeats = len(waypoints.COURSES) * len(waypoints.APPROACH_DEG), int(opts["repeats"] or 4)
    else:
        cells, repeats = 1, int(opts["repeats"] or 8)
    _, env, actor = load_trained(opts["checkpoint"], [f"env.num_envs={cells * repeats}", *overrides])
    if suite == "ablation":
        result = jump_ablation.evaluate_jump_ablation(env, actor, points, seconds=float(opts["seconds"] or 8))
        print(f"jump ablation success rates of {opts['checkpoint']}")
    elif suite == "courses":
        result = waypoints.evaluate_courses(env, actor, seconds=float(opts["seconds"] or 25))
        print(f"table courses of {opts['checkpoint']}: success (waypoints reached, time to the last, jumps)")
    else:
        seconds = float(opts["seconds"] or 180)
        result = waypoints.evaluate_courses(env, actor, (waypoints.LAPS,), (0.0,), seconds=seconds)
        print(f"laps of {opts['checkpoint']}: success (waypoints reached, time to the last, jumps)")
    print(result.table())
    summary = result.summary()
    print(json.dumps(summary))
    if opts["out"]:
        out = Path(opts["out"])
        out.mkdir(parents=True, exist_ok=True)
        with open(out / f"{suite}.json", "w") as f:
            json.dump({"checkpoint": opts["checkpoint"], "suite": suite, **summary}, f, indent=2)
        if suite == "ablation":
            print(f"plot: {result.plot(out / 'jump_ablation.png')}")
    return 0
