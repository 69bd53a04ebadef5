"""``Sampler(noise_model=...)`` against Qiskit Aer's counts with the same model (test-only reference)."""

import numpy as np
import pytest

from statevector import QuantumCircuit, Sampler, qasm2
from statevector import noise as ours
from statevector.noise import to_basis

aer = pytest.importorskip("qiskit_aer")
aer_noise = pytest.importorskip("qiskit_aer.noise")
qiskit = pytest.importorskip("qiskit")


def _model(mod, one_qubit_gate: str):
    model = mod.NoiseModel(basis_gates=["cx", one_qubit_gate])
    model.add_all_qubit_quantum_error(mod.depolarizing_error(0.08, 2), ["cx"])
    model.add_all_qubit_quantum_error(mod.amplitude_damping_error(0.05), [one_qubit_gate])
    model.add_all_qubit_readout_error(mod.ReadoutError([[0.95, 0.05], [0.1, 0.9]]))
    model.add_readout_error(mod.ReadoutError([[0.8, 0.2], [0.3, 0.7]]), [2])
    return model


def _circuits():
    a = QuantumCircuit(3, 3)
    a.h(0)
    a.cx(0, 1)
    a.ry(1.1, 2)
    a.cx(1, 2)
    a.x(1)
    a.measure([0, 1, 2], [0, 1, 2])
    b = QuantumCircuit(3, 4)  # a mid-circuit measurement and a reset pass through
    b.h(0)
    b.ry(0.7, 1)
    b.cx(0, 2)
    b.measure(0, 3)
    b.reset(0)
    b.cx(1, 0)
    b.rz(0.4, 2)
    b.measure([0, 1, 2], [0, 1, 2])
    return [a, b]


def _assert_same_distribution(counts, ref, shots):
    for key in set(counts) | set(ref):
        f1, f2 = counts.get(key, 0) / shots, ref.get(key, 0) / shots
        p = (f1 + f2) / 2
        assert abs(f1 - f2) <= 5 * np.sqrt(max(p * (1 - p), 1e-6) * 2 / shots), (key, f1, f2)


@pytest.mark.parametrize("index", [0, 1])
def test_noisy_sampler_matches_aer_counts(index):
    """Our Sampler transpiles to the model's basis itself; Aer gets the same transpiled circuit (our
    exporter writes u as qelib1's u3, hence the u3 errors on Aer's side)."""
    circuit = _circuits()[index]
    shots = 20_000
    counts = Sampler(seed=11, noise_model=_model(ours, "u")).run([circuit], shots=shots).result()[0] \
        .data.c.get_counts()
    qc = qiskit.qasm2.loads(qasm2.dumps(to_basis(circuit, ["cx", "u"])))
    ref = aer.AerSimulator(noise_model=_model(aer_noise, "u3"), seed_simulator=11).run(
        qc, shots=shots).result().get_counts()
    assert sum(counts.values()) == shots
    _assert_same_distribution(counts, ref, shots)


def test_noiseless_model_is_the_plain_sampler_and_seeds_repeat():
    circuit = _circuits()[1]
    plain = Sampler(seed=3).run([circuit], shots=500).result()[0].data.c.get_counts()
    empty = Sampler(seed=3, noise_model=ours.NoiseModel()).run([circuit], shots=500).result()[0] \
        .data.c.get_counts()
    assert plain == empty
    noisy = Sampler(seed=3, noise_model=_model(ours, "u"))
    assert noisy.run([circuit], shots=300).result()[0].data.c.get_counts() == \
        noisy.run([circuit], shots=300).result()[0].data.c.get_counts()


def test_unsupported_noise_is_refused():
    model = ours.NoiseModel()
    model.add_all_qubit_quantum_error(ours.depolarizing_error(0.1, 1), ["measure"])
    with pytest.raises(ValueError, match="measure"):
        Sampler(seed=0, noise_model=model)
    with pytest.raises(ValueError, match="NoiseModel"):
        Sampler(seed=0, noise_model="depolarizing:1e-3")
    with pytest.raises(ValueError, match="not both"):
        Sampler(seed=0, noise_model=ours.NoiseModel(), channels=lambda inst: [])
    qc = QuantumCircuit(2, 3)
    qc.measure(0, 0)
    qc.measure(0, 1)
    qc.measure(1, 2)
    readout = ours.NoiseModel()
    readout.add_readout_error(ours.ReadoutError(np.full((4, 4), 0.25)), [0, 1])
    with pytest.raises(ValueError, match="two clbits"):
        Sampler(seed=0, noise_model=readout).run([qc], shots=10)
    cond = QuantumCircuit(1, 1)
    cond.measure(0, 0)
    cond.x(0).c_if(0, 1)
    cond.measure(0, 0)
    flip = ours.NoiseModel()
    flip.add_all_qubit_readout_error(ours.ReadoutError([[0.9, 0.1], [0.1, 0.9]]))
    with pytest.raises(ValueError, match="classical conditions"):
        Sampler(seed=0, noise_model=flip).run([cond], shots=10)
