"""A circuit's first gates on |0...0> run on the qubits they have touched (statevector.first_touch):
against the same run without it, the dense reference path, and the numpy form of its placing step."""

import numpy as np
import pytest

from statevector import QuantumCircuit, Statevector, first_touch
from statevector.simulate import run_circuit
from tests.statevector.random_circuits import random_circuit, random_state


def zero(n, factor=1.0):
    psi = np.zeros(1 << n, complex)
    psi[0] = factor
    return psi


def ladder(rng, n, order, per_step=5, composite=False):
    """Random gates on the first k qubits of ``order`` for k = 1..n: qubits touched one by one, in
    ``order`` (not the lowest first)."""
    qc = QuantumCircuit(n)
    for k in range(1, n + 1):
        sub = random_circuit(rng, k, per_step, max_unitary_qubits=min(k, 3))
        qubits = [int(q) for q in order[:k]]
        if composite and k % 3 == 0:
            qc.append(sub.to_gate(), qubits)
        else:
            qc.compose(sub, qubits=qubits, inplace=True)
        if k % 4 == 0:
            qc.barrier()
    return qc


place = first_touch.place


def without_start(monkeypatch, qc, psi, **kw):
    with monkeypatch.context() as m:
        m.setattr(first_touch, "MIN_SAVED_PASSES", float("inf"))
        return run_circuit(qc, psi.copy(), **kw)


@pytest.fixture
def small_states(monkeypatch):
    monkeypatch.setattr(first_touch, "MIN_QUBITS", 3)


def test_ghz_from_the_top_qubit_splits_where_two_qubits_are_left():
    n = 16
    qc = QuantumCircuit(n)
    qc.h(n - 1)
    for q in range(n - 1, 0, -1):
        qc.cx(q, q - 1)
    start = first_touch.start_for(qc, n)
    assert start.touched == tuple(range(n - 1, 1, -1))  # first-touch order, 14 = n - FREE_QUBITS
    assert start.phase.num_qubits == 14 and len(start.phase.data) == 14
    assert [inst.qubits for inst in start.phase.data[:3]] == [(0,), (0, 1), (1, 2)]
    assert len(start.rest.data) == 2 and start.rest.data[0].qubits == (2, 1)
    out = Statevector.from_instruction(qc).data
    expect = np.zeros(1 << n, complex)
    expect[0] = expect[-1] = 2 ** -0.5
    np.testing.assert_allclose(out, expect, atol=1e-14)
    ladder_up = QuantumCircuit(n)  # the lowest qubits first: run_circuit's own prefix, nothing to save
    ladder_up.h(0)
    for q in range(n - 1):
        ladder_up.cx(q, q + 1)
    assert first_touch.start_for(ladder_up, n) is None


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("compiled", [None, True, False])
def test_random_ladders_match_the_run_without_it_and_the_dense_path(small_states, monkeypatch, seed,
                                                                   compiled):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 9))
    order = rng.permutation(n)[::-1] if seed % 2 else rng.permutation(n)
    qc = ladder(rng, n, order, composite=seed % 3 == 0)
    assert first_touch.start_for(qc, n) is not None
    psi = zero(n, factor=0.6 - 0.8j)  # |0...0> up to a factor
    placed = []
    with monkeypatch.context() as m:
        m.setattr(first_touch, "place", lambda *a, **k: placed.append(a[2]) or place(*a, **k))
        got = run_circuit(qc, psi.copy(), compiled=compiled)
    assert placed == [first_touch.start_for(qc, n).touched]  # the phase ran, then was placed
    np.testing.assert_allclose(got, without_start(monkeypatch, qc, psi, compiled=compiled), atol=1e-12)
    np.testing.assert_allclose(got, run_circuit(qc, psi.copy(), method="dense"), atol=1e-12)


def test_a_state_that_is_not_zero_start_runs_the_whole_circuit(small_states, monkeypatch):
    rng = np.random.default_rng(3)
    n = 6
    qc = ladder(rng, n, rng.permutation(n)[::-1])
    assert first_touch.start_for(qc, n) is not None
    for psi in (random_state(rng, n), np.eye(1, 1 << n, 1 << (n - 1), dtype=complex).ravel()):
        assert not first_touch.can_start(psi)
        assert not first_touch.can_start(zero(n + 1)[::2])  # |0...0>, but a strided view
        np.testing.assert_allclose(run_circuit(qc, psi.copy()), run_circuit(qc, psi.copy(), method="dense"),
                                   atol=1e-12)


def test_a_circuit_on_some_qubits_of_a_larger_state(small_states):
    rng = np.random.default_rng(4)
    qc = ladder(rng, 5, [4, 2, 3, 0, 1])
    qubits = [6, 1, 4, 7, 2]
    start = first_touch.start_for(qc, 8, qubits)
    assert start is not None and start.touched[0] == 2  # circuit qubit 4 on state qubit 2, touched first
    got = run_circuit(qc, zero(8), qubits=qubits)
    np.testing.assert_allclose(got, run_circuit(qc, zero(8), qubits=qubits, method="dense"), atol=1e-12)


def test_the_phase_stops_at_the_first_instruction_that_is_not_a_gate(small_states):
    n = 6
    qc = QuantumCircuit(n, 1)
    qc.h(5)
    for q in range(5, 2, -1):
        qc.cx(q, q - 1)
    qc.measure(0, 0)
    qc.x(1)
    start = first_touch.start_for(qc, n)
    assert start is not None and [inst.name for inst in start.rest.data] == ["measure", "x"]


def test_the_start_follows_changes_to_the_circuit(small_states):
    n = 7
    qc = QuantumCircuit(n)
    qc.h(6)
    for q in range(6, 2, -1):
        qc.cx(q, q - 1)
    first = run_circuit(qc, zero(n)).copy()
    qc.ry(0.7, 0)
    qc.cx(0, 6)
    assert len(first_touch.start_for(qc, n).rest.data) >= 2
    np.testing.assert_allclose(run_circuit(qc, zero(n)), run_circuit(qc, zero(n), method="dense"), atol=1e-12)
    assert not np.allclose(first, run_circuit(qc, zero(n)))


@pytest.mark.parametrize("seed", range(5))
def test_place_compiled_matches_the_numpy_form_and_the_index_formula(seed):
    pytest.importorskip("numba")
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 15))
    w = int(rng.integers(1, n - 1))
    touched = tuple(int(q) for q in rng.choice(n, w, replace=False))
    small = random_state(rng, w)
    expect = np.zeros(1 << n, complex)
    for i in range(1 << w):
        expect[sum(((i >> j) & 1) << q for j, q in enumerate(touched))] = small[i]
    for compiled in (True, False):
        psi = np.zeros(1 << n, complex)
        psi[:1 << w] = small
        first_touch.place(psi, n, touched, compiled=compiled)
        np.testing.assert_array_equal(psi, expect)
