"""Runs of controlled powers of one sub-circuit through its eigendecomposition (statevector/powers.py),
against the gate-by-gate walk and the dense reference, with the guard's fallback."""

from __future__ import annotations

import numpy as np
import pytest

import statevector.powers as pw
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
    assert taken == [4 + 3 + 4]  # one run: the four powers, the three H between them and the four after
    assert np.max(np.abs(out["fast"] - out["gates"])) <= 1e-12
    assert np.max(np.abs(out["fast"] - out["dense"])) <= 1e-12
    base = qc.data[3 + 1].operation.base.base
    assert pw.eigen_route(base, sm.unitary(base)) is not None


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
    runs = pw.power_runs(qc.data, list(range(4)))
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
    v, lam = pw.eigen_route(gate, sm.unitary(gate))
    assert np.max(np.abs(v.conj().T @ v - np.eye(8))) <= 1e-12
    assert np.max(np.abs(np.abs(lam) - 1)) <= 1e-12
    out = states(qpe_like(sub, 5), 1)
    assert np.max(np.abs(out["fast"] - out["dense"])) <= 1e-12


def test_guard_falls_back_to_the_matrix_power(monkeypatch):
    sub = random_circuit(np.random.default_rng(11), 2, 6)
    qc = qpe_like(sub, 3)
    monkeypatch.setattr(pw, "EIGEN_TOL", 0.0)  # nothing passes: every run goes the other way
    base = qc.data[3].operation.base.base
    assert pw.eigen_route(base, sm.unitary(base)) is None
    calls = []
    monkeypatch.setattr(pw, "power_matrix", lambda op, u, f=pw.power_matrix: calls.append(op) or f(op, u))
    out = states(qc, 5)
    assert len(calls) == 3
    assert np.max(np.abs(out["fast"] - out["gates"])) <= 1e-12


def grover_qpe(nw: int, m: int, seed: int) -> QuantumCircuit:
    """QPE of a Grover operator Q = -A S0 A^dagger S_chi (good: the top work qubit reads 1) on A|0>,
    which lies in the span of two eigenvectors of Q: the eigen route's compact case."""
    a = random_circuit(np.random.default_rng(seed), nw, 12, kinds=["h", "ry", "rz", "cx", "u"])
    q = QuantumCircuit(nw)
    q.z(nw - 1)                                         # S_chi
    q.compose(a.inverse(), inplace=True)
    q.diagonal([-1.0] + [1.0] * ((1 << nw) - 1), list(range(nw)))  # S0 = I - 2|0><0|
    q.compose(a, inplace=True)
    q.diagonal([-1.0] * (1 << nw), list(range(nw)))     # the sign
    work, ev = QuantumRegister(nw, "work"), QuantumRegister(m, "ev")
    qc = QuantumCircuit(work, ev)
    qc.append(a.to_gate("A"), work)
    qc.h(ev)
    gate = q.to_gate("Q")
    for j in range(m):
        qc.append(gate.power(2 ** j).control(1), [ev[j], *work])
    for j in range(m):
        qc.h(ev[j])
    return qc


def spy_prefix(monkeypatch) -> dict:
    """The widths run_circuit starts with, per state size."""
    seen: dict = {}
    real = sm._prefix_width

    def spy(items, mapping, psi, n):
        out = real(items, mapping, psi, n)
        seen.setdefault(n, []).append(out)
        return out

    monkeypatch.setattr(sm, "_prefix_width", spy)
    return seen


def zero_state(n):
    psi = np.zeros(1 << n, dtype=complex)
    psi[0] = 1
    return psi


def test_compact_route_on_the_two_eigenvectors_of_grover(monkeypatch):
    qc = grover_qpe(4, 8, seed=3)  # 12 qubits: the prefix of psi runs too
    kept = []
    monkeypatch.setattr(pw, "compact_run", lambda *a, f=pw.compact_run: kept.append(len(a[7])) or f(*a))
    widths = spy_prefix(monkeypatch)
    out = {meth: Statevector(zero_state(12)).evolve(qc, method=meth).data for meth in ("fast", "gates")}
    assert kept == [2]
    assert widths[12] == [4]  # the first gate (A, on the work qubits) on 2^4 amplitudes (12 qubits: unfused)
    assert np.max(np.abs(out["fast"] - out["gates"])) <= 1e-12
    dense = Statevector(zero_state(12)).evolve(qc, method="dense").data
    assert np.max(np.abs(out["fast"] - dense)) <= 1e-12


def test_compact_route_off_gives_the_same_state(monkeypatch):
    qc = grover_qpe(3, 5, seed=4)
    fast = Statevector(zero_state(8)).evolve(qc).data
    monkeypatch.setattr(pw, "EIGEN_DROP_TOL", 0.0)  # nothing is dropped: the full eigen route
    monkeypatch.setattr(pw, "compact_run", None)  # fails if called
    full = Statevector(zero_state(8)).evolve(qc).data
    assert np.max(np.abs(fast - full)) <= 1e-12


def test_support_drops_at_most_the_tolerance():
    norms = np.array([0.5, 1e-31, 0.25, 2e-30, 0.0, 0.25])
    assert pw.support(norms).tolist() == [0, 2, 5]
    assert pw.support(np.zeros(4)).tolist() == [3]  # an empty state keeps one (empty) row
    rng = np.random.default_rng(0)
    for _ in range(20):
        norms = rng.uniform(0, 1, 16) ** 40
        keep = pw.support(norms)
        dropped = np.delete(norms, keep)
        assert dropped.sum() <= pw.EIGEN_DROP_TOL ** 2 * norms.sum()
        assert keep.size == 16 or norms[keep].min() >= dropped.max()


def test_prefix_is_not_taken_when_psi_is_not_zero_above(monkeypatch):
    qc = grover_qpe(4, 8, seed=5)
    psi = zero_state(12) * np.sqrt(0.5)
    psi[-1] = np.sqrt(0.5)  # one amplitude at the top: the state is not zero beyond any prefix
    widths = spy_prefix(monkeypatch)
    fast = Statevector(psi).evolve(qc).data
    assert widths[12] == [12]
    gates = Statevector(psi).evolve(qc, method="gates").data
    assert np.max(np.abs(fast - gates)) <= 1e-12


@pytest.mark.parametrize("where", [None, 1 << 5, (1 << 5) + 100, 3000, (1 << 14) - 1])
def test_prefix_width_scans_every_amplitude_above(where):
    qc = QuantumCircuit(14)
    qc.h(4)
    qc.cx(4, 13)
    items = [[inst] for inst in qc.data]
    psi = zero_state(14)
    if where is not None:
        psi[where] = 1e-300  # any non-zero amplitude beyond the first 2^5 rules the prefix out
    assert sm._prefix_width(items, list(range(14)), psi, 14) == (5 if where is None else 14)


def test_full_route_from_the_prefix_matches(monkeypatch):
    """The full eigen route (nothing dropped) with its first V^dagger on the prefix of psi."""
    qc = grover_qpe(4, 8, seed=6)
    gates = Statevector(zero_state(12)).evolve(qc, method="gates").data
    monkeypatch.setattr(pw, "EIGEN_DROP_TOL", 0.0)
    monkeypatch.setattr(pw, "compact_run", None)  # fails if called
    widths = spy_prefix(monkeypatch)
    fast = Statevector(zero_state(12)).evolve(qc).data
    assert widths[12] == [4]  # A on the 4 work qubits first
    assert np.max(np.abs(fast - gates)) <= 1e-12
