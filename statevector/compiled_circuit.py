"""Small circuits at compiled speed: a circuit lowered once to arrays and run in one compiled loop.

On a state of a few qubits a gate is a few hundred multiply-adds, and the numpy kernels' cost is their
Python dispatch (20-50 us a gate at 6-10 qubits in benchmarks/bench_small.py, loaded). Here a
circuit's instruction list is *lowered* once to a :class:`~statevector.lowering.Program` (arrays: an
op code, qubits, a control mask and value, coefficients per gate; what lowers and what is refused is
:mod:`statevector.lowering`) and one numba-compiled loop applies every gate to the state in turn
(:func:`run_program`), with no Python between gates; while the gates so far touch only the lowest w
qubits of a state zero beyond its first 2^w amplitudes (|0...0>), they run on that prefix. A circuit
that does not lower runs through the numpy kernels of :func:`statevector.simulate.run_circuit`; that
numpy path is the reference every lowered gate kind is tested against
(tests/statevector/test_compiled_circuit.py). ``lower``, ``refusal``, ``program_for``, ``Program`` and
the ``MAX_*_QUBITS`` limits are importable from here as before the lowering had its own module.

**Parameter sweeps.** A lowered program may carry *parameter slots*: a parameterised standard gate (``rx
ry rz p u``, controlled or not) keeps its op code and reads its 2x2 from row s of a ``(sets, slots, 4)``
array of matrices evaluated for every parameter set at once (:func:`statevector.sweep.slot_matrices`,
vectorised numpy). :func:`run_sweep` then runs the program once per set inside one compiled call, each
state left in a row of a ``(sets, 2^n)`` array: every set's state stays in cache for its whole circuit;
:func:`sweep_pauli_terms` reads an observable's Pauli terms from each state right after its run instead
(no states kept), which is what :class:`~statevector.estimator.Estimator` runs.

**Where it is used.** :func:`statevector.simulate.run_circuit` takes ``compiled=None`` (the default:
states of at most :data:`MAX_QUBITS` qubits, when numba is installed and the kernels are not turned off
by ``QUANTFPFLOW_KERNELS=numpy``), ``True`` (required: an error naming what does not lower) or
``False`` (never); so do :class:`~statevector.estimator.Estimator` (``compiled=``) and the sweeps. The
threshold and the fusion rule of :func:`fusion_pays` were measured with
``benchmarks/bench_small.py`` (benchmarks/README.md, "Small circuits").
"""

from __future__ import annotations

import itertools

import numpy as np

from .kernels import compiled as _compiled
from .kernels import layout
from .lowering import (
    CPLX1,
    DIAG,
    DIAG1,
    MAX_DENSE_QUBITS,
    MAX_GATE_QUBITS,
    REAL1,
    SWAP,
    UCRY,
    Program,
    X,
    lower,
    program_for,
    refusal,
)

__all__ = ["MAX_QUBITS", "MAX_GATE_QUBITS", "MAX_DENSE_QUBITS", "Program", "lower", "refusal", "available",
           "use_compiled", "run_program", "run_sweep", "sweep_pauli_terms", "fusion_pays",
           "FUSION_MIN_QUBITS", "program_for"]

