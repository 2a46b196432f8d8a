"""Plot a run's training curves from its TensorBoard events: ``python -m umv_lab.eval.training_curve <run> <png>``."""

from __future__ import annotations

import sys
from pathlib import Path

DEFAULT_TAGS = (
    "Train/mean_reward",
    "Metrics/twist/error_lin_vel_x",
    "Metrics/twist/error_yaw_rate",
    "Train/mean_episode_length",
)


def read_scalars(run_dir: Path) -> dict[str, list[tuple[int, float]]]:
    """All scalar series of a run: tag -> [(iteration, value)], by iteration. Where a run resumed from an
    earlier checkpoint (after a crash) and logged an iteration twice, the later value is kept."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run_dir), size_guidance={"scalars": 0})
    acc.Reload()
    series = {}
    for tag in acc.Tags()["scalars"]:
        latest = {e.step: e.value for e in sorted(acc.Scalars(tag), key=lambda e: e.wall_time)}
        series[tag] = sorted(latest.items())
    return series


def plot_curves(run_dir: Path, out: Path, tags: tuple[str, ...] = DEFAULT_TAGS, title: str | None = None) -> Path:
    """Write a PNG with one panel per tag found in the run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scalars = read_scalars(run_dir)
    found = [t for t in tags if t in scalars]
    if not found:
        raise ValueError(f"none of {tags} in {run_dir}; available: {', '.join(sorted(scalars))}")
    fig, axes = plt.subplots(1, len(found), figsize=(4.2 * len(found), 3.2))
    for ax, tag in zip(axes if len(found) > 1 else [axes], found):
        steps, values = zip(*scalars[tag])
        ax.plot(steps, values, lw=1.2)
        ax.set_title(tag, fontsize=9)
        ax.set_xlabel("PPO iteration")
        ax.grid(alpha=0.3)
    fig.suptitle(title or str(run_dir), fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


if __name__ == "__main__":
    if len(sys.argv) < 3:
        print("usage: python -m umv_lab.eval.training_curve <run dir> <out.png> [title]")
        sys.exit(2)
    print(plot_curves(Path(sys.argv[1]), Path(sys.argv[2]), title=sys.argv[3] if len(sys.argv) > 3 else None))
