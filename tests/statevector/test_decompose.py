"""Tests of statevector/decompose.py: every gate kind, both bases, exact phases, counts and depth."""

import numpy as np
import pytest
from scipy.stats import unitary_group

from statevector import Operator, QuantumCircuit, Statevector
from statevector.decompose import (
    UCRZGate,
    count_ops_transpiled,
    decompose,
    depth_transpiled,
    expand,
    transpile,
    transpile_exact,
    zyz_angles,
)
from statevector.gates import Barrier, ControlledGate, StandardGate, UnitaryGate

BASES = [("cx", "u"), ("cx", "ry", "rz", "h", "x")]
ONE_Q = "id h x y z s sdg t tdg sx sxdg".split()
ONE_Q_PARAM = "rx ry rz p".split()
CTRL_1Q = "cx cy cz ch".split()
CTRL_PARAM = "cp crx cry crz".split()


def _only_basis(circ, basis):
    for inst in circ.data:
        op = inst.operation
        if isinstance(op, Barrier):
            continue
        assert isinstance(op, StandardGate) or (
            isinstance(op, ControlledGate) and op.base == StandardGate("x") and op.num_ctrl_qubits == 1
            and op.ctrl_state == 1
        ), f"non-basis gate {op!r}"
        assert op.name in basis, f"{op.name} is not in {basis}"


def check(qc, basis):
    """Exact equality (with the returned phase), basis-only output, counter and depth agree."""
    out, phase = transpile_exact(qc, basis)
    _only_basis(out, basis)
    np.testing.assert_allclose(Operator(qc).data, np.exp(1j * phase) * Operator(out).data, atol=1e-9)
    assert Operator(qc).equiv(Operator(transpile(qc, basis)))
    assert count_ops_transpiled(qc, basis) == out.count_ops()
    assert depth_transpiled(qc, basis) == out.depth()
    return out


def _circ(n, build):
    qc = QuantumCircuit(n)
    build(qc)
    return qc


CASES = (
    [(f"1q-{g}", 1, lambda qc, g=g: getattr(qc, g)(0)) for g in ONE_Q]
    + [(f"1q-{g}", 1, lambda qc, g=g: getattr(qc, g)(0.37, 0)) for g in ONE_Q_PARAM]
    + [("u", 1, lambda qc: qc.u(0.3, 0.5, -1.2, 0))]
    + [(f"{g}-{s}", 2, lambda qc, g=g, s=s: getattr(qc, g)(1, 0, ctrl_state=s))
       for g in CTRL_1Q for s in (0, 1)]
    + [(g, 2, lambda qc, g=g: getattr(qc, g)(0.7, 0, 1)) for g in CTRL_PARAM]
    + [("swap", 2, lambda qc: qc.swap(1, 0)), ("ccx", 3, lambda qc: qc.ccx(2, 0, 1)),
       ("ccx-open", 3, lambda qc: qc.ccx(0, 1, 2, ctrl_state=1)), ("cswap", 3, lambda qc: qc.cswap(1, 2, 0))]
    + [(f"mcx-{k}", k + 1, lambda qc, k=k: qc.mcx(list(range(1, k + 1)), 0)) for k in range(1, 6)]
    + [(f"mcp-{k}", k + 1, lambda qc, k=k: qc.mcp(0.9, list(range(k)), k)) for k in range(1, 6)]
    + [("mcx-open", 4, lambda qc: qc.mcx([0, 1, 3], 2, ctrl_state=5))]
)


@pytest.mark.parametrize("basis", BASES, ids=["cx-u", "cx-ry-rz-h-x"])
@pytest.mark.parametrize("name,n,build", CASES, ids=[c[0] for c in CASES])
def test_builders_transpile_exactly(name, n, build, basis):
    check(_circ(n, build), basis)


@pytest.mark.parametrize("basis", BASES, ids=["cx-u", "rot"])
@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("seed", [0, 1])
def test_random_unitary_and_diagonal(n, seed, basis):
    rng = np.random.default_rng(seed)
    check(_circ(n, lambda qc: qc.unitary(unitary_group.rvs(2 ** n, random_state=rng), range(n)[::-1])), basis)
    check(_circ(n, lambda qc: qc.diagonal(np.exp(1j * rng.normal(size=2 ** n)), range(n))), basis)