#: States of at most this many qubits go through the compiled program by default (``compiled=None``).
MAX_QUBITS = 14
#: From this many qubits on, :func:`run_program` splits the state over
#: :data:`statevector.kernels.compiled.LOOP_THREADS` threads (``statevector.threads``; 1: the calling
#: thread only), as the numpy path's 1-qubit loops do from
#: :data:`~statevector.kernels.compiled.LOOP_THREADS_MIN_QUBITS`: chunks of the state with its top
#: :data:`CHUNK_BITS` qubits fixed, taken by the threads dynamically. At 24 qubits (2 cores, load 8-9)
#: two threads took 0.67-0.77x one thread's time on dj, wstate, qft, hhl and vqe_su2, with 1, 2 or 3 fixed
#: qubits alike (within 5 %); 3 gives the threads 8 chunks to balance a busy core with. With the
#: cache-blocked runs (below) the split pays from 20 qubits: one thread's time / two threads' on
#: modular_adder, qft, hhl, qnn, vqe_two_local and ghz (best of 5, three niced training runs on the same 2
#: cores) 0.93-1.49 at 20 qubits, 1.01-1.87 at 22, 0.44-1.02 at 16 and 0.71-1.29 at 18
#: (benchmarks/README.md, "Two threads from 20 qubits in the compiled program").
THREADS_MIN_QUBITS = 20
CHUNK_BITS = 3
#: From this many qubits on, runs of gates below :data:`CACHE_BITS` qubits go chunk by chunk of
#: 2^CACHE_BITS amplitudes (:func:`_run_chunked`), whatever the threads. Measured on MQT Bench files
#: (benchmarks/README.md, "Cache-blocked runs"): 1.0-2.4x faster at 20-24 qubits (a state of 16 MB and
#: more), within noise at 18-19, 0.66-1.05x at 16 (the state stays in cache without it).
CACHE_MIN_QUBITS = 20
#: 2^15 amplitudes: 512 KiB, a core's L2 (at 22 qubits 13-17 bits gave the same within ~15 %, 12 less).
CACHE_BITS = 15
#: A run of chunks is cut into at most this many ranges per thread.
RANGES_PER_THREAD = 4


# ---- when ------------------------------------------------------------------------------------------------
#: On the compiled path fusion is on by default from this state size only. Measured with
#: benchmarks/bench_small.py (benchmarks/README.md, "Small circuits"): at 6-14 qubits fusion forced on
#: the compiled program (its planning included, as a first run pays it) was 1.2-6.1x slower than the
#: program unfused on 17 of the 20 circuits of the corpus, even on two (0.97, 0.98) and faster on QFT
#: at 14 qubits only (0.77: its controlled phases merge into diagonals); so up to :data:`MAX_QUBITS`
#: the default never fuses, which is never slower than unfused, and ``fusion=True`` still forces it.
FUSION_MIN_QUBITS = MAX_QUBITS + 1


def fusion_pays(n: int) -> bool:
    """The compiled path's default fusion decision for an n-qubit state (``run_circuit(fusion=None)``)."""
    return n >= FUSION_MIN_QUBITS


def available() -> bool:
    """True when the compiled program can run: numba installed and the kernels not turned off
    (``QUANTFPFLOW_KERNELS=numpy`` or :data:`statevector.kernels.compiled.ENABLED` False)."""
    if not _compiled.ENABLED or _compiled.ENVIRONMENT_ERROR is not None:
        return False
    return _kernels() is not False


def use_compiled(n: int, compiled) -> bool:
    """Whether ``run_circuit(compiled=...)`` tries the compiled program on an n-qubit state: ``None``
    (auto) for ``n <= MAX_QUBITS`` when :func:`available`; ``True`` always (an error if numba is
    missing); ``False`` never."""
    if _compiled.ENVIRONMENT_ERROR is not None and n >= _compiled.MIN_QUBITS:
        raise ValueError(_compiled.ENVIRONMENT_ERROR)  # refused where the compiled kernels' choice is
    if compiled is None:
        return n <= MAX_QUBITS and available()
    if not isinstance(compiled, bool):
        raise ValueError(f"compiled must be True, False or None, got {compiled!r}")
    if compiled and not available():
        raise ValueError("compiled=True needs numba (pip install quantfpflow[fast]) and the compiled "
                         "kernels turned on (QUANTFPFLOW_KERNELS unset or 'compiled')")
    return compiled


# ---- the compiled loop -------------------------------------------------------------------------------------
_built = None


def _kernels():
    global _built
    if _built is None:
        try:
            _built = _build()
        except ImportError:
            _built = False
    return _built


