"""Result dataclasses shared by the classical and quantum amplitude estimators.

Cost unit (thm:complexity): one *oracle query* is one application of ``A`` or ``A^dagger``
(eq:oracle) for quantum methods; for classical methods one sample of ``p_i`` (one evaluation of
``V``) counts as one oracle query, the unit of Theorem 1 Part 1.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from qfp_circuits.physics.problem import exp_or_none

__all__ = ["AmplitudeResult", "Cost", "exp_or_none"]  # exp_or_none re-exported from physics.problem




@dataclass(frozen=True)
class Cost:
    """Resources spent by one estimate."""

    oracle_queries: int
    """N_A: applications of A and A^dagger (quantum) or samples of p_i (classical)."""
    grover_applications: int
    """N_Q: applications of the Grover operator Q (0 for classical methods)."""
    shots: int
    """Circuit executions measured (0 for classical methods)."""
    potential_evaluations: int
    """Evaluations of V by a classical method (0 for quantum methods)."""

    def __post_init__(self):
        for name in ("oracle_queries", "grover_applications", "shots", "potential_evaluations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"Cost.{name} must be an int >= 0, got {value!r}")


@dataclass(frozen=True)
class AmplitudeResult:
    """Estimate of the good amplitude ``a = mean(p_i) = sin^2(theta)`` (eq:good_amplitude)."""

    method: str
    """Name of the estimator that produced this result."""
    estimate: float
    """Estimate of a."""
    confidence_interval: tuple[float, float] | None
    """Confidence interval for a (95 % unless the method says otherwise), or None."""
    cost: Cost
    """Resources spent."""
    log_Z_estimate: float
    """log Z_N = log(N M h^d a) evaluated at ``estimate`` (eq:good_amplitude); -inf when a = 0."""
    details: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    """Method-specific extras (read-only mapping)."""

    def __post_init__(self):
        if not isinstance(self.details, MappingProxyType):
            object.__setattr__(self, "details", MappingProxyType(dict(self.details)))

    @property
    def Z_estimate(self) -> float | None:
        """``exp(log_Z_estimate)``, or None when it over- or underflows float64 (see Z_note)."""
        return exp_or_none(self.log_Z_estimate)[0]

    @property
    def Z_note(self) -> str | None:
        """Why Z_estimate is None (it overflows or underflows float64), else None."""
        return exp_or_none(self.log_Z_estimate)[1]
