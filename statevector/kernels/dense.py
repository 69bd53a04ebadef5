"""Dense kernels: a 2^k x 2^k matrix on k qubits block by block (gather a cache-sized block into a
``(2^k, rest)`` scratch array, one small BLAS product, scatter back: no full-size temporary), and the
``tensordot`` reference :func:`apply_dense`."""

from __future__ import annotations

import functools

import numpy as np

from . import layout

__all__ = ["apply_matrix", "apply_dense", "row_norms", "gather_rows", "combine_rows", "SKIP_ZERO_MIN_QUBITS",
           "THREADS", "PARALLEL_MIN_QUBITS"]

#: :func:`apply_matrix` skips all-zero blocks for matrices on at least this many qubits (where the
#: product costs 2^k multiply-adds per amplitude, and a test for zeros one pass).
SKIP_ZERO_MIN_QUBITS = 6

#: Threads :func:`apply_matrix` splits its blocks over, for states of at least PARALLEL_MIN_QUBITS
#: qubits. One by default: on a machine whose cores are shared a second thread measured no gain
#: (benchmarks/README.md); set it to the number of free cores on a dedicated machine.
THREADS = 1
PARALLEL_MIN_QUBITS = 18


@functools.lru_cache(maxsize=4096)
def _matrix_plan(n: int, qubits: tuple, controls: tuple, ctrl_state: int, block: int):
    """How :func:`apply_matrix` walks the state: the layout cut at the gate's qubits and controls, the
    index fixing the controls, the transpose that brings the gate's axes to the front (matrix order:
    ``qubits[k-1]`` first), and the blocks over the remaining axes."""
    special = (*qubits, *controls)
    if len(set(special)) != len(special) or any(not 0 <= q < n for q in special):
        raise ValueError(f"qubits {qubits} and controls {controls} must be distinct qubits of 0..{n - 1}")
    shape, axis = layout.split_shape(n, special)
    idx = [slice(None)] * len(shape)
    for j, c in enumerate(controls):
        idx[axis[c]] = (ctrl_state >> j) & 1
    kept = [a for a in range(len(shape)) if not isinstance(idx[a], int)]
    front = [kept.index(axis[q]) for q in reversed(qubits)]
    perm = tuple(front + [a for a in range(len(kept)) if a not in front])
    rest = tuple(shape[kept[a]] for a in perm[len(qubits):])
    blocks = tuple((slice(None),) * len(qubits) + b
                   for b in layout.chunks(rest, max(1, block >> len(qubits))))
    return tuple(shape), tuple(idx), perm, blocks