def _build():
    from numba import njit

    if not _compiled.available():
        raise ImportError("numba")
    pairs, pairs_complex, swap, _, pairs_q0, pairs_complex_q0, pairs_complex_q1 = _compiled._kernels
    jit = njit(cache=True, nogil=True, fastmath={"contract"})

    @njit(inline="always")
    def bit_positions(special, pos):  # pragma: no cover
        """The set bits of ``special`` into pos[0..], ascending; their number."""
        nspec = 0
        for q in range(63):
            if (special >> q) & 1:
                pos[nspec] = q
                nspec += 1
        return nspec

    @njit(inline="always")
    def insert_zeros(i, pos, nspec):  # pragma: no cover
        """i with a 0 bit inserted at each of the ascending positions pos[:nspec]: the counter i runs
        over the indices whose bits at those positions are 0."""
        for j in range(nspec):
            q = pos[j]
            i = ((i >> q) << (q + 1)) | (i & ((1 << q) - 1))
        return i

    @jit
    def diagonal_k(psi, size, k, qs, cm, cv, d, pos):  # pragma: no cover
        """diag(d) on the k qubits qs (gate-local index bit j = qubit qs[j]) of psi[:size] under the
        controls (cm, cv): per run start (the bits of the qubits and controls cleared), each of the 2^k
        runs of 2^m contiguous amplitudes (m the lowest of those bits) scaled by its factor, one
        factor of exactly 1 skipped (was a bit gather per amplitude)."""
        special = cm
        for j in range(k):
            special |= 1 << qs[j]
        nspec = bit_positions(special, pos)
        m = pos[0]
        run = 1 << m
        dim = 1 << k
        offs = np.empty(dim, dtype=np.int64)
        for v in range(dim):
            idx = cv
            for j in range(k):
                if (v >> j) & 1:
                    idx |= 1 << qs[j]
            offs[v] = idx
        for o in range(size >> (nspec + m)):
            i0 = insert_zeros(o << m, pos, nspec)
            for v in range(dim):
                f = d[v]
                if f == 1:
                    continue
                if run == 1:  # (a slice per amplitude costs more than the amplitude)
                    psi[i0 | offs[v]] *= f
                    continue
                seg = psi[i0 | offs[v]:(i0 | offs[v]) + run]
                for t in range(run):
                    seg[t] *= f

    @jit
    def swap_qubits(psi, size, m0, m1, cm, cv, pos):  # pragma: no cover
        """Exchange the amplitudes of |..1..0..> and |..0..1..> on the bits m0, m1 of psi[:size] under the
        controls (cm, cv), a run of contiguous amplitudes at a time (as :func:`satisfied`); none of the
        bits is bit 0 (:func:`apply_gates` tests each amplitude then: 36-41 us at 16 qubits, the bit
        insertion 50, this function's own copy of that loop 60)."""
        nspec = bit_positions(cm | m0 | m1, pos)
        m = pos[0]
        run = 1 << m
        for o in range(size >> (nspec + m)):
            i0 = insert_zeros(o << m, pos, nspec) | cv
            a = psi[i0 | m0:(i0 | m0) + run]
            b = psi[i0 | m1:(i0 | m1) + run]
            for t in range(run):
                x = a[t]
                a[t] = b[t]
                b[t] = x

    @jit
    def diagonal_blocks(psi, size, r, hi, vhi, u00, u11):  # pragma: no cover
        """diag(u00, u11) on the target of run r in the blocks of psi[:size] whose start passes the
        control test ``b & hi == vhi``; a factor of exactly 1 (p, cp, cz, t, s, z: u00) leaves its half
        untouched. Target 0 without controls runs over strided views (a 1-trip loop per block is not
        vectorised), targets 0-2 under controls indexed, higher ones over the halves of each block as
        slices."""
        if r == 1 and hi == 0:
            if u00 != 1:
                lo = psi[0:size:2]
                for k in range(lo.size):
                    lo[k] *= u00
            if u11 != 1:
                up = psi[1:size:2]
                for k in range(up.size):
                    up[k] *= u11
            return
        if r < 8:  # short halves: indexed (a slice per half cost more than it saved: rz on target 1 1.7x)
            for b in range(0, size, 2 * r):
                if (b & hi) != vhi:
                    continue
                if u00 == 1:
                    for i in range(b + r, b + 2 * r):
                        psi[i] *= u11
                elif u11 == 1:
                    for i in range(b, b + r):
                        psi[i] *= u00
                else:
                    for i in range(b, b + r):
                        psi[i] *= u00
                        psi[i + r] *= u11
            return
        for b in range(0, size, 2 * r):
            if (b & hi) != vhi:
                continue
            if u00 != 1:
                lo = psi[b:b + r]
                for k in range(r):
                    lo[k] *= u00
            if u11 != 1:
                up = psi[b + r:b + 2 * r]
                for k in range(r):
                    up[k] *= u11

    @jit
    def satisfied(psi, size, c, r, cm, cv, u00, u01, u10, u11, pos):  # pragma: no cover
        """A 2x2 of code c (X, DIAG1, REAL1 or CPLX1) on the target of run r under the controls
        (mask cm, value cv; one at least below the target) on psi[:size], visiting the
        control-satisfied pairs only: 2^(m) contiguous amplitudes at a time, m the lowest control (the
        bits below it are free), each run's start made by inserting the control and target bits (cv)
        into a counter; a diagonal factor of exactly 1 leaves its half untouched."""
        nspec = bit_positions(cm | r, pos)
        m = pos[0]
        run = 1 << m
        if run == 1:  # single pairs (a control on qubit 0): indexed, a slice per pair costs more than it
            for o in range(size >> nspec):
                i0 = insert_zeros(o, pos, nspec) | cv
                p = psi[i0]
                q1 = psi[i0 + r]
                if c == X:
                    psi[i0] = q1
                    psi[i0 + r] = p
                elif c == DIAG1:
                    psi[i0] = u00 * p
                    psi[i0 + r] = u11 * q1
                else:
                    psi[i0] = u00 * p + u01 * q1
                    psi[i0 + r] = u10 * p + u11 * q1
            return
        for o in range(size >> (nspec + m)):
            i0 = insert_zeros(o << m, pos, nspec) | cv
            lo = psi[i0:i0 + run]
            up = psi[i0 + r:i0 + r + run]
            if c == X:
                for k in range(run):
                    p = lo[k]
                    lo[k] = up[k]
                    up[k] = p
            elif c == DIAG1:
                if u00 != 1:
                    for k in range(run):
                        lo[k] *= u00
                if u11 != 1:
                    for k in range(run):
                        up[k] *= u11
            else:
                for k in range(run):
                    p = lo[k]
                    q1 = up[k]
                    lo[k] = u00 * p + u01 * q1
                    up[k] = u10 * p + u11 * q1

    @jit
    def prefix_bits(psi):  # pragma: no cover
        """The least w with psi zero beyond its first 2^w amplitudes."""
        top = psi.size - 1
        while top > 0 and psi[top] == 0:
            top -= 1
        low = 0
        while (1 << low) <= top:
            low += 1
        return low

    @njit(inline="always")
    def scale(psi, size, cm, cv, f, pos):  # pragma: no cover
        """psi[i] *= f on the indices i < size whose control bits read (cm, cv), a run at a time."""
        if f == 1:
            return
        if cm == 0:
            for i in range(size):
                psi[i] *= f
            return
        nspec = bit_positions(cm, pos)
        m = pos[0]
        run = 1 << m
        for o in range(size >> (nspec + m)):
            i0 = insert_zeros(o << m, pos, nspec) | cv
            for t in range(run):
                psi[i0 + t] *= f

    @jit
    def diagonal_chunk(psi, size, k, qs, cm, cv, d, hb, bits, pos):  # pragma: no cover
        """diag(d) on the k qubits qs of a chunk of ``bits`` qubits whose higher index bits are ``hb``:
        the qubits at or above ``bits`` are fixed by hb, so the chunk sees the sub-diagonal of the
        others (a scaling where none is left)."""
        inside = True
        for j in range(k):
            if qs[j] >= bits:
                inside = False
        if inside:
            diagonal_k(psi, size, k, qs, cm, cv, d, pos)
            return
        lq = np.empty(k, dtype=np.int64)
        lj = np.empty(k, dtype=np.int64)
        klow = 0
        vhi = 0
        for j in range(k):
            q = qs[j]
            if q >= bits:
                if (hb >> q) & 1:
                    vhi |= 1 << j
            else:
                lq[klow] = q
                lj[klow] = j
                klow += 1
        if klow == 0:
            scale(psi, size, cm, cv, d[vhi], pos)
            return
        d2 = np.empty(1 << klow, dtype=np.complex128)
        for w in range(1 << klow):
            v = vhi
            for i in range(klow):
                if (w >> i) & 1:
                    v |= 1 << lj[i]
            d2[w] = d[v]
        diagonal_k(psi, size, klow, lq, cm, cv, d2, pos)

    @jit
    def apply_gates(psi, code, nq, qubits, mask, value, offset, slot, coeffs, width, mats,
                    scratch, g0, g1, hb, low0):  # pragma: no cover
        """The gates g0..g1-1 of the program on psi in turn; ``mats``: ``(slots, 4)`` matrices of the
        parameter slots for this state (``(0, 4)`` without slots). While the gates so far touch only
        the lowest ``low`` qubits and psi is zero beyond its first 2^low amplitudes (as |0...0> is),
        they run on that prefix alone (the prefix of :func:`statevector.simulate.run_circuit`, gate by
        gate); ``low0`` is that prefix at g0 (-1: read it from psi).

        psi may be a *chunk* of a larger state (:func:`run_program` on several threads): its 2^bits
        amplitudes whose index bits from ``bits`` on read ``hb``. A gate's controls among those bits are
        then tested once against hb (the gate skipped, or run without them), and a diagonal on them
        reads its factors from hb; every other gate of g0..g1-1 must act on qubits below ``bits``.
        The whole state is the chunk with hb = 0."""
        bits = 0
        while (1 << bits) < psi.size:
            bits += 1
        lowm = psi.size - 1
        low = low0 if low0 >= 0 else prefix_bits(psi)
        pos = np.empty(64, dtype=np.int64)
        x = psi.view(np.float64)
        for g in range(g0, g1):
            c = code[g]
            cm = mask[g]
            cv = value[g]
            hm = cm & ~lowm
            if hm != 0:  # controls above the chunk: all satisfied, or the gate does nothing here
                if (hb & hm) != (cv & hm):
                    continue
                cm &= lowm
                cv &= lowm
            w = width[g]
            if w > bits:
                w = bits
            if w > low:
                low = w
            size = 1 << low
            off = offset[g]
            s = slot[g]
            if c <= CPLX1:
                t = qubits[g, 0]
                r = 1 << t
                if s >= 0:
                    u00 = mats[s, 0]
                    u01 = mats[s, 1]
                    u10 = mats[s, 2]
                    u11 = mats[s, 3]
                elif c != X:
                    u00 = coeffs[off]
                    u01 = coeffs[off + 1] if c != DIAG1 else 0j
                    u10 = coeffs[off + 2] if c != DIAG1 else 0j
                    u11 = coeffs[off + 3] if c != DIAG1 else coeffs[off + 1]
                else:
                    u00 = u01 = u10 = u11 = 0j
                if t >= bits:  # a diagonal on a qubit above the chunk (the only gate kind allowed there)
                    scale(psi, size, cm, cv, u11 if (hb >> t) & 1 else u00, pos)
                    continue
                hi = cm & ~((2 * r) - 1)  # controls above the target: tested once per block
                lo = cm & (r - 1)  # ... below it: tested per amplitude
                vhi = cv & hi
                if lo != 0:  # a control below the target: visit the control-satisfied pairs only
                    satisfied(psi, size, c, r, cm, cv, u00, u01, u10, u11, pos)
                    continue
                # every control above the target (lo == 0): the single-pass loops of
                # statevector.kernels.compiled on the float view, the control tested per block
                if c == X:
                    swap(psi, 0, size, 0, r, r, hi, vhi)
                elif c == DIAG1:
                    diagonal_blocks(psi, size, r, hi, vhi, u00, u11)
                elif c == REAL1:
                    a = (u00.real, u01.real, u10.real, u11.real)
                    if t == 0:
                        pairs_q0(x, 0, 2 * size, 0, 2, 2, hi << 1, vhi << 1, a[0], a[1], a[2], a[3])
                    else:
                        pairs(x, 0, 2 * size, 0, 2 * r, 2 * r, hi << 1, vhi << 1, a[0], a[1], a[2], a[3])
                else:
                    ar, ai, br, bi = u00.real, u00.imag, u01.real, u01.imag
                    cr, ci, dr, di = u10.real, u10.imag, u11.real, u11.imag
                    if t == 0:
                        pairs_complex_q0(x, 0, 2 * size, 0, 2, 2, hi << 1, vhi << 1, ar, ai, br, bi, cr, ci,
                                         dr, di)
                    elif t == 1:
                        pairs_complex_q1(x, 0, 2 * size, 0, 4, 4, hi << 1, vhi << 1, ar, ai, br, bi, cr, ci,
                                         dr, di)
                    else:
                        pairs_complex(x, 0, 2 * size, 0, 2 * r, 2 * r, hi << 1, vhi << 1, ar, ai, br, bi, cr,
                                      ci, dr, di)
            elif c == SWAP:
                m0 = 1 << qubits[g, 0]
                m1 = 1 << qubits[g, 1]
                if ((cm | m0 | m1) & 1) == 0:
                    swap_qubits(psi, size, m0, m1, cm, cv, pos)
                    continue
                for i in range(size):
                    if (i & m0) != 0 and (i & m1) == 0 and (i & cm) == cv:
                        j = i ^ m0 ^ m1
                        a = psi[i]
                        psi[i] = psi[j]
                        psi[j] = a
            elif c == DIAG:
                diagonal_chunk(psi, size, nq[g], qubits[g], cm, cv, coeffs[off:off + (1 << nq[g])], hb, bits,
                               pos)
            elif c == UCRY:  # qubits: target, then the multiplexer controls (control j = bit j of i)
                k = nq[g]
                r = 1 << qubits[g, 0]
                for b in range(0, size, 2 * r):
                    for i in range(b, b + r):
                        if (i & cm) != cv:
                            continue
                        sub = 0
                        for j in range(1, k):
                            sub |= ((i >> qubits[g, j]) & 1) << (j - 1)
                        cs = coeffs[off + sub]
                        p = psi[i]
                        q = psi[i + r]
                        psi[i] = cs.real * p - cs.imag * q
                        psi[i + r] = cs.imag * p + cs.real * q
            else:  # DENSE: row-major 2^k x 2^k, gate-local index bit j = qubit qubits[g, j]
                k = nq[g]
                dim = 1 << k
                tmask = 0
                for v in range(dim):  # pos[v]: the state-index offset of gate-local index v
                    idx = 0
                    for j in range(k):
                        if (v >> j) & 1:
                            idx |= 1 << qubits[g, j]
                    pos[v] = idx
                    tmask |= idx
                for i in range(size):
                    if (i & tmask) != 0 or (i & cm) != cv:
                        continue
                    for v in range(dim):
                        scratch[v] = psi[i | pos[v]]
                    for v in range(dim):
                        acc = 0j
                        row = off + v * dim
                        for w in range(dim):
                            acc += coeffs[row + w] * scratch[w]
                        psi[i | pos[v]] = acc

    @jit
    def sweep(states, code, nq, qubits, mask, value, offset, slot, coeffs, width, mats,
              scratch):  # pragma: no cover
        """Each row of ``states`` from |0...0> through the program with its own slot matrices."""
        for s in range(states.shape[0]):
            psi = states[s]
            psi[:] = 0
            psi[0] = 1.0
            apply_gates(psi, code, nq, qubits, mask, value, offset, slot, coeffs, width, mats[s], scratch, 0,
                        code.size, 0, -1)

    @jit
    def terms(psi, xm, zm, out):  # pragma: no cover
        """out[t] = sum_k conj(psi[k ^ x_t]) psi[k] (-1)^popcount(k & z_t), the Pauli string (x_t, z_t)
        without its factor i^ny (eq. as :func:`statevector.pauli.pauli_expectations`)."""
        for t in range(xm.size):
            x = xm[t]
            z = zm[t]
            acc = 0j
            for k in range(psi.size):
                v = k & z
                v ^= v >> 32
                v ^= v >> 16
                v ^= v >> 8
                v ^= v >> 4
                v ^= v >> 2
                v ^= v >> 1
                a = psi[k ^ x]
                prod = (a.real * psi[k].real + a.imag * psi[k].imag) + 1j * (a.real * psi[k].imag
                                                                             - a.imag * psi[k].real)
                if v & 1:
                    acc -= prod
                else:
                    acc += prod
            out[t] = acc

    @jit
    def sweep_terms(states, code, nq, qubits, mask, value, offset, slot, coeffs, width, mats, scratch, xm,
                    zm, out):  # pragma: no cover
        """:func:`sweep` with each state's Pauli terms read while it is in cache: ``out[s, t]``; only
        one state is held (``states`` is one row of scratch)."""
        psi = states[0]
        for s in range(mats.shape[0]):
            psi[:] = 0
            psi[0] = 1.0
            apply_gates(psi, code, nq, qubits, mask, value, offset, slot, coeffs, width, mats[s], scratch, 0,
                        code.size, 0, -1)
            terms(psi, xm, zm, out[s])

    @jit
    def apply_chunks(x, code, nq, qubits, mask, value, offset, slot, coeffs, width, mats, scratch, g0, g1,
                     bits, c0, c1):  # pragma: no cover
        """The gates g0..g1-1 on the chunks c0..c1-1 of 2^bits amplitudes of x, one after the other, each
        through every gate while it is in cache (each chunk taken as full)."""
        size = 1 << bits
        for c in range(c0, c1):
            apply_gates(x[c * size:(c + 1) * size], code, nq, qubits, mask, value, offset, slot, coeffs,
                        width, mats, scratch, g0, g1, c * size, bits)

    return apply_gates, sweep, sweep_terms, prefix_bits, apply_chunks


