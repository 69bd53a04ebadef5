"""Small circuits at compiled speed: a circuit lowered once to arrays and run in one compiled loop.

On a state of a few qubits a gate is a few hundred multiply-adds, and the numpy kernels' cost is their
Python dispatch (20-50 us a gate at 6-10 qubits in benchmarks/bench_small.py, loaded). Here a
circuit's instruction list is *lowered* once to a :class:`~statevector.lowering.Program` (arrays: an
op code, qubits, a control mask and value, coefficients per gate; what lowers and what is refused is
:mod:`statevector.lowering`) and one numba-compiled loop (:mod:`statevector.kernels.program`) applies
every gate to the state in turn (:func:`run_program`: this module says where the loops run, on how
many threads and in what chunks), with no Python between gates; while the gates so far touch only the
lowest w qubits of a state zero beyond its first 2^w amplitudes (|0...0>), they run on that prefix. A circuit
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
from .kernels import program as _program
from .kernels.program import DIAG, DIAG1
from .lowering import MAX_DENSE_QUBITS, MAX_GATE_QUBITS, Program, lower, program_for, refusal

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
    return _program.loops() is not None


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


# ---- running the compiled loops ------------------------------------------------------------------------
def _kernels() -> _program.Loops:
    return _program.loops()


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
        _kernels().apply_gates(x, *_args(prog), _NO_SLOTS, _scratch(), 0, prog.num_gates, 0, -1)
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
    _kernels().sweep(out, *_args(prog), mats, _scratch())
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
    _kernels().sweep_terms(state, *_args(prog), mats, _scratch(), xm, zm, out)
    return out
