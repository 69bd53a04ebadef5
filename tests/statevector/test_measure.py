"""Classical bits in circuits: measure, reset, conditions, and what unitary-only code does with them."""

import numpy as np
import pytest

from statevector import (
    ClassicalRegister,
    NonUnitaryError,
    Operator,
    QuantumCircuit,
    QuantumRegister,
    Sampler,
    Statevector,
)


def test_qiskit_style_constructors_and_registers():
    qc = QuantumCircuit(3, 2)
    assert (qc.num_qubits, qc.num_clbits) == (3, 2)
    assert [r.name for r in qc.qregs] == ["q"] and [r.name for r in qc.cregs] == ["c"]
    a, b = ClassicalRegister(2, "a"), ClassicalRegister(1, "b")
    qc = QuantumCircuit(QuantumRegister(2, "x"), a, b)
    assert qc.num_clbits == 3 and qc.find_bit(b[0]) == 2 and qc.clbits[1] == a[1]
    with pytest.raises(ValueError, match="at most two"):
        QuantumCircuit(1, 1, 1)
    with pytest.raises(ValueError, match="already has a register"):
        QuantumCircuit(QuantumRegister(1, "a"), ClassicalRegister(1, "a"))
    with pytest.raises(IndexError, match="clbit index 2"):
        QuantumCircuit(1, 2).measure(0, 2)
    with pytest.raises(ValueError, match="as many clbits as qubits"):
        QuantumCircuit(2, 2).measure([0, 1], [0])


def test_instruction_kinds_tell_unitary_from_the_rest():
    qc = QuantumCircuit(2, 1)
    qc.h(0)
    qc.barrier()
    qc.measure(0, 0)
    qc.reset(1)
    qc.x(1).c_if(0, 1)
    assert [i.kind for i in qc.data] == ["gate", "barrier", "measure", "reset", "gate"]
    assert [i.is_unitary for i in qc.data] == [True, False, False, False, False]
    assert qc.data[4].condition == ((0,), 1)
    assert not qc.is_unitary()
    assert qc.count_ops() == {"barrier": 1, "h": 1, "measure": 1, "reset": 1, "x": 1}


def test_depth_counts_clbit_wires_as_qiskit():
    qiskit = pytest.importorskip("qiskit")
    ours, theirs = QuantumCircuit(2, 2), qiskit.QuantumCircuit(2, 2)
    for qc in (ours, theirs):
        qc.h(0)
        qc.measure(0, 0)
        qc.measure(1, 0)  # same clbit: serialised through it
        qc.h(1)
        qc.measure(1, 1)
    assert ours.depth() == theirs.depth() == 5


def test_if_test_and_c_if_condition_on_registers():
    qc = QuantumCircuit(QuantumRegister(2, "q"), ClassicalRegister(2, "c"))
    with qc.if_test((qc.cregs[0], 2)):
        qc.x(0)
        qc.cx(0, 1)
    assert [i.condition for i in qc.data] == [((0, 1), 2)] * 2
    qc.h(0)
    assert qc.data[-1].condition is None
    with pytest.raises(ValueError, match="condition value 4"):
        qc.x(0).c_if(qc.cregs[0], 4)


def test_unitary_only_operations_refuse_measurements():
    qc = QuantumCircuit(1, 1)
    qc.h(0)
    qc.measure(0, 0)
    for action, what in [(qc.inverse, "inverse"), (qc.to_gate, "to_gate"), (lambda: Operator(qc), "Operator"),
                         (lambda: Statevector(qc), "from_instruction")]:
        with pytest.raises(NonUnitaryError, match=what) as info:
            action()
        assert "remove_final_measurements" in str(info.value) and "Sampler" in str(info.value)
    cond = QuantumCircuit(1, 1)
    cond.x(0).c_if(0, 1)
    with pytest.raises(NonUnitaryError, match="conditioned"):
        Statevector(cond)


def test_remove_final_measurements_as_qiskit():
    qiskit = pytest.importorskip("qiskit")
    ours, theirs = QuantumCircuit(2), qiskit.QuantumCircuit(2)
    for qc in (ours, theirs):
        qc.h(0)
        qc.cx(0, 1)
        qc.measure_all()
    assert ours.num_clbits == theirs.num_clbits == 2
    stripped = ours.remove_final_measurements(inplace=False)
    theirs.remove_final_measurements()
    assert ours.num_clbits == 2 and stripped.num_clbits == theirs.num_clbits == 0
    assert stripped.count_ops() == dict(theirs.count_ops())
    assert Statevector(stripped).equiv(Statevector(ours.remove_final_measurements(inplace=False)))
    # a measurement that a later condition reads is not final, and keeps its register
    mid = QuantumCircuit(2, 1)
    mid.measure(0, 0)
    mid.x(1).c_if(0, 1)
    mid.remove_final_measurements()
    assert mid.count_ops() == {"measure": 1, "x": 1} and mid.num_clbits == 1


def test_measure_active_and_compose_map_clbits():
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.x(2)
    qc.measure_active()
    assert qc.cregs[0].name == "measure" and qc.num_clbits == 2
    assert [i.clbits for i in qc.data if i.kind == "measure"] == [(0,), (1,)]
    sub = QuantumCircuit(1, 1)
    sub.measure(0, 0)
    sub.x(0).c_if(0, 1)
    big = QuantumCircuit(2, 3)
    big.compose(sub, qubits=[1], clbits=[2], inplace=True)
    got = [(i.qubits, i.clbits, i.condition) for i in big.data]
    assert got == [((1,), (2,), None), ((1,), (), ((2,), 1))]
    with pytest.raises(ValueError, match="clbits"):
        QuantumCircuit(1).compose(sub)
    assert big.copy().data == big.data and big.copy().cregs == big.cregs


