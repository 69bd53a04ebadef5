"""The plans run_circuit keeps per circuit (statevector/simulate.py, _plan_for): made once, never stale
(a mutated circuit, rebound parameters, another mapping or method make a new one), and fused plans
equal to unfused runs on circuits shaped like the generated benchmark files (Qiskit's circuit library,
through OpenQASM 2 as a user brings them)."""

import gc

import numpy as np
import pytest
import qiskit
import qiskit.qasm2
from qiskit.circuit.library import QAOAAnsatz, efficient_su2, grover_operator, n_local, real_amplitudes
from qiskit.circuit.random import random_circuit
from qiskit.quantum_info import SparsePauliOp
from qiskit.quantum_info import Statevector as QiskitStatevector
from qiskit.synthesis import synth_qft_full

import statevector.simulate as sim
from statevector import Parameter, QuantumCircuit, qasm2
from statevector.gates import StandardGate
from statevector.instruction import Instruction
from statevector.simulate import run_circuit


def zero(n):
    psi = np.zeros(1 << n, dtype=complex)
    psi[0] = 1
    return psi


def fuse_spy(monkeypatch) -> list:
    calls: list = []
    real = sim.fuse
    monkeypatch.setattr(sim, "fuse", lambda *a, **kw: calls.append(a[1]) or real(*a, **kw))
    return calls


def layered(n, layers, rng) -> QuantumCircuit:
    qc = QuantumCircuit(n)
    for _ in range(layers):
        for q in range(n):
            qc.ry(float(rng.uniform(-3, 3)), q)
            qc.rz(float(rng.uniform(-3, 3)), q)
        for q in range(n - 1):
            qc.cx(q, q + 1)
    return qc


def fresh(qc) -> QuantumCircuit:
    """A new circuit object with the same instructions (no plan of its own yet)."""
    out = QuantumCircuit(qc.num_qubits)
    out.data = list(qc.data)
    return out


def test_a_plan_is_made_once_per_circuit(monkeypatch):
    calls = fuse_spy(monkeypatch)
    qc = layered(8, 3, np.random.default_rng(1))
    first = run_circuit(qc, zero(8), fusion=True, compiled=False)
    second = run_circuit(qc, zero(8), fusion=True, compiled=False)
    assert calls == [8]
    np.testing.assert_array_equal(first, second)
    np.testing.assert_allclose(first, run_circuit(qc, zero(8), fusion=False, compiled=False), atol=1e-12)
    assert calls == [8]  # the unfused run has a plan of its own and fuses nothing


@pytest.mark.parametrize("change", ["append", "replace", "delete", "bind inplace", "bind copy"])
def test_a_changed_circuit_never_runs_a_stale_plan(monkeypatch, change):
    rng = np.random.default_rng(2)
    theta = Parameter("theta")
    qc = layered(7, 2, rng)
    if change.startswith("bind"):
        qc.rx(theta, 3)
        qc.cx(3, 4)
        run = qc.assign_parameters({theta: 0.4})
    else:
        run = qc
    run_circuit(run, zero(7), fusion=True, compiled=False)  # the plan now cached
    if change == "append":
        qc.h(2)
        qc.cx(2, 5)
    elif change == "replace":
        qc.data[5] = Instruction(StandardGate("ry", (1.234,)), qc.data[5].qubits)
    elif change == "delete":
        del qc.data[3]
    elif change == "bind inplace":
        qc.assign_parameters({theta: -1.1}, inplace=True)
        run = qc
    else:
        run = qc.assign_parameters({theta: -1.1})
    calls = fuse_spy(monkeypatch)
    got = run_circuit(run, zero(7), fusion=True, compiled=False)
    assert calls == [7]  # planned anew
    np.testing.assert_allclose(got, run_circuit(fresh(run), zero(7), method="dense"), atol=1e-12)


def test_mapping_and_method_have_their_own_plans():
    qc = layered(5, 3, np.random.default_rng(3))
    for qubits in ([0, 1, 2, 3, 4], [6, 2, 0, 4, 1], [1, 3, 5, 6, 0]):
        big = QuantumCircuit(7)
        big.compose(qc, qubits=qubits, inplace=True)
        ref = run_circuit(big, zero(7), method="dense")
        for method in ("fast", "gates", "dense"):
            got = run_circuit(qc, zero(7), method=method, qubits=qubits, fusion=True, compiled=False)
            np.testing.assert_allclose(got, ref, atol=1e-12)


def test_plans_are_dropped_with_their_circuit():
    qc = layered(6, 2, np.random.default_rng(4))
    run_circuit(qc, zero(6), fusion=True, compiled=False)
    key = id(qc)
    assert sim._plans[key][0]() is qc
    del qc
    gc.collect()
    assert key not in sim._plans


def _library_circuits(n):
    """Qiskit circuit-library circuits of the shapes in the generated benchmark files (ansatz layers,
    QFT, QAOA, Grover, random circuits), parameters bound with a seeded generator."""
    rng = np.random.default_rng(n)
    out = {}
    for qc in (efficient_su2(n, reps=2), real_amplitudes(n, reps=3),
               n_local(n, ["ry", "rz"], "cz", entanglement="full", reps=2)):
        out[qc.name] = qc.assign_parameters(rng.uniform(-np.pi, np.pi, qc.num_parameters))
    ham = SparsePauliOp.from_sparse_list([("ZZ", [q, (q + 1) % n], 1.0) for q in range(n)], n)
    qaoa = QAOAAnsatz(ham, reps=2).decompose(reps=2)
    out["qaoa"] = qaoa.assign_parameters(rng.uniform(-np.pi, np.pi, qaoa.num_parameters))
    qf = qiskit.QuantumCircuit(n)
    qf.h(range(n))
    qf.compose(synth_qft_full(n), inplace=True)
    out["qft"] = qf.decompose()
    oracle = qiskit.QuantumCircuit(4)
    oracle.mcp(np.pi, [0, 1, 2], 3)
    grover = qiskit.QuantumCircuit(n)
    grover.h(range(n))
    grover.compose(grover_operator(oracle).power(2), qubits=range(4), inplace=True)
    out["grover"] = grover.decompose(reps=3)
    out["random"] = random_circuit(n, 12, max_operands=3, seed=n)
    return out


