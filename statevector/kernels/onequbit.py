"""One-qubit kernels: a 2x2 matrix on one qubit (three exact BLAS / element-wise forms), a diagonal on
k qubits by broadcasting, and the exchange of two slices (swap)."""

from __future__ import annotations

import functools

import numpy as np

from . import layout

__all__ = ["apply_1q", "apply_diagonal", "apply_swap", "KRON_MAX_QUBIT", "MATMUL_MIN_INNER"]

#: Targets ``q <= KRON_MAX_QUBIT`` (below every control) use the row form ``x @ kron(U, I_{2^q})``.
KRON_MAX_QUBIT = 2
#: A complex (non-real) 2x2 matrix uses ``U @ x`` once the run below the target is this long.
MATMUL_MIN_INNER = 1 << 8
#: :func:`apply_ucry` expands its cos/sin tables over the trailing axes when the contiguous run below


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


def _apply_matmul(psi, u: np.ndarray, cut: layout.Cut) -> None:
    """Target below every control: ``U @ x`` per block over ``(..., 2, run)``, on the float view (the
    run doubled) when U is real."""
    shape = cut.shape if cut.tpos < len(cut.shape) - 1 else cut.shape + (1,)  # (..., 2, run)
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
        a, b = t[cut.ia], t[cut.ib]
        tmp = None
        for blk in layout.chunks(a.shape, layout.BLOCK):
            ab, bb = a[blk], b[blk]
            if tmp is None or tmp.shape != ab.shape:
                tmp = layout.scratch(0, ab.shape, a.dtype)
            np.copyto(tmp, ab)
            np.copyto(ab, bb)
            np.copyto(bb, tmp)
        return
    real = u00.imag == u01.imag == u10.imag == u11.imag == 0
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

