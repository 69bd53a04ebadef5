"""The paper's QAE distribution (n = 7) at m = 10..14: ours against the expert Qiskit route.

Ours: ``AmplitudeCircuits(FPProblem.paper(7)).qpe_run(m)`` on a fresh object (build + simulate, the
eigendecomposition route of ``statevector/powers.py``; Q's unitary and its eigendecomposition are
inside the time). The expert Qiskit route: the same A and Q as dense matrices, the controlled powers
Q^(2^j) built directly as 2^9 x 2^9 unitaries by repeated squaring (all of this outside its time),
the inverse QFT as gates, and ``qiskit.quantum_info.Statevector(circuit)``; timed from the matrices
to the distribution of the evaluation register. Both in the same run; max |P_ours - P_qiskit| printed.

    python3 benchmarks/bench_qae_expert.py [--m 10 12 14] [--qiskit-max-m 12] [--repeats 1]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bench_circuits import _qae_specs, build_qiskit  # noqa: E402

from qfp_circuits.circuits.execution import AmplitudeCircuits  # noqa: E402
from qfp_circuits.physics.problem import FPProblem  # noqa: E402


def ours(m: int) -> tuple[float, np.ndarray]:
    t0 = time.perf_counter()
    run = AmplitudeCircuits(FPProblem.paper(7)).qpe_run(m)
    return time.perf_counter() - t0, run.probabilities


def qiskit_route(m: int) -> tuple[float, np.ndarray]:
    from qiskit.quantum_info import Statevector

    specs, _ = _qae_specs(m)
    t0 = time.perf_counter()
    qc = build_qiskit(8 + m, specs, save=False)
    probs = Statevector(qc).probabilities(list(range(8, 8 + m)))
    return time.perf_counter() - t0, probs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--m", type=int, nargs="*", default=[10, 12, 14])
    ap.add_argument("--qiskit-max-m", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.1f}")
    print("| m | ours: build + simulate (s) | expert Qiskit route (s) | Qiskit / ours | max abs diff |")
    print("|---|---|---|---|---|")
    for m in args.m:
        t_ours, p_ours = min((ours(m) for _ in range(args.repeats)), key=lambda r: r[0])
        if m <= args.qiskit_max_m:
            t_q, p_q = min((qiskit_route(m) for _ in range(args.repeats)), key=lambda r: r[0])
            print(f"| {m} | {t_ours:.3f} | {t_q:.2f} | {t_q / t_ours:.0f}x | "
                  f"{np.max(np.abs(p_q - p_ours)):.1e} |", flush=True)
        else:
            print(f"| {m} | {t_ours:.3f} | not run | - | - |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
