"""Time per gate of the statevector kernels, as a ratio to the memory floor (one ``np.copyto`` of the
state), next to Qiskit Aer and qulacs measured in the same run.

For each n and each gate (h, ry, a complex u, cx, ccx, a 7-control ucry) on the low targets 0, 1, 2,
3 and 5 (where the run of amplitudes below the target is short and the kernel forms change), a middle
(n // 2) and a high (n - 1) target, with controls on the qubits just above the target (cyclically):

* ``kernel``: ``statevector.simulate.apply_operation`` on a preallocated state (the public dispatch
  path of ``run_circuit`` without the state copy), with OpenBLAS held to one thread as ``run_circuit``
  holds it;
* ``evolve``: ``Statevector.evolve`` of a one-gate circuit (includes copying the state);
* ``aer``: AerSimulator(method="statevector", fusion off), per-gate time estimated as
  (time of a circuit of K gates - time of 0 gates) / K, with ``save_statevector``, the times being
  Aer's own ``time_taken`` of the experiment (minimum over the repeats);
* ``qulacs``: ``gate.update_quantum_state`` on a ``QuantumState`` (no ucry there: "n/a").

Every time is the minimum over ``--repeats`` repeats. Threads are left as they are; the header prints
numpy's BLAS thread pools (threadpoolctl, if installed) and OPENBLAS_CORETYPE if set.

    python3 benchmarks/bench_statevector.py            # n = 10, 14, 18, 22, 24
    python3 benchmarks/bench_statevector.py --quick    # n = 10, 14, 18
    python3 benchmarks/bench_statevector.py --json out.json
    python3 benchmarks/bench_statevector.py --qubits 22 --processes 5   # medians over 5 processes
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:  # measure this checkout's package, not an installed one
    sys.path.insert(0, ROOT)

from statevector import QuantumCircuit, Statevector  # noqa: E402
from statevector.blas import blas_threads  # noqa: E402
from statevector.simulate import apply_operation  # noqa: E402

GATES = ("h", "ry", "u", "cx", "ccx", "ucry")
#: The angles of the complex 1-qubit gate ``u(theta, phi, lam)``.
U_ANGLES = (0.3, 0.4, 0.5)
NUM_UCRY_CONTROLS = 7
#: The speed issue's targets: 1-qubit and controlled gates within this factor of the copy floor at
#: n >= 20 (it names 22-24 qubits) ...
FLOOR_TARGET = 1.5
#: ... and under this many microseconds per gate at n <= 10, the 7-control ucry included.
OVERHEAD_TARGET_US = 10.0


def positions(n: int) -> tuple:
    """(label, target) of the positions measured: qubits 0-3 and 5 (short runs below the target, where
    the kernel forms change), the middle one and the highest."""
    low = [("low", 0)] + [(f"q{q}", q) for q in (1, 2, 3, 5) if q < n // 2]
    return (*low, ("mid", n // 2), ("high", n - 1))


def gate_qubits(gate: str, target: int, n: int) -> list[int]:
    """(controls..., target) for cx/ccx, (target, ucontrols...) for ucry, (target,) otherwise."""
    ctl = {"cx": 1, "ccx": 2, "ucry": NUM_UCRY_CONTROLS}.get(gate, 0)
    controls = [(target + 1 + j) % n for j in range(ctl)]
    return [target, *controls] if gate == "ucry" else [*controls, target]


def angles(k: int) -> np.ndarray:
    return np.linspace(0.1, 2.9, 1 << k)


def ours(gate: str, qubits: list[int], n: int) -> QuantumCircuit:
    qc = QuantumCircuit(n)
    if gate == "h":
        qc.h(qubits[0])
    elif gate == "ry":
        qc.ry(0.3, qubits[0])
    elif gate == "u":
        qc.u(*U_ANGLES, qubits[0])
    elif gate == "cx":
        qc.cx(*qubits)
    elif gate == "ccx":
        qc.ccx(*qubits)
    else:
        qc.ucry(list(angles(NUM_UCRY_CONTROLS)), qubits[1:], qubits[0])
    return qc


def best_time(fn, repeats: int, min_time: float = 2e-3) -> float:
    """Minimum over ``repeats`` of the mean time of ``number`` calls (``number`` sized to min_time)."""
    t0 = time.perf_counter()
    fn()
    once = time.perf_counter() - t0
    number = max(1, int(min_time / max(once, 1e-7)))
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def random_state(n: int, rng) -> np.ndarray:
    psi = rng.normal(size=1 << n) + 1j * rng.normal(size=1 << n)
    return psi / np.linalg.norm(psi)


class Aer:
    """Per-gate time of AerSimulator(method="statevector") by differencing circuits of K and 0 gates."""

    def __init__(self):
        from qiskit_aer import AerSimulator

        self.sim = AerSimulator(method="statevector", fusion_enable=False)

    def circuit(self, gate: str, qubits: list[int], n: int, k: int):
        from qiskit import QuantumCircuit as QiskitCircuit
        from qiskit.circuit.library import UCGate

        qc = QiskitCircuit(n)
        qc.h(range(n))  # a dense state, so that nothing is skipped
        for _ in range(k):
            if gate == "h":
                qc.h(qubits[0])
            elif gate == "ry":
                qc.ry(0.3, qubits[0])
            elif gate == "u":
                qc.u(*U_ANGLES, qubits[0])
            elif gate == "cx":
                qc.cx(*qubits)
            elif gate == "ccx":
                qc.ccx(*qubits)
            else:  # Aer runs a uniformly controlled RY as its native "multiplexer" (qiskit's UCGate)
                mats = [np.array([[np.cos(a / 2), -np.sin(a / 2)], [np.sin(a / 2), np.cos(a / 2)]])
                        for a in angles(NUM_UCRY_CONTROLS)]
                qc.append(UCGate(mats), qubits)
        qc.save_statevector()
        return qc

    def per_gate(self, gate, qubits, n, repeats):
        """Aer's own experiment time (``result.results[0].time_taken``, no Python conversion)."""
        k = 64 if n <= 14 else 16
        c0, ck = self.circuit(gate, qubits, n, 0), self.circuit(gate, qubits, n, k)

        def taken(c):
            return min(self.sim.run(c).result().results[0].time_taken for _ in range(repeats))

        return max(taken(ck) - taken(c0), 0.0) / k


