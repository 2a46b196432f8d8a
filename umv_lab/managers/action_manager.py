"""Action manager: raw policy actions -> processed joint setpoints sent to the actuators."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.term import format_table, parse_terms


class ActionManager:
    """Concatenates action terms; each term turns its slice of the action into setpoints.

    Keeps ``action``/``prev_action`` (raw) and ``processed``/``prev_processed`` (setpoints, the
    quantities the paper's action-rate rewards difference).
    """

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        self.terms = parse_terms("action", cfg, "actions", {}, env)
        self.dims = [t.func.action_dim for t in self.terms]
        self.action_dim = sum(self.dims)
        n, dev = env.num_envs, env.device
        self.action = torch.zeros(n, self.action_dim, device=dev)
        self.prev_action = torch.zeros_like(self.action)
        self.processed = torch.zeros_like(self.action)
        self.prev_processed = torch.zeros_like(self.action)

    def process(self, action: torch.Tensor) -> None:
        """Store ``action (N, A)`` and apply every term (writes the actuator setpoints)."""
        self.prev_action.copy_(self.action)
        self.prev_processed.copy_(self.processed)
        self.action.copy_(action)
        start = 0
        for term, dim in zip(self.terms, self.dims):
            self.processed[:, start : start + dim] = term.func.apply(action[:, start : start + dim])
            start += dim

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        keep = (~env_mask).unsqueeze(1).float()
        for t in (self.action, self.prev_action, self.processed, self.prev_processed):
            t.mul_(keep)
        return {}

    def describe(self) -> list[dict[str, Any]]:
        """Per-term metadata (joints, scales, offsets, modes) for export."""
        return [dict(name=t.name, func=t.func_name, **t.func.describe()) for t in self.terms]

    def summary(self) -> str:
        rows = [
            (t.name, t.func_name, dim, t.func.describe().get("joints", "")) for t, dim in zip(self.terms, self.dims)
        ]
        return format_table(f"actions: {self.action_dim} dims", ("term", "func", "dim", "joints"), rows)
