"""Canonical QAE (Brassard, Hoyer, Mosca, Tapp 2000, Theorem 12): phase estimation on Q."""

from __future__ import annotations

import math

import numpy as np

from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.circuits.qpe import check_eval_qubits
from qfp_circuits.estimators.engines import Engine, check_engine
from qfp_circuits.estimators.results import AmplitudeResult, Cost
from qfp_circuits.physics.problem import FPProblem
from qfp_circuits.rng import as_generator
from qfp_circuits.theory import bhmt_error_bound, grid_estimate, median_confidence, mle_canonical
from statevector import QuantumCircuit
from statevector.limits import check_shots

__all__ = ["CanonicalQAE"]


def _check_shots(shots):
    return None if shots is None else check_shots(shots, "shots (or None)")


class CanonicalQAE:
    """Canonical QAE with ``m`` evaluation qubits (M = 2^m).

    ``estimate`` reads the evaluation register: with ``shots`` it samples that many outcomes from the
    simulated distribution (seeded) and reports the grid estimate sin^2(pi y/M) of the most frequent y
    (``refine="grid"``) or the maximum-likelihood refinement over the closed-form likelihood
    (``refine="mle"``), or, with an odd number of shots R, the median of the R one-shot grid estimates
    (``refine="median"``: R independent runs of BHMT, the median trick that boosts the 8/pi^2 of one
    run to ``median_confidence(R)``, e.g. 0.972 for R = 7); with ``shots=None`` it uses the most likely
    outcome of the exact distribution
    (one circuit run is charged, and the refinement uses that one outcome only).
    ``engine`` runs the circuit (default a new :class:`~qfp_circuits.estimators.engines.CircuitEngine`);
    an :class:`~qfp_circuits.estimators.engines.AnalyticEngine` draws the same statistics from the
    closed-form distribution (the queries charged are those the circuit uses: 1 + 2 (2^m - 1) A's per shot).

    The confidence interval is the BHMT interval a_est +- (2 pi sqrt(a(1-a))/M + pi^2/M^2), which holds
    with probability >= 8/pi^2 per shot (thm:complexity Part 2), and >= ``median_confidence(R)`` for
    the median of R shots (if more than half of the runs are within the bound, so is their median);
    ``details["confidence_level"]`` states which.
    """

    def __init__(self, m: int, shots: int | None = None, refine: str = "grid", engine: Engine | None = None):
        self.m = check_eval_qubits(m)
        self.shots = _check_shots(shots)
        if refine not in ("grid", "mle", "median"):
            raise ValueError(f"refine must be 'grid', 'mle' or 'median', got {refine!r}")
        if refine == "median" and (self.shots is None or self.shots % 2 == 0):
            raise ValueError(f"refine='median' needs an odd number of shots, got shots={shots!r}")
        self.refine = refine
        self.engine = check_engine(engine)

    @property
    def name(self) -> str:
        return f"canonical(m={self.m})"

    def construct_circuit(self, problem: FPProblem, measurement: bool = False) -> QuantumCircuit:
        """The canonical-QAE circuit this estimator runs on ``problem``'s A and Q (qiskit-algorithms'
        ``construct_circuit``); with ``measurement`` the evaluation register is measured, and
        ``statevector.Sampler`` run on it with the same seed draws exactly the counts that
        :meth:`estimate` uses."""
        return AmplitudeCircuits(problem).qpe_circuit(self.m, measurement=measurement)

    def distribution(self, problem: FPProblem) -> tuple[np.ndarray, int, int]:
        """(P(y) for y = 0..M-1, oracle queries per run, Grover applications per run)."""
        return self.engine.qpe_distribution(problem, self.m)

    def estimate(self, problem: FPProblem, seed=None) -> AmplitudeResult:
        return self.estimate_from_distribution(problem, *self.distribution(problem), seed=seed)

    def estimate_from_distribution(self, problem: FPProblem, probs: np.ndarray, n_a: int, n_q: int,
                                   seed=None) -> AmplitudeResult:
        """Read out (sample) an outcome distribution already simulated for this problem, charging
        ``n_a`` / ``n_q`` queries per run: lets a caller re-sample one simulated circuit."""
        M = 2 ** self.m
        if self.shots is None:
            counts = None
            y_best = int(np.argmax(probs))
            runs = 1
        else:
            p = np.clip(probs, 0.0, None)
            counts = as_generator(seed).multinomial(self.shots, p / p.sum())
            y_best = int(np.argmax(counts))
            runs = self.shots
        a_grid = float(grid_estimate(y_best, self.m))
        # exact mode refines one observation of the mode (never the full distribution: that would
        # return the true amplitude at the cost of one run, the "exact mode" trap)
        a_mle = float(mle_canonical(counts if counts is not None else {y_best: 1}, self.m))
        a_hat = a_mle if self.refine == "mle" else a_grid
        level = 8 / math.pi ** 2
        if self.refine == "median":
            ys = np.repeat(np.arange(M), counts)  # the R outcomes; sin^2(pi y/M) is monotone in min(y, M-y)
            a_hat = float(np.median(grid_estimate(ys, self.m)))
            level = median_confidence(self.shots)
        half = bhmt_error_bound(a_hat, M)
        return AmplitudeResult(
            method="canonical",
            estimate=a_hat,
            confidence_interval=(max(0.0, a_hat - half), min(1.0, a_hat + half)),
            cost=Cost(oracle_queries=runs * n_a, grover_applications=runs * n_q,
                      shots=0 if self.shots is None else self.shots, potential_evaluations=0),
            log_Z_estimate=problem.log_Z_from_amplitude(a_hat),
            details={"m": self.m, "y": y_best, "grid_estimate": a_grid, "mle_estimate": a_mle,
                     "engine": self.engine.name, "exact_distribution": self.shots is None,
                     "confidence_level": level},
        )
