"""Whole circuits of 14-24 qubits: ours (fusion on and off) against Aer and qulacs, in the same run.

The suite is generated here, seeded, in the shapes of the usual benchmark suites (QASMBench, the
qsim/qulacs benchmarks, Aer's): layered variational ansatzes, QFT, Trotterised Ising, adders, BV,
GHZ and W states, quantum-volume and random circuits, and the paper's QAE. Each circuit is a list of
plain gate specs built into all three libraries, so that every library runs the same gates; the final
states are compared (max |psi_ours - psi_other|).

Timed, each the best of ``--repeats`` (default 3) wall-clock runs from |0...0> to the final
statevector:

* ours: ``Statevector.from_instruction(qc)`` (fusion on, the default) and
  ``run_circuit(qc, psi, fusion=False)``; one thread (numpy; BLAS held to one thread while simulating);
* Aer: ``AerSimulator(method="statevector", max_parallel_threads=t)`` with its default fusion, t = 1
  and 2, ``run(qc).result()`` on the circuit with ``save_statevector`` (no transpile needed: every gate
  here is an Aer instruction);
* qulacs: ``update_quantum_state`` on a fresh ``QuantumState``, without and with
  ``QuantumCircuitOptimizer().optimize(circuit, 2)`` (the optimisation time excluded, as it is done
  once per circuit), in a child process with ``OMP_NUM_THREADS=1``.

"paper QAE" runs the canonical QAE circuit of ``FPProblem.paper(7)`` with m evaluation qubits; the
competitors get A and each controlled Q^(2^j) as dense unitaries (Q's unitary computed by us), ours
its own circuit (powers of the sub-circuit Q; the row "ours on the unitaries" gives the same
circuit as theirs).

    python3 benchmarks/bench_circuits.py [--repeats 3] [--only NAME ...] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from datetime import datetime, timezone

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)


# ---- the suite: lists of (name, qubits, params) ------------------------------------------------------
def _layered_rot(n, layers, rng):
    """A dnn-style layered ansatz: rx ry rz on every qubit, then a cx ladder (QASMBench's dnn shape)."""
    out = []
    for _ in range(layers):
        for q in range(n):
            out += [(g, (q,), (rng.uniform(0, 2 * math.pi),)) for g in ("rx", "ry", "rz")]
        out += [("cx", (q, q + 1), ()) for q in range(n - 1)]
    return out


def _hea(n, layers, rng):
    """A hardware-efficient ansatz: ry rz on every qubit, then cz on a brickwork of pairs."""
    out = []
    for layer in range(layers):
        for q in range(n):
            out += [(g, (q,), (rng.uniform(0, 2 * math.pi),)) for g in ("ry", "rz")]
        out += [("cz", (q, q + 1), ()) for q in range(layer % 2, n - 1, 2)]
    return out


def _qft(n):
    out = []
    for j in reversed(range(n)):
        out.append(("h", (j,), ()))
        out += [("cp", (k, j), (math.pi / 2 ** (j - k),)) for k in reversed(range(j))]
    out += [("swap", (k, n - 1 - k), ()) for k in range(n // 2)]
    return out


def _ising(n, steps, dt=0.1, j=1.0, hx=0.7):
    """First-order Trotter steps of H = J sum Z_i Z_{i+1} + h sum X_i, ZZ as cx rz cx."""
    out = [("h", (q,), ()) for q in range(n)]
    for _ in range(steps):
        for q in range(n - 1):
            out += [("cx", (q, q + 1), ()), ("rz", (q + 1,), (2 * j * dt,)), ("cx", (q, q + 1), ())]
        out += [("rx", (q,), (2 * hx * dt,)) for q in range(n)]
    return out


def _cuccaro(bits, a, b):
    """Cuccaro ripple-carry adder on qubits cin, (a_i, b_i) interleaved, cout: b <- a + b."""
    cin, cout = 0, 2 * bits + 1
    qa = [1 + 2 * i for i in range(bits)]
    qb = [2 + 2 * i for i in range(bits)]
    out = [("x", (qa[i],), ()) for i in range(bits) if a >> i & 1]
    out += [("x", (qb[i],), ()) for i in range(bits) if b >> i & 1]

    def maj(x, y, z):
        return [("cx", (z, y), ()), ("cx", (z, x), ()), ("ccx", (x, y, z), ())]

    def uma(x, y, z):
        return [("ccx", (x, y, z), ()), ("cx", (z, x), ()), ("cx", (x, y), ())]

    chain = [cin] + qa
    for i in range(bits):
        out += maj(chain[i], qb[i], qa[i])
    out.append(("cx", (qa[-1], cout), ()))
    for i in reversed(range(bits)):
        out += uma(chain[i], qb[i], qa[i])
    return out


def _draper(bits, a, b):
    """Draper's QFT adder: b <- a + b mod 2^bits, a on qubits 0..bits-1, b above."""
    qa, qb = list(range(bits)), list(range(bits, 2 * bits))
    out = [("x", (qa[i],), ()) for i in range(bits) if a >> i & 1]
    out += [("x", (qb[i],), ()) for i in range(bits) if b >> i & 1]
    qft = [(g, tuple(qb[q] for q in qs), p) for g, qs, p in _qft(bits) if g != "swap"]
    out += qft
    for i in range(bits):
        for k in range(i, bits):  # add a_i * 2^i into the phase of b_k
            out.append(("cp", (qa[i], qb[k]), (math.pi / 2 ** (k - i),)))
    out += [(g, qs, tuple(-x for x in p)) for g, qs, p in reversed(qft)]
    return out


def _bv(n, secret):
    anc = n - 1
    out = [("x", (anc,), ())] + [("h", (q,), ()) for q in range(n)]
    out += [("cx", (q, anc), ()) for q in range(n - 1) if secret >> q & 1]
    out += [("h", (q,), ()) for q in range(n - 1)]
    return out


def _ghz(n):
    return [("h", (0,), ())] + [("cx", (q, q + 1), ()) for q in range(n - 1)]


def _w(n):
    """W state by the cascade of controlled RY and CX (as QASMBench's wstate)."""
    out = [("x", (0,), ())]
    for q in range(n - 1):
        theta = 2 * math.acos(math.sqrt(1 / (n - q)))
        out += [("cry", (q, q + 1), (theta,)), ("cx", (q + 1, q), ())]
    return out


def _haar(rng, dim):
    z = (rng.standard_normal((dim, dim)) + 1j * rng.standard_normal((dim, dim))) / np.sqrt(2)
    q, r = np.linalg.qr(z)
    return q * (np.diag(r) / np.abs(np.diag(r)))


def _quantum_volume(n, depth, rng):
    out = []
    for _ in range(depth):
        perm = rng.permutation(n)
        out += [("unitary", (int(perm[2 * i]), int(perm[2 * i + 1])), (_haar(rng, 4),))
                for i in range(n // 2)]
    return out


def _random(n, gates, rng):
    out = []
    for _ in range(gates):
        if rng.random() < 0.6:
            out.append(("u", (int(rng.integers(n)),), tuple(rng.uniform(-math.pi, math.pi, 3))))
        else:
            a, b = rng.choice(n, 2, replace=False)
            out.append(("cx", (int(a), int(b)), ()))
    return out


def _qae_specs(m):
    """The paper's canonical QAE (n = 7, m evaluation qubits) with A and the controlled powers dense."""
    from qfp_circuits.circuits.execution import AmplitudeCircuits
    from qfp_circuits.physics.problem import FPProblem
    from statevector.operator import Operator

    ac = AmplitudeCircuits(FPProblem.paper(7))
    nw = ac.num_work_qubits
    a = Operator(ac.oracle).data
    q = Operator(ac.grover).data
    out = [("unitary", tuple(range(nw)), (a,))] + [("h", (nw + j,), ()) for j in range(m)]
    power = q
    for j in range(m):
        c = np.eye(2 * q.shape[0], dtype=complex)  # control = qubit 0 of the gate (LSB)
        c[1::2, 1::2] = power
        out.append(("unitary", (nw + j, *range(nw)), (c,)))
        power = power @ power
    iqft = [(g, tuple(nw + x for x in qs), tuple(-p for p in ps)) for g, qs, ps in reversed(_qft(m))]
    return out + iqft, ac.qpe_circuit(m)


def suite(rng_seed: int = 2024):
    rng = np.random.default_rng(rng_seed)
    cases = [
        ("dnn (rx ry rz + cx ladder)", 16, _layered_rot(16, 32, rng)),
        ("hardware-efficient ry rz + cz", 20, _hea(20, 8, rng)),
        ("qft", 18, _qft(18)),
        ("qft", 22, _qft(22)),
        ("Ising Trotter, 10 steps", 18, _ising(18, 10)),
        ("Ising Trotter, 5 steps", 22, _ising(22, 5)),
        ("Cuccaro adder 8+8 bits", 18, _cuccaro(8, 173, 94)),
        ("Draper QFT adder 8+8 bits", 16, _draper(8, 173, 94)),
        ("Bernstein-Vazirani", 19, _bv(19, 0b101101110010110101)),
        ("GHZ", 22, _ghz(22)),
        ("W state", 16, _w(16)),
        ("quantum volume, depth 16", 16, _quantum_volume(16, 16, rng)),
        ("random u + cx, 600 gates", 20, _random(20, 600, rng)),
    ]
    return cases


# ---- builders --------------------------------------------------------------------------------------------
def build_ours(n, specs):
    from statevector import QuantumCircuit

    qc = QuantumCircuit(n)
    for g, qs, ps in specs:
        if g == "unitary":
            qc.unitary(ps[0], list(qs))
        else:
            getattr(qc, g)(*ps, *qs)
    return qc


def build_qiskit(n, specs, save: bool = True):
    import qiskit_aer  # noqa: F401  (registers save_statevector)
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import UnitaryGate

    qc = QuantumCircuit(n)
    for g, qs, ps in specs:
        if g == "unitary":
            # a writeable copy: Aer 0.18.4 applies the transpose of a read-only matrix (benchmarks/README.md)
            qc.append(UnitaryGate(np.array(ps[0]), check_input=False), list(qs))
        else:
            getattr(qc, g)(*ps, *qs)
    if save:
        qc.save_statevector()
    return qc


def build_qulacs(n, specs):
    import qulacs
    from qulacs import gate as qg

    c = qulacs.QuantumCircuit(n)
    simple = {"h": qg.H, "x": qg.X, "cx": qg.CNOT, "cz": qg.CZ, "swap": qg.SWAP, "ccx": qg.TOFFOLI}
    rot = {"rx": qg.RotX, "ry": qg.RotY, "rz": qg.RotZ}
    for g, qs, ps in specs:
        if g in simple:
            c.add_gate(simple[g](*qs))
        elif g in rot:
            c.add_gate(rot[g](qs[0], ps[0]))
        elif g == "u":
            c.add_gate(qg.U3(qs[0], *ps))
        elif g in ("cp", "cry"):
            base = qg.U1(qs[1], ps[0]) if g == "cp" else qg.RotY(qs[1], ps[0])
            m = qg.to_matrix_gate(base)
            m.add_control_qubit(qs[0], 1)
            c.add_gate(m)
        elif g == "unitary":
            c.add_gate(qg.DenseMatrix(list(qs), ps[0]))
        else:
            raise ValueError(g)
    return c


# ---- timing ----------------------------------------------------------------------------------------------
def best(fn, repeats):
    out, t = None, float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        t = min(t, time.perf_counter() - t0)
    return t, out


def time_ours(qc, repeats):
    from statevector import Statevector
    from statevector.simulate import run_circuit

    def off():
        psi = np.zeros(1 << qc.num_qubits, dtype=complex)
        psi[0] = 1
        return run_circuit(qc, psi, fusion=False)

    t_on, s_on = best(lambda: Statevector.from_instruction(qc).data, repeats)
    t_off, s_off = best(off, repeats)
    return t_on, t_off, s_on, float(np.max(np.abs(s_on - s_off)))


def time_aer(qc, threads, repeats):
    from qiskit_aer import AerSimulator

    sim = AerSimulator(method="statevector", max_parallel_threads=threads)
    sim.run(qc).result()  # warm-up (library load, first allocation)
    return best(lambda: np.asarray(sim.run(qc).result().get_statevector()), repeats)


def qulacs_child(payload_path, out_path, repeats):
    """Runs in a child process with OMP_NUM_THREADS=1: every case, plain and optimised."""
    import pickle

    import qulacs
    from qulacs.circuit import QuantumCircuitOptimizer

    with open(payload_path, "rb") as fh:
        cases = pickle.load(fh)
    res = []
    for n, specs in cases:
        row = {}
        for opt in (False, True):
            c = build_qulacs(n, specs)
            if opt:
                QuantumCircuitOptimizer().optimize(c, 2)

            def run(c=c, n=n):
                s = qulacs.QuantumState(n)
                c.update_quantum_state(s)
                return s.get_vector()

            t, vec = best(run, repeats)
            row["opt" if opt else "plain"] = t
            row["vec_" + ("opt" if opt else "plain")] = vec
        res.append(row)
    with open(out_path, "wb") as fh:
        pickle.dump(res, fh)


def run_qulacs(cases, repeats):
    import pickle
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        inp, out = os.path.join(d, "in.pkl"), os.path.join(d, "out.pkl")
        with open(inp, "wb") as fh:
            pickle.dump(cases, fh)
        env = dict(os.environ, OMP_NUM_THREADS="1")
        here = os.path.dirname(os.path.abspath(__file__))
        code = (f"import sys; sys.path.insert(0, {ROOT!r}); sys.path.insert(0, {here!r}); "
                f"import bench_circuits as b; b.qulacs_child({inp!r}, {out!r}, {repeats})")
        subprocess.run([sys.executable, "-c", code], env=env, check=True)
        with open(out, "rb") as fh:
            return pickle.load(fh)


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    import qiskit_aer
    import qulacs

    from statevector.blas import blas_info

    return (f"{cpu}, {os.cpu_count()} cores, load average {load:.1f} at the start; Python "
            f"{platform.python_version()}, numpy {np.__version__}, qiskit-aer {qiskit_aer.__version__}, "
            f"qulacs {qulacs.__version__}; OpenBLAS threads outside simulation {blas_info()['threads']}; "
            f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', 'unset')}, "
            f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE', 'unset')}; "
            f"{datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M')} UTC")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", nargs="*", help="substrings of case names to run")
    ap.add_argument("--qae-m", type=int, nargs="*", default=[6, 8], help="paper QAE evaluation qubits")
    ap.add_argument("--json", help="write every row here")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error(f"--repeats must be >= 1, got {args.repeats}")
    header = machine()
    cases = [(f"{name}", n, specs, None) for name, n, specs in suite()]
    for m in args.qae_m:
        specs, native = _qae_specs(m)
        cases.append((f"paper QAE, m = {m}", 8 + m, specs, native))
    if args.only:
        cases = [c for c in cases if any(s in c[0] for s in args.only)]
    qul = run_qulacs([(n, specs) for _, n, specs, _ in cases], args.repeats)
    rows = []
    for (name, n, specs, native), qrow in zip(cases, qul):
        ours_qc = build_ours(n, specs)
        on, off, state, fdiff = time_ours(ours_qc, args.repeats)
        qk = build_qiskit(n, specs)
        a1, s1 = time_aer(qk, 1, args.repeats)
        a2, _ = time_aer(qk, 2, args.repeats)
        row = {"circuit": name, "qubits": n, "gates": len(specs), "ours": on, "ours_nofusion": off,
               "aer1": a1, "aer2": a2, "qulacs": qrow["plain"], "qulacs_opt": qrow["opt"],
               "diff_fusion": fdiff, "diff_aer": float(np.max(np.abs(s1 - state))),
               "diff_qulacs": float(max(np.max(np.abs(qrow["vec_plain"] - state)),
                                        np.max(np.abs(qrow["vec_opt"] - state))))}
        if native is not None:
            from statevector import Statevector

            row["ours_unitaries"] = on
            row["ours"], nat = best(lambda native=native: Statevector.from_instruction(native).data,
                                    args.repeats)
            row["diff_native"] = float(np.max(np.abs(nat - state)))
        rows.append(row)
        print(json.dumps({k: (round(v, 5) if isinstance(v, float) else v) for k, v in row.items()}),
              flush=True)
    print_table(header, rows)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": header, "rows": rows}, fh, indent=1)
    return 0


def print_table(header, rows) -> None:
    print(f"\nMachine: {header}\n")
    print("| circuit | qubits | gates | ours (ms) | ours, no fusion | Aer 1 thread | Aer 2 threads | "
          "qulacs | qulacs optimised | Aer 1 / ours | Aer 2 / ours | qulacs opt / ours |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    r1, r2 = [], []
    for r in rows:
        r1.append(r["aer1"] / r["ours"])
        r2.append(r["aer2"] / r["ours"])
        print(f"| {r['circuit']} | {r['qubits']} | {r['gates']:,} | {1e3 * r['ours']:.1f} | "
              f"{1e3 * r['ours_nofusion']:.1f} | {1e3 * r['aer1']:.1f} | {1e3 * r['aer2']:.1f} | "
              f"{1e3 * r['qulacs']:.1f} | {1e3 * r['qulacs_opt']:.1f} | {r1[-1]:.2f} | {r2[-1]:.2f} | "
              f"{r['qulacs_opt'] / r['ours']:.2f} |")
    g1, g2 = math.exp(np.mean(np.log(r1))), math.exp(np.mean(np.log(r2)))
    print(f"\ngeometric mean Aer/ours: 1 thread {g1:.2f}, 2 threads {g2:.2f}; worst (Aer 1 thread): "
          f"{min(r1):.2f} ({rows[int(np.argmin(r1))]['circuit']})")
    worst = max(max(r["diff_aer"], r["diff_qulacs"], r["diff_fusion"]) for r in rows)
    print(f"largest state difference (fusion on/off, Aer, qulacs): {worst:.2g}")


if __name__ == "__main__":
    sys.exit(main())
