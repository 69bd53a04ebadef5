"""A basis and the memo tables of one transpile / count / depth call (shared by
:mod:`statevector.decompose.passes`, :mod:`statevector.decompose.counts` and the OpenQASM 2 exporter)."""

from __future__ import annotations

from ..classical import Measure, Reset
from ..gates import ControlledGate, Gate, StandardGate

__all__ = ["SUPPORTED_BASES", "TranspileContext"]

#: Minimal bases :func:`transpile` supports; any superset of one of them is accepted too.
SUPPORTED_BASES = (frozenset({"cx", "u"}), frozenset({"cx", "ry", "rz"}))


class TranspileContext:
    """A basis and the memo tables of one transpile / count / depth call (or of one export)."""

    def __init__(self, basis_gates):
        if isinstance(basis_gates, str):
            basis_gates = (basis_gates,)
        basis = frozenset(basis_gates)
        if SUPPORTED_BASES[0] <= basis:
            self.mode = "u"
        elif SUPPORTED_BASES[1] <= basis:
            self.mode = "rot"
        else:
            raise ValueError(
                f"basis_gates {sorted(basis)} must contain {{'cx', 'u'}} or {{'cx', 'ry', 'rz'}} "
                "(e.g. ('cx', 'u') or ('cx', 'ry', 'rz', 'h', 'x'))"
            )
        self.basis = basis
        self.memo: dict = {}

    def is_leaf(self, op: Gate) -> bool:
        if isinstance(op, (Measure, Reset)):  # non-unitary: passed through as they are
            return True
        if isinstance(op, StandardGate):
            return op.name in self.basis
        if isinstance(op, ControlledGate) and isinstance(op.base, StandardGate):
            return op.ctrl_state == (1 << op.num_ctrl_qubits) - 1 and op.name in self.basis
        return False

    def key(self, op: Gate):
        if isinstance(op, StandardGate):
            return ("s", op.name, op.params)
        if isinstance(op, ControlledGate):
            return ("c", self.key(op.base), op.num_ctrl_qubits, op.ctrl_state)
        return ("o", id(op))

    def cached(self, table: str, op: Gate, compute):
        key = (table, self.key(op))
        hit = self.memo.get(key)
        if hit is None:
            hit = self.memo[key] = (compute(), op)  # keep op alive so that its id stays unique
        return hit[0]
