"""FPProblem's grid memory model against the measured peak (tracemalloc and peak RSS, two sizes),
and its refusal before the grid is built."""

import numpy as np
import pytest

import statevector.memory as mem
from qfp_circuits.physics.expr import parse_potential
from qfp_circuits.physics.problem import GRID_FIXED_BYTES, PAPER_POTENTIAL, FPProblem, grid_peak_bytes
from tests.memory_probe import CAN_MEASURE_RSS, measured_at_sizes

DEEP = "x"
for _ in range(10):
    DEEP = f"(x+1)*(1+{DEEP})"  # holds 10 arrays of the grid's size at once while V runs
PROBLEMS = {"paper": (PAPER_POTENTIAL, 1), "bowl2d": ("x1**2 + x2**2", 2), "deep": (DEEP, 1)}
GRID_SIZES = {"small": {"paper": 16, "bowl2d": 8, "deep": 16},
              "large": {"paper": 19, "bowl2d": 10, "deep": 19}}


GRID_SETUP = "from qfp_circuits.physics.problem import FPProblem"


def grid_cases(sizes):
    """(prep, measured expression) of each problem at its size, for tests.memory_probe.measure_peaks."""
    return {name: (repr(text), f"FPProblem(args, 1e300, (-0.1, 0.1), {sizes[name]}, {dim})")
            for name, (text, dim) in PROBLEMS.items()}


def grid_model(name, n):
    text, dim = PROBLEMS[name]
    return grid_peak_bytes(2 ** (n * dim), dim, parse_potential(text, dim).live_arrays)


@pytest.mark.skipif(not CAN_MEASURE_RSS, reason="needs Linux's /proc/self/clear_refs")
@pytest.mark.long
@pytest.mark.slow
def test_grid_model_covers_the_measured_peak_and_is_not_loose():
    """At both sizes, measured in one interpreter per measurement (the sizes in turn)."""
    for size, name, n, traced, rss in measured_at_sizes(GRID_SETUP, GRID_SIZES, grid_cases):
        model = grid_model(name, n)
        assert traced <= model and rss <= model, (size, name, traced, rss, model)
        assert model - GRID_FIXED_BYTES <= 1.15 * traced, (size, name, traced, model)  # not loose


def test_grid_refused_before_it_is_built(monkeypatch):
    monkeypatch.setattr(mem, "memory_limit", lambda proc="/proc": mem.MemoryLimit(2 << 20, "test limit"))
    calls = []
    real = np.linspace
    monkeypatch.setattr(np, "linspace", lambda *a, **kw: calls.append(a) or real(*a, **kw))
    need = grid_peak_bytes(2**16, 1, 4)
    assert need == 2**16 * 56 + GRID_FIXED_BYTES
    with pytest.raises(MemoryError, match=rf"grid of N = 2\*\*16 points \(num_index_qubits=16, dim=1\) "
                                          rf"needs {need:,} bytes \(4.5 MiB\) at its peak.*test limit"):
        FPProblem(PAPER_POTENTIAL, 0.3, (-3, 3), 16)
    with pytest.raises(MemoryError, match=r"N = 2\*\*16 points .* 2,097,152 bytes"):  # a callable: 4 assumed
        FPProblem(lambda x: x**2, 0.3, (-3, 3), 16)
    assert calls == []
    FPProblem(PAPER_POTENTIAL, 0.3, (-3, 3), 13)  # 1.4 MiB fits
