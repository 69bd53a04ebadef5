"""Classical estimators of the good amplitude ``a = mean_i p_i`` (eq:good_amplitude).

They are the baselines of thm:complexity Part 1.  Each has ``estimate(problem, seed) -> AmplitudeResult``;
one sample of ``p_i`` (one evaluation of V) counts as one oracle query (see :mod:`.results`), so
``cost.oracle_queries == cost.potential_evaluations``.  Randomness comes only from the generator
or seed passed in.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.stats import qmc

from qfp_circuits.estimators.results import AmplitudeResult, Cost
from qfp_circuits.physics.problem import FPProblem
from qfp_circuits.rng import as_generator
from statevector.memory import SMALL_BYTES, check_allocation, format_count

__all__ = ["AdaptiveQuadrature", "ExactSum", "MonteCarlo", "QuasiMonteCarlo", "Quadrature",
           "MC_SAMPLE_BYTES", "QMC_OVERHEAD", "QMC_POINT_BYTES", "monte_carlo_peak", "quasi_monte_carlo_peak"]

_Z95 = float(stats.norm.ppf(0.975))
MC_SAMPLE_BYTES = 16
"""Bytes per sample of ``MonteCarlo.estimate``: the drawn indices and the drawn p_i (8 each; the sample
standard deviation reuses one temporary in place). Measured 16.0 at 2^18 and 2^20 samples."""
QMC_POINT_BYTES = (24, 16)
"""Bytes per Sobol point of ``QuasiMonteCarlo.estimate``, per dimension and besides: a bound on the points,
``u * N1``, its floor, the int64 grid index, the flat index and the drawn p_i (measured 32, 48 and 72
bytes per point in 1, 2 and 3 dimensions)."""
QMC_OVERHEAD = 4 << 20
"""Fixed allowance of a QuasiMonteCarlo estimate (scipy's Sobol engine: 3.7 MB measured on a first call)."""


def monte_carlo_peak(samples: int) -> int:
    """Peak bytes of ``MonteCarlo(samples).estimate`` (1 MiB for the rest)."""
    return MC_SAMPLE_BYTES * int(samples) + SMALL_BYTES


def quasi_monte_carlo_peak(samples: int, dim: int) -> int:
    """Peak bytes of one replicate of ``QuasiMonteCarlo(samples).estimate`` in ``dim`` dimensions: the
    Sobol draw is a power of 2, so ``2^ceil(log2 samples)`` points."""
    points = 1 << max(0, math.ceil(math.log2(samples)))
    per_dim, fixed = QMC_POINT_BYTES
    return points * (per_dim * dim + fixed) + QMC_OVERHEAD


def _check_count(name: str, value, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")


def _classical_cost(evaluations: int) -> Cost:
    return Cost(oracle_queries=evaluations, grover_applications=0, shots=0, potential_evaluations=evaluations)


def _flat_index(grid_index: np.ndarray, n1: int) -> np.ndarray:
    """``sum_k i_k N1^k`` for ``grid_index`` of shape (..., d): dimension 0 least significant."""
    weights = n1 ** np.arange(grid_index.shape[-1])
    return grid_index @ weights


@dataclass(frozen=True)
class MonteCarlo:
    """Theorem 1 Part 1: the mean of p over ``samples`` i.i.d. uniform grid indices.

    The confidence interval is the 95 % CLT interval ``mean +- 1.96 s/sqrt(k)`` (s: sample
    standard deviation), unclipped; it needs ``samples >= 2``.
    """

    samples: int
    """k: number of i.i.d. samples of p_i."""

    def __post_init__(self):
        _check_count("samples", self.samples, 1)

    def estimate(self, problem: FPProblem, seed: np.random.Generator | int) -> AmplitudeResult:
        check_allocation(monte_carlo_peak(self.samples), f"MonteCarlo({format_count(self.samples)}).estimate")
        gen = as_generator(seed)
        draws = problem.p[gen.integers(0, problem.N, size=self.samples)]
        mean = float(draws.mean())
        ci = None
        if self.samples >= 2:
            half = _Z95 * float(draws.std(ddof=1)) / math.sqrt(self.samples)
            ci = (mean - half, mean + half)
        return AmplitudeResult("monte_carlo", mean, ci, _classical_cost(self.samples),
                               problem.log_Z_from_amplitude(mean), {"samples": self.samples})


@dataclass(frozen=True)
class QuasiMonteCarlo:
    """Scrambled Sobol points on the unit box, mapped to grid index ``floor(u N1)`` per dimension.

    Each grid index gets a cell of equal volume, so a scrambled point set gives an unbiased
    estimate of a.  When ``samples`` is not a power of 2, ``random_base2(ceil(log2 samples))`` is
    drawn and truncated to the first ``samples`` points (this loses part of the balance property).
    With ``replicates >= 2`` independent scrambles are run; the estimate is their mean and the
    95 % interval uses Student's t over the replicate means.  Cost counts all evaluations.
    """

    samples: int
    """Sobol points per replicate."""
    scrambled: bool = True
    """Owen scrambling (needed for unbiasedness and for replicates)."""
    replicates: int = 1
    """Independent scrambles; >= 2 gives a confidence interval."""

    def __post_init__(self):
        _check_count("samples", self.samples, 1)
        _check_count("replicates", self.replicates, 1)
        if self.samples > 2**30:
            raise ValueError(f"samples must be <= 2**30 (Sobol limit), got {self.samples}")
        if not self.scrambled and self.replicates > 1:
            raise ValueError(f"replicates={self.replicates} needs scrambled=True: unscrambled Sobol points "
                             "are deterministic, so replicates would be identical")

    def estimate(self, problem: FPProblem, seed: np.random.Generator | int) -> AmplitudeResult:
        check_allocation(quasi_monte_carlo_peak(self.samples, problem.dim),
                         f"QuasiMonteCarlo({format_count(self.samples)}).estimate in {problem.dim} dims")
        gen = as_generator(seed)
        n1 = 2**problem.num_index_qubits
        exponent = max(0, math.ceil(math.log2(self.samples)))
        means = []
        for sub_seed in gen.integers(0, 2**63, size=self.replicates):
            sobol = qmc.Sobol(problem.dim, scramble=self.scrambled, rng=np.random.default_rng(int(sub_seed)))
            u = sobol.random_base2(exponent)[: self.samples]
            grid_index = np.minimum(np.floor(u * n1).astype(np.int64), n1 - 1)
            means.append(float(problem.p[_flat_index(grid_index, n1)].mean()))
        mean = float(np.mean(means))
        ci = None
        if self.replicates >= 2:
            t = float(stats.t.ppf(0.975, self.replicates - 1))
            half = t * float(np.std(means, ddof=1)) / math.sqrt(self.replicates)
            ci = (mean - half, mean + half)
        evaluations = self.samples * self.replicates
        return AmplitudeResult("quasi_monte_carlo", mean, ci, _classical_cost(evaluations),
                               problem.log_Z_from_amplitude(mean),
                               {"samples": self.samples, "replicates": self.replicates,
                                "replicate_means": tuple(means)})


def _index_space_weights(nodes: np.ndarray, n1: int) -> np.ndarray:
    """Trapezoid weights in index space plus the Euler--Maclaurin end term 1/2: sum = N1."""
    gaps = np.diff(nodes.astype(float))
    w = np.zeros(len(nodes))
    w[:-1] += gaps / 2
    w[1:] += gaps / 2
    w[[0, -1]] += 0.5
    assert math.isclose(w.sum(), n1)
    return w


@dataclass(frozen=True)
class Quadrature:
    """Deterministic sub-grid sum of p.

    The nodes are ``round(linspace(0, N1-1, points))`` grid indices per dimension (equally spaced
    up to rounding; ``N1 - 1`` is odd).  Weights are trapezoid weights in index space plus 1/2 at
    each end node (the Euler--Maclaurin end correction of ``sum_i p_i ~ integral + (p_0 + p_last)/2``),
    so they sum to N1 and ``points == N1`` reproduces the exact sum.  Tensor product in d dims.
    """

    points: int
    """Nodes per dimension, 2 <= points <= N1."""

    def __post_init__(self):
        _check_count("points", self.points, 2)

    def estimate(self, problem: FPProblem, seed=None) -> AmplitudeResult:
        """``seed`` is accepted for a uniform interface and ignored (deterministic)."""
        n1 = 2**problem.num_index_qubits
        if self.points > n1:
            raise ValueError(
                f"points must be <= N1 = 2**{problem.num_index_qubits} = {n1}, got {self.points}")
        nodes = np.round(np.linspace(0, n1 - 1, self.points)).astype(np.int64)
        w1 = _index_space_weights(nodes, n1) / n1
        grids = np.meshgrid(*([nodes] * problem.dim), indexing="ij")
        grid_index = np.stack([g.ravel() for g in grids], axis=-1)
        weights = np.ones(len(grid_index))
        for k in range(problem.dim):
            weights *= w1[np.searchsorted(nodes, grid_index[:, k])]
        # weights >= 0 sum to 1 and p <= 1, so est <= 1 up to rounding, which min() removes
        est = min(float(weights @ problem.p[_flat_index(grid_index, n1)]), 1.0)
        evaluations = self.points**problem.dim
        return AmplitudeResult("quadrature", est, None, _classical_cost(evaluations),
                               problem.log_Z_from_amplitude(est), {"points": self.points})


@dataclass(frozen=True)
class AdaptiveQuadrature:
    """:class:`Quadrature` sized by its own error estimate, with no knowledge of ``a``.

    Level j = 1, 2, ... uses ``min(2^j + 1, N1)`` nodes per dimension; it stops at the first level
    whose estimate differs from the previous level's by at most ``eps`` (the usual a-posteriori
    estimate of a refinement sequence), or at ``N1`` nodes (the exact sum). The cost is every distinct
    grid point evaluated over all levels (points shared between levels are evaluated once).
    """

    eps: float
    """Target additive precision in a, in (0, 1)."""

    def __post_init__(self):
        if isinstance(self.eps, bool) or not isinstance(self.eps, numbers.Real) or not 0 < self.eps < 1:
            raise ValueError(f"eps must be a number in (0, 1), got {self.eps!r}")

    def estimate(self, problem: FPProblem, seed=None) -> AmplitudeResult:
        """``seed`` is accepted for a uniform interface and ignored (deterministic)."""
        n1 = 2**problem.num_index_qubits
        seen: set[int] = set()
        previous, j = None, 1
        while True:
            points = min(2**j + 1, n1)
            est = Quadrature(points).estimate(problem).estimate
            nodes = np.round(np.linspace(0, n1 - 1, points)).astype(np.int64)
            grids = np.meshgrid(*([nodes] * problem.dim), indexing="ij")
            seen.update(_flat_index(np.stack([g.ravel() for g in grids], axis=-1), n1).tolist())
            if points == n1 or (previous is not None and abs(est - previous) <= self.eps):
                break
            previous, j = est, j + 1
        return AmplitudeResult("quadrature_adaptive", est, None, _classical_cost(len(seen)),
                               problem.log_Z_from_amplitude(est), {"points": points, "levels": j})


@dataclass(frozen=True)
class ExactSum:
    """All N grid points: the exact ``a = mean(p)``."""

    def estimate(self, problem: FPProblem, seed=None) -> AmplitudeResult:
        """``seed`` is accepted for a uniform interface and ignored (deterministic)."""
        est = float(problem.p.mean())
        return AmplitudeResult("exact_sum", est, None, _classical_cost(problem.N),
                               problem.log_Z_from_amplitude(est), {})
