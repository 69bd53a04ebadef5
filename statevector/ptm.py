"""Noisy density-matrix evolution in the Pauli basis: gates and their errors as fused real transfer matrices.

A Hermitian density matrix of n qubits is ``rho = 2^-n sum_P r_P P`` over the 4^n Pauli strings with
real coefficients ``r_P = Tr(P rho)``. A gate (``U rho U^dagger``) or an error channel acts on ``r`` by
its Pauli transfer matrix ``R_ij = 2^-k Tr(P_i E(P_j))`` on its k qubits, which is **real** for any
Hermiticity-preserving map (every unitary and every CPTP map), so evolution is real arithmetic on
4^n doubles: half the memory traffic of the complex superoperator and a quarter of its flops. As in
Aer's superoperator fusion, a gate and its error, and consecutive operations whose qubits stay within
:data:`MAX_FUSED_QUBITS` qubits, become one 16 x 16 (two qubits) or 4 x 4 matrix applied in one blocked
pass (:func:`statevector.apply.apply_matrix`, BLAS per cache-sized block, no full-size temporary).

Layout: ``r`` lives in the positions of rho's own entries. The row-major 4^n vector of rho has 2n
"virtual qubits" (column bit q at virtual qubit q, row bit q at ``n + q``, see
:mod:`statevector.density`); the Pauli digit of qubit q (0..3 for I, X, Y, Z) is
``c_q + 2 r_q`` of those two bits. So ``rho <-> r`` is n in-place 4 x 4 passes, no transpose, and a
transfer matrix on qubits ``(q0, q1)`` (index ``P_q0 + 4 P_q1``) acts on virtual qubits
``(q0, n + q0, q1, n + q1)``.

The fusion is exact: open groups act on pairwise disjoint qubits (so they commute); an operation
merges with the open groups it touches when their qubits together stay within the limit, and
otherwise those it only partly overlaps are applied first. It is the plain path
(:func:`statevector.density.evolve_density` with ``method="superop"``: each gate as U and conj(U) on
the row and column qubits, each error as its superoperator) up to rounding; the tests check the two
against each other to 1e-12 and both against Aer's ``density_matrix`` method.
"""

from __future__ import annotations

import functools

import numpy as np

from .apply import apply_matrix
from .gates import Barrier, Gate, StandardGate

__all__ = ["MAX_FUSED_QUBITS", "MAX_OP_QUBITS", "pauli_basis", "transfer_matrix", "unitary_transfer_matrix",
           "to_pauli", "from_pauli", "fuse_steps", "apply_transfer", "supports"]

#: Fused groups grow to at most this many qubits (a 16 x 16 matrix: 16 multiply-adds per entry, the
#: same as two passes of 4 x 4, so wider groups would cost more than they save).
MAX_FUSED_QUBITS = 2
#: The widest gate or error the Pauli path takes (a 64 x 64 matrix); wider ones go the plain path.
MAX_OP_QUBITS = 3

_PAULIS = (np.eye(2, dtype=complex), np.array([[0, 1], [1, 0]], dtype=complex),
           np.array([[0, -1j], [1j, 0]], dtype=complex), np.diag([1.0, -1.0]).astype(complex))


@functools.lru_cache(maxsize=8)
def pauli_basis(k: int) -> np.ndarray:
    """``T`` with column ``P = sum_j P_j 4^j`` the row-major vectorisation (index ``row 2^k + col``,
    qubit j = bit j of row and column) of the Pauli string ``P_{k-1} (x) ... (x) P_0``."""
    cols = []
    for index in range(4 ** k):
        mat = np.ones((1, 1), dtype=complex)
        for j in range(k):
            mat = np.kron(_PAULIS[(index >> (2 * j)) & 3], mat)
        cols.append(mat.ravel())
    out = np.array(cols).T
    out.setflags(write=False)
    return out


def transfer_matrix(superop: np.ndarray) -> np.ndarray:
    """The real Pauli transfer matrix ``2^-k T^dagger S T`` of a superoperator S in the row-major layout
    of :meth:`statevector.noise.QuantumError.to_superop` (index ``row 2^k + col``)."""
    dim2 = superop.shape[0]
    k = (dim2.bit_length() - 1) // 2
    t = pauli_basis(k)
    r = t.conj().T @ superop @ t / (1 << k)
    if np.max(np.abs(r.imag), initial=0.0) > 1e-9:
        raise ValueError("the channel does not preserve Hermiticity: its Pauli transfer matrix is not real "
                         f"(largest imaginary part {np.max(np.abs(r.imag)):.3g})")
    return np.ascontiguousarray(r.real)


def unitary_transfer_matrix(u: np.ndarray) -> np.ndarray:
    """The Pauli transfer matrix of ``rho -> U rho U^dagger``."""
    u = np.asarray(u, dtype=complex)
    d = u.shape[0]
    return transfer_matrix((u[:, None, :, None] * u.conj()[None, :, None, :]).reshape(d * d, d * d))


@functools.lru_cache(maxsize=1)
def _conversions() -> tuple[np.ndarray, np.ndarray]:
    """Per qubit, over the digit ``d = c + 2 r`` of its (column, row) bits: rho's four entries -> the
    Pauli coefficients ``Tr(P rho)``, and back (``rho = 2^-1 sum_P r_P P``)."""
    rows = []
    for d in range(4):
        r, c = d >> 1, d & 1
        rows.append([p[r, c] for p in _PAULIS])
    t = np.array(rows)  # t[d, P] = P[r, c]
    return t.conj().T.copy(), t / 2


