"""NoiseModel: Aer's semantics for which error follows which instruction, and the basis it runs in."""

import warnings

import numpy as np
import pytest

from statevector import DensityMatrix, Operator, QuantumCircuit, noise
from statevector.noise import NoiseModel, ReadoutError, noisy_steps, to_basis


def test_default_basis_and_added_instructions_as_aer():
    model = NoiseModel()
    assert model.basis_gates == ["cx", "id", "rz", "sx"]
    model.add_all_qubit_quantum_error(noise.depolarizing_error(0.1, 1), ["u", "h"])
    assert model.basis_gates == ["cx", "h", "id", "rz", "sx", "u"]
    assert model.noise_instructions == ["h", "u"]
    model.add_all_qubit_readout_error(ReadoutError([[0.9, 0.1], [0.1, 0.9]]))
    assert "measure" in model.noise_instructions


def test_ideal_errors_are_not_added():
    model = NoiseModel()
    model.add_all_qubit_quantum_error(noise.depolarizing_error(0.0, 2), "cx")
    model.add_all_qubit_readout_error(ReadoutError(np.eye(2)))
    assert model.is_ideal() and model.noise_instructions == []


def test_local_error_overrides_the_all_qubit_error_on_its_qubits_only():
    model = NoiseModel(basis_gates=["cx", "u"])
    everywhere = noise.depolarizing_error(0.1, 2)
    here = noise.pauli_error([("XX", 0.5), ("II", 0.5)])
    model.add_all_qubit_quantum_error(everywhere, "cx")
    model.add_quantum_error(here, "cx", [0, 1])
    assert model.quantum_error("cx", (0, 1)) is here
    assert model.quantum_error("cx", (1, 0)) is everywhere  # order matters, as in Aer
    assert model.quantum_error("u", (0,)) is None


def test_adding_twice_composes():
    model = NoiseModel()
    a, b = noise.amplitude_damping_error(0.2), noise.phase_damping_error(0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.add_all_qubit_quantum_error(a, "sx")
        model.add_all_qubit_quantum_error(b, "sx")
    np.testing.assert_allclose(model.quantum_error("sx", (0,)).to_superop(), a.compose(b).to_superop())


def test_size_mismatches_are_refused():
    model = NoiseModel()
    with pytest.raises(ValueError, match="2-qubit instruction 'cx'"):
        model.add_all_qubit_quantum_error(noise.depolarizing_error(0.1, 1), "cx")
    with pytest.raises(ValueError, match="cannot act on"):
        model.add_quantum_error(noise.depolarizing_error(0.1, 1), "mygate", [0, 1])
    with pytest.raises(ValueError, match="1-qubit error"):
        model.add_all_qubit_readout_error(ReadoutError(np.eye(4) * 0.5 + 0.125))
    with pytest.raises(ValueError, match="distinct"):
        model.add_readout_error(ReadoutError(np.eye(4) * 0.5 + 0.125), [1, 1])


def test_readout_errors_for_measured_qubits():
    model = NoiseModel()
    default = ReadoutError([[0.9, 0.1], [0.2, 0.8]])
    pair = ReadoutError(np.kron([[0.9, 0.1], [0.1, 0.9]], [[0.8, 0.2], [0.3, 0.7]]))
    model.add_all_qubit_readout_error(default)
    model.add_readout_error(pair, [2, 0])
    assert model.readout_errors([0, 1, 2]) == [((2, 0), pair), ((1,), default)]
    assert model.readout_errors([0, 1]) == [((0,), default), ((1,), default)]


@pytest.mark.parametrize("basis", [["cx", "u"], ["cx", "ry", "rz", "h", "x"], ["cx", "sx", "rz", "id"]])
def test_to_basis_keeps_the_operator(basis):
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.ccx(0, 1, 2)
    qc.cry(0.4, 2, 0)
    qc.t(1)
    qc.swap(0, 2)
    out = to_basis(qc, basis)
    assert {i.name for i in out.data} <= set(basis)
    assert Operator(out).equiv(Operator(qc))


def test_a_circuit_already_in_the_basis_is_left_alone():
    qc = QuantumCircuit(2)
    qc.sx(0)
    qc.cx(0, 1)
    assert to_basis(qc, ["cx", "sx", "rz"]) is qc
    with pytest.raises(ValueError, match="cannot transpile"):
        to_basis(qc, ["h2", "cx"])


def test_noise_follows_the_transpiled_gates():
    """A ccx in the {cx, u} basis is 6 CX: the noisy state is that of the transpiled circuit with the
    error after each of its gates, applied one by one (the one-qubit gates unfused)."""
    qc = QuantumCircuit(3)
    qc.h([0, 1])
    qc.ccx(0, 1, 2)
    model = NoiseModel(basis_gates=["cx", "u"])
    model.add_all_qubit_quantum_error(noise.depolarizing_error(0.05, 2), "cx")
    model.add_all_qubit_quantum_error(noise.amplitude_damping_error(0.1), "u")  # gate and channel fused
    steps = noisy_steps(qc, model)
    assert sum(s.error is not None and s.operation.name == "cx" for s in steps) == 6
    rho = DensityMatrix.from_instruction(qc, model)
    manual = DensityMatrix.from_label("000")
    for step in steps:
        sub = QuantumCircuit(3)
        sub.append(step.operation, list(step.qubits))
        manual = manual.evolve(sub)
        if step.error is not None:
            manual = manual.evolve(step.error, qargs=step.qubits)
    np.testing.assert_allclose(rho.data, manual.data, atol=1e-14)


def test_noise_model_type_is_checked():
    with pytest.raises(ValueError, match="NoiseModel"):
        DensityMatrix.from_instruction(QuantumCircuit(1), noise_model="depolarizing")
