"""Q^k A |0>: the circuit of iterative and maximum-likelihood QAE (the ancilla, the last work qubit, is
measured)."""

from __future__ import annotations

import numpy as np

from statevector import ClassicalRegister, QuantumCircuit, QuantumRegister
from statevector.gates import Gate

__all__ = ["power_circuit"]


def power_circuit(a_gate: Gate, q_gate: Gate, k: int, measurement: bool = False) -> QuantumCircuit:
    """``a_gate`` (A) then ``q_gate`` (Q) to the power ``k`` on the work register. With
    ``measurement=True`` the ancilla (last work qubit) is measured into a 1-bit register ``c``
    (qiskit-algorithms' IQAE ``construct_circuit(..., measurement=True)``), so the circuit gives counts
    on any simulator."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
        raise ValueError(f"the Grover power k must be an integer >= 0, got {k!r}")
    work = QuantumRegister(a_gate.num_qubits, "work")
    qc = QuantumCircuit(work, name=f"QkA_{k}")
    qc.append(a_gate, work)
    if k:
        qc.append(q_gate.power(int(k)), work)
    if measurement:
        qc.add_register(ClassicalRegister(1, "c"))
        qc.measure(work[a_gate.num_qubits - 1], 0)
    return qc
