"""Benchmark: the full canonical-QAE outcome distribution, n = 7 index qubits, m = 4..14.

Ours: ``AmplitudeCircuits(problem).qpe_run(m)``, fresh each time (build + simulate), and the
simulation alone (``Statevector.from_instruction`` on a circuit built beforehand).  Competitors, on
the same circuit (A = H on the index register + UCRYGate onto the ancilla, objective qubit the
ancilla), in the same run:

* ``qiskit-algorithms``: ``AmplitudeEstimation(m, sampler=StatevectorSampler()).estimate(problem)``;
* ``Aer``: the ``AmplitudeEstimation.construct_circuit`` circuit, transpiled for ``AerSimulator``
  (statevector method) and run; its exact statevector gives the outcome distribution that is compared
  with ours (max |P_aer - P_ours|; Qiskit's evaluation register is read bit-reversed, as in
  qiskit-algorithms' ``_evaluate_statevector_results``).

Each competitor point runs in a child process killed after ``--budget`` seconds; once a competitor
misses the budget, its larger m are skipped.  Usage::

    python3 benchmarks/bench_qae.py [--quick] [--m-max 14] [--budget 60] [--json]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import sys
import time
from datetime import datetime, timezone

import numpy as np

from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.circuits.oracle import oracle_angles
from qfp_circuits.physics.problem import FPProblem
from statevector import Statevector


def _qiskit_problem(problem: FPProblem):
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import UCRYGate
    from qiskit_algorithms import EstimationProblem

    n = problem.num_index_qubits
    a = QuantumCircuit(n + 1, name="A")
    a.h(range(n))
    a.append(UCRYGate(list(oracle_angles(problem))), [n, *range(n)])  # target first, then controls
    return EstimationProblem(state_preparation=a, objective_qubits=[n])


def _bit_reverse_perm(m: int) -> np.ndarray:
    i = np.arange(2**m)
    return np.array([int(format(k, f"0{m}b")[::-1], 2) for k in i])


def _run_qiskit_algorithms(problem: FPProblem, m: int) -> dict:
    from qiskit.primitives import StatevectorSampler
    from qiskit_algorithms import AmplitudeEstimation

    ep = _qiskit_problem(problem)
    t0 = time.perf_counter()
    res = AmplitudeEstimation(m, sampler=StatevectorSampler(default_shots=4096, seed=1)).estimate(ep)
    return {"total_s": time.perf_counter() - t0, "estimate": float(res.estimation)}


def _run_aer(problem: FPProblem, m: int) -> dict:
    from qiskit import transpile
    from qiskit_aer import AerSimulator
    from qiskit_algorithms import AmplitudeEstimation

    ep = _qiskit_problem(problem)
    t0 = time.perf_counter()
    qc = AmplitudeEstimation(m).construct_circuit(ep, measurement=False)
    qc.save_statevector()
    sim = AerSimulator(method="statevector")
    tqc = transpile(qc, sim)
    t1 = time.perf_counter()
    sv = np.asarray(sim.run(tqc).result().get_statevector())
    t2 = time.perf_counter()
    # qiskit-algorithms puts the evaluation register on qubits 0..m-1 (little-endian index)
    probs = (np.abs(sv) ** 2).reshape(-1, 2**m).sum(axis=0)
    return {"total_s": t2 - t0, "run_s": t2 - t1, "transpile_s": t1 - t0,
            "probs": probs[_bit_reverse_perm(m)].tolist()}


def _child(fn, problem, m, conn):
    try:
        conn.send(fn(problem, m))
    except Exception as exc:  # reported, not raised: the parent records the failure
        conn.send({"error": f"{type(exc).__name__}: {exc}"})
    conn.close()


def _timed_child(fn, problem, m, budget: float) -> dict:
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(fn, problem, m, child))
    t0 = time.perf_counter()
    proc.start()
    child.close()
    out = parent.recv() if parent.poll(budget) else {"error": f"over budget ({budget:g} s)"}
    proc.join(1)
    if proc.is_alive():
        proc.kill()
        proc.join()
    out["wall_s"] = time.perf_counter() - t0
    return out


def _ours(problem: FPProblem, m: int, repeats: int) -> dict:
    totals, sims = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run = AmplitudeCircuits(problem).qpe_run(m)
        totals.append(time.perf_counter() - t0)
        circ = AmplitudeCircuits(problem)
        qc = circ.qpe_circuit(m)
        nw = circ.num_work_qubits
        t0 = time.perf_counter()
        Statevector.from_instruction(qc).probabilities(list(range(nw, nw + m)))
        sims.append(time.perf_counter() - t0)
    return {"total_s": min(totals), "simulate_s": min(sims), "probs": run.probabilities}


def machine() -> dict:
    import qiskit
    import qiskit_aer
    import qiskit_algorithms
    import scipy

    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    date = datetime.now(timezone.utc).isoformat(timespec="seconds")
    return {"cpu": cpu, "cores": os.cpu_count(), "date": date,
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "qiskit": qiskit.__version__, "qiskit_aer": qiskit_aer.__version__,
            "qiskit_algorithms": qiskit_algorithms.__version__}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="m = 4..10")
    ap.add_argument("--m-min", type=int, default=4)
    ap.add_argument("--m-max", type=int, default=None, help="default 14 (quick: 10)")
    ap.add_argument("--budget", type=float, default=60.0, help="seconds per competitor point")
    ap.add_argument("--repeats", type=int, default=3, help="our runs per point (best of), for m <= 10")
    ap.add_argument("--skip", nargs="*", default=[], choices=("qiskit_algorithms", "aer"),
                    help="competitors not to run")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    m_max = args.m_max if args.m_max is not None else (10 if args.quick else 14)
    problem = FPProblem.paper(7)
    alive = {name: name not in args.skip for name in ("qiskit_algorithms", "aer")}
    rows = []
    for m in range(args.m_min, m_max + 1):
        row = {"m": m, **{k: v for k, v in _ours(problem, m, args.repeats if m <= 10 else 1).items()}}
        ours = row.pop("probs")
        for name, fn in (("qiskit_algorithms", _run_qiskit_algorithms), ("aer", _run_aer)):
            if not alive[name]:
                row[name] = {"skipped": "--skip" if name in args.skip else "an earlier m missed the budget"}
                continue
            res = _timed_child(fn, problem, m, args.budget)
            if "error" in res:
                alive[name] = False
            if "probs" in res:
                res["max_abs_diff"] = float(np.abs(np.asarray(res.pop("probs")) - ours).max())
            row[name] = res
        rows.append(row)
        print(_fmt(row), file=sys.stderr if args.json else sys.stdout, flush=True)
    out = {"machine": machine(), "problem": "FPProblem.paper(7)", "budget_s": args.budget, "rows": rows}
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        print(json.dumps(out["machine"]))
    return 0


def _fmt(row: dict) -> str:
    def comp(name):
        r = row[name]
        if "total_s" not in r:
            return f"{name}: {r.get('error') or r.get('skipped')}"
        extra = f", diff {r['max_abs_diff']:.1e}" if "max_abs_diff" in r else ""
        run = f" (run only {r['run_s']:.3g} s)" if "run_s" in r else ""
        return f"{name} {r['total_s']:.3g} s{run} = {r['total_s'] / row['total_s']:.3g}x ours{extra}"

    return (f"m={row['m']:2d} ours {row['total_s']:.3g} s (simulate {row['simulate_s']:.3g} s) | "
            f"{comp('qiskit_algorithms')} | {comp('aer')}")


if __name__ == "__main__":
    sys.exit(main())
