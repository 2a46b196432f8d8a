"""``umv eval checkpoint=<run dir|model.pt|untrained:<task>> [num_envs=50] [seconds=8] [overrides]``."""

from __future__ import annotations

import json

from umv_lab.config.loader import parse_cli
from umv_lab.managers.errors import ConfigError


def run_eval(args: list[str]) -> int:
    """Print the tracking-error table of a twist policy (drive) on the command grid."""
    from umv_lab.eval.tracking import evaluate_tracking
    from umv_lab.rl.policy import load_trained

    opts = {"checkpoint": None, "num_envs": "50", "seconds": "8", "out": None}
    rest = []
    for a in args:
        k = a.split("=", 1)[0]
        if k in opts and "=" in a:
            opts[k] = a.split("=", 1)[1]
        else:
            rest.append(a)
    groups, overrides = parse_cli(rest)
    if groups:
        raise ConfigError(f"eval: {', '.join(groups)}= is not an eval option; use checkpoint=<run dir>")
    if not opts["checkpoint"]:
        raise ConfigError("eval: missing checkpoint=<run dir | model_<it>.pt | untrained:<task>>")
    overrides = [f"env.num_envs={int(opts['num_envs'])}", *overrides]
    cfg, env, actor = load_trained(opts["checkpoint"], overrides)
    if cfg["formulation"] != "twist":
        raise ConfigError(
            f"eval: task '{cfg['task']}' ({cfg['formulation']}) has no tracking evaluation yet; available for: twist"
        )
    result = evaluate_tracking(env, actor, seconds=float(opts["seconds"]))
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
