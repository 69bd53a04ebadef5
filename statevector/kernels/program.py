"""The compiled loops of a lowered program: one numba loop applies a whole gate list to a state.

A :class:`~statevector.lowering.Program` is arrays (per gate an op code, its qubits, a control mask and
value, an offset into the coefficients); the op codes below are the contract between
:mod:`statevector.lowering`, which writes them, and these loops, which read them. :func:`loops` builds
the loops once per process (numba's on-disk cache keeps them across processes) and returns them as
:class:`Loops`, or ``None`` where numba is missing or the compiled kernels are turned off. Where they
run (threads, cache-sized chunks, the |0...0> prefix) is :mod:`statevector.compiled_circuit`; the numpy
kernels of :mod:`statevector.simulate` are the reference every op code is tested against
(tests/statevector/test_compiled_circuit.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from . import compiled as _compiled

__all__ = ["X", "DIAG1", "REAL1", "CPLX1", "SWAP", "DIAG", "DENSE", "UCRY", "Loops", "loops"]

# op codes: X a swap of pairs, DIAG1 / REAL1 / CPLX1 a diagonal, real or complex 2x2, SWAP, DIAG a
# k-qubit diagonal, DENSE a k-qubit matrix, UCRY a uniformly controlled RY
X, DIAG1, REAL1, CPLX1, SWAP, DIAG, DENSE, UCRY = range(8)


class Loops(NamedTuple):
    """The compiled loops (each documented where it is defined in :func:`_build`)."""

    apply_gates: Callable  # gates g0..g1-1 of a program on a state (or a chunk of one)
    sweep: Callable  # the program from |0...0> once per set of slot matrices, states kept
    sweep_terms: Callable  # as sweep, each state's Pauli terms read while it is in cache
    prefix_bits: Callable  # the least w such that the state is zero beyond its first 2^w amplitudes
    apply_chunks: Callable  # gates g0..g1-1 on chunks c0..c1-1 of 2^bits amplitudes, one after the other


_built: Loops | None | bool = None


def loops() -> Loops | None:
    """The loops, built on first use; None when numba cannot be imported (or refuses to build them)."""
    global _built
    if _built is None:
        try:
            _built = _build()
        except ImportError:
            _built = False
    return _built or None


def _build() -> Loops:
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

    return Loops(apply_gates, sweep, sweep_terms, prefix_bits, apply_chunks)
