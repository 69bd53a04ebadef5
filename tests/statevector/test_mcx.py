"""statevector.mcx: multi-controlled X / phase / RZ without ancillas, exact (global phase included),
against the dense matrices of statevector.gates and against Qiskit's Operator of Qiskit's gates."""

import math

import numpy as np
import pytest
from qiskit import QuantumCircuit as QiskitCircuit
from qiskit.circuit.library import MCPhaseGate, MCXGate
from qiskit.quantum_info import Operator as QiskitOperator

from statevector import Operator, QuantumCircuit, Statevector
from statevector import mcx as M
from statevector.decompose import count_ops_transpiled, transpile_exact
from statevector.gates import ControlledGate, StandardGate

#: Up to this many qubits the whole matrix is compared; above it, random states (the matrix is
#: 2^n x 2^n and the circuits are long).
_FULL = 8


def _circuit(leaves, n):
    qc = QuantumCircuit(n)
    for g, qs in leaves:
        qc.append(g, list(qs))
    return qc


def _assert_equal_to(qc, ref, seed=0):
    """``qc``'s unitary equals the matrix ``ref`` (global phase included)."""
    n = qc.num_qubits
    if n <= _FULL:
        np.testing.assert_allclose(Operator(qc).data, ref, atol=1e-10)
        return
    rng = np.random.default_rng(seed)
    for _ in range(3):
        v = rng.standard_normal(1 << n) + 1j * rng.standard_normal(1 << n)
        v /= np.linalg.norm(v)
        np.testing.assert_allclose(Statevector(v).evolve(qc).data, ref @ v, atol=1e-10)


def _controlled(base, k):
    return ControlledGate.of(base, k).to_matrix() if k else base.to_matrix()


@pytest.mark.parametrize("k", range(1, 11))
def test_mcx_is_exact(k):
    qc = _circuit(M.mcx_gates(k), k + 1)
    _assert_equal_to(qc, _controlled(StandardGate("x"), k), seed=k)
    assert count_ops_transpiled(qc)["cx"] == M.mcx_cx_count(k)


@pytest.mark.parametrize("k", range(0, 11))
def test_mcphase_is_exact(k):
    theta = 0.3 + 0.41 * k
    qc = _circuit(M.mcphase_gates(theta, k), k + 1)
    _assert_equal_to(qc, _controlled(StandardGate("p", (theta,)), k), seed=k)
    assert count_ops_transpiled(qc).get("cx", 0) == M.mcphase_cx_count(k)


@pytest.mark.parametrize("k", [1, 2, 3, 5, 8, 10])
def test_mcrz_and_controlled_diagonal_are_exact(k):
    theta = -1.3 + 0.2 * k
    _assert_equal_to(_circuit(M.mcrz_gates(theta, k), k + 1), _controlled(StandardGate("rz", (theta,)), k))
    a, b = np.exp(0.7j), np.exp(-2.2j + 0.1j * k)
    ref = np.eye(1 << (k + 1), dtype=complex)
    full = (1 << k) - 1
    ref[full, full], ref[full | 1 << k, full | 1 << k] = a, b
    _assert_equal_to(_circuit(M.controlled_diagonal_gates(a, b, k), k + 1), ref)


def test_mcrz_of_full_turns():
    """RZ(2 pi) = -I is a phase -1 on the controls' all-ones state (not nothing); RZ(4 pi) = I is."""
    minus = np.eye(16, dtype=complex)
    minus[7, 7] = minus[15, 15] = -1
    _assert_equal_to(_circuit(M.mcrz_gates(2 * math.pi, 3), 4), minus)
    assert M.mcrz_gates(4 * math.pi, 3) == []


def test_cx_counts_beat_the_dense_construction():
    counts = [M.mcx_cx_count(k) for k in range(1, 11)]
    dense = [2 ** (k + 1) - 2 for k in range(1, 11)]
    assert counts[:4] == [1, 6, 14, 30]  # k <= 4: the dense construction is the cheapest one found
    assert all(c < d for c, d in zip(counts[4:], dense[4:]))
    steps = np.diff(counts[3:])  # O(k^2): second differences stay small, never doubling
    assert all(s2 < 2 * s1 for s1, s2 in zip(steps, steps[1:]))
    assert [M.mcphase_cx_count(k) for k in (0, 1, 2)] == [0, 2, 6]


