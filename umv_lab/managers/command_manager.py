"""Command manager: the goals a policy is conditioned on (twist, waypoint, stunt trigger, phase)."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.term import format_table, parse_terms


class CommandManager:
    """Holds command terms (classes with ``command``, ``reset(mask)``, ``update(dt)``, ``metrics``)."""

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        self.terms = {t.name: t for t in parse_terms("command", cfg, "commands", {}, env)}

    def get(self, name: str) -> torch.Tensor:
        """The command tensor of term ``name``."""
        return self.term(name).command

    def term(self, name: str) -> Any:
        if name not in self.terms:
            raise KeyError(f"unknown command '{name}'; valid: {', '.join(self.terms) or 'none'}")
        return self.terms[name].func

    def update(self, dt: float) -> None:
        """Advance resampling timers and resample where due."""
        for t in self.terms.values():
            t.func.update(dt)

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        logs = {}
        for name, t in self.terms.items():
            for key, value in t.func.reset(env_mask).items():
                logs[f"Metrics/{name}/{key}"] = value
        return logs

    def describe(self) -> list[dict[str, Any]]:
        return [dict(name=n, func=t.func_name, **t.func.describe()) for n, t in self.terms.items()]

    def summary(self) -> str:
        rows = [(n, t.func_name, t.func.command.shape[1]) for n, t in self.terms.items()]
        return format_table("commands", ("term", "func", "dim"), rows)
