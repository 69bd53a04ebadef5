"""Generated benchmark circuits (MQT Bench, target-independent level) as OpenQASM 2 files: ours, Aer and
qulacs at 1 and 2 threads, in the same run, final states compared to Aer's.

The corpus is generated here, not stored: ``mqt.bench.get_benchmark(name, BenchmarkLevel.INDEP, n)``
(MQT Bench 2.3.0; its random parameters and random circuits are seeded inside MQT Bench, seed 10, so
the files are the same on every run), final measurements removed, exported by Qiskit's
``qasm2.dumps`` (a circuit it cannot export is decomposed once, as for ``ae``). Each file is then
loaded by each simulator the way a user would:

* ours: ``statevector.qasm2.loads`` (multi-controlled definitions recognised), then
  ``Statevector.from_instruction`` (fusion on from 14 qubits, the default) and
  ``run_circuit(..., fusion=False)``; threads: the compiled loops' ``max_parallel_threads`` (1 or 2);
* Aer 0.18: ``qiskit.qasm2.loads(..., custom_instructions=LEGACY_CUSTOM_INSTRUCTIONS)``, ``transpile``
  to the simulator at optimisation level 0 (Aer keeps mcx / mcphase as native instructions),
  ``save_statevector``; ``AerSimulator(method="statevector", max_parallel_threads=t)``, default fusion;
* qulacs 0.6.14: the circuit Aer runs, mapped to qulacs gates (named 1- and 2-qubit gates, a gate
  with a 1-qubit base under controls as a dense matrix on the target with control qubits, that matrix
  read from the whole controlled gate's operator (CUGate's controlled phase gamma is not in its
  ``base_gate``: reading the base gave randomcircuit 20 a fidelity of 0.46), every other gate as a
  dense matrix). Aer keeps a file's ``mcx`` / ``mcphase`` definition by its name and runs it as its
  native gate (by name alone, body unread); qulacs gets the same native gate. The fidelity checks
  that ours, which reads the body, agrees. Run by ``update_quantum_state`` in
  a child process with ``OMP_NUM_THREADS=t``.

Parsing, transpiling and building are excluded from every time (each is done once per file and
reported for ours as "load"); each time is the best of ``--repeats`` runs from |0...0> to the final
state (short runs repeated until they add up to 0.5 s, at most 40 times, for all three alike).
Every final state (Aer's, qulacs's, ours fused) is compared with ours unfused (the plain path): a time
whose state has a fidelity below 1 - 1e-9 is not reported ("disagrees" in the table, left out of the
ratios), and the summary lists those states.

    python3 benchmarks/bench_corpus.py [--sizes 12 16 20] [--only NAME ...] [--repeats 3] [--json out.json]
    python3 benchmarks/bench_corpus.py --table out.txt   # the table of a run's printed rows
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HERE = os.path.dirname(os.path.abspath(__file__))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

#: MQT Bench names and the sizes each is generated at (some exist only at some sizes, some grow too
#: fast: grover iterates ~pi/4 2^(n/2) times, qwalk has ~1,700 gates per qubit).
BENCHMARKS = {
    "ghz": None, "graphstate": None, "dj": None, "bv": None, "wstate": None, "qft": None,
    "qftentangled": None, "qpeexact": None, "ae": None, "hhl": None, "qnn": None, "qaoa": None,
    "vqe_su2": None, "vqe_real_amp": None, "vqe_two_local": None, "randomcircuit": None,
    "draper_qft_adder": None, "cdkm_ripple_carry_adder": None, "modular_adder": None,
    "multiplier": None, "rg_qft_multiplier": None, "bmw_quark_copula": None,
    "grover": (12, 16), "qwalk": (12, 16),
}
FIDELITY_MIN = 1 - 1e-9


def selected(only=None, exact=False) -> list[str]:
    """The benchmark names ``--only`` picks: those containing one of its substrings, or (``exact``)
    equal to one of its names; every name without it."""
    if not only:
        return list(BENCHMARKS)
    return [name for name in BENCHMARKS if any((s == name) if exact else (s in name) for s in only)]


def corpus(sizes, only=None, exact=False):
    """[(label, qubits, OpenQASM 2 text)] from MQT Bench (see the module docstring)."""
    from mqt.bench import BenchmarkLevel, get_benchmark
    from qiskit import qasm2

    out = []
    for name, allowed in BENCHMARKS.items():
        if name not in selected(only, exact):
            continue
        for n in sizes:
            if allowed is not None and n not in allowed:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                qc = get_benchmark(name, BenchmarkLevel.INDEP, n)
            qc.remove_final_measurements()
            try:
                text = qasm2.dumps(qc)
            except Exception:  # a parameter Qiskit cannot write (ae's matrices): one level down
                text = qasm2.dumps(qc.decompose())
            out.append((f"{name} {qc.num_qubits}", qc.num_qubits, text))
    return out


# ---- ours ---------------------------------------------------------------------------------------------
#: A run shorter than this is repeated (up to MAX_REPEATS times) until the runs add up to it: on a
#: loaded machine a run of a few ms is often preempted for a whole time slice, and the best of three
#: would still hold one.
MIN_TOTAL_S = 0.5
MAX_REPEATS = 40
#: ... and long runs stop short of ``--repeats`` once they add up to this (one run at least): a 24-qubit
#: state is 256 MB and its runs take 1-40 s, so ``--sizes 16 20 24 --repeats 3`` takes the best of 3 where
#: a run is under 4 s and fewer above (the JSON keeps each time's count of runs: ``runs_*``).
MAX_TOTAL_S = 8.0


def best(fn, repeats):
    """The least wall-clock time of ``repeats`` runs (more for short runs, see MIN_TOTAL_S; fewer for long
    ones, see MAX_TOTAL_S), the last result and the number of runs."""
    out, t, total, done = None, float("inf"), 0.0, 0
    while (done < repeats and total < MAX_TOTAL_S) or (total < MIN_TOTAL_S and done < MAX_REPEATS):
        t0 = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t0
        t, total, done = min(t, dt), total + dt, done + 1
    return t, out, done


def time_ours(text, threads, repeats):
    from statevector import Statevector, qasm2
    from statevector.simulate import run_circuit
    from statevector.threads import max_parallel_threads

    t0 = time.perf_counter()
    qc = qasm2.loads(text)
    load = time.perf_counter() - t0

    def off():
        psi = np.zeros(1 << qc.num_qubits, dtype=complex)
        psi[0] = 1
        return run_circuit(qc, psi, fusion=False)

    with max_parallel_threads(threads):
        on = best(lambda: Statevector.from_instruction(qc).data, repeats)
        off = best(off, repeats)
    return load, on, off


# ---- Aer ----------------------------------------------------------------------------------------------
def qiskit_circuit(text):
    from qiskit import qasm2

    return qasm2.loads(text, custom_instructions=qasm2.LEGACY_CUSTOM_INSTRUCTIONS)


def time_aer(qc, threads, repeats):
    from qiskit import transpile
    from qiskit_aer import AerSimulator

    sim = AerSimulator(method="statevector", max_parallel_threads=threads)
    tq = transpile(qc, sim, optimization_level=0)
    tq.save_statevector()
    t0 = time.perf_counter()
    first = np.asarray(sim.run(tq).result().get_statevector())  # warm-up
    warm = time.perf_counter() - t0
    if warm >= MAX_TOTAL_S:  # a run of 8 s or more (24 qubits): the warm-up is the one run MAX_TOTAL_S allows
        return warm, first, 1
    del first
    return best(lambda: np.asarray(sim.run(tq).result().get_statevector()), repeats)


# ---- qulacs -------------------------------------------------------------------------------------------
def qulacs_ops(qc):
    """The Qiskit circuit as qulacs gate specs (name, qubits, payload; :func:`_encode_ops` writes them as
    JSON): transpiled for Aer's
    instruction set first (so mcx and mcphase stay whole), then mapped gate by gate."""
    from qiskit import transpile
    from qiskit.quantum_info import Operator
    from qiskit_aer import AerSimulator

    tq = transpile(qc, AerSimulator(method="statevector"), optimization_level=0)
    named = {"h": "H", "x": "X", "y": "Y", "z": "Z", "s": "S", "sdg": "Sdag", "t": "T", "tdg": "Tdag",
             "cx": "CNOT", "cz": "CZ", "swap": "SWAP", "ccx": "TOFFOLI"}
    ops = []
    for inst in tq.data:
        op, qs = inst.operation, [tq.find_bit(q).index for q in inst.qubits]
        if op.name in ("barrier", "delay"):
            continue
        if op.name in named:
            ops.append((named[op.name], qs, None))
        elif op.name in ("rx", "ry", "rz"):
            ops.append(("Rot" + op.name[1].upper(), qs, float(op.params[0])))
        elif op.name in ("mcx", "mcphase") and not hasattr(op, "base_gate"):
            # a file's own definition that Aer keeps by its name and runs as its native gate
            base = np.array([[0, 1], [1, 0]], dtype=complex) if op.name == "mcx" else \
                np.diag([1, np.exp(1j * float(op.params[0]))])
            ops.append(("controlled", qs, (base, [1] * (len(qs) - 1))))
        elif getattr(op, "num_ctrl_qubits", 0) and op.base_gate.num_qubits == 1 and \
                (block := controlled_block(Operator(op).data, op.num_ctrl_qubits, op.ctrl_state)) is not None:
            bits = [(op.ctrl_state >> j) & 1 for j in range(op.num_ctrl_qubits)]
            ops.append(("controlled", qs, (block, bits)))
        else:
            ops.append(("dense", qs, Operator(op).data))
    return ops


def controlled_block(mat, k, ctrl_state):
    """The 2x2 that the controlled gate ``mat`` (controls on qubits 0..k-1, the target on qubit k, Qiskit's
    order) applies where the controls read ``ctrl_state``, read from the whole matrix, not from the gate's
    ``base_gate`` (which leaves out a controlled phase such as CUGate's gamma); None unless the matrix is
    the identity everywhere else."""
    sel = [ctrl_state, ctrl_state | (1 << k)]
    block = mat[np.ix_(sel, sel)]
    rest = mat.copy()
    rest[np.ix_(sel, sel)] = np.eye(2)
    return block if np.allclose(rest, np.eye(mat.shape[0]), atol=1e-12) else None


def _build_qulacs(n, ops):
    import qulacs
    from qulacs import gate as qg

    c = qulacs.QuantumCircuit(n)
    for name, qs, payload in ops:
        if name == "controlled":
            mat, bits = payload
            g = qg.DenseMatrix(qs[-1], mat)
            for q, b in zip(qs[:-1], bits):
                g.add_control_qubit(q, b)
        elif name == "dense":
            g = qg.DenseMatrix(qs, payload)
        elif payload is None:
            g = getattr(qg, name)(*qs)
        else:
            g = getattr(qg, name)(qs[0], payload)
        c.add_gate(g)
    return c


def _encode_ops(ops) -> list:
    """:func:`qulacs_ops`' specs as JSON values: a complex matrix as its real and imaginary parts."""
    def mat(m):
        m = np.asarray(m, dtype=complex)
        return {"re": m.real.tolist(), "im": m.imag.tolist()}

    out = []
    for name, qs, payload in ops:
        if name == "controlled":
            payload = {"matrix": mat(payload[0]), "bits": [int(b) for b in payload[1]]}
        elif name == "dense":
            payload = mat(payload)
        out.append([name, [int(q) for q in qs], payload])
    return out


def _decode_ops(data) -> list:
    """The inverse of :func:`_encode_ops`."""
    def mat(d):
        return np.array(d["re"], dtype=float) + 1j * np.array(d["im"], dtype=float)

    out = []
    for name, qs, payload in data:
        if name == "controlled":
            payload = (mat(payload["matrix"]), payload["bits"])
        elif name == "dense":
            payload = mat(payload)
        out.append((name, qs, payload))
    return out


def qulacs_child(payload_path, out_dir, repeats):
    """Runs in a child process with OMP_NUM_THREADS set: every case of the JSON file ``payload_path``
    (``[[qubits, ops], ...]``, :func:`_encode_ops`); writes ``times.json`` (``[best time, runs]`` in order)
    and ``state<i>.npy`` (each final state) into ``out_dir``. No pickles: plain JSON and .npy arrays,
    read back with ``allow_pickle=False``."""
    import qulacs

    with open(payload_path) as fh:
        cases = json.load(fh)
    times = []
    for i, (n, ops) in enumerate(cases):
        c = _build_qulacs(n, _decode_ops(ops))

        def run(c=c, n=n):
            s = qulacs.QuantumState(n)
            c.update_quantum_state(s)
            return s.get_vector()

        t, state, runs = best(run, repeats)
        np.save(os.path.join(out_dir, f"state{i}.npy"), np.ascontiguousarray(state, dtype=complex),
                allow_pickle=False)
        del state
        times.append([t, runs])
    with open(os.path.join(out_dir, "times.json"), "w") as fh:
        json.dump(times, fh)


def run_qulacs(cases, threads, repeats):
    """[(best time, final state, runs)] of qulacs on each (qubits, ops) case, in a child process with
    ``OMP_NUM_THREADS=threads``."""
    with tempfile.TemporaryDirectory() as d:
        inp = os.path.join(d, "in.json")
        with open(inp, "w") as fh:
            json.dump([[int(n), _encode_ops(ops)] for n, ops in cases], fh)
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        code = (f"import sys; sys.path.insert(0, {ROOT!r}); sys.path.insert(0, {HERE!r}); "
                f"import bench_corpus as b; b.qulacs_child({inp!r}, {d!r}, {repeats})")
        subprocess.run([sys.executable, "-c", code], env=env, check=True)
        with open(os.path.join(d, "times.json")) as fh:
            times = json.load(fh)
        return [(t, np.load(os.path.join(d, f"state{i}.npy"), allow_pickle=False), runs)
                for i, (t, runs) in enumerate(times)]


def fidelity(a, b) -> float:
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def geomean(xs):
    return math.exp(float(np.mean(np.log(xs)))) if xs else float("nan")


def warm_up_ours() -> None:
    """Load (or compile) our numba kernels and the compiled program once, on a 12-qubit circuit, so that
    the first row's single 24-qubit run does not pay it (Aer and qulacs are warmed up per file)."""
    from statevector import qasm2
    from statevector.kernels import compiled
    from statevector.simulate import run_circuit

    compiled.warm_up()
    qc = qasm2.loads('OPENQASM 2.0; include "qelib1.inc"; qreg q[12]; h q; cx q[0], q[11]; rz(0.3) q[5]; '
                     "u(0.1, 0.2, 0.3) q[7]; ccx q[0], q[1], q[2]; swap q[3], q[9];")
    psi = np.zeros(1 << 12, dtype=complex)
    psi[0] = 1
    run_circuit(qc, psi, compiled=True)


def read_rows(path) -> list:
    """The rows of a run: its ``--json`` file, or its stdout (one JSON row a line)."""
    with open(path) as fh:
        text = fh.read()
    try:
        return json.loads(text)["rows"]
    except (ValueError, KeyError, TypeError):
        return [json.loads(line) for line in text.splitlines() if line.startswith("{")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[12, 16, 20])
    ap.add_argument("--only", nargs="*", help="substrings of benchmark names to run")
    ap.add_argument("--exact", action="store_true", help="--only names whole benchmark names (dj, not "
                    "every name containing it: qft alone, not qftentangled or draper_qft_adder)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", help="write every row here")
    ap.add_argument("--table", help="only print the table of a run's rows (its --json file or its stdout)")
    args = ap.parse_args(argv)
    if args.table:
        print_table("rows of " + os.path.basename(args.table), read_rows(args.table), args.threads)
        return 0
    if args.repeats < 1:
        ap.error(f"--repeats must be >= 1, got {args.repeats}")
    if any(t < 1 for t in args.threads):
        ap.error(f"--threads must be >= 1, got {args.threads}")
    if any(n < 2 for n in args.sizes):
        ap.error(f"--sizes must be >= 2 qubits, got {args.sizes}")
    unknown = [s for s in args.only or () if not selected([s], args.exact)]
    if unknown:
        ap.error(f"--only {' '.join(unknown)} names no benchmark{' exactly' if args.exact else ''}; the "
                 f"benchmarks are {', '.join(BENCHMARKS)}")
    sys.path.insert(0, HERE)
    from bench_circuits import machine

    header = machine()
    load_start = os.getloadavg()
    files = corpus(args.sizes, args.only, args.exact)
    warm_up_ours()
    rows = []
    for label, n, text in files:
        qc = qiskit_circuit(text)
        ops = qulacs_ops(qc)
        row = {"circuit": label, "qubits": n, "gates": len(qc.data)}
        for t in args.threads:
            a, s_aer, runs_aer = time_aer(qc, t, args.repeats)
            load, (on, s_on, runs_on), (off, s_off, runs_off) = time_ours(text, t, args.repeats)
            qt, s_q, runs_q = run_qulacs([(n, ops)], t, args.repeats)[0]
            # every state against ours unfused (the plain path): a time whose state disagrees is not one
            fids = {"aer": fidelity(s_off, s_aer), "qulacs": fidelity(s_off, s_q),
                    "ours": fidelity(s_off, s_on)}
            del s_aer, s_on, s_off, s_q
            times = {"aer": a, "qulacs": qt, "ours": on}
            row.update({f"{who}{t}": (x if fids[who] >= FIDELITY_MIN else None) for who, x in times.items()})
            row.update({f"fid_{who}{t}": f for who, f in fids.items()})
            row.update({f"ours_nofusion{t}": off, "load": load})
            runs = {"aer": runs_aer, "qulacs": runs_q, "ours": runs_on, "ours_nofusion": runs_off}
            row.update({f"runs_{who}{t}": k for who, k in runs.items()})
        rows.append(row)
        print(json.dumps({k: (round(v, 6) if isinstance(v, float) else v) for k, v in row.items()}),
              flush=True)
    summary = print_table(header, rows, args.threads)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": header, "command": sys.argv, "load_start": load_start,
                       "load_end": os.getloadavg(), "summary": summary, "rows": rows}, fh, indent=1)
    return 0


