"""``umv robot check|study|bandwidth [key=value ...]``: what the simulated robot can do.

- ``check``: statics (mass, CoM, crouched height, inertia) and the best open-loop standing jump and
  rolling jump onto a 1 m table (and, with ``scenarios=clearance``, the highest both tyres get with
  the bike within 20 deg of level). Options: ``sim.device`` (cpu), ``population`` (worlds, 256),
  ``iterations`` (30), ``scenarios`` (standing,table), ``seed`` (0), ``out`` (docs/robot_check),
  ``init`` (a ``profiles.pt`` of an earlier check to search on from; ``iterations=0`` only replays it).
- ``study``: the design study (gear-ratio grid and masses). Options: ``sim.device``, ``population``
  (worlds per design, 32), ``iterations`` (16), ``seed``, ``out`` (docs/robot_check).
- ``bandwidth``: sinusoidal tracking of q_n and q_h with the base held. Options: ``sim.device``,
  ``gains`` (kp:kd pairs, default the paper's 140:10,120:5,200:5).
"""

from __future__ import annotations

import json
from pathlib import Path

from umv_lab.cli.options import Command, Option
from umv_lab.errors import ConfigError, did_you_mean

DEFAULT_OUT = "docs/robot_check"
_DEVICE = Option("sim.device", default="cpu", help="cpu or cuda")
_SEED = Option("seed", "int", 0, "the search's random seed")
_OUT = Option("out", default=DEFAULT_OUT, help="folder of the report and plots")
OPTIONS = {
    "check": Command(
        "robot check",
        (
            Option("init", default="", help="a profiles.pt of an earlier check to search on from"),
            _DEVICE,
            # 128 x 25 got the rolling jump's front tyre over the table, not the rear
            Option("population", "int", 256, "worlds per scenario", positive=True),
            Option("iterations", "int", 30, "search iterations (0: replay init=)"),
            Option("scenarios", default="standing,table", help="comma-separated scenarios"),
            _SEED,
            _OUT,
        ),
    ),
    "study": Command(
        "robot study",
        (
            _DEVICE,
            Option("population", "int", 32, "worlds per design", positive=True),
            Option("iterations", "int", 16, "search iterations", positive=True),
            _SEED,
            _OUT,
        ),
    ),
    "bandwidth": Command(
        "robot bandwidth",
        (_DEVICE, Option("gains", default="140:10,120:5,200:5", help="kp:kd pairs")),
    ),
}


def print_json(figures: dict, out: str | None) -> None:
    """Print a probe's figures as JSON and, with ``out``, write the same text to that file."""
    text = json.dumps(figures, indent=1, default=float)
    print(text)
    if out:
        Path(out).write_text(text + "\n")


def defaults_line(command: str) -> str:
    """``command``'s options with their defaults, as ``name=value`` words (``umv robot --help``)."""
    return " ".join(f"{o.name}={o.default}" for o in OPTIONS[command].options)


def run_robot(args: list[str]) -> int:
    """Dispatch ``umv robot <check|study|bandwidth>``."""
    if not args or args[0] not in OPTIONS:
        given = args[0] if args else ""
        raise ConfigError(
            f"robot: first argument must be one of {', '.join(OPTIONS)}{did_you_mean(given, list(OPTIONS))}"
        )
    command = args[0]
    opts, _ = OPTIONS[command].parse(args[1:])
    device = opts["sim.device"]
    if command == "check":
        from umv_lab.capability.check import run_check
        from umv_lab.capability.jumps import SCENARIOS

        scenarios = tuple(s for s in opts["scenarios"].split(",") if s)
        for s in scenarios:
            if s not in SCENARIOS:
                raise ConfigError(f"robot check: unknown scenario '{s}'; valid: {', '.join(SCENARIOS)}")
        init = Path(opts["init"]) if opts["init"] else None
        if init is not None and not init.is_file():
            raise FileNotFoundError(f"robot check: init={init} is not a file (a profiles.pt written by a check)")
        if int(opts["iterations"]) == 0 and init is None:
            raise ConfigError("robot check: iterations=0 replays saved profiles and needs init=<profiles.pt>")
        report = run_check(
            device,
            int(opts["population"]),
            int(opts["iterations"]),
            scenarios,
            Path(opts["out"]),
            int(opts["seed"]),
            init,
        )
        return 0 if report["verdict"]["pass"] else 1
    if command == "study":
        from umv_lab.capability.design_study import run_design_study
        from umv_lab.capability.plots import plot_design_study

        rows = run_design_study(device, int(opts["population"]), int(opts["iterations"]), int(opts["seed"]))
        print(f"{'varied':<8} {'alpha':>6} {'beta':>6} {'m_0':>6} {'m_1':>6} {'m_2':>6}  apex [m]  clearance [m]")
        for r in rows:
            print(
                f"{r['varied']:<8} {r['alpha']:6.2f} {r['beta']:6.2f} {r['m_0']:6.2f} {r['m_1']:6.2f} {r['m_2']:6.2f}"
                f"  {r['com_apex']:8.3f}  {r['clearance']:8.3f}{'' if r['jumps'] else '  (no jump)'}"
            )
        out = Path(opts["out"])
        out.mkdir(parents=True, exist_ok=True)
        (out / "design_study.json").write_text(json.dumps(rows, indent=1))
        print(f"wrote {plot_design_study(rows, out / 'design_study.png')}, {out / 'design_study.json'}")
        return 0
    from umv_lab.capability.bandwidth import measure_bandwidth, table

    try:
        gains = [tuple(float(x) for x in pair.split(":")) for pair in opts["gains"].split(",") if pair]
    except ValueError:
        raise ConfigError(
            f"robot bandwidth: gains must be kp:kd pairs such as 140:10,200:5, got '{opts['gains']}'"
        ) from None
    if any(len(g) != 2 for g in gains):
        raise ConfigError(f"robot bandwidth: gains must be kp:kd pairs such as 140:10,200:5, got '{opts['gains']}'")
    print("\n".join(table(measure_bandwidth(gains, device))))
    return 0
