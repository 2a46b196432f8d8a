"""``umv export <run dir | model_<it>.pt> [out=<run dir>/<task>.onnx] [overwrite=false] [samples=10000] [tol=1e-5]
[overrides]``: an existing file (the shipped ``export/<task>.onnx`` too) is replaced only with ``overwrite=true``
(``umv export --help`` lists the options)."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path
from typing import Any

from umv_lab.cli.options import Command, Option, num_envs_option
from umv_lab.errors import ConfigError

OPTIONS = Command(
    "export",
    (
        Option("checkpoint", help="a run directory or a model_<it>.pt (or given bare, first)", positional=True),
        Option("out", help="the ONNX file [default: <run dir>/<task>.onnx]"),
        Option("overwrite", "bool", False, "replace an existing out file"),
        Option("samples", "int", 10_000, "random observations of the parity check", positive=True),
        Option("tol", "float", 1e-5, "parity tolerance on the actions", positive=True),
        num_envs_option("environments built to read the layouts [default 1]", override=True),
    ),
    overrides=True,
    usage="export <run dir | model_<it>.pt> [options] [overrides]",
)


def export_policy(cfg: dict[str, Any], env: Any, actor: Any, checkpoint: str, out: str | Path) -> Path:
    """Write the loaded policy with its metadata to the ONNX file ``out``."""
    from umv_lab.export.metadata import action_scaling, actor_group_dims, build_metadata
    from umv_lab.export.onnx_export import export_onnx

    scales, offsets = action_scaling(env)
    obs_dim = sum(actor_group_dims(env, actor).values())
    metadata = build_metadata(cfg, env, actor, checkpoint)
    return export_onnx(actor, scales, offsets, obs_dim, out, metadata)


def verify_export(path: str | Path, env: Any, actor: Any, num_samples: int = 10_000, tol: float = 1e-5) -> Any:
    """Parity of the ONNX file with the torch actor (a :class:`ParityResult`)."""
    from umv_lab.export.metadata import action_scaling, actor_group_dims
    from umv_lab.export.onnx_export import check_parity

    scales, offsets = action_scaling(env)
    joints = [j for t in env.action_manager.describe() for j in t["joints"]]
    return check_parity(
        path, actor, actor_group_dims(env, actor), scales, offsets, num_samples, tol, joint_names=joints
    )


def _parse(args: list[str]) -> tuple[dict[str, Any], list[str]]:
    opts, rest = OPTIONS.parse(args)
    if not opts["checkpoint"]:
        raise ConfigError("missing checkpoint: umv export <run dir | model_<it>.pt> [out=<file.onnx>]")
    return opts, rest


def _destination(opts: dict[str, Any]) -> Path:
    """``out=``, or ``<task>.onnx`` in the checkpoint's run directory; an existing file needs ``overwrite=true``."""
    from umv_lab.rl.checkpoints import resolve_checkpoint, run_dir_of
    from umv_lab.rl.policy import run_config_of

    if opts["out"]:
        out = Path(opts["out"])
    elif str(opts["checkpoint"]).startswith("untrained:"):
        raise ConfigError("export: an untrained policy has no run directory; give out=<file.onnx>")
    else:
        ckpt = resolve_checkpoint(str(opts["checkpoint"]))
        out = run_dir_of(ckpt) / f"{run_config_of(ckpt)['task']}.onnx"
    if out.exists() and not opts["overwrite"]:
        raise ConfigError(f"export: {out} exists; give overwrite=true to replace it, or another out=<file.onnx>")
    return out


def run_export(args: list[str]) -> int:
    """Export a checkpoint to ONNX, print the file, its metadata summary and the parity; 1 if parity fails."""
    from umv_lab.rl.policy import load_trained

    opts, overrides = _parse(args)
    out = _destination(opts)  # before anything is built: a refused destination costs nothing
    # one CPU world is enough to read the layouts; later overrides win; rsl-rl prints its models: hide them
    with contextlib.redirect_stdout(io.StringIO()):
        cfg, env, actor = load_trained(opts["checkpoint"], ["env.num_envs=1", "sim.device=cpu", *overrides])
    path = export_policy(cfg, env, actor, str(opts["checkpoint"]), out)
    print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")
    from umv_lab.export.onnx_policy import read_metadata

    meta = read_metadata(path)
    print(
        f"task {meta['task']} ({meta['formulation']}): obs {meta['obs_dim']} -> actions {meta['action_dim']} "
        f"{meta['joint_names']}; policy dt {meta['policy_dt']} s, decimation {meta['decimation']}"
    )
    result = verify_export(path, env, actor, opts["samples"], opts["tol"])
    print(result.line())
    return 0 if result.ok else 1
