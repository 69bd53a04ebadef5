"""Measured peak memory of every guarded allocation beside the model its guard uses.

Each path runs in a fresh interpreter (tests/memory_probe.py), measured by the allocator (tracemalloc)
and by the kernel (peak RSS, VmHWM reset first); "model" is the peak in bytes the guard checks before
allocating. The same cases, at the same sizes, are the assertions of tests/statevector/test_memory.py
and tests/qfp_circuits/test_problem_memory.py.

    python3 benchmarks/memory_peaks.py [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.memory_probe import measure_peaks  # noqa: E402
from tests.qfp_circuits.test_problem_memory import GRID_SETUP, GRID_SIZES, grid_cases, grid_model  # noqa: E402
from tests.statevector.test_memory import SETUP, SIZES, peak_model, state_cases  # noqa: E402


def rows() -> list[dict]:
    out = []
    for sizes in SIZES:
        cases = state_cases(sizes)
        traced, rss = measure_peaks(SETUP, cases, "traced"), measure_peaks(SETUP, cases, "rss")
        out += [dict(path=p, size=n, model=peak_model(p, n)[0], traced=traced[p], rss=rss[p])
                for p, n in sizes.items()]
    for sizes in GRID_SIZES:
        cases = grid_cases(sizes)
        traced, rss = measure_peaks(GRID_SETUP, cases, "traced"), measure_peaks(GRID_SETUP, cases, "rss")
        out += [dict(path=f"FPProblem[{p}]", size=n, model=grid_model(p, n), traced=traced[p], rss=rss[p])
                for p, n in sizes.items()]
    return out


def expression_refusal_seconds() -> float:
    from qfp_circuits.physics.expr import parse_potential

    text = "x+" * (5 * 10**6) + "x"
    start = time.perf_counter()
    try:
        parse_potential(text)
    except ValueError:
        pass
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    table = rows()
    refusal = expression_refusal_seconds()
    if args.json:
        print(json.dumps({"peaks": table, "expression_1e7_refusal_s": refusal}))
        return
    print("| path | size | model (bytes) | tracemalloc peak | peak RSS | model / traced |")
    print("|---|---|---|---|---|---|")
    for r in table:
        print(f"| {r['path']} | {r['size']:,} | {r['model']:,} | {r['traced']:,} | {r['rss']:,} | "
              f"{r['model'] / r['traced']:.2f} |")
    print(f"\nrefusing a 10^7-character expression: {refusal * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
