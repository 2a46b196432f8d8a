"""Small checks of a repertoire file's mappings: every key known, every required key given, one-line errors."""

from __future__ import annotations

from typing import Any

from umv_lab.errors import ConfigError, did_you_mean


def mapping(where: str, value: Any) -> dict[str, Any]:
    """``value`` as a mapping (None: empty); a ConfigError naming ``where`` otherwise."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{where} must be a mapping, got {type(value).__name__} {value!r}")
    return value


def keys(where: str, value: Any, required: tuple[str, ...] = (), optional: tuple[str, ...] = ()) -> dict[str, Any]:
    """Check that the mapping ``value`` has all ``required`` keys and no key outside ``required + optional``."""
    m = mapping(where, value)
    valid = (*required, *optional)
    for key in m:
        if key not in valid:
            raise ConfigError(f"{where}: unknown key '{key}'{did_you_mean(str(key), valid)}; valid: {', '.join(valid)}")
    missing = [k for k in required if k not in m]
    if missing:
        raise ConfigError(f"{where}: missing {', '.join(missing)} (valid keys: {', '.join(valid)})")
    return m


def name_in(where: str, what: str, name: Any, valid: list[str] | tuple[str, ...]) -> str:
    """``name`` if it is one of ``valid``; a ConfigError naming them otherwise."""
    if name not in valid:
        listed = ", ".join(valid) or "none"
        raise ConfigError(f"{where}: unknown {what} '{name}'{did_you_mean(str(name), list(valid))}; valid: {listed}")
    return str(name)


def floats(where: str, value: Any, n: int | None = None) -> list[float]:
    """A list of numbers (of length ``n``, if given)."""
    if not isinstance(value, list | tuple) or not all(isinstance(v, int | float) for v in value):
        raise ConfigError(f"{where} must be a list of numbers, got {value!r}")
    if n is not None and len(value) != n:
        raise ConfigError(f"{where} must have {n} numbers, got {len(value)}")
    return [float(v) for v in value]


def number(where: str, value: Any, positive: bool = False) -> float:
    """A number (> 0 if ``positive``)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or (positive and value <= 0):
        raise ConfigError(f"{where} must be a {'positive ' if positive else ''}number, got {value!r}")
    return float(value)


def interval(where: str, value: Any) -> tuple[float, float]:
    """``[lo, hi]`` with ``lo <= hi``."""
    lo, hi = floats(where, value, 2)
    if lo > hi:
        raise ConfigError(f"{where}: [lo, hi] needs lo <= hi, got {value!r}")
    return lo, hi
