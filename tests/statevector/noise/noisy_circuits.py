"""Random circuits and random noise models built the same way in our API and in Qiskit / Aer.

The noise-model builder takes the noise *module* (``statevector.noise`` or ``qiskit_aer.noise``) and
calls the same names on it: an Aer user's model code runs unchanged apart from the import.
"""

from __future__ import annotations

import numpy as np

from statevector import QuantumCircuit

ONE = ["h", "x", "sx", "s", "t", "y"]
ONE_PARAM = {"ry": 1, "rz": 1, "rx": 1, "u": 3}
TWO = ["cx", "cz", "swap"]
BASIS = ONE + list(ONE_PARAM) + TWO

#: Every error kind the tests cover (1-qubit kinds, then 2-qubit kinds).
KINDS_1Q = ["depolarizing", "pauli", "amplitude_damping", "phase_damping", "thermal_t2_le_t1",
            "thermal_t2_gt_t1", "kraus", "reset", "composed", "unitary"]
KINDS_2Q = ["depolarizing2", "pauli2", "tensor", "expand", "kraus2"]


def random_specs(rng: np.random.Generator, n: int, num_gates: int):
    kinds = ONE + list(ONE_PARAM) + (TWO if n >= 2 else [])
    specs = []
    for _ in range(num_gates):
        kind = kinds[int(rng.integers(len(kinds)))]
        if kind in TWO:
            q = tuple(int(v) for v in rng.choice(n, 2, replace=False))
            specs.append((kind, q, ()))
        else:
            params = tuple(rng.uniform(-np.pi, np.pi, ONE_PARAM.get(kind, 0)))
            specs.append((kind, (int(rng.integers(n)),), params))
    return specs


def build(qc, specs):
    for kind, q, params in specs:
        getattr(qc, kind)(*params, *q)
    return qc


def build_ours(n, specs) -> QuantumCircuit:
    return build(QuantumCircuit(n), specs)


def build_qiskit(n, specs):
    import qiskit

    return build(qiskit.QuantumCircuit(n), specs)


def random_kraus(rng: np.random.Generator, dim: int, rank: int) -> list[np.ndarray]:
    """``rank`` Kraus matrices from the blocks of a random isometry (so ``sum K^dagger K = I``)."""
    z = rng.standard_normal((dim * rank, dim)) + 1j * rng.standard_normal((dim * rank, dim))
    v, _ = np.linalg.qr(z)
    return [v[i * dim:(i + 1) * dim] for i in range(rank)]


def random_unitary(rng: np.random.Generator, dim: int) -> np.ndarray:
    return random_kraus(rng, dim, 1)[0]


def error_1q(mod, kind: str, rng: np.random.Generator):
    p = float(rng.uniform(0.01, 0.3))
    if kind == "depolarizing":
        return mod.depolarizing_error(p, 1)
    if kind == "pauli":
        w = rng.dirichlet(np.ones(4))
        return mod.pauli_error(list(zip("IXYZ", map(float, w))))
    if kind == "amplitude_damping":
        return mod.amplitude_damping_error(p, excited_state_population=float(rng.uniform(0, 0.3)))
    if kind == "phase_damping":
        return mod.phase_damping_error(p)
    if kind == "thermal_t2_le_t1":
        t1 = float(rng.uniform(50, 100))
        return mod.thermal_relaxation_error(t1, float(rng.uniform(10, t1)), float(rng.uniform(1, 20)),
                                            float(rng.uniform(0, 0.2)))
    if kind == "thermal_t2_gt_t1":
        t1 = float(rng.uniform(50, 100))
        return mod.thermal_relaxation_error(t1, float(rng.uniform(t1, 2 * t1)), float(rng.uniform(1, 20)))
    if kind == "kraus":
        return mod.kraus_error(random_kraus(rng, 2, int(rng.integers(2, 4))))
    if kind == "reset":
        return mod.reset_error(p, float(rng.uniform(0, 0.1)))
    if kind == "composed":
        return mod.amplitude_damping_error(p).compose(mod.depolarizing_error(p / 2, 1))
    if kind == "unitary":
        return mod.mixed_unitary_error([(random_unitary(rng, 2), p), (np.eye(2), 1 - p)])
    raise ValueError(kind)


def error_2q(mod, kind: str, rng: np.random.Generator):
    p = float(rng.uniform(0.01, 0.3))
    if kind == "depolarizing2":
        return mod.depolarizing_error(p, 2)
    if kind == "pauli2":
        labels = ["II", "XZ", "ZX", "YI", "IY"]
        w = rng.dirichlet(np.ones(len(labels)))
        return mod.pauli_error(list(zip(labels, map(float, w))))
    if kind == "tensor":
        return mod.amplitude_damping_error(p).tensor(mod.pauli_error([("X", p), ("I", 1 - p)]))
    if kind == "expand":
        return mod.phase_damping_error(p).expand(mod.pauli_error([("Y", p), ("I", 1 - p)]))
    if kind == "kraus2":
        return mod.kraus_error(random_kraus(rng, 4, 2))
    raise ValueError(kind)


def random_model(mod, seed: int, n: int, kinds_1q=KINDS_1Q, kinds_2q=KINDS_2Q):
    """A noise model with a random error of the listed kinds on every basis gate, and (sometimes) a
    local error on one qubit or pair that overrides it. Same seed, same model in either library."""
    rng = np.random.default_rng(seed)
    model = mod.NoiseModel(basis_gates=BASIS)
    for name in ONE + list(ONE_PARAM):
        kind = kinds_1q[int(rng.integers(len(kinds_1q)))]
        model.add_all_qubit_quantum_error(error_1q(mod, kind, rng), [name])
    for name in TWO:
        kind = kinds_2q[int(rng.integers(len(kinds_2q)))]
        model.add_all_qubit_quantum_error(error_2q(mod, kind, rng), [name])
    if rng.random() < 0.5:
        kind = kinds_1q[int(rng.integers(len(kinds_1q)))]
        model.add_quantum_error(error_1q(mod, kind, rng), ONE[int(rng.integers(len(ONE)))],
                                [int(rng.integers(n))], warnings=False)
    if n >= 2 and rng.random() < 0.5:
        q = [int(v) for v in rng.choice(n, 2, replace=False)]
        model.add_quantum_error(error_2q(mod, kinds_2q[int(rng.integers(len(kinds_2q)))], rng), "cx", q,
                                warnings=False)
    return model
