"""Quantum and readout errors: validation, algebra, and channels against Aer's (test-only reference)."""

import numpy as np
import pytest

from statevector import noise
from statevector.noise import QuantumError, ReadoutError
from tests.statevector.noise.noisy_circuits import KINDS_1Q, KINDS_2Q, error_1q, error_2q, random_kraus


def _aer_superop(err) -> np.ndarray:
    """Aer's channel as our row-major superoperator: Qiskit's SuperOp is column-stacking, so
    ``S_ours = P S_qiskit P`` with P the swap of the row and column halves of the index."""
    from qiskit.quantum_info import SuperOp

    s = SuperOp(err.to_quantumchannel()).data
    d = int(round(np.sqrt(s.shape[0])))
    perm = np.arange(d * d).reshape(d, d).T.ravel()
    return s[np.ix_(perm, perm)]


@pytest.mark.parametrize("build, kind", [(error_1q, k) for k in KINDS_1Q] + [(error_2q, k) for k in KINDS_2Q])
def test_channels_equal_aer(build, kind):
    aer_noise = pytest.importorskip("qiskit_aer.noise")
    ours = build(noise, kind, np.random.default_rng(3))
    ref = build(aer_noise, kind, np.random.default_rng(3))
    np.testing.assert_allclose(ours.to_superop(), _aer_superop(ref), atol=1e-12)


def test_depolarizing_zero_is_the_identity_and_ideal():
    for k in (1, 2, 3):
        err = noise.depolarizing_error(0.0, k)
        assert err.ideal()
        np.testing.assert_array_equal(err.to_superop(), np.eye(4 ** k))


def test_depolarizing_closed_form():
    lam = 0.3
    err = noise.depolarizing_error(lam, 1)
    rho = np.array([[0.7, 0.2 - 0.1j], [0.2 + 0.1j, 0.3]])
    out = (err.to_superop() @ rho.ravel()).reshape(2, 2)
    np.testing.assert_allclose(out, (1 - lam) * rho + lam * np.eye(2) / 2, atol=1e-15)


def test_compose_is_associative_and_ordered():
    rng = np.random.default_rng(0)
    a = noise.kraus_error(random_kraus(rng, 2, 2))
    b = noise.amplitude_damping_error(0.3)
    c = noise.pauli_error([("X", 0.2), ("I", 0.8)])
    left, right = a.compose(b).compose(c), a.compose(b.compose(c))
    np.testing.assert_allclose(left.to_superop(), right.to_superop(), atol=1e-14)
    # a then b: S_b @ S_a
    np.testing.assert_allclose(a.compose(b).to_superop(), b.to_superop() @ a.to_superop(), atol=1e-14)
    np.testing.assert_allclose(a.compose(b, front=True).to_superop(), b.compose(a).to_superop(), atol=1e-14)


def test_tensor_and_expand_put_other_on_the_low_qubit():
    x = noise.pauli_error([("X", 1.0)])
    z = noise.pauli_error([("Z", 1.0)])
    xz = noise.pauli_error([("XZ", 1.0)])  # X on qubit 1, Z on qubit 0
    np.testing.assert_allclose(x.tensor(z).to_superop(), xz.to_superop())
    np.testing.assert_allclose(z.expand(x).to_superop(), xz.to_superop())


def test_compose_with_qargs_acts_on_those_qubits():
    two = noise.depolarizing_error(0.1, 2)
    x = noise.pauli_error([("X", 1.0)])
    x_on_1 = x.tensor(noise.pauli_error([("I", 1.0)]))
    np.testing.assert_allclose(two.compose(x, qargs=[1]).to_superop(), two.compose(x_on_1).to_superop(),
                               atol=1e-14)
    with pytest.raises(ValueError, match="qargs"):
        two.compose(x, qargs=[2])


@pytest.mark.parametrize("call, match", [
    (lambda: noise.depolarizing_error(1.5, 1), r"\[0, 1.333"),
    (lambda: noise.depolarizing_error(-0.1, 1), "depolarizing parameter"),
    (lambda: noise.depolarizing_error(0.1, 0), "num_qubits"),
    (lambda: noise.pauli_error([("X", 0.5), ("I", 0.4)]), "sum to"),
    (lambda: noise.pauli_error([("X", 1.2), ("I", -0.2)]), r"\[0, 1\]"),
    (lambda: noise.pauli_error([("XQ", 1.0)]), "I, X, Y, Z"),
    (lambda: noise.pauli_error([("X", 0.5), ("XX", 0.5)]), "one length"),
    (lambda: noise.amplitude_damping_error(1.1), r"\[0, 1\]"),
    (lambda: noise.phase_amplitude_damping_error(0.6, 0.6), "at most 1"),
    (lambda: noise.thermal_relaxation_error(10, 25, 1), "2 T1"),
    (lambda: noise.thermal_relaxation_error(-1, 1, 1), "T1"),
    (lambda: noise.thermal_relaxation_error(10, 10, -1), "non-negative"),
    (lambda: noise.kraus_error([np.eye(2) * 0.9]), "trace preserving"),
    (lambda: noise.kraus_error([]), "at least one"),
    (lambda: noise.mixed_unitary_error([(np.array([[1, 1], [0, 1]]), 1.0)]), "unitary"),
    (lambda: noise.reset_error(0.7, 0.6), "at most 1"),
    (lambda: ReadoutError([[0.9, 0.2], [0.1, 0.9]]), "sum to 1"),
    (lambda: ReadoutError([[1.1, -0.1], [0, 1]]), r"\[0, 1\]"),
    (lambda: ReadoutError([[1, 0, 0], [0, 1, 0], [0, 0, 1]]), "2\\^N"),
    (lambda: QuantumError([("X", 0.5), ("Z", float("nan"))]), "finite"),
])
def test_invalid_errors_are_refused_with_the_value(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_thermal_relaxation_limits():
    assert noise.thermal_relaxation_error(np.inf, np.inf, 5).ideal()
    # T2 = T1: a mixture of I, Z and resets; T2 > T1: a Kraus channel; both trace preserving
    for t2 in (40.0, 70.0):
        s = noise.thermal_relaxation_error(50, t2, 10).to_superop()
        rho = (s @ np.array([0, 0, 0, 1.0])).reshape(2, 2)  # from |1><1|
        assert rho[0, 0] == pytest.approx(1 - np.exp(-10 / 50), abs=1e-14)
        plus = (s @ np.full(4, 0.5)).reshape(2, 2)
        assert abs(plus[0, 1]) == pytest.approx(0.5 * np.exp(-10 / t2), abs=1e-14)


def test_readout_algebra():
    a = ReadoutError([[0.9, 0.1], [0.2, 0.8]])
    b = ReadoutError([[0.95, 0.05], [0.3, 0.7]])
    np.testing.assert_allclose(a.compose(b).probabilities, a.probabilities @ b.probabilities)
    np.testing.assert_allclose(a.compose(b, front=True).probabilities, b.probabilities @ a.probabilities)
    np.testing.assert_allclose(a.tensor(b).probabilities, np.kron(a.probabilities, b.probabilities))
    np.testing.assert_allclose(a.expand(b).probabilities, np.kron(b.probabilities, a.probabilities))
    assert a.tensor(b).number_of_qubits == 2
    assert ReadoutError(np.eye(2)).ideal()
