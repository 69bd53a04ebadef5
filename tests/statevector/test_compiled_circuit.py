"""The compiled whole-circuit path (statevector/lowering.py, statevector/compiled_circuit.py) against
the numpy kernels (``run_circuit(compiled=False)``) and the dense reference (``method="dense"``): random
circuits of every gate kind, controls anywhere, sub-circuits, fused circuits, a qubit mapping into a
larger state; the parameter-sweep path against binding set by set; the explicit fallbacks and the
switches."""

import numpy as np
import pytest

from statevector import Estimator, Parameter, ParameterVector, QuantumCircuit, SparsePauliOp, lowering
from statevector import compiled_circuit as cc
from statevector.binding import BindingPlan
from statevector.kernels import compiled as kernels
from statevector.pauli import label_masks, pauli_expectations_rows
from statevector.simulate import run_circuit
from statevector.sweep import compiled_sweep, sweep_states
from tests.statevector.random_circuits import ALL_KINDS, random_circuit, random_state
from tests.statevector.random_parameterized import build_ours as build_parameterized
from tests.statevector.random_parameterized import random_parameterized_specs

pytest.importorskip("numba")


def run(qc, psi, **kw):
    return run_circuit(qc, psi.copy(), **kw)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 7])
@pytest.mark.parametrize("seed", range(4))
def test_random_circuits_of_every_kind_match_the_numpy_and_dense_paths(n, seed):
    rng = np.random.default_rng(100 * n + seed)
    qc = random_circuit(rng, n, 60, max_unitary_qubits=min(n, 4))
    assert lowering.lower(qc.data, n) is not None, lowering.refusal()
    psi = random_state(rng, n)
    got = run(qc, psi, compiled=True)
    np.testing.assert_allclose(got, run(qc, psi, compiled=False), atol=1e-10)
    np.testing.assert_allclose(got, run(qc, psi, method="dense"), atol=1e-10)


@pytest.mark.parametrize("kind", ALL_KINDS)
def test_each_gate_kind_alone_on_a_random_state(kind):
    rng = np.random.default_rng(sorted(ALL_KINDS).index(kind))
    n = 6
    qc = random_circuit(rng, n, 25, kinds=(kind,), max_unitary_qubits=5)
    psi = random_state(rng, n)
    np.testing.assert_allclose(run(qc, psi, compiled=True), run(qc, psi, method="dense"), atol=1e-10)


def test_controls_below_and_above_targets_and_every_ctrl_state():
    rng = np.random.default_rng(7)
    n = 5
    u = np.linalg.qr(rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4)))[0]
    qc = QuantumCircuit(n)
    for state in range(4):
        qc.mcx([0, 4], 2, ctrl_state=state)          # controls on both sides of the target
        qc.append(_controlled_unitary(u, state), [3, 0, 1, 4])
        qc.cswap(1, 0, 4)
        qc.ucry([0.1, -0.7, 1.2, 2.0], [0, 4], 2)     # multiplexer controls below and above
        qc.mcp(0.4, [0, 1, 4], 3)
    psi = random_state(rng, n)
    np.testing.assert_allclose(run(qc, psi, compiled=True), run(qc, psi, method="dense"), atol=1e-10)


def _controlled_unitary(u, state):
    from statevector.gates import UnitaryGate
    return UnitaryGate(u).control(2, ctrl_state=state)


def test_sub_circuits_controlled_and_nested_are_inlined():
    rng = np.random.default_rng(3)
    inner = random_circuit(rng, 3, 15, max_unitary_qubits=2)
    mid = QuantumCircuit(4)
    mid.h(3)
    mid.append(inner.to_gate(), [3, 1, 0])
    mid.append(inner.to_gate().control(1, ctrl_state=0), [2, 0, 1, 3])
    qc = QuantumCircuit(6)
    qc.append(mid.to_gate(), [5, 0, 2, 4])
    qc.append(mid.to_gate().control(2), [1, 3, 0, 2, 4, 5])
    qc.barrier()
    psi = random_state(rng, 6)
    np.testing.assert_allclose(run(qc, psi, compiled=True), run(qc, psi, method="dense"), atol=1e-10)


