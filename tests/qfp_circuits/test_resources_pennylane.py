"""The Clifford+T counts of the rotation oracle and of QPE against PennyLane's resource estimator
(``pennylane.estimator``) on the same gates; the differences are those docs/resources.md explains."""

import numpy as np
import pytest

from qfp_circuits.circuits.execution import AmplitudeCircuits
from qfp_circuits.circuits.qpe import qft, qpe_circuit
from qfp_circuits.physics.problem import FPProblem
from qfp_circuits.resources.logical import rotation_oracle_cost
from qfp_circuits.studies.scaling import double_well_sum
from statevector import QuantumCircuit
from statevector.decompose import count_clifford_t


@pytest.fixture(scope="module")
def qre():
    """pennylane.estimator, imported by the worker that runs these tests (~2 CPU s), not at collection."""
    return pytest.importorskip("pennylane.estimator")


GATES = {"Hadamard", "CNOT", "RY", "RZ", "T", "S", "X", "Z", "Toffoli", "SWAP"}


def pl_counts(qre, op) -> dict:
    return dict(qre.estimate(op, gate_set=GATES).gate_counts)


@pytest.mark.parametrize("n,d", [(1, 1), (3, 1), (6, 1), (2, 2), (2, 3)])
def test_rotation_oracle_matches_select_pauli_rot(qre, n, d):
    """A = H^(n d) then a uniformly controlled RY: PennyLane's SelectPauliRot('Y', n d)."""
    nq = n * d
    problem = FPProblem(double_well_sum(d), 0.3, (-3.0, 3.0), n, dim=d)
    ours = count_clifford_t(AmplitudeCircuits(problem).oracle)
    theirs = pl_counts(qre, qre.SelectPauliRot("Y", nq))
    assert ours.rotations == theirs["RY"] == 2 ** nq
    assert ours.clifford - nq == theirs["CNOT"]  # our Cliffords: the CX chain and the n d Hadamards
    assert ours.t == ours.toffoli == 0 and "T" not in theirs and "Toffoli" not in theirs
    assert ours == rotation_oracle_cost(n, d).counts


@pytest.mark.parametrize("k,m", [(1, 2), (2, 3), (3, 4)])
def test_qpe_matches_on_rotations_and_differs_by_the_controlled_cnots(qre, k, m):
    """QPE with m evaluation qubits on a multiplexed RY with k controls. Both apply the controlled base
    2^m - 1 times and the same inverse QFT. The rotations agree (ours: the QFT's pi/2 phases are T
    gates); PennyLane controls each CNOT of the multiplexor too (one Toffoli each), where we control
    the multiplexor as one with a control more (its CX chain is the identity without the rotations)."""
    angles = np.random.default_rng(k).uniform(0.1, 3.0, 2 ** k)
    q = QuantumCircuit(k + 1)
    q.ucry(angles, list(range(1, k + 1)), 0)
    a = QuantumCircuit(k + 1)
    a.h(range(k + 1))
    ours = count_clifford_t(qpe_circuit(a.to_gate("A"), q.to_gate("Q"), m))
    theirs = pl_counts(qre, qre.QPE(qre.SelectPauliRot("Y", k), m))
    assert ours.rotations + ours.t == theirs["RY"] + theirs["RZ"]
    assert theirs["RY"] == (2 ** m - 1) * 2 ** (k + 1)  # one CRY (2 RY) per rotation per application
    assert theirs["Toffoli"] == (2 ** m - 1) * 2 ** k and ours.toffoli == 0
    iqft = count_clifford_t(qft(m, inverse=True))
    assert iqft.rotations + iqft.t == pl_counts(qre, qre.Adjoint(qre.QFT(m)))["RZ"]


@pytest.mark.parametrize("k", [3, 5, 8])
def test_mcx_toffolis_differ_by_the_measured_uncomputation(qre, k):
    """Ours: the unitary ladder, 2k - 3 Toffolis on k - 2 ancillas; PennyLane: k - 1, its uncomputation
    measured (Gidney 2018)."""
    qc = QuantumCircuit(k + 1)
    qc.mcx(list(range(k)), k)
    ours = count_clifford_t(qc)
    theirs = qre.estimate(qre.MultiControlledX(k), gate_set=GATES)
    assert ours.toffoli == 2 * k - 3 and theirs.gate_counts["Toffoli"] == k - 1
    assert ours.num_qubits - (k + 1) == theirs.zeroed_wires == k - 2
