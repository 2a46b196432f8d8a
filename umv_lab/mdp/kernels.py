"""Reward kernels of the paper (Rewards section): exponential, squared exponential, squared."""

from __future__ import annotations

import torch


def _norm(error: torch.Tensor) -> torch.Tensor:
    return error.abs() if error.dim() == 1 else torch.linalg.vector_norm(error, dim=-1)


def exp_kernel(error: torch.Tensor, sigma: float = 1.0) -> torch.Tensor:
    """``exp(-||x - x_c|| / sigma^2)`` of an error ``(N,)`` or ``(N, D)``."""
    return torch.exp(-_norm(error) / sigma**2)


def sq_exp_kernel(error: torch.Tensor, sigma: float = 1.0) -> torch.Tensor:
    """``exp(-||x - x_c||^2 / sigma^2)``."""
    return torch.exp(-_norm(error).square() / sigma**2)


def squared(error: torch.Tensor) -> torch.Tensor:
    """``||x - x_c||^2``."""
    return _norm(error).square()