def test_qubit_mapping_into_a_larger_state():
    rng = np.random.default_rng(5)
    qc = random_circuit(rng, 4, 40, max_unitary_qubits=3)
    psi = random_state(rng, 7)
    mapping = [6, 2, 0, 5]
    np.testing.assert_allclose(run(qc, psi, qubits=mapping, compiled=True),
                               run(qc, psi, qubits=mapping, compiled=False), atol=1e-10)


def test_fused_circuits_lower_and_match():
    rng = np.random.default_rng(11)
    qc = random_circuit(rng, 8, 200, max_unitary_qubits=2)
    psi = random_state(rng, 8)
    fused = run(qc, psi, compiled=True, fusion=True)
    np.testing.assert_allclose(fused, run(qc, psi, compiled=False, fusion=False), atol=1e-10)
    np.testing.assert_allclose(run(qc, psi, compiled=True, fusion=False), fused, atol=1e-10)


def test_the_default_uses_the_compiled_path_up_to_the_threshold(monkeypatch):
    import statevector.simulate as sim

    # above the threshold run_circuit chooses per circuit (tests/statevector/test_plan_cache.py); off here
    monkeypatch.setattr(sim, "COMPILED_MAX_QUBITS", cc.MAX_QUBITS)
    calls = []
    real = cc.run_program
    monkeypatch.setattr(cc, "run_program", lambda prog, psi: calls.append(prog.num_qubits) or real(prog, psi))
    rng = np.random.default_rng(2)
    for n in (3, cc.MAX_QUBITS, cc.MAX_QUBITS + 1):
        qc = random_circuit(rng, n, 5, kinds=("h", "cx", "ry"))
        psi = np.zeros(1 << n, complex)
        psi[0] = 1
        run_circuit(qc, psi)
    assert calls == [3, cc.MAX_QUBITS]


def test_the_default_fusion_decision_on_the_compiled_path(monkeypatch):
    assert not any(cc.fusion_pays(n) for n in range(1, cc.MAX_QUBITS + 1))
    fused = []
    real = lowering.fuse
    monkeypatch.setattr(lowering, "fuse", lambda *a, **k: fused.append(1) or real(*a, **k))
    qc = random_circuit(np.random.default_rng(1), 6, 50, kinds=("h", "cx", "ry"))
    run_circuit(qc, np.eye(1, 64, dtype=complex).ravel())
    assert not fused
    run_circuit(qc, np.eye(1, 64, dtype=complex).ravel(), fusion=True)
    assert fused


def test_the_cache_follows_changes_to_the_circuit():
    qc = QuantumCircuit(2)
    qc.h(0)
    psi = np.zeros(4, complex)
    psi[0] = 1
    np.testing.assert_allclose(run(qc, psi), [2 ** -0.5, 2 ** -0.5, 0, 0], atol=1e-12)
    qc.cx(0, 1)
    np.testing.assert_allclose(run(qc, psi), [2 ** -0.5, 0, 0, 2 ** -0.5], atol=1e-12)
    qc.data[0] = qc.data[1]
    np.testing.assert_allclose(run(qc, psi), [1, 0, 0, 0], atol=1e-12)


# ---- the explicit fallback -----------------------------------------------------------------------------
def _with_power():
    sub = QuantumCircuit(2)
    sub.h(0)
    sub.cx(0, 1)
    sub.rz(0.3, 1)
    qc = QuantumCircuit(3)
    qc.x(2)
    qc.append(sub.to_gate().power(3).control(1), [2, 0, 1])
    return qc


def test_what_does_not_lower_falls_back_to_the_numpy_path():
    qc = _with_power()
    assert lowering.lower(qc.data, 3) is None and "PowerGate" in lowering.refusal()
    psi = np.zeros(8, complex)
    psi[0] = 1
    np.testing.assert_allclose(run(qc, psi), run(qc, psi, method="dense"), atol=1e-10)
    with pytest.raises(ValueError, match="does not lower.*PowerGate"):
        run(qc, psi, compiled=True)


