"""Statevector: constructors, value semantics, marginals, sampling, expectation values.

Memory refusal is tested in test_memory.py."""

import numpy as np
import pytest
import qiskit.quantum_info as qi
from scipy import stats

from statevector import Operator, QuantumCircuit, Statevector
from tests.statevector.random_circuits import build_ours, build_qiskit, random_specs, random_state

S2 = 2 ** -0.5
ONE = {"0": [1, 0], "1": [0, 1], "+": [S2, S2], "-": [S2, -S2], "r": [S2, 1j * S2], "l": [S2, -1j * S2]}


@pytest.mark.parametrize("ch", sorted(ONE))
def test_from_label_single_characters(ch):
    np.testing.assert_allclose(Statevector.from_label(ch).data, ONE[ch])
    np.testing.assert_allclose(Statevector.from_label(ch).data, qi.Statevector.from_label(ch).data)


def test_from_label_little_endian():
    # leftmost character is the highest qubit: "01" has qubit 0 in |1>, i.e. basis index 1
    np.testing.assert_allclose(Statevector.from_label("01").data, [0, 1, 0, 0])
    np.testing.assert_allclose(Statevector.from_label("+0").data, [S2, 0, S2, 0])
    for label in ["0+1", "rl-", "01+-rl", "1-0r"]:
        np.testing.assert_allclose(Statevector.from_label(label).data, qi.Statevector.from_label(label).data,
                                   atol=1e-15)


def test_from_label_errors():
    with pytest.raises(ValueError, match=r"\['x'\]"):
        Statevector.from_label("0x1")
    with pytest.raises(ValueError, match="non-empty"):
        Statevector.from_label("")


def test_from_int():
    np.testing.assert_array_equal(Statevector.from_int(5, 8).data, np.eye(8)[5])
    with pytest.raises(ValueError, match="out of range 0..7"):
        Statevector.from_int(8, 8)
    with pytest.raises(ValueError, match="power of 2, got 6"):
        Statevector.from_int(1, 6)


def test_constructor_checks():
    with pytest.raises(ValueError, match="got 3"):
        Statevector([1, 0, 0])
    with pytest.raises(ValueError, match="NaN"):
        Statevector([np.nan, 1])


def test_from_instruction_and_constructor_agree_with_qiskit():
    rng = np.random.default_rng(0)
    specs = random_specs(rng, 5, 30)
    ours = build_ours(5, specs)
    ref = qi.Statevector(build_qiskit(5, specs)).data
    np.testing.assert_allclose(Statevector.from_instruction(ours).data, ref, atol=1e-12)
    np.testing.assert_allclose(Statevector(ours).data, ref, atol=1e-12)
    gate = ours.to_gate()
    np.testing.assert_allclose(Statevector.from_instruction(gate).data, ref, atol=1e-12)


def test_evolve_never_mutates_input():
    rng = np.random.default_rng(1)
    psi = Statevector(random_state(rng, 4))
    before = psi.data.copy()
    qc = build_ours(4, random_specs(rng, 4, 20))
    out = psi.evolve(qc)
    np.testing.assert_array_equal(psi.data, before)
    assert not np.shares_memory(out.data, psi.data)
    with pytest.raises(ValueError):
        psi.data[0] = 1.0  # read-only
    sub = QuantumCircuit(2)
    sub.h(0)
    sub.cx(0, 1)
    out2 = psi.evolve(sub, qargs=[3, 1])
    np.testing.assert_array_equal(psi.data, before)
    ref = qi.Statevector(before).evolve(qi.Operator(np.asarray(Operator(sub).data)), qargs=[3, 1])
    np.testing.assert_allclose(out2.data, ref.data, atol=1e-12)
    op_out = psi.evolve(Operator(sub), qargs=[3, 1])
    np.testing.assert_allclose(op_out.data, ref.data, atol=1e-12)
    np.testing.assert_array_equal(psi.data, before)


def test_evolve_bad_qargs():
    psi = Statevector.from_label("000")
    with pytest.raises(ValueError, match="without qargs"):
        psi.evolve(QuantumCircuit(2))
    with pytest.raises(ValueError, match=r"\[0, 0\]"):
        psi.evolve(QuantumCircuit(2), qargs=[0, 0])
    with pytest.raises(ValueError, match=r"\[0, 5\]"):
        psi.evolve(QuantumCircuit(2), qargs=[0, 5])


def test_constructor_copies_its_input():
    arr = np.array([1, 0], dtype=complex)
    psi = Statevector(arr)
    arr[0] = 0
    assert psi.data[0] == 1


