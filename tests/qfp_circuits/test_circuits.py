"""The theorem's circuits, gate by gate, against theory and against Qiskit's constructions."""

import math

import numpy as np
import pytest

from qfp_circuits import FPProblem
from qfp_circuits.circuits.counting import count_labels, grover_applications, oracle_queries
from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.circuits.grover import good_state_reflection, grover_operator, zero_reflection
from qfp_circuits.circuits.oracle import oracle_angles, oracle_circuit, stationary_state_circuit
from qfp_circuits.circuits.qpe import qft
from qfp_circuits.theory import qae_outcome_distribution
from statevector import Operator, QuantumCircuit, Statevector


@pytest.fixture(params=[("0.5*(x**2-2)**2 + 0.3*sin(3*x)", 0.3, 3), ("0.5*x**2", 0.5, 4), ("x", 1.0, 2)])
def problem(request):
    expr, D, n = request.param
    return FPProblem(expr, D, (-3, 3), n)


def test_oracle_prepares_definition_1(problem):
    """A|0> = N^-1/2 sum_i (sqrt(1-p_i)|0> + sqrt(p_i)|1>)|i>, ancilla the top qubit."""
    psi = Statevector(oracle_circuit(problem)).data.real.reshape(2, problem.N)
    expected = np.stack([np.sqrt(1 - problem.p), np.sqrt(problem.p)]) / math.sqrt(problem.N)
    np.testing.assert_allclose(psi, expected, atol=1e-12)


def test_oracle_gates_are_hadamards_then_one_multiplexor(problem):
    qc = oracle_circuit(problem)
    ops = qc.count_ops()
    assert ops == {"h": problem.num_index_qubits, "ucry": 1}
    np.testing.assert_allclose(qc.data[-1].operation.angles, oracle_angles(problem))


def test_oracle_matches_qiskit_construction(problem):
    qiskit = pytest.importorskip("qiskit")
    from qiskit.circuit.library import UCRYGate
    from qiskit.quantum_info import Statevector as QSV

    n = problem.num_index_qubits
    ref = qiskit.QuantumCircuit(n + 1)
    ref.h(range(n))
    ref.append(UCRYGate(list(oracle_angles(problem))), [n, *range(n)])
    np.testing.assert_allclose(Statevector(oracle_circuit(problem)).data, QSV(ref).data, atol=1e-12)


def test_stationary_state_amplitudes_are_sqrt_masses(problem):
    """Eq. (quantum_state): |<x|psi>|^2 = rho*(x) h (grid mass); all amplitudes real, non-negative."""
    psi = Statevector(stationary_state_circuit(problem)).data
    assert np.max(np.abs(psi.imag)) < 1e-14
    np.testing.assert_allclose(psi.real, np.sqrt(problem.masses_exact), atol=1e-12)


def test_reflections():
    n = 3
    s0 = Operator(zero_reflection(n)).data
    expected = np.eye(8)
    expected[0, 0] = -1
    np.testing.assert_allclose(s0, expected, atol=1e-12)
    s_chi = Operator(good_state_reflection(n, negate=False)).data
    np.testing.assert_allclose(np.diag(s_chi), [1, 1, 1, 1, -1, -1, -1, -1], atol=1e-12)
    np.testing.assert_allclose(Operator(good_state_reflection(n)).data, -s_chi, atol=1e-12)


def test_grover_operator_is_minus_A_S0_Adg_Schi(problem):
    a = Operator(oracle_circuit(problem)).data
    nw = problem.num_index_qubits + 1
    s0 = Operator(zero_reflection(nw)).data
    s_chi = Operator(good_state_reflection(nw, negate=False)).data
    expected = -a @ s0 @ a.conj().T @ s_chi
    np.testing.assert_allclose(Operator(grover_operator(problem)).data, expected, atol=1e-12)


def test_grover_eigenphases_are_pm_two_theta(problem):
    q = Operator(grover_operator(problem)).data
    psi = Statevector(oracle_circuit(problem)).data
    evals, evecs = np.linalg.eig(q)
    w = np.abs(np.linalg.solve(evecs, psi)) ** 2
    phases = np.sort(np.angle(evals[w > 1e-9]))
    theta = math.asin(math.sqrt(problem.amplitude))
    np.testing.assert_allclose(phases, [-2 * theta, 2 * theta], atol=1e-10)
    assert w[w > 1e-9].sum() == pytest.approx(1.0, abs=1e-10)