def test_refusals_are_named():
    rng = np.random.default_rng(0)
    big = QuantumCircuit(8)
    big.unitary(np.linalg.qr(rng.standard_normal((128, 128)))[0], list(range(7)))
    assert lowering.lower(big.data, 8) is None and "dense gate on 7 qubits" in lowering.refusal()
    meas = QuantumCircuit(2, 1)
    meas.h(0)
    meas.measure(0, 0)
    assert lowering.lower(meas.data, 2) is None and "measure" in lowering.refusal()
    theta = Parameter("theta")
    free = QuantumCircuit(1)
    free.ry(theta, 0)
    assert lowering.lower(free.data, 1) is None and "unbound" in lowering.refusal()
    with pytest.raises(ValueError, match="compiled must be True, False or None"):
        run_circuit(QuantumCircuit(1), np.ones(2, complex), compiled="yes")
    with pytest.raises(ValueError, match="'fast' method only"):
        run_circuit(QuantumCircuit(1), np.ones(2, complex), method="gates", compiled=True)
    with pytest.raises(ValueError, match="complex64"):
        run_circuit(QuantumCircuit(1), np.ones(2, np.complex64), compiled=True)


def test_turned_off_with_the_kernels(monkeypatch):
    monkeypatch.setattr(kernels, "ENABLED", False)
    assert not cc.available()
    qc = random_circuit(np.random.default_rng(4), 4, 30)
    psi = random_state(np.random.default_rng(4), 4)
    np.testing.assert_allclose(run(qc, psi), run(qc, psi, method="dense"), atol=1e-10)
    with pytest.raises(ValueError, match="compiled=True needs numba"):
        run(qc, psi, compiled=True)


# ---- sweeps --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(4))
def test_compiled_sweep_matches_binding_set_by_set(seed):
    rng = np.random.default_rng(seed)
    n, npar = 4, 3
    P = ParameterVector("p", npar)
    specs = random_parameterized_specs(rng, n, 40, npar)
    qc = build_parameterized(n, specs, P)
    values = rng.uniform(-1, 1, (9, npar))
    plan = BindingPlan(qc)
    got = np.concatenate([s for _, s in sweep_states(plan, values, compiled=True, batch_bytes=16 << n * 3)])
    for row, state in zip(values, got):
        bound = qc.assign_parameters(row)
        psi = np.zeros(1 << n, complex)
        psi[0] = 1
        np.testing.assert_allclose(state, run_circuit(bound, psi, method="dense"), atol=1e-10)
    op = SparsePauliOp(["XYZI", "ZZII", "IIIX", "YIYI", "IIII"])
    xm, zm, ny = label_masks(op)
    prog, chunks = compiled_sweep(plan, values, compiled=True, batch_bytes=(16 << n) * 4)
    terms = np.concatenate([cc.sweep_pauli_terms(prog, mats, xm, zm) for _, mats in chunks]) * 1j ** ny
    np.testing.assert_allclose(terms, pauli_expectations_rows(got, op), atol=1e-10)
    assert compiled_sweep(plan, values, compiled=False) is None


def test_estimator_values_with_the_compiled_sweep_on_and_off(monkeypatch):
    n = 5
    p = ParameterVector("t", 2 * n)
    qc = QuantumCircuit(n)
    for q in range(n):
        qc.ry(p[q], q)
        qc.rx(p[n + q] * 0.5, (q + 1) % n)
    for q in range(n - 1):
        qc.cx(q, q + 1)
    qc.crz(p[0] + p[1], 0, 4)
    qc.u(p[2], p[3], p[4], 2)
    obs = SparsePauliOp(["ZZIII", "IIXIY", "XXXXX"], [1.0, 0.5, -0.25])
    values = np.random.default_rng(0).uniform(-np.pi, np.pi, (7, 2 * n))
    on = Estimator(compiled=True).run([(qc, obs, values)]).result()[0].data.evs
    off = Estimator(compiled=False).run([(qc, obs, values)]).result()[0].data.evs
    np.testing.assert_allclose(on, off, atol=1e-10)
    monkeypatch.setattr(cc, "MAX_QUBITS", 0)  # the default above the threshold: the numpy kernels
    np.testing.assert_allclose(Estimator().run([(qc, obs, values)]).result()[0].data.evs, on, atol=1e-10)
    with pytest.raises(ValueError, match="compiled must be True, False or None, got 'on'"):
        Estimator(compiled="on")


