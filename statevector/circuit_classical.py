"""The classical half of :class:`~statevector.circuit.QuantumCircuit`: measure, reset, conditions,
``measure_all`` / ``measure_active``, ``remove_final_measurements`` and the unitary check (a mixin, so
that circuit.py stays the gate builder)."""

from __future__ import annotations

import contextlib
import itertools
from dataclasses import replace

import numpy as np

from .classical import ClassicalRegister, Clbit, Measure, NonUnitaryError, Reset, final_measurements
from .instruction import Instruction, InstructionSet

__all__ = ["ClassicalMethods", "map_clbits", "fresh_name"]


class ClassicalMethods:
    """Methods of QuantumCircuit that involve clbits (``self`` is a QuantumCircuit)."""

    def _resolve_clbits(self, carg) -> list[int]:
        """A clbit argument (int, Clbit, ClassicalRegister, or a list of those) as a list of indices."""
        if isinstance(carg, Clbit):
            return [self.find_bit(carg)]
        if isinstance(carg, ClassicalRegister):
            return [self.find_bit(c) for c in carg]
        if isinstance(carg, (list, tuple, range)):
            return [i for c in carg for i in self._resolve_clbits(c)]
        if isinstance(carg, (int, np.integer)) and not isinstance(carg, bool):
            c = int(carg)
            if not 0 <= c < self.num_clbits:
                raise IndexError(f"clbit index {c} is out of range for a circuit of {self.num_clbits} clbits")
            return [c]
        raise TypeError(f"expected a clbit index, Clbit or ClassicalRegister, got {carg!r}")

    def _condition(self, classical, val) -> tuple[tuple[int, ...], int]:
        bits = tuple(self._resolve_clbits(classical))
        if isinstance(val, bool):
            val = int(val)
        if not isinstance(val, (int, np.integer)) or not 0 <= val < 1 << len(bits):
            raise ValueError(f"condition value {val!r} must be an integer in 0..{(1 << len(bits)) - 1} "
                             f"for {len(bits)} clbit(s)")
        return bits, int(val)

    # ---- measurement, reset and conditions ------------------------------------------------------------
    def measure(self, qubit, cbit) -> InstructionSet:
        """Measure ``qubit`` (s) into ``cbit`` (s), pairwise (Qiskit's broadcasting)."""
        qs, cs = self._resolve(qubit), self._resolve_clbits(cbit)
        if len(qs) != len(cs):
            raise ValueError(f"measure needs as many clbits as qubits, got {len(qs)} qubit(s) {qs} and "
                             f"{len(cs)} clbit(s) {cs}")
        return InstructionSet(self, [self._add(Instruction(Measure(), (q,), (c,))) for q, c in zip(qs, cs)])

    def reset(self, qubit) -> InstructionSet:
        """Put ``qubit`` (s) in |0>."""
        return InstructionSet(self, [self._add(Instruction(Reset(), (q,))) for q in self._resolve(qubit)])

    def measure_all(self, inplace: bool = True, add_bits: bool = True):
        """A barrier, then every qubit measured: into a new register ``meas`` (``add_bits=True``) or
        into clbits 0..n-1 (``add_bits=False``). Returns the new circuit when ``inplace=False``."""
        target = self if inplace else self.copy()
        if add_bits:
            target.add_register(ClassicalRegister(target.num_qubits, fresh_name(target, "meas")))
            clbits = range(target.num_clbits - target.num_qubits, target.num_clbits)
        else:
            if target.num_clbits < target.num_qubits:
                raise ValueError(f"measure_all(add_bits=False) needs at least {target.num_qubits} clbits, "
                                 f"the circuit has {target.num_clbits}")
            clbits = range(target.num_qubits)
        target.barrier()
        target.measure(range(target.num_qubits), list(clbits))
        return None if inplace else target

    def measure_active(self, inplace: bool = True):
        """A barrier, then the qubits that some operation touches measured into a new register
        ``measure`` (Qiskit's ``measure_active``)."""
        target = self if inplace else self.copy()
        active = sorted({q for i in target.data if i.kind != "barrier" for q in i.qubits})
        if active:
            target.add_register(ClassicalRegister(len(active), fresh_name(target, "measure")))
            target.barrier(active)
            target.measure(active, list(range(target.num_clbits - len(active), target.num_clbits)))
        return None if inplace else target

    @contextlib.contextmanager
    def if_test(self, condition):
        """``with qc.if_test((creg, value)):`` -- the operations appended inside act only when ``creg``
        (a ClassicalRegister, Clbit or clbit index) reads ``value`` (Qiskit's ``if_test``, no else)."""
        if not isinstance(condition, tuple) or len(condition) != 2:
            raise TypeError(f"if_test takes a (register or clbit, value) pair, got {condition!r}")
        if self._pending_condition is not None:
            raise ValueError("nested if_test blocks are not supported")
        self._pending_condition = self._condition(*condition)
        try:
            yield self
        finally:
            self._pending_condition = None

    def is_unitary(self) -> bool:
        """True when the circuit has no measure, reset or classical condition (barriers allowed)."""
        return all(i.is_unitary or i.kind == "barrier" for i in self.data)

    def require_unitary(self, what: str) -> None:
        """Raise :class:`NonUnitaryError` naming the first non-unitary instruction, for ``what``."""
        for pos, i in enumerate(self.data):
            if not (i.is_unitary or i.kind == "barrier"):
                cond = " (conditioned)" if i.condition is not None else ""
                raise NonUnitaryError(
                    f"{what} needs a unitary circuit, but instruction {pos} is {i.name!r}{cond} on qubits "
                    f"{list(i.qubits)}; use remove_final_measurements() for a circuit that measures only at "
                    "the end, or statevector.Sampler to sample counts from it"
                )

    def remove_final_measurements(self, inplace: bool = True):
        """Remove the measurements (and barriers) at the end of the circuit, and the classical
        registers that no longer hold anything (Qiskit's ``remove_final_measurements``)."""
        target = self if inplace else self.copy()
        final = final_measurements(target.data, target.num_clbits)
        data = [i for k, i in enumerate(target.data) if k not in final]
        used = {c for i in data for c in i.clbits + (i.condition[0] if i.condition else ())}
        keep = [r for r in target.cregs if any(target.find_bit(c) in used for c in r)]
        old = {id(r): target._offsets[id(r)] for r in target.cregs}
        for r in target.cregs:
            del target._offsets[id(r)]
        target.cregs, target.num_clbits = [], 0
        remap = {}
        for r in keep:
            target.add_register(r)
            remap.update({old[id(r)] + j: target._offsets[id(r)] + j for j in range(r.size)})
        target.data = [map_clbits(i, remap) for i in data]
        return None if inplace else target



def fresh_name(circuit, base: str) -> str:
    """``base``, or ``base0``, ``base1``, ...: the first that no register of ``circuit`` is named."""
    names = {r.name for r in circuit.qregs + circuit.cregs}
    candidates = itertools.chain([base], (f"{base}{k}" for k in itertools.count()))
    return next(n for n in candidates if n not in names)


def map_clbits(inst: Instruction, remap: dict[int, int]) -> Instruction:
    if not inst.clbits and inst.condition is None:
        return inst
    cond = None if inst.condition is None else (tuple(remap[c] for c in inst.condition[0]), inst.condition[1])
    return replace(inst, clbits=tuple(remap[c] for c in inst.clbits), condition=cond)
