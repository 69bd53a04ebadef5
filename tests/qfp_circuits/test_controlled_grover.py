"""The decomposer on the controlled Grover operator: A and A^dagger stay uncontrolled."""

import numpy as np

from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.physics.problem import FPProblem
from statevector import Operator, QuantumCircuit, Statevector
from statevector.decompose import count_ops_transpiled, transpile_exact


def _one(gate, qubits, n):
    qc = QuantumCircuit(n)
    qc.append(gate, qubits)
    return qc


def test_controlled_grover_operator_controls_only_the_reflections():
    ac = AmplitudeCircuits(FPProblem.paper(3))
    nw = ac.num_work_qubits
    cq = _one(ac.q_gate.control(1), [nw, *range(nw)], nw + 1)
    out, phase = transpile_exact(cq)
    np.testing.assert_allclose(Operator(cq).data, np.exp(1j * phase) * Operator(out).data, atol=1e-9)
    a_cx = count_ops_transpiled(_one(ac.a_gate, range(nw), nw))["cx"]
    s0 = QuantumCircuit(nw + 1)
    s0.mcx([nw, *range(nw - 1)], nw - 1)  # the controlled S0 is one mcx with one more control
    s0_cx = count_ops_transpiled(s0)["cx"]
    # A, A^dagger bare; C(S0): the mcx and its X layers (off the target) controlled; C(-S_chi): one CX
    bound = 2 * a_cx + s0_cx + 2 * (nw - 1) + 1
    assert out.count_ops()["cx"] <= bound
    every_gate_controlled = sum(
        count_ops_transpiled(_one(i.operation.control(1), [nw, *i.qubits], nw + 1))["cx"]
        for i in ac.q_gate.definition.data)
    assert out.count_ops()["cx"] < every_gate_controlled


def test_transpiled_qpe_circuit_is_exact_with_the_linear_mcx():
    """n = 5: S0's X has 5 controls, the controlled S0's 6, both past where statevector.mcx leaves the
    dense construction; the transpiled controlled Q equals it (phase included) and the transpiled QPE
    circuit prepares the same state."""
    ac = AmplitudeCircuits(FPProblem.paper(5))
    nw = ac.num_work_qubits
    cq = _one(ac.q_gate.control(1), [nw, *range(nw)], nw + 1)
    out, phase = transpile_exact(cq)
    np.testing.assert_allclose(Operator(cq).data, np.exp(1j * phase) * Operator(out).data, atol=1e-9)
    qpe = ac.qpe_circuit(2)
    out, phase = transpile_exact(qpe)
    np.testing.assert_allclose(Statevector.from_instruction(qpe).data,
                               np.exp(1j * phase) * Statevector.from_instruction(out).data, atol=1e-9)
    assert count_ops_transpiled(qpe)["cx"] == out.count_ops()["cx"]