def _args(prog: Program) -> tuple:
    return (prog.code, prog.nq, prog.qubits, prog.mask, prog.value, prog.offset, prog.slot, prog.coeffs,
            prog.width)


_NO_SLOTS = np.zeros((0, 4), dtype=complex)


def _scratch() -> np.ndarray:
    return np.empty(1 << MAX_DENSE_QUBITS, dtype=complex)


def run_program(prog: Program, psi: np.ndarray) -> np.ndarray:
    """Apply the (slot-free) program to ``psi`` (complex128, C-contiguous, 2^n amplitudes) in place."""
    if prog.num_slots:
        raise ValueError("this program has parameter slots: run it with run_sweep")
    if psi.dtype != np.complex128 or not psi.flags.c_contiguous or psi.size != 1 << prog.num_qubits:
        raise ValueError(f"run_program needs a C-contiguous complex128 vector of 2^{prog.num_qubits} "
                         f"amplitudes, got {psi.dtype} of size {psi.size}")
    x = psi.reshape(-1)
    threads = _compiled.LOOP_THREADS if prog.num_qubits >= THREADS_MIN_QUBITS else 1
    if prog.num_gates == 0 or (threads <= 1 and prog.num_qubits < CACHE_MIN_QUBITS):
        _kernels()[0](x, *_args(prog), _NO_SLOTS, _scratch(), 0, prog.num_gates, 0, -1)
    else:
        _run_chunked(prog, x, threads)
    return psi


