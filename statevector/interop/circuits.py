"""Circuits to and from Qiskit: :func:`from_qiskit` and :func:`to_qiskit` (needs the ``[qiskit]`` extra).

What maps, one to one: the standard gates both libraries name alike (``id x y z h s sdg t tdg sx sxdg rx
ry rz p u swap``, and Qiskit's ``i u1 u3`` as ``id p u``); controlled gates (Qiskit's ``ControlledGate``
s: ``cx cy cz ch cp crx cry crz ccx ccz cswap cs csdg csx c3sx mcx mcphase`` and ``gate.control(k,
ctrl_state=...)`` of any gate, annotated or not, with Qiskit's inverse and integer power modifiers too)
as :class:`~statevector.gates.ControlledGate`; ``unitary``, ``diagonal`` and ``ucry``; ``barrier``,
``measure``, ``reset``; ``if_test`` blocks with no ``else`` on a clbit or a register (as conditions);
registers (a name that is not an OpenQASM 2 identifier, as this package requires, gets a fresh one);
parameters and expressions (the same names and uuids, so a circuit from Qiskit binds with the user's own
Qiskit-named parameters; going to Qiskit, a plain parameter keeps its uuid and a vector element its
vector's name and its index). Every other Qiskit gate (``rxx``, ``ecr``, ``cu``, ``r``, a custom gate, a
``power``) becomes a :class:`~statevector.gates.CircuitGate` of its definition, converted recursively,
so it is exact though it is no longer one named gate; a run of one such gate repeated on the same qubits
(what ``QuantumCircuit.power(k)`` makes) becomes one :class:`~statevector.gates.PowerGate`. A global
phase (of the circuit or of a definition, where it matters under a control) becomes ``p(2 phi) rz(-2
phi)`` on the first qubit, which is ``e^(i phi) I``; ``delay`` is dropped (an ideal simulator idles
exactly). Refused with a ValueError naming it: control flow other than ``if_test`` without ``else``
(``for_loop``, ``while_loop``, ``switch_case``, ``box``), classical expressions as conditions, annotated
operations with a fractional power, ``initialize`` / ``state_preparation`` and any other non-unitary
instruction besides measure and reset, and expressions with functions this package has no counterpart
for.

:func:`to_qiskit` goes the other way: standard gates by name, controlled gates as ``base.control(k,
ctrl_state)``, sub-circuits as ``to_gate()``, powers as the base repeated, conditions as ``if_test``
(on one clbit or a whole register; other clbit sets are refused).

The converters live in :mod:`statevector.interop.qiskit_to_ours` and
:mod:`statevector.interop.ours_to_qiskit`, the parameter expressions both share in
:mod:`statevector.interop.expressions`; this module is the one place that says what maps.
"""

from __future__ import annotations

from .ours_to_qiskit import to_qiskit
from .qiskit_to_ours import DIRECT_GATES, from_qiskit

__all__ = ["from_qiskit", "to_qiskit", "DIRECT_GATES"]
