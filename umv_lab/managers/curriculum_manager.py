"""Curriculum manager: terms that change the task as training progresses."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.term import format_table, parse_terms


class CurriculumManager:
    """Calls ``func(env, env_mask, **params)`` for the environments about to reset.

    Terms read ``env.learning_iteration`` (reward-weight and termination switches) or the finishing
    episodes' outcome (terrain levels). A term's return value (float or tensor) is logged as
    ``Curriculum/<term>``; a dict return logs each entry as ``Curriculum/<term>/<key>``.
    """

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        self.terms = parse_terms("curriculum", cfg, "curriculum", {}, env, skip=("env", "env_mask"))
        self._logs: dict[str, Any] = {}
        self.enabled = True

    def disable(self) -> None:
        """Stop changing the task (evaluation): :meth:`compute` does nothing from now on (logs keep their values)."""
        self.enabled = False

    def compute(self, env_mask: torch.Tensor) -> None:
        """Run every term for the environments about to reset (nothing once disabled)."""
        if not self.enabled:
            return
        for t in self.terms:
            out = t(self.env, env_mask)
            if isinstance(out, dict):
                for k, v in out.items():
                    self._logs[f"Curriculum/{t.name}/{k}"] = v
            elif out is not None:
                self._logs[f"Curriculum/{t.name}"] = out

    def logs(self) -> dict[str, Any]:
        """The latest value of every curriculum term."""
        return dict(self._logs)

    def summary(self) -> str:
        rows = [(t.name, t.func_name, t.params) for t in self.terms]
        return format_table("curriculum", ("term", "func", "params"), rows)