@pytest.mark.parametrize("basis", BASES, ids=["cx-u", "rot"])
@pytest.mark.parametrize("k", range(5))
def test_ucry(k, basis):
    rng = np.random.default_rng(k)
    qc = _circ(k + 1, lambda qc: qc.ucry(rng.normal(size=2 ** k), list(range(1, k + 1))[::-1], 0))
    out = check(qc, basis)
    ops = out.count_ops()
    assert ops.get("cx", 0) == (2 ** k if k else 0)
    if "ry" in basis:
        assert ops["ry"] == 2 ** k


def _sub_circuit(seed=0):
    rng = np.random.default_rng(seed)
    sub = QuantumCircuit(2)
    sub.h(0)
    sub.sx(1)
    sub.cx(0, 1)
    sub.rz(0.3, 1)
    sub.barrier()
    sub.unitary(unitary_group.rvs(4, random_state=rng), [1, 0])
    sub.ucry([0.1, 0.2], [0], 1)
    sub.diagonal(np.exp(1j * rng.normal(size=4)), [0, 1])
    sub.mcx([0], 1, ctrl_state=0)
    return sub


@pytest.mark.parametrize("basis", BASES, ids=["cx-u", "rot"])
def test_circuit_gates_powers_and_controlled_composites(basis):
    g = _sub_circuit().to_gate()
    check(_circ(3, lambda qc: qc.append(g, [2, 0])), basis)
    check(_circ(4, lambda qc: qc.append(g.control(2, ctrl_state=1), [0, 1, 2, 3])), basis)
    check(_circ(4, lambda qc: qc.append(g.power(3).control(1), [3, 1, 2])), basis)
    check(_circ(3, lambda qc: qc.append(g.power(5), [2, 0])), basis)
    check(_circ(2, lambda qc: qc.append(g.power(0), [1, 0])), basis)
    nested = _circ(3, lambda qc: (qc.append(g.power(2), [0, 2]), qc.append(g.control(1), [1, 0, 2])))
    check(_circ(4, lambda qc: qc.append(nested.to_gate().power(2).control(1), [3, 0, 1, 2])), basis)


@pytest.mark.parametrize("basis", BASES, ids=["cx-u", "rot"])
def test_multi_controlled_1q_gates_and_structured_bases(basis):
    rng = np.random.default_rng(5)
    u1 = UnitaryGate(unitary_group.rvs(2, random_state=rng))
    for base in [StandardGate("y"), StandardGate("h"), StandardGate("sx"), StandardGate("t"), u1,
                 StandardGate("rx", (0.4,)), StandardGate("u", (0.3, 0.4, 0.5)), StandardGate("swap")]:
        for k in (1, 2, 3):
            nq = k + base.num_qubits
            check(_circ(nq, lambda qc, b=base, k=k, nq=nq: qc.append(b.control(k), list(range(nq))[::-1])),
                  basis)
    check(_circ(3, lambda qc: qc.append(UnitaryGate(unitary_group.rvs(4, random_state=rng)).control(1),
                                        [0, 1, 2])), basis)
    diag = _circ(2, lambda qc: qc.diagonal(np.exp(1j * rng.normal(size=4)), [0, 1])).to_gate()
    check(_circ(4, lambda qc: qc.append(diag.control(2, ctrl_state=2), [0, 1, 2, 3])), basis)
    ucry = _circ(2, lambda qc: qc.ucry([0.3, -0.8], [1], 0)).to_gate()
    check(_circ(4, lambda qc: qc.append(ucry.control(2), [3, 1, 2, 0])), basis)


def test_ucrz_gate_is_a_multiplexed_rz():
    angles = np.array([0.3, -1.1, 2.0, 0.5])
    g = UCRZGate(angles)
    for c, a in enumerate(angles):
        np.testing.assert_allclose(g.to_matrix()[2 * c:2 * c + 2, 2 * c:2 * c + 2],
                                   StandardGate("rz", (a,)).to_matrix())
    np.testing.assert_allclose(g.inverse().to_matrix(), g.to_matrix().conj().T)
    check(_circ(3, lambda qc: qc.append(g, [1, 2, 0])), ("cx", "u"))
    assert transpile(_circ(3, lambda qc: qc.append(g, [1, 2, 0]))).count_ops()["cx"] == 4
    with pytest.raises(ValueError, match="power-of-2"):
        UCRZGate([0.1, 0.2, 0.3])


