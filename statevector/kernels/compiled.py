"""Compiled single-pass kernels (numba, optional) for a 2x2 matrix (and the multiplexed RY).

On a target q with a short run of 2^q amplitudes below it, every numpy form is a sequence of whole
passes over the state (a GEMM per block with a 2^(q+1)-wide matrix, or element-wise products through
scratch), 1.3-2.9x the copy floor at 22 qubits for q = 1-5. The loop every compiled simulator runs
(Aer, qulacs, qsim) reads each pair of amplitudes once and writes it once: one pass. This module holds
that loop, compiled by numba when numba is installed (``pip install quantfpflow[fast]``); without
numba, or with ``QUANTFPFLOW_KERNELS=numpy`` in the environment, or :data:`ENABLED` set to False, the
numpy kernels run, and they stay the reference every compiled kernel is tested against
(tests/statevector/test_compiled_kernels.py). ``QUANTFPFLOW_KERNELS`` is ``numpy``, ``compiled`` or
unset; any other value is a ValueError naming it (:func:`check_environment`): ``qfpflow`` refuses it
before a subcommand runs, the library where the kernels are first chosen (a state of
:data:`MIN_QUBITS` or more qubits; importing never fails).

Which (gate kind, state size, target) goes here was measured against the numpy forms
(``python3 benchmarks/bench_low_targets.py``; benchmarks/README.md, "Compiled kernels on low
targets"): :func:`use_compiled`. The kernels release the GIL; below :data:`LOOP_THREADS_MIN_QUBITS`
qubits they run on the calling thread only, from there on :data:`LOOP_THREADS` threads take ranges of
the state dynamically (no numba threading layer, whose pools collapsed on a shared machine).
"""

from __future__ import annotations

import itertools
import os

import numpy as np

from . import layout

__all__ = ["ENVIRONMENT", "check_environment", "ENABLED", "ENVIRONMENT_ERROR", "RANGES", "MIN_QUBITS",
           "ALL_TARGETS_MAX_QUBITS", "LOOP_THREADS",
           "LOOP_THREADS_MIN_QUBITS", "LOOP_CHUNKS", "available", "warm_up", "use_compiled", "try_apply_1q",
           "try_apply_ucry"]

#: The environment variables this package reads and the values each allows ("" is the same as unset);
#: letters case and surrounding blanks do not matter.
ENVIRONMENT = {"QUANTFPFLOW_KERNELS": ("numpy", "compiled", "")}


def check_environment(environ=None) -> dict[str, str]:
    """The values of :data:`ENVIRONMENT`'s variables in ``environ`` (``os.environ`` read now), normalised;
    a ValueError naming the variable, its value and the allowed values for any other value (a typo
    such as ``QUANTFPFLOW_KERNELS=nmupy`` was ignored silently, running the compiled kernels)."""
    environ = os.environ if environ is None else environ
    out = {}
    for name, allowed in ENVIRONMENT.items():
        value = environ.get(name, "")
        normal = value.strip().lower()
        if normal not in allowed:
            shown = ", ".join(repr(a) for a in allowed if a)
            raise ValueError(f"environment variable {name}={value[:80]!r} is not allowed: it must be one of "
                             f"{shown}, or unset")
        out[name] = normal
    return out


def _read_environment() -> tuple[bool, str | None]:
    try:
        return check_environment()["QUANTFPFLOW_KERNELS"] != "numpy", None
    except ValueError as exc:
        return True, str(exc)


