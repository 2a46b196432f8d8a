"""Finding checkpoints in run directories."""

from __future__ import annotations

import re
from pathlib import Path

from umv_lab.managers.errors import ConfigError

_MODEL = re.compile(r"model_(\d+)\.pt$")


def checkpoints(run_dir: Path) -> list[Path]:
    """``model_<it>.pt`` files of a run, by iteration."""
    found = [p for p in run_dir.glob("model_*.pt") if _MODEL.search(p.name)]
    return sorted(found, key=lambda p: int(_MODEL.search(p.name).group(1)))


def resolve_checkpoint(path: str | Path) -> Path:
    """A checkpoint file from a file path or a run directory (its latest checkpoint)."""
    p = Path(path)
    if p.is_file():
        return p
    if p.is_dir():
        found = checkpoints(p)
        if not found:
            raise ConfigError(f"no checkpoint (model_<iteration>.pt) in run directory '{p}'")
        return found[-1]
    raise ConfigError(f"checkpoint '{p}' does not exist (give a model_<it>.pt file or a run directory)")


def run_dir_of(checkpoint: Path) -> Path:
    """The run directory holding ``checkpoint`` (where its config.yaml is)."""
    return checkpoint.parent
