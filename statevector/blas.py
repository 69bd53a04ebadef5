"""Pinning numpy's OpenBLAS thread pool while the simulator runs.

The kernels call BLAS on small matrices (2x2 to 32x32 times a cache-sized block). OpenBLAS splits
such calls over its thread pool; when the cores are busy with other work those threads wait on each
other and a call becomes several times slower (measured: ~7 ms per 1-qubit gate at 16 qubits on a
loaded 2-core machine, ~1 ms with one BLAS thread; ``benchmarks/README.md``). :func:`blas_threads`
sets the pool to one thread for the duration of a simulation and restores it afterwards.

The pool is found the way threadpoolctl finds it, without the dependency: the OpenBLAS library that
this process has loaded (``/proc/self/maps``), and its ``*openblas_set_num_threads*`` symbol. Where
none is found (another BLAS, another OS) the context manager does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import threading

__all__ = ["blas_threads", "blas_info"]

_NAMES = (("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
          ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
          ("openblas_get_num_threads", "openblas_set_num_threads"))
_lock = threading.Lock()
_depth = 0
_saved = None
_found: list = []


def _functions():
    """(get, set) of the loaded OpenBLAS, or None; looked up once."""
    if _found:
        return _found[0]
    import numpy  # noqa: F401  (make sure numpy's BLAS is loaded)

    pair = None
    try:
        with open("/proc/self/maps") as fh:
            paths = sorted({line.split()[-1] for line in fh if "openblas" in line.lower() and "/" in line})
    except OSError:
        paths = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for get, set_ in _NAMES:
            if hasattr(lib, get) and hasattr(lib, set_):
                getter, setter = getattr(lib, get), getattr(lib, set_)
                getter.restype = ctypes.c_int
                setter.argtypes = [ctypes.c_int]
                pair = (getter, setter)
                break
        if pair:
            break
    _found.append(pair)
    return pair


def blas_info() -> dict:
    """Whether the pool was found and its current size (for benchmark headers)."""
    fns = _functions()
    return {"openblas_found": fns is not None, "threads": fns[0]() if fns else None}


@contextlib.contextmanager
def blas_threads(n: int = 1):
    """Run the body with OpenBLAS limited to ``n`` threads (nested uses keep the outermost setting)."""
    global _depth, _saved
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"the number of BLAS threads must be a positive integer, got {n!r}")
    fns = _functions()
    if fns is None:
        yield
        return
    with _lock:
        if _depth == 0:
            _saved = fns[0]()
            fns[1](n)
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                fns[1](_saved)
