"""The paper's temperature-annealed "QAE" (Algorithm 1, alg:qae), transcribed as written.

Algorithm 1 is a classical heuristic: inversion about the mean with clipping, accumulated over a
temperature schedule.  It is *not* amplitude estimation; it returns probability masses on the grid
(summing to 1), which we compare with the exact Boltzmann masses of eq:stationary.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from qfp_circuits.physics.divergence import kl_divergence, mse, total_variation
from qfp_circuits.physics.problem import FPProblem

__all__ = ["AnnealedResult", "MAX_INVERSIONS", "annealed_density", "annealed_knob_study", "annealed_qae",
           "run_annealed"]

MAX_INVERSIONS = 10**6
"""At most n_anneal * max(n_grover, 1) = 10^6 steps of Algorithm 1 per run (each one pass over the grid)."""


def _check_knobs(n_anneal, n_grover, beta_start_fraction) -> None:
    for name, value, minimum in (("n_anneal", n_anneal, 1), ("n_grover", n_grover, 0)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
            raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")
    if n_anneal * max(n_grover, 1) > MAX_INVERSIONS:
        raise ValueError(f"n_anneal * n_grover = {n_anneal} * {n_grover} exceeds {MAX_INVERSIONS:,}, the "
                         f"most steps of Algorithm 1 one run may take")
    if not (isinstance(beta_start_fraction, numbers.Real) and 0 < beta_start_fraction <= 1):
        raise ValueError(f"beta_start_fraction must be in (0, 1], got {beta_start_fraction!r}")


def annealed_qae(values, beta: float, n_anneal: int = 6, n_grover: int = 5,
                 beta_start_fraction: float = 0.3, shift: bool = True) -> np.ndarray:
    """Algorithm 1 applied to potential values ``V`` on the grid; returns masses (sum 1).

    Defaults are the paper's: schedule ``linspace(0.3 beta, beta, 6)`` and 5 inner iterations.
    ``V - min(V)`` is used in place of V (``shift=True``): it leaves ``a`` unchanged after
    normalisation and keeps ``exp(-beta V / 2)`` from overflowing. It changes only rounding: where an
    inversion ``2 mean(a) - a`` lands at zero in exact arithmetic, the shifted vector clips to exactly 0
    and the unshifted one (``shift=False``, the literal transcription) may keep a residue ~1e-34, so
    KL(exact || Algorithm 1) is inf with the shift and 54-55 nats without it on the paper's problem
    (the residues' last bits, so the figure moves with the CPU's exp; TV identical); neither is a
    property of the algorithm beyond "no mass in the wells". Raises ``FloatingPointError`` if clipping
    leaves an all-zero vector (the normalisation would divide by zero); for a non-negative, non-zero ``a``
    this cannot happen in exact arithmetic (it would need every ``a_i >= 2 mean(a)``), so the
    check guards only against floating-point surprises.
    """
    _check_knobs(n_anneal, n_grover, beta_start_fraction)
    if not (isinstance(beta, numbers.Real) and np.isfinite(beta) and beta > 0):
        raise ValueError(f"beta must be a finite number > 0, got {beta!r}")
    V = np.asarray(values, dtype=float)
    if V.ndim != 1 or V.size == 0 or not np.isfinite(V).all():
        raise ValueError(f"values must be a non-empty finite 1-D array, got shape {V.shape}")
    if shift:
        V = V - V.min()
    elif np.any(-beta * V / 2 > 700):
        raise ValueError("shift=False: exp(-beta V / 2) overflows float for this V; use shift=True")
    rho_acc = np.zeros_like(V)  # line 2
    for step, beta_i in enumerate(np.linspace(beta_start_fraction * beta, beta, n_anneal)):  # line 3
        a = np.exp(-beta_i * V / 2)  # line 4
        a = a / np.linalg.norm(a)
        for k in range(1, n_grover + 1):  # line 5
            a = 2 * a.mean() - a  # line 6: inversion about the mean
            a = np.maximum(a, 0)  # line 7
            norm = np.linalg.norm(a)
            if norm == 0:
                raise FloatingPointError(
                    f"Algorithm 1 line 7: clipping left an all-zero vector at annealing step {step} "
                    f"(beta_i={beta_i}), Grover iteration k={k}; cannot normalise")
            a = a / norm
        rho_acc = rho_acc + a**2  # line 9
    return rho_acc / rho_acc.sum()  # line 11


@dataclass(frozen=True)
class AnnealedResult:
    """Output of :func:`run_annealed`."""

    masses: np.ndarray
    """Probability masses on the grid (sum 1)."""
    grover_iterations: int
    """n_anneal * n_grover inversions about the mean."""
    potential_evaluations: int
    """N: V evaluated once per grid point (Algorithm 1 line 1)."""


def run_annealed(problem: FPProblem, n_anneal: int = 6, n_grover: int = 5,
                 beta_start_fraction: float = 0.3) -> AnnealedResult:
    """Algorithm 1 on ``problem``'s grid with ``beta = 1/D``."""
    masses = annealed_qae(problem.values, 1.0 / problem.D, n_anneal, n_grover, beta_start_fraction)
    return AnnealedResult(masses, n_anneal * n_grover, problem.N)


def annealed_density(problem: FPProblem, n_anneal: int = 6, n_grover: int = 5,
                     beta_start_fraction: float = 0.3) -> np.ndarray:
    """Algorithm 1 masses divided by ``h^d``: a density on the grid comparable with ``rho_exact``."""
    return run_annealed(problem, n_anneal, n_grover, beta_start_fraction).masses / problem.h**problem.dim


def annealed_knob_study(problem: FPProblem, n_grover_values, n_anneal_values) -> list[dict]:
    """TV, KL(exact || annealed), KL(annealed || exact) and MSE of masses for each knob pair."""
    for n_anneal in n_anneal_values:  # every pair is checked before the first one runs
        for n_grover in n_grover_values:
            _check_knobs(n_anneal, n_grover, 0.3)
    exact = problem.masses_exact
    rows = []
    for n_anneal in n_anneal_values:
        for n_grover in n_grover_values:
            masses = run_annealed(problem, n_anneal, n_grover).masses
            rows.append({
                "n_anneal": n_anneal, "n_grover": n_grover,
                "tv": total_variation(masses, exact),
                "kl_exact_to_annealed": kl_divergence(exact, masses),
                "kl_annealed_to_exact": kl_divergence(masses, exact),
                "mse": mse(masses, exact),
            })
    return rows
