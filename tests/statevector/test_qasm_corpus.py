"""A corpus of OpenQASM 2 files in the style of the public benchmark suites (written for these tests):
each loads, runs and agrees with Qiskit/Aer, and survives ``qasm2.dumps`` -> ``qiskit.qasm2.loads``."""

from pathlib import Path

import pytest

from statevector import Sampler, Statevector, qasm2
from statevector.trajectory import plan

from .counts_stats import assert_same_distribution

CORPUS = sorted((Path(__file__).parent / "qasm_corpus").glob("*.qasm"))
SHOTS, AER_SHOTS = 4000, 1500


def test_corpus_is_large_and_covers_the_language():
    assert len(CORPUS) >= 40
    texts = {p.name: p.read_text() for p in CORPUS}
    circuits = {name: qasm2.loads(t) for name, t in texts.items()}
    mid = [n for n, qc in circuits.items() if any(k == "op" for k, _ in plan(qc)[0])]
    assert len(mid) >= 10, mid
    assert sum("reset" in qc.count_ops() for qc in circuits.values()) >= 4
    assert sum(any(i.condition for i in qc.data) for qc in circuits.values()) >= 8
    assert sum("barrier" in qc.count_ops() for qc in circuits.values()) >= 4
    assert sum(len(qc.cregs) > 1 for qc in circuits.values()) >= 10
    assert sum(len(qc.qregs) > 1 for qc in circuits.values()) >= 10
    assert sum("gate " in t and "(" in t.split("gate ", 1)[1].split("{")[0] for t in texts.values()) >= 6
    assert any("opaque" in t for t in texts.values())
    assert any(t.index("include") > t.index("qreg") for t in texts.values())


def _aer_counts(qc, shots, seed):
    aer = pytest.importorskip("qiskit_aer")
    from qiskit import transpile

    sim = aer.AerSimulator(method="statevector", seed_simulator=seed)
    raw = sim.run(transpile(qc, sim, optimization_level=0), shots=shots).result().get_counts()
    return {k.replace(" ", ""): v for k, v in raw.items()}


@pytest.mark.slow
@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_file_agrees_with_qiskit_and_aer(path):
    qiskit_qasm2 = pytest.importorskip("qiskit.qasm2")
    from qiskit.quantum_info import Statevector as QiskitStatevector

    ours = qasm2.load(path)
    theirs = qiskit_qasm2.load(path, custom_instructions=qiskit_qasm2.LEGACY_CUSTOM_INSTRUCTIONS)
    assert [(r.name, r.size) for r in ours.qregs] == [(r.name, r.size) for r in theirs.qregs]
    assert [(r.name, r.size) for r in ours.cregs] == [(r.name, r.size) for r in theirs.cregs]
    if not any(k == "op" for k, _ in plan(ours)[0]):  # terminal measurements only: the states agree
        mine = Statevector(ours.remove_final_measurements(inplace=False))
        assert mine.equiv(QiskitStatevector(theirs.remove_final_measurements(inplace=False)).data)
    seed = sum(path.name.encode())
    counts = Sampler(seed=seed).run([ours], shots=SHOTS).result()[0].join_data().get_counts()
    assert sum(counts.values()) == SHOTS
    assert_same_distribution(counts, _aer_counts(theirs, AER_SHOTS, seed), what=f"{path.name} vs Aer")
    # round trip: our export, read by Qiskit's default loader, run on Aer
    back = qiskit_qasm2.loads(qasm2.dumps(ours))
    assert [(r.name, r.size) for r in back.cregs] == [(r.name, r.size) for r in theirs.cregs]
    assert_same_distribution(counts, _aer_counts(back, AER_SHOTS, seed + 1), what=f"{path.name} round trip")
