"""``umv sim2sim policy=<file.onnx> suite=tracking [perturbations=...] [options]``: the exported policy in plain
MuJoCo beside its training-simulator figures (``umv sim2sim --help`` lists the options; ``docs/sim2sim.md``).

The training figures come from ``reference=<json>`` (default: ``<policy>.eval.json`` beside the policy, as
``umv eval checkpoint=<its checkpoint> out=<json>`` writes it), or ``train_eval=true`` runs that evaluation
now (it needs torch and the checkpoint named in the metadata).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from umv_lab.cli.options import Command, Option
from umv_lab.errors import ConfigError

SUITES = ("tracking",)
LATER_SUITES = ("ablation", "courses", "laps")  # umv eval's waypoint suites: not in MuJoCo yet
OPTIONS = Command(
    "sim2sim",
    (
        Option("policy", help="an .onnx file written by umv export", positional=True),
        Option("suite", default="tracking", help="which evaluation of umv eval", choices=SUITES + LATER_SUITES),
        Option(
            "perturbations",
            "strs",
            default=["nominal"],
            help="deployment conditions, one column each (all: every one; umv_lab/deploy/perturbations.py)",
        ),
        Option("episodes", "int", positive=True, help="episodes per grid cell [default 2, as umv eval's 50 envs]"),
        Option("seconds", "float", positive=True, help="episode length [s] [default 8]"),
        Option("workers", "int", default=1, positive=True, help="worker processes (one MuJoCo world each)"),
        Option("seed", "int", default=0, help="seed of the initial states and noise"),
        Option("reference", help="training-simulator figures (umv eval out=<json>) [default <policy>.eval.json]"),
        Option("train_eval", "bool", default=False, help="run umv eval on the metadata's checkpoint for the figures"),
        Option("out", help="write every figure to this JSON file"),
        Option("record", help="also record one MuJoCo episode to this .npz (umv replay builds the .rrd)"),
        Option("record_command", "floats", default=[1.0, 0.0], help="the held command of the recorded episode"),
    ),
    usage="sim2sim policy=<file.onnx> [suite=tracking] [perturbations=nominal,latency_1,...] [options]",
)


def _reference(opts: dict[str, Any], policy: Path, meta: dict[str, Any]) -> tuple[dict[str, Any] | None, str]:
    """The training figures and where they came from (None when there are none)."""
    if opts["train_eval"]:
        ckpt = meta.get("checkpoint")
        if not ckpt or not Path(ckpt).exists():
            raise ConfigError(f"sim2sim: train_eval=true needs the checkpoint of the metadata ({ckpt!r}) to exist")
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "eval.json"
            cmd = [sys.executable, "-m", "umv_lab.cli.main", "eval", f"checkpoint={ckpt}", "sim.device=cpu"]
            print(f"[sim2sim] training simulator: {' '.join(cmd[2:])}", flush=True)
            subprocess.run([*cmd, f"out={out}"], check=True, stdout=subprocess.DEVNULL)
            return json.loads(out.read_text()), f"umv eval checkpoint={ckpt} sim.device=cpu (run now)"
    path = Path(opts["reference"]) if opts["reference"] else policy.with_suffix(".eval.json")
    if not path.is_file():
        if opts["reference"]:
            raise ConfigError(f"sim2sim: reference '{path}' does not exist")
        return None, f"none ({path} missing; train_eval=true runs umv eval)"
    return json.loads(path.read_text()), str(path)


def _fmt(x: float | None, digits: int = 4) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def tracking_table(ref: dict[str, Any] | None, results: dict[str, Any]) -> str:
    """Summary rows (training | MuJoCo per perturbation) and the nominal 5 x 5 grid beside the training one."""
    import numpy as np

    from umv_lab.eval import tracking_grid

    names = list(results)
    head = "| metric | training simulator | " + " | ".join(f"MuJoCo {n}" for n in names) + " |"
    lines = [head, "|---" * (len(names) + 2) + "|"]
    rows = (
        ("mean \\|v_x - v_c\\| [m/s]", "mean_lin_vel_error"),
        ("mean \\|w_z - w_c\\| [rad/s]", "mean_yaw_rate_error"),
        ("fall rate", "fall_rate"),
    )
    for label, key in rows:
        cells = [_fmt(results[n].summary()[key]) for n in names]
        lines.append(f"| {label} | {_fmt(ref.get(key) if ref else None)} | " + " | ".join(cells) + " |")
    terms = [", ".join(f"{k} {v}" for k, v in results[n].terms.items()) or "none" for n in names]
    lines.append("| terminations (count, all episodes) | - | " + " | ".join(terms) + " |")
    base = names[0]
    r = results[base]
    lines += ["", f"per command: training -> MuJoCo {base}, |v_x - v_c| / |w_z - w_c|", ""]
    lines.append("| v_x \\ yaw rate | " + " | ".join(f"{w:+.1f}" for w in tracking_grid.YAW_RATES) + " |")
    lines.append("|---" * (len(tracking_grid.YAW_RATES) + 1) + "|")
    ref_lin = np.asarray(ref["lin_vel_error"]) if ref and "lin_vel_error" in ref else None
    ref_yaw = np.asarray(ref["yaw_rate_error"]) if ref and "yaw_rate_error" in ref else None
    for i, v in enumerate(tracking_grid.SPEEDS):
        cells = []
        for j in range(len(tracking_grid.YAW_RATES)):
            train = f"{ref_lin[i, j]:.2f}/{ref_yaw[i, j]:.2f}" if ref_lin is not None else "-"
            fell = " (fell)" if r.fall_rate[i, j] > 0 else ""
            cells.append(f"{train} -> {r.lin_vel_error[i, j]:.2f}/{r.yaw_rate_error[i, j]:.2f}{fell}")
        lines.append(f"| {v:.1f} m/s | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def verdict(ref: dict[str, Any] | None, nominal: Any) -> str:
    """The issue's criterion: MuJoCo error at most twice the training error, no falls."""
    s = nominal.summary()
    if not ref:
        return f"no training figures to compare with; MuJoCo fall rate {s['fall_rate']:.2f}"
    lin = s["mean_lin_vel_error"] / ref["mean_lin_vel_error"]
    yaw = s["mean_yaw_rate_error"] / ref["mean_yaw_rate_error"]
    ok = lin <= 2.0 and yaw <= 2.0 and s["fall_rate"] == 0.0
    return (
        f"MuJoCo / training: linear {lin:.2f}x, yaw {yaw:.2f}x, MuJoCo fall rate {s['fall_rate']:.2f}: "
        f"{'within' if ok else 'NOT within'} 2x with no falls"
    )


