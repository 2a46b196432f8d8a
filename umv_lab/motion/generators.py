"""Reference generators by name, and the one way a task names its reference: a file or a generator."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from umv_lab.config.paths import REPO_ROOT
from umv_lab.errors import ConfigError, did_you_mean
from umv_lab.motion.flip import FlipKeyframes, flip_reference
from umv_lab.motion.lateral import LateralKeyframes, lateral_jump_reference
from umv_lab.motion.reference import ReferenceMotion

GENERATORS = {"flip": FlipKeyframes, "lateral_jump": LateralKeyframes}


def generate(name: str, params: dict[str, Any] | None = None, robot_version: str = "locked") -> ReferenceMotion:
    """The reference of generator ``name`` (flip, lateral_jump) with ``params`` (its settings' fields)."""
    if name not in GENERATORS:
        raise ConfigError(
            f"unknown reference generator '{name}'{did_you_mean(name, list(GENERATORS))}; "
            f"valid: {', '.join(GENERATORS)}"
        )
    cls = GENERATORS[name]
    valid = [f.name for f in dataclasses.fields(cls)]
    for key in params or {}:
        if key not in valid:
            raise ConfigError(
                f"generator {name}: unknown setting '{key}'{did_you_mean(key, valid)}; valid: {', '.join(valid)}"
            )
    try:
        settings = cls(**(params or {}))
    except (TypeError, ValueError) as e:
        raise ConfigError(f"generator {name}: {e}") from None
    if name == "flip":
        return flip_reference(settings, robot_version)
    return lateral_jump_reference(settings)


def resolve_path(path: str | Path) -> Path:
    """A reference file's path: as given if it exists (or is absolute), else under the repository root."""
    p = Path(path)
    if p.is_absolute() or p.exists():
        return p
    return REPO_ROOT / p


def load_reference(
    reference: str | None, generator: dict[str, Any] | None, robot_version: str, where: str
) -> ReferenceMotion:
    """The reference a task names: a file ``reference`` (.npz) or ``generator`` ``{name: <generator>, <setting>:
    <value>, ...}`` (made at task start, deterministic); exactly one of them."""
    if (reference is None) == (generator is None):
        raise ConfigError(
            f"{where}: give exactly one of reference (a .npz file) and generator ({{name: flip|lateral_jump, ...}})"
        )
    if reference is not None:
        return ReferenceMotion.load(resolve_path(reference))
    params = dict(generator or {})
    name = params.pop("name", None)
    if not isinstance(name, str):
        raise ConfigError(f"{where}: generator needs name: <{'|'.join(GENERATORS)}>, got {generator}")
    return generate(name, params, robot_version)
