"""The measured QAE circuits: what the estimators read is what the exported circuit's counts show,
on our Sampler (draw for draw, for canonical QAE) and on Aer (in distribution)."""

import numpy as np
import pytest

from qfp_circuits import FPProblem
from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.estimators.canonical import CanonicalQAE
from qfp_circuits.estimators.engines import CircuitEngine
from qfp_circuits.theory import mle_canonical
from statevector import Sampler, Statevector, qasm2
from statevector.trajectory import plan


@pytest.fixture(scope="module")
def circuits():
    return AmplitudeCircuits(FPProblem.paper(2))


def test_measured_qae_circuit_reads_the_evaluation_register(circuits):
    m = 3
    qc = circuits.qpe_circuit(m, measurement=True)
    assert [(r.name, r.size) for r in qc.cregs] == [("c", m)]
    steps, terminal = plan(qc)
    assert all(k == "run" for k, _ in steps)  # only terminal measurements: the fast path
    assert [q for q, _ in terminal] == list(range(circuits.num_work_qubits, circuits.num_work_qubits + m))
    exact = circuits.qpe_run(m).probabilities
    # equal to rounding: the simulator may take another (exact) path for the powers of Q on a second run
    ev = list(range(circuits.num_work_qubits, circuits.num_work_qubits + m))
    assert np.allclose(Statevector(qc.remove_final_measurements(inplace=False)).probabilities(ev), exact,
                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_canonical_estimator_draws_exactly_the_samplers_counts(circuits, seed):
    """Both draw ``Generator.multinomial(shots, P)`` from ``default_rng(seed)`` over the same P (equal to
    rounding), so the counts, hence the estimates, are the same draw for draw."""
    m, shots = 3, 500
    est = CanonicalQAE(m, shots=shots, refine="mle", engine=CircuitEngine(circuits))
    result = est.estimate(circuits.problem, seed=seed)
    counts = Sampler(seed=seed).run([est.construct_circuit(circuits.problem, measurement=True)],
                                    shots=shots).result()[0].data.c.get_int_counts()
    hist = np.zeros(2 ** m, dtype=int)
    for y, c in counts.items():
        hist[y] = c
    assert result.details["y"] == int(np.argmax(hist))
    assert result.details["mle_estimate"] == float(mle_canonical(hist, m))


def test_power_circuit_measures_the_objective_with_the_estimators_probability(circuits):
    for k in (0, 1, 3):
        qc = circuits.power_circuit(k, measurement=True)
        assert qc.num_clbits == 1 and all(kind == "run" for kind, _ in plan(qc)[0])
        p_sampler = Statevector(qc.remove_final_measurements(inplace=False)).probabilities(
            [circuits.num_work_qubits - 1])
        # the sampler draws Binomial(shots, p_sampler[1]) ones; IQAE and MLAE draw Binomial(shots, p)
        assert np.allclose(p_sampler, circuits.good_state_run(k).probabilities, rtol=0, atol=1e-12)


@pytest.mark.slow
def test_exported_measured_qae_circuit_gives_the_same_counts_on_aer(circuits):
    qiskit_qasm2 = pytest.importorskip("qiskit.qasm2")
    aer = pytest.importorskip("qiskit_aer")
    from qiskit import transpile

    from tests.statevector.counts_stats import assert_same_distribution

    m, shots = 3, 4000
    text = qasm2.dumps(circuits.qpe_circuit(m, measurement=True))
    sim = aer.AerSimulator(method="statevector", seed_simulator=4)
    theirs = sim.run(transpile(qiskit_qasm2.loads(text), sim), shots=shots).result().get_counts()
    ours = Sampler(seed=4).run([qasm2.loads(text)], shots=shots).result()[0].data.c.get_counts()
    assert_same_distribution(ours, theirs, what="measured QAE circuit, ours vs Aer")
    exact = circuits.qpe_run(m).probabilities
    expected = {format(y, f"0{m}b"): round(shots * p) for y, p in enumerate(exact) if p > 1e-12}
    assert_same_distribution(theirs, expected, alpha=1e-4, what="Aer vs the exact distribution")
