"""``umv robot check``: the robot's statics and its best open-loop jumps, found by a batched search."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import torch

from umv_lab.capability.cem import cross_entropy_search
from umv_lab.capability.jumps import SCENARIOS, JumpRig, Rollout, Scenario, scores, summary, widen
from umv_lab.capability.plots import plot_jumps
from umv_lab.capability.statics import measure_statics

# "Done when" of the robot-model issue: a standing jump's CoM apex and the peak electrical power
TARGET_APEX, POWER_LIMIT_KW = 1.6, 6.0


def best_jump(
    rig: JumpRig, scenario: Scenario, iterations: int, seed: int, log: bool = True, init: torch.Tensor | None = None
) -> tuple[torch.Tensor, Rollout, dict]:
    """Search the scenario's profiles with every world of ``rig``; the best profile, its rollout and figures.

    ``init (scenario.profile_dim,)`` starts the search from a profile (narrower, std 0.3), as ``run_check``
    does from an earlier check's or the scenario's seed; with ``iterations`` 0 that profile is only rolled out.
    """

    def evaluate(p: torch.Tensor) -> torch.Tensor:
        return scores(rig.rollout(p, scenario), scenario)

    def say(it: int, best: torch.Tensor) -> None:
        if log:
            print(
                f"[check] {scenario.name}: iteration {it + 1}/{iterations}, best score {float(best[0]):.3f}", flush=True
            )

    if iterations == 0:
        if init is None:
            raise ValueError("iterations=0 needs a profile to roll out (init=)")
        profile = init.to(rig.dev)
    else:
        result = cross_entropy_search(
            evaluate,
            designs=1,
            dim=scenario.profile_dim,
            population=rig.num_envs,
            iterations=iterations,
            elites=max(4, rig.num_envs // 16),
            seed=seed,
            device=rig.dev,
            log=say,
            init_mean=None if init is None else init.view(1, -1),
            init_std=0.6 if init is None else 0.3,
        )
        profile = result.best_params[0]
    ro = rig.rollout(profile.expand(rig.num_envs, -1).contiguous(), scenario)
    return profile, ro, summary(ro, scenario, 0)


def _trace(ro: Rollout, figures: dict) -> dict[str, np.ndarray]:
    liftoff = figures["liftoff_time"]
    return {
        "time": ro.time.cpu().numpy(),
        "com_z": ro.com_z[:, 0].cpu().numpy(),
        "clearance": ro.clearance[:, 0].cpu().numpy(),
        "electrical_power": ro.electrical_power[:, 0].cpu().numpy(),
        "liftoff_time": 0.0 if math.isnan(liftoff) else liftoff,
    }


def run_check(
    device: str = "cpu",
    population: int = 128,
    iterations: int = 25,
    scenarios: tuple[str, ...] = ("standing", "table"),
    out: Path | None = None,
    seed: int = 0,
    init: Path | None = None,
) -> dict:
    """Print the statics and each scenario's best jump; write ``check.json``, ``jumps.png``, profiles to ``out``.

    ``init``: a ``profiles.pt`` of an earlier check (scenario name -> profile) to start each search from.
    """
    starts = torch.load(init, weights_only=True) if init is not None else {}
    statics = measure_statics(device)
    print("\n".join(statics.lines()))
    rig = JumpRig(population, device)
    report: dict = {"statics": statics.__dict__, "device": str(rig.dev), "population": population}
    traces, profiles = {}, {}
    for name in scenarios:
        scenario = SCENARIOS[name]
        start = starts.get(name)
        start = scenario.seed_profile() if start is None else widen(start, scenario)
        profile, ro, figures = best_jump(rig, scenario, iterations, seed, init=start)
        report[name] = figures
        traces[name] = _trace(ro, figures)
        profiles[name] = profile.cpu()
        print(f"best {name} jump: " + ", ".join(f"{k} {_fmt(v)}" for k, v in figures.items()))
    verdict = _verdict(report)
    report["verdict"] = verdict
    for line in verdict["lines"]:
        print(line)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "check.json").write_text(json.dumps(report, indent=1, default=float))
        torch.save(profiles, out / "profiles.pt")
        print(f"wrote {plot_jumps(traces, out / 'jumps.png')}, {out / 'check.json'}")
    return report


def _fmt(v) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def _verdict(report: dict) -> dict:
    lines, ok = [], True
    if "standing" in report:
        s = report["standing"]
        good = s["com_apex"] >= TARGET_APEX and s["peak_electrical_kw"] <= POWER_LIMIT_KW
        ok &= good
        lines.append(
            f"standing jump: CoM apex {s['com_apex']:.2f} m (>= {TARGET_APEX}), peak electrical "
            f"{s['peak_electrical_kw']:.2f} kW (<= {POWER_LIMIT_KW}): {'PASS' if good else 'FAIL'}"
        )
    if "table" in report:
        s = report["table"]
        good = bool(s["on_table"]) and s["peak_electrical_kw"] <= POWER_LIMIT_KW
        ok &= good
        lines.append(
            f"rolling jump onto a 1 m table: both tyres on top, never turned over: {bool(s['on_table'])} "
            f"(on top after turning over: {bool(s['landed_on_top'] and not s['kept_upright'])}, tyre heights "
            f"{s['final_tyre_heights']}), peak electrical {s['peak_electrical_kw']:.2f} kW: "
            f"{'PASS' if good else 'FAIL'}"
        )
    return {"pass": ok, "lines": lines}