@pytest.mark.parametrize("qargs", [None, [0], [2], [1, 0], [0, 2], [3, 1, 0], [2, 3, 0, 1]])
def test_probabilities_vs_qiskit(qargs):
    rng = np.random.default_rng(2)
    v = random_state(rng, 4)
    ours, ref = Statevector(v), qi.Statevector(v)
    np.testing.assert_allclose(ours.probabilities(qargs), ref.probabilities(qargs), atol=1e-14)
    d_ours, d_ref = ours.probabilities_dict(qargs), ref.probabilities_dict(qargs)
    assert list(d_ours) == list(d_ref)
    np.testing.assert_allclose(list(d_ours.values()), list(d_ref.values()), atol=1e-14)
    np.testing.assert_allclose(ours.probabilities(qargs, decimals=3), ref.probabilities(qargs, decimals=3))


def test_probabilities_dict_drops_zeros():
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.cx(0, 2)
    d = Statevector(qc).probabilities_dict()
    assert set(d) == {"000", "101"}
    assert Statevector(qc).probabilities_dict([2, 1]) == pytest.approx({"00": 0.5, "01": 0.5})


def test_sample_counts_reproducible_and_consistent():
    rng = np.random.default_rng(3)
    psi = Statevector(random_state(rng, 3))
    a = psi.sample_counts(4000, seed=7)
    assert a == psi.sample_counts(4000, seed=7)
    assert a != psi.sample_counts(4000, seed=8)
    assert sum(a.values()) == 4000
    probs = psi.probabilities()
    observed = [a.get(format(i, "03b"), 0) for i in range(8)]
    assert stats.chisquare(observed, 4000 * probs).pvalue > 1e-3
    marg = psi.sample_counts(4000, qargs=[2, 0], seed=9)
    p2 = psi.probabilities([2, 0])
    obs2 = [marg.get(format(i, "02b"), 0) for i in range(4)]
    assert stats.chisquare(obs2, 4000 * p2).pvalue > 1e-3
    mem = psi.sample_memory(10, seed=1)
    assert mem == psi.sample_memory(10, seed=1) and all(len(m) == 3 for m in mem)


def test_sampling_accepts_a_generator_and_rejects_bad_args():
    psi = Statevector.from_label("+0")
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    assert psi.sample_counts(100, seed=g1) == psi.sample_counts(100, seed=g2)
    with pytest.raises(ValueError, match="got 0"):
        psi.sample_counts(0)
    with pytest.raises(ValueError, match="-3"):
        psi.sample_counts(10, seed=-3)


@pytest.mark.parametrize("label", ["ZZI", "XYZ", "IIX", "YYY", "III", "ZXY"])
def test_pauli_expectation_vs_qiskit(label):
    rng = np.random.default_rng(6)
    v = random_state(rng, 3)
    ours = Statevector(v).expectation_value(label)
    ref = qi.Statevector(v).expectation_value(qi.Pauli(label))
    assert ours == pytest.approx(ref, abs=1e-12)
    spo = qi.SparsePauliOp([label])
    assert ours == pytest.approx(qi.Statevector(v).expectation_value(spo), abs=1e-12)


def test_pauli_expectation_with_qargs():
    rng = np.random.default_rng(7)
    v = random_state(rng, 4)
    ours = Statevector(v).expectation_value("XZ", qargs=[3, 1])
    ref = qi.Statevector(v).expectation_value(qi.Pauli("XZ"), qargs=[3, 1])
    assert ours == pytest.approx(ref, abs=1e-12)
    with pytest.raises(ValueError, match="'XQ'"):
        Statevector(v).expectation_value("XQ", qargs=[0, 1])


def test_diagonal_and_matrix_observables():
    rng = np.random.default_rng(8)
    v = random_state(rng, 3)
    diag = rng.standard_normal(4)
    ours = Statevector(v).expectation_value(diag, qargs=[2, 0])
    ref = qi.Statevector(v).expectation_value(qi.Operator(np.diag(diag)), qargs=[2, 0])
    assert ours == pytest.approx(ref, abs=1e-12)
    h = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
    h = h + h.conj().T
    ours = Statevector(v).expectation_value(h, qargs=[0, 2])
    ref = qi.Statevector(v).expectation_value(qi.Operator(h), qargs=[0, 2])
    assert ours == pytest.approx(ref, abs=1e-12)
    with pytest.raises(ValueError, match="needs 4 entries, got 3"):
        Statevector(v).expectation_value(np.ones(3), qargs=[0, 1])


def test_inner_equiv_fidelity():
    rng = np.random.default_rng(9)
    a, b = random_state(rng, 3), random_state(rng, 3)
    assert Statevector(a).inner(b) == pytest.approx(qi.Statevector(a).inner(qi.Statevector(b)))
    assert Statevector(a).equiv(np.exp(0.7j) * a)
    assert Statevector(a) != Statevector(np.exp(0.7j) * a)
    assert not Statevector(a).equiv(b)
    assert not Statevector(a).equiv(random_state(rng, 2))
    assert Statevector(a).fidelity(a) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="8 vs 4"):
        Statevector(a).inner(random_state(rng, 2))
