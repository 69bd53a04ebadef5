"""Canonical QAE under gate noise: the simulated noisy circuit against the global-depolarising approximation.

For one noise spec, one problem and each m whose QPE circuit fits a density matrix
(:class:`~qfp_circuits.estimators.noisy.NoisyEngine`'s ``qpe_max_qubits``), the m-bit outcome
distribution of the noisy circuit (every transpiled gate followed by its error,
:func:`~qfp_circuits.estimators.noisy.noisy_qpe_distribution`) is compared with the approximation
``F P(y) + (1 - F) / 2^m`` the study uses where the circuit does not fit:

* ``tv``: the total-variation distance ``1/2 sum_y |P_sim(y) - P_approx(y)|``;
* per distribution, the error of the one-shot grid estimate ``sin^2(pi y / 2^m)`` of the amplitude a:
  its mean and its median over y (the median is what the study's median over seeded one-shot trials
  tends to), next to the noiseless distribution's median error at the same m;
* ``p_best_*``: the probability of the outcome nearest a, ``y`` and ``2^m - y`` together.
"""

from __future__ import annotations

import math

import numpy as np

from qfp_circuits.estimators.noisy import NoisyEngine, approximate_qpe_distribution
from qfp_circuits.theory import qae_outcome_distribution
from statevector.decompose import count_ops_transpiled

__all__ = ["QPE_COMPARE_COLUMNS", "compare_qpe", "error_median"]

QPE_COMPARE_COLUMNS = ("two_qubit_error", "m", "qubits", "cx", "u", "fidelity", "tv", "p_best_simulated",
                       "p_best_approx", "mean_error_simulated", "mean_error_approx", "median_error_simulated",
                       "median_error_approx", "median_error_noiseless")


def error_median(errors: np.ndarray, probs: np.ndarray) -> float:
    """The median of ``errors`` under the distribution ``probs`` (the smallest value with mass >= 1/2
    at or below it)."""
    order = np.argsort(errors, kind="stable")
    cum = np.cumsum(np.asarray(probs, float)[order])
    return float(errors[order][int(np.searchsorted(cum, 0.5 * cum[-1]))])


def compare_qpe(problem, engine: NoisyEngine, m_values, two_qubit_error: float | None = None) -> list[dict]:
    """One row per m in ``m_values`` whose circuit the engine simulates (:data:`QPE_COMPARE_COLUMNS`)."""
    a = problem.amplitude
    rows = []
    for m in sorted(set(int(v) for v in m_values)):
        if not engine.simulates_qpe(problem, m):
            continue
        sim = engine.qpe_distribution(problem, m)[0]
        circuits = engine.amplitude_circuits(problem)
        approx, f = approximate_qpe_distribution(problem, m, engine.noise_model, circuits)
        y = np.arange(2 ** m)
        errors = np.abs(np.sin(math.pi * y / 2 ** m) ** 2 - a)
        best = errors == errors.min()
        counts = count_ops_transpiled(circuits.qpe_circuit(m), ("cx", "u"))
        rows.append({
            "two_qubit_error": two_qubit_error, "m": m, "qubits": circuits.num_work_qubits + m,
            "cx": counts.get("cx", 0), "u": counts.get("u", 0), "fidelity": f,
            "tv": 0.5 * float(np.abs(sim - approx).sum()),
            "p_best_simulated": float(sim[best].sum()), "p_best_approx": float(approx[best].sum()),
            "mean_error_simulated": float(sim @ errors), "mean_error_approx": float(approx @ errors),
            "median_error_simulated": error_median(errors, sim),
            "median_error_approx": error_median(errors, approx),
            "median_error_noiseless": error_median(errors, qae_outcome_distribution(a, m)),
        })
    return rows
