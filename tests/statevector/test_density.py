"""DensityMatrix: the noiseless path against the statevector, properties under noise, a closed form."""

import numpy as np
import pytest

from statevector import DensityMatrix, Operator, QuantumCircuit, Statevector, noise
from tests.statevector.noise.noisy_circuits import build_ours, random_model, random_specs
from tests.statevector.random_circuits import random_circuit


@pytest.mark.parametrize("seed", range(12))
def test_noiseless_equals_the_statevector(seed):
    rng = np.random.default_rng(seed)
    n = 1 + seed % 5
    qc = random_circuit(rng, n, 15)
    if n >= 2:  # a controlled power of a sub-circuit too (matrix-power fast path, conjugated)
        sub = random_circuit(rng, n - 1, 4)
        qc.append(sub.power(3).to_gate().control(1), list(range(n)))
    psi = Statevector(qc).data
    rho = DensityMatrix.from_instruction(qc)
    np.testing.assert_allclose(rho.data, np.outer(psi, psi.conj()), atol=1e-12)
    # an empty model is no model at all, bit for bit
    np.testing.assert_array_equal(DensityMatrix.from_instruction(qc, noise.NoiseModel()).data, rho.data)
    assert rho.to_statevector().equiv(Statevector(psi))
    np.testing.assert_allclose(rho.probabilities([0]), Statevector(psi).probabilities([0]), atol=1e-12)


@pytest.mark.parametrize("seed", range(20))
def test_trace_one_hermitian_and_positive_under_noise(seed):
    rng = np.random.default_rng(100 + seed)
    n = 1 + seed % 5
    qc = build_ours(n, random_specs(rng, n, 20))
    rho = DensityMatrix.from_instruction(qc, random_model(noise, seed, n))
    d = rho.data
    assert abs(rho.trace() - 1) < 1e-12
    np.testing.assert_allclose(d, d.conj().T, atol=1e-12)
    assert np.linalg.eigvalsh(d).min() > -1e-12
    assert rho.is_valid()
    assert 1 / 2 ** n - 1e-12 <= rho.purity().real <= 1 + 1e-12


def test_evolve_has_value_semantics_and_matches_from_instruction():
    qc = QuantumCircuit(2)
    qc.h(0)
    qc.cx(0, 1)
    rho = DensityMatrix.from_label("00")
    before = rho.data.copy()
    out = rho.evolve(qc)
    np.testing.assert_array_equal(rho.data, before)
    np.testing.assert_allclose(out.data, DensityMatrix.from_instruction(qc).data, atol=1e-15)
    # an Operator on qargs, and a channel on qargs
    ry = QuantumCircuit(1)
    ry.ry(0.7, 0)
    u = Operator(ry).data
    a = DensityMatrix.from_label("01").evolve(u, qargs=[1])
    b = DensityMatrix.from_label("01").evolve(ry, qargs=[1])
    np.testing.assert_allclose(a.data, b.data, atol=1e-15)
    flip = noise.pauli_error([("X", 1.0)])
    np.testing.assert_allclose(DensityMatrix.from_label("01").evolve(flip, qargs=[1]).data,
                               DensityMatrix.from_label("11").data)
    with pytest.raises(ValueError, match="qargs"):
        rho.evolve(flip, qargs=[2])


def test_mixed_state_is_not_a_statevector():
    rho = DensityMatrix.from_label("0").evolve(noise.depolarizing_error(1.0, 1), qargs=[0])
    np.testing.assert_allclose(rho.data, np.eye(2) / 2, atol=1e-15)
    assert rho.purity().real == pytest.approx(0.5)
    with pytest.raises(ValueError, match="not a pure state"):
        rho.to_statevector()


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="2\\^n x 2\\^n"):
        DensityMatrix(np.eye(3))
    with pytest.raises(ValueError, match="NaN"):
        DensityMatrix(np.full((2, 2), np.nan))
    with pytest.raises(MemoryError, match="bytes"):
        DensityMatrix.from_instruction(QuantumCircuit(40))
    with pytest.raises(ValueError, match="shots"):
        DensityMatrix.from_label("0").sample_counts(0)


def test_sample_counts_are_seeded():
    qc = QuantumCircuit(2)
    qc.h(0)
    rho = DensityMatrix.from_instruction(qc)
    assert rho.sample_counts(500, seed=3) == rho.sample_counts(500, seed=3)
    assert set(rho.sample_counts(500, seed=3)) == {"00", "01"}


def _grover(n_index: int, theta: float):
    """A = H^(x n_index) (x) RY(2 theta) on the objective qubit (the last), so a = sin^2 theta; and
    Q = -A S_0 A^dagger S_chi (S_chi = Z on the objective, S_0 = the reflection about |0...0>)."""
    n = n_index + 1
    a = QuantumCircuit(n)
    for q in range(n_index):
        a.h(q)
    a.ry(2 * theta, n_index)
    q = QuantumCircuit(n)
    q.z(n_index)
    q.compose(a.inverse(), inplace=True)
    q.x(list(range(n)))
    q.h(n - 1)
    q.mcx(list(range(n - 1)), n - 1)
    q.h(n - 1)
    q.x(list(range(n)))
    q.compose(a, inplace=True)
    return a, q


@pytest.mark.parametrize("n_index, theta, lam", [(0, 0.3, 0.05), (2, 0.2, 0.1), (3, 0.41, 0.02)])
def test_global_depolarising_on_grover_powers_closed_form(n_index, theta, lam):
    """Depolarising on all qubits after each Q, E(rho) = e^{-lambda} rho + (1 - e^{-lambda}) I / 2^n,
    gives P(good) = e^{-lambda k} sin^2((2k + 1) theta) + (1 - e^{-lambda k}) / 2."""
    a, q = _grover(n_index, theta)
    n = n_index + 1
    err = noise.depolarizing_error(1 - np.exp(-lam), n)
    rho = DensityMatrix.from_instruction(a)
    for k in range(1, 7):
        rho = rho.evolve(q).evolve(err)
        good = rho.probabilities([n_index])[1]
        decay = np.exp(-lam * k)
        assert good == pytest.approx(decay * np.sin((2 * k + 1) * theta) ** 2 + (1 - decay) / 2, abs=1e-12)