@pytest.mark.parametrize("k,idle", [(4, 1), (4, 2), (5, 1), (5, 3), (6, 1), (6, 4), (7, 2), (7, 5)])
def test_relative_mcx_is_an_mcx_times_a_diagonal(k, idle):
    """The borrowed-qubit constructions: permutation part an exact mcx (the borrowed qubits restored
    whatever their state), the rest a diagonal: every basis state goes to a phase times its image."""
    n = k + 1 + idle
    qc = _circuit(M.relative_mcx_gates(k, idle), n)
    rng = np.random.default_rng(10 * k + idle)
    full = (1 << k) - 1
    xs = rng.integers(0, 1 << n, size=24)
    for x in [*xs, *(xs | full)]:  # half of them with every control on
        x = int(x)
        image = x ^ (1 << k) if x & full == full else x
        v = np.zeros(1 << n, dtype=complex)
        v[x] = 1
        out = Statevector(v).evolve(qc).data
        assert abs(abs(out[image]) - 1) < 1e-10, (x, image)
    assert count_ops_transpiled(qc)["cx"] == M.relative_mcx_cx_count(k, idle)


def _to_qiskit(qc):
    """Our circuit, transpiled to {cx, u}, rebuilt gate by gate in Qiskit, and its dropped phase."""
    out, phase = transpile_exact(qc)
    q = QiskitCircuit(qc.num_qubits, global_phase=phase)
    for inst in out.data:
        if inst.operation.name == "cx":
            q.cx(*inst.qubits)
        else:
            q.u(*inst.operation.params, inst.qubits[0])
    return q


@pytest.mark.parametrize("k", [3, 5, 6])
def test_against_qiskit_operator(k):
    ours = QuantumCircuit(k + 1)
    ours.mcx(list(range(k)), k)
    ref = QiskitOperator(MCXGate(k))
    assert QiskitOperator(_to_qiskit(ours)).equiv(ref) and np.allclose(
        QiskitOperator(_to_qiskit(ours)).data, ref.data, atol=1e-10)
    ours = QuantumCircuit(k + 1)
    ours.mcp(0.9, list(range(k)), k)
    np.testing.assert_allclose(QiskitOperator(_to_qiskit(ours)).data,
                               QiskitOperator(MCPhaseGate(0.9, k)).data, atol=1e-10)


def test_controlled_mcx_keeps_its_phase():
    """An mcx inside a controlled sub-circuit: transpile_exact's phase and the gates together give the
    exact operator (the construction drops no phase that a control would turn relative)."""
    sub = QuantumCircuit(5)
    sub.h(0)
    sub.mcx([0, 1, 2, 3], 4)
    sub.rz(0.4, 4)
    qc = QuantumCircuit(7)
    qc.append(sub.to_gate().control(2), [5, 6, 0, 1, 2, 3, 4])
    out, phase = transpile_exact(qc)
    np.testing.assert_allclose(Operator(qc).data, np.exp(1j * phase) * Operator(out).data, atol=1e-10)


def test_bad_input():
    for bad in (0, -1, True, 2.0, "3"):
        with pytest.raises(ValueError, match="number of controls"):
            M.mcx_gates(bad)
    with pytest.raises(ValueError, match="number of controls"):
        M.mcphase_gates(0.1, -1)
    with pytest.raises(ValueError, match="modulus 1"):
        M.controlled_diagonal_gates(1.0, 0.5, 3)
    with pytest.raises(ValueError, match="at least 1 idle"):
        M.relative_mcx_gates(4, 0)
    with pytest.raises(ValueError, match="num_idle"):
        M.relative_mcx_gates(4, -1)
    assert M.mcphase_gates(2 * math.pi, 4) == []  # the identity: nothing to do
