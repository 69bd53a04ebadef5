"""Instructions: an operation on integer qubit and clbit indices, maybe classically conditioned.

Kept apart from :mod:`statevector.circuit` so that the modules that rewrite and run instruction lists
(fusion, decomposition, simulation) need no circuit class: a circuit is anything with ``data`` (a list
of :class:`Instruction`) and ``num_qubits``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .classical import kind_of
from .gates import Gate

__all__ = ["Instruction", "InstructionSet"]


@dataclass(frozen=True)
class Instruction:
    """An operation on qubits and clbits (integer indices into the circuit), maybe conditioned.

    ``condition`` is ``None`` or ``(clbits, value)``: the operation acts only when the clbits (first
    one least significant) read ``value``.
    """

    operation: Gate
    qubits: tuple[int, ...]
    clbits: tuple[int, ...] = ()
    condition: tuple[tuple[int, ...], int] | None = None

    @property
    def name(self) -> str:
        return self.operation.name

    @property
    def kind(self) -> str:
        """``"gate"``, ``"barrier"``, ``"measure"`` or ``"reset"``."""
        return kind_of(self.operation)

    @property
    def is_unitary(self) -> bool:
        """True for an unconditioned gate; False for measure, reset, barrier and conditioned ops."""
        return self.condition is None and self.kind == "gate"


class InstructionSet:
    """The instructions one call appended (what Qiskit's gate methods return); ``c_if`` conditions them."""

    def __init__(self, circuit, indices: list[int]):  # circuit: the QuantumCircuit they were appended to
        self._circuit, self._indices = circuit, indices

    def c_if(self, classical, val: int) -> InstructionSet:
        """Apply these instructions only when ``classical`` (a register, a clbit or its index) reads
        ``val``."""
        cond = self._circuit._condition(classical, val)
        for i in self._indices:
            inst = self._circuit.data[i]
            if inst.condition is not None:
                raise ValueError(f"instruction {inst.name!r} already has a condition")
            self._circuit.data[i] = replace(inst, condition=cond)
        return self

    def __len__(self) -> int:
        return len(self._indices)

    def __getitem__(self, i: int) -> Instruction:
        return self._circuit.data[self._indices[i]]