def segments(prog: Program, levels: tuple[int, ...]) -> list[tuple[int, int, int]]:
    """The program's gates as runs ``(g0, g1, bits)``: every gate of a run acts on qubits below ``bits``
    (diagonals excepted: they act on any qubit), so each chunk of 2^bits contiguous amplitudes evolves on
    its own through it; ``bits`` is the least of the ascending ``levels`` that holds a gate's targets
    (the last level, the state's qubits, holds every gate)."""
    cols = np.arange(prog.qubits.shape[1])
    top = np.where(cols < prog.nq[:, None], prog.qubits, -1).max(axis=1)
    top[(prog.code == DIAG1) | (prog.code == DIAG)] = -1
    level = np.searchsorted(np.asarray(levels), top, side="right")
    edges = [0, *(np.flatnonzero(np.diff(level)) + 1).tolist(), prog.num_gates]
    return [(a, b, levels[level[a]]) for a, b in zip(edges, edges[1:])]


def _run_chunked(prog: Program, x: np.ndarray, threads: int) -> None:
    """The program in runs of :func:`segments`: a run whose gates keep below :data:`CACHE_BITS` qubits
    goes chunk by chunk of 2^CACHE_BITS amplitudes, each chunk through every gate of the run while it is
    in cache (one pass over memory for the run, not one per gate); on two threads or more a run that
    keeps below the top :data:`CHUNK_BITS` qubits goes by chunks with those fixed. Chunks are taken by
    the threads dynamically (the calling one too; the compiled loop releases the GIL), so a thread
    slowed by a busy core does fewer; the runs with a target on the top qubits go over the whole state
    on the calling thread. While the state is zero beyond its first 2^low amplitudes (|0...0> at the
    start), only the chunks below 2^low run: the others are zero and stay zero."""
    apply_gates, _, _, prefix_bits, apply_chunks = _kernels()
    n = prog.num_qubits
    levels = {n}
    if n >= CACHE_MIN_QUBITS:
        levels.add(min(CACHE_BITS, n))
    if threads > 1:
        levels.add(max(n - CHUNK_BITS, 1))
    levels = sorted(levels)
    args = _args(prog)
    low = int(prefix_bits(x))
    reach = np.maximum.accumulate(prog.width)  # the prefix after each gate: max(low, reach[g])
    for g0, g1, bits in segments(prog, tuple(levels)):
        if bits >= n or low <= bits:
            part = x if bits >= n else x[:1 << bits]
            apply_gates(part, *args, _NO_SLOTS, _scratch(), g0, g1, 0, low)
        else:
            active = 1 << (low - bits)
            if threads <= 1:
                apply_chunks(x, *args, _NO_SLOTS, _scratch(), g0, g1, bits, 0, active)
            else:
                _chunks(apply_chunks, x, args, g0, g1, bits, active, threads)
        low = max(low, int(reach[g1 - 1]))


