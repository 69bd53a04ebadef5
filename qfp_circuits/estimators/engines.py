"""Where a QAE estimator's outcome statistics come from: simulated circuits, or the closed forms.

Shared by the estimators so that "simulate the circuit for this problem once, re-sample its shots"
lives in one place, and so that several estimators can share one
:class:`~qfp_circuits.circuits.execution.AmplitudeCircuits` (each distinct circuit simulated once).
"""

from __future__ import annotations

import math

from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.physics.problem import FPProblem

__all__ = ["SOURCES", "StatisticsSource"]

SOURCES = ("circuit", "analytic")


class StatisticsSource:
    """``"circuit"``: run the gate-level circuits on the simulator (queries counted from them);
    ``"analytic"``: the closed-form probabilities, charged the queries the circuits would use."""

    def __init__(self, source: str = "circuit"):
        if source not in SOURCES:
            raise ValueError(f"source must be 'circuit' or 'analytic', got {source!r}")
        self.source = source
        self._circuits: AmplitudeCircuits | None = None

    def share(self, circuits: AmplitudeCircuits) -> None:
        """Use these circuits (built for one problem) instead of building new ones."""
        self._circuits = circuits

    def circuits(self, problem: FPProblem) -> AmplitudeCircuits:
        """The circuits of ``problem`` (the latest problem's are kept; others are rebuilt)."""
        if self._circuits is None or self._circuits.problem is not problem:
            self._circuits = AmplitudeCircuits(problem)
        return self._circuits

    def good_probability(self, problem: FPProblem, k: int) -> tuple[float, int, int]:
        """(P(ancilla = 1) after Q^k A|0>, A-queries per shot, Q-applications per shot)."""
        if self.source == "analytic":
            theta = math.asin(math.sqrt(problem.amplitude))
            return math.sin((2 * k + 1) * theta) ** 2, 2 * k + 1, k
        run = self.circuits(problem).good_state_run(k)
        return float(run.probabilities[1]), run.oracle_queries, run.grover_applications
