"""The hop-height sweep of Fig. S2 (C, D): one hop policy per guideline apex, each evaluated at its own apex
(``suite=hop``'s success, ``docs/guided_tasks.md``), the success rates plotted against the apex beside the paper.

``umv eval suite=hop_sweep checkpoint=<folder> repeats=<episodes>``: every run directory under ``folder`` (one per
height, trained with ``env.commands.guide.params.apex=<h>``) is evaluated at the apex its configuration holds;
``checkpoint=untrained:hop heights=0.2,0.4`` evaluates an untrained policy at each height (the baseline).
``out=<dir>`` receives ``hop_sweep.json`` and ``hop_sweep.png``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from umv_lab.errors import ConfigError

# Section S4's text (the figure itself is not in the source): "can hop up to 70 cm without any deterioration in
# behavior, and reach a 50 % success rate at 80 cm"; the undeteriorated level is drawn at 100 %.
PAPER_STATED = ((0.2, 1.0), (0.3, 1.0), (0.4, 1.0), (0.5, 1.0), (0.6, 1.0), (0.7, 1.0), (0.8, 0.5))
APEX_KEY = ("env", "commands", "guide", "params", "apex")


@dataclass
class SweepPoint:
    """One height of the sweep: the policy evaluated and its ``suite=hop`` summary."""

    apex: float
    checkpoint: str
    summary: dict[str, Any]

    @property
    def success(self) -> float:
        return float(self.summary["success"])


@dataclass
class SweepResult:
    """The sweep's points, sorted by apex."""

    points: list[SweepPoint]

    def table(self) -> str:
        lines = ["| apex [m] | episodes | success | best tyre clearance [m] | checkpoint |", "|---|---|---|---|---|"]
        for p in self.points:
            s = p.summary
            clearance = s["mean_best_clearance"]
            lines.append(f"| {p.apex:.2f} | {s['episodes']} | {p.success:.3f} | {clearance:.3f} | {p.checkpoint} |")
        return "\n".join(lines)

    def summary(self) -> dict[str, Any]:
        return {"points": [{"apex": p.apex, "checkpoint": p.checkpoint, **p.summary} for p in self.points]}

    def plot(self, path: str | Path) -> Path:
        """Success rate [%] against the apex [cm], with the paper's stated figures as open markers."""
        from umv_lab.eval import success_plot as sp

        fig, ax = sp.pyplot().subplots(figsize=(5, 3.6))
        sp.plot_rates(ax, [(p.apex, p.success) for p in self.points], "umv_lab")
        sp.plot_stated(ax, PAPER_STATED, "paper (S4 text)")
        sp.style_axes(ax, "hop height (guideline apex) [cm]")
        ax.set_ylabel("success rate [%]")
        ax.set_ylim(-5, 105)
        episodes = sorted({p.summary["episodes"] for p in self.points})
        ax.set_title(f"hop-height sweep ({'/'.join(map(str, episodes))} episodes per point)")
        return sp.save(fig, path)


def apex_of(cfg: dict[str, Any]) -> float:
    """The guideline apex [m] a hop run was trained with."""
    node: Any = cfg
    for key in APEX_KEY:
        if not isinstance(node, dict) or key not in node:
            raise ConfigError(f"hop_sweep: the run's configuration has no {'.'.join(APEX_KEY)}: is it a hop run?")
        node = node[key]
    return float(node)


def sweep_runs(folder: str | Path) -> list[tuple[float, Path]]:
    """``(apex, run directory)`` of every hop run directly under ``folder`` (or ``folder`` itself), by apex."""
    from umv_lab.rl.policy import run_config_of

    root = Path(folder)
    if not root.is_dir():
        raise ConfigError(f"hop_sweep: '{folder}' is not a folder of hop runs")
    runs = [d for d in sorted([root, *root.iterdir()]) if d.is_dir() and (d / "config.yaml").is_file()]
    if not runs:
        raise ConfigError(f"hop_sweep: no run directory (with a config.yaml) in '{folder}'")
    found = sorted((apex_of(run_config_of(d / "config.yaml")), d) for d in runs)
    apexes = [a for a, _ in found]
    if len(set(apexes)) != len(apexes):
        raise ConfigError(f"hop_sweep: two runs in '{folder}' share an apex: {apexes}")
    return found


def run_hop_sweep(opts: dict[str, Any], overrides: list[str]) -> int:
    """``umv eval suite=hop_sweep``: ``repeats`` episodes (default 500) per height; ``out`` gets the JSON and PNG."""
    from umv_lab.eval.guided import evaluate_hop
    from umv_lab.eval.report import report
    from umv_lab.rl.policy import load_trained

    n = opts["repeats"] or 500
    checkpoint = str(opts["checkpoint"])
    if checkpoint.startswith("untrained:"):
        if not opts["heights"]:
            raise ConfigError("hop_sweep: an untrained policy needs heights=<apex,...> [m]")
        jobs = [(float(h), checkpoint, [f"env.commands.guide.params.apex={float(h)}"]) for h in opts["heights"]]
    else:
        if opts["heights"]:
            raise ConfigError("hop_sweep: each run is evaluated at its own apex; heights= is for untrained:hop")
        jobs = [(apex, str(run), []) for apex, run in sweep_runs(checkpoint)]
    points = []
    for apex, ckpt, apex_override in jobs:
        _, env, actor = load_trained(ckpt, [f"env.num_envs={n}", *apex_override, *overrides])
        result = evaluate_hop(env, actor, seconds=opts["seconds"] or 8.0)
        points.append(SweepPoint(apex, ckpt, result.summary()))
        print(f"apex {apex:.2f} m: success {result.rate:.3f} ({ckpt})", flush=True)
        del env, actor
    sweep = SweepResult(sorted(points, key=lambda p: p.apex))
    folder = report(sweep, checkpoint, "hop_sweep", opts["out"])
    if folder is not None:
        print(f"plot: {sweep.plot(folder / 'hop_sweep.png')}")
    return 0