#: False: never use the compiled kernels (tests set it to compare the two paths).
ENABLED, ENVIRONMENT_ERROR = _read_environment()
#: ENVIRONMENT_ERROR: the message of a bad value read at import (None: the values are good); raised
#: by :func:`use_compiled`, the first place the value matters.
#: States of fewer qubits stay on numpy: there a gate costs a few microseconds either way, and the
#: first compiled call of a process costs about 0.3 s and 100 MB of resident memory (importing numba
#: and LLVM, loading numba's cache; about 2 s more once after installation, to compile); see
#: :func:`warm_up`.
MIN_QUBITS = 10
#: Up to this many qubits the compiled loop takes every target (at 10 qubits 0.3-0.7x the numpy
#: forms' time at every target measured; at 14 0.2-0.94x, even (0.94-1.10x) on targets 0-1 for 1-qubit
#: gates and on target 0 for ucry) ...
ALL_TARGETS_MAX_QUBITS = 14
#: ... above, per gate kind, only these targets. At 18 and 22 qubits numpy's row form is even or
#: faster for complex 2x2s on targets 0-1 (the compiled loop 0.9-1.5x its time) and for real ones on
#: target 1 (0.93-1.07x; on target 0 the unrolled loop takes 0.65-0.89x); from targets 7-10 at 22
#: qubits numpy's GEMM forms are even or faster for real 2x2s (the real loop 0.93-1.6x their time: its
#: two streams lie 16 KB or more apart). "x": X and its controlled forms (a swap; from target 5 the
#: two trade places between runs); "real": real coefficients (on the float view; even on target 6 at
#: 22 qubits, 0.85x at 18); "complex": a complex 2x2 (the planar loop 0.5-0.87x numpy's time on every
#: target from 2 at 18 and 22 qubits); "ucry": the uniformly controlled RY with every multiplexer
#: control above the target (7 controls at 22 qubits: 0.23-0.5x the numpy form's time on targets 1-8
#: and n // 2, 1.5x on target 0).
RANGES = {"complex": frozenset(range(2, 64)), "real": frozenset({0, 2, 3, 4, 5, 6}),
          "x": frozenset(range(0, 5)), "ucry": frozenset(range(1, 64))}

#: Threads the compiled loops split a state of at least LOOP_THREADS_MIN_QUBITS qubits over (the
#: calling thread and LOOP_THREADS - 1 pool threads, taking ranges of blocks dynamically). Two by
#: default where two cores are available: at 24 qubits one core's in-place loop is 1.2-1.8x the copy
#: floor, two 0.6-1.0x (benchmarks/README.md, "Two threads at 23-24 qubits"); 1 turns it off.
LOOP_THREADS = min(2, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                   else os.cpu_count() or 1)
LOOP_THREADS_MIN_QUBITS = 23
#: Ranges of blocks a threaded call is cut into.
LOOP_CHUNKS = 64

#: (pairs, pairs_complex, swap, ucry, pairs_q0, pairs_complex_q0, pairs_complex_q1) once compiled, False
#: when numba is missing
_kernels = None


