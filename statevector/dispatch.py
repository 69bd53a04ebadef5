"""One gate onto a state vector: the kernels of the leaf gates, and the plain reference matrices.

:func:`apply_leaf` applies a leaf gate (a standard gate, a diagonal, a ucry or an explicit unitary,
each possibly under controls) with the cheapest kernel of :mod:`statevector.apply`; the composite
gates (powers and sub-circuits) are :func:`statevector.simulate.apply_operation`'s. Fusion
(:mod:`statevector.fusion`) builds its merged matrices with :func:`apply_leaf` alone, which is why
this sits below both. :func:`reference_matrix` builds a gate's matrix the plain way, for the
``"dense"`` simulation method and the reference tests.
"""

from __future__ import annotations

import functools

import numpy as np

from .apply import apply_1q, apply_diagonal, apply_matrix, apply_swap, apply_ucry
from .gates import (
    Barrier,
    CircuitGate,
    ControlledGate,
    DiagonalGate,
    PowerGate,
    StandardGate,
    UCRYGate,
    UnitaryGate,
)

__all__ = ["standard_matrix", "apply_leaf", "reference_matrix"]


@functools.lru_cache(maxsize=4096)
def standard_matrix(name: str, params: tuple) -> np.ndarray:
    """A standard gate's matrix, built once per (name, parameters) and read-only."""
    mat = StandardGate(name, params).to_matrix()
    mat.setflags(write=False)
    return mat


def apply_leaf(psi, n, op, qubits, controls=(), ctrl_state=0) -> None:
    """Apply the leaf gate ``op`` on ``qubits`` of the n-qubit vector ``psi`` in place, optionally
    controlled; TypeError for a gate that is not a leaf (or a leaf under controls)."""
    if isinstance(op, Barrier):
        return
    if isinstance(op, ControlledGate):
        k = op.num_ctrl_qubits
        apply_leaf(psi, n, op.base, qubits[k:], tuple(controls) + tuple(qubits[:k]),
                   ctrl_state | (op.ctrl_state << len(controls)))
    elif isinstance(op, StandardGate):
        if op.name == "swap":
            apply_swap(psi, n, qubits[0], qubits[1], controls, ctrl_state)
        elif op.name != "id":
            apply_1q(psi, n, standard_matrix(op.name, op.params), qubits[0], controls, ctrl_state)
    elif isinstance(op, DiagonalGate):
        apply_diagonal(psi, n, op.diag, qubits, controls, ctrl_state)
    elif isinstance(op, UCRYGate):
        apply_ucry(psi, n, op.angles, qubits[0], tuple(qubits[1:]), controls, ctrl_state)
    elif isinstance(op, UnitaryGate):
        if op.num_qubits == 1:
            apply_1q(psi, n, op.matrix, qubits[0], controls, ctrl_state)
        else:
            apply_matrix(psi, n, op.matrix, qubits, controls, ctrl_state)
    else:
        raise TypeError(f"the simulator does not know how to apply {op!r}")


def reference_matrix(op) -> np.ndarray:
    """The matrix of ``op`` built the plain way, independently of the structured kernels: closed-form
    matrices of the leaves, embedded and multiplied gate by gate (for reference tests only)."""
    if isinstance(op, Barrier):
        return np.eye(1 << op.num_qubits, dtype=complex)
    if isinstance(op, ControlledGate):
        k = op.num_ctrl_qubits
        dim = 1 << op.num_qubits
        out = np.eye(dim, dtype=complex)
        sel = np.array([i for i in range(dim) if (i & ((1 << k) - 1)) == op.ctrl_state])
        out[np.ix_(sel, sel)] = reference_matrix(op.base)
        return out
    if isinstance(op, PowerGate):
        base = reference_matrix(op.base)
        out = np.eye(base.shape[0], dtype=complex)
        for _ in range(op.exponent):
            out = base @ out
        return out
    if isinstance(op, CircuitGate):
        n = op.num_qubits
        out = np.eye(1 << n, dtype=complex)
        for inst in op.definition.data:
            out = _embed(reference_matrix(inst.operation), inst.qubits, n) @ out
        return out
    return op.to_matrix()


def _embed(mat: np.ndarray, qubits, n: int) -> np.ndarray:
    """The 2^n x 2^n matrix of ``mat`` acting on ``qubits`` (index arithmetic, no kernels)."""
    k = len(qubits)
    dim = 1 << n
    idx = np.arange(dim)
    sub = np.zeros(dim, dtype=np.int64)  # the gate-local index of each basis state
    for j, q in enumerate(qubits):
        sub |= ((idx >> q) & 1) << j
    rest = idx.copy()
    for q in qubits:
        rest &= ~(1 << q)
    out = np.zeros((dim, dim), dtype=complex)
    for col in range(dim):
        for r_local in range(1 << k):
            row = rest[col]
            for j, q in enumerate(qubits):
                row |= ((r_local >> j) & 1) << q
            out[row, col] = mat[r_local, sub[col]]
    return out
