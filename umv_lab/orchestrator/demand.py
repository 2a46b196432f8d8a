"""The per-stunt demand profile of the paper's Fig. 4, in simulation: for every policy, the peaks of six metrics
while it runs inside a repertoire (as the paper measures them per stunt within the kip-jump-flip loop).

Metrics (each the largest value over every step that a robot spends in a node of that policy, over all runs):

- ``mech_power`` [W]: total mechanical joint power ``sum_j tau_j qd_j`` (motoring);
- ``regen_power`` [W]: the most negative total, as a magnitude (the joints absorbing power);
- ``motor_velocity`` [rad/s]: the fastest motor (rotor side: gear ratio times the linkage's joint velocity);
- ``bus_current`` [A]: battery current, electrical power over bus voltage (peak over the physics substeps);
- ``ang_vel`` [rad/s]: bike angular speed ``|omega|``;
- ``lin_acc`` [m/s^2]: bike COM acceleration ``|dv/dt|`` (finite difference at the policy rate, gravity excluded).

The first ``SETTLE_S`` of a run are left out: robots are placed a few centimetres above the ground (the
policies' reset states) and land. Torque, joint speed and the kinematic quantities are sampled at the policy
rate (50 Hz: the last substep's torque); the electrical ones are peaks over the 200 Hz substeps. The paper's
hardware figures (Results, Orchestrated Acrobatic Stunts): kip up about 4600 W peak power and 130 A bus current,
the flip about 19 rad/s, the kip down about 22 m/s^2; its bar charts give no other numbers (:data:`HARDWARE`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from umv_lab.orchestrator.fsm import RUNNING, Fsm
from umv_lab.orchestrator.state import Frame

SETTLE_S = 1.0  # s after the placement not counted
METRICS = ("mech_power", "regen_power", "motor_velocity", "bus_current", "ang_vel", "lin_acc")
LABELS = {
    "mech_power": "peak mech. power [W]",
    "regen_power": "peak regen. power [W]",
    "motor_velocity": "peak motor velocity [rad/s]",
    "bus_current": "peak bus current [A]",
    "ang_vel": "peak angular velocity [rad/s]",
    "lin_acc": "peak linear acceleration [m/s^2]",
}
# The numbers the paper states (Results, "Orchestrated Acrobatic Stunts", and the Discussion), by policy.
HARDWARE: dict[str, dict[str, float]] = {
    "kip_up": {"mech_power": 4600.0, "bus_current": 130.0},
    "flip": {"ang_vel": 19.0},
    "kip_down": {"lin_acc": 22.0},
    "jump": {},
}


class Demand:
    """A run hook of one batch (the first step has no acceleration): per policy (its export's file name), the peak
    of each metric over the steps run with it."""

    def __init__(self) -> None:
        self.peaks: dict[str, dict[str, float]] = {}
        self.steps: dict[str, int] = {}
        self._prev_vel: np.ndarray | None = None
        self._motor_cols: list[int] | None = None

    def capture(self, fsm: Fsm, frame: Frame, backend: Any) -> None:
        st, tel = frame.state, frame.telemetry
        if self._motor_cols is None:
            self._motor_cols = [backend.joint_names.index(j) for j in backend.motor_joints]
        total = np.sum(tel["torque"] * st.joint_vel[:, self._motor_cols], axis=1)
        acc = (
            np.zeros(fsm.n)
            if self._prev_vel is None
            else np.linalg.norm(st.lin_vel_w - self._prev_vel, axis=1) / fsm.dt
        )
        self._prev_vel = st.lin_vel_w.copy()
        values = {
            "mech_power": total,
            "regen_power": -total,
            "motor_velocity": np.abs(tel["motor_speed"]).max(axis=1),
            "bus_current": tel["peak_bus_current"],
            "ang_vel": np.linalg.norm(st.ang_vel_w, axis=1),
            "lin_acc": acc,
        }
        live = (fsm.status == RUNNING) & (fsm.elapsed > SETTLE_S)
        for k, node in enumerate(fsm.nodes):
            rows = live & (fsm.node == k)
            if not rows.any():
                continue
            key = node.policy.contract.path.stem  # the export's name: the same policy in every repertoire
            peaks = self.peaks.setdefault(key, {m: 0.0 for m in METRICS})
            for m in METRICS:
                peaks[m] = max(peaks[m], float(values[m][rows].max()))
            self.steps[key] = self.steps.get(key, 0) + int(rows.sum())

    def merge(self, other: Demand) -> None:
        for key, peaks in other.peaks.items():
            mine = self.peaks.setdefault(key, {m: 0.0 for m in METRICS})
            for m in METRICS:
                mine[m] = max(mine[m], peaks[m])
            self.steps[key] = self.steps.get(key, 0) + other.steps[key]


def table(peaks: dict[str, dict[str, float]], waiting: list[str], sources: dict[str, str]) -> str:
    """The markdown table: simulation rows per policy, the paper's stated hardware numbers, waiting policies."""
    head = "| policy | source | " + " | ".join(LABELS[m] for m in METRICS) + " |"
    lines = [head, "|" + "---|" * (len(METRICS) + 2)]
    for key, p in peaks.items():
        lines.append(
            f"| {key} | simulation: {sources.get(key, '')} | " + " | ".join(f"{p[m]:.1f}" for m in METRICS) + " |"
        )
    for key, stated in HARDWARE.items():
        cells = [f"{stated[m]:.0f}" if m in stated else "(bar only)" for m in METRICS]
        lines.append(f"| {key} | hardware (paper, Fig. 4) | " + " | ".join(cells) + " |")
    for key in waiting:
        lines.append(f"| {key} | simulation | " + " | ".join("waiting" for _ in METRICS) + " |")
    return "\n".join(lines)


def radar(peaks: dict[str, dict[str, float]], out: str | Path) -> Path:
    """Radar chart: each axis normalised by the largest value on it among the simulated policies and the paper's
    stated hardware numbers (drawn as points on their axes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scale = {
        m: max([p[m] for p in peaks.values()] + [h[m] for h in HARDWARE.values() if m in h] + [1e-9]) for m in METRICS
    }
    angles = np.linspace(0, 2 * np.pi, len(METRICS), endpoint=False)
    fig = plt.figure(figsize=(7.5, 7.0), dpi=120)
    ax = fig.add_subplot(111, polar=True)
    for key, p in peaks.items():
        r = [p[m] / scale[m] for m in METRICS]
        ax.plot(np.r_[angles, angles[:1]], np.r_[r, r[:1]], lw=1.5, label=f"{key} (simulation)")
        ax.fill(np.r_[angles, angles[:1]], np.r_[r, r[:1]], alpha=0.15)
    markers = {"kip_up": "o", "flip": "s", "kip_down": "^", "jump": "D"}
    for key, stated in HARDWARE.items():
        pts = [(angles[i], stated[m] / scale[m]) for i, m in enumerate(METRICS) if m in stated]
        if pts:
            ax.scatter(*zip(*pts), marker=markers.get(key, "x"), s=40, zorder=5, label=f"{key} (hardware, stated)")
    ax.set_xticks(angles)
    ax.set_xticklabels([f"{LABELS[m].split(' [')[0]}\n(max {scale[m]:.0f})" for m in METRICS], fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.set_yticklabels([])
    ax.tick_params(axis="x", pad=14)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=7, ncol=2)
    ax.set_title("Demand profile per policy (Fig. 4 metrics)", fontsize=9)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out


def write(
    peaks: dict[str, dict[str, float]],
    steps: dict[str, int],
    waiting: list[str],
    sources: dict[str, str],
    out_dir: str | Path,
) -> list[Path]:
    """``demand.json``, ``demand.md`` and ``demand_radar.png`` in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sim = {k: {**v, "steps": steps.get(k, 0), "repertoires": sources.get(k, "")} for k, v in peaks.items()}
    data = {"simulation": sim, "hardware_stated": HARDWARE, "waiting": waiting, "metrics": LABELS}
    (out / "demand.json").write_text(json.dumps(data, indent=2))
    (out / "demand.md").write_text(table(peaks, waiting, sources) + "\n")
    return [out / "demand.json", out / "demand.md", radar(peaks, out / "demand_radar.png")]