def _chunks(apply_chunks, x, args, g0, g1, bits, active, threads) -> None:
    """The gates g0..g1-1 on the first ``active`` chunks of 2^bits amplitudes of x (each taken as full),
    in up to :data:`RANGES_PER_THREAD` ranges of chunks a thread, on ``threads`` threads."""
    parts = min(active, RANGES_PER_THREAD * threads)
    edges = [i * active // parts for i in range(parts + 1)]
    taken = itertools.count()  # next(...) is atomic under the GIL

    def work() -> None:
        scratch = _scratch()
        while (i := next(taken)) < parts:
            apply_chunks(x, *args, _NO_SLOTS, scratch, g0, g1, bits, edges[i], edges[i + 1])

    futures = [layout.pool(threads - 1).submit(work) for _ in range(threads - 1)]
    work()
    for f in futures:
        f.result()


def _check_mats(prog: Program, mats) -> np.ndarray:
    mats = np.ascontiguousarray(mats, dtype=complex)
    if mats.ndim != 3 or mats.shape[1:] != (prog.num_slots, 4):
        raise ValueError(f"slot matrices of shape {mats.shape} do not fit a program of {prog.num_slots} "
                         "slots (expected (sets, slots, 4))")
    return mats


def run_sweep(prog: Program, mats: np.ndarray) -> np.ndarray:
    """The final states ``(sets, 2^n)`` of the program from |0...0>, set s with the slot matrices
    ``mats[s]`` (``(sets, num_slots, 4)``, :func:`statevector.sweep.slot_matrices`), in one compiled
    call."""
    mats = _check_mats(prog, mats)
    out = np.empty((mats.shape[0], 1 << prog.num_qubits), dtype=complex)
    _kernels()[1](out, *_args(prog), mats, _scratch())
    return out


def sweep_pauli_terms(prog: Program, mats: np.ndarray, xm: np.ndarray, zm: np.ndarray) -> np.ndarray:
    """``(sets, terms)``: ``sum_k conj(psi[k ^ x_j]) psi[k] (-1)^popcount(k & z_j)`` for the Pauli strings
    of bit masks ``(xm[j], zm[j])`` (:func:`statevector.pauli.label_masks`; the factor ``i^ny`` is the
    caller's) on the final state of each set (as :func:`run_sweep`), each read while the state is in
    cache, no state kept. The reference is :func:`statevector.pauli.pauli_expectations_rows` of
    :func:`run_sweep`'s states."""
    mats = _check_mats(prog, mats)
    xm = np.ascontiguousarray(xm, dtype=np.int64)
    zm = np.ascontiguousarray(zm, dtype=np.int64)
    out = np.empty((mats.shape[0], xm.size), dtype=complex)
    state = np.empty((1, 1 << prog.num_qubits), dtype=complex)
    _kernels()[2](state, *_args(prog), mats, _scratch(), xm, zm, out)
    return out
