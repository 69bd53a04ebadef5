"""Our circuits to Qiskit: :func:`to_qiskit` (what maps: :mod:`statevector.interop.circuits`), one
``TO_QISKIT`` registration per gate class of ours."""

from __future__ import annotations

import qiskit
import qiskit.circuit as qcirc
from qiskit.circuit import library as qlib

from .. import gates
from ..circuit import QuantumCircuit
from ..classical import Measure, Reset
from ..ops import TO_QISKIT
from .expressions import Params, expr_to_qiskit

__all__ = ["to_qiskit"]

def to_qiskit(circuit: QuantumCircuit):
    """A ``qiskit.QuantumCircuit`` equal to ``circuit`` (same registers, gates, measurements, conditions
    and parameters)."""
    if not isinstance(circuit, QuantumCircuit):
        raise TypeError(f"to_qiskit takes a statevector QuantumCircuit, got {circuit!r}")
    return _to_qiskit(circuit, Params())


_STANDARD = qlib.get_standard_gate_name_mapping()


def _to_qiskit(circuit, params: Params):
    qregs = [qiskit.QuantumRegister(r.size, r.name) for r in circuit.qregs]
    cregs = [qiskit.ClassicalRegister(r.size, r.name) for r in circuit.cregs]
    qc = qiskit.QuantumCircuit(*qregs, *cregs, name=circuit.name)
    cache: dict = {}
    for inst in circuit.data:
        qubits = [qc.qubits[q] for q in inst.qubits]
        clbits = [qc.clbits[c] for c in inst.clbits]
        op = inst.operation
        key = id(op)
        if key not in cache:
            cache[key] = (op, _gate_to_qiskit(op, params))
        qop = cache[key][1]
        if inst.condition is None:
            qc.append(qop, qubits, clbits)
            continue
        bits, value = inst.condition
        with qc.if_test(_qiskit_condition(qc, circuit, bits, value)):
            qc.append(qop, qubits, clbits)
    return qc


def _qiskit_condition(qc, circuit, bits, value):
    if len(bits) == 1:
        return (qc.clbits[bits[0]], value)
    for reg, qreg in zip(circuit.cregs, qc.cregs):
        if [circuit.find_bit(b) for b in reg] == list(bits):
            return (qreg, value)
    raise ValueError(f"a condition on the clbits {list(bits)} (not one clbit and not a whole register) has "
                     "no Qiskit counterpart without classical expressions")


def _gate_to_qiskit(op, params: Params):
    """The Qiskit operation of ``op`` (the ``TO_QISKIT`` registrations below, one per gate class)."""
    return TO_QISKIT.table[type(op)](op, params)


@TO_QISKIT.register(gates.StandardGate)
def _standard_to_qiskit(op, params):
    return type(_STANDARD[op.name])(*[expr_to_qiskit(p, params) for p in op.params])


@TO_QISKIT.register(gates.ControlledGate)
def _controlled_to_qiskit(op, params):
    base = _gate_to_qiskit(op.base, params)
    if not isinstance(base, qcirc.Gate):  # a controlled barrier
        raise ValueError(f"the gate {op!r} has no Qiskit counterpart here")
    return base.control(op.num_ctrl_qubits, ctrl_state=op.ctrl_state, annotated=False)


@TO_QISKIT.register(gates.UnitaryGate)
def _unitary_to_qiskit(op, params):
    return qlib.UnitaryGate(op.matrix, label=op.label)


@TO_QISKIT.register(gates.DiagonalGate, gates.UCRZGate)
def _diagonal_to_qiskit(op, params):
    return qlib.DiagonalGate([complex(x) for x in op.diag])


@TO_QISKIT.register(gates.UCRYGate)
def _ucry_to_qiskit(op, params):
    return qlib.UCRYGate([float(x) for x in op.angles])


@TO_QISKIT.register(gates.CircuitGate)
def _circuit_to_qiskit(op, params):
    return _to_qiskit(op.definition, params).to_gate(label=op.label)


@TO_QISKIT.register(gates.PowerGate)
def _power_to_qiskit(op, params):
    base = _gate_to_qiskit(op.base, params)
    rep = qiskit.QuantumCircuit(op.num_qubits, name=f"{base.name}^{op.exponent}")
    for _ in range(op.exponent):
        rep.append(base, range(op.num_qubits))
    return rep.to_gate()


@TO_QISKIT.register(gates.Barrier)
def _barrier_to_qiskit(op, params):
    return qlib.Barrier(op.num_qubits)


@TO_QISKIT.register(Measure)
def _measure_to_qiskit(op, params):
    return qlib.Measure()


@TO_QISKIT.register(Reset)
def _reset_to_qiskit(op, params):
    return qlib.Reset()
