"""The grouped-trajectory engine: the shared prefix is simulated once, shots split by Binomial draws,
the noise hook, and the fast path's identity with ``Statevector.sample_counts``."""

import numpy as np
import pytest

import statevector.trajectory as trajectory
from statevector import QuantumCircuit, Sampler, Statevector
from statevector.trajectory import plan, sample_clbits


def _count_runs(monkeypatch):
    calls = []
    real = trajectory.run_circuit

    def counting(circuit, psi, **kwargs):
        calls.append(len(circuit.data))
        return real(circuit, psi, **kwargs)

    monkeypatch.setattr(trajectory, "run_circuit", counting)
    return calls


def test_prefix_is_simulated_once_and_the_tail_once_per_outcome(monkeypatch):
    calls = _count_runs(monkeypatch)
    qc = QuantumCircuit(6, 1)
    for q in range(6):
        qc.ry(0.3 + q, q)
    for q in range(5):
        qc.cx(q, q + 1)
    qc.measure(0, 0)  # the only mid-circuit measurement, near the end
    qc.h(1)
    qc.measure_all()
    bits = sample_clbits(qc, 10_000, np.random.default_rng(0))
    assert bits.shape == (10_000, 7)
    assert calls == [11, 1, 1]  # prefix once; the one-gate tail for each of the two outcome groups
    # the recorded mid-circuit outcome and the final measurement of the same qubit agree in every shot
    assert np.array_equal(bits[:, 0], bits[:, 1])


def test_terminal_only_circuit_is_one_simulation(monkeypatch):
    calls = _count_runs(monkeypatch)
    qc = QuantumCircuit(4)
    qc.h(range(4))
    qc.measure_all()
    steps, terminal = plan(qc)
    assert [k for k, _ in steps] == ["run"] and len(terminal) == 4
    sample_clbits(qc, 1000, np.random.default_rng(0))
    assert calls == [4]


def test_fast_path_is_identical_to_sample_counts():
    qc = QuantumCircuit(5)
    for q in range(5):
        qc.ry(0.4 * q + 0.1, q)
    qc.cx(0, 4)
    state = Statevector(qc)
    qc.measure_all()
    for seed in (0, 1, 2):
        ours = Sampler(seed=seed).run([qc], shots=3000).result()[0].data.meas.get_counts()
        assert ours == state.sample_counts(3000, seed=seed)


def test_unmeasured_clbits_read_zero_and_circuits_without_clbits_give_no_data():
    qc = QuantumCircuit(2, 3)
    qc.x(0)
    qc.measure(0, 2)
    assert Sampler(seed=0).run([qc], shots=10).result()[0].data.c.get_counts() == {"100": 10}
    empty = QuantumCircuit(1)
    empty.h(0)
    res = Sampler(seed=0).run([empty], shots=5).result()[0]
    assert len(res.data) == 0
    with pytest.raises(ValueError, match="no register names"):
        res.join_data()


def test_conditioned_measure_and_reset_follow_their_condition():
    qc = QuantumCircuit(2, 2)
    qc.x(1)
    qc.measure(0, 0)            # reads 0
    qc.reset(1).c_if(0, 1)      # not applied
    qc.measure(1, 1).c_if(0, 0)  # applied: reads 1
    assert Sampler(seed=0).run([qc], shots=50).result()[0].data.c.get_counts() == {"10": 50}


def test_noise_hook_applies_kraus_channels_with_their_probabilities():
    p = 0.2
    kraus = [np.sqrt(1 - p) * np.eye(2), np.sqrt(p) * np.array([[0, 1], [1, 0]])]
    qc = QuantumCircuit(2, 2)
    qc.x(0)
    qc.cx(0, 1)
    qc.measure([0, 1], [0, 1])

    def channels(inst):  # a bit flip on every qubit a gate touches
        return [(kraus, (q,)) for q in inst.qubits]

    shots = 40_000
    bits = sample_clbits(qc, shots, np.random.default_rng(3), channels=channels)
    # q0 = 1 + f1 + f2 and q1 = 1 + f1 + f3 (mod 2; f1 after x, f2, f3 after cx): each reads 0 with
    # probability 2 p (1 - p), and both read 0 only when f1 = 1 and f2 = f3 = 0 or f1 = 0 and f2 = f3 = 1
    p0 = 2 * p * (1 - p)
    both = p * (1 - p) ** 2 + (1 - p) * p ** 2
    got_both = np.mean((bits[:, 0] == 0) & (bits[:, 1] == 0))
    assert abs(got_both - both) <= 4.5 * np.sqrt(both * (1 - both) / shots)
    for col, expect in ((0, p0), (1, p0)):
        got = np.mean(bits[:, col] == 0)
        assert abs(got - expect) <= 4.5 * np.sqrt(expect * (1 - expect) / shots)


def test_sampler_passes_its_channels_hook_through():
    kraus = [np.sqrt(0.7) * np.eye(2), np.sqrt(0.3) * np.array([[0, 1], [1, 0]])]
    qc = QuantumCircuit(1, 1)
    qc.x(0)
    qc.measure(0, 0)

    def flip(inst):
        return [(kraus, inst.qubits)]

    res = Sampler(seed=2, channels=flip).run([qc], shots=2000).result()[0].data.c
    direct = sample_clbits(qc, 2000, np.random.default_rng(2), channels=flip)
    assert res.get_counts() == {"0": int(np.sum(direct[:, 0] == 0)), "1": int(np.sum(direct[:, 0] == 1))}
    with pytest.raises(TypeError, match="channels must be a callable"):
        Sampler(seed=0, channels=[kraus])