def _build():
    from numba import njit  # optional dependency, imported on first use

    # "contract": multiply-adds may be fused (FMA), nothing else of fastmath (no reassociation, NaN and
    # inf kept); this is what lets LLVM vectorise the loops (1.3-1.5x faster on targets 1-5)
    jit = njit(cache=True, nogil=True, fastmath={"contract"})

    @njit(inline="always", fastmath={"contract"})
    def cpair(x, j, k, ar, ai, br, bi, cr, ci, dr, di):  # pragma: no cover (compiled)
        """(x[j], x[k]) <- (a x[j] + b x[k], c x[j] + d x[k]) for complex amplitudes stored as
        (re, im) float pairs at j and k (inlined into the loops below)."""
        pr = x[j]
        pi = x[j + 1]
        qr = x[k]
        qi = x[k + 1]
        x[j] = ar * pr - ai * pi + br * qr - bi * qi
        x[j + 1] = ar * pi + ai * pr + br * qi + bi * qr
        x[k] = cr * pr - ci * pi + dr * qr - di * qi
        x[k + 1] = cr * pi + ci * pr + dr * qi + di * qr

    @jit
    def pairs(x, b0, b1, j0, j1, r, mask, val, u00, u01, u10, u11):  # pragma: no cover (compiled)
        """(a, b) <- (u00 a + u01 b, u10 a + u11 b) for the pairs (x[j], x[j + r]) of every block of
        2r floats of the float view in x[b0:b1] whose start ``b`` has ``b & mask == val``, the pairs
        j - b in [j0, j1) of each: a real 2x2 (the run of 2^q amplitudes below the target is r =
        2^(q+1) floats; mask and val shifted left by one). b0 and b1 are multiples of 2r, j0 and j1
        of 2 (:func:`_run` splits the state into such ranges).

        The two halves of a block are read as two slices: indexing ``x[j]`` and ``x[j + r]`` of one
        array kept LLVM from vectorising the loop (2.5-3x the time on targets 2-15 at 16 qubits); on
        target 1 (r = 4, a 4-trip loop) the block is unrolled."""
        if r == 4 and j0 == 0 and j1 == 4:
            for b in range(b0, b1, 8):
                if (b & mask) != val:
                    continue
                for o in range(4):
                    a = x[b + o]
                    c = x[b + 4 + o]
                    x[b + o] = u00 * a + u01 * c
                    x[b + 4 + o] = u10 * a + u11 * c
            return
        for b in range(b0, b1, 2 * r):
            if (b & mask) != val:
                continue
            lo = x[b + j0:b + j1]
            hi = x[b + r + j0:b + r + j1]
            for k in range(lo.size):
                a = lo[k]
                c = hi[k]
                lo[k] = u00 * a + u01 * c
                hi[k] = u10 * a + u11 * c

    @jit
    def pairs_complex(x, b0, b1, j0, j1, r, mask, val, ar, ai, br, bi, cr, ci, dr, di):  # pragma: no cover
        """The same for a complex 2x2 (a, b; c, d) on the float view, in real arithmetic (numba's
        complex products are not vectorised) on the real and imaginary parts of each half-block seen
        as four strided views (on high targets 0.85-1.1x the copy floor at 22 qubits, where indexing
        the interleaved pairs directly took 1.5-2.1x: LLVM vectorises the four separate streams)."""
        for b in range(b0, b1, 2 * r):
            if (b & mask) != val:
                continue
            are = x[b + j0:b + j1:2]
            aim = x[b + j0 + 1:b + j1:2]
            cre = x[b + r + j0:b + r + j1:2]
            cim = x[b + r + j0 + 1:b + r + j1:2]
            for k in range(are.size):
                pr = are[k]
                pi = aim[k]
                qr = cre[k]
                qi = cim[k]
                are[k] = ar * pr - ai * pi + br * qr - bi * qi
                aim[k] = ar * pi + ai * pr + br * qi + bi * qr
                cre[k] = cr * pr - ci * pi + dr * qr - di * qi
                cim[k] = cr * pi + ci * pr + dr * qi + di * qr

    @jit
    def pairs_q0(x, b0, b1, j0, j1, r, mask, val, u00, u01, u10, u11):  # pragma: no cover (compiled)
        """:func:`pairs` on target 0 (r = 2), unrolled: LLVM does not vectorise a 2-trip inner loop
        (1.9x the copy floor at 22 qubits against 0.95x unrolled). j0, j1 and r are unused: a
        threaded call splits so many blocks by block."""
        for b in range(b0, b1, 4):
            if (b & mask) != val:
                continue
            a = x[b]
            c = x[b + 2]
            x[b] = u00 * a + u01 * c
            x[b + 2] = u10 * a + u11 * c
            a = x[b + 1]
            c = x[b + 3]
            x[b + 1] = u00 * a + u01 * c
            x[b + 3] = u10 * a + u11 * c

    @jit
    def pairs_complex_q0(x, b0, b1, j0, j1, r, mask, val, ar, ai, br, bi, cr, ci, dr, di):  # pragma: no cover
        """:func:`pairs_complex` on target 0 (r = 2), unrolled (2.1x the copy floor at 22 qubits against
        1.35x)."""
        for b in range(b0, b1, 4):
            if (b & mask) != val:
                continue
            cpair(x, b, b + 2, ar, ai, br, bi, cr, ci, dr, di)

    @jit
    def pairs_complex_q1(x, b0, b1, j0, j1, r, mask, val, ar, ai, br, bi, cr, ci, dr, di):  # pragma: no cover
        """:func:`pairs_complex` on target 1 (r = 4), unrolled."""
        for b in range(b0, b1, 8):
            if (b & mask) != val:
                continue
            cpair(x, b, b + 4, ar, ai, br, bi, cr, ci, dr, di)
            cpair(x, b + 2, b + 6, ar, ai, br, bi, cr, ci, dr, di)

    @jit
    def swap(x, b0, b1, j0, j1, r, mask, val):  # pragma: no cover (compiled)
        """Exchange x[j] and x[j + r] in every block of 2r elements of x[b0:b1] passing the control
        test (the two halves as slices, as in :func:`pairs`; on target 0 without controls the even and
        odd elements as two strided views, a 1-trip loop per block not being vectorised)."""
        if r == 1 and mask == 0:
            lo = x[b0:b1:2]
            hi = x[b0 + 1:b1:2]
            for k in range(lo.size):
                a = lo[k]
                lo[k] = hi[k]
                hi[k] = a
            return
        if r < 4:  # short halves: indexed (a slice per half costs more than the half)
            for b in range(b0, b1, 2 * r):
                if (b & mask) != val:
                    continue
                for j in range(b + j0, b + j1):
                    a = x[j]
                    x[j] = x[j + r]
                    x[j + r] = a
            return
        for b in range(b0, b1, 2 * r):
            if (b & mask) != val:
                continue
            lo = x[b + j0:b + j1]
            hi = x[b + r + j0:b + r + j1]
            for k in range(lo.size):
                a = lo[k]
                lo[k] = hi[k]
                hi[k] = a

    @jit
    def ucry(x, b0, b1, j0, j1, r, mask, val, shifts, cos, sin):  # pragma: no cover (compiled)
        """RY(angle i) on the pairs (x[j], x[j + r]) of each block of 2r floats of x[b0:b1] (the float
        view), i read from the block's start at the bit positions ``shifts`` (each above the target)."""
        for b in range(b0, b1, 2 * r):
            if (b & mask) != val:
                continue
            i = 0
            for k in range(shifts.size):
                i |= ((b >> shifts[k]) & 1) << k
            c = cos[i]
            s = sin[i]
            lo = x[b + j0:b + j1]
            hi = x[b + r + j0:b + r + j1]
            for k in range(lo.size):
                a = lo[k]
                d = hi[k]
                lo[k] = c * a - s * d
                hi[k] = s * a + c * d

    return pairs, pairs_complex, swap, ucry, pairs_q0, pairs_complex_q0, pairs_complex_q1