def _ms(x) -> str:
    return "disagrees" if x is None else f"{1e3 * x:.1f}"


def best_other(r, t):
    """min(Aer, qulacs) at t threads over those whose state agreed with ours, None if neither did."""
    others = [r[f"{who}{t}"] for who in ("aer", "qulacs") if r[f"{who}{t}"] is not None]
    return min(others) if others else None


def ratio(r, t):
    """(faster of Aer and qulacs) / ours at t threads; None where a state disagreed (no time to compare)."""
    other = best_other(r, t)
    return None if other is None or r[f"ours{t}"] is None else other / r[f"ours{t}"]


def print_table(header, rows, threads) -> dict:
    """Print the table and its summary lines; return the summary (what the JSON keeps beside the rows)."""
    summary: dict = {}
    print(f"\nMachine: {header}; load average now {os.getloadavg()[0]:.1f}\n")
    cols = " | ".join(f"ours {t}t (ms) | Aer {t}t | qulacs {t}t | best other / ours, {t}t" for t in threads)
    print(f"| circuit | gates | ours unfused 1t | {cols} | fusion / unfused |")
    print("|---|---" + "|---" * (1 + 4 * len(threads)) + "|---|")
    t0 = threads[0]
    for r in rows:
        cells = " | ".join(
            f"{_ms(r[f'ours{t}'])} | {_ms(r[f'aer{t}'])} | {_ms(r[f'qulacs{t}'])} | "
            + ("-" if ratio(r, t) is None else f"{ratio(r, t):.2f}") for t in threads)
        fused = "-" if r[f"ours{t0}"] is None else f"{r[f'ours{t0}'] / r[f'ours_nofusion{t0}']:.2f}"
        print(f"| {r['circuit']} | {r['gates']:,} | {_ms(r[f'ours_nofusion{t0}'])} | {cells} | {fused} |")
    for t in threads:
        sel = [r for r in rows if 16 <= r["qubits"] <= 24 and ratio(r, t) is not None]
        ratios = [ratio(r, t) for r in sel]
        if ratios:
            worst = int(np.argmin(ratios))
            losers = [[r["circuit"], x] for r, x in zip(sel, ratios) if x < 1]
            summary[f"{t} threads"] = {"circuits": len(sel), "geomean": geomean(ratios),
                                       "worst": [sel[worst]["circuit"], ratios[worst]],
                                       "faster_elsewhere": losers}
            print(f"\n{t} thread(s), 16-24 qubits ({len(sel)} circuits): geometric mean of (faster of Aer "
                  f"and qulacs) / ours {geomean(ratios):.2f}; worst {ratios[worst]:.2f} "
                  f"({sel[worst]['circuit']}); circuits where one is faster: "
                  f"{sum(x < 1 for x in ratios)}")
    bad = [(r["circuit"], who, t, round(r[f"fid_{who}{t}"], 6)) for r in rows for t in threads
           for who in ("aer", "qulacs", "ours") if r[f"fid_{who}{t}"] < FIDELITY_MIN]
    print(f"states disagreeing with ours unfused (fidelity < 1 - 1e-9; their times not reported): "
          f"{bad or 'none'}")
    fids = [r[f"fid_{who}{t}"] for r in rows for t in threads for who in ("aer", "qulacs", "ours")]
    print(f"lowest fidelity to ours unfused (Aer, qulacs, ours fused): 1 - {1 - min(fids):.2g}")
    slow = [(r["circuit"], round(r[f"ours{t0}"] / r[f"ours_nofusion{t0}"], 2)) for r in rows
            if r[f"ours{t0}"] is not None and r[f"ours{t0}"] > 1.05 * r[f"ours_nofusion{t0}"]]
    print(f"fusion more than 5 % slower than unfused: {slow or 'none'}")
    summary.update({"disagreeing": bad, "lowest_fidelity": min(fids), "fusion_slower": slow})
    return summary


if __name__ == "__main__":
    sys.exit(main())
