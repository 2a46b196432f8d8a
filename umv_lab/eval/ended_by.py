"""Which termination terms ended each evaluation episode, so that a failing policy can be read."""

from __future__ import annotations

from collections import Counter
from typing import Any

import torch


class EndedBy:
    """Accumulates, per env, the termination terms that fired at the step its episode ended."""

    def __init__(self, env: Any) -> None:
        self.names = list(env.termination_manager.names)
        self._table = env.termination_manager.table  # this step's values (N, K), refreshed by every env step
        self.flags = torch.zeros(env.num_envs, len(self.names), dtype=torch.bool, device=env.device)

    def update(self, alive: torch.Tensor, terminated: torch.Tensor) -> None:
        """Record the terms of the envs that were ``alive`` before this step and ``terminated`` in it."""
        self.flags |= (alive & terminated)[:, None] & self._table

    def label(self, i: int) -> str:
        """``terminated: <terms>`` of env ``i`` (empty when its episode did not end by a termination)."""
        terms = [self.names[j] for j in torch.nonzero(self.flags[i]).flatten().tolist()]
        return "terminated: " + ",".join(terms) if terms else ""

    def counts(self, mask: torch.Tensor) -> dict[str, int]:
        """Episodes per set of ending terms among the envs of ``mask`` ``(N,)`` (once per evaluation)."""
        rows = torch.nonzero(mask).flatten().tolist()
        return dict(Counter(self.label(i).removeprefix("terminated: ") or "none" for i in rows).most_common())
