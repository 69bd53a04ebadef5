"""Canonical QAE (Brassard, Hoyer, Mosca, Tapp 2000): phase estimation on Q with m evaluation qubits.

Layout: work register (index qubits, then the ancilla) in qubits ``0 .. nw-1``, evaluation register
in qubits ``nw .. nw+m-1``. Evaluation qubit j controls Q^(2^j); the inverse QFT (with swaps) then
leaves the integer y (evaluation qubit 0 least significant) with y / 2^m ~ theta/pi or 1 - theta/pi,
so the grid estimate is sin^2(pi y / 2^m).
"""

from __future__ import annotations

import math

from statevector import ClassicalRegister, QuantumCircuit, QuantumRegister
from statevector.gates import Gate

__all__ = ["qft", "qpe_circuit", "check_eval_qubits"]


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
            qc.cp(math.ldexp(math.pi, k - j), k, j)  # pi / 2^(j-k), 0.0 past float range, never overflow
    if do_swaps:
        for k in range(num_qubits // 2):
            qc.swap(k, num_qubits - 1 - k)
    if inverse:
        out = qc.inverse()
        out.name = "IQFT"
        return out
    return qc


def qpe_circuit(a_gate: Gate, q_gate: Gate, m: int, measurement: bool = False) -> QuantumCircuit:
    """Canonical QAE: ``a_gate`` (A) on the work register, H on the evaluation register, evaluation
    qubit j controlling ``q_gate`` (Q) to the power 2^j, then the inverse QFT on the evaluation register.
    ``measurement=True`` measures the evaluation register into an m-bit register ``c`` (clbit j =
    evaluation qubit j, so a count's bit string read as an integer is the outcome y)."""
    m = check_eval_qubits(m)
    nw = a_gate.num_qubits
    work, ev = QuantumRegister(nw, "work"), QuantumRegister(m, "eval")
    qc = QuantumCircuit(work, ev, name=f"QAE_m{m}")
    qc.append(a_gate, work)
    qc.h(ev)
    for j in range(m):
        qc.append(q_gate.power(2 ** j).control(1), [ev[j], *work])
    qc.append(qft(m, inverse=True).to_gate("IQFT"), ev)
    if measurement:
        qc.add_register(ClassicalRegister(m, "c"))
        qc.measure(ev, range(m))
    return qc