def test_a_sweep_that_does_not_lower_falls_back():
    theta = Parameter("theta")
    sub = QuantumCircuit(2)
    sub.ry(theta, 0)
    sub.cx(0, 1)
    qc = QuantumCircuit(2)
    qc.append(sub.to_gate(), [0, 1])  # a parameterised sub-circuit: no slot for it
    values = np.array([[0.1], [0.7]])
    states = np.concatenate([s for _, s in sweep_states(BindingPlan(qc), values)])
    for row, state in zip(values, states):
        psi = np.zeros(4, complex)
        psi[0] = 1
        np.testing.assert_allclose(state, run_circuit(qc.assign_parameters(row), psi, method="dense"),
                                   atol=1e-12)
    with pytest.raises(ValueError, match="swept circuit does not lower"):
        list(sweep_states(BindingPlan(qc), values, compiled=True))


def test_the_prefix_of_a_state_zero_above_it():
    """From a state zero beyond its first 2^3 amplitudes, gates on the low qubits run on that prefix
    until a gate (or a control) reaches higher; the result is the full run's."""
    rng = np.random.default_rng(9)
    n = 7
    psi = np.zeros(1 << n, complex)
    psi[:8] = random_state(rng, 3)
    qc = QuantumCircuit(n)
    qc.h(0)
    qc.cx(1, 2)
    qc.ry(0.4, 3)
    qc.cx(5, 0)        # a control above the prefix
    qc.mcx([0, 1], 6, ctrl_state=1)
    for q in range(n - 1):
        qc.cry(0.3 * q, q, q + 1)
    np.testing.assert_allclose(run(qc, psi, compiled=True), run(qc, psi, method="dense"), atol=1e-12)
    ghz = QuantumCircuit(n)
    ghz.h(0)
    for q in range(n - 1):
        ghz.cx(q, q + 1)
    zero = np.zeros(1 << n, complex)
    zero[0] = 1
    out = run(ghz, zero, compiled=True)
    assert abs(out[0] - 2 ** -0.5) < 1e-12 and abs(out[-1] - 2 ** -0.5) < 1e-12


def _structured_gates(rng, n, count):
    """Controlled 1-qubit gates with controls below the target (the lowest control anywhere from qubit
    0 up), swaps and k-qubit diagonals under controls, and diagonal factors of exactly 1 (cz, cp, t, z,
    a diagonal with ones): the loops that visit control-satisfied runs and skip factors of one."""
    from statevector.gates import DiagonalGate

    qc = QuantumCircuit(n)
    for _ in range(count):
        kind = rng.integers(7)
        qs = [int(q) for q in rng.permutation(n)[:4]]
        if kind == 0:
            qc.mcx(qs[1:3], qs[0], ctrl_state=int(rng.integers(4)))
        elif kind == 1:
            qc.cz(qs[0], qs[1])
        elif kind == 2:
            qc.cp(float(rng.uniform(-3, 3)), qs[0], qs[1])
        elif kind == 3:
            qc.crx(float(rng.uniform(-3, 3)), qs[0], qs[1])
        elif kind == 4:
            qc.cswap(qs[0], qs[1], qs[2])
            qc.swap(qs[2], qs[3])
        elif kind == 5:
            d = np.exp(1j * rng.uniform(-3, 3, 8))
            d[rng.integers(8)] = 1.0
            qc.append(DiagonalGate(d), qs[:3])
            qc.append(DiagonalGate(d[:4]).control(1, ctrl_state=int(rng.integers(2))), qs[:3])
        else:
            q = qs[0]
            qc.h(q)
            qc.t(q)
            qc.z(qs[1])
            qc.x(qs[2])
    return qc


@pytest.mark.parametrize("seed", range(3))
def test_control_satisfied_runs_and_factors_of_one_match_the_numpy_and_dense_paths(seed):
    rng = np.random.default_rng(40 + seed)
    n = 9
    qc = _structured_gates(rng, n, 80)
    psi = random_state(rng, n)
    got = run(qc, psi, compiled=True, fusion=False)
    np.testing.assert_allclose(got, run(qc, psi, compiled=False, fusion=False), atol=1e-10)
    np.testing.assert_allclose(got, run(qc, psi, method="dense"), atol=1e-10)
    zero = np.zeros(1 << n, dtype=complex)
    zero[0] = 1  # the prefix: the runs on the first 2^low amplitudes while the state is zero above them
    np.testing.assert_allclose(run(qc, zero, compiled=True, fusion=False),
                               run(qc, zero, compiled=False, fusion=False), atol=1e-10)


