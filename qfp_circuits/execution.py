"""Running the QAE circuits on the simulator, with their oracle queries counted from what was run.

:class:`AmplitudeCircuits` builds A and Q once for a problem, so that every circuit of an estimator
shares the same gate objects (and the simulator computes Q's unitary once for its powers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from statevector import ClassicalRegister, QuantumCircuit, QuantumRegister, Statevector

from .counting import grover_applications, oracle_queries
from .grover import grover_operator
from .oracle import oracle_circuit
from .problem import FPProblem
from .qpe import check_eval_qubits, qft

__all__ = ["CircuitRun", "AmplitudeCircuits"]


@dataclass(frozen=True)
class CircuitRun:
    """The exact outcome distribution of the measured qubits of one circuit, and that circuit's cost
    per execution (counted from its instruction tree)."""

    probabilities: np.ndarray
    oracle_queries: int
    grover_applications: int


class AmplitudeCircuits:
    """The circuits of amplitude estimation for one problem: A, Q, Q^k A, and canonical QPE."""

    def __init__(self, problem: FPProblem, method: str = "fast"):
        self.problem = problem
        self.method = method
        self.oracle = oracle_circuit(problem)
        self.grover = grover_operator(problem, self.oracle)
        self.num_work_qubits = self.oracle.num_qubits
        self.a_gate = self.oracle.to_gate("A")
        self.q_gate = self.grover.to_gate("Q")
        self._good: dict[int, CircuitRun] = {}
        self._qpe: dict[int, CircuitRun] = {}

    def power_circuit(self, k: int, measurement: bool = False) -> QuantumCircuit:
        """Q^k A |0> on the work register; the ancilla (last work qubit) is the one read. With
        ``measurement=True`` it is measured into a 1-bit register ``c`` (qiskit-algorithms' IQAE
        ``construct_circuit(..., measurement=True)``), so the circuit gives counts on any simulator."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise ValueError(f"the Grover power k must be an integer >= 0, got {k!r}")
        work = QuantumRegister(self.num_work_qubits, "work")
        qc = QuantumCircuit(work, name=f"QkA_{k}")
        qc.append(self.a_gate, work)
        if k:
            qc.append(self.q_gate.power(int(k)), work)
        if measurement:
            qc.add_register(ClassicalRegister(1, "c"))
            qc.measure(work[self.num_work_qubits - 1], 0)
        return qc

    def qpe_circuit(self, m: int, measurement: bool = False) -> QuantumCircuit:
        """Canonical QAE (Brassard et al. 2000), as :func:`qfp_circuits.qpe.canonical_qae_circuit`;
        ``measurement=True`` measures the evaluation register into an m-bit register ``c`` (clbit j =
        evaluation qubit j, so a count's bit string read as an integer is the outcome y)."""
        m = check_eval_qubits(m)
        nw = self.num_work_qubits
        work, ev = QuantumRegister(nw, "work"), QuantumRegister(m, "eval")
        qc = QuantumCircuit(work, ev, name=f"QAE_m{m}")
        qc.append(self.a_gate, work)
        qc.h(ev)
        for j in range(m):
            qc.append(self.q_gate.power(2 ** j).control(1), [ev[j], *work])
        qc.append(qft(m, inverse=True).to_gate("IQFT"), ev)
        if measurement:
            qc.add_register(ClassicalRegister(m, "c"))
            qc.measure(ev, range(m))
        return qc

    def good_state_run(self, k: int) -> CircuitRun:
        """Exact P(ancilla = 1) after Q^k A|0> (and its complement), simulated once per k."""
        if k not in self._good:
            qc = self.power_circuit(k)
            sv = Statevector.from_instruction(qc, method=self.method)
            probs = sv.probabilities([self.num_work_qubits - 1])
            self._good[k] = CircuitRun(probs, oracle_queries(qc), grover_applications(qc))
        return self._good[k]

    def qpe_run(self, m: int) -> CircuitRun:
        """Exact outcome distribution of the evaluation register of the canonical-QAE circuit."""
        if m not in self._qpe:
            qc = self.qpe_circuit(m)
            sv = Statevector.from_instruction(qc, method=self.method)
            nw = self.num_work_qubits
            probs = sv.probabilities(list(range(nw, nw + m)))
            self._qpe[m] = CircuitRun(probs, oracle_queries(qc), grover_applications(qc))
        return self._qpe[m]
