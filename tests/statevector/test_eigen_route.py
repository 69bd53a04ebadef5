"""Runs of controlled powers of one sub-circuit through its eigendecomposition (statevector/simulate.py),
against the gate-by-gate walk and the dense reference, with the guard's fallback."""

from __future__ import annotations

import numpy as np
import pytest

import statevector.simulate as sm
from statevector import QuantumCircuit, QuantumRegister, Statevector

from .random_circuits import random_circuit, random_state


def qpe_like(sub: QuantumCircuit, m: int, between: bool = True) -> QuantumCircuit:
    work, ev = QuantumRegister(sub.num_qubits, "work"), QuantumRegister(m, "ev")
    qc = QuantumCircuit(work, ev)
    qc.h(work)
    gate = sub.to_gate("U")
    for j in range(m):
        if between:
            qc.h(ev[j])
        qc.append(gate.power(2 ** j).control(1), [ev[j], *work])
    for j in range(m):
        qc.h(ev[j])
    return qc


def states(qc, seed=0):
    psi = random_state(np.random.default_rng(seed), qc.num_qubits)
    return {meth: Statevector(psi).evolve(qc, method=meth).data for meth in ("fast", "gates", "dense")}


@pytest.mark.parametrize("seed", range(3))
def test_controlled_powers_match_walk_and_dense(seed, monkeypatch):
    sub = random_circuit(np.random.default_rng(seed), 3, 10)
    qc = qpe_like(sub, 4)
    taken = []
    monkeypatch.setattr(sm, "_apply_power_run",
                        lambda *a, f=sm._apply_power_run: taken.append(len(a[2])) or f(*a))
    out = states(qc, seed)
    assert taken == [4 + 3]  # one run: the four powers and the three H between them
    assert np.max(np.abs(out["fast"] - out["gates"])) <= 1e-12
    assert np.max(np.abs(out["fast"] - out["dense"])) <= 1e-12
    assert sm.eigen_route(qc.data[3 + 1].operation.base.base) is not None


def test_runs_hold_gates_on_other_qubits_and_stop_at_gates_on_the_targets():
    sub = random_circuit(np.random.default_rng(7), 2, 6)
    gate = sub.to_gate("U")
    qc = QuantumCircuit(4)
    qc.append(gate.power(1).control(1), [2, 0, 1])
    qc.h(3)                                            # other qubits: inside the run
    qc.append(gate.power(2).control(1), [3, 0, 1])
    qc.x(0)                                            # a target: ends the run
    qc.append(gate.power(4).control(1, ctrl_state=0), [2, 0, 1])
    qc.append(gate.power(3), [0, 1])
    runs = sm._power_runs(qc.data, list(range(4)))
    assert [len(r) for r in runs] == [3, 1, 2]
    out = states(qc, 3)
    assert np.max(np.abs(out["fast"] - out["gates"])) <= 1e-12
    assert np.max(np.abs(out["fast"] - out["dense"])) <= 1e-12


def test_degenerate_spectrum_gives_an_orthonormal_basis():
    sub = QuantumCircuit(3)  # a product of two reflections: eigenvalues +-1 and a pair e^{+-i phi}
    sub.h([0, 1, 2])
    sub.x([0, 1, 2])
    sub.h(2)
    sub.ccx(0, 1, 2)
    sub.h(2)
    sub.x([0, 1, 2])
    sub.h([0, 1, 2])
    sub.z(0)
    gate = sub.to_gate("G")
    v, lam = sm.eigen_route(gate)
    assert np.max(np.abs(v.conj().T @ v - np.eye(8))) <= 1e-12
    assert np.max(np.abs(np.abs(lam) - 1)) <= 1e-12
    out = states(qpe_like(sub, 5), 1)
    assert np.max(np.abs(out["fast"] - out["dense"])) <= 1e-12


def test_guard_falls_back_to_the_matrix_power(monkeypatch):
    sub = random_circuit(np.random.default_rng(11), 2, 6)
    qc = qpe_like(sub, 3)
    monkeypatch.setattr(sm, "EIGEN_TOL", 0.0)  # nothing passes: every run goes the other way
    base = qc.data[3].operation.base.base
    assert sm.eigen_route(base) is None
    calls = []
    monkeypatch.setattr(sm, "_power_matrix", lambda op, f=sm._power_matrix: calls.append(op) or f(op))
    out = states(qc, 5)
    assert len(calls) == 3
    assert np.max(np.abs(out["fast"] - out["gates"])) <= 1e-12