def available() -> bool:
    """True when numba is installed (the kernels are compiled, or loaded from numba's cache, on the
    first call that needs them)."""
    global _kernels
    if _kernels is None:
        try:
            _kernels = _build()
        except ImportError:
            _kernels = False
    return _kernels is not False


def warm_up() -> bool:
    """Pay the compiled kernels' one-off cost now (import numba, compile or load every signature the
    gates use) rather than at the first gate that needs them; False when numba is missing."""
    if not available():
        return False
    pairs, pairs_complex, swap, ucry, pairs_q0, pairs_complex_q0, pairs_complex_q1 = _kernels
    x = np.zeros(4, dtype=np.complex128)
    f = x.view(np.float64)
    for kernel in (pairs, pairs_q0):  # the signatures try_apply_* call: ints, floats
        kernel(f, 0, 8, 0, 2, 2, 0, 0, 1.0, 0.0, 0.0, 1.0)
    for kernel in (pairs_complex, pairs_complex_q0, pairs_complex_q1):
        kernel(f, 0, 8, 0, 2, 2, 0, 0, *(0.0,) * 8)
    swap(x, 0, 4, 0, 1, 1, 0, 0)
    ucry(f, 0, 8, 0, 2, 2, 0, 0, np.array([2], dtype=np.int64), np.ones(2), np.zeros(2))
    return True


