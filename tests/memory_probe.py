"""Measured peaks for the memory-model tests: each case runs in a fresh subprocess, measured by the
allocator (tracemalloc: numpy reports its buffers) or by the kernel (peak RSS, VmHWM, reset first).
The compiled kernels and the compiled whole-circuit program are warmed up before measuring: importing
numba (LLVM) and compiling a loop cost about 100 MB of resident memory once per process, which no
per-call model includes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

__all__ = ["measure_peaks", "measured_at_sizes", "CAN_MEASURE_RSS"]

ROOT = Path(__file__).resolve().parents[1]
CAN_MEASURE_RSS = os.access("/proc/self/clear_refs", os.W_OK)

_DRIVER = r"""
import json, sys, tracemalloc
setup, mode, cases = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
ns = {}
exec(setup, ns)
from statevector.kernels import compiled  # numba's one-off import and compile: per process, not per call
compiled.warm_up()
import numpy as _np  # ... and the compiled whole-circuit program's loop, compiled at its first circuit
from statevector import Operator as _Op, QuantumCircuit as _QC, Statevector as _SV
_qc = _QC(2)
_qc.h(0)
_qc.cx(0, 1)
_qc.unitary(_np.eye(4), [0, 1])
_SV.from_instruction(_qc)
_Op(_qc)
del _qc
def status(key):  # bytes of a kB figure of /proc/self/status
    with open("/proc/self/status") as fh:
        return next(int(line.split()[1]) * 1024 for line in fh if line.startswith(key + ":"))
def measure(prep, expr):
    ns["args"] = eval(prep, ns)  # what the measured expression needs, built before measuring
    if mode == "traced":
        tracemalloc.start()
        before = tracemalloc.get_traced_memory()[0]
        out = eval(expr, ns)
        peak = tracemalloc.get_traced_memory()[1] - before
        tracemalloc.stop()
    else:
        with open("/proc/self/clear_refs", "w") as fh:  # the peak RSS restarts from the RSS now
            fh.write("5")
        rss0 = status("VmRSS")
        out = eval(expr, ns)
        peak = status("VmHWM") - rss0
    del out
    ns.pop("args")
    return peak
print(json.dumps({name: measure(*case) for name, case in cases.items()}))
"""


def measure_peaks(setup: str, cases: dict[str, tuple[str, str]], mode: str) -> dict[str, int]:
    """Peak bytes of each case ``name: (prep, expr)``: ``prep`` is evaluated first (unmeasured) into
    ``args``, then ``expr`` is measured; ``mode`` is ``"traced"`` or ``"rss"``. Cases run in order
    in one fresh interpreter (each frees what it built before the next)."""
    # a fixed mmap threshold: glibc then maps every large buffer and unmaps it when freed, so one case's
    # freed memory does not stay resident and hide the next case's peak from the RSS measurement
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MALLOC_MMAP_THRESHOLD_="131072")
    done = subprocess.run([sys.executable, "-c", _DRIVER, setup, mode, json.dumps(cases)],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def measured_at_sizes(setup: str, sizes: dict[str, dict[str, int]], cases_of) -> list[tuple]:
    """(size id, case, its size, traced peak, RSS peak) of every case at every size (``sizes``: size id ->
    case -> size; ``cases_of(size id's sizes)`` -> case -> (prep, expr)): the cases of all sizes run in one
    interpreter per measurement, the sizes in order (one start-up and warm-up, ~5 CPU seconds, for all)."""
    flat = {f"{sid}/{name}": case for sid, at in sizes.items() for name, case in cases_of(at).items()}
    traced, rss = (measure_peaks(setup, flat, mode) for mode in ("traced", "rss"))
    return [(sid, name, n, traced[f"{sid}/{name}"], rss[f"{sid}/{name}"])
            for sid, at in sizes.items() for name, n in at.items()]
