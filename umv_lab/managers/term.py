"""Parsing of term configs and the shared machinery of all managers."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import torch

from umv_lab.errors import ConfigError, did_you_mean
from umv_lab.managers.registry import check_params, lookup


@dataclass
class Term:
    """One configured term: its name, the resolved function (or instance) and its settings."""

    name: str
    func_name: str
    func: Callable
    params: dict[str, Any]
    settings: dict[str, Any] = field(default_factory=dict)
    is_class: bool = False

    def __call__(self, env: Any, *args: Any) -> Any:
        if self.is_class:
            return self.func(env, *args)
        return self.func(env, *args, **self.params)

    def reset(self, env_mask: torch.Tensor) -> None:
        """Forward a reset to class-based terms that keep state."""
        if self.is_class and hasattr(self.func, "reset"):
            self.func.reset(env_mask)


def parse_terms(
    kind: str,
    section: dict[str, Any] | None,
    where: str,
    settings: dict[str, Any],
    env: Any,
    skip: tuple[str, ...] = ("env",),
) -> list[Term]:
    """Build the terms of one manager section ``{name: {func, params, <settings>}}``.

    ``settings`` maps each allowed extra key to its default. Unknown keys, unknown functions and bad
    parameters raise ConfigError naming what is valid. Class terms are instantiated with
    ``Cls(env, **params)``. A term set to ``null`` is disabled (handy for overrides).
    """
    terms: list[Term] = []
    allowed = ("func", "params", *settings)
    for name, cfg in (section or {}).items():
        if cfg is None:
            continue
        here = f"{where}.{name}"
        if not isinstance(cfg, dict):
            raise ConfigError(f"{here}: expected a mapping with 'func', got {cfg!r}")
        for key in cfg:
            if key not in allowed:
                raise ConfigError(
                    f"{here}: unknown key '{key}'{did_you_mean(key, allowed)}; valid: {', '.join(allowed)}"
                )
        if "func" not in cfg:
            raise ConfigError(f"{here}: missing 'func'")
        func = lookup(kind, cfg["func"], here)
        params = dict(cfg.get("params") or {})
        check_params(func, params, here, skip)
        values = {k: cfg.get(k, default) for k, default in settings.items()}
        is_class = inspect.isclass(func)
        obj = func(env, **params) if is_class else func
        terms.append(Term(name, cfg["func"], obj, params, values, is_class))
    return terms


def format_table(title: str, header: tuple[str, ...], rows: list[tuple[Any, ...]]) -> str:
    """A plain-text table printed by managers at start-up."""
    cells = [tuple(str(c) for c in header)] + [tuple(str(c) for c in r) for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    line = "+".join("-" * (w + 2) for w in widths)
    out = [f"[{title}]", line]
    for i, r in enumerate(cells):
        out.append(" | ".join(c.ljust(w) for c, w in zip(r, widths)))
        if i == 0:
            out.append(line)
    return "\n".join(out)


class LastEpisodeStat:
    """Per-env value of each environment's latest finished episode, averaged for logging.

    All names live in one ``(N, K)`` tensor, so recording and averaging cost a few kernels whatever
    the number of names. Updating with a mask needs no host synchronisation, and the logged mean is
    always defined. ``values[name]`` is a column view ``(N,)``.
    """

    def __init__(self, names: list[str], num_envs: int, device: torch.device) -> None:
        self.names = list(names)
        self.table = torch.zeros(num_envs, len(self.names), device=device)
        self.values = dict(zip(self.names, self.table.unbind(1)))
        self.seen = torch.zeros(num_envs, dtype=torch.bool, device=device)

    def record(self, env_mask: torch.Tensor, values: torch.Tensor | dict[str, torch.Tensor]) -> None:
        """Store ``values`` (``(N, K)`` in name order, or a dict by name) for the envs in ``env_mask``."""
        if isinstance(values, dict):
            values = torch.stack([values[n].float() for n in self.names], 1)
        self.table.copy_(torch.where(env_mask.unsqueeze(1), values.float(), self.table))
        self.seen |= env_mask

    def means(self) -> dict[str, torch.Tensor]:
        """Mean over envs that finished at least one episode, per name (0-d tensors)."""
        count = self.seen.sum().clamp(min=1)
        means = (self.table * self.seen.unsqueeze(1)).sum(0) / count
        return dict(zip(self.names, means.unbind()))