@pytest.mark.parametrize("n", [10, 14])
def test_fused_equals_unfused_on_library_circuits_through_qasm(n):
    for name, qq in _library_circuits(n).items():
        text = qiskit.qasm2.dumps(qq)
        qc = qasm2.loads(text)
        unfused = run_circuit(qc, zero(n), fusion=False, compiled=False)
        ref = QiskitStatevector(qiskit.qasm2.loads(
            text, custom_instructions=qiskit.qasm2.LEGACY_CUSTOM_INSTRUCTIONS)).data
        assert abs(np.vdot(ref, unfused)) ** 2 >= 1 - 1e-10, name
        for compiled in (False, None):
            for _ in range(2):  # the second run takes the cached plan
                fused = run_circuit(qc, zero(n), fusion=True, compiled=compiled)
                assert np.max(np.abs(fused - unfused)) <= 1e-10, (name, compiled)


def _ghz(n) -> QuantumCircuit:
    qc = QuantumCircuit(n)
    qc.h(0)
    for q in range(n - 1):
        qc.cx(q, q + 1)
    return qc


def _phases(n) -> QuantumCircuit:
    """A QFT-like run of controlled phases: they merge into few diagonals, so fusion pays, on the
    numpy kernels and in the compiled program's light plan alike (one pass per diagonal there)."""
    qc = QuantumCircuit(n)
    for q in range(n):
        qc.h(q)
    for _ in range(3):
        for a in range(n):
            for b in range(a + 1, n):
                qc.cp(0.1 * (a + 1) / (b + 1), a, b)
    return qc


def _dense_pairs(n) -> QuantumCircuit:
    """Two-qubit unitaries (as in bmw_quark_copula): the compiled program applies them through a gather,
    the numpy kernels through BLAS."""
    rng = np.random.default_rng(n)
    qc = QuantumCircuit(n)
    for _ in range(2):
        for q in range(n - 1):
            m = np.linalg.qr(rng.normal(size=(4, 4)) + 1j * rng.normal(size=(4, 4)))[0]
            qc.unitary(m, [q, q + 1])
    return qc


@pytest.mark.parametrize(("make", "compiled"), [(_ghz, True), (_phases, True), (_dense_pairs, False)])
def test_above_the_compiled_default_the_cheaper_path_runs(monkeypatch, make, compiled):
    import statevector.compiled_circuit as cc

    if not cc.available():
        pytest.skip("numba is not installed")
    n = cc.MAX_QUBITS + 2
    ran, costs = [], []
    real_run, real_costs = cc.run_program, sim.plan_costs
    monkeypatch.setattr(cc, "run_program", lambda *a: ran.append(1) or real_run(*a))
    monkeypatch.setattr(sim, "plan_costs", lambda *a: costs.append(1) or real_costs(*a))
    qc = make(n)
    first = run_circuit(qc, zero(n))
    second = run_circuit(qc, zero(n))
    assert ran == ([1, 1] if compiled else [])
    assert costs == [1]  # decided once per circuit
    np.testing.assert_array_equal(first, second)
    np.testing.assert_allclose(first, run_circuit(qc, zero(n), method="gates"), atol=1e-12)


def test_the_compiled_choice_stays_within_its_sizes(monkeypatch):
    import statevector.compiled_circuit as cc

    costs: list = []
    real_costs = sim.plan_costs
    monkeypatch.setattr(sim, "plan_costs", lambda *a: costs.append(1) or real_costs(*a))
    run_circuit(_ghz(cc.MAX_QUBITS + 1), zero(cc.MAX_QUBITS + 1), fusion=True)  # forced: no choice
    run_circuit(_ghz(cc.MAX_QUBITS + 1), zero(cc.MAX_QUBITS + 1), compiled=False)
    monkeypatch.setattr(sim, "COMPILED_MAX_QUBITS", cc.MAX_QUBITS + 1)
    run_circuit(_ghz(8), zero(cc.MAX_QUBITS + 2), qubits=range(8))  # above its sizes
    assert costs == []


def test_plan_costs_names_the_dense_part_and_the_light_plan():
    from statevector.fusion import CALL_US, dense_cost, gate_cost, plan_costs

    n = 16
    qc = QuantumCircuit(n)
    qc.h(0)
    qc.t(0)
    qc.h(0)  # a run on one qubit: one gate in the light plan
    qc.cz(0, 1)
    qc.cz(3, 2)
    qc.unitary(np.eye(4), [4, 5])
    qc.u(0.3, 0.2, 0.1, 6)  # complex entries
    qc.ry(0.3, 7)  # real ones: not counted
    costs = plan_costs(qc.data, n)
    kernels = [gate_cost(inst.operation, n) - CALL_US for inst in qc.data]
    assert costs.unfused == pytest.approx(sum(kernels) + 8 * CALL_US)
    assert costs.calls == pytest.approx(8 * CALL_US)
    assert costs.dense == pytest.approx(kernels[5])
    assert costs.complex_1q == pytest.approx(kernels[6])
    assert costs.light == pytest.approx(costs.unfused - sum(kernels[:3]) - 3 * CALL_US + dense_cost(1, n))
    assert costs.light_calls == pytest.approx(6 * CALL_US)
    assert costs.fused <= costs.unfused
