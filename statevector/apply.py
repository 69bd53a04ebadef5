"""The kernels: in-place updates of a state tensor, none of which builds a 2^n x 2^n matrix.

The state of n qubits is a C-ordered complex128 vector ``psi`` of length 2^n, viewed as a tensor of
shape ``(2,) * n`` in which axis ``n - 1 - q`` carries qubit q (little-endian, as in Qiskit).

Every kernel takes an optional control set: it first cuts the control-satisfied slice (a strided view,
no copy) and touches only that. Kernels:

* :func:`apply_1q` - a 2x2 matrix on one qubit. X is a slice swap and diagonal matrices are a slice
  scaling (Cirq's and PennyLane's habit); any other matrix goes, in cache-sized blocks, through the
  cheapest of three exact forms (chosen by measurement, see ``benchmarks/README.md``):

  - target qubit ``q <= KRON_MAX_QUBIT`` (the contiguous run below the target is short): each row of
    ``2^(q+1)`` amplitudes, seen as ``2^(q+2)`` reals, times the real ``kron(U, I)`` matrix (one BLAS
    call per block instead of strided element-wise passes);
  - a real matrix (H, RY, ...) on a higher target: ``U @ x`` on the float view ``(.., 2, 2^(q+1))``;
  - a complex matrix: ``U @ x`` on ``(.., 2, 2^q)`` once ``2^q >= MATMUL_MIN_INNER``, otherwise
    element-wise passes over the two halves (H: ``(a + b, a - b) / sqrt 2``).

  The BLAS forms need the target to lie below every control (the usual case); otherwise element-wise.
* :func:`apply_diagonal` - a diagonal on k qubits by broadcasting;
* :func:`apply_swap` - exchange of two slices;
* :func:`apply_ucry` - the uniformly controlled RY in one blocked, vectorised pass;
* :func:`apply_matrix` - a k-qubit matrix (the fused gates of :mod:`statevector.fusion`), block by
  block: each block of the state is gathered into a ``(2^k, rest)`` scratch array, multiplied by the
  matrix (one small BLAS call, kept in cache) and scattered back, so no full-size temporary exists;
* :func:`apply_dense` - a k-qubit matrix by ``tensordot`` on the reshaped tensor (the reference).

Speed: ``psi`` is reshaped not to ``(2,) * n`` but to the few axes that the gate's qubits cut it into
(at most two per qubit), so numpy's inner loops run over long contiguous stretches; those layouts and
the block index lists are cached per ``(n, qubits, controls, ctrl_state)``, and the block temporaries
are per-thread scratch buffers, so a gate on a small state costs a few numpy calls.
"""

from __future__ import annotations

import functools
import itertools
import threading
from typing import NamedTuple

import numpy as np

__all__ = ["control_slice", "apply_1q", "apply_diagonal", "apply_swap", "apply_ucry", "apply_matrix",
           "apply_dense"]

#: Complex elements of one half-block processed at a time (keeps the temporaries in L2 cache).
BLOCK = 1 << 14
#: Targets ``q <= KRON_MAX_QUBIT`` (below every control) use the row form ``x @ kron(U, I_{2^q})``.
KRON_MAX_QUBIT = 2
#: A complex (non-real) 2x2 matrix uses ``U @ x`` once the run below the target is this long.
MATMUL_MIN_INNER = 1 << 8
#: :func:`apply_ucry` expands its cos/sin tables over the trailing axes when the contiguous run below
#: its lowest multiplexer control is shorter than this (so numpy's inner loop stays long) ...
UCRY_EXPAND_BELOW = 64
#: ... unless the expanded table would hold more than this many entries.
UCRY_TABLE_MAX = 1 << 18

#: :func:`apply_matrix` skips all-zero blocks for matrices on at least this many qubits (where the
#: product costs 2^k multiply-adds per amplitude, and a test for zeros one pass).
SKIP_ZERO_MIN_QUBITS = 6

#: Threads :func:`apply_matrix` splits its blocks over, for states of at least PARALLEL_MIN_QUBITS
#: qubits. One by default: on a machine whose cores are shared a second thread measured no gain
#: (benchmarks/README.md); set it to the number of free cores on a dedicated machine.
THREADS = 1
PARALLEL_MIN_QUBITS = 18

_scratch = threading.local()