def apply_matrix(psi, n, matrix, qubits, controls=(), ctrl_state=0) -> None:
    """Apply a 2^k x 2^k ``matrix`` on ``qubits`` (optionally controlled) in cache-sized blocks.

    Same result as :func:`apply_dense`; the matrix product per block is BLAS's, so callers that care
    about load pin BLAS to one thread (:func:`statevector.blas.blas_threads`)."""
    qubits, controls = tuple(qubits), tuple(controls)
    k = len(qubits)
    u = np.asarray(matrix, dtype=psi.dtype)
    if u.shape != (1 << k, 1 << k):
        raise ValueError(f"a matrix on {k} qubits must be {1 << k} x {1 << k}, got {u.shape}")
    shape, idx, perm, blocks = _matrix_plan(n, qubits, controls, ctrl_state, layout.BLOCK)
    v = psi.reshape(shape)[idx].transpose(perm)
    if THREADS > 1 and n >= PARALLEL_MIN_QUBITS and len(blocks) >= 2 * THREADS:
        step = -(-len(blocks) // THREADS)
        parts = [blocks[i:i + step] for i in range(0, len(blocks), step)]
        list(layout.pool(THREADS).map(lambda part: _matrix_blocks(v, u, k, part, psi.dtype), parts))
    else:
        _matrix_blocks(v, u, k, blocks, psi.dtype)


def _matrix_blocks(v, u, k, blocks, dtype) -> None:
    """Gather, multiply and scatter ``blocks`` of the view (this thread's scratch buffers)."""
    dim = 1 << k
    b1 = b2 = None
    for blk in blocks:
        xb = v[blk]
        if b1 is None or b1.shape != xb.shape:
            b1, b2 = layout.scratch(0, xb.shape, dtype), layout.scratch(1, xb.shape, dtype)
        np.copyto(b1, xb)
        if k >= SKIP_ZERO_MIN_QUBITS and not b1.any():
            continue  # U 0 = 0: a large matrix costs far more than this one pass over the block
        np.matmul(u, b1.reshape(dim, -1), out=b2.reshape(dim, -1))
        np.copyto(xb, b2)


def apply_dense(psi, n, matrix, qubits, controls=(), ctrl_state=0) -> None:
    """Apply a 2^k x 2^k ``matrix`` on ``qubits`` by ``tensordot`` over the reshaped state tensor."""
    view, axis = layout.control_slice(psi, n, controls, ctrl_state)
    k = len(qubits)
    u = np.asarray(matrix, dtype=complex).reshape((2,) * (2 * k))
    t_axes = [axis[q] for q in reversed(qubits)]  # u's input axes carry qubits[k-1], ..., qubits[0]
    res = np.tensordot(u, view, axes=(list(range(k, 2 * k)), t_axes))
    view[...] = np.moveaxis(res, list(range(k)), t_axes)


# ---- the state as rows over a register: psi[i, r] with i the index of ``qubits`` (sum_j b(qubits[j]) 2^j)
# and r the index of the other qubits (bit j = the j-th lowest other qubit) ------------------------------

def _rows_view(psi, n, qubits):
    shape, _, perm, blocks = _matrix_plan(n, tuple(qubits), (), 0, layout.BLOCK)
    v = psi.reshape(shape).transpose(perm)
    return v, v.shape[len(qubits):], blocks


def row_norms(psi, n, qubits) -> np.ndarray:
    """The squared norm of each row ``psi[i, :]`` (2^k floats), one blocked pass, no full-size temporary."""
    v, _, blocks = _rows_view(psi, n, qubits)
    dim = 1 << len(qubits)
    out = np.zeros(dim)
    b1 = None
    for blk in blocks:
        xb = v[blk]
        if b1 is None or b1.shape != xb.shape:
            b1 = layout.scratch(0, xb.shape, psi.dtype)
        np.copyto(b1, xb)
        f = b1.reshape(dim, -1).view(np.float64)
        out += np.einsum("ij,ij->i", f, f)
    return out


def gather_rows(psi, n, qubits, rows, out: np.ndarray) -> None:
    """``out[j, :] = psi[rows[j], :]`` for ``out`` of shape ``(len(rows), 2^(n-k))`` (each ``out[j]``
    contiguous; ``out`` itself may be a column slice of a wider array)."""
    v, rest, _ = _rows_view(psi, n, qubits)
    k = len(qubits)
    if out.shape != (len(rows), 1 << (n - k)):
        raise ValueError(f"out {out.shape} does not fit {len(rows)} rows of {n - k} qubits")
    for j, i in enumerate(rows):
        np.copyto(out[j].reshape(rest), v[tuple((int(i) >> (k - 1 - a)) & 1 for a in range(k))])


def combine_rows(psi, n, qubits, weights: np.ndarray, src: np.ndarray) -> None:
    """``psi[i, :] = sum_j weights[i, j] src[j, :]`` (weights 2^k x m, src m x 2^(n-k)), overwriting
    ``psi`` block by block: the m-row form of :func:`apply_matrix` after a gather."""
    v, rest, blocks = _rows_view(psi, n, qubits)
    k = len(qubits)
    dim, m = 1 << k, weights.shape[1]
    if weights.shape[0] != dim or src.shape[0] != m:
        raise ValueError(f"weights {weights.shape} and rows {src.shape} do not fit {k} qubits")
    w = np.asarray(weights, dtype=psi.dtype)
    s = src.reshape((m,) + rest)
    b2 = None
    for blk in blocks:
        xb = v[blk]
        if b2 is None or b2.shape != xb.shape:
            b2 = layout.scratch(1, xb.shape, psi.dtype)
        sb = s[(slice(None),) + blk[k:]].reshape(m, -1)
        np.matmul(w, sb, out=b2.reshape(dim, -1))
        np.copyto(xb, b2)
