"""Canonical QAE (Brassard, Hoyer, Mosca, Tapp 2000): phase estimation on Q with m evaluation qubits.

Layout: work register (index qubits, then the ancilla) in qubits ``0 .. nw-1``, evaluation register
in qubits ``nw .. nw+m-1``. Evaluation qubit j controls Q^(2^j); the inverse QFT (with swaps) then
leaves the integer y (evaluation qubit 0 least significant) with y / 2^m ~ theta/pi or 1 - theta/pi,
so the grid estimate is sin^2(pi y / 2^m).
"""

from __future__ import annotations

import math

from statevector import QuantumCircuit, QuantumRegister

from .grover import grover_operator
from .oracle import oracle_circuit
from .problem import FPProblem

__all__ = ["qft", "canonical_qae_circuit", "grover_power_circuit", "check_eval_qubits"]


def check_eval_qubits(m) -> int:
    if isinstance(m, bool) or not isinstance(m, int) or not 1 <= m <= 24:
        raise ValueError(f"the number of evaluation qubits m must be an integer in 1..24, got {m!r}")
    return m


def qft(num_qubits: int, inverse: bool = False, do_swaps: bool = True) -> QuantumCircuit:
    """The quantum Fourier transform from H and controlled phases (Qiskit's ``QFT`` convention:
    |x> -> 2^(-m/2) sum_y exp(2 pi i x y / 2^m) |y>, little-endian)."""
    qc = QuantumCircuit(num_qubits, name="QFT")
    for j in reversed(range(num_qubits)):
        qc.h(j)
        for k in reversed(range(j)):
            qc.cp(math.pi / 2 ** (j - k), k, j)
    if do_swaps:
        for k in range(num_qubits // 2):
            qc.swap(k, num_qubits - 1 - k)
    if inverse:
        out = qc.inverse()
        out.name = "IQFT"
        return out
    return qc


def canonical_qae_circuit(problem: FPProblem, m: int) -> QuantumCircuit:
    """A on the work register, H on the evaluation register, controlled Q^(2^j), inverse QFT."""
    m = check_eval_qubits(m)
    a_circ = oracle_circuit(problem)
    q_circ = grover_operator(problem, a_circ)
    nw = a_circ.num_qubits
    work, ev = QuantumRegister(nw, "work"), QuantumRegister(m, "eval")
    qc = QuantumCircuit(work, ev, name=f"QAE_m{m}")
    qc.append(a_circ.to_gate("A"), work)
    qc.h(ev)
    q_gate = q_circ.to_gate("Q")
    for j in range(m):
        qc.append(q_gate.power(2 ** j).control(1), [ev[j], *work])
    qc.append(qft(m, inverse=True).to_gate("IQFT"), ev)
    return qc


def grover_power_circuit(problem: FPProblem, k: int) -> QuantumCircuit:
    """Q^k A |0>: the circuit of iterative and maximum-likelihood QAE (the ancilla is measured)."""
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise ValueError(f"the Grover power k must be an integer >= 0, got {k!r}")
    a_circ = oracle_circuit(problem)
    work = QuantumRegister(a_circ.num_qubits, "work")
    qc = QuantumCircuit(work, name=f"QkA_{k}")
    qc.append(a_circ.to_gate("A"), work)
    if k:
        qc.append(grover_operator(problem, a_circ).to_gate("Q").power(k), work)
    return qc
