"""Qiskit circuits to ours: :func:`from_qiskit` (what maps and what is refused:
:mod:`statevector.interop.circuits`), one ``FROM_QISKIT`` registration per Qiskit operation class."""

from __future__ import annotations

import math
import re

import numpy as np
import qiskit
import qiskit.circuit as qcirc

from .. import gates
from ..circuit import QuantumCircuit, QuantumRegister
from ..circuit_classical import fresh_name
from ..classical import ClassicalRegister
from ..instruction import Instruction
from ..ops import FROM_QISKIT
from ..parameter import ParameterExpression
from .expressions import Params, expr_from_qiskit

__all__ = ["from_qiskit", "DIRECT_GATES"]

#: Qiskit gate names that are one of our standard gates (Qiskit name -> ours).
DIRECT_GATES = {name: name for name in ("id", "x", "y", "z", "h", "s", "sdg", "t", "tdg", "sx", "sxdg",
                                        "rx", "ry", "rz", "p", "u", "swap")}
DIRECT_GATES.update({"i": "id", "u1": "p", "u3": "u"})
_CONTROL_FLOW = ("for_loop", "while_loop", "switch_case", "box", "break_loop", "continue_loop")
_REGISTER_NAME = re.compile(r"^[a-z][A-Za-z0-9_]*$")



def from_qiskit(qc) -> QuantumCircuit:
    """A :class:`~statevector.circuit.QuantumCircuit` equal to the Qiskit circuit ``qc`` (see the module
    docstring for what maps and what is refused)."""
    if not isinstance(qc, qiskit.QuantumCircuit):
        raise TypeError(f"from_qiskit takes a qiskit.QuantumCircuit, got {qc!r}")
    return _Converter().circuit(qc)


class _Converter:
    def __init__(self):
        self.params = Params()
        self.gates: dict[tuple, list] = {}  # (name, qubits, params) -> [(qiskit operation, our gate)]

    def circuit(self, qc) -> QuantumCircuit:
        out = _empty_like(qc)
        qmap = {b: qc.find_bit(b).index for b in qc.qubits}
        cmap = {b: qc.find_bit(b).index for b in qc.clbits}
        self._phase(out, qc.global_phase)
        for inst in qc.data:
            self._instruction(out, inst, qmap, cmap, None)
        return _merge_powers(out)

    def _phase(self, out, phase):
        phase = expr_from_qiskit(phase, self.params)
        if isinstance(phase, ParameterExpression) or phase % (2 * math.pi):
            if out.num_qubits:
                out.p(2 * phase, 0)
                out.rz(-2 * phase, 0)

    def _instruction(self, out, inst, qmap, cmap, condition):
        op = inst.operation
        qubits = [qmap[q] for q in inst.qubits]
        clbits = [cmap[c] for c in inst.clbits]
        name = op.name
        if name == "if_else":
            self._if_else(out, op, qubits, clbits, condition, cmap)
            return
        if name in _CONTROL_FLOW:
            raise _control_flow_refused(name)
        if name == "delay":
            return
        if name == "barrier":
            if condition is None:
                out.barrier(qubits)
            return
        if name == "measure":
            added = out.measure(qubits, clbits)
        elif name == "reset":
            added = out.reset(qubits)
        elif name == "global_phase":
            self._phase(out, op.params[0])
            return
        else:
            added = out.append(self.gate(op), qubits)
        if condition is not None:
            added.c_if(*condition)

    def _if_else(self, out, op, qubits, clbits, condition, outer):
        if condition is not None:
            raise ValueError("nested Qiskit if_test blocks have no counterpart here (one condition per "
                             "instruction)")
        true_body, false_body = op.params
        if false_body is not None and len(false_body.data):
            raise ValueError("a Qiskit if_test with an else block has no counterpart here")
        target, value = op.condition
        if isinstance(target, qcirc.Clbit):
            cond = (outer[target], int(value))
        elif isinstance(target, qcirc.ClassicalRegister):
            cond = ([outer[b] for b in target], int(value))
        else:
            raise ValueError(f"the Qiskit condition {target!r} (a classical expression) has no counterpart "
                             "here; conditions on one clbit or one register convert")
        qmap = dict(zip(true_body.qubits, qubits))
        cmap = dict(zip(true_body.clbits, clbits))
        for inst in true_body.data:
            self._instruction(out, inst, qmap, cmap, cond)

    def gate(self, op):
        """Our gate for the Qiskit operation ``op``, converted once per distinct operation (Qiskit hands
        out a fresh Python object per instruction, so equal operations are found by ``==``)."""
        if op.name in DIRECT_GATES:
            return self._gate(op)
        key = (op.name, op.num_qubits, len(op.params))
        for known, gate in self.gates.get(key, ()):
            if known is op or known == op:
                return gate
        gate = self._gate(op)
        self.gates.setdefault(key, []).append((op, gate))
        return gate

    def _gate(self, op):
        """The ``FROM_QISKIT`` registration of op's Qiskit class (below the class)."""
        return _FROM_QISKIT[type(op)](self, op)

    def named(self, op):
        """Our gate for a Qiskit gate with a counterpart by name, else None."""
        name = op.name
        params = [expr_from_qiskit(p, self.params) for p in op.params] if name not in (
            "unitary", "diagonal", "ucry") else op.params
        if name in DIRECT_GATES:
            return gates.StandardGate(DIRECT_GATES[name], tuple(params))
        if name == "unitary":
            return gates.UnitaryGate(np.asarray(op.to_matrix()))
        if name == "diagonal":
            return gates.DiagonalGate(np.asarray([complex(x) for x in op.params]))
        if name == "ucry":
            return gates.UCRYGate(np.asarray([float(x) for x in op.params]))
        return None

    def defined(self, op):
        """A Qiskit gate as the sub-circuit of its definition."""
        name = op.name
        definition = op.definition
        if definition is None:
            raise ValueError(f"the Qiskit operation {name!r} has no definition and no counterpart here")
        sub = self.circuit(definition)
        if not sub.is_unitary():
            raise ValueError(f"the Qiskit instruction {name!r} is not unitary (its definition measures, "
                             "resets or branches); it has no counterpart here as a gate")
        return gates.CircuitGate(sub, name if _REGISTER_NAME.match(name) else None)

    def annotated(self, op):
        """An annotated operation: its base with the modifiers applied in order (inverse, controls in
        front, integer powers)."""
        from qiskit.circuit.annotated_operation import ControlModifier, InverseModifier, PowerModifier

        gate = self.gate(op.base_op)
        for m in op.modifiers:
            if isinstance(m, InverseModifier):
                gate = gate.inverse()
            elif isinstance(m, ControlModifier):
                gate = gates.ControlledGate.of(gate, m.num_ctrl_qubits, m.ctrl_state)
            elif isinstance(m, PowerModifier) and float(m.power).is_integer():
                power = int(m.power)
                gate = gates.PowerGate(gate if power >= 0 else gate.inverse(), abs(power))
            else:
                raise ValueError(f"the Qiskit annotated operation {op.name!r} has the modifier {m!r}, which "
                                 "has no counterpart here (inverse, control and integer powers convert)")
        return gate


