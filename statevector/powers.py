"""Powers of sub-circuits, as phase estimation applies them: ``U^e`` and runs of controlled ``U^(e_j)``.

The simulator (:func:`statevector.simulate.run_circuit`, method ``"fast"``) takes a (controlled) power of
a sub-circuit on at most :data:`POWER_DENSE_MAX_QUBITS` qubits through the sub-circuit's unitary raised
to that power by repeated squaring (:func:`power_matrix`, where :func:`use_matrix_power`'s cost model
says it pays), and a run of consecutive powers of one sub-circuit on the same qubits (:func:`power_runs`)
through its eigendecomposition ``U = V D V^dagger`` (:func:`eigen_route`, :func:`apply_power_run`): since
``V^dagger V = I`` on every control branch, the run is ``V . prod_j C-D^(e_j) . V^dagger``. The functions
here take the sub-circuit's unitary as a matrix: the simulator computes and caches it
(:func:`statevector.simulate.unitary`), so this module sits below the simulator. Tested against the gate
by gate walk and the dense reference (tests/statevector/test_eigen_route.py).
"""

from __future__ import annotations

import weakref

import numpy as np

from .apply_gate import apply_operation, flat_size
from .gates import CircuitGate, ControlledGate, Gate, PowerGate, split_controls
from .kernels import apply_diagonal, apply_matrix, combine_rows, gather_rows, row_norms

__all__ = ["POWER_DENSE_MAX_QUBITS", "EIGEN_TOL", "EIGEN_DROP_TOL", "power_matrix", "eigen_route",
           "power_runs", "apply_power_run", "support", "use_matrix_power"]

#: A power of a sub-circuit acting on at most this many qubits may go through its matrix power.
POWER_DENSE_MAX_QUBITS = 11

_power_cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_squares_cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_eigen_cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: The eigen route's guard: max |offdiag(T)| of U's complex Schur form T and max |V D V^dagger - U|.
EIGEN_TOL = 1e-12


def power_matrix(op: PowerGate, u: np.ndarray) -> np.ndarray:
    """U^e (``u``: the base's unitary U) by binary exponentiation over the cached squares U^(2^j) of the
    same base, so that the controlled powers Q, Q^2, Q^4, ... of phase estimation cost one squaring each."""
    if op not in _power_cache:
        squares = _squares_cache.setdefault(op.base, [u])
        e, j, out = op.exponent, 0, None
        while e:
            if j == len(squares):
                squares.append(squares[-1] @ squares[-1])
            if e & 1:
                out = squares[j] if out is None else squares[j] @ out
            e >>= 1
            j += 1
        _power_cache[op] = np.eye(1 << op.num_qubits, dtype=complex) if out is None else out
    return _power_cache[op]


#: Weight of the anti-Hermitian part in the Hermitian matrix that :func:`eigen_route` diagonalises.
_EIGEN_MIX = 0.6180339887498949


def eigen_route(base, u: np.ndarray):
    """``(V, lam)`` with ``U = V diag(lam) V^dagger``, V unitary, for the base's unitary U (``u``); or
    None. Kept per base.

    U is normal, so it shares its eigenvectors with the Hermitian ``H = (U + U^dagger)/2 +
    c (U - U^dagger)/(2i)`` (eigenvalues ``cos phi + c sin phi``, which separates the pairs
    ``e^{+-i phi}`` that ``U + U^dagger`` alone would merge); ``eigh`` gives an orthonormal V even in
    U's degenerate eigenspaces, and ``lam = diag(V^dagger U V)``. Guard: ``dim * max |U V - V diag(lam)|``
    must be at most :data:`EIGEN_TOL`; it bounds both ``max |V diag(lam) V^dagger - U|`` and the
    off-diagonal part of ``V^dagger U V`` (two distinct eigenvalues of U that H happens to merge fail
    it). Otherwise None, and the caller takes the matrix-power route."""
    if base not in _eigen_cache:
        uh = u.conj().T
        _, v = np.linalg.eigh(0.5 * (u + uh) - 0.5j * _EIGEN_MIX * (u - uh))
        uv = u @ v
        lam = np.einsum("ij,ij->j", v.conj(), uv)  # diag(V^dagger U V)
        # with R = U V - V diag(lam) and |V_jk| <= 1: |(R V^dagger)_ij| <= dim max |R|, and
        # R V^dagger = U - V diag(lam) V^dagger, V^dagger R = V^dagger U V - diag(lam)
        ok = np.max(np.abs(uv - v * lam), initial=0.0) * u.shape[0] <= EIGEN_TOL
        _eigen_cache[base] = (v, lam) if ok else None
    return _eigen_cache[base]


