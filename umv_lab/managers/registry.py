"""Registry of term functions by kind, and validation of a term's configured parameters.

A term is a function ``func(env, **params)`` or a class ``Cls(env, **params)`` whose instances are
called as ``term(env)`` and may define ``reset(env_mask)``. Terms register under a kind
(``action``, ``observation``, ``reward``, ``termination``, ``event``, ``command``, ``curriculum``) and a name;
configs refer to them by that name and are checked against the signature when a manager is built.
"""

from __future__ import annotations

import inspect
import types
import typing
from collections.abc import Callable
from typing import Any

from umv_lab.errors import ConfigError, did_you_mean

KINDS = ("action", "observation", "reward", "termination", "event", "command", "curriculum")
_REGISTRY: dict[str, dict[str, Callable]] = {k: {} for k in KINDS}


def register(kind: str, name: str | None = None) -> Callable[[Callable], Callable]:
    """Decorator registering a term function or class under ``kind`` (and ``name``, default its own)."""
    if kind not in KINDS:
        raise ValueError(f"unknown term kind '{kind}'; valid: {', '.join(KINDS)}")

    def wrap(obj: Callable) -> Callable:
        key = name or obj.__name__
        if key in _REGISTRY[kind] and _REGISTRY[kind][key] is not obj:
            raise ValueError(f"{kind} term '{key}' registered twice")
        _REGISTRY[kind][key] = obj
        return obj

    return wrap


def registered(kind: str) -> dict[str, Callable]:
    """All registered terms of ``kind`` (importing the term library first)."""
    import umv_lab.mdp  # noqa: F401  (registers the library's terms)

    return _REGISTRY[kind]


def lookup(kind: str, name: str, where: str) -> Callable:
    """The term ``name`` of ``kind``; a ConfigError naming the valid ones if it does not exist."""
    terms = registered(kind)
    if name not in terms:
        raise ConfigError(
            f"{where}: unknown {kind} term '{name}'{did_you_mean(name, sorted(terms))}; "
            f"valid: {', '.join(sorted(terms))}"
        )
    return terms[name]


def _signature(obj: Callable) -> inspect.Signature:
    target = obj.__init__ if inspect.isclass(obj) else obj
    return inspect.signature(target)


def _type_ok(value: Any, annotation: Any) -> bool:
    if annotation is inspect.Parameter.empty or annotation is Any:
        return True
    if isinstance(annotation, str):
        annotation = {"float": float, "int": int, "bool": bool, "str": str}.get(annotation, Any)
        if annotation is Any:
            return True
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        return any(_type_ok(value, a) for a in typing.get_args(annotation))
    if annotation is type(None):
        return value is None
    if annotation is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if annotation is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if origin in (list, tuple, typing.Sequence) or annotation in (list, tuple):
        return isinstance(value, (list, tuple))
    if origin is dict or annotation is dict:
        return isinstance(value, dict)
    if isinstance(annotation, type):
        return isinstance(value, annotation)
    return True


def check_params(obj: Callable, params: dict[str, Any], where: str, skip: tuple[str, ...]) -> None:
    """Raise ConfigError for unknown, missing or mistyped parameters of term ``obj``.

    ``skip`` names the leading arguments the manager supplies itself (``env``, ``env_mask``, ...).
    """
    sig = _signature(obj)
    hints = {}
    try:
        target = obj.__init__ if inspect.isclass(obj) else obj
        hints = typing.get_type_hints(target)
    except Exception:  # unresolvable annotations: fall back to raw ones
        hints = {}
    accepted = {n: p for n, p in sig.parameters.items() if n not in skip and n != "self"}
    for key in params:
        if key not in accepted:
            valid = ", ".join(accepted) or "none"
            raise ConfigError(f"{where}: unknown parameter '{key}'{did_you_mean(key, list(accepted))}; valid: {valid}")
    for n, p in accepted.items():
        if p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
            continue
        if n not in params:
            if p.default is inspect.Parameter.empty:
                raise ConfigError(f"{where}: missing parameter '{n}'")
            continue
        ann = hints.get(n, p.annotation)
        if not _type_ok(params[n], ann):
            tname = getattr(ann, "__name__", str(ann))
            raise ConfigError(f"{where}: parameter '{n}' must be {tname}, got {params[n]!r}")
