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

__all__ = ["AmplitudeResult", "Cost"]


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
    Z_estimate: float
    """Z_N = N M h^d a evaluated at ``estimate`` (eq:good_amplitude)."""
    details: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    """Method-specific extras (read-only mapping)."""

    def __post_init__(self):
        if not isinstance(self.details, MappingProxyType):
            object.__setattr__(self, "details", MappingProxyType(dict(self.details)))