def power_parts(op, qubits):
    """A (controlled) power of a sub-circuit as ``(base, exponent, targets, controls, ctrl_state)``."""
    power, targets, controls, ctrl_state = split_controls(op, tuple(qubits))
    if isinstance(power, PowerGate) and isinstance(power.base, CircuitGate) \
            and power.num_qubits <= POWER_DENSE_MAX_QUBITS:
        return power.base, power.exponent, targets, controls, ctrl_state
    return None


def power_runs(data, mapping):
    """Top-level instructions as ``[inst]`` lists, one each, except runs: a (controlled) power of a
    sub-circuit followed by more powers of the same sub-circuit on the same targets, with any gates
    on other qubits in between and after the last (they commute with V and V^dagger on the targets).
    A run is a list of ``(parts, inst)`` (``parts`` from :func:`power_parts`, None for a gate in
    between) holding at least two powers."""
    data = list(data)
    parts = []
    for inst in data:
        op = getattr(inst, "operation", None)
        p = None
        if isinstance(op, (ControlledGate, PowerGate)) and getattr(inst, "is_unitary", True):
            p = power_parts(op, tuple(mapping[q] for q in inst.qubits))
        parts.append(p)
    out, i = [], 0
    while i < len(data):
        head = parts[i]
        count, j = 1, i + 1
        while head is not None and j < len(data):
            p = parts[j]
            if p is not None and p[0] is head[0] and p[2] == head[2]:
                count += 1
            elif p is not None or not isinstance(getattr(data[j], "operation", None), Gate) \
                    or not getattr(data[j], "is_unitary", True) \
                    or set(mapping[q] for q in data[j].qubits) & set(head[2]):
                break
            j += 1
        if count >= 2:  # the gates on other qubits after the last power belong to it too
            out.append([(parts[t], data[t]) for t in range(i, j)])
            i = j
        else:
            out.append([data[i]])
            i += 1
    return out


def apply_power_run(psi, n, run, mapping, eig, low: int | None = None) -> bool:
    """Apply a run from :func:`power_runs` through the eigendecomposition ``eig`` of its base
    (:func:`eigen_route`); False (nothing done) where that is None. ``low``: psi is known to be zero
    beyond its first 2^low amplitudes (the first pass runs on those only).

    After ``V^dagger`` the state is rows ``psi[i, r]`` over the eigenbasis of the targets, and nothing
    in the run mixes rows (diagonal phases on the targets, gates on other qubits), so each row keeps its
    norm to the end. Where all but a few rows are (numerically) empty, as in phase estimation, whose
    ``A|0>`` lies in the span of two eigenvectors of Q, the run goes on a compact state of those rows
    only (:func:`compact_run`); the rows left out have a total norm of at most
    :data:`EIGEN_DROP_TOL` times the state's, which bounds the change to the result."""
    if eig is None:
        return False
    v, lam = eig
    targets = run[0][0][2]
    if not max(targets) < low < n:
        low = n
    head = psi[:1 << low]  # psi is zero beyond it, and stays so under V^dagger on the targets
    apply_matrix(head, low, v.conj().T, targets)
    keep = support(row_norms(head, low, targets))
    if len(keep) <= (1 << len(targets)) // 8:  # the compact state: at most an eighth of psi
        compact_run(psi, n, run, mapping, v, lam, targets, keep, low)
        return True
    for parts, inst in run:
        if parts is None:
            apply_operation(psi, n, inst.operation, tuple(mapping[q] for q in inst.qubits))
        else:
            _, e, _, controls, ctrl_state = parts
            apply_diagonal(psi, n, lam ** e, targets, controls, ctrl_state)
    apply_matrix(psi, n, v, targets)
    return True


