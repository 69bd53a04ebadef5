"""One-qubit kernels: a 2x2 matrix on one qubit (three exact BLAS / element-wise forms), a diagonal on
k qubits by broadcasting, and the exchange of two slices (swap)."""

from __future__ import annotations

import functools

import numpy as np

from . import compiled, layout

__all__ = ["apply_1q", "apply_diagonal", "apply_swap", "KRON_MAX_QUBIT", "KRON_MAX_QUBIT_COMPLEX",
           "MATMUL_MIN_INNER", "TRANSPOSED_MIN_QUBITS", "TRANSPOSED_MIN_INNER", "TRANSPOSED_MAX_INNER",
           "SMALL_MATMUL_MAX_QUBITS", "SMALL_MATMUL_MIN_INNER"]

#: Targets ``q <= KRON_MAX_QUBIT`` (below every control) use the row form ``x @ kron(U, I_{2^q})`` for
#: a real 2x2 matrix, ``q <= KRON_MAX_QUBIT_COMPLEX`` for a complex one. Measured (one BLAS thread,
#: benchmarks/README.md, "kernel choice by target position"): at 10-22 qubits the row form wins for
#: real matrices up to q = 2 (q = 3: 2.1x the copy floor at 22 qubits against the matmul form's 1.6x)
#: and for complex ones up to q = 3 (at 22 qubits 2.1x against the element-wise form's 2.8x).
KRON_MAX_QUBIT = 2
KRON_MAX_QUBIT_COMPLEX = 3
#: A complex (non-real) 2x2 matrix uses ``U @ x`` once the run below the target is this long (q >= 6:
#: at 10-18 qubits 0.8x the element-wise form's time, at 22 even).
MATMUL_MIN_INNER = 1 << 6
#: A complex 2x2 on a target below every control with a run of TRANSPOSED_MIN_INNER..TRANSPOSED_MAX_INNER
#: amplitudes below it, on a state of at least TRANSPOSED_MIN_QUBITS qubits, goes through one GEMM per
#: block on the block transposed to (2, ..., run) (:func:`_apply_transposed`): at 14-22 qubits 0.7-0.8x
#: the element-wise form's time for q = 4-6, even with ``U @ x`` at q = 7; slower below 14 qubits.
TRANSPOSED_MIN_QUBITS = 14
TRANSPOSED_MIN_INNER = 1 << 4
TRANSPOSED_MAX_INNER = 1 << 7
#: On a state of at most SMALL_MATMUL_MAX_QUBITS qubits a complex 2x2 with a run of at least
#: SMALL_MATMUL_MIN_INNER below its target is one unblocked ``x[...] = U @ x`` (no scratch, no blocks:
#: 4-7 us at 10 qubits where the blocked forms take 10-13 us).
SMALL_MATMUL_MAX_QUBITS = 10
SMALL_MATMUL_MIN_INNER = 1 << 5
#: X on a target below every control, with at most this many amplitudes below it, swaps runs viewed as
#: single elements (:func:`_swap_halves`).
SWAP_RUN_MAX = 8
#: ... on states of at least this many qubits (below, the extra views cost more than the short runs).
SWAP_RUN_MIN_QUBITS = 12
#: Bytes of each slice that one block of the X swap moves (three copies of it stay in L2 cache).
SWAP_SPAN_BYTES = 1 << 17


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


