"""Closed forms and bounds for canonical quantum amplitude estimation (thm:complexity, Part 2).

References: G. Brassard, P. Hoyer, M. Mosca, A. Tapp, "Quantum amplitude amplification and
estimation", Contemp. Math. 305 (2002), arXiv:quant-ph/0005055 (2000) -- "BHMT" below; the
outcome distribution has the form of ``qiskit_algorithms.amplitude_estimators.ae_utils.pdf_a``.

Conventions: ``a = sin^2(theta)`` with ``theta`` in [0, pi/2] (eq:good_amplitude); the Grover
operator Q has eigenvalues ``exp(+-2i theta)``, i.e. eigenphases ``+-theta/pi`` in units of one
turn, and ``A|0>`` is an equal-weight superposition of the two eigenvectors.  QPE with an
``m``-qubit evaluation register (``M = 2**m``) therefore reads ``y`` near ``M theta/pi`` or
``M (1 - theta/pi)``, and both map to the estimate ``sin^2(pi y / M)``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np
from scipy.optimize import minimize_scalar

__all__ = [
    "bhmt_error_bound", "estimate_distribution", "fejer_kernel", "grid_estimate", "heisenberg_limit",
    "depolarized_good_probability", "mc_standard_error", "median_confidence", "median_repetitions",
    "mle_canonical", "mle_depolarized",
    "qae_outcome_distribution", "success_probability_lower_bound", "theta_from_amplitude",
]

_LOG_FLOOR = 1e-300  # probabilities below this are floored inside log-likelihoods


def _check_a(a: float) -> float:
    if not (isinstance(a, numbers.Real) and 0.0 <= a <= 1.0):
        raise ValueError(f"amplitude a must be a number in [0, 1], got {a!r}")
    return float(a)


def _check_m(m: int) -> int:
    if isinstance(m, bool) or not isinstance(m, numbers.Integral) or not 1 <= m <= 24:
        raise ValueError(f"number of evaluation qubits m must be an int in [1, 24], got {m!r}")
    return int(m)


def theta_from_amplitude(a: float) -> float:
    """``theta = arcsin(sqrt(a))`` in [0, pi/2] (eq:good_amplitude)."""
    return math.asin(math.sqrt(_check_a(a)))


def fejer_kernel(delta: np.ndarray, M: int) -> np.ndarray:
    """``F(delta) = sin^2(M pi delta) / (M^2 sin^2(pi delta))``, with ``F = 1`` at integer delta.

    F is 1-periodic, so delta is first reduced to [-1/2, 1/2]; near 0 the Taylor form
    ``1 - (M^2 - 1) (pi delta)^2 / 3`` is used, so there is no 0/0.
    """
    d = np.asarray(delta, dtype=float)
    d = d - np.round(d)
    small = np.abs(d) < 1e-8
    safe = np.where(small, 0.5, d)
    full = np.sin(M * np.pi * safe) ** 2 / (M**2 * np.sin(np.pi * safe) ** 2)
    return np.where(small, 1.0 - (M**2 - 1) * (np.pi * d) ** 2 / 3.0, full)


def qae_outcome_distribution(a: float, m: int) -> np.ndarray:
    """``P(y)``, y = 0..2^m - 1, for the evaluation register of canonical QAE (BHMT Sec. 4).

    ``P(y) = [F(y/M - theta/pi) + F(y/M + theta/pi)] / 2`` with the Fejer kernel F above.
    """
    M = 2 ** _check_m(m)
    omega = theta_from_amplitude(a) / math.pi
    y = np.arange(M) / M
    return 0.5 * (fejer_kernel(y - omega, M) + fejer_kernel(y + omega, M))


def grid_estimate(y: int | np.ndarray, m: int) -> np.ndarray | float:
    """Estimate ``sin^2(pi y / 2^m)`` of a from outcome ``y``."""
    M = 2 ** _check_m(m)
    out = np.sin(np.pi * np.asarray(y) / M) ** 2
    return float(out) if out.ndim == 0 else out


def estimate_distribution(a: float, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Distinct estimates ``sin^2(pi j / M)``, j = 0..M/2, and their probabilities (y and M - y merged)."""
    probs = qae_outcome_distribution(a, m)
    M = len(probs)
    j = np.arange(M // 2 + 1)
    merged = probs[j].copy()
    merged[1 : M // 2] += probs[M - j[1 : M // 2]]
    return grid_estimate(j, m), merged


def bhmt_error_bound(a: float, M: int) -> float:
    """BHMT Theorem 12 with k = 1: ``|a_hat - a| <= 2 pi sqrt(a(1-a))/M + pi^2/M^2`` w.p. >= 8/pi^2."""
    a = _check_a(a)
    if isinstance(M, bool) or not isinstance(M, numbers.Integral) or M < 1:
        raise ValueError(f"number of Grover applications M must be an int >= 1, got {M!r}")
    return 2 * math.pi * math.sqrt(a * (1 - a)) / M + math.pi**2 / M**2


def success_probability_lower_bound() -> float:
    """``8/pi^2``: the success probability in BHMT Theorem 12 and thm:complexity."""
    return 8 / math.pi**2


def median_confidence(repetitions: int, p: float | None = None) -> float:
    """``P[Binomial(R, p) >= (R + 1) / 2]``: the probability that the median of R (odd) independent
    estimates, each within a bound with probability >= p (default 8/pi^2), is within it too (the
    median trick of Jerrum, Valiant & Vazirani 1986, as used to boost BHMT's 8/pi^2)."""
    if isinstance(repetitions, bool) or not isinstance(repetitions, numbers.Integral) or repetitions < 1 \
            or repetitions % 2 == 0:
        raise ValueError(f"repetitions must be an odd int >= 1, got {repetitions!r}")
    p = success_probability_lower_bound() if p is None else float(p)
    if not 0 < p < 1:
        raise ValueError(f"p must be in (0, 1), got {p!r}")
    R = int(repetitions)
    return float(sum(math.comb(R, k) * p**k * (1 - p) ** (R - k) for k in range((R + 1) // 2, R + 1)))


def median_repetitions(confidence: float, p: float | None = None) -> int:
    """The smallest odd R whose median of R estimates holds with probability >= ``confidence``
    (:func:`median_confidence`); 0.95 with BHMT's 8/pi^2 needs R = 7 (0.9724; R = 5 gives 0.9499)."""
    if not (isinstance(confidence, numbers.Real) and 0 < confidence < 1):
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    for R in range(1, 10_001, 2):
        if median_confidence(R, p) >= confidence:
            return R
    raise ValueError(f"confidence {confidence!r} needs more than 10,000 repetitions at p={p!r}")


def heisenberg_limit(a: float, n_queries: int) -> float:
    """Heisenberg-scaling error ``pi sqrt(a(1-a)) / n_queries`` (leading term of BHMT Thm 12)."""
    a = _check_a(a)
    if isinstance(n_queries, bool) or not isinstance(n_queries, numbers.Integral) or n_queries < 1:
        raise ValueError(f"n_queries must be an int >= 1, got {n_queries!r}")
    return math.pi * math.sqrt(a * (1 - a)) / n_queries


def mc_standard_error(p_values_variance: float, k: int) -> float:
    """Standard error ``sqrt(Var(p)/k)`` of the k-sample mean (thm:complexity, Part 1)."""
    if not (isinstance(p_values_variance, numbers.Real) and p_values_variance >= 0):
        raise ValueError(f"variance must be a number >= 0, got {p_values_variance!r}")
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1:
        raise ValueError(f"sample count k must be an int >= 1, got {k!r}")
    return math.sqrt(p_values_variance / k)


def _counts_array(counts, m: int) -> np.ndarray:
    M = 2**m
    if isinstance(counts, Mapping):
        arr = np.zeros(M, dtype=np.int64)
        for y, c in counts.items():
            if isinstance(y, bool) or not isinstance(y, numbers.Integral) or not 0 <= y < M:
                raise ValueError(f"outcome {y!r} is not an integer in [0, {M})")
            arr[int(y)] += c
    else:
        arr = np.asarray(counts)
        if arr.shape != (M,):
            raise ValueError(f"counts must have length 2**m = {M}, got shape {arr.shape}")
    if not np.issubdtype(arr.dtype, np.integer) or (arr < 0).any() or arr.sum() == 0:
        raise ValueError(f"counts must be non-negative integers with a positive total, got {counts!r}")
    return arr


def _log_likelihood(thetas: np.ndarray, ys: np.ndarray, cs: np.ndarray, M: int) -> np.ndarray:
    omega = np.asarray(thetas, dtype=float)[..., None] / math.pi
    probs = 0.5 * (fejer_kernel(ys / M - omega, M) + fejer_kernel(ys / M + omega, M))
    return (cs * np.log(np.maximum(probs, _LOG_FLOOR))).sum(axis=-1)


def mle_canonical(counts, m: int) -> float:
    """Maximum-likelihood estimate of a from canonical-QAE outcome counts (closed-form likelihood).

    ``counts`` is a dict ``{y: count}`` or an array of length 2^m.  The log-likelihood
    ``sum_y c_y log P(y; theta)`` is maximised over theta in [0, pi/2] in three steps: (1) the best
    of the grid points ``theta_j = pi j / M``; (2) a dense search (257 points) over the two grid
    cells around it; (3) ``scipy.optimize.minimize_scalar`` (bounded) between the dense points
    neighbouring the dense optimum.  Returns ``sin^2(theta_hat)``.  Probabilities are floored at
    1e-300 inside the logarithm.
    """
    m = _check_m(m)
    M = 2**m
    arr = _counts_array(counts, m)
    ys = np.flatnonzero(arr).astype(float)
    cs = arr[arr > 0].astype(float)
    grid = math.pi * np.arange(M // 2 + 1) / M
    best = int(np.argmax(_log_likelihood(grid, ys, cs, M)))
    dense = np.linspace(grid[max(best - 1, 0)], grid[min(best + 1, M // 2)], 257)
    dense_ll = _log_likelihood(dense, ys, cs, M)
    i = int(np.argmax(dense_ll))
    lo, hi = dense[max(i - 1, 0)], dense[min(i + 1, len(dense) - 1)]
    res = minimize_scalar(lambda t: -float(_log_likelihood(np.array(t), ys, cs, M)),
                          bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    theta = float(res.x) if -res.fun >= dense_ll[i] else float(dense[i])
    return math.sin(theta) ** 2


def depolarized_good_probability(a: float, k, lam: float) -> np.ndarray | float:
    """P(good) of ``Q^k A|0>`` under global depolarising noise of rate ``lam`` per Grover operator
    (Tanaka et al. 2021, "Amplitude estimation via maximum likelihood on noisy quantum computer",
    Quantum Inf. Process. 20:293): ``e^{-lam k} sin^2((2k+1) theta) + (1 - e^{-lam k}) / 2``."""
    theta = theta_from_amplitude(a)
    if not (isinstance(lam, numbers.Real) and math.isfinite(lam) and lam >= 0):
        raise ValueError(f"depolarising rate lam must be a finite number >= 0, got {lam!r}")
    k = np.asarray(k, dtype=float)
    f = np.exp(-lam * k)
    out = f * np.sin((2 * k + 1) * theta) ** 2 + (1 - f) / 2
    return float(out) if out.ndim == 0 else out


def _depolarized_log_likelihood(theta, f, powers, ones, shots) -> np.ndarray:
    """sum_k h_k log P_k + (N_k - h_k) log(1 - P_k), P_k = f^k (sin^2((2k+1) theta) - 1/2) + 1/2,
    broadcast over theta[..., None, None] and f[..., None]."""
    k = np.asarray(powers, dtype=float)
    s = np.sin(np.multiply.outer(np.asarray(theta, float), 2 * k + 1)) ** 2  # (..., K)
    fk = np.power.outer(np.asarray(f, float), k)  # (F, K)
    P = np.clip(fk * (s[..., None, :] - 0.5) + 0.5, _LOG_FLOOR, 1 - 1e-16)
    h, n = np.asarray(ones, float), np.asarray(shots, float)
    return np.sum(h * np.log(P) + (n - h) * np.log1p(-P), axis=-1)


def mle_depolarized(powers, ones, shots, grid: int | None = None) -> tuple[float, float]:
    """Maximum-likelihood ``(a, lam)`` from ``ones[j]`` good outcomes in ``shots[j]`` runs of
    ``Q^{powers[j]} A|0>`` under the global-depolarising model of :func:`depolarized_good_probability`
    (Tanaka et al. 2021): the amplitude and the decay are fitted together, so a decaying contrast is
    not read as a smaller amplitude.

    The likelihood is maximised over theta in [0, pi/2] and the per-Q fidelity f = e^{-lam} in (0, 1]
    on a grid (theta spacing fine enough for the largest power: ``grid`` points, default
    ``16 (2 k_max + 1)``, i.e. 32 per period of the most oscillating term, at least 2049; 32 values of
    f), then refined with Nelder-Mead from the best
    grid point. A schedule of only k = 0 carries no information on lam: it returns lam = 0.
    """
    powers = np.asarray(powers)
    ones, shots = np.asarray(ones, float), np.asarray(shots, float)
    if powers.ndim != 1 or powers.size == 0 or ones.shape != powers.shape or shots.shape != powers.shape:
        raise ValueError(f"powers, ones and shots must be 1-D of one length, got shapes {powers.shape}, "
                         f"{ones.shape}, {shots.shape}")
    if np.any(powers < 0) or np.any(shots < 1) or np.any(ones < 0) or np.any(ones > shots):
        raise ValueError("need powers >= 0, shots >= 1 and 0 <= ones <= shots")
    kmax = int(powers.max())
    n_theta = grid if grid is not None else max(2049, 16 * (2 * kmax + 1))
    thetas = np.linspace(0.0, math.pi / 2, n_theta)
    fs = np.linspace(0.0, 1.0, 33)[1:] if kmax > 0 else np.array([1.0])
    best_ll, best = -np.inf, (0.0, 1.0)
    for chunk in np.array_split(thetas, max(1, n_theta * fs.size * powers.size // 4_000_000)):
        ll = _depolarized_log_likelihood(chunk, fs, powers, ones, shots)
        i, j = np.unravel_index(int(np.argmax(ll)), ll.shape)
        if ll[i, j] > best_ll:
            best_ll, best = float(ll[i, j]), (float(chunk[i]), float(fs[j]))
    if kmax == 0:
        return math.sin(best[0]) ** 2, 0.0
    from scipy.optimize import minimize

    def neg(x):
        th, f = x
        if not (0 <= th <= math.pi / 2 and 0 < f <= 1):
            return np.inf
        return -float(_depolarized_log_likelihood(np.array(th), np.array([f]), powers, ones, shots)[0])

    res = minimize(neg, np.array(best), method="Nelder-Mead",
                   options={"xatol": 1e-12, "fatol": 1e-12, "maxiter": 4000})
    th, f = (res.x if res.fun <= -best_ll else best)
    return math.sin(th) ** 2, -math.log(f)
