"""CX counts after decomposition to {cx, u}: ours (``count_ops_transpiled``) against Qiskit's ``transpile``.

Rows: a multi-controlled X with k = 3..10 controls (no ancilla); the Grover operator Q of the paper's
problem (``FPProblem.paper(7)``: 7 index qubits + 1 ancilla); Q controlled by one qubit; the canonical
QAE circuit (QPE on Q) for m = 4..8 evaluation qubits. Qiskit's side is Qiskit's own construction of
the same objects: ``MCXGate(k)``, ``EstimationProblem(A, objective_qubits=[7]).grover_operator`` (A = H
on the index register + ``UCRYGate`` onto the ancilla, the angles of ``oracle_angles``), its
``control(1)``, and ``AmplitudeEstimation(m).construct_circuit``, transpiled with
``basis_gates=["cx", "u"]`` at optimisation levels 0 and 3. Counts are exact and independent of the
machine; only Qiskit's time depends on it (each Qiskit point runs in a child process killed after
``--budget`` seconds, and after a miss the larger m of that level are skipped). Usage::

    python3 benchmarks/bench_cx_counts.py [--m-max 8] [--levels 0 3] [--budget 300] [--json]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:  # this checkout's packages, not an installed copy
    sys.path.insert(0, ROOT)

from qfp_circuits.circuits.execution import AmplitudeCircuits  # noqa: E402
from qfp_circuits.circuits.oracle import oracle_angles  # noqa: E402
from qfp_circuits.physics.problem import FPProblem  # noqa: E402
from statevector import QuantumCircuit  # noqa: E402
from statevector.decompose import count_ops_transpiled  # noqa: E402

N_INDEX = 7


def _ours() -> dict[str, int]:
    ac = AmplitudeCircuits(FPProblem.paper(N_INDEX))
    nw = ac.num_work_qubits
    rows = {}
    for k in range(3, 11):
        qc = QuantumCircuit(k + 1)
        qc.mcx(list(range(k)), k)
        rows[f"mcx, {k} controls"] = qc
    q = QuantumCircuit(nw)
    q.append(ac.q_gate, range(nw))
    cq = QuantumCircuit(nw + 1)
    cq.append(ac.q_gate.control(1), [nw, *range(nw)])
    rows["Q"], rows["controlled Q"] = q, cq
    for m in range(4, 9):
        rows[f"QPE, m = {m}"] = ac.qpe_circuit(m)
    return {name: count_ops_transpiled(qc).get("cx", 0) for name, qc in rows.items()}


def _qiskit_object(name: str):
    from qiskit import QuantumCircuit as QiskitCircuit
    from qiskit.circuit.library import MCXGate, UCRYGate
    from qiskit_algorithms import AmplitudeEstimation, EstimationProblem

    if name.startswith("mcx"):
        k = int(name.split(", ")[1].split()[0])
        qc = QiskitCircuit(k + 1)
        qc.append(MCXGate(k), range(k + 1))
        return qc
    a = QiskitCircuit(N_INDEX + 1, name="A")
    a.h(range(N_INDEX))
    a.append(UCRYGate(list(oracle_angles(FPProblem.paper(N_INDEX)))), [N_INDEX, *range(N_INDEX)])
    problem = EstimationProblem(state_preparation=a, objective_qubits=[N_INDEX])
    if name == "Q":
        return problem.grover_operator
    if name == "controlled Q":
        qc = QiskitCircuit(N_INDEX + 2)
        qc.append(problem.grover_operator.to_gate().control(1), [N_INDEX + 1, *range(N_INDEX + 1)])
        return qc
    return AmplitudeEstimation(int(name.split("= ")[1])).construct_circuit(problem, measurement=False)


def _qiskit_count(name: str, level: int, out) -> None:
    from qiskit import transpile

    t0 = time.perf_counter()
    tqc = transpile(_qiskit_object(name), basis_gates=["cx", "u"], optimization_level=level)
    out.put({"cx": int(tqc.count_ops().get("cx", 0)), "seconds": time.perf_counter() - t0})


def _qiskit(name: str, level: int, budget: float):
    ctx = mp.get_context("fork")
    out = ctx.Queue()
    proc = ctx.Process(target=_qiskit_count, args=(name, level, out))
    proc.start()
    proc.join(budget)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return None
    return out.get() if not out.empty() else None


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--m-max", type=int, default=8, choices=range(4, 9), metavar="{4..8}",
                        help="largest number of evaluation qubits of the QPE rows (default 8)")
    parser.add_argument("--levels", type=int, nargs="+", default=[0, 3], choices=range(4),
                        help="Qiskit optimisation levels (default 0 3)")
    parser.add_argument("--budget", type=float, default=300.0,
                        help="seconds for one Qiskit transpile before it is killed (default 300)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    if not args.budget > 0:
        parser.error(f"--budget must be positive, got {args.budget}")
    ours = {k: v for k, v in _ours().items()
            if not k.startswith("QPE") or int(k.split("= ")[1]) <= args.m_max}
    rows = []
    missed = set()
    for name, cx in ours.items():
        row = {"name": name, "ours": cx}
        for level in args.levels:
            hit = None if (name.startswith("QPE") and level in missed) else _qiskit(name, level, args.budget)
            if hit is None and name.startswith("QPE"):
                missed.add(level)
            row[f"qiskit_l{level}"] = hit
        rows.append(row)
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    head = "| circuit | ours (cx) | " + " | ".join(
        f"Qiskit level {lv} (cx) | Qiskit / ours | Qiskit time (s)" for lv in args.levels) + " |"
    print(head)
    print("|" + "---|" * (2 + 3 * len(args.levels)))
    for row in rows:
        cells = [row["name"], f"{row['ours']:,}"]
        for lv in args.levels:
            hit = row[f"qiskit_l{lv}"]
            cells += ([f"{hit['cx']:,}", f"{hit['cx'] / row['ours']:.2f}x", f"{hit['seconds']:.1f}"] if hit
                      else ["> budget", "-", f"> {args.budget:.0f}"])
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