#: :func:`apply_power_run` leaves out the eigen-rows whose squared norms sum to at most
#: ``EIGEN_DROP_TOL^2`` times the state's squared norm (the result moves by at most that much).
EIGEN_DROP_TOL = 1e-14


def support(norms: np.ndarray) -> np.ndarray:
    """The rows to keep, ascending: all but the smallest ones whose squared norms (``norms``) sum to at
    most ``EIGEN_DROP_TOL^2`` of the total (at least one row)."""
    order = np.argsort(norms, kind="stable")
    csum = np.cumsum(norms[order])
    drop = int(np.searchsorted(csum, EIGEN_DROP_TOL ** 2 * csum[-1], side="right"))
    return np.sort(order[min(drop, norms.size - 1):])


def compact_run(psi, n, run, mapping, v, lam, targets, keep, low) -> None:
    """The run on the kept eigen-rows only: a state of ``n - k + b`` qubits (the other qubits, renumbered
    in order, and b qubits indexing the kept rows, padded with empty rows), then ``psi = V[:, keep] C``.
    The rows are gathered from ``psi``'s first 2^low amplitudes (zero beyond)."""
    k, m = len(targets), len(keep)
    others = [q for q in range(n) if q not in set(targets)]
    local = {q: j for j, q in enumerate(others)}
    b = max(1, (m - 1).bit_length())
    n2 = n - k + b
    c = np.zeros(1 << n2, dtype=psi.dtype)
    rows = c.reshape(1 << b, -1)
    gather_rows(psi[:1 << low], low, targets, keep, rows[:m, :1 << (low - k)])
    lam_rows = np.ones(1 << b, dtype=complex)
    lam_rows[:m] = lam[keep]
    row_qubits = tuple(range(n - k, n2))
    for parts, inst in run:
        if parts is None:
            apply_operation(c, n2, inst.operation, tuple(local[mapping[q]] for q in inst.qubits))
        else:
            _, e, _, controls, ctrl_state = parts
            apply_diagonal(c, n2, lam_rows ** e, row_qubits, tuple(local[q] for q in controls), ctrl_state)
    combine_rows(psi, n, targets, v[:, keep], rows[:m])


#: Rough costs in BLAS multiply-adds: one elementwise kernel pass per amplitude, and the Python
#: overhead of one kernel call (measured orders of magnitude, not tuned constants).
_PASS_COST, _CALL_COST = 8, 40_000


def use_matrix_power(op: PowerGate, rows: int, have_unitary: bool) -> bool:
    """Cost model for a power of a sub-circuit on ``rows`` groups of 2^k amplitudes: walking applies
    the base ``exponent`` times (kernel passes plus per-call overhead); the matrix route builds the
    base's unitary once (2^k basis states walked through the base), squares it log2(exponent) times
    and applies one dense 2^k x 2^k matrix per row. What is cached already costs nothing
    (``have_unitary``: the base's unitary is)."""
    k = op.num_qubits
    if k > POWER_DENSE_MAX_QUBITS:
        return False
    dim, gates = 1 << k, flat_size(op.base)
    walk = op.exponent * gates * (_PASS_COST * rows * dim + _CALL_COST)
    build = 0 if have_unitary else gates * (_PASS_COST * dim * dim + _CALL_COST)
    have = len(_squares_cache.get(op.base, ()))
    square = 0 if op in _power_cache else \
        (max(op.exponent.bit_length() - have, 0) + bin(op.exponent).count("1")) * dim ** 3
    return build + square + rows * dim * dim < walk


