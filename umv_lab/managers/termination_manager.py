"""Termination manager: constraints as terminations, time-outs kept apart for bootstrapping."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.term import LastEpisodeStat, format_table, parse_terms


class TerminationManager:
    """ORs boolean terms into ``terminated`` (constraint violations) and ``time_outs``.

    A term with ``time_out: true`` ends the episode without being a failure (PPO bootstraps the value);
    ``enabled: false`` keeps a term inactive until a curriculum switches it on. Logged per term: the
    fraction of environments whose latest episode it ended (``Episode_Termination/<term>``).
    """

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        self.terms = parse_terms("termination", cfg, "terminations", {"time_out": False, "enabled": True}, env)
        n, dev = env.num_envs, env.device
        self.names = [t.name for t in self.terms]
        self.enabled = {t.name: bool(t.settings["enabled"]) for t in self.terms}
        self.configured = dict(self.enabled)  # as the task file sets them (before any curriculum switch)
        self._table = torch.zeros(n, len(self.terms), dtype=torch.bool, device=dev)  # one column per term
        self.values = dict(zip(self.names, self._table.unbind(1)))
        self._is_time_out = torch.tensor([bool(t.settings["time_out"]) for t in self.terms], device=dev)
        self._false = torch.zeros(n, dtype=torch.bool, device=dev)
        self.terminated = torch.zeros(n, dtype=torch.bool, device=dev)
        self.time_outs = torch.zeros(n, dtype=torch.bool, device=dev)
        self._stats = LastEpisodeStat(self.names, n, dev)

    def set_enabled(self, name: str, enabled: bool) -> None:
        if name not in self.enabled:
            raise KeyError(f"unknown termination term '{name}'; valid: {', '.join(self.names)}")
        if self.enabled[name] != bool(enabled):
            self.enabled[name] = bool(enabled)
            self.env.invalidate_step_graph()

    def enable_all(self) -> None:
        """Switch every term on (the end of training: every curriculum switch made)."""
        for name in self.names:
            self.set_enabled(name, True)

    def restore_configured(self) -> None:
        """Switch every term back to the task file's setting (training's start, before Table S10's switches)."""
        for name, enabled in self.configured.items():
            self.set_enabled(name, enabled)

    def set_param(self, name: str, key: str, value: Any) -> None:
        """Change a parameter of function term ``name`` (threshold curricula)."""
        params = self.term(name).params
        if params.get(key) != value:
            params[key] = value
            self.env.invalidate_step_graph()

    def term(self, name: str) -> Any:
        for t in self.terms:
            if t.name == name:
                return t
        raise KeyError(f"unknown termination term '{name}'; valid: {', '.join(self.names)}")

    @property
    def table(self) -> torch.Tensor:
        """This step's value of every term ``(N, K)`` bool in ``names`` order (overwritten by the next step)."""
        return self._table

    def compute(self) -> torch.Tensor:
        """Evaluate all enabled terms; returns ``dones = terminated | time_outs`` ``(N,)``."""
        if not self.terms:
            return self.terminated | self.time_outs
        cols = [t(self.env).bool() if self.enabled[t.name] else self._false for t in self.terms]
        torch.stack(cols, 1, out=self._table)
        torch.any(self._table & ~self._is_time_out, 1, out=self.terminated)
        torch.any(self._table & self._is_time_out, 1, out=self.time_outs)
        self.time_outs &= ~self.terminated
        return self.terminated | self.time_outs

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        self._stats.record(env_mask, self._table)
        for t in self.terms:
            t.reset(env_mask)
        return {f"Episode_Termination/{n}": v for n, v in self._stats.means().items()}

    def summary(self) -> str:
        rows = [(t.name, t.func_name, t.settings["time_out"], self.enabled[t.name]) for t in self.terms]
        return format_table("terminations", ("term", "func", "time_out", "enabled"), rows)
