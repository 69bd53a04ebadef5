"""P_0..P_K of the noisy circuits Q^k A|0> (the noisy query study's inner loop), three ways, in one run.

For the paper's potential at n index qubits (default 3 4 5) under ``depolarizing:P2`` (default 1e-3):

* ``table``: :class:`qfp_circuits.estimators.noisy.GoodProbabilityTable`, one density matrix evolved
  through the noisy Q, K applications of Q in all (the fast path);
* ``scratch``: ``DensityMatrix.from_instruction(power_circuit(k), noise_model)`` for each k, the
  plain path (1 + 2 + ... + K applications of Q);
* ``aer``: Qiskit Aer's ``density_matrix`` method on each transpiled circuit Q^k A (exported through
  qasm2; the model built by the same calls on Aer's side, u as qelib1's u3), what an Aer user would run.

Every method's P_k are checked against the table's (to 1e-9) before timing is reported. Times are wall
clock, minimum over ``--repeats``; the ratios are scratch / table and aer / table (above 1: the table
is faster).

    python3 benchmarks/bench_noisy_pk.py                  # n = 3 4 5, K = 16
    python3 benchmarks/bench_noisy_pk.py --qubits 4 --K 32 --json pk.json
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from qfp_circuits import paper  # noqa: E402
from qfp_circuits.circuits.execution import AmplitudeCircuits  # noqa: E402
from qfp_circuits.estimators.noisy import GoodProbabilityTable  # noqa: E402
from qfp_circuits.physics.problem import FPProblem  # noqa: E402
from statevector import DensityMatrix, qasm2  # noqa: E402
from statevector.noise import noise_model_from_spec, to_basis  # noqa: E402


def _timed(fn, repeats: int):
    best, out = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def bench(n: int, K: int, p2: float, repeats: int) -> dict:
    problem = FPProblem(paper.POTENTIAL, paper.D, paper.DOMAIN, n)
    spec = f"depolarizing:{p2!r}"
    model = noise_model_from_spec(spec)
    circuits = AmplitudeCircuits(problem)
    anc = circuits.num_work_qubits - 1

    def table():
        t = GoodProbabilityTable(problem, model, spec)
        return np.array([t[k] for k in range(K + 1)])

    def scratch():
        return np.array([DensityMatrix.from_instruction(circuits.power_circuit(k), noise_model=model)
                         .probabilities([anc])[1] for k in range(K + 1)])

    t_table, ref = _timed(table, repeats)
    t_scratch, got = _timed(scratch, repeats)
    assert np.max(np.abs(got - ref)) < 1e-9
    row = {"n_index": n, "qubits": circuits.num_work_qubits, "K": K, "p2": p2, "table_s": t_table,
           "scratch_s": t_scratch, "aer_s": None}
    try:
        import qiskit
        from qiskit_aer import AerSimulator
        from qiskit_aer import noise as aer_noise
    except ImportError:
        return row
    ref_model = aer_noise.NoiseModel(basis_gates=["cx", "u3"])
    ref_model.add_all_qubit_quantum_error(aer_noise.depolarizing_error(p2, 2), ["cx"])
    ref_model.add_all_qubit_quantum_error(aer_noise.depolarizing_error(p2 / 10, 1), ["u3"])
    sim = AerSimulator(method="density_matrix", noise_model=ref_model)
    qcs = []
    for k in range(K + 1):
        qc = qiskit.qasm2.loads(qasm2.dumps(to_basis(circuits.power_circuit(k), ["cx", "u"])))
        qc.save_density_matrix()
        qcs.append(qc)  # built outside the timing

    def aer():
        out = []
        for qc in qcs:
            probs = np.real(np.diag(np.asarray(sim.run(qc).result().data()["density_matrix"])))
            out.append(probs[(np.arange(probs.size) >> anc) & 1 == 1].sum())
        return np.array(out)

    t_aer, got = _timed(aer, repeats)
    assert np.max(np.abs(got - ref)) < 1e-9
    row["aer_s"] = t_aer
    return row


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--qubits", type=int, nargs="*", default=[3, 4, 5], help="index qubits n")
    parser.add_argument("--K", type=int, default=16, help="largest Grover power (default 16)")
    parser.add_argument("--p2", type=float, default=1e-3, help="two-qubit depolarizing error (default 1e-3)")
    parser.add_argument("--repeats", type=int, default=2, help="repeats per timing; the minimum is kept")
    parser.add_argument("--json", metavar="PATH", help="also write the rows as JSON")
    args = parser.parse_args(argv)
    rows = []
    print(f"{'n':>3} {'qubits':>6} {'K':>4} {'table s':>9} {'scratch s':>10} {'aer s':>9} "
          f"{'scratch/table':>13} {'aer/table':>10}")
    for n in args.qubits:
        r = bench(n, args.K, args.p2, args.repeats)
        rows.append(r)
        aer = "-" if r["aer_s"] is None else f"{r['aer_s']:.3f}"
        ratio = "-" if r["aer_s"] is None else f"{r['aer_s'] / r['table_s']:.1f}"
        print(f"{n:>3} {r['qubits']:>6} {r['K']:>4} {r['table_s']:>9.3f} {r['scratch_s']:>10.3f} {aer:>9} "
              f"{r['scratch_s'] / r['table_s']:>13.1f} {ratio:>10}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
