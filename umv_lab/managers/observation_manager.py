"""Observation manager: groups of terms (``actor``, ``critic``) concatenated into flat vectors."""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError, did_you_mean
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


def group_term_names(cfg: dict[str, Any]) -> dict[str, list[str]]:
    """Each group's term names in the order the manager concatenates them (its ``include``s first, then its own
    terms; a term set to ``null`` left out), from an observations config alone."""
    names: dict[str, list[str]] = {}
    for group, gcfg in (cfg or {}).items():
        gcfg = gcfg or {}
        included = [n for other in gcfg.get("include") or [] for n in names.get(other, [])]
        names[group] = included + [n for n, t in (gcfg.get("terms") or {}).items() if t is not None]
    return names


class _GroupPost:
    """A group's noise, clip and scale as per-column vectors: compute -> noise -> clip -> scale in a few kernels.

    Gaussian columns get ``mean + std * randn``, uniform columns ``low + (high - low) * rand``; columns
    without noise, clip or scale get 0, +-inf and 1.
    """

    def __init__(self, terms: list[Term], dims: list[int], noise_on: bool, device: torch.device) -> None:
        def column(per_term: list[float]) -> torch.Tensor:
            return torch.tensor([v for v, d in zip(per_term, dims) for _ in range(d)], device=device)

        noise = [t.settings["noise"] if noise_on else None for t in terms]
        gauss = [n is not None and n["type"] == "gaussian" for n in noise]
        unif = [n is not None and n["type"] == "uniform" for n in noise]
        self.gauss = any(gauss)
        self.unif = any(unif)
        self.offset = column([n["mean"] if g else n["low"] if u else 0.0 for n, g, u in zip(noise, gauss, unif)])
        self.std = column([n["std"] if g else 0.0 for n, g in zip(noise, gauss)])
        self.width = column([n["high"] - n["low"] if u else 0.0 for n, u in zip(noise, unif)])
        clip = [t.settings["clip"] for t in terms]
        self.clip = any(c is not None for c in clip)
        inf = float("inf")
        self.low = column([c[0] if c is not None else -inf for c in clip])
        self.high = column([c[1] if c is not None else inf for c in clip])
        scale = [t.settings["scale"] for t in terms]
        self.scale = column([float(v) if v is not None else 1.0 for v in scale]) if any(scale) else None

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if self.gauss or self.unif:
            x = x + self.offset
            if self.gauss:
                x = x + self.std * torch.randn_like(x)
            if self.unif:
                x = x + self.width * torch.rand_like(x)
        if self.clip:
            x = torch.clamp(x, self.low, self.high)
        if self.scale is not None:
            x = x * self.scale
        return x


class ObservationManager:
    """Computes each group as one ``(N, D)`` tensor: terms concatenated, then noise -> clip -> scale per column.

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
        raw = self._raw_terms()
        self.dims = {g: [raw[id(t)].shape[1] for t in ts] for g, ts in self.groups.items()}
        self._post = {g: _GroupPost(ts, self.dims[g], self.noise_on[g], env.device) for g, ts in self.groups.items()}

    def _raw_terms(self, groups: list[str] | None = None) -> dict[int, torch.Tensor]:
        """Each distinct term's value ``(N, d)`` once, keyed by term identity (groups may share terms)."""
        raw: dict[int, torch.Tensor] = {}
        for g in groups or list(self.groups):
            for t in self.groups[g]:
                if id(t) not in raw:
                    x = t(self.env).float()
                    raw[id(t)] = x.unsqueeze(1) if x.dim() == 1 else x
        return raw

    def _group(self, group: str, raw: dict[int, torch.Tensor]) -> torch.Tensor:
        return self._post[group](torch.cat([raw[id(t)] for t in self.groups[group]], dim=1))

    def compute_group(self, group: str) -> torch.Tensor:
        """The flat observation of ``group`` ``(N, D)``."""
        return self._group(group, self._raw_terms([group]))

    def compute(self) -> dict[str, torch.Tensor]:
        """Every group's observation (each term evaluated once, even when groups share it)."""
        raw = self._raw_terms()
        return {g: self._group(g, raw) for g in self.groups}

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
