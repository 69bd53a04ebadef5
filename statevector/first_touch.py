"""A circuit's first gates on |0...0>: run on the qubits they have touched so far, in a small state.

On |0...0> (``psi[0]`` the only non-zero amplitude) every amplitude with a 1 on a qubit no gate has
touched yet stays zero. :func:`statevector.simulate.run_circuit` already runs the first gates on a prefix
``psi[:2^w]`` while they touch only the lowest ``w`` qubits; a circuit that starts on its highest qubit
(GHZ as the generators write it: ``h q[n-1]`` then a ladder of ``cx`` downwards) gets nothing from that.
Here the qubits are taken in the order the gates first touch them, whatever their indices:

1. the *phase*: the instructions from the start up to the last one that leaves at least
   :data:`FREE_QUBITS` qubits untouched, each qubit relabelled by its rank in first-touch order, run as a
   circuit on the ``w``-qubit state ``psi[:2^w]`` (``w``: how many qubits the phase touches);
2. :func:`place`: amplitude ``i`` of that small state moves to the index whose bit ``touched[j]`` is bit
   ``j`` of ``i`` (the others 0), one strided copy of ``2^w`` amplitudes, the rest of ``psi`` zero;
3. the *rest* of the circuit on the whole state, as before.

Exact: every gate acts on the same amplitudes it would act on in the whole state, the untouched ones
being zero. Used where it saves at least :data:`MIN_SAVED_PASSES` passes over the state against the
prefix ``run_circuit`` takes anyway (:func:`start_for`), and only when ``psi`` is |0...0> up to a factor
(:func:`can_start`: a read of the state).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from .apply_gate import flat_size
from .instruction import Instruction
from .kernels import compiled as _compiled
from .lowering import circuit_entries

__all__ = ["FREE_QUBITS", "MIN_SAVED_PASSES", "MIN_QUBITS", "Start", "start_for", "can_start", "place"]

#: The phase ends before the instruction that would leave fewer than this many qubits untouched: its
#: state is at most a quarter of the whole, so :func:`place`'s copy costs less than one pass.
FREE_QUBITS = 2
#: A phase is run where it saves at least this many passes over the state (each gate's share of the
#: state it no longer visits, summed) against ``run_circuit``'s own prefix: its costs are the check
#: that the state is |0...0> (one read) and :func:`place` (a copy of a quarter of the state at most).
MIN_SAVED_PASSES = 2.0
#: ... on states of at least this many qubits (below it, the two extra calls cost more than the gates).
MIN_QUBITS = 12


class Circuit:
    """The instructions of a phase or of the rest: what ``run_circuit`` runs (with weak references, so
    that their plans and programs are cached as a circuit's are)."""

    __slots__ = ("data", "num_qubits", "__weakref__")

    def __init__(self, data: list, num_qubits: int):
        self.data, self.num_qubits = data, num_qubits


class Start(NamedTuple):
    """A circuit split for |0...0>: ``phase`` on ``len(touched)`` qubits (qubit j of it is state qubit
    ``touched[j]``), then ``rest`` on the circuit's own qubits."""

    phase: Circuit
    rest: Circuit
    touched: tuple


#: ``id(circuit) -> (weak reference, {key: (snapshot of its instructions, Start or None)})``.
_starts: dict = {}


def start_for(circuit, n: int, qubits=None) -> Start | None:
    """The :class:`Start` of ``circuit`` on an n-qubit state (its qubit q on state qubit ``qubits[q]``),
    or None where it saves less than :data:`MIN_SAVED_PASSES`; made once per circuit and mapping and
    kept while its instruction list holds the same instructions."""
    if n < MIN_QUBITS:
        return None
    entries = circuit_entries(_starts, circuit)
    snapshot = tuple(circuit.data)
    key = (n, circuit.num_qubits, None if qubits is None else tuple(qubits))
    hit = entries.get(key) if entries is not None else None
    if hit is not None and hit[0] == snapshot:
        start, saved = hit[1]
    else:
        start, saved = _split(snapshot, circuit.num_qubits, n, list(range(circuit.num_qubits))
                              if qubits is None else list(qubits))
        if entries is not None:
            entries[key] = (snapshot, (start, saved))
    return start if saved >= MIN_SAVED_PASSES else None


def _split(data, num_qubits: int, n: int, mapping: list) -> tuple[Start | None, float]:
    """The :class:`Start` (None without a gate to run in it) and the passes over the state it saves."""
    rank: dict = {}  # state qubit -> its rank in first-touch order
    phase: list = []
    high = 0  # the width of run_circuit's own prefix: 1 + the highest state qubit touched so far
    saved = 0.0  # passes over the state saved against that prefix
    end = len(data)  # where the rest begins
    for k, inst in enumerate(data):
        if inst.kind == "barrier" and inst.condition is None:
            continue  # does nothing to the state
        if not inst.is_unitary:
            end = k
            break
        state_qubits = [mapping[q] for q in inst.qubits]
        new = [s for s in dict.fromkeys(state_qubits) if s not in rank]
        if len(rank) + len(new) > n - FREE_QUBITS:
            end = k
            break
        for s in new:
            rank[s] = len(rank)
        high = max(high, 1 + max(state_qubits, default=-1))
        saved += flat_size(inst.operation) * (2.0 ** (high - n) - 2.0 ** (len(rank) - n))
        phase.append(Instruction(inst.operation, tuple(rank[s] for s in state_qubits)))
    if not phase:
        return None, 0.0
    return Start(Circuit(phase, len(rank)), Circuit(list(data[end:]), num_qubits), tuple(rank)), saved


def can_start(psi: np.ndarray) -> bool:
    """Whether psi is |0...0> up to a factor (every amplitude but the first zero) and C-contiguous (so
    that :func:`place` writes into it)."""
    if not psi.flags.c_contiguous:
        return False
    return not psi.view(np.float64)[2:].any() if psi.dtype == np.complex128 else not psi[1:].any()


def place(psi: np.ndarray, n: int, touched: tuple, compiled: bool | None = None) -> None:
    """Move the phase's small state ``psi[:2^w]`` (``w = len(touched)``; its bit j on state qubit
    ``touched[j]``) to its places in the n-qubit ``psi``, every other amplitude zero: one compiled pass
    (:func:`_deposit`, when numba is installed and the compiled kernels are on; ``compiled`` True/False
    forces it) or numpy's strided copy of the transposed small state (the reference)."""
    w = len(touched)
    small = psi[:1 << w].copy()
    psi[:1 << w] = 0
    kernel = _deposit_kernel() if compiled is not False and _compiled.ENABLED else None
    if compiled and kernel is None:
        raise ValueError("compiled=True, but numba is not installed or the compiled kernels are off")
    if kernel is not None and psi.dtype == np.complex128:
        kernel(psi, small, _tables(touched))
        return
    # psi as an n-axis tensor (axis 0: qubit n-1); the untouched axes at 0 leave the touched ones, in
    # descending qubit order; the small state's axis a is its bit w-1-a
    view = psi.reshape((2,) * n)[tuple(slice(None) if q in touched else 0 for q in range(n - 1, -1, -1))]
    order = sorted(range(w), key=lambda j: -touched[j])  # the small state's bit on each view axis
    view[...] = small.reshape((2,) * w).transpose([w - 1 - j for j in order])


@functools.lru_cache(maxsize=64)
def _tables(touched: tuple) -> np.ndarray:
    """``(2, ceil(w / 8), 256)`` for the k-th amplitude of the touched subspace in index order (bit p of
    k on the p-th lowest touched qubit): row t of ``[0]`` maps byte t of k to its bits of the state
    index, of ``[1]`` to its bits of the small state's index (bit j on state qubit ``touched[j]``)."""
    w = len(touched)
    v = np.arange(256, dtype=np.int64)
    out = np.zeros((2, (w + 7) // 8, 256), dtype=np.int64)
    for p, q in enumerate(sorted(touched)):
        bit = (v >> (p % 8)) & 1
        out[0, p // 8] |= bit << q
        out[1, p // 8] |= bit << touched.index(q)
    return out


_kernel = None


def _deposit_kernel():
    """The compiled deposit loop; None without numba."""
    global _kernel
    if _kernel is None:
        try:
            from numba import njit
        except ImportError:
            _kernel = False
        else:
            @njit(cache=True, nogil=True)
            def deposit(psi, small, tables):  # pragma: no cover (compiled)
                """psi[index of k] = small[small index of k], k in index order (the writes in order,
                the reads within the small state), both indices from the bytes of k through
                ``tables``."""
                m = small.size
                dst = tables[0]
                src = tables[1]
                for hi in range(0, m, 256):
                    d = 0
                    s = 0
                    for t in range(1, dst.shape[0]):
                        d |= dst[t, (hi >> (8 * t)) & 255]
                        s |= src[t, (hi >> (8 * t)) & 255]
                    for lo in range(min(256, m)):
                        psi[d | dst[0, lo]] = small[s | src[0, lo]]
            _kernel = deposit
    return _kernel or None
