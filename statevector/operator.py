"""The unitary of a small circuit, computed by pushing every basis state through the simulator."""

from __future__ import annotations

import numpy as np

from .gates import Barrier, CircuitGate, ControlledGate, Gate, PowerGate
from .memory import check_amplitudes

__all__ = ["Operator", "reference_matrix"]

#: Operators are built for at most this many qubits (a 2^n x 2^n complex matrix).
MAX_OPERATOR_QUBITS = 13
#: Peak of building an Operator, in copies of its 4^n complex128 entries (tests/statevector/test_memory.py).
OPERATOR_PEAK_COPIES = 2.25  # measured 2.0-2.04 since the block-wise dense kernels (was 3)


def _as_circuit(obj):
    from .circuit import QuantumCircuit

    if isinstance(obj, QuantumCircuit):
        return obj
    if isinstance(obj, Gate):
        qc = QuantumCircuit(obj.num_qubits)
        qc.append(obj, range(obj.num_qubits))
        return qc
    raise TypeError(f"expected a QuantumCircuit, a gate or a matrix, got {obj!r}")


def _push_basis(circuit, method: str = "fast") -> np.ndarray:
    """All 2^n basis states at once: the columns of I are a 2n-qubit state whose high n qubits
    (the column index) the circuit never touches."""
    from .simulate import run_circuit
    from .state import KERNEL_OVERHEAD

    circuit.require_unitary("Operator")
    n = circuit.num_qubits
    if n > MAX_OPERATOR_QUBITS:
        raise ValueError(f"Operator of {n} qubits refused: at most {MAX_OPERATOR_QUBITS} qubits")
    # the 2n-qubit state and a dense kernel's two temporaries; then the state and its transpose
    check_amplitudes(2 * n, OPERATOR_PEAK_COPIES, f"Operator of a {n}-qubit circuit",
                     overhead=KERNEL_OVERHEAD)
    dim = 1 << n
    psi = np.eye(dim, dtype=complex).ravel()  # symmetric, so index = col * dim + row
    run_circuit(circuit, psi, method=method)
    return psi.reshape(dim, dim).T.copy()


class Operator:
    """A unitary matrix: ``Operator(circuit).data``, as Qiskit's ``quantum_info.Operator``."""

    def __init__(self, obj, method: str = "fast"):
        if isinstance(obj, Operator):
            data = np.array(obj.data)
        elif isinstance(obj, np.ndarray) or isinstance(obj, (list, tuple)):
            data = np.array(obj, dtype=complex)
            dim = data.shape[0] if data.ndim == 2 else 0
            if data.ndim != 2 or data.shape[1] != dim or dim < 1 or dim & (dim - 1):
                raise ValueError(f"Operator matrix must be square, power-of-2 sized; got {data.shape}")
        else:
            data = _push_basis(_as_circuit(obj), method)  # a fresh array, owned here (no third copy)
        data.setflags(write=False)
        self._data = data

    @property
    def data(self) -> np.ndarray:
        return self._data

    @property
    def num_qubits(self) -> int:
        return self._data.shape[0].bit_length() - 1

    @property
    def dim(self) -> tuple[int, int]:
        return self._data.shape

    def adjoint(self) -> Operator:
        return Operator(self._data.conj().T)

    def compose(self, other) -> Operator:
        """``other`` applied after ``self`` (Qiskit's order): matrix ``other @ self``."""
        return Operator(Operator(other).data @ self._data)

    def is_unitary(self, atol: float = 1e-10) -> bool:
        from .gates import is_unitary

        return is_unitary(self._data, atol)

    def equiv(self, other, atol: float = 1e-10) -> bool:
        """Equal up to a global phase."""
        b = Operator(other).data
        a = self._data
        if a.shape != b.shape:
            return False
        k = np.argmax(np.abs(a))
        if abs(b.flat[k]) < atol:
            return False
        phase = a.flat[k] / b.flat[k]
        return bool(abs(abs(phase) - 1) < atol and np.allclose(a, phase * b, atol=atol, rtol=0))

    def __eq__(self, other) -> bool:
        return isinstance(other, Operator) and self.dim == other.dim and \
            np.allclose(self._data, other.data, atol=1e-10, rtol=0)

    __hash__ = None

    def __repr__(self) -> str:
        return f"Operator({self.num_qubits} qubits)"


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
