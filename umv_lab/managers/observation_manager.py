"""Observation manager: groups of terms (``actor``, ``critic``) concatenated into flat vectors."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.managers.errors import ConfigError, did_you_mean
from umv_lab.managers.term import Term, format_table, parse_terms

_TERM_SETTINGS = {"noise": None, "clip": None, "scale": None}
_GROUP_KEYS = ("enable_noise", "include", "terms")


def _check_noise(spec: dict[str, Any] | None, where: str) -> None:
    if spec is None:
        return
    kind = spec.get("type")
    need = {"uniform": {"low", "high"}, "gaussian": {"mean", "std"}}
    if kind not in need:
        raise ConfigError(f"{where}.noise: type must be one of uniform, gaussian; got {kind!r}")
    keys = set(spec) - {"type"}
    if keys != need[kind]:
        raise ConfigError(f"{where}.noise: {kind} noise needs exactly {sorted(need[kind])}, got {sorted(keys)}")


def _noise(x: torch.Tensor, spec: dict[str, Any]) -> torch.Tensor:
    if spec["type"] == "uniform":
        return x + torch.empty_like(x).uniform_(spec["low"], spec["high"])
    return x + spec["mean"] + spec["std"] * torch.randn_like(x)


class ObservationManager:
    """Computes each group as one ``(N, D)`` tensor: per term, compute -> noise -> clip -> scale.

    Noise is added only in groups with ``enable_noise: true`` (the actor), so an asymmetric critic that
    ``include``s the actor's terms sees them noise-free. Term order is the config order; ``layout``
    gives each group's (term, dim) list for export metadata.
    """

    def __init__(self, env: Any, cfg: dict[str, Any]) -> None:
        self.env = env
        self.groups: dict[str, list[Term]] = {}
        self.noise_on: dict[str, bool] = {}
        for group, gcfg in cfg.items():
            where = f"observations.{group}"
            if not isinstance(gcfg, dict):
                raise ConfigError(f"{where}: expected a mapping with 'terms'")
            for key in gcfg:
                if key not in _GROUP_KEYS:
                    raise ConfigError(
                        f"{where}: unknown key '{key}'{did_you_mean(key, _GROUP_KEYS)}; valid: {', '.join(_GROUP_KEYS)}"
                    )
            terms: list[Term] = []
            for other in gcfg.get("include") or []:
                if other not in self.groups:
                    raise ConfigError(
                        f"{where}.include: group '{other}' must come before '{group}'; "
                        f"defined: {', '.join(self.groups)}"
                    )
                terms.extend(self.groups[other])
            own = parse_terms("observation", gcfg.get("terms"), f"{where}.terms", _TERM_SETTINGS, env)
            for t in own:
                _check_noise(t.settings["noise"], f"{where}.terms.{t.name}")
            names = [t.name for t in terms]
            for t in own:
                if t.name in names:
                    raise ConfigError(f"{where}.terms.{t.name}: term already included from another group")
            terms.extend(own)
            self.groups[group] = terms
            self.noise_on[group] = bool(gcfg.get("enable_noise", False))
        self.dims = {g: [self._term(g, t).shape[1] for t in ts] for g, ts in self.groups.items()}

    def _term(self, group: str, term: Term) -> torch.Tensor:
        x = term(self.env).float()
        if x.dim() == 1:
            x = x.unsqueeze(1)
        s = term.settings
        if self.noise_on[group] and s["noise"] is not None:
            x = _noise(x, s["noise"])
        if s["clip"] is not None:
            x = x.clamp(s["clip"][0], s["clip"][1])
        if s["scale"] is not None:
            x = x * s["scale"]
        return x

    def compute_group(self, group: str) -> torch.Tensor:
        """The flat observation of ``group`` ``(N, D)``."""
        return torch.cat([self._term(group, t) for t in self.groups[group]], dim=1)

    def compute(self) -> dict[str, torch.Tensor]:
        """Every group's observation."""
        return {g: self.compute_group(g) for g in self.groups}

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        seen = set()
        for terms in self.groups.values():
            for t in terms:
                if id(t) not in seen:
                    t.reset(env_mask)
                    seen.add(id(t))
        return {}

    def layout(self, group: str) -> list[dict[str, Any]]:
        """Terms of ``group`` in order with their dims, noise, clip and scale."""
        return [
            {
                "name": t.name,
                "func": t.func_name,
                "dim": d,
                "params": t.params,
                "noise": t.settings["noise"] if self.noise_on[group] else None,
                "clip": t.settings["clip"],
                "scale": t.settings["scale"],
            }
            for t, d in zip(self.groups[group], self.dims[group])
        ]

    def summary(self) -> str:
        parts = []
        for g, terms in self.groups.items():
            rows = [
                (t.name, t.func_name, d, t.settings["noise"] if self.noise_on[g] else "-")
                for t, d in zip(terms, self.dims[g])
            ]
            parts.append(
                format_table(f"observations.{g}: {sum(self.dims[g])} dims", ("term", "func", "dim", "noise"), rows)
            )
        return "\n".join(parts)
