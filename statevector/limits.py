"""Bounds on the counts a caller passes (shots, powers): each checked where it enters, before any work.

>>> check_shots(10)
10
>>> check_shots(2**60)  # doctest: +ELLIPSIS
Traceback (most recent call last):
ValueError: shots must be a positive integer, got 1152921504606846976 (allowed: 1..2^53 = ...)
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_SHOTS", "MAX_POWER_EXPONENT", "MAX_GATE_APPLICATIONS", "check_shots", "check_exponent",
           "check_gate_count"]

MAX_SHOTS = 2**53
"""At most 2^53 shots: every count of them is exact in float64 (and fits numpy's int64 samplers)."""
MAX_POWER_EXPONENT = 2**32
"""At most 2^32 repetitions of a gate (``PowerGate``, ``QuantumCircuit.power``/``repeat``). Phase
estimation with 24 evaluation qubits (the most any estimator here builds) needs 2^23."""
MAX_GATE_APPLICATIONS = 10**8
"""At most 10^8 gates built by one expansion (``decompose``, ``transpile``) or applied by walking one
power of a sub-circuit gate by gate (the simulator's route when the matrix-power route does not apply);
the same figure as the OpenQASM loader's ``max_gate_applications``."""


def _is_int(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def check_shots(shots, what: str = "shots") -> int:
    """``shots`` as an int in 1..MAX_SHOTS (never rounded, clamped or defaulted)."""
    if not _is_int(shots) or not 1 <= shots <= MAX_SHOTS:
        raise ValueError(f"{what} must be a positive integer, got {shots!r} (allowed: 1..2^53 = "
                         f"{MAX_SHOTS:,})")
    return int(shots)


def check_exponent(exponent, what: str = "power exponent") -> int:
    """``exponent`` as an int in 0..MAX_POWER_EXPONENT."""
    if not _is_int(exponent) or not 0 <= exponent <= MAX_POWER_EXPONENT:
        raise ValueError(f"{what} must be a non-negative integer, got {exponent!r} (allowed: 0..2^32 = "
                         f"{MAX_POWER_EXPONENT:,})")
    return int(exponent)


def check_gate_count(count: int, what: str) -> None:
    """Refuse ``what`` (ValueError) when it would build or apply more than MAX_GATE_APPLICATIONS gates."""
    if count > MAX_GATE_APPLICATIONS:
        raise ValueError(f"{what} would build or apply {count:,} gates; at most {MAX_GATE_APPLICATIONS:,} "
                         f"are allowed (the limit is checked before any of them)")
