"""How many threads the simulator's kernels may use: Aer's ``max_parallel_threads``, process-wide.

The compiled loops (:mod:`statevector.kernels.compiled`) release the GIL and split a state of at least
:data:`~statevector.kernels.compiled.LOOP_THREADS_MIN_QUBITS` (23) qubits over this many threads (the
measured threshold of benchmarks/README.md, "Two threads at 23-24 qubits": at 22 qubits and below a
second thread did not pay them on this 2-core machine); the compiled program
(:func:`statevector.compiled_circuit.run_program`) does so from
:data:`~statevector.compiled_circuit.THREADS_MIN_QUBITS` (20: its cache-blocked chunks pay a second
thread sooner). Below those sizes, and in the numpy kernels, every gate runs on the calling thread.
The default is ``min(2, cores available)``; as in Aer, 0 means every available core. BLAS stays pinned
to one thread while a circuit runs (:mod:`statevector.blas`) whatever this says.
"""

from __future__ import annotations

import contextlib
import os

from .kernels import compiled

__all__ = ["get_max_parallel_threads", "set_max_parallel_threads", "max_parallel_threads",
           "available_cores"]


def available_cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def get_max_parallel_threads() -> int:
    """The threads the kernels may use now."""
    return compiled.LOOP_THREADS


def _check(value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"max_parallel_threads must be an integer >= 0 (0: every available core), "
                         f"got {value!r}")
    return available_cores() if value == 0 else value


def set_max_parallel_threads(value: int) -> None:
    """Let the kernels use ``value`` threads (0: every available core; 1: the calling thread only)."""
    compiled.LOOP_THREADS = _check(value)


@contextlib.contextmanager
def max_parallel_threads(value: int):
    """``with max_parallel_threads(2): ...`` runs the block with that many threads, then restores."""
    new = _check(value)
    old = compiled.LOOP_THREADS
    compiled.LOOP_THREADS = new
    try:
        yield new
    finally:
        compiled.LOOP_THREADS = old
