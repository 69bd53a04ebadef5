"""Noisy simulation throughput: our density matrix and trajectories next to Qiskit Aer, in one run.

For each n (default 6, 8, 10, 12) one circuit in the {cx, u} basis, ``--layers`` (default 4) layers of a
random ``u`` on every qubit and a cx ladder, under two noise models built by the same code on both sides:

* ``pauli``: depolarizing 1e-3 on cx, 1e-4 on u (mixtures of Paulis);
* ``kraus``: the same depolarizing plus thermal relaxation (T1 = 100, T2 = 150, gate time 0.05 for u
  and 0.3 for cx: Kraus channels) on every gate.

Timed (wall clock, the minimum of at least ``--repeats`` runs, repeated until half a second is spent):

* ``dm``: ``DensityMatrix.from_instruction(circuit, noise_model)`` against
  ``AerSimulator(method="density_matrix", noise_model=...)`` running the circuit with
  ``save_density_matrix`` (Aer's defaults otherwise, fusion included: what a user gets);
* ``traj``: ``trajectory_counts(circuit, noise_model, shots)`` against
  ``AerSimulator(method="statevector", noise_model=...)`` with ``measure_all`` and the same shots.

Each row prints both times and the ratio ours / Aer (below 1: we are faster).

    python3 benchmarks/bench_noise.py                 # n = 6, 8, 10, 12
    python3 benchmarks/bench_noise.py --qubits 6 8 --repeats 3 --json noise.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

# BLAS at one thread unless the caller says otherwise (set before numpy loads): our kernels call BLAS
# on small blocks, where a thread pool on a shared 2-core machine costs more than it gives.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from statevector import DensityMatrix, QuantumCircuit  # noqa: E402
from statevector import noise as our_noise  # noqa: E402
from statevector.noise import trajectory_counts  # noqa: E402


def layered(n: int, layers: int, seed: int, lib):
    """The benchmark circuit, built by the same calls on our QuantumCircuit and on Qiskit's."""
    rng = np.random.default_rng(seed)
    qc = lib(n)
    for _ in range(layers):
        for q in range(n):
            qc.u(*rng.uniform(-np.pi, np.pi, 3), q)
        for q in range(n - 1):
            qc.cx(q, q + 1)
    return qc


def model(mod, kind: str):
    m = mod.NoiseModel(basis_gates=["cx", "u"])
    err_cx, err_u = mod.depolarizing_error(1e-3, 2), mod.depolarizing_error(1e-4, 1)
    if kind == "kraus":
        t_u = mod.thermal_relaxation_error(100, 150, 0.05)
        t_cx = mod.thermal_relaxation_error(100, 150, 0.3)
        err_cx, err_u = err_cx.compose(t_cx.tensor(t_cx)), err_u.compose(t_u)
    m.add_all_qubit_quantum_error(err_cx, ["cx"])
    m.add_all_qubit_quantum_error(err_u, ["u"])
    return m


def best(fn, repeats: int, min_total: float = 0.5, max_runs: int = 200) -> float:
    """The fastest of at least ``repeats`` runs, run until ``min_total`` seconds are spent (at most
    ``max_runs``): millisecond timings on a shared machine need many tries for a fair minimum."""
    times = []
    while len(times) < repeats or (sum(times) < min_total and len(times) < max_runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def machine() -> dict:
    import qiskit_aer

    info = {"python": platform.python_version(), "numpy": np.__version__,
            "qiskit_aer": qiskit_aer.__version__,
            "cpus": os.cpu_count(), "load_avg_1_5_15": os.getloadavg(),
            "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS")}
    try:
        with open("/proc/cpuinfo") as fh:
            info["cpu"] = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return info


def bench(n: int, kind: str, layers: int, shots: int, repeats: int) -> dict:
    import qiskit
    import qiskit_aer.noise as aer_noise
    from qiskit_aer import AerSimulator

    ours_qc = layered(n, layers, n, QuantumCircuit)
    ours_model, aer_model = model(our_noise, kind), model(aer_noise, kind)
    dm_qc = layered(n, layers, n, qiskit.QuantumCircuit)
    dm_qc.save_density_matrix()
    sv_qc = layered(n, layers, n, qiskit.QuantumCircuit)
    sv_qc.measure_all()
    aer_dm = AerSimulator(method="density_matrix", noise_model=aer_model)
    aer_sv = AerSimulator(method="statevector", noise_model=aer_model)
    # one check that both sides simulate the same thing: the density matrices agree
    ref = np.asarray(aer_dm.run(dm_qc).result().data()["density_matrix"])
    dev = float(np.max(np.abs(DensityMatrix.from_instruction(ours_qc, ours_model).data - ref)))
    row = {"n": n, "noise": kind, "gates": len(ours_qc.data), "shots": shots, "max_abs_dm_difference": dev}
    row["dm_ours_s"] = best(lambda: DensityMatrix.from_instruction(ours_qc, ours_model), repeats)
    row["dm_aer_s"] = best(lambda: aer_dm.run(dm_qc).result(), repeats)
    row["traj_ours_s"] = best(lambda: trajectory_counts(ours_qc, ours_model, shots, seed=1), repeats)
    row["traj_aer_s"] = best(lambda: aer_sv.run(sv_qc, shots=shots, seed_simulator=1).result(), repeats)
    return row


def _cells(ours: float, aer: float) -> str:
    return f"{ours:>9.4f} {aer:>9.4f} {ours / aer:>6.2f}"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--qubits", type=int, nargs="*", default=[6, 8, 10, 12])
    parser.add_argument("--layers", type=int, default=4, help="layers of u + cx ladder (default 4)")
    parser.add_argument("--shots", type=int, default=1000, help="shots of the trajectory runs (default 1000)")
    parser.add_argument("--repeats", type=int, default=3, help="repeats per timing; the minimum is kept")
    parser.add_argument("--json", metavar="PATH", help="also write the rows and machine info as JSON")
    args = parser.parse_args(argv)
    info = machine()
    print(json.dumps(info))
    print(f"{'n':>3} {'noise':>6} {'gates':>6} | {'dm ours':>9} {'dm aer':>9} {'ratio':>6} | "
          f"{'traj ours':>9} {'traj aer':>9} {'ratio':>6} | max|drho|")
    rows = []
    for n in args.qubits:
        for kind in ("pauli", "kraus"):
            r = bench(n, kind, args.layers, args.shots, args.repeats)
            rows.append(r)
            dm, traj = (_cells(r[x + "_ours_s"], r[x + "_aer_s"]) for x in ("dm", "traj"))
            print(f"{n:>3} {kind:>6} {r['gates']:>6} | {dm} | {traj} | {r['max_abs_dm_difference']:.1e}",
                  flush=True)
    info["load_avg_after"] = os.getloadavg()
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": info, "args": vars(args), "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
