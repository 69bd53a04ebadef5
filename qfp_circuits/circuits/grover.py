"""The Grover operator Q = -A S0 A^dagger S_chi of the proof of Theorem 1 (thm:complexity), from gates."""

from __future__ import annotations

from qfp_circuits.circuits.oracle import oracle_circuit
from qfp_circuits.physics.problem import FPProblem
from statevector import QuantumCircuit, QuantumRegister

__all__ = ["grover_operator", "zero_reflection", "good_state_reflection"]


def good_state_reflection(num_work_qubits: int, negate: bool = True) -> QuantumCircuit:
    """S_chi = I - 2|chi_1><chi_1| (good = ancilla |1>) is Z on the ancilla. With ``negate`` the
    operator is -S_chi = X Z X = diag(-1, 1) on the ancilla: the minus sign of Q carried by gates,
    so that it survives when Q is controlled (a global phase would not)."""
    qc = QuantumCircuit(num_work_qubits, name="S_chi")
    anc = num_work_qubits - 1
    if negate:
        qc.x(anc)
    qc.z(anc)
    if negate:
        qc.x(anc)
    return qc


def zero_reflection(num_work_qubits: int) -> QuantumCircuit:
    """S0 = I - 2|0><0| on all work qubits: X on every qubit, a multi-controlled Z, X again."""
    qc = QuantumCircuit(num_work_qubits, name="S0")
    target = num_work_qubits - 1
    qc.x(range(num_work_qubits))
    if num_work_qubits == 1:
        qc.z(0)
    else:
        qc.h(target)
        qc.mcx(list(range(target)), target)
        qc.h(target)
    qc.x(range(num_work_qubits))
    return qc


def grover_operator(problem: FPProblem, oracle: QuantumCircuit | None = None) -> QuantumCircuit:
    """Q = -A S0 A^dagger S_chi (proof of Theorem 1, Part 2; Brassard et al. 2000), eigenvalues
    e^{+-2 i theta} on the span of A|0>, with sin^2(theta) = a (eq. good_amplitude).

    Gates are applied right to left: first -S_chi, then A^dagger, S0, A. The sub-circuits A and
    A^dagger appear as gates labelled ``A`` and ``A_dg`` so that oracle queries can be counted.
    """
    a_circ = oracle_circuit(problem) if oracle is None else oracle
    nw = a_circ.num_qubits
    work = QuantumRegister(nw, "work")
    qc = QuantumCircuit(work, name="Q")
    a_gate = a_circ.to_gate("A")
    qc.compose(good_state_reflection(nw), inplace=True)
    qc.append(a_gate.inverse(), work)
    qc.compose(zero_reflection(nw), inplace=True)
    qc.append(a_gate, work)
    return qc
