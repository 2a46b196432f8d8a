"""``umv orchestrate``: run a repertoire (``repertoire=<name>``), list them (``list``), check its edges against the
measured domains (``check=<name|all>``), or measure the per-policy demand profile (``demand=<name|all>``).

A repertoire whose policies are not exported yet prints ``waiting for <file> (<policy>)`` and exits 1 (with
``allow_untrained=true`` a task's untrained policy stands in, to exercise the machinery).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

from umv_lab.cli.options import Command, Option
from umv_lab.config.paths import REPO_ROOT
from umv_lab.errors import ConfigError

OPTIONS = Command(
    "orchestrate",
    (
        Option("repertoire", help="a repertoire (repertoires/<name>.yaml) or a YAML file", positional=True),
        Option("list", "bool", False, "list the repertoires (Table 1 rows 16-26) with their status"),
        Option("check", help="domain check of a repertoire's edges (or all)"),
        Option("demand", help="demand profile (Fig. 4) of the policies of a repertoire (or all)"),
        Option("runs", "int", 10, "runs (one robot each, side by side)", positive=True),
        Option("backend", default="mujoco", help="simulator", choices=("mujoco", "newton")),
        Option("sim.device", default="cpu", help="device of the newton backend"),
        Option(
            "seconds", "float", None, "time limit of a run [s] (default: the repertoire's run.seconds)", positive=True
        ),
        Option("seed", "int", 0, "random seed (start states, trigger jitter)"),
        Option("batch", "int", 32, "robots simulated at once", positive=True),
        Option("record", help="rerun recording of the first runs (.rrd, or .npz for umv replay)"),
        Option("record_runs", "int", 2, "runs in the recording", positive=True),
        Option("snapshot", help="picture of all runs, top view (.png)"),
        Option("out", help="summary JSON (repertoire), or the output directory (check, demand)"),
        Option("domains", help="measured domains (.npz of check) for the in_domain guards"),
        Option("samples", "int", 32, "check: start states sampled per edge", positive=True),
        Option("allow_untrained", "bool", False, "stand in a task's untrained policy for a missing export"),
    ),
    usage="orchestrate <repertoire> [runs=10] [backend=mujoco|newton] [record=<file.rrd>] | list | check=<name|all> | "
    "demand=<name|all>",
)


def _repertoires(name: str) -> list[Any]:
    from umv_lab.orchestrator.graph import available, load_repertoire

    return [load_repertoire(n) for n in (available() if name == "all" else [name])]


def _list() -> int:
    from umv_lab.orchestrator.graph import available, load_repertoire

    print(f"{'row':<4} {'repertoire':<44} {'policies':<34} status")
    rows = sorted((load_repertoire(n) for n in available()), key=lambda r: (r.row or 99, r.name))
    for r in rows:
        pol = " & ".join(p.symbol for p in r.policies.values())
        print(f"{r.row or '-':<4} {r.name:<44} {pol:<34} {r.status()}")
    return 0


def _kw(opts: dict[str, Any]) -> dict[str, Any]:
    return {"backend": opts["backend"], "allow_untrained": opts["allow_untrained"], "device": opts["sim.device"]}


def _run(opts: dict[str, Any]) -> int:
    from umv_lab.orchestrator.graph import load_repertoire
    from umv_lab.orchestrator.recording import Recorder, Trace, write_rrd
    from umv_lab.orchestrator.runner import Waiting, policy_files, run_repertoire, summary

    rep = load_repertoire(opts["repertoire"])
    if opts["seconds"]:
        rep = dataclasses.replace(rep, seconds=opts["seconds"])
    try:
        policy_files(rep, opts["allow_untrained"])
    except Waiting as e:
        print(str(e))
        return 1
    domains = None
    if opts["domains"]:
        from umv_lab.orchestrator.domain import load_domains

        domains = load_domains(opts["domains"])
    state: dict[str, Any] = {"traces": [], "names": None, "grid": None}

    def hooks_for(p: Any, first: int) -> list[Any]:
        hooks: list[Any] = []
        if opts["snapshot"]:
            trace = Trace()
            state["traces"].append(trace)
            hooks.append(trace)
        state["names"], state["grid"] = p.fsm.names, p.grid if p.grid is not None else state["grid"]
        if opts["record"] and first == 0:
            state["recorder"], state["prepared"] = Recorder(p.fsm, p.backend, opts["record_runs"]), p
            hooks.append(state["recorder"])
        return hooks

    print(
        f"{rep.name} (row {rep.row or '-'}): {rep.title}; {opts['runs']} runs on {opts['backend']}, "
        f"at most {rep.seconds:.0f} s each"
    )
    res = run_repertoire(
        rep, opts["runs"], seed=opts["seed"], batch=opts["batch"], hooks_for=hooks_for, domains=domains, **_kw(opts)
    )
    for r in res:
        print(r.line())
    s = summary(rep, res)
    mean = f", mean time {s['mean_time_s']:.2f} s" if s["mean_time_s"] is not None else ""
    print(
        f"success {s['successes']}/{s['runs']} ({100 * s['success_rate']:.0f}%){mean}; hardware: {rep.hardware or '-'}"
    )
    for edge, count in s["failing_edges"].items():
        print(f"  failing edge {edge}: {count}")
    if opts["record"]:
        rec, p = state["recorder"], state["prepared"]
        ep = rec.episode(p.fsm, rep)
        path = Path(opts["record"])
        if path.suffix == ".npz":
            ep.save(path)
        else:
            write_rrd(ep, path, rep, p.plan)
        print(f"wrote {path}")
    if opts["snapshot"] and state["traces"]:
        from umv_lab.orchestrator.plots import top_view

        merged = Trace()
        n = min(len(t.pos) for t in state["traces"])
        import numpy as np

        for k in range(n):
            merged.pos.append(np.concatenate([t.pos[k] for t in state["traces"]]))
            merged.node.append(np.concatenate([t.node[k] for t in state["traces"]]))
            merged.running.append(np.concatenate([t.running[k] for t in state["traces"]]))
        title = f"{rep.title}: {s['successes']}/{s['runs']} successful runs ({opts['backend']})"
        print(f"wrote {top_view(rep, merged, state['names'], opts['snapshot'], state['grid'], title)}")
    if opts["out"]:
        out = Path(opts["out"])
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps({**s, "runs_detail": [dataclasses.asdict(r) for r in res]}, indent=2))
        print(f"wrote {out}")
    return 0


def _check(opts: dict[str, Any]) -> int:
    from umv_lab.orchestrator.domain import check, report_lines, save_domains, write_report
    from umv_lab.orchestrator.runner import Waiting, policy_files

    for rep in _repertoires(opts["check"]):
        try:
            policy_files(rep, opts["allow_untrained"])
        except Waiting as e:
            print(f"domain check of {rep.name}: {e}")
            continue
        rep = dataclasses.replace(rep, seconds=opts["seconds"]) if opts["seconds"] else rep
        report, domains = check(rep, opts["runs"], opts["samples"], seed=opts["seed"], **_kw(opts))
        print("\n".join(report_lines(rep, report)))
        out = Path(opts["out"] or REPO_ROOT / "logs" / "orchestrate" / rep.name)
        print(f"wrote {write_report(report, out / 'domain_check.json')}, {save_domains(domains, out / 'domains.npz')}")
    return 0


def _demand(opts: dict[str, Any]) -> int:
    from umv_lab.orchestrator import demand
    from umv_lab.orchestrator.runner import Waiting, policy_files, run_repertoire

    total, sources, waiting = demand.Demand(), {}, set()
    reps = _repertoires(opts["demand"])
    ready = set()
    for rep in reps:
        try:
            policy_files(rep, opts["allow_untrained"])
        except Waiting as e:
            print(f"demand of {rep.name}: {e}")
            waiting |= {p.file.stem for p in rep.missing()}
            continue
        rep = dataclasses.replace(rep, seconds=opts["seconds"]) if opts["seconds"] else rep
        parts: list[Any] = []

        def hooks_for(p: Any, first: int, parts: list[Any] = parts) -> list[Any]:
            parts.append(demand.Demand())
            return [parts[-1]]

        run_repertoire(rep, opts["runs"], seed=opts["seed"], batch=opts["batch"], hooks_for=hooks_for, **_kw(opts))
        for d in parts:
            total.merge(d)
        for key in {k for d in parts for k in d.peaks}:
            ready.add(key)
            sources[key] = ", ".join(sorted({*sources.get(key, "").split(", "), rep.name} - {""}))
    out = Path(opts["out"] or REPO_ROOT / "logs" / "orchestrate" / "demand")
    files = demand.write(total.peaks, total.steps, sorted(waiting - ready), sources, out)
    print(demand.table(total.peaks, sorted(waiting - ready), sources))
    print("wrote " + ", ".join(map(str, files)))
    return 0


def run_orchestrate(args: list[str]) -> int:
    """The ``umv orchestrate`` command."""
    opts, _ = OPTIONS.parse(args)
    if opts["repertoire"] == "list":
        opts["list"], opts["repertoire"] = True, None
    modes = [m for m in ("repertoire", "check", "demand") if opts[m]] + (["list"] if opts["list"] else [])
    if len(modes) != 1:
        raise ConfigError("orchestrate: give exactly one of <repertoire>, list, check=<name|all>, demand=<name|all>")
    if opts["list"]:
        return _list()
    if opts["check"]:
        return _check(opts)
    if opts["demand"]:
        return _demand(opts)
    return _run(opts)


if __name__ == "__main__":
    sys.exit(run_orchestrate(sys.argv[1:]))