class Qulacs:
    def __init__(self):
        import qulacs

        self.q = qulacs

    def per_gate(self, gate, qubits, n, repeats, psi):
        g = self.q.gate
        if gate == "ucry":
            return None
        state = self.q.QuantumState(n)
        state.load(psi)
        op = {"h": lambda: g.H(qubits[0]), "ry": lambda: g.RY(qubits[0], 0.3),
              "u": lambda: g.U3(qubits[0], *U_ANGLES),
              "cx": lambda: g.CNOT(*qubits), "ccx": lambda: g.TOFFOLI(*qubits)}[gate]()
        return best_time(lambda: op.update_quantum_state(state), repeats)


def machine_info() -> dict:
    info = {"date": datetime.date.today().isoformat(), "python": platform.python_version(),
            "numpy": np.__version__, "cores": os.cpu_count(), "cpu": platform.processor()}
    try:
        with open("/proc/cpuinfo") as fh:
            info["cpu"] = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    try:
        from threadpoolctl import threadpool_info

        info["blas_threads"] = [f"{p.get('internal_api')}:{p.get('num_threads')}" for p in threadpool_info()]
    except ImportError:
        info["blas_threads"] = "threadpoolctl not installed"
    if "OPENBLAS_CORETYPE" in os.environ:
        info["OPENBLAS_CORETYPE"] = os.environ["OPENBLAS_CORETYPE"]
    for mod in ("qiskit_aer", "qulacs"):
        try:
            info[mod] = __import__(mod).__version__
        except ImportError:
            info[mod] = "not installed"
    return info


def bench(n: int, repeats: int, aer, qul, rng) -> list[dict]:
    psi = random_state(n, rng)
    dst = np.empty_like(psi)
    floor = best_time(lambda: np.copyto(dst, psi), repeats)
    rows = []
    for gate in GATES:
        for label, target in positions(n):
            qubits = gate_qubits(gate, target, n)
            qc = ours(gate, qubits, n)
            inst = qc.data[0]
            op, qargs = inst.operation, tuple(inst.qubits)
            with blas_threads(1):  # as run_circuit holds it (statevector/blas.py)
                kernel = best_time(lambda op=op, qargs=qargs: apply_operation(psi, n, op, qargs), repeats)
            sv = Statevector._from_owned(psi.copy())
            evolve = best_time(lambda sv=sv, qc=qc: sv.evolve(qc), repeats)
            row = {"n": n, "gate": gate, "pos": label, "target": target, "qubits": qubits,
                   "copy_s": floor, "kernel_s": kernel, "evolve_s": evolve,
                   "aer_s": aer.per_gate(gate, qubits, n, repeats) if aer else None,
                   "qulacs_s": qul.per_gate(gate, qubits, n, repeats, psi) if qul else None}
            rows.append(row)
        floor = min(floor, best_time(lambda: np.copyto(dst, psi), repeats))
    for row in rows:  # the floor as the minimum over the whole row of measurements
        row["copy_s"] = floor
    return rows


def ratio(x, floor):
    return "n/a" if x is None else f"{x / floor:6.2f}"


