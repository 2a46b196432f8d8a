"""Figures of the capability check: the best jumps beside the hardware's 1 m table jump, and the design study."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from umv_lab.capability.design_study import DATA_DIR, GEAR_GRID, JUMP_CLEARANCE, published

HARDWARE_LIFTOFF = 0.90  # s: both tyres leave the ground in the hardware trace (clearance > 1 cm)


def hardware_trace() -> dict[str, np.ndarray]:
    """The real 1 m table jump (10 ms rows): t, h_com, h_clear, current, voltage, power."""
    with (DATA_DIR / "hw_table_jump_1m.csv").open() as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _save(fig, title: str, path: Path) -> Path:
    """Title, lay out and write ``fig`` to ``path`` (folders made), then free it."""
    import matplotlib.pyplot as plt

    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_jumps(traces: dict[str, dict[str, np.ndarray]], path: Path) -> Path:
    """CoM height, clearance and electrical power of each simulated jump beside the hardware's, lift-off at 0.

    ``traces[name]`` holds ``time``, ``com_z``, ``clearance``, ``electrical_power`` and ``liftoff_time``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hw = hardware_trace()
    fig, (ax_h, ax_p) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    t_hw = hw["t"] - HARDWARE_LIFTOFF
    ax_h.plot(t_hw, hw["h_com"], "k-", lw=2, label="hardware CoM (1 m table jump)")
    ax_h.plot(t_hw, hw["h_clear"], "k--", lw=2, label="hardware clearance")
    ax_p.plot(t_hw, hw["power"] / 1e3, "k-", lw=2, label="hardware")
    for (name, tr), color in zip(traces.items(), ("tab:blue", "tab:red", "tab:green")):
        t = tr["time"] - tr["liftoff_time"]
        ax_h.plot(t, tr["com_z"], "-", color=color, label=f"sim {name}: CoM")
        ax_h.plot(t, tr["clearance"], "--", color=color, label=f"sim {name}: clearance")
        ax_p.plot(t, tr["electrical_power"] / 1e3, "-", color=color, label=f"sim {name}")
    ax_h.axhline(1.0, color="0.6", lw=0.8)
    ax_h.set_ylabel("height [m]")
    ax_h.set_ylim(-0.1, 2.3)
    ax_h.legend(fontsize=7, ncol=2, loc="upper left")
    ax_p.set_ylabel("electrical power [kW]")
    ax_p.set_xlabel("time from lift-off [s]")
    ax_p.axhline(6.0, color="0.6", lw=0.8, ls=":")
    ax_p.legend(fontsize=7, loc="upper left")
    ax_p.set_xlim(-1.0, 1.5)
    return _save(fig, "Best open-loop jumps of the simulated UMV beside the real robot's 1 m table jump", path)


def plot_design_study(rows: list[dict], path: Path) -> Path:
    """Our best standing-jump apex against gear ratios and masses (markers) beside the published study (lines)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pub = published()
    fig, (ax_g, ax_c, ax_m) = plt.subplots(1, 3, figsize=(17, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    betas = sorted({r["gr_beta"] for r in pub["gear"]})
    for beta, color in zip(GEAR_GRID["beta"], colors):
        near = min(betas, key=lambda b: abs(b - beta))
        ref = sorted((r["gr_alpha"], r["h_com_star"]) for r in pub["gear"] if r["gr_beta"] == near)
        ax_g.plot(*zip(*ref), "--", color=color, alpha=0.8, label=f"published, head ratio {near:.1f}")
        gear = sorted(
            (r["alpha"], r["com_apex"], r["clearance"]) for r in rows if r["varied"] == "gear" and r["beta"] == beta
        )
        a, h, clear = zip(*gear)
        jumps = [c >= JUMP_CLEARANCE for c in clear]
        ax_g.plot(a, h, "-", color=color, label=f"simulated, head ratio {beta:.1f}")
        ax_g.scatter(
            a, h, color=color, s=[40 if j else 90 for j in jumps], facecolors=[color if j else "none" for j in jumps]
        )
        ax_c.plot(a, clear, "o-", color=color, label=f"simulated, head ratio {beta:.1f}")
    ax_g.set_xlabel("fin gear ratio alpha (A0/A1)")
    ax_g.set_ylabel("CoM apex of the best standing jump [m]")
    ax_g.set_title(f"gear ratios (open circles: tyres below {JUMP_CLEARANCE:.2f} m, no jump)")
    ax_g.legend(fontsize=7)
    ax_c.axhline(JUMP_CLEARANCE, color="0.5", lw=0.8, ls=":")
    ax_c.set_xlabel("fin gear ratio alpha (A0/A1)")
    ax_c.set_ylabel("highest clearance of both tyres in that jump [m]")
    ax_c.set_title("how far the tyres left the ground (simulated)")
    ax_c.legend(fontsize=7)
    for m, color in zip(("m_0", "m_1", "m_2"), colors):
        ref = sorted((r[m], r["h_com_star"]) for r in pub["mass"] if r["varied"] == m)
        ax_m.plot(*zip(*ref), "--", color=color, label=f"published, {m}")
        ours = sorted(
            (r[m], r["com_apex"])
            for r in rows
            if r["varied"] == m
            or (r["varied"] == "gear" and r["alpha"] == GEAR_GRID["alpha"][3] and r["beta"] == GEAR_GRID["beta"][2])
        )
        ax_m.plot(*zip(*ours), "o-", color=color, label=f"simulated, {m}")
    ax_m.set_xlabel("mass [kg] (m_0 head, m_1 neck, m_2 bike)")
    ax_m.set_ylabel("CoM apex of the best standing jump [m]")
    ax_m.set_title("masses, at the selected gear ratios")
    ax_m.legend(fontsize=7)
    return _save(fig, "Design study: the simulated UMV beside the published optimised standing jumps", path)
