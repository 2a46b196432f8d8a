"""Batched cross-entropy method: one search per design, all candidates of all designs in one simulation."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch


@dataclass
class CemResult:
    """Best parameters ``(D, P)`` and scores ``(D,)`` of each design, and the best score per iteration ``(I, D)``."""

    best_params: torch.Tensor
    best_score: torch.Tensor
    history: torch.Tensor


def cross_entropy_search(
    evaluate: Callable[[torch.Tensor], torch.Tensor],
    designs: int,
    dim: int,
    population: int,
    iterations: int,
    elites: int,
    init_std: float = 0.6,
    min_std: float = 0.03,
    seed: int = 0,
    device: str | torch.device = "cpu",
    log: Callable[[int, torch.Tensor], None] | None = None,
    init_mean: torch.Tensor | None = None,
) -> CemResult:
    """Maximise ``evaluate(params (D * population, dim)) -> scores (D * population,)`` over ``[-1, 1]^dim``.

    Each design keeps its own Gaussian (mean ``init_mean (D, dim)`` or 0, ``init_std`` at first: a
    search can go on from an earlier one's best), refitted to its ``elites`` best
    candidates every iteration; the best candidate ever seen is kept (candidate 0 of each design
    re-evaluates it, so a noisy score cannot be kept by luck).
    """
    gen = torch.Generator(device=device).manual_seed(seed)
    mean = torch.zeros(designs, dim, device=device) if init_mean is None else init_mean.to(device).clone()
    std = torch.full((designs, dim), init_std, device=device)
    best_params = torch.zeros(designs, dim, device=device)
    best_score = torch.full((designs,), -torch.inf, device=device)
    history = []
    for it in range(iterations):
        noise = torch.randn(designs, population, dim, generator=gen, device=device)
        cand = (mean.unsqueeze(1) + std.unsqueeze(1) * noise).clamp(-1.0, 1.0)
        if it > 0:
            cand[:, 0] = best_params
        elif init_mean is not None:
            cand[:, 0] = mean.clamp(-1.0, 1.0)
        scores = evaluate(cand.reshape(-1, dim)).reshape(designs, population)
        top = scores.topk(elites, dim=1)
        elite = torch.gather(cand, 1, top.indices.unsqueeze(-1).expand(-1, -1, dim))
        mean = elite.mean(1)
        std = elite.std(1).clamp(min=min_std)
        better = top.values[:, 0] >= best_score if it > 0 else torch.ones_like(best_score, dtype=torch.bool)
        best_params = torch.where(better.unsqueeze(1), elite[:, 0], best_params)
        best_score = torch.where(better, top.values[:, 0], best_score)
        history.append(best_score.clone())
        if log is not None:
            log(it, best_score)
    return CemResult(best_params, best_score, torch.stack(history))