def _buffer(slot: int, shape: tuple[int, ...], dtype) -> np.ndarray:
    """A per-thread scratch array of ``shape`` (contents undefined), reused between calls."""
    size = 1
    for s in shape:
        size *= s
    bufs = getattr(_scratch, "bufs", None)
    if bufs is None:
        bufs = _scratch.bufs = {}
    key = (slot, dtype)
    buf = bufs.get(key)
    if buf is None or buf.size < size:
        buf = bufs[key] = np.empty(size, dtype)
    return buf[:size].reshape(shape)


class _Cut(NamedTuple):
    """``psi`` reshaped to ``shape`` (split at the special qubits); ``idx`` fixes the controls."""

    shape: tuple          # gaps between special qubits (length 2^gap) and one axis of 2 per special qubit
    idx: tuple            # controls fixed, everything else ``slice(None)``
    ia: tuple             # ``idx`` with the target cut to its 0 half (kept as a length-1 axis)
    ib: tuple             # ... and to its 1 half
    view_shape: tuple     # shape of ``t[ia]``
    uaxes: tuple          # axis of each multiplexer control (ucry) in ``t[ia]``
    tpos: int             # axis of the target in ``shape``
    lowest: bool          # the target lies below every other special qubit


def _layout(n: int, special) -> tuple[list, dict]:
    """``psi``'s shape cut at the ``special`` qubits (a gap axis of 2^gap between them, one axis of 2
    per special qubit, highest qubit first) and each special qubit's axis."""
    shape, axis, prev = [], {}, n
    for q in sorted(special, reverse=True):
        if prev - 1 - q:
            shape.append(1 << (prev - 1 - q))
        axis[q] = len(shape)
        shape.append(2)
        prev = q
    if prev:
        shape.append(1 << prev)
    return shape, axis


@functools.lru_cache(maxsize=4096)
def _cut(n: int, target: int, controls: tuple, ctrl_state: int, ucontrols: tuple = ()) -> _Cut:
    special = (target, *controls, *ucontrols)
    if len(set(special)) != len(special) or any(not 0 <= q < n for q in special):
        raise ValueError(f"target {target}, controls {controls} and multiplexer controls {ucontrols} must "
                         f"be distinct qubits of 0..{n - 1}")
    shape, axis = _layout(n, special)
    idx = [slice(None)] * len(shape)
    for j, c in enumerate(controls):
        idx[axis[c]] = (ctrl_state >> j) & 1
    ia, ib = list(idx), list(idx)
    tpos = axis[target]
    ia[tpos], ib[tpos] = slice(0, 1), slice(1, 2)
    kept = [d for d in range(len(shape)) if not isinstance(idx[d], int)]
    view_shape = tuple(1 if d == tpos else shape[d] for d in kept)
    uaxes = tuple(kept.index(axis[u]) for u in ucontrols)
    return _Cut(tuple(shape), tuple(idx), tuple(ia), tuple(ib), view_shape, uaxes, tpos,
                target == min(special))


