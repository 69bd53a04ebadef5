"""The peak models of statevector.peaks (probabilities, sample_counts, sample_memory, Sampler runs with
and without mid-circuit measurements, noisy trajectories, DensityMatrix) and of the classical
estimators' arrays (MonteCarlo, QuasiMonteCarlo): each covers the peak measured by the allocator and by
the kernel at two sizes, is not a loose guess, and its guard refuses before allocating."""

import tracemalloc

import numpy as np
import pytest

import statevector.memory as mem
from qfp_circuits import FPProblem
from qfp_circuits.estimators.classical import (
    QMC_OVERHEAD,
    MonteCarlo,
    QuasiMonteCarlo,
    monte_carlo_peak,
    quasi_monte_carlo_peak,
)
from statevector import DensityMatrix, QuantumCircuit, Sampler, Statevector
from statevector import peaks as pk
from statevector.noise.shots import trajectory_samples
from tests.memory_probe import CAN_MEASURE_RSS, measured_at_sizes

SETUP = """
import numpy as np
from statevector import DensityMatrix, QuantumCircuit, Sampler, Statevector
from statevector.density import evolve_density
from statevector.noise import NoiseModel, amplitude_damping_error, depolarizing_error
from statevector.noise.shots import trajectory_samples
from qfp_circuits import FPProblem
from qfp_circuits.estimators.classical import MonteCarlo, QuasiMonteCarlo
NOISE = NoiseModel()
NOISE.add_all_qubit_quantum_error(depolarizing_error(0.05, 1), ["h"])
NOISE.add_all_qubit_quantum_error(amplitude_damping_error(0.05), ["x"])
NOISE.add_all_qubit_quantum_error(depolarizing_error(0.05, 2), ["cx", "unitary"])
def measured(n, mids):  # H on every qubit, `mids` mid-circuit measurements, then all measured
    qc = QuantumCircuit(n, n)
    qc.h(range(n))
    for j in range(mids):
        qc.measure(j, j)
        qc.h(j)
    qc.measure(range(n), range(n))
    return qc
def noisy(n):  # every gate noisy; a dense 2-qubit gate with its qubits out of order
    qc = QuantumCircuit(n)
    qc.h(range(n))
    qc.x(0)
    for q in range(1, n):
        qc.cx(q - 1, q)
    qc.unitary(np.kron([[0, 1], [1, 0]], [[1, 0], [0, 1j]]), [1, 0])
    return qc
"""
MIDS, TRAJECTORY_SHOTS, COUNT_SHOTS, SAMPLER_SHOTS = 6, 64, 1 << 20, 1 << 17
#: path: (prep, measured expression, peak model, fixed allowance, slack) at size s. The slack bounds how
#: loose the model may be: (model - fixed) <= slack x the traced peak. It is 1.15 where the model is a
#: count of arrays; larger where it is a bound over cases the measurement does not reach (the counts
#: dict's slots just after it grows, ints Python does not share; trajectories' worst branch stack).
#: The sampler's model bounds both simulation paths: at 17 qubits the numpy kernels' path peaks at
#: 10.1 MB traced (model / peak 1.33) and the compiled program, which the default takes from 15 qubits
#: where it is estimated cheaper, at 9.6 MB (1.41), so its slack is 1.45.
PATHS = {
    "probabilities": ("Statevector.from_label('+' * {s})", "args.probabilities()",
                      lambda s: pk.probabilities_peak(s), mem.SMALL_BYTES, 1.15),
    "sample_counts": ("Statevector.from_label('+' * {s})", f"args.sample_counts({COUNT_SHOTS}, seed=1)",
                      lambda s: pk.sample_counts_peak(s, s, COUNT_SHOTS), mem.SMALL_BYTES, 2.0),
    "sample_memory": ("Statevector.from_label('+' * 6)", "args.sample_memory({s}, seed=1)",
                      lambda s: pk.sample_memory_peak(6, 6, s), mem.SMALL_BYTES, 1.3),
    "sampler": ("measured({s}, 0)", f"Sampler(seed=1).run([args], shots={SAMPLER_SHOTS}).result()",
                lambda s: pk.sampler_peak(s, s, SAMPLER_SHOTS, 0), pk.STATE_OVERHEAD, 1.45),
    "sampler_mid": (f"measured({{s}}, {MIDS})", "Sampler(seed=1).run([args], shots=1024).result()",
                    lambda s: pk.sampler_peak(s, s, 1024, MIDS), pk.STATE_OVERHEAD, 1.15),
    "trajectories": ("noisy({s})", f"trajectory_samples(args, NOISE, shots={TRAJECTORY_SHOTS}, seed=1)",
                     None, pk.STATE_OVERHEAD, 2.0),
    "trajectory_shots": ("noisy(3)", "trajectory_samples(args, None, shots={s}, seed=1)",
                         lambda s: pk.trajectories_peak(3, s, 0), pk.STATE_OVERHEAD, 1.15),
    "density": ("noisy({s})", "DensityMatrix.from_instruction(args, noise_model=NOISE)",
                lambda s: mem.amplitude_bytes(2 * s, pk.DENSITY_PAULI_COPIES) + pk.DENSITY_OVERHEAD,
                pk.DENSITY_OVERHEAD, 1.15),
    "density_evolve": ("(DensityMatrix.from_label('0' * {s}), noisy({s}))",
                       "args[0].evolve(args[1], noise_model=NOISE)",
                       lambda s: mem.amplitude_bytes(2 * s, pk.DENSITY_PAULI_COPIES) + pk.DENSITY_OVERHEAD,
                       pk.DENSITY_OVERHEAD, 1.15),
    "density_superop": ("(DensityMatrix.from_label('0' * {s}), noisy({s}))",
                        "evolve_density(args[0], args[1], NOISE, method='superop')",
                        lambda s: mem.amplitude_bytes(2 * s, pk.DENSITY_PEAK_COPIES) + pk.DENSITY_OVERHEAD,
                        pk.DENSITY_OVERHEAD, 1.15),
    "monte_carlo": ("FPProblem('x**2', 0.3, (-3, 3), 7)", "MonteCarlo({s}).estimate(args, 1)",
                    lambda s: monte_carlo_peak(s), mem.SMALL_BYTES, 1.15),
    "quasi_monte_carlo": ("FPProblem('x1**2 + x2**2', 0.3, (-3, 3), 5, 2)",
                          "QuasiMonteCarlo({s}).estimate(args, 1)",
                          lambda s: quasi_monte_carlo_peak(s, 2), QMC_OVERHEAD, 1.35),
}
#: Two sizes per path: qubits, shots (sample_memory, trajectory_shots) or samples (the estimators).
SIZES = {"small": {"probabilities": 17, "sample_counts": 14, "sample_memory": 1 << 16, "sampler": 14,
                   "sampler_mid": 14, "trajectories": 12, "trajectory_shots": 1 << 18, "density": 8,
                   "density_evolve": 8, "density_superop": 8,
                   "monte_carlo": 1 << 18, "quasi_monte_carlo": 1 << 16},
         "large": {"probabilities": 20, "sample_counts": 17, "sample_memory": 1 << 18, "sampler": 17,
                   "sampler_mid": 17, "trajectories": 14, "trajectory_shots": 1 << 20, "density": 9,
                   "density_evolve": 9, "density_superop": 9,
                   "monte_carlo": 1 << 20, "quasi_monte_carlo": 1 << 18}}


