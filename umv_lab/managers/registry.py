"""Registry of term functions by kind, and validation of a term's configured parameters.

A term is a function ``func(env, **params)`` or a class ``Cls(env, **params)`` whose instances are
called as ``term(env)`` and may define ``reset(env_mask)``. Terms register under a kind
(``action``, ``observation``, ``reward``, ``termination``, ``event``, ``command``, ``curriculum``) and a name;
configs refer to them by that name, or by ``package.module:attribute`` (a term of the user's own, imported and
not registered), and are checked against the signature when a manager is built.
"""

from __future__ import annotations

import importlib
import inspect
import types
import typing
from collections.abc import Callable
from typing import Any

from umv_lab.errors import ConfigError, did_you_mean, first_line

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


def import_term(kind: str, path: str, where: str) -> Callable:
    """The term ``module:attribute`` (``my_pkg.my_terms:my_reward``), imported; a one-line ConfigError naming what
    was tried if the module cannot be imported or lacks the attribute."""
    module_name, _, attr = path.partition(":")
    if not module_name or not attr:
        raise ConfigError(f"{where}: {kind} term '{path}' must be <module>:<attribute> or a registered name")
    try:
        module = importlib.import_module(module_name)
    except Exception as e:  # ImportError, or an error raised while the user's module runs
        raise ConfigError(
            f"{where}: cannot import module '{module_name}' for {kind} term '{path}': {type(e).__name__}: "
            f"{first_line(e)} (is its directory on sys.path / PYTHONPATH?)"
        ) from None
    obj = getattr(module, attr, None)
    if obj is None:
        public = [n for n in dir(module) if not n.startswith("_")]
        raise ConfigError(
            f"{where}: module '{module_name}' ({getattr(module, '__file__', '?')}) has no attribute '{attr}' "
            f"for {kind} term '{path}'{did_you_mean(attr, public)}"
        )
    if not callable(obj):
        raise ConfigError(f"{where}: {kind} term '{path}' is a {type(obj).__name__}, not a function or class")
    return obj


def lookup(kind: str, name: str, where: str) -> Callable:
    """The term ``name`` of ``kind``: a registered name, or ``module:attribute`` (:func:`import_term`); a
    ConfigError naming the valid ones if it does not exist."""
    if not isinstance(name, str):
        raise ConfigError(f"{where}: 'func' must be a term name or <module>:<attribute>, got {name!r}")
    if ":" in name:
        return import_term(kind, name, where)
    terms = registered(kind)
    if name not in terms:
        raise ConfigError(
            f"{where}: unknown {kind} term '{name}'{did_you_mean(name, sorted(terms))}; "
            f"valid: {', '.join(sorted(terms))}, or <module>:<attribute>"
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