def test_light_fusion_lowers_and_matches():
    rng = np.random.default_rng(12)
    n = 8
    qc = _structured_gates(rng, n, 60)
    qc.compose(random_circuit(rng, n, 100, max_unitary_qubits=2), inplace=True)
    psi = random_state(rng, n)
    prog = lowering.program_for(qc, n, None, True, 1)
    assert prog is not None and prog.num_gates < len(list(qc.data))  # something merged
    light = cc.run_program(prog, psi.copy())
    np.testing.assert_allclose(light, run(qc, psi, compiled=False, fusion=False), atol=1e-10)


# ---- the program on several threads: chunks of the state ------------------------------------------------
def _threaded(monkeypatch, chunk_bits):
    """The threaded split on small states (from 1 qubit on, the top ``chunk_bits`` qubits fixed per
    chunk), and a record of the threads of each run that went through them."""
    monkeypatch.setattr(cc, "THREADS_MIN_QUBITS", 1)
    monkeypatch.setattr(cc, "CHUNK_BITS", chunk_bits)
    chunked: list = []
    real = cc._chunks
    monkeypatch.setattr(cc, "_chunks", lambda *a: chunked.append(a[-1]) or real(*a))
    return chunked


@pytest.mark.parametrize("chunk_bits", [1, 2, 3])
@pytest.mark.parametrize("n", [4, 6, 8])
def test_two_threads_over_chunks_match_the_numpy_path_and_one_thread(monkeypatch, n, chunk_bits):
    """Random circuits of every kind (controls above and below the chunk, diagonals on its fixed qubits,
    gates on them, which run on the whole state): the state from two threads is the numpy path's and,
    bit for bit, the one-thread program's; from |0...0> too (the first chunk alone while the rest is
    zero)."""
    from statevector.threads import max_parallel_threads

    chunked = _threaded(monkeypatch, chunk_bits)
    rng = np.random.default_rng(500 + 10 * n + chunk_bits)
    for _ in range(3):
        qc = random_circuit(rng, n, 80, max_unitary_qubits=min(n - chunk_bits, 4))
        qc.compose(_structured_gates(rng, n, 30), inplace=True)
        zero = np.zeros(1 << n, dtype=complex)
        zero[0] = 1
        for psi in (random_state(rng, n), zero):
            reference = run(qc, psi, compiled=False, fusion=False)
            with max_parallel_threads(1):
                one = run(qc, psi, compiled=True, fusion=False)
            with max_parallel_threads(2):
                two = run(qc, psi, compiled=True, fusion=False)
            np.testing.assert_allclose(two, reference, atol=1e-10)
            np.testing.assert_array_equal(two, one)
    assert chunked and set(chunked) == {2}  # the chunks ran, on two threads


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("cache_bits", [2, 3, 5])
def test_cache_blocked_runs_match_the_numpy_path_and_the_whole_state_loop(monkeypatch, cache_bits, threads):
    """Runs of gates below ``CACHE_BITS`` qubits go chunk by chunk of 2^CACHE_BITS amplitudes (each chunk
    through the whole run): the state is the numpy path's and, bit for bit, the program's over the whole
    state, from a random state and from |0...0> (only the chunks below the prefix run)."""
    from statevector.threads import max_parallel_threads

    n = 8
    rng = np.random.default_rng(900 + 10 * cache_bits + threads)
    circuits = []
    for _ in range(3):
        qc = random_circuit(rng, n, 80, max_unitary_qubits=3)
        qc.compose(_structured_gates(rng, n, 30), inplace=True)
        circuits.append(qc)
    zero = np.zeros(1 << n, dtype=complex)
    zero[0] = 1
    states = [random_state(rng, n), zero]
    with max_parallel_threads(1):  # the whole-state loop: below CACHE_MIN_QUBITS, one thread
        whole = [[run(qc, psi, compiled=True, fusion=False) for psi in states] for qc in circuits]
    blocked: list = []
    real = cc._kernels()[4]
    monkeypatch.setattr(cc, "CACHE_MIN_QUBITS", 1)
    monkeypatch.setattr(cc, "CACHE_BITS", cache_bits)
    monkeypatch.setattr(cc, "THREADS_MIN_QUBITS", 1)
    kernels = cc._kernels()
    monkeypatch.setattr(cc, "_kernels", lambda: (*kernels[:4], lambda *a: blocked.append(a[-3]) or real(*a)))
    for qc, expect in zip(circuits, whole):
        for psi, one in zip(states, expect):
            with max_parallel_threads(threads):
                out = run(qc, psi, compiled=True, fusion=False)
            np.testing.assert_allclose(out, run(qc, psi, compiled=False, fusion=False), atol=1e-10)
            np.testing.assert_array_equal(out, one)
    assert cache_bits in blocked  # runs went chunk by chunk of 2^cache_bits