def _run(kernel, x, n, r, *args) -> None:
    """``kernel`` over the whole of x, on :data:`LOOP_THREADS` threads for states of at least
    :data:`LOOP_THREADS_MIN_QUBITS` qubits: x is cut into :data:`LOOP_CHUNKS` ranges (of whole blocks
    of 2r elements, or, when there are fewer blocks than that, of the pair offsets inside every block)
    and each thread takes the next free range until none is left, so a thread slowed by a busy core
    simply does fewer of them (the calling thread works too; the kernels release the GIL)."""
    threads = LOOP_THREADS if n >= LOOP_THREADS_MIN_QUBITS else 1
    span = 2 * r
    blocks = x.size // span
    if threads <= 1:
        kernel(x, 0, x.size, 0, r, r, *args)
        return
    if blocks >= LOOP_CHUNKS or r <= 4:  # (the kernels unrolled for r <= 4 take whole blocks only)
        chunks = min(LOOP_CHUNKS, blocks)
        edges = [(i * blocks // chunks) * span for i in range(chunks + 1)]
        ranges = [(edges[i], edges[i + 1], 0, r) for i in range(chunks)]
    else:  # few long blocks (a high target): split the offsets, 2-aligned (complex pairs as floats)
        cuts = sorted({(i * (r // 2) // LOOP_CHUNKS) * 2 for i in range(LOOP_CHUNKS + 1)} | {r})
        ranges = [(0, x.size, a, b) for a, b in zip(cuts, cuts[1:]) if b > a]
    taken = itertools.count()  # next(...) is atomic under the GIL

    def work() -> None:
        while (i := next(taken)) < len(ranges):
            kernel(x, *ranges[i], r, *args)

    futures = [layout.pool(threads - 1).submit(work) for _ in range(threads - 1)]
    work()
    for f in futures:
        f.result()


def _distinct_in_range(n, qubits) -> bool:
    """Every qubit in 0..n-1 and none twice (else the numpy path runs and refuses them by name)."""
    return len(set(qubits)) == len(qubits) and all(0 <= q < n for q in qubits)


def _mask(controls, ctrl_state) -> tuple[int, int]:
    mask = val = 0
    for j, c in enumerate(controls):
        mask |= 1 << c
        if (ctrl_state >> j) & 1:
            val |= 1 << c
    return mask, val


def use_compiled(kind: str, n: int, qubit: int) -> bool:
    """Whether a 2x2 of ``kind`` on ``qubit`` of an n-qubit state goes through the compiled loop (when
    numba is installed and every control lies above the target): the measured rule above; on two or
    more threads (states of :data:`LOOP_THREADS_MIN_QUBITS` qubits and more) every target."""
    if not ENABLED or n < MIN_QUBITS:
        return False
    if ENVIRONMENT_ERROR is not None:
        raise ValueError(ENVIRONMENT_ERROR)
    if n <= ALL_TARGETS_MAX_QUBITS or (LOOP_THREADS > 1 and n >= LOOP_THREADS_MIN_QUBITS):
        return True
    return qubit in RANGES[kind]


def try_apply_1q(psi, n, coeffs: tuple, qubit, controls, ctrl_state, kind: str) -> bool:
    """Apply the 2x2 ``coeffs`` (u00, u01, u10, u11; complex) with the compiled loop if
    :func:`use_compiled` says so, every control lies above the target and the kernels are available;
    False (nothing done) otherwise.

    ``kind``: "x" (the swap), "real" (real coefficients, run on the float view) or "complex"."""
    if not (use_compiled(kind, n, qubit) and psi.dtype == np.complex128 and psi.flags.c_contiguous
            and all(c > qubit for c in controls) and _distinct_in_range(n, (qubit, *controls))
            and available()):
        return False
    pairs, pairs_complex, swap, _, pairs_q0, pairs_complex_q0, pairs_complex_q1 = _kernels
    mask, val = _mask(controls, ctrl_state)
    x = psi.reshape(-1)
    if kind == "x":
        _run(swap, x, n, 1 << qubit, mask, val)
    elif kind == "real":
        u00, u01, u10, u11 = (float(c.real) for c in coeffs)
        kernel = pairs_q0 if qubit == 0 and n >= MIN_QUBITS else pairs
        _run(kernel, x.view(np.float64), n, 2 << qubit, mask << 1, val << 1, u00, u01, u10, u11)
    else:
        parts = [float(v) for c in coeffs for v in (c.real, c.imag)]
        kernel = {0: pairs_complex_q0, 1: pairs_complex_q1}.get(qubit, pairs_complex) if n >= MIN_QUBITS \
            else pairs_complex
        _run(kernel, x.view(np.float64), n, 2 << qubit, mask << 1, val << 1, *parts)
    return True


def try_apply_ucry(psi, n, angles: np.ndarray, target, ucontrols, controls, ctrl_state) -> bool:
    """The uniformly controlled RY (``angles[i]`` where ``ucontrols`` read i) with the compiled loop,
    when :func:`use_compiled` says so and every multiplexer control and control lies above the target;
    False (nothing done) otherwise. The 2^k cos/sin tables are built per call (2^k <= 2^n / 2)."""
    if not (use_compiled("ucry", n, target) and psi.dtype == np.complex128 and psi.flags.c_contiguous
            and all(c > target for c in (*controls, *ucontrols))
            and _distinct_in_range(n, (target, *controls, *ucontrols)) and available()):
        return False
    mask, val = _mask(controls, ctrl_state)
    shifts, cos, sin = _ucry_tables(np.asarray(angles, dtype=np.float64), tuple(ucontrols))
    x = psi.reshape(-1).view(np.float64)
    _run(_kernels[3], x, n, 2 << target, mask << 1, val << 1, shifts, cos, sin)
    return True


_TABLES: dict = {}
_TABLES_MAX = 64


def _ucry_tables(angles: np.ndarray, ucontrols: tuple) -> tuple:
    """The float view's bit positions of the multiplexer controls and cos/sin of the half angles,
    memoised by the angles' bytes (a circuit applies the same multiplexor many times)."""
    key = (angles.tobytes(), ucontrols)
    tab = _TABLES.get(key)
    if tab is None:
        if len(_TABLES) >= _TABLES_MAX:
            _TABLES.pop(next(iter(_TABLES)))
        shifts = np.array([u + 1 for u in ucontrols], dtype=np.int64)
        tab = _TABLES[key] = (shifts, np.cos(angles * 0.5), np.sin(angles * 0.5))
    return tab