def test_cx_counts():
    toffoli = transpile(_circ(3, lambda qc: qc.ccx(0, 1, 2)))
    assert toffoli.count_ops()["cx"] == 6
    assert transpile(_circ(2, lambda qc: qc.swap(0, 1))).count_ops() == {"cx": 3}
    for g in ("cz", "cy", "ch"):  # reflections need one CX
        assert transpile(_circ(2, lambda qc, g=g: getattr(qc, g)(0, 1))).count_ops()["cx"] == 1
    assert transpile(_circ(2, lambda qc: qc.cp(0.3, 0, 1))).count_ops()["cx"] == 2
    # mcx without ancillas (statevector.mcx): the dense 2^(k+1) - 2 up to k = 4, then O(k^2)
    mcx_cx = [count_ops_transpiled(_circ(k + 1, lambda qc, k=k: qc.mcx(list(range(k)), k)))["cx"]
              for k in range(3, 9)]
    assert mcx_cx == [14, 30, 54, 86, 130, 190]
    ucry7 = _circ(8, lambda qc: qc.ucry(np.linspace(0, 1, 128), list(range(1, 8)), 0))
    assert count_ops_transpiled(ucry7)["cx"] == 128
    assert count_ops_transpiled(_circ(4, lambda qc: qc.unitary(np.eye(16), range(4))))["cx"] == 168


def test_statevector_agrees_on_random_states():
    rng = np.random.default_rng(11)
    qc = QuantumCircuit(5)
    qc.unitary(unitary_group.rvs(8, random_state=rng), [4, 0, 2])
    qc.mcx([0, 1, 2, 3], 4)
    qc.ucry(rng.normal(size=8), [0, 2, 4], 1)
    qc.append(_sub_circuit(3).to_gate().control(2), [3, 4, 0, 1])
    for basis in BASES:
        out = transpile(qc, basis)
        for _ in range(3):
            psi = rng.normal(size=32) + 1j * rng.normal(size=32)
            psi /= np.linalg.norm(psi)
            a = Statevector(psi).evolve(qc).data
            b = Statevector(psi).evolve(out).data
            assert abs(np.vdot(a, b)) ** 2 > 1 - 1e-10


def test_zyz_angles_reconstruct_random_unitaries():
    rng = np.random.default_rng(2)
    for m in [unitary_group.rvs(2, random_state=rng) for _ in range(20)] + [np.eye(2), np.diag([1j, -1j]),
                                                                            np.array([[0, 1j], [1, 0]])]:
        theta, phi, lam, gamma = zyz_angles(m)
        np.testing.assert_allclose(np.exp(1j * gamma) * StandardGate("u", (theta, phi, lam)).to_matrix(), m,
                                   atol=1e-12)


def test_count_and_depth_of_huge_powers_without_materialising():
    g = _sub_circuit().to_gate()
    qc = QuantumCircuit(3)
    qc.append(g.power(2 ** 13).control(1), [2, 0, 1])
    one = QuantumCircuit(3)
    one.append(g.control(1), [2, 0, 1])
    small, big = count_ops_transpiled(one), count_ops_transpiled(qc)
    assert big == {k: v * 2 ** 13 for k, v in small.items()}
    assert depth_transpiled(qc) <= 2 ** 13 * depth_transpiled(one)
    assert depth_transpiled(qc) > 2 ** 12 * depth_transpiled(one)
    # a small power is checked against the materialised circuit
    qc4 = QuantumCircuit(3)
    qc4.append(g.power(4).control(1), [2, 0, 1])
    assert depth_transpiled(qc4) == transpile(qc4).depth()


def test_barriers_kept_at_top_level_and_counted():
    qc = QuantumCircuit(2)
    qc.h(0)
    qc.barrier()
    qc.cz(0, 1)
    out = transpile(qc)
    assert out.count_ops()["barrier"] == 1
    assert count_ops_transpiled(qc) == out.count_ops()