def test_the_default_split_starts_at_20_qubits(monkeypatch):
    """Without patched thresholds a 20-qubit program splits over two threads (its cache-blocked chunks),
    bit for bit the one-thread state; 19 qubits stay on the calling thread."""
    from statevector.threads import max_parallel_threads

    assert cc.THREADS_MIN_QUBITS == 20
    chunked: list = []
    real = cc._chunks
    monkeypatch.setattr(cc, "_chunks", lambda *a: chunked.append(a[-1]) or real(*a))
    rng = np.random.default_rng(2020)
    for n, splits in ((19, False), (20, True)):
        qc = random_circuit(rng, n, 40, max_unitary_qubits=2)
        psi = random_state(rng, n)
        prog = lowering.lower(qc.data, n)
        with max_parallel_threads(1):
            one = cc.run_program(prog, psi.copy())
        chunked.clear()
        with max_parallel_threads(2):
            two = cc.run_program(prog, psi.copy())
        np.testing.assert_array_equal(two, one)
        assert bool(chunked) is splits and set(chunked) <= {2}


def test_one_thread_never_splits_the_state(monkeypatch):
    from statevector.threads import max_parallel_threads

    chunked = _threaded(monkeypatch, 2)
    rng = np.random.default_rng(3)
    qc = random_circuit(rng, 6, 60, max_unitary_qubits=3)
    with max_parallel_threads(1):
        run(qc, random_state(rng, 6), compiled=True)
    assert chunked == []
    with max_parallel_threads(2):
        run(qc, random_state(rng, 6), compiled=True)
    assert chunked


def test_segments_break_at_gates_on_the_fixed_qubits_only():
    n = 5
    qc = QuantumCircuit(n)
    qc.h(0)
    qc.cx(4, 1)           # a control on a fixed qubit: stays in the chunks
    qc.cp(0.3, 0, 4)      # a diagonal on a fixed qubit: stays
    qc.rz(0.2, 4)
    qc.h(4)               # a target on a fixed qubit: the whole state
    qc.cx(0, 4)
    qc.swap(1, 2)
    prog = lowering.lower(qc.data, n)
    assert cc.segments(prog, (n - 1, n)) == [(0, 4, n - 1), (4, 6, n), (6, 7, n - 1)]
    assert cc.segments(prog, (n,)) == [(0, 7, n)]
    # three levels: each run gets the least level above its targets (the swap on qubit 2 needs 2 < bits)
    assert cc.segments(prog, (2, n - 1, n)) == [(0, 4, 2), (4, 6, n), (6, 7, n - 1)]


def test_the_prefix_runs_the_first_chunk_alone(monkeypatch):
    """From |0...0>, while the gates stay below the fixed qubits the first chunk runs alone (the others
    are zero and stay zero): GHZ reaches the top qubit last."""
    from statevector.threads import max_parallel_threads

    chunked = _threaded(monkeypatch, 2)
    n = 8
    ghz = QuantumCircuit(n)
    ghz.h(0)
    for q in range(n - 1):
        ghz.cx(q, q + 1)
    zero = np.zeros(1 << n, dtype=complex)
    zero[0] = 1
    with max_parallel_threads(2):
        out = run(ghz, zero, compiled=True, fusion=False)
    assert chunked == []  # the first chunk, then the two gates on the fixed qubits on the whole state
    expected = np.zeros(1 << n, dtype=complex)
    expected[[0, -1]] = 2 ** -0.5
    np.testing.assert_allclose(out, expected, atol=1e-12)