# ---- counts: hand-computed outcomes --------------------------------------------------------------

def _counts(qc, shots=4000, seed=11, reg=None):
    res = Sampler(seed=seed).run([qc], shots=shots).result()[0]
    return res.join_data().get_counts() if reg is None else res.data[reg].get_counts()


def test_bell_pair_counts():
    qc = QuantumCircuit(2, 2)
    qc.h(0)
    qc.cx(0, 1)
    qc.measure([0, 1], [0, 1])
    counts = _counts(qc)
    assert set(counts) == {"00", "11"} and sum(counts.values()) == 4000
    # 4 sigma of Binomial(4000, 1/2)
    assert abs(counts["00"] - 2000) <= 4 * np.sqrt(4000 / 4)


def test_reset_on_one_gives_zero_and_collapse_is_repeatable():
    qc = QuantumCircuit(1, 2)
    qc.x(0)
    qc.reset(0)
    qc.measure(0, 0)
    assert _counts(qc, 200) == {"00": 200}
    rep = QuantumCircuit(2, 3)
    rep.h(0)
    rep.measure(0, 0)
    rep.measure(0, 1)  # a second measurement of a collapsed qubit repeats the first
    rep.cx(0, 1)
    rep.measure(1, 2)  # and the state after the collapse is the basis state
    assert set(_counts(rep)) == {"000", "111"}


def test_teleportation_with_if_transfers_the_state():
    theta = 1.1
    q, cz, cx, out = QuantumRegister(3, "q"), ClassicalRegister(1, "mz"), ClassicalRegister(1, "mx"), \
        ClassicalRegister(1, "out")
    qc = QuantumCircuit(q, cz, cx, out)
    qc.ry(theta, 0)
    qc.h(1)
    qc.cx(1, 2)
    qc.cx(0, 1)
    qc.h(0)
    qc.measure(0, cz[0])
    qc.measure(1, cx[0])
    qc.x(2).c_if(cx, 1)
    qc.z(2).c_if(cz, 1)
    qc.measure(2, out[0])
    shots = 20000
    res = Sampler(seed=3).run([qc], shots=shots).result()[0]
    ones = res.data.out.get_counts().get("1", 0)
    p = np.sin(theta / 2) ** 2
    assert abs(ones - shots * p) <= 4 * np.sqrt(shots * p * (1 - p))
    # the two corrections are each exercised: all four (mz, mx) outcomes occur
    assert len(res.join_data(["mz", "mx"]).get_counts()) == 4


def test_seed_reproducible_bit_for_bit_and_shots_checked():
    qc = QuantumCircuit(3, 3)
    qc.h([0, 1, 2])
    qc.measure(0, 0)
    qc.cx(0, 1).c_if(0, 1)
    qc.measure([1, 2], [1, 2])
    a = Sampler(seed=5).run([qc], shots=500).result()[0].data.c.get_bitstrings()
    b = Sampler(seed=5).run([qc], shots=500).result()[0].data.c.get_bitstrings()
    assert a == b and len(a) == 500
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="shots"):
            Sampler(seed=0).run([qc], shots=bad)
    assert Sampler(default_shots=7, seed=0).run([(qc, None, 3), qc]).result()[1].metadata["shots"] == 7
    assert Sampler(seed=0).run([(qc, None, 3)]).result()[0].data.c.num_shots == 3
    with pytest.raises(TypeError, match="list of pubs"):
        Sampler(seed=0).run(qc)


def test_bit_order_of_registers_as_qiskit():
    pytest.importorskip("qiskit")
    from qiskit import ClassicalRegister as QCR
    from qiskit import QuantumCircuit as QQC
    from qiskit import QuantumRegister as QQR
    from qiskit.primitives import StatevectorSampler

    def build(qr, cr, circ):
        a, b = cr(2, "a"), cr(1, "b")
        qc = circ(qr(3, "q"), a, b)
        qc.x(0)
        qc.x(2)
        qc.measure(0, a[0])
        qc.measure(1, a[1])
        qc.measure(2, b[0])
        return qc

    mine = build(QuantumRegister, ClassicalRegister, QuantumCircuit)
    ours = Sampler(seed=1).run([mine], shots=5).result()[0]
    theirs = StatevectorSampler(seed=1).run([build(QQR, QCR, QQC)], shots=5).result()[0]
    for name in ("a", "b"):
        assert ours.data[name].get_counts() == theirs.data[name].get_counts()
        assert np.array_equal(ours.data[name].array, theirs.data[name].array)
    assert ours.join_data().get_counts() == theirs.join_data().get_counts() == {"101": 5}
    assert ours.join_data(["b", "a"]).get_counts() == theirs.join_data(["b", "a"]).get_counts()


def test_terminal_fast_path_matches_sample_counts_distribution():
    qc = QuantumCircuit(3)
    qc.ry(0.7, 0)
    qc.cx(0, 1)
    qc.ry(1.9, 2)
    probs = Statevector(qc).probabilities_dict()
    qc.measure_all()
    shots = 20000
    counts = _counts(qc, shots, reg="meas")
    for key, p in probs.items():
        assert abs(counts.get(key, 0) - shots * p) <= 4.5 * np.sqrt(shots * p * (1 - p)) + 1
    assert set(counts) <= set(probs)


def test_evolve_refuses_conditions_instead_of_applying_them():
    qc = QuantumCircuit(1, 1)
    qc.x(0).c_if(0, 1)  # the clbit reads 0: applied as a gate, this would flip the state
    with pytest.raises(NonUnitaryError, match="Statevector.evolve"):
        Statevector.from_label("0").evolve(qc)
