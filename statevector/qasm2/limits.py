"""The bounds a load or an export of OpenQASM 2 checks *before* doing the work they bound.

A hostile or mistaken file can ask for far more than a machine can do in a few characters: a
register of a billion qubits, a tower of gate definitions each calling the previous one twice (2^k
gate applications from k lines), an expression nested ten thousand deep. :class:`Limits` names each
bound; every check raises :class:`~statevector.qasm2.QASM2ParseError` at the offending token (or
``ValueError`` for an export) with the count that was asked for and the limit, so a user can raise
the limit on purpose: ``qasm2.loads(text, limits=qasm2.Limits(max_gate_applications=10**9))``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

__all__ = ["Limits"]


@dataclass(frozen=True)
class Limits:
    """Bounds on one load or export (all positive integers)."""

    #: Qubits over all ``qreg`` declarations (checked at the declaration, before anything is built).
    max_qubits: int = 10_000
    #: Classical bits over all ``creg`` declarations.
    max_clbits: int = 10_000
    #: Primitive gate applications of the whole program once every gate definition is expanded
    #: (counted from the definitions' sizes, without expanding), and basis gates an export writes.
    max_gate_applications: int = 10 ** 8
    #: Gate-body instructions built while instantiating definitions (one body per distinct parameter
    #: values of a gate); bounds the work of a load whose definitions take ever new parameters.
    max_definition_instructions: int = 10 ** 5
    #: Depth of an expression tree: nesting of parentheses, signs, ``^`` and calls, and operator chains.
    max_expression_depth: int = 100

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"Limits.{f.name} must be a positive integer, got {value!r}")