def _control_flow_refused(name: str) -> ValueError:
    return ValueError(f"the Qiskit control-flow operation {name!r} has no counterpart here (only "
                      "if_test blocks without else convert, as conditions)")


def _no_clbits(op) -> None:
    if op.num_clbits:
        raise ValueError(f"the Qiskit instruction {op.name!r} acts on clbits; it has no counterpart here")


_FROM_QISKIT = FROM_QISKIT.table


@FROM_QISKIT.register(qcirc.Operation)
def _instruction_from_qiskit(conv, op):
    """Any other Qiskit instruction: as the sub-circuit of its definition, if it has one."""
    if getattr(op, "definition", None) is None:
        raise ValueError(f"the Qiskit operation {op.name!r} ({type(op).__name__}) has no counterpart here")
    _no_clbits(op)
    return conv.named(op) or conv.defined(op)


@FROM_QISKIT.register(qcirc.Gate)
def _gate_from_qiskit(conv, op):
    _no_clbits(op)
    return conv.named(op) or conv.defined(op)


@FROM_QISKIT.register(qcirc.ControlledGate)
def _controlled_from_qiskit(conv, op):
    """Qiskit's controlled gates: by name, else our ControlledGate of the converted base (but ``cu``,
    whose phase parameter gamma its base gate does not carry: its definition)."""
    _no_clbits(op)
    gate = conv.named(op)
    if gate is not None:
        return gate
    if op.name != "cu":
        gate = gates.ControlledGate.of(conv.gate(op.base_gate), op.num_ctrl_qubits, op.ctrl_state)
        if gate.num_qubits == op.num_qubits:
            return gate
    return conv.defined(op)


@FROM_QISKIT.register(qcirc.AnnotatedOperation)
def _annotated_from_qiskit(conv, op):
    _no_clbits(op)
    return conv.annotated(op)


@FROM_QISKIT.register(qcirc.ControlFlowOp)
def _control_flow_from_qiskit(conv, op):
    raise _control_flow_refused(op.name)


def _empty_like(qc) -> QuantumCircuit:
    """Our circuit with qc's registers (renamed where not an identifier), or flat when qc has loose or
    shared bits."""
    def covers(regs, bits):
        flat = [b for r in regs for b in r]
        return flat == list(bits)

    if covers(qc.qregs, qc.qubits) and covers(qc.cregs, qc.clbits):
        out = QuantumCircuit(name=qc.name if isinstance(qc.name, str) else None)
        for reg, cls in [(r, QuantumRegister) for r in qc.qregs] + [(r, ClassicalRegister) for r in qc.cregs]:
            taken = {r.name for r in out.qregs + out.cregs}
            ok = _REGISTER_NAME.match(reg.name) and reg.name not in taken
            name = reg.name if ok else fresh_name(out, "q" if cls is QuantumRegister else "c")
            out.add_register(cls(reg.size, name))
    else:
        out = QuantumCircuit(qc.num_qubits, qc.num_clbits, name=qc.name)
    return out


def _merge_powers(circuit: QuantumCircuit) -> QuantumCircuit:
    """Runs of one sub-circuit gate repeated on the same qubits as one PowerGate each."""
    data, out = circuit.data, []
    for inst in data:
        prev = out[-1] if out else None
        op = inst.operation
        if prev is not None and isinstance(op, gates.CircuitGate) and inst.is_unitary and prev.is_unitary \
                and prev.qubits == inst.qubits:
            base = prev.operation.base if isinstance(prev.operation, gates.PowerGate) else prev.operation
            if base is op:
                count = prev.operation.exponent + 1 if isinstance(prev.operation, gates.PowerGate) else 2
                out[-1] = Instruction(gates.PowerGate(op, count), inst.qubits)
                continue
        out.append(inst)
    circuit.data = out
    return circuit
