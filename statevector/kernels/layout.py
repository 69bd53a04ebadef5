"""The layout machinery every kernel shares: ``psi`` cut at a gate's qubits into few long axes, the
blocks that walk it in cache-sized pieces, per-thread scratch buffers, and the control-satisfied view.

The state of n qubits is a C-ordered complex128 vector ``psi`` of length 2^n, viewed as a tensor of
shape ``(2,) * n`` in which axis ``n - 1 - q`` carries qubit q (little-endian, as in Qiskit). The
kernels read :data:`BLOCK` (and call :func:`scratch`, :func:`chunks`, :func:`cut`) through this
module at call time, so a test that changes one changes it for every kernel.
"""

from __future__ import annotations

import functools
import itertools
import os
import threading
from typing import NamedTuple

import numpy as np

__all__ = ["BLOCK", "scratch", "pool", "Cut", "split_shape", "cut", "chunks", "control_slice"]

#: Complex elements of one half-block processed at a time (keeps the temporaries in L2 cache).
BLOCK = 1 << 14

_scratch = threading.local()
_pools: dict = {}


def pool(threads: int):
    """A thread pool of ``threads`` workers, made once per size and process (numpy's copies and
    products and the compiled kernels release the GIL, so the blocks of one state run on several
    cores). A forked child gets its own: the parent's worker threads do not exist there, and work
    submitted to the parent's pool would wait forever."""
    key = (threads, os.getpid())
    if key not in _pools:
        from concurrent.futures import ThreadPoolExecutor

        _pools[key] = ThreadPoolExecutor(threads, thread_name_prefix="statevector")
    return _pools[key]


def scratch(slot: int, shape: tuple[int, ...], dtype) -> np.ndarray:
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


class Cut(NamedTuple):
    """``psi`` reshaped to ``shape`` (split at the special qubits); ``idx`` fixes the controls."""

    shape: tuple          # gaps between special qubits (length 2^gap) and one axis of 2 per special qubit
    idx: tuple            # controls fixed, everything else ``slice(None)``
    ia: tuple             # ``idx`` with the target cut to its 0 half (kept as a length-1 axis)
    ib: tuple             # ... and to its 1 half
    view_shape: tuple     # shape of ``t[ia]``
    uaxes: tuple          # axis of each multiplexer control (ucry) in ``t[ia]``
    tpos: int             # axis of the target in ``shape``
    lowest: bool          # the target lies below every other special qubit


def split_shape(n: int, special) -> tuple[list, dict]:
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
def cut(n: int, target: int, controls: tuple, ctrl_state: int, ucontrols: tuple = ()) -> Cut:
    special = (target, *controls, *ucontrols)
    if len(set(special)) != len(special) or any(not 0 <= q < n for q in special):
        raise ValueError(f"target {target}, controls {controls} and multiplexer controls {ucontrols} must "
                         f"be distinct qubits of 0..{n - 1}")
    shape, axis = split_shape(n, special)
    idx = [slice(None)] * len(shape)
    for j, c in enumerate(controls):
        idx[axis[c]] = (ctrl_state >> j) & 1
    ia, ib = list(idx), list(idx)
    tpos = axis[target]
    ia[tpos], ib[tpos] = slice(0, 1), slice(1, 2)
    kept = [d for d in range(len(shape)) if not isinstance(idx[d], int)]
    view_shape = tuple(1 if d == tpos else shape[d] for d in kept)
    uaxes = tuple(kept.index(axis[u]) for u in ucontrols)
    return Cut(tuple(shape), tuple(idx), tuple(ia), tuple(ib), view_shape, uaxes, tpos,
                target == min(special))


@functools.lru_cache(maxsize=4096)
def chunks(shape: tuple, block: int, keep: int | None = None) -> tuple:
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