def _cases(sizes):
    return {path: (PATHS[path][0].format(s=s), PATHS[path][1].format(s=s)) for path, s in sizes.items()}


def _trajectory_model(n):
    from statevector.noise.shots import trajectory_branch_copies

    return pk.trajectories_peak(n, TRAJECTORY_SHOTS, trajectory_branch_copies(_noisy(n), _noise()))


def _noise():
    ns = {}
    exec(SETUP, ns)
    return ns["NOISE"]


def _noisy(n):
    ns = {}
    exec(SETUP, ns)
    return ns["noisy"](n)


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.skipif(not CAN_MEASURE_RSS, reason="needs Linux's /proc/self/clear_refs")
def test_sampling_peak_models_cover_the_measured_peaks():
    """At both sizes, measured in one interpreter per measurement (the sizes in turn)."""
    for size, path, s, traced, rss in measured_at_sizes(SETUP, SIZES, _cases):
        _, _, model_of, fixed, slack = PATHS[path]
        model = _trajectory_model(s) if path == "trajectories" else model_of(s)
        assert traced <= model and rss <= model, (size, path, s, traced, rss, model)
        assert model - fixed <= slack * traced, (size, path, s, traced, model)


def _tiny_limit(monkeypatch, nbytes=2 << 20):
    monkeypatch.setattr(mem, "memory_limit", lambda proc="/proc": mem.MemoryLimit(nbytes, "test limit"))