def test_decompose_one_level():
    g = _sub_circuit().to_gate()
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.cx(0, 1)
    qc.ccx(0, 1, 2)
    qc.append(g.power(2), [1, 2])
    qc.mcx([0, 1], 2, ctrl_state=0)
    one = decompose(qc)
    assert Operator(one).equiv(Operator(qc))
    names = [i.name for i in one.data]
    assert names[:3] == ["h", "cx", "ccx"]  # standard gates stay
    assert names.count(g.name) == 2  # the power became two copies of its base
    two = qc.decompose(reps=2)
    assert Operator(two).equiv(Operator(qc))
    assert g.name not in two.count_ops()
    full = qc.decompose(reps=8)
    assert Operator(full).equiv(Operator(qc))
    assert decompose(qc, reps=0).count_ops() == qc.count_ops()
    with pytest.raises(ValueError, match="reps"):
        decompose(qc, reps=-1)


def test_input_not_mutated_and_bad_basis():
    qc = _circ(3, lambda qc: (qc.ccx(0, 1, 2), qc.append(_sub_circuit().to_gate(), [0, 1])))
    before = list(qc.data)
    transpile(qc)
    decompose(qc)
    assert qc.data == before
    with pytest.raises(ValueError, match="must contain"):
        transpile(qc, ("cx", "h"))
    with pytest.raises(TypeError):
        expand(object())


def test_superset_basis_keeps_named_gates():
    qc = _circ(3, lambda qc: (qc.h(0), qc.ccx(0, 1, 2), qc.swap(1, 2)))
    out = transpile(qc, ("cx", "u", "h", "swap"))
    assert out.count_ops() == {"cx": 6, "u": 7, "h": 3, "swap": 1}
    assert Operator(out).equiv(Operator(qc))


@pytest.mark.parametrize("basis", BASES, ids=["cx-u", "rot"])
def test_controlled_conjugation_controls_only_the_middle(basis):
    rng = np.random.default_rng(9)
    w = _circ(3, lambda qc: (qc.ry(0.4, 0), qc.cx(0, 2), qc.unitary(unitary_group.rvs(4, random_state=rng),
                                                                     [1, 2]))).to_gate("W")
    body = _circ(3, lambda qc: (qc.x([0, 1, 2]), qc.h(2), qc.ccx(0, 1, 2), qc.h(2), qc.x([0, 1, 2])))
    sub = QuantumCircuit(3)
    sub.z(2)
    sub.append(w.inverse(), [0, 1, 2])
    sub.compose(body, inplace=True)
    sub.append(w, [0, 1, 2])
    cg = sub.to_gate("Qlike")
    out = check(_circ(4, lambda qc: qc.append(cg.control(1), [3, 0, 1, 2])), basis)
    # W and W^-1 and the X layers stay uncontrolled: far fewer CX than controlling every gate
    plain = sum(count_ops_transpiled(_circ(4, lambda qc, i=i: qc.append(
        i.operation.control(1), [3, *i.qubits])), basis)["cx"] for i in sub.data)
    assert out.count_ops()["cx"] < plain // 2
    check(_circ(5, lambda qc: qc.append(cg.power(3).control(2, ctrl_state=1), [4, 3, 0, 1, 2])), basis)



def test_commuting_layers_pair_across_each_other():
    """``x0 x1 x2 x3 . V . x0 x1 x2 x3``: the layers pair although their single gates cross, so only V
    is controlled; a layer that does not undo the first (one y for an x) leaves its gates controlled."""
    def body(last):
        def build(qc):
            qc.x([0, 1, 2, 3])
            qc.h(3)
            qc.mcx([0, 1, 2], 3)
            qc.h(3)
            qc.x([0, 1, 2])
            getattr(qc, last)(3)
        return _circ(4, build).to_gate("S0like")
    mcx4 = count_ops_transpiled(_circ(5, lambda qc: qc.mcx([4, 0, 1, 2], 3)))["cx"]
    for last, extra in (("x", 0), ("y", 1)):
        gate = body(last)
        out = check(_circ(5, lambda qc, g=gate: qc.append(g.control(1), [4, 0, 1, 2, 3])), ("cx", "u"))
        assert out.count_ops()["cx"] >= mcx4 + extra
        if last == "x":
            assert out.count_ops()["cx"] == mcx4
