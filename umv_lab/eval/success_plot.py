"""What the success-rate plots of the ablations share (jump, flip on a table, hop height): the measured curve in
percent, the paper's stated points as open markers, the axes' style, and the PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any


def pyplot() -> Any:
    """matplotlib's pyplot on the file-only Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_rates(ax: Any, points: Sequence[tuple[float, float]], label: str) -> Any:
    """``(value [m], rate)`` points as a line in cm and %; returns the line (for its colour)."""
    (line,) = ax.plot([100 * v for v, _ in points], [100 * s for _, s in points], marker="o", label=label)
    return line


def plot_stated(ax: Any, points: Sequence[tuple[float, float]], label: str, color: str | None = None) -> None:
    """The paper's stated ``(value [m], rate)`` points as open diamonds, in cm and %."""
    xs, ys = [100 * v for v, _ in points], [100 * s for _, s in points]
    ax.plot(xs, ys, ls="none", marker="D", mfc="none", ms=8, color=color, label=label)


def style_axes(ax: Any, xlabel: str) -> None:
    """x label, a light grid and a small legend."""
    ax.set_xlabel(xlabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def save(fig: Any, path: str | Path) -> Path:
    """Lay out, write the PNG and close the figure."""
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
    return path
