"""The Pauli-transfer-matrix path of noisy density matrices (statevector/ptm.py) against the plain
superoperator path, closed forms and its own fusion limits."""

import numpy as np
import pytest

from statevector import DensityMatrix, QuantumCircuit, Statevector, noise, ptm
from statevector.density import evolve_density
from statevector.noise.model import noisy_steps
from tests.statevector.noise.noisy_circuits import KINDS_1Q, KINDS_2Q, build_ours, random_model, random_specs


def _random_case(seed: int, max_qubits: int = 6):
    rng = np.random.default_rng(1000 + seed)
    n = 1 + seed % max_qubits
    k1 = KINDS_1Q[seed % len(KINDS_1Q):] + KINDS_1Q[:seed % len(KINDS_1Q)]
    k2 = KINDS_2Q[seed % len(KINDS_2Q):] + KINDS_2Q[:seed % len(KINDS_2Q)]
    qc = build_ours(n, random_specs(rng, n, int(rng.integers(5, 30))))
    return n, qc, random_model(noise, seed, n, k1, k2)


@pytest.mark.parametrize("seed", range(60))
def test_pauli_path_equals_the_superoperator_path(seed):
    n, qc, model = _random_case(seed)
    zero = DensityMatrix.from_label("0" * n)
    ref = evolve_density(zero, qc, model, method="superop").data
    np.testing.assert_allclose(evolve_density(zero, qc, model, method="pauli").data, ref, atol=1e-12)
    np.testing.assert_allclose(DensityMatrix.from_instruction(qc, model).data, ref, atol=1e-12)  # "auto"


@pytest.mark.parametrize("seed", range(12))
def test_every_fusion_limit_gives_the_same_state(seed):
    """Groups of at most 1, 2 or 3 qubits: the same channel (checks the merging and embedding)."""
    n, qc, model = _random_case(seed, 5)
    steps = noisy_steps(qc, model)
    states = []
    for limit in (1, 2, 3):
        vec = ptm.zero_state(n)  # Pauli coefficients of |0><0|
        groups = ptm.fuse_steps(steps, list(range(n)), limit)
        assert all(len(qs) <= max(limit, 2) for _, qs in groups)  # a 2-qubit gate is never split
        for mat, qs in groups:
            ptm.apply_transfer(vec, n, mat, qs)
        states.append(vec)
    np.testing.assert_allclose(states[0], states[1], atol=1e-12)
    np.testing.assert_allclose(states[2], states[1], atol=1e-12)


def test_fusion_halves_the_passes_of_a_layered_circuit():
    qc = QuantumCircuit(4)
    for q in range(4):
        qc.u(0.1 * q, 0.2, 0.3, q)
    for q in range(3):
        qc.cx(q, q + 1)
    model = noise.NoiseModel(basis_gates=["cx", "u"])
    model.add_all_qubit_quantum_error(noise.depolarizing_error(1e-3, 2), ["cx"])
    model.add_all_qubit_quantum_error(noise.depolarizing_error(1e-4, 1), ["u"])
    groups = ptm.fuse_steps(noisy_steps(qc, model), list(range(4)))
    assert [qs for _, qs in groups] == [(0, 1), (1, 2), (2, 3)]  # 7 noisy gates, 3 passes


def test_evolve_on_qargs_and_a_non_hermitian_start():
    """qargs map circuit qubits to the state's; a non-Hermitian matrix evolves its anti-Hermitian
    part too (the maps are linear), as on the plain path."""
    n, qc, model = _random_case(3, 4)
    rng = np.random.default_rng(5)
    big = n + 2
    dim = 1 << big
    start = DensityMatrix(rng.standard_normal((dim, dim)) + 1j * rng.standard_normal((dim, dim)))
    qargs = list(rng.permutation(big)[:n])
    ref = evolve_density(start, qc, model, qargs, method="superop").data
    np.testing.assert_allclose(evolve_density(start, qc, model, qargs, method="pauli").data, ref, atol=1e-11)
    np.testing.assert_allclose(start.evolve(qc, qargs=qargs, noise_model=model).data, ref, atol=1e-11)