@functools.lru_cache(maxsize=4096)
def _chunks(shape: tuple, block: int, keep: int | None = None) -> tuple:
    """Index tuples over an array of ``shape``, each selecting at most ``block`` elements (``keep``: an
    axis always taken whole, not counted). Leading axes are iterated, one axis is cut in slices."""
    dims = [s for d, s in enumerate(shape) if d != keep]
    k, inner = len(dims), 1
    while k and inner * dims[k - 1] <= block:
        k -= 1
        inner *= dims[k]
    if k == 0:
        return ((),)
    ax, step = k - 1, max(1, block // inner)
    out = []
    for lead in itertools.product(*(range(s) for s in dims[:ax])):
        for i in range(0, dims[ax], step):
            tup = lead + (slice(i, i + step),)
            if keep is not None and len(tup) > keep:
                tup = tup[:keep] + (slice(None),) + tup[keep:]
            out.append(tup)
    return tuple(out)


def control_slice(psi: np.ndarray, n: int, controls=(), ctrl_state: int = 0):
    """The control-satisfied view of ``psi`` and a map qubit -> axis of that view.

    ``ctrl_state`` bit j is the value required of ``controls[j]``.
    """
    t = psi.reshape((2,) * n)
    if not controls:
        return t, {q: n - 1 - q for q in range(n)}
    idx = [slice(None)] * n
    for j, c in enumerate(controls):
        idx[n - 1 - c] = (ctrl_state >> j) & 1
    view = t[tuple(idx)]
    free = sorted((q for q in range(n) if q not in set(controls)), reverse=True)
    return view, {q: a for a, q in enumerate(free)}


@functools.lru_cache(maxsize=1024)
def _row_matrix(coeffs: tuple, width: int) -> np.ndarray:
    """``M`` with ``rows @ M == rows`` after U on the leading bit of each row of ``width`` amplitudes,
    the rows seen as reals ``(bit, rest, re/im)``: the real form of ``kron(U, I)``, transposed."""
    u = np.array(coeffs, dtype=complex).reshape(2, 2)
    blk = np.empty((2, 2, 2, 2))  # (i, c_out, j, c_in): complex multiplication as a real 2x2
    blk[:, 0, :, 0], blk[:, 0, :, 1] = u.real, -u.imag
    blk[:, 1, :, 0], blk[:, 1, :, 1] = u.imag, u.real
    r = width // 2
    full = np.einsum("icjd,rs->ircjsd", blk, np.eye(r)).reshape(4 * r, 4 * r)
    return np.ascontiguousarray(full.T)


def _apply_rows(psi, n, coeffs, qubit, cut: _Cut) -> None:
    """Target below every control and ``qubit <= KRON_MAX_QUBIT``: one real matmul per block."""
    width = 2 << qubit  # complex amplitudes per row: the target bit and the run below it
    shape = cut.shape[:cut.tpos] + (2 * width,)
    x = psi.view(np.float64).reshape(shape)[cut.idx[:cut.tpos]]
    m = _row_matrix(coeffs, width)
    blocks = _chunks(x.shape, max(1, 2 * BLOCK // width), x.ndim - 1)
    tmp = None
    for blk in blocks:
        xb = x[blk]
        if tmp is None or tmp.shape != xb.shape:  # only the last block may be shorter
            tmp = _buffer(0, xb.shape, np.float64)
        np.matmul(xb, m, out=tmp)
        np.copyto(xb, tmp)


def _apply_matmul(psi, u: np.ndarray, cut: _Cut) -> None:
    """Target below every control: ``U @ x`` per block over ``(..., 2, run)``, on the float view (the
    run doubled) when U is real."""
    shape = cut.shape if cut.tpos < len(cut.shape) - 1 else cut.shape + (1,)  # (..., 2, run)
    if u.dtype == np.float64:
        x = psi.view(np.float64).reshape(shape[:-1] + (2 * shape[-1],))[cut.idx]
        block = 2 * BLOCK
    else:
        x = psi.reshape(shape)[cut.idx]
        block = BLOCK
    blocks = _chunks(x.shape, block, x.ndim - 2)
    tmp = None
    for blk in blocks:
        xb = x[blk]
        if tmp is None or tmp.shape != xb.shape:
            tmp = _buffer(0, xb.shape, u.dtype)
        np.matmul(u, xb, out=tmp)
        np.copyto(xb, tmp)


def _apply_elementwise(a, b, u00, u01, u10, u11) -> None:
    """``(a, b) <- (u00 a + u01 b, u10 a + u11 b)`` block by block through two scratch temporaries."""
    tmp1 = None
    if u00 == u01 == u10 == -u11:  # H: (a + b, a - b) * u00
        for blk in _chunks(a.shape, BLOCK):
            ab, bb = a[blk], b[blk]
            if tmp1 is None or tmp1.shape != ab.shape:
                tmp1 = _buffer(0, ab.shape, a.dtype)
            np.add(ab, bb, out=tmp1)
            np.subtract(ab, bb, out=bb)
            np.multiply(tmp1, u00, out=ab)
            np.multiply(bb, u00, out=bb)
        return
    for blk in _chunks(a.shape, BLOCK):
        ab, bb = a[blk], b[blk]
        if tmp1 is None or tmp1.shape != ab.shape:
            tmp1, tmp2 = _buffer(0, ab.shape, a.dtype), _buffer(1, ab.shape, a.dtype)
        np.multiply(ab, u00, out=tmp1)
        np.multiply(bb, u01, out=tmp2)
        np.add(tmp1, tmp2, out=tmp1)
        np.multiply(ab, u10, out=tmp2)
        np.multiply(bb, u11, out=bb)
        np.add(bb, tmp2, out=bb)
        np.copyto(ab, tmp1)


def apply_1q(psi, n, matrix, qubit, controls=(), ctrl_state=0) -> None:
    """Apply a 2x2 ``matrix`` on ``qubit`` (optionally controlled), in place."""
    cut = _cut(n, qubit, tuple(controls), ctrl_state)
    t = psi.reshape(cut.shape)
    m = np.asarray(matrix)
    u00, u01, u10, u11 = coeffs = tuple(map(complex, m.ravel().tolist()))
    if u01 == 0 and u10 == 0:  # diagonal: scale the slices that change
        if u00 != 1:
            a = t[cut.ia]
            a *= u00
        if u11 != 1:
            b = t[cut.ib]
            b *= u11
        return
    if u00 == 0 and u11 == 0 and u01 == 1 and u10 == 1:  # X: swap the two slices
        a, b = t[cut.ia], t[cut.ib]
        tmp = None
        for blk in _chunks(a.shape, BLOCK):
            ab, bb = a[blk], b[blk]
            if tmp is None or tmp.shape != ab.shape:
                tmp = _buffer(0, ab.shape, a.dtype)
            np.copyto(tmp, ab)
            np.copyto(ab, bb)
            np.copyto(bb, tmp)
        return
    real = all(c.imag == 0 for c in coeffs)
    if cut.lowest and psi.dtype == np.complex128:
        if qubit <= KRON_MAX_QUBIT:
            _apply_rows(psi, n, coeffs, qubit, cut)
            return
        if real:
            _apply_matmul(psi, np.array([[u00.real, u01.real], [u10.real, u11.real]]), cut)
            return
        if 1 << qubit >= MATMUL_MIN_INNER:
            _apply_matmul(psi, np.array([[u00, u01], [u10, u11]]), cut)
            return
    if real:
        u00, u01, u10, u11 = u00.real, u01.real, u10.real, u11.real
    _apply_elementwise(t[cut.ia], t[cut.ib], u00, u01, u10, u11)


def _broadcast(values: np.ndarray, qubits, axis: dict[int, int], ndim: int) -> np.ndarray:
    """Reshape a 2^k table indexed by ``sum_j b(qubits[j]) 2^j`` to broadcast over a view."""
    k = len(qubits)
    tab = values.reshape((2,) * k)  # tab axis i carries qubits[k - 1 - i]
    order = sorted(range(k), key=lambda i: axis[qubits[k - 1 - i]])
    tab = tab.transpose(order)
    shape = [1] * ndim
    for q in qubits:
        shape[axis[q]] = 2
    return tab.reshape(shape)


def apply_diagonal(psi, n, diag, qubits, controls=(), ctrl_state=0) -> None:
    """Multiply by a diagonal on ``qubits`` (index ``sum_j b(qubits[j]) 2^j``) by broadcasting."""
    view, axis = control_slice(psi, n, controls, ctrl_state)
    view *= _broadcast(np.asarray(diag, dtype=complex), list(qubits), axis, view.ndim)


def apply_swap(psi, n, q1, q2, controls=(), ctrl_state=0) -> None:
    """Exchange the |..0_q1..1_q2..> and |..1_q1..0_q2..> slices."""
    view, axis = control_slice(psi, n, controls, ctrl_state)
    i01 = [slice(None)] * view.ndim
    i10 = [slice(None)] * view.ndim
    i01[axis[q1]], i01[axis[q2]] = slice(0, 1), slice(1, 2)
    i10[axis[q1]], i10[axis[q2]] = slice(1, 2), slice(0, 1)
    s01, s10 = view[tuple(i01)], view[tuple(i10)]
    tmp = s01.copy()
    s01[...] = s10
    s10[...] = tmp


@functools.lru_cache(maxsize=1024)
def _ucry_plan(n, target, controls, ctrl_state, ucontrols, block: int, expand_below: int, table_max: int):
    """How :func:`apply_ucry` walks ``t[cut.ia]``: its blocks, the transpose and shape that make the
    2^k table (index ``sum_j b(ucontrols[j]) 2^j``) broadcast over the view (length 2 on the
    multiplexer-control axes, 1 elsewhere), the shape it is expanded to, and each block's index into it.

    The table is expanded (materialised) over the axes that a block spans when the contiguous run
    below the lowest multiplexer control is shorter than ``expand_below``, so that numpy's inner loop
    runs over the whole block rather than over that short run; not if it would exceed ``table_max``."""
    cut = _cut(n, target, controls, ctrl_state, ucontrols)
    vshape, k = cut.view_shape, len(cut.uaxes)
    order = tuple(sorted(range(k), key=lambda i: cut.uaxes[k - 1 - i]))  # table axis i: ucontrols[k-1-i]
    tshape = [1] * len(vshape)
    for ax in cut.uaxes:
        tshape[ax] = 2
    tshape = tuple(tshape)
    blocks = _chunks(vshape, block)
    full = tshape
    run = 1
    for s in vshape[max(cut.uaxes) + 1:]:
        run *= s
    if run < expand_below:
        ax = len(blocks[0]) - 1  # the axis that blocks cut into slices (-1: one block, the whole view)
        shape = list(tshape)
        for d in range(ax + 1, len(shape)):
            shape[d] = vshape[d]
        if ax >= 0 and tshape[ax] == 1:
            sl = blocks[0][ax]
            shape[ax] = sl.stop - sl.start
        if int(np.prod(shape)) <= table_max:
            full = tuple(shape)
    return blocks, order, tshape, full, tuple(_table_index(blk, full, vshape) for blk in blocks)


def _table_index(blk: tuple, tshape: tuple, vshape: tuple) -> tuple:
    """A block's index into a table: the block's own index along axes the table spans, else 0 (a
    leading integer index drops that axis from both) or the table's whole (broadcast) axis."""
    out = []
    for d, i in enumerate(blk):
        if isinstance(i, int):
            out.append(i if tshape[d] > 1 else 0)
        elif tshape[d] == vshape[d] > 1:
            out.append(i)
        elif tshape[d] > 1:  # expanded to one block's length; the last block may be shorter
            out.append(slice(0, min(i.stop, vshape[d]) - i.start))
        else:
            out.append(slice(None))
    return tuple(out)


_UCRY_TABLES: dict = {}
_UCRY_TABLES_MAX = 64


def _ucry_table(angles: np.ndarray, order, tshape, full, dtype) -> np.ndarray:
    """cos(angles/2) and sin(angles/2) laid out (and expanded) for the multiplexor's view; memoised
    by the angles' bytes and the layout, since a circuit applies the same multiplexor many times."""
    key = (angles.tobytes(), tuple(order), tuple(tshape), tuple(full), np.dtype(dtype).str)
    tab = _UCRY_TABLES.get(key)
    if tab is not None:
        return tab
    k = angles.size.bit_length() - 1
    half = angles * 0.5
    tab = np.zeros((2, 1 << k), dtype=dtype)  # cos and sin side by side, expanded in one call
    np.cos(half, out=tab[0].real)
    np.sin(half, out=tab[1].real)
    tab = tab.reshape((2,) * (k + 1)).transpose((0, *(1 + i for i in order))).reshape((2, *tshape))
    if full != tshape:
        expanded = np.empty((2, *full), dtype=dtype)
        np.copyto(expanded, tab)
        tab = expanded
    tab.setflags(write=False)
    if len(_UCRY_TABLES) >= _UCRY_TABLES_MAX:
        _UCRY_TABLES.pop(next(iter(_UCRY_TABLES)))
    _UCRY_TABLES[key] = tab
    return tab


def apply_ucry(psi, n, angles, target, ucontrols, controls=(), ctrl_state=0) -> None:
    """Uniformly controlled RY: RY(angles[i]) on ``target`` where ``ucontrols`` read i; one pass."""
    angles = np.asarray(angles, dtype=float)
    ucontrols, controls = tuple(ucontrols), tuple(controls)
    if not ucontrols:
        c, s = np.cos(angles[0] / 2), np.sin(angles[0] / 2)
        apply_1q(psi, n, np.array([[c, -s], [s, c]]), target, controls, ctrl_state)
        return
    cut = _cut(n, target, controls, ctrl_state, ucontrols)
    t = psi.reshape(cut.shape)
    a, b = t[cut.ia], t[cut.ib]
    blocks, order, tshape, full, tix = _ucry_plan(n, target, controls, ctrl_state, ucontrols, BLOCK,
                                                  UCRY_EXPAND_BELOW, UCRY_TABLE_MAX)
    tab = _ucry_table(angles, order, tshape, full, a.dtype)
    c, s = tab[0], tab[1]
    tmp1 = None
    for blk, ti in zip(blocks, tix):
        ab, bb, cb, sb = a[blk], b[blk], c[ti], s[ti]
        if tmp1 is None or tmp1.shape != ab.shape:
            tmp1, tmp2 = _buffer(0, ab.shape, a.dtype), _buffer(1, ab.shape, a.dtype)
        np.multiply(ab, cb, out=tmp1)
        np.multiply(bb, sb, out=tmp2)
        np.subtract(tmp1, tmp2, out=tmp1)  # c a - s b
        np.multiply(ab, sb, out=tmp2)
        np.multiply(bb, cb, out=bb)
        np.add(bb, tmp2, out=bb)  # c b + s a
        np.copyto(ab, tmp1)


@functools.lru_cache(maxsize=4096)
def _matrix_plan(n: int, qubits: tuple, controls: tuple, ctrl_state: int, block: int):
    """How :func:`apply_matrix` walks the state: the layout cut at the gate's qubits and controls, the
    index fixing the controls, the transpose that brings the gate's axes to the front (matrix order:
    ``qubits[k-1]`` first), and the blocks over the remaining axes."""
    special = (*qubits, *controls)
    if len(set(special)) != len(special) or any(not 0 <= q < n for q in special):
        raise ValueError(f"qubits {qubits} and controls {controls} must be distinct qubits of 0..{n - 1}")
    shape, axis = _layout(n, special)
    idx = [slice(None)] * len(shape)
    for j, c in enumerate(controls):
        idx[axis[c]] = (ctrl_state >> j) & 1
    kept = [a for a in range(len(shape)) if not isinstance(idx[a], int)]
    front = [kept.index(axis[q]) for q in reversed(qubits)]
    perm = tuple(front + [a for a in range(len(kept)) if a not in front])
    rest = tuple(shape[kept[a]] for a in perm[len(qubits):])
    blocks = tuple((slice(None),) * len(qubits) + b for b in _chunks(rest, max(1, block >> len(qubits))))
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
    shape, idx, perm, blocks = _matrix_plan(n, qubits, controls, ctrl_state, BLOCK)
    v = psi.reshape(shape)[idx].transpose(perm)
    if THREADS > 1 and n >= PARALLEL_MIN_QUBITS and len(blocks) >= 2 * THREADS:
        step = -(-len(blocks) // THREADS)
        parts = [blocks[i:i + step] for i in range(0, len(blocks), step)]
        list(_pool().map(lambda part: _matrix_blocks(v, u, k, part, psi.dtype), parts))
    else:
        _matrix_blocks(v, u, k, blocks, psi.dtype)


def _matrix_blocks(v, u, k, blocks, dtype) -> None:
    """Gather, multiply and scatter ``blocks`` of the view (this thread's scratch buffers)."""
    dim = 1 << k
    b1 = b2 = None
    for blk in blocks:
        xb = v[blk]
        if b1 is None or b1.shape != xb.shape:
            b1, b2 = _buffer(0, xb.shape, dtype), _buffer(1, xb.shape, dtype)
        np.copyto(b1, xb)
        if k >= SKIP_ZERO_MIN_QUBITS and not b1.any():
            continue  # U 0 = 0: a large matrix costs far more than this one pass over the block
        np.matmul(u, b1.reshape(dim, -1), out=b2.reshape(dim, -1))
        np.copyto(xb, b2)


_pools: dict = {}


def _pool():
    """A thread pool of :data:`THREADS` workers, made once per size (numpy releases the GIL in
    copies and matrix products, so the blocks of one state run on several cores)."""
    if THREADS not in _pools:
        from concurrent.futures import ThreadPoolExecutor

        _pools[THREADS] = ThreadPoolExecutor(THREADS, thread_name_prefix="statevector")
    return _pools[THREADS]


def apply_dense(psi, n, matrix, qubits, controls=(), ctrl_state=0) -> None:
    """Apply a 2^k x 2^k ``matrix`` on ``qubits`` by ``tensordot`` over the reshaped state tensor."""
    view, axis = control_slice(psi, n, controls, ctrl_state)
    k = len(qubits)
    u = np.asarray(matrix, dtype=complex).reshape((2,) * (2 * k))
    t_axes = [axis[q] for q in reversed(qubits)]  # u's input axes carry qubits[k-1], ..., qubits[0]
    res = np.tensordot(u, view, axes=(list(range(k, 2 * k)), t_axes))
    view[...] = np.moveaxis(res, list(range(k)), t_axes)
