"""Noise models from spec strings and JSON files; bad ones are refused naming the file and field."""

import json

import numpy as np
import pytest

from statevector import DensityMatrix, QuantumCircuit
from statevector.noise import (
    NoiseModel,
    ReadoutError,
    depolarizing_error,
    load_noise_model,
    noise_model_from_spec,
    spec_identity,
    thermal_relaxation_error,
)


def _circuit():
    qc = QuantumCircuit(2)
    qc.h(0)
    qc.cx(0, 1)
    qc.ry(0.3, 1)
    return qc


def _same_state(a: NoiseModel, b: NoiseModel) -> None:
    np.testing.assert_allclose(DensityMatrix.from_instruction(_circuit(), a).data,
                               DensityMatrix.from_instruction(_circuit(), b).data, atol=1e-14)


def test_depolarizing_spec():
    ref = NoiseModel(basis_gates=["cx", "u"])
    ref.add_all_qubit_quantum_error(depolarizing_error(1e-2, 2), ["cx"])
    ref.add_all_qubit_quantum_error(depolarizing_error(1e-3, 1), ["u"])
    model = noise_model_from_spec("depolarizing:1e-2")
    assert model.basis_gates == ["cx", "u"] and model.noise_instructions == ["cx", "u"]
    _same_state(model, ref)
    two = noise_model_from_spec("depolarizing:1e-2:5e-3")
    assert np.allclose(two.all_qubit_quantum_error("u").to_superop(),
                       depolarizing_error(5e-3, 1).to_superop())
    assert spec_identity("depolarizing:1e-2") == "depolarizing:1e-2"


@pytest.mark.parametrize("spec, match", [("depolarizing:abc", "P2 must be a number"),
                                         ("depolarizing:2", "depolarizing parameter"),
                                         ("depolarizing:1e-3:1e-4:1", "expected 'depolarizing:P2'"),
                                         ("depolarizing:nan", "finite"), ("", "noise spec")])
def test_bad_depolarizing_specs(spec, match):
    with pytest.raises(ValueError, match=match):
        noise_model_from_spec(spec)


def test_json_file_builds_the_same_model(tmp_path):
    doc = {"basis_gates": ["cx", "u"],
           "errors": [{"type": "depolarizing", "param": 0.01, "num_qubits": 2, "instructions": ["cx"]},
                      {"type": "thermal_relaxation", "t1": 100.0, "t2": 80.0, "time": 0.5,
                       "instructions": ["u"]},
                      {"type": "pauli", "terms": [["X", 0.02], ["I", 0.98]], "instructions": ["u"],
                       "qubits": [1]}],
           "readout": [{"probabilities": [[0.98, 0.02], [0.05, 0.95]]}]}
    path = tmp_path / "model.json"
    path.write_text(json.dumps(doc))
    model = load_noise_model(path)
    from statevector.noise import pauli_error

    ref = NoiseModel(basis_gates=["cx", "u"])
    ref.add_all_qubit_quantum_error(depolarizing_error(0.01, 2), ["cx"])
    ref.add_all_qubit_quantum_error(thermal_relaxation_error(100.0, 80.0, 0.5), ["u"])
    ref.add_quantum_error(pauli_error([("X", 0.02), ("I", 0.98)]), ["u"], [1])
    ref.add_all_qubit_readout_error(ReadoutError([[0.98, 0.02], [0.05, 0.95]]))
    _same_state(model, ref)
    assert model.readout_errors([0])[0][1].probabilities.tolist() == [[0.98, 0.02], [0.05, 0.95]]
    assert noise_model_from_spec(str(path)).noise_instructions == model.noise_instructions
    ident = spec_identity(str(path))
    assert ident.startswith("model.json (sha256 ")
    path.write_text(json.dumps({**doc, "readout": []}))
    assert spec_identity(str(path)) != ident


@pytest.mark.parametrize("doc, field, match", [
    ({"errors": [{"param": 0.1, "instructions": ["u"]}]}, "errors[0].type", "must be one of"),
    ({"errors": [{"type": "depolarizing", "param": 0.1, "instructions": ["u"]}]}, "errors[0].num_qubits",
     "missing"),
    ({"errors": [{"type": "depolarizing", "param": 0.1, "num_qubits": 1, "instructions": ["u"],
                  "qbits": [0]}]},
     "errors[0]", "unknown field"),
    ({"errors": [{"type": "thermal_relaxation", "t1": 1.0, "t2": 3.0, "time": 0.1, "instructions": ["u"]}]},
     "errors[0]", "exceeds 2 T1"),
    ({"errors": [{"type": "amplitude_damping", "param": 1.5, "instructions": ["u"]}]}, "errors[0]",
     r"\[0, 1\]"),
    ({"errors": [{"type": "depolarizing", "param": 0.1, "num_qubits": 1, "instructions": "u"}]},
     "errors[0].instructions", "non-empty list"),
    ({"errors": [{"type": "depolarizing", "param": 0.1, "num_qubits": 1, "instructions": ["u"],
                  "qubits": [-1]}]},
     "errors[0].qubits", "qubit indices"),
    ({"errors": []}, "errors", "defines no error"),
    ({"errors": {}}, "errors", "must be a list"),
    ({"errors": [], "readout": [{"probabilities": [[0.5, 0.6], [0, 1]]}]}, "readout[0]", "sum to 1"),
    ({"errors": [], "noise": 1}, "(top level)", "unknown field"),
    ([1, 2], "(top level)", "must be an object"),
])
def test_bad_files_name_the_file_and_field(tmp_path, doc, field, match):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=match) as info:
        load_noise_model(path)
    assert str(path) in str(info.value) and f"field {field}" in str(info.value)


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(ValueError, match="cannot read it"):
        noise_model_from_spec(str(tmp_path / "missing.json"))
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_noise_model(tmp_path / "x.json")