def run_sim2sim(args: list[str]) -> int:
    """Parse the options, run the suite under each perturbation and print the table."""
    opts, _ = OPTIONS.parse(args)
    if not opts["policy"]:
        raise ConfigError("sim2sim: missing policy=<file.onnx>")
    if opts["suite"] in LATER_SUITES:
        raise ConfigError(
            f"sim2sim: suite '{opts['suite']}' is not available in MuJoCo yet (no shipped waypoint policy); "
            f"available: {', '.join(SUITES)}"
        )
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from umv_lab.deploy.contract import load_contract
    from umv_lab.deploy.perturbations import PERTURBATIONS, perturbation
    from umv_lab.deploy.sim2sim import run_tracking
    from umv_lab.eval import tracking_grid

    policy = Path(opts["policy"])
    contract = load_contract(policy)
    if contract.get("formulation") != "twist" or "twist" not in {c["func"] for c in contract["commands"]}:
        raise ConfigError(f"sim2sim: suite tracking needs a twist policy; {policy} is '{contract.get('formulation')}'")
    perts = list(PERTURBATIONS) if opts["perturbations"] == ["all"] else list(opts["perturbations"])
    for p in perts:
        perturbation(p)
    ref, source = _reference(opts, policy, contract.meta)
    episodes = opts["episodes"] or tracking_grid.EPISODES_PER_CELL
    seconds = opts["seconds"] or tracking_grid.SECONDS
    print(
        f"[sim2sim] {policy} in MuJoCo ({contract.robot[0]} robot, {contract.robot[1]} head): "
        f"{len(tracking_grid.grid())} commands x {episodes} episodes x {seconds:g} s, "
        f"perturbations {', '.join(perts)}; {opts['workers']} worker(s)",
        flush=True,
    )
    results = run_tracking(policy, perts, episodes, opts["workers"], seconds, opts["seed"])
    print(f"tracking error of {policy}; training figures: {source}")
    print(tracking_table(ref, results))
    print(verdict(ref, results[perts[0]]))
    for p in perts:
        print(f"  {p}: {PERTURBATIONS[p].description}")
    if opts["out"]:
        payload = {
            "policy": str(policy),
            "reference": ref,
            "reference_source": source,
            "episodes_per_cell": episodes,
            "seconds": seconds,
            "results": {
                p: {
                    **r.summary(),
                    "lin_vel_error": r.lin_vel_error.tolist(),
                    "yaw_rate_error": r.yaw_rate_error.tolist(),
                    "fall_rate_cells": r.fall_rate.tolist(),
                    "terminations": r.terms,
                }
                for p, r in results.items()
            },
        }
        Path(opts["out"]).write_text(json.dumps(payload, indent=2))
        print(f"wrote {opts['out']}")
    if opts["record"]:
        _record(policy, perts[0], opts, seconds)
    return 0


def _record(policy: Path, pert: str, opts: dict[str, Any], seconds: float) -> None:
    from umv_lab.deploy import sim2sim
    from umv_lab.deploy.recording import MujocoRecorder
    from umv_lab.eval import tracking_grid

    target = tuple(float(x) for x in opts["record_command"])
    cells = tracking_grid.grid()
    if target not in cells:
        raise ConfigError(f"sim2sim: record_command={target} is not a grid command; grid: {cells}")
    rt = sim2sim._runtime(str(policy), pert)
    rec = MujocoRecorder(rt)
    sim2sim.tracking_episode(str(policy), pert, cells.index(target), 0, seconds=seconds, seed=opts["seed"],
                             step_hook=rec.capture)  # fmt: skip
    path = rec.episode().save(opts["record"])
    print(f"recorded {path} ({len(rec.frames)} steps, {pert}, command {target}); umv replay {path} builds the .rrd")