def _virtual(n: int, qubits) -> tuple[int, ...]:
    out = []
    for q in qubits:
        out += [q, n + q]
    return tuple(out)


def to_pauli(flat: np.ndarray, n: int) -> np.ndarray:
    """In place: the complex row-major 4^n vector of rho becomes its Pauli coefficients (complex dtype;
    real for a Hermitian rho)."""
    to_p, _ = _conversions()
    for q in range(n):
        apply_matrix(flat, 2 * n, to_p, (q, n + q))
    return flat


def from_pauli(flat: np.ndarray, n: int) -> np.ndarray:
    """In place: a complex vector of Pauli coefficients becomes rho's row-major 4^n entries."""
    _, from_p = _conversions()
    for q in range(n):
        apply_matrix(flat, 2 * n, from_p, (q, n + q))
    return flat


def supports(steps) -> bool:
    """Whether every step is a gate (or a barrier) on at most :data:`MAX_OP_QUBITS` qubits with an error
    on at most as many: what :func:`fuse_steps` takes."""
    for step in steps:
        op = step.operation
        if isinstance(op, Barrier):
            continue
        if not isinstance(op, Gate) or len(step.qubits) > MAX_OP_QUBITS:
            return False
        if step.error is not None and step.error.num_qubits > MAX_OP_QUBITS:
            return False
    return True


class _Transfers:
    """Transfer matrices of (gate, error) pairs, memoised by the gate's name and parameters and the error
    object (a circuit repeats the same few noisy gates)."""

    def __init__(self):
        self._cache: dict = {}
        self._errors: dict = {}

    def __call__(self, op, error) -> np.ndarray:
        key = None
        if isinstance(op, StandardGate):
            key = (op.name, op.params, id(error))
            hit = self._cache.get(key)
            if hit is not None:
                return hit
        u = op.to_matrix()
        if error is None:
            out = unitary_transfer_matrix(u)
        else:
            if id(error) not in self._errors:
                self._errors[id(error)] = (error, transfer_matrix(error.to_superop()))
            out = self._errors[id(error)][1] @ unitary_transfer_matrix(u)
        if key is not None:
            self._cache[key] = out
        return out


@functools.lru_cache(maxsize=256)
def _embedding(positions: tuple, big: int) -> tuple[np.ndarray, np.ndarray]:
    """For a matrix on the digits at ``positions`` of a ``big``-qubit index: each index's sub-index (its
    digits at ``positions``, ``positions[0]`` lowest) and the mask of index pairs that agree elsewhere,
    so that the embedded matrix is ``mat[sub][:, sub] * mask``."""
    f = np.arange(4 ** big)
    sub = sum(((f >> (2 * p)) & 3) << (2 * j) for j, p in enumerate(positions))
    rest = f.copy()
    for p in positions:
        rest &= ~(3 << (2 * p))
    return sub, rest[:, None] == rest[None, :]


def _embed(mat: np.ndarray, sub: tuple, full: tuple) -> np.ndarray:
    """``mat`` (a transfer matrix on the qubits ``sub``) as a matrix on ``full`` (a superset)."""
    if sub == full:
        return mat
    index, mask = _embedding(tuple(full.index(q) for q in sub), len(full))
    return mat[index][:, index] * mask


def fuse_steps(steps, mapping, max_qubits: int = MAX_FUSED_QUBITS) -> list[tuple[np.ndarray, tuple]]:
    """The noisy steps (:func:`statevector.noise.noisy_steps`) as ``[(transfer matrix, qubits), ...]``
    in an order that gives the same channel: each gate with its error, fused into groups of at most
    ``max_qubits`` qubits (wider gates alone); ``mapping[q]`` is the state's qubit for circuit qubit q."""
    transfers = _Transfers()
    open_groups: list[list] = []  # [qubits (tuple), matrix]; pairwise disjoint qubits
    out = []

    def flush(group):
        open_groups.remove(group)
        if not np.array_equal(group[1], np.eye(group[1].shape[0])):
            out.append((group[1], group[0]))

    for step in steps:
        if isinstance(step.operation, Barrier):
            continue
        qs = tuple(mapping[q] for q in step.qubits)
        mat = transfers(step.operation, step.error)
        touched = [g for g in open_groups if set(g[0]) & set(qs)]
        union = set(qs).union(*(g[0] for g in touched))
        if len(union) > max(max_qubits, len(qs)):
            for g in [g for g in touched if not set(g[0]) <= set(qs)]:
                flush(g)
            touched = [g for g in touched if g in open_groups]
            union = set(qs).union(*(g[0] for g in touched))
        full = tuple(sorted(union))
        acc = _embed(mat, qs, full)
        for g in touched:
            acc = acc @ _embed(g[1], g[0], full)  # the touched groups (disjoint: any order) came first
            open_groups.remove(g)
        open_groups.append([full, acc])
    for g in list(open_groups):
        flush(g)
    return out


def apply_transfer(vec: np.ndarray, n: int, mat: np.ndarray, qubits) -> None:
    """In place: a transfer matrix on ``qubits`` applied to the real 4^n Pauli vector ``vec``."""
    apply_matrix(vec, 2 * n, mat, _virtual(n, qubits))