def report(rows: list[dict]) -> None:
    print(f"{'n':>3} {'gate':>5} {'pos':>4} {'copy us':>9} {'kernel us':>10} {'kernel/copy':>11} "
          f"{'evolve/copy':>11} {'aer/copy':>9} {'qulacs/copy':>11}")
    for r in rows:
        f = r["copy_s"]
        print(f"{r['n']:>3} {r['gate']:>5} {r['pos']:>4} {f * 1e6:9.1f} {r['kernel_s'] * 1e6:10.1f} "
              f"{ratio(r['kernel_s'], f):>11} {ratio(r['evolve_s'], f):>11} {ratio(r['aer_s'], f):>9} "
              f"{ratio(r['qulacs_s'], f):>11}")
    print("\nworst position per gate (kernel/copy ratio; kernel us at n <= 10):")
    verdicts = []
    for n in sorted({r["n"] for r in rows}):
        cells = []
        for gate in GATES:
            worst = max((r for r in rows if r["n"] == n and r["gate"] == gate),
                        key=lambda r: r["kernel_s"])
            x = worst["kernel_s"] / worst["copy_s"]
            cells.append(f"{gate} {x:5.2f} ({worst['pos']})")
            if n >= 20 and gate != "ucry":
                verdicts.append((f"n={n} {gate}: {x:.2f}x copy", x <= FLOOR_TARGET))
            if n <= 10:
                us = worst["kernel_s"] * 1e6
                verdicts.append((f"n={n} {gate}: {us:.1f} us", us <= OVERHEAD_TARGET_US))
        print(f"  n={n:>2}: " + " | ".join(cells))
    print(f"\ntargets (n >= 20: 1q/controlled gates <= {FLOOR_TARGET}x copy; "
          f"n <= 10: <= {OVERHEAD_TARGET_US} us per gate):")
    for text, ok in verdicts:
        print(f"  {'met    ' if ok else 'NOT MET'} {text}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="n = 10, 14, 18 only")
    parser.add_argument("--json", metavar="PATH", help="also write the rows and machine info as JSON")
    parser.add_argument("--repeats", type=int, default=5, help="repeats per timing (the minimum is kept)")
    parser.add_argument("--qubits", type=int, nargs="*", help="explicit list of n (overrides --quick)")
    parser.add_argument("--no-aer", action="store_true", help="skip Qiskit Aer")
    parser.add_argument("--processes", type=int, default=1, metavar="K",
                        help="measure in K fresh processes and report each cell's median ratio (the same "
                             "kernel lands at different speeds in different processes here, up to 1.4x)")
    args = parser.parse_args(argv)
    if args.processes < 1:
        parser.error(f"--processes: {args.processes} is not a positive count")
    if args.processes > 1:
        return across_processes(args, argv if argv is not None else sys.argv[1:])
    ns = args.qubits or ([10, 14, 18] if args.quick else [10, 14, 18, 22, 24])
    info = machine_info()
    for k, v in info.items():
        print(f"# {k}: {v}")
    aer = None if args.no_aer else Aer()
    try:
        qul = Qulacs()
    except ImportError:
        qul = None
        print("# qulacs: not installed")
    rng = np.random.default_rng(0)
    rows = []
    for n in ns:
        rows += bench(n, args.repeats, aer, qul, rng)
        print(f"# n={n} done", flush=True)
    print()
    report(rows)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": info, "rows": rows}, fh, indent=1)


def across_processes(args, argv: list) -> None:
    """Run this script K times in fresh processes; per cell, the median (and range) of each ratio."""
    import subprocess
    import tempfile

    forwarded, skip = [], False
    for a in argv:  # everything but --processes / --json
        if skip:
            skip = False
        elif a in ("--processes", "--json"):
            skip = True
        elif not a.startswith(("--processes=", "--json=")):
            forwarded.append(a)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.processes):
            out = os.path.join(tmp, f"run{i}.json")
            subprocess.run([sys.executable, os.path.abspath(__file__), *forwarded, "--json", out],
                           check=True, stdout=subprocess.DEVNULL)
            with open(out) as fh:
                runs.append(json.load(fh))
            print(f"# process {i + 1}/{args.processes} done", flush=True)
    info = runs[0]["machine"]
    for k, v in info.items():
        print(f"# {k}: {v}")
    rows = []
    for cells in zip(*(r["rows"] for r in runs)):
        row = dict(cells[0])
        floor = float(np.median([c["copy_s"] for c in cells]))
        row["copy_s"] = floor
        for key in ("kernel_s", "evolve_s", "aer_s", "qulacs_s"):
            if row.get(key) is not None:
                ratios = [c[key] / c["copy_s"] for c in cells]
                row[key] = float(np.median(ratios)) * floor
                row[key.replace("_s", "_ratio_range")] = [min(ratios), max(ratios)]
        rows.append(row)
    print(f"\nmedian over {args.processes} processes of each ratio to that process's copy floor:")
    report(rows)
    print("\nrange over the processes (kernel/copy):")
    for r in rows:
        lo, hi = r["kernel_ratio_range"]
        print(f"  n={r['n']} {r['gate']:>4} {r['pos']:>4}: {lo:5.2f} - {hi:5.2f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": info, "processes": args.processes, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
