"""Counts from a 20-qubit circuit: our Sampler next to Qiskit Aer, measured in the same run.

The circuit: ``--layers`` layers of RY on every qubit and a CX ladder (20 qubits by default), then
``measure_all``. Rows:

* ``simulate``: ``Statevector(circuit without the measurements)`` -- one simulation, the floor;
* ``sampler (terminal)``: ``Sampler(seed).run([circuit], shots)`` -- the fast path (one simulation,
  then ``shots`` draws from the final distribution);
* ``Aer (terminal)``: ``AerSimulator(method="statevector").run(transpiled, shots)`` wall time
  (Aer samples terminal measurements from one simulation too);
* ``sampler (mid-circuit)`` / ``Aer (mid-circuit)``: the same circuit with one mid-circuit
  measurement of qubit 0 and a reset before the last layer, so that terminal sampling does not
  apply: ours splits the shots into the two outcome groups (two simulations of the tail), Aer runs
  shot by shot, so it gets ``--mid-shots`` shots and its time is also given per shot.

Every time is the minimum over ``--repeats`` repeats (wall clock).

    PYTHONPATH=. python3 benchmarks/bench_sampler.py                  # 20 qubits, 10^5 shots
    PYTHONPATH=. python3 benchmarks/bench_sampler.py --qubits 16 --shots 10000 --json out.json
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import time

import numpy as np

from statevector import QuantumCircuit, Sampler, Statevector


def build(n: int, layers: int, mid: bool) -> QuantumCircuit:
    rng = np.random.default_rng(5)
    qc = QuantumCircuit(n, 1) if mid else QuantumCircuit(n)
    for layer in range(layers):
        if mid and layer == layers - 1:
            qc.measure(0, 0)
            qc.reset(0)
        for q in range(n):
            qc.ry(float(rng.uniform(0, np.pi)), q)
        for q in range(n - 1):
            qc.cx(q, q + 1)
    qc.measure_all()
    return qc


def best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def to_qiskit(qc: QuantumCircuit):
    import qiskit.qasm2

    from statevector import qasm2

    return qiskit.qasm2.loads(qasm2.dumps(qc))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--qubits", type=int, default=20)
    ap.add_argument("--layers", type=int, default=4)
    ap.add_argument("--shots", type=int, default=100_000)
    ap.add_argument("--mid-shots", type=int, default=200, help="shots for Aer's shot-by-shot mid-circuit run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", help="also write the rows to this file")
    args = ap.parse_args()

    import qiskit
    import qiskit_aer
    from qiskit import transpile

    n, shots = args.qubits, args.shots
    cpu = platform.processor() or platform.machine()
    print(f"# {datetime.datetime.now().isoformat(timespec='minutes')}  {cpu}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}; numpy {np.__version__}, "
          f"qiskit {qiskit.__version__}, qiskit-aer {qiskit_aer.__version__}")
    print(f"# n = {n}, {args.layers} layers, {shots} shots; min of {args.repeats} repeats")
    terminal, mid = build(n, args.layers, False), build(n, args.layers, True)
    bare = terminal.remove_final_measurements(inplace=False)
    sim = qiskit_aer.AerSimulator(method="statevector", seed_simulator=1)
    aer_terminal, aer_mid = transpile(to_qiskit(terminal), sim), transpile(to_qiskit(mid), sim)

    rows = {}
    rows["simulate"] = best(lambda: Statevector(bare), args.repeats)
    reps = args.repeats
    rows["sampler (terminal)"] = best(lambda: Sampler(seed=1).run([terminal], shots=shots).result(), reps)
    rows["Aer (terminal)"] = best(lambda: sim.run(aer_terminal, shots=shots).result(), reps)
    rows["sampler (mid-circuit)"] = best(lambda: Sampler(seed=1).run([mid], shots=shots).result(), reps)
    aer_mid_s = best(lambda: sim.run(aer_mid, shots=args.mid_shots).result(), 1)
    rows[f"Aer (mid-circuit, {args.mid_shots} shots)"] = aer_mid_s

    print("| run | time (s) | ratio to simulate |")
    print("|---|---|---|")
    for name, t in rows.items():
        print(f"| {name} | {t:.3g} | {t / rows['simulate']:.2f}x |")
    per_shot_aer = aer_mid_s / args.mid_shots
    print(f"\nterminal: Aer / ours = {rows['Aer (terminal)'] / rows['sampler (terminal)']:.2f}x")
    print(f"mid-circuit: Aer per shot {per_shot_aer * 1e3:.3g} ms; Aer at {shots} shots (extrapolated) / "
          f"ours = {per_shot_aer * shots / rows['sampler (mid-circuit)']:.0f}x")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"n": n, "layers": args.layers, "shots": shots, "mid_shots": args.mid_shots,
                       "seconds": rows}, fh, indent=2)


if __name__ == "__main__":
    main()