def _refused_without_allocating(call, match):
    tracemalloc.start()
    try:
        with pytest.raises(MemoryError, match=match):
            call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 256 << 10, f"{peak} bytes allocated before the refusal"


def test_each_guard_refuses_before_allocating(monkeypatch):
    state = Statevector.from_label("+" * 16)  # 1 MiB: built before the limit shrinks
    qc = QuantumCircuit(4, 4)
    qc.h(range(4))
    qc.measure(range(4), range(4))
    problem = FPProblem("x**2", 0.3, (-3, 3), 7)
    _tiny_limit(monkeypatch, 3 << 19)  # 1.5 MiB: the state's probabilities (1 MiB + 1 MiB) do not fit
    _refused_without_allocating(lambda: state.probabilities(), r"probabilities\(\) of a 16-qubit state")
    _refused_without_allocating(lambda: state.sample_counts(10, seed=1), "probabilities")
    _tiny_limit(monkeypatch, 3 << 20)  # probabilities fit, the per-shot strings do not
    _refused_without_allocating(lambda: Statevector.from_label("+").sample_memory(1 << 20, seed=1),
                                "sample_memory of 1,048,576 shots of a 1-qubit state")
    _refused_without_allocating(lambda: Sampler(seed=1).run([qc], shots=1 << 20),
                                "sampling 1,048,576 shots of a 4-qubit circuit")
    unmeasured = QuantumCircuit(4)
    unmeasured.h(range(4))
    _refused_without_allocating(lambda: trajectory_samples(unmeasured, None, shots=1 << 20, seed=1),
                                "noisy trajectories of 1,048,576 shots")
    _refused_without_allocating(lambda: DensityMatrix.from_instruction(QuantumCircuit(10)),
                                "10-qubit density matrix")
    _refused_without_allocating(lambda: MonteCarlo(1 << 20).estimate(problem, 1), r"MonteCarlo\(1,048,576\)")
    _refused_without_allocating(lambda: QuasiMonteCarlo(1 << 20).estimate(problem, 1), "QuasiMonteCarlo")


def test_the_branch_stack_counts_every_mid_circuit_measurement_and_kraus_operator():
    from statevector.trajectory import branch_copies, plan

    qc = QuantumCircuit(2, 2)
    qc.h(0)
    qc.measure(0, 0)
    qc.reset(1)
    qc.h(1)
    qc.measure(1, 1)  # terminal: sampled from the final state, no branch
    assert branch_copies(plan(qc)[0]) == 2
    damp = [np.array([[1, 0], [0, 0.5]]), np.array([[0, np.sqrt(0.75)], [0, 0]])]
    steps, _ = plan(qc, channels=lambda inst: [(damp, inst.qubits)])
    assert branch_copies(steps) == 2 + 2 * 2 * 2  # two gates (h, h), each followed by a 2-operator channel
    # the model's stack term never exceeds the shots: each pending branch holds at least one
    assert pk.sampler_peak(20, 2, 1, 1000) == pk.sampler_peak(20, 2, 1, 1)
