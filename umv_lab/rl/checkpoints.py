"""Finding checkpoints in run directories, and reading them without running code from them."""

from __future__ import annotations

import pickle
import re
import zipfile
from pathlib import Path
from typing import Any

import torch

from umv_lab.errors import ConfigError, first_line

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


class UnreadableCheckpointError(ConfigError):
    """A checkpoint file that cannot be read at all (truncated by an interrupted save, or not a torch file)."""


def load_checkpoint(path: Path, map_location: str | None = "cpu") -> dict[str, Any]:
    """The contents of an rsl-rl checkpoint, unpickled with ``weights_only=True``.

    Only tensors and plain containers are accepted, so a file from elsewhere cannot run code when
    it is loaded (rsl-rl's own ``OnPolicyRunner.load`` unpickles anything). A refused, unreadable or
    foreign file raises a one-line ``ConfigError``.
    """
    try:
        loaded = torch.load(path, weights_only=True, map_location=map_location)
    except pickle.UnpicklingError as e:
        raise ConfigError(
            f"checkpoint '{path}' holds more than tensors and plain data, refused (unpickling it could run "
            f"code): {first_line(e)}"
        ) from None
    except (RuntimeError, EOFError, OSError, zipfile.BadZipFile, ValueError) as e:
        raise UnreadableCheckpointError(
            f"checkpoint '{path}' cannot be read (truncated, or not a torch file?): {first_line(e)}"
        ) from None
    keys = ("actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iter")
    if not isinstance(loaded, dict) or any(k not in loaded for k in keys):
        found = ", ".join(map(str, loaded)) if isinstance(loaded, dict) else type(loaded).__name__
        raise ConfigError(f"'{path}' is not an rsl-rl checkpoint: needs {', '.join(keys)}; holds {found}")
    return loaded


def load_latest_readable(found: list[Path], map_location: str | None) -> tuple[Path, dict[str, Any]]:
    """The newest of ``found`` (sorted by iteration) that can be read, and its contents.

    A newest file cut short by an interrupted save is skipped with a warning, so that a resume goes on
    from the checkpoint before it; a refused file (not plain data) stops the resume.
    """
    for path in reversed(found):
        try:
            return path, load_checkpoint(path, map_location)
        except UnreadableCheckpointError as e:
            print(f"[umv_lab] warning: skipping {e}", flush=True)
    raise ConfigError(f"no readable checkpoint among {', '.join(p.name for p in found)}")