def test_grover_without_the_minus_sign_shifts_phases_by_pi(problem):
    """The sign matters once Q is controlled: without it QPE reads y + M/2 (checks the test above)."""
    q_neg = -Operator(grover_operator(problem)).data
    psi = Statevector(oracle_circuit(problem)).data
    evals, evecs = np.linalg.eig(q_neg)
    w = np.abs(np.linalg.solve(evecs, psi)) ** 2
    theta = math.asin(math.sqrt(problem.amplitude))
    assert np.min(np.abs(np.abs(np.angle(evals[w > 1e-9])) - 2 * theta)) > 0.1


def test_qft_is_the_dft():
    for m in (1, 2, 3, 4):
        M = 2 ** m
        dft = np.exp(2j * np.pi * np.outer(range(M), range(M)) / M) / math.sqrt(M)
        np.testing.assert_allclose(Operator(qft(m)).data, dft, atol=1e-12)
        np.testing.assert_allclose(Operator(qft(m, inverse=True)).data, dft.conj().T, atol=1e-12)


@pytest.mark.parametrize("m", [1, 3, 5])
def test_qae_circuit_distribution_equals_closed_form(problem, m):
    qc = AmplitudeCircuits(problem).qpe_circuit(m)
    nw = problem.num_index_qubits + 1
    probs = Statevector(qc).probabilities(list(range(nw, nw + m)))
    np.testing.assert_allclose(probs, qae_outcome_distribution(problem.amplitude, m), atol=1e-10)


@pytest.mark.parametrize("m", [2, 4])
def test_fast_route_equals_gate_by_gate(problem, m):
    """The matrix-power route for the controlled powers of Q equals walking every gate."""
    qc = AmplitudeCircuits(problem).qpe_circuit(m)
    fast = Statevector.from_instruction(qc, method="fast").data
    walked = Statevector.from_instruction(qc, method="gates").data
    np.testing.assert_allclose(fast, walked, atol=1e-10)


def test_small_qae_circuit_against_dense_reference():
    problem = FPProblem("0.5*x**2", 0.5, (-2, 2), 2)
    qc = AmplitudeCircuits(problem).qpe_circuit(2)
    np.testing.assert_allclose(Statevector.from_instruction(qc).data,
                               Statevector.from_instruction(qc, method="dense").data, atol=1e-10)


def test_queries_are_counted_from_the_circuit(problem):
    for m in (1, 2, 4, 6):
        qc = AmplitudeCircuits(problem).qpe_circuit(m)
        assert grover_applications(qc) == 2 ** m - 1
        assert oracle_queries(qc) == 1 + 2 * (2 ** m - 1)
        labels = count_labels(qc)
        assert labels["A"] == 2 ** m and labels["A_dg"] == 2 ** m - 1
    circ = AmplitudeCircuits(problem)
    for k in (0, 1, 5):
        run = circ.good_state_run(k)
        assert (run.oracle_queries, run.grover_applications) == (2 * k + 1, k)


def test_counting_sees_through_nesting():
    inner = QuantumCircuit(1, name="A")
    inner.x(0)
    outer = QuantumCircuit(1)
    outer.append(inner.to_gate("A").power(3).control(1).base, [0])
    wrapper = QuantumCircuit(1)
    wrapper.append(outer.to_gate("W").power(2), [0])
    assert count_labels(wrapper)["A"] == 6


def test_power_circuit_good_probability_is_sin_squared(problem):
    circ = AmplitudeCircuits(problem)
    theta = math.asin(math.sqrt(problem.amplitude))
    for k in (0, 1, 2, 7):
        assert circ.good_state_run(k).probabilities[1] == pytest.approx(math.sin((2 * k + 1) * theta) ** 2,
                                                                        abs=1e-11)


def test_bad_inputs():
    problem = FPProblem("x**2", 1.0, (-1, 1), 2)
    with pytest.raises(ValueError, match="m must be an integer"):
        AmplitudeCircuits(problem).qpe_circuit(0)
    with pytest.raises(ValueError, match="Grover power"):
        AmplitudeCircuits(problem).power_circuit(-1)
