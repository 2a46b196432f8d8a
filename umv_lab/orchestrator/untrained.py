"""Stand-ins for policies that are not trained yet: a task's freshly initialised actor, exported like a trained one.

``umv orchestrate ... allow_untrained=true`` runs a repertoire whose exports are missing with these, to exercise
the machinery (their runs fail: the robots fall). The file is ``logs/orchestrate/untrained/<task>.onnx``, written
once by the same code as ``umv export untrained:<task> out=<file>`` (torch and the training simulator are
imported here only).
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from umv_lab.config.loader import available_tasks
from umv_lab.config.paths import REPO_ROOT

UNTRAINED_DIR = REPO_ROOT / "logs" / "orchestrate" / "untrained"


def untrained_policy(task: str, directory: Path = UNTRAINED_DIR) -> Path | None:
    """The untrained export of ``task`` (written on first use), or None when there is no such task."""
    if task not in available_tasks():
        return None
    out = directory / f"{task}.onnx"
    if out.is_file():
        return out
    from umv_lab.export.cli import export_policy
    from umv_lab.rl.policy import load_trained

    out.parent.mkdir(parents=True, exist_ok=True)
    with contextlib.redirect_stdout(io.StringIO()):
        cfg, env, actor = load_trained(f"untrained:{task}", ["env.num_envs=1", "sim.device=cpu"])
        export_policy(cfg, env, actor, f"untrained:{task}", out)
    return out
