"""Distances between probability mass vectors on the grid (masses sum to 1, not densities)."""

from __future__ import annotations

import numpy as np

__all__ = ["kl_divergence", "mse", "total_variation"]


def _masses(p, q, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    if p.shape != q.shape or p.ndim != 1:
        raise ValueError(f"expected two 1-D mass vectors of equal length, got shapes {p.shape} and {q.shape}")
    for name, v in (("p", p), ("q", q)):
        if not np.isfinite(v).all() or (v < 0).any() or abs(v.sum() - 1.0) > tol:
            raise ValueError(f"{name} must be finite, non-negative and sum to 1 (within {tol}), "
                             f"got min {v.min()} and sum {v.sum()}")
    return p, q


def total_variation(p, q) -> float:
    """``TV(p, q) = 1/2 sum_i |p_i - q_i|`` in [0, 1]."""
    p, q = _masses(p, q)
    return 0.5 * float(np.abs(p - q).sum())


def kl_divergence(p, q) -> float:
    """``KL(p || q) = sum_i p_i log(p_i / q_i)`` in nats; ``0 log 0 = 0``; ``inf`` if q_i = 0 < p_i."""
    p, q = _masses(p, q)
    support = p > 0
    if (q[support] == 0).any():
        return float("inf")
    return float(np.sum(p[support] * (np.log(p[support]) - np.log(q[support]))))


def mse(p, q) -> float:
    """Mean squared difference ``mean_i (p_i - q_i)^2`` (no normalisation check beyond shapes)."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    if p.shape != q.shape:
        raise ValueError(f"expected arrays of equal shape, got {p.shape} and {q.shape}")
    return float(np.mean((p - q) ** 2))