def test_transfer_matrices_closed_forms():
    p = 0.03
    np.testing.assert_allclose(ptm.transfer_matrix(noise.depolarizing_error(p, 1).to_superop()),
                               np.diag([1, 1 - p, 1 - p, 1 - p]), atol=1e-15)
    g = 0.2  # amplitude damping: r_X, r_Y scale by sqrt(1-g), r_Z -> (1-g) r_Z + g r_I
    want = np.diag([1, np.sqrt(1 - g), np.sqrt(1 - g), 1 - g])
    want[3, 0] = g
    np.testing.assert_allclose(ptm.transfer_matrix(noise.amplitude_damping_error(g).to_superop()), want,
                               atol=1e-15)
    h = np.array([[1, 1], [1, -1]]) / np.sqrt(2)
    s = np.diag([1, 1j])
    r = ptm.unitary_transfer_matrix(np.kron(h, s))
    assert r.dtype == np.float64
    np.testing.assert_allclose(r @ r.T, np.eye(16), atol=1e-14)  # unitary channels: orthogonal PTMs
    assert set(np.round(np.abs(r).ravel(), 12)) <= {0.0, 1.0}  # Cliffords permute Paulis (with signs)


def test_pauli_method_refuses_what_it_cannot_take():
    qc = QuantumCircuit(4)
    qc.mcx([0, 1, 2], 3)  # a 4-qubit gate, kept as it is by a model without quantum errors
    with pytest.raises(ValueError, match="at most 3 qubits"):
        evolve_density(DensityMatrix.from_label("0000"), qc, None, method="pauli")
    with pytest.raises(ValueError, match="method must be one of"):
        evolve_density(DensityMatrix.from_label("0000"), qc, None, method="fast")
    # auto takes the plain path there: the statevector result
    psi = Statevector(qc).data
    np.testing.assert_allclose(evolve_density(DensityMatrix.from_label("0000"), qc).data,
                               np.outer(psi, psi.conj()), atol=1e-14)


@pytest.mark.parametrize("qubits", [(0,), (3,), (0, 1), (1, 2), (0, 3), (2, 4), (3, 4), (0, 2, 4), (1, 2, 3)])
def test_transfer_kernel_equals_a_tensordot_reference(qubits):
    """apply_transfer (blocked, digits gathered first or last) against the reshaped-tensor product."""
    n = 5
    rng = np.random.default_rng(len(qubits) * 10 + qubits[0])
    vec = rng.standard_normal(4 ** n)
    mat = rng.standard_normal((4 ** len(qubits),) * 2)
    k = len(qubits)
    t = vec.reshape((4,) * n)  # axis n-1-q carries qubit q
    axes = [n - 1 - q for q in reversed(qubits)]  # the matrix's input digits: qubits[k-1] first
    ref = np.moveaxis(np.tensordot(mat.reshape((4,) * (2 * k)), t, axes=(list(range(k, 2 * k)), axes)),
                      list(range(k)), axes).ravel()
    ptm.apply_transfer(vec, n, mat, qubits)
    np.testing.assert_allclose(vec, ref, atol=1e-12)


def test_transfer_kernel_refuses_bad_qubits_and_shapes():
    vec = np.zeros(4 ** 3)
    with pytest.raises(ValueError, match="ascending distinct qubits"):
        ptm.apply_transfer(vec, 3, np.eye(16), (2, 1))
    with pytest.raises(ValueError, match="ascending distinct qubits"):
        ptm.apply_transfer(vec, 3, np.eye(4), (3,))
    with pytest.raises(ValueError, match="must be 16 x 16"):
        ptm.apply_transfer(vec, 3, np.eye(4), (0, 1))
