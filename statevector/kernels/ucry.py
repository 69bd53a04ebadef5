"""The uniformly controlled RY (a multiplexor): RY(angles[i]) on the target where the multiplexer
controls read i, in one blocked, vectorised pass over the state."""

from __future__ import annotations

import functools

import numpy as np

from . import compiled, layout
from .onequbit import apply_1q

__all__ = ["apply_ucry", "UCRY_EXPAND_BELOW", "UCRY_TABLE_MAX", "UCRY_FULL_MAX_QUBITS"]

#: An uncontrolled ucry on a state of at most this many qubits goes through two tables as long as the
#: state (:func:`_ucry_full`: three numpy calls instead of the blocked form's seven on the halves).
UCRY_FULL_MAX_QUBITS = 12

#: :func:`apply_ucry` expands its cos/sin tables over the trailing axes when the contiguous run below
#: its lowest multiplexer control is shorter than this (so numpy's inner loop stays long) ...
UCRY_EXPAND_BELOW = 64
#: ... unless the expanded table would hold more than this many entries.
UCRY_TABLE_MAX = 1 << 18



@functools.lru_cache(maxsize=1024)
def _ucry_plan(n, target, controls, ctrl_state, ucontrols, block: int, expand_below: int, table_max: int):
    """How :func:`apply_ucry` walks ``t[cut.ia]``: its blocks, the transpose and shape that make the
    2^k table (index ``sum_j b(ucontrols[j]) 2^j``) broadcast over the view (length 2 on the
    multiplexer-control axes, 1 elsewhere), the shape it is expanded to, and each block's index into it.

    The table is expanded (materialised) over the axes that a block spans when the contiguous run
    below the lowest multiplexer control is shorter than ``expand_below``, so that numpy's inner loop
    runs over the whole block rather than over that short run; not if it would exceed ``table_max``."""
    cut = layout.cut(n, target, controls, ctrl_state, ucontrols)
    vshape, k = cut.view_shape, len(cut.uaxes)
    order = tuple(sorted(range(k), key=lambda i: cut.uaxes[k - 1 - i]))  # table axis i: ucontrols[k-1-i]
    tshape = [1] * len(vshape)
    for ax in cut.uaxes:
        tshape[ax] = 2
    tshape = tuple(tshape)
    blocks = layout.chunks(vshape, block)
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
    if angles.size == 1 << len(ucontrols) and target not in ucontrols \
            and compiled.try_apply_ucry(psi, n, angles, target, ucontrols, controls, ctrl_state):
        return
    if not controls and n <= UCRY_FULL_MAX_QUBITS and psi.dtype == np.complex128:
        _ucry_full(psi, n, angles, target, ucontrols)
        return
    cut = layout.cut(n, target, controls, ctrl_state, ucontrols)
    t = psi.reshape(cut.shape)
    a, b = t[cut.ia], t[cut.ib]
    blocks, order, tshape, full, tix = _ucry_plan(n, target, controls, ctrl_state, ucontrols, layout.BLOCK,
                                                  UCRY_EXPAND_BELOW, UCRY_TABLE_MAX)
    tab = _ucry_table(angles, order, tshape, full, a.dtype)
    c, s = tab[0], tab[1]
    tmp1 = None
    for blk, ti in zip(blocks, tix):
        ab, bb, cb, sb = a[blk], b[blk], c[ti], s[ti]
        if tmp1 is None or tmp1.shape != ab.shape:
            tmp1, tmp2 = layout.scratch(0, ab.shape, a.dtype), layout.scratch(1, ab.shape, a.dtype)
        np.multiply(ab, cb, out=tmp1)
        np.multiply(bb, sb, out=tmp2)
        np.subtract(tmp1, tmp2, out=tmp1)  # c a - s b
        np.multiply(ab, sb, out=tmp2)
        np.multiply(bb, cb, out=bb)
        np.add(bb, tmp2, out=bb)  # c b + s a
        np.copyto(ab, tmp1)



def _full_tables(angles: np.ndarray, n: int, target: int, ucontrols: tuple) -> tuple:
    """Per float of the state's float view: cos(angle/2), and -sin (target bit 0) or +sin (bit 1) of
    the angle its multiplexer controls select; for targets <= 2 also the index of each float's partner
    (the amplitude with the target bit flipped). Memoised like :func:`_ucry_table`."""
    key = ("full", angles.tobytes(), n, target, ucontrols)
    tab = _UCRY_TABLES.get(key)
    if tab is not None:
        return tab
    idx = np.arange(1 << n)
    sel = np.zeros(1 << n, dtype=np.intp)
    for j, u in enumerate(ucontrols):
        sel |= ((idx >> u) & 1) << j
    half = angles * 0.5
    cos = np.repeat(np.cos(half)[sel], 2)
    sin = np.repeat(np.sin(half)[sel] * (((idx >> target) & 1) * 2.0 - 1.0), 2)
    perm = None
    if target <= 2:  # a reversed view of runs this short is slower than one gather
        partner = 2 * (idx ^ (1 << target))
        perm = np.empty(2 << n, dtype=np.intp)
        perm[0::2], perm[1::2] = partner, partner + 1
    for arr in (cos, sin, perm):
        if arr is not None:
            arr.setflags(write=False)
    if len(_UCRY_TABLES) >= _UCRY_TABLES_MAX:
        _UCRY_TABLES.pop(next(iter(_UCRY_TABLES)))
    tab = _UCRY_TABLES[key] = (cos, sin, perm)
    return tab


def _ucry_full(psi, n, angles, target, ucontrols) -> None:
    """``x <- cos * x + (+-sin) * partner(x)`` on the float view of the whole state (small states)."""
    if target in ucontrols or any(not 0 <= q < n for q in (target, *ucontrols)) \
            or len(set(ucontrols)) != len(ucontrols) or angles.size != 1 << len(ucontrols):
        raise ValueError(f"target {target} and multiplexer controls {ucontrols} must be distinct qubits of "
                         f"0..{n - 1}, with 2^{len(ucontrols)} angles (got {angles.size})")
    cos, sin, perm = _full_tables(angles, n, target, ucontrols)
    x = psi.view(np.float64)
    tmp = layout.scratch(0, x.shape, np.float64)
    if perm is not None:
        np.take(x, perm, out=tmp)
        tmp *= sin
    else:
        run = 2 << target
        np.multiply(sin.reshape(-1, 2, run), x.reshape(-1, 2, run)[:, ::-1], out=tmp.reshape(-1, 2, run))
    x *= cos
    x += tmp