def _apply_rows(psi, n, coeffs, qubit, cut: layout.Cut) -> None:
    """Target below every control and ``qubit <= KRON_MAX_QUBIT``: one real matmul per block."""
    width = 2 << qubit  # complex amplitudes per row: the target bit and the run below it
    shape = cut.shape[:cut.tpos] + (2 * width,)
    x = psi.view(np.float64).reshape(shape)[cut.idx[:cut.tpos]]
    m = _row_matrix(coeffs, width)
    blocks = layout.chunks(x.shape, max(1, 2 * layout.BLOCK // width), x.ndim - 1)
    tmp = None
    for blk in blocks:
        xb = x[blk]
        if tmp is None or tmp.shape != xb.shape:  # only the last block may be shorter
            tmp = layout.scratch(0, xb.shape, np.float64)
        np.matmul(xb, m, out=tmp)
        np.copyto(xb, tmp)


def _pair_shape(cut: layout.Cut) -> tuple:
    """The cut's shape ending ``(..., 2, run)``: the target's axis, then the run below it (1 at q = 0)."""
    return cut.shape if cut.tpos < len(cut.shape) - 1 else cut.shape + (1,)


def _apply_matmul(psi, u: np.ndarray, cut: layout.Cut) -> None:
    """Target below every control: ``U @ x`` per block over ``(..., 2, run)``, on the float view (the
    run doubled) when U is real."""
    shape = _pair_shape(cut)  # (..., 2, run)
    if u.dtype == np.float64:
        x = psi.view(np.float64).reshape(shape[:-1] + (2 * shape[-1],))[cut.idx]
        block = 2 * layout.BLOCK
    else:
        x = psi.reshape(shape)[cut.idx]
        block = layout.BLOCK
    blocks = layout.chunks(x.shape, block, x.ndim - 2)
    tmp = None
    for blk in blocks:
        xb = x[blk]
        if tmp is None or tmp.shape != xb.shape:
            tmp = layout.scratch(0, xb.shape, u.dtype)
        np.matmul(u, xb, out=tmp)
        np.copyto(xb, tmp)


def _apply_transposed(psi, u: np.ndarray, cut: layout.Cut) -> None:
    """Target below every control, complex U: each block ``(..., 2, run)`` is copied to scratch as
    ``(2, ..., run)``, multiplied by U in one GEMM (2 x 2 by 2 x block/2) and copied back: three passes
    over a cache-resident block where the element-wise form makes seven and ``U @ x`` one small GEMM
    per run."""
    shape = _pair_shape(cut)
    x = psi.reshape(shape)[cut.idx]  # (..., 2, run): the target axis is followed by the run
    tmp = out = None
    for blk in layout.chunks(x.shape, max(1, layout.BLOCK // 2), x.ndim - 2):  # BLOCK amplitudes a block
        moved = np.moveaxis(x[blk], -2, 0)  # a view: writing it writes psi
        if tmp is None or tmp.shape != moved.shape:
            tmp = layout.scratch(0, moved.shape, psi.dtype)
            out = layout.scratch(1, (2, moved.size // 2), psi.dtype)
        np.copyto(tmp, moved)
        np.matmul(u, tmp.reshape(2, -1), out=out)
        np.copyto(moved, out.reshape(moved.shape))


def _apply_elementwise(a, b, u00, u01, u10, u11) -> None:
    """``(a, b) <- (u00 a + u01 b, u10 a + u11 b)`` block by block through two scratch temporaries."""
    tmp1 = None
    if u00 == u01 == u10 == -u11:  # H: (a + b, a - b) * u00
        for blk in layout.chunks(a.shape, layout.BLOCK):
            ab, bb = a[blk], b[blk]
            if tmp1 is None or tmp1.shape != ab.shape:
                tmp1 = layout.scratch(0, ab.shape, a.dtype)
            np.add(ab, bb, out=tmp1)
            np.subtract(ab, bb, out=bb)
            np.multiply(tmp1, u00, out=ab)
            np.multiply(bb, u00, out=bb)
        return
    for blk in layout.chunks(a.shape, layout.BLOCK):
        ab, bb = a[blk], b[blk]
        if tmp1 is None or tmp1.shape != ab.shape:
            tmp1, tmp2 = layout.scratch(0, ab.shape, a.dtype), layout.scratch(1, ab.shape, a.dtype)
        np.multiply(ab, u00, out=tmp1)
        np.multiply(bb, u01, out=tmp2)
        np.add(tmp1, tmp2, out=tmp1)
        np.multiply(ab, u10, out=tmp2)
        np.multiply(bb, u11, out=bb)
        np.add(bb, tmp2, out=bb)
        np.copyto(ab, tmp1)


@functools.lru_cache(maxsize=1024)
def _run_cut(n, qubit, controls, ctrl_state, itemsize) -> tuple:
    """The void dtype of one run of ``2^qubit`` amplitudes and the cut of the state seen as such runs."""
    item = np.dtype((np.void, itemsize << qubit))
    return item, layout.cut(n - qubit, 0, tuple(c - qubit for c in controls), ctrl_state)


def _swap_halves(psi, n, qubit, controls, ctrl_state, cut: layout.Cut) -> None:
    """X (optionally controlled): exchange the target's 0 and 1 slices through scratch, block by block.

    When the target lies below every control and the run below it is short (2^qubit <=
    :data:`SWAP_RUN_MAX` amplitudes), each slice is a long list of short runs, which numpy would copy
    one run at a time (2-3x the copy floor at qubits 1-3 of 22). Such a run is then viewed as one
    opaque element of ``2^qubit`` amplitudes (a void dtype), so that each slice is a plain strided
    vector: the same bytes move, in long loops. Blocks span about :data:`SWAP_SPAN_BYTES`.
    """
    if cut.lowest and 0 < qubit and 1 << qubit <= SWAP_RUN_MAX and n >= SWAP_RUN_MIN_QUBITS \
            and psi.flags.c_contiguous:
        item, cut = _run_cut(n, qubit, controls, ctrl_state, psi.itemsize)
        t = psi.reshape(-1).view(item).reshape(cut.shape)
    else:
        item = psi.dtype
        t = psi.reshape(cut.shape)
    a, b = t[cut.ia], t[cut.ib]
    tmp = None
    for blk in layout.chunks(a.shape, max(1, SWAP_SPAN_BYTES // item.itemsize)):
        ab, bb = a[blk], b[blk]
        if tmp is None or tmp.shape != ab.shape:
            tmp = layout.scratch(0, ab.shape, item)
        np.copyto(tmp, ab)
        np.copyto(ab, bb)
        np.copyto(bb, tmp)


def apply_1q(psi, n, matrix, qubit, controls=(), ctrl_state=0) -> None:
    """Apply a 2x2 ``matrix`` on ``qubit`` (optionally controlled), in place."""
    cut = layout.cut(n, qubit, tuple(controls), ctrl_state)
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
        if not compiled.try_apply_1q(psi, n, coeffs, qubit, controls, ctrl_state, "x"):
            _swap_halves(psi, n, qubit, tuple(controls), ctrl_state, cut)
        return
    real = u00.imag == u01.imag == u10.imag == u11.imag == 0
    if compiled.try_apply_1q(psi, n, coeffs, qubit, controls, ctrl_state, "real" if real else "complex"):
        return
    if cut.lowest and psi.dtype == np.complex128:
        if qubit <= (KRON_MAX_QUBIT if real else KRON_MAX_QUBIT_COMPLEX):
            _apply_rows(psi, n, coeffs, qubit, cut)
            return
        if real:
            _apply_matmul(psi, np.array([[u00.real, u01.real], [u10.real, u11.real]]), cut)
            return
        if n <= SMALL_MATMUL_MAX_QUBITS and 1 << qubit >= SMALL_MATMUL_MIN_INNER:
            shape = _pair_shape(cut)
            x = psi.reshape(shape)[cut.idx]  # (..., 2, run)
            x[...] = np.matmul(np.array([[u00, u01], [u10, u11]]), x)
            return
        if n >= TRANSPOSED_MIN_QUBITS and TRANSPOSED_MIN_INNER <= 1 << qubit <= TRANSPOSED_MAX_INNER:
            _apply_transposed(psi, np.array([[u00, u01], [u10, u11]]), cut)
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
    view, axis = layout.control_slice(psi, n, controls, ctrl_state)
    view *= _broadcast(np.asarray(diag, dtype=complex), list(qubits), axis, view.ndim)


def apply_swap(psi, n, q1, q2, controls=(), ctrl_state=0) -> None:
    """Exchange the |..0_q1..1_q2..> and |..1_q1..0_q2..> slices."""
    view, axis = layout.control_slice(psi, n, controls, ctrl_state)
    i01 = [slice(None)] * view.ndim
    i10 = [slice(None)] * view.ndim
    i01[axis[q1]], i01[axis[q2]] = slice(0, 1), slice(1, 2)
    i10[axis[q1]], i10[axis[q2]] = slice(1, 2), slice(0, 1)
    s01, s10 = view[tuple(i01)], view[tuple(i10)]
    tmp = s01.copy()
    s01[...] = s10
    s10[...] = tmp

