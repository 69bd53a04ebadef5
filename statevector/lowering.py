"""Lowering: a circuit's instruction list turned once into the arrays of a :class:`Program`.

A program is, per gate, an op code, up to :data:`MAX_GATE_QUBITS` qubits, a control mask and value and
an offset into one array of coefficients; :mod:`statevector.compiled_circuit` runs it in one compiled
loop. How each gate class lowers is its ``LOWER`` registration here (:mod:`statevector.ops`):

* a 1-qubit matrix (the standard gates, a 1-qubit ``unitary``), under any controls: X as a swap of
  pairs, a diagonal 2x2 (z s t rz p ...) as two scalings, a real 2x2 (h ry ...) in real arithmetic, any
  other in complex arithmetic;
* swap (and cswap ...), a k-qubit ``diagonal`` (``ucrz`` too), a k-qubit ``unitary`` (k <=
  :data:`MAX_DENSE_QUBITS`; the fused gates of :mod:`statevector.fusion` too) and ``ucry``, all under
  any controls;
* sub-circuits (inlined, controlled ones with their controls added to each gate) and barriers (dropped).

``LOWER`` is partial: a class it does not know (a power of a gate), an instruction that is not a plain
unitary gate (measurement, reset, a classical condition) or a gate on more qubits than the lowering
takes makes :func:`lower` return ``None`` with the reason in :func:`refusal`, and the numpy kernels run
the circuit instead.

A parameterised standard gate (``rx ry rz p u``, controlled or not) of a sweep keeps its op code and
reads its 2x2 from a *parameter slot* (``slot_of``; :func:`statevector.compiled_circuit.run_sweep`).
:func:`program_for` caches a circuit's program while its instruction list is unchanged.
"""

from __future__ import annotations

import functools
import threading
import weakref
from typing import NamedTuple

import numpy as np

from . import gates
from .apply_gate import standard_matrix
from .fusion import fuse
from .kernels.program import CPLX1, DENSE, DIAG, DIAG1, REAL1, SWAP, UCRY, X  # the op codes the loops read
from .ops import LOWER

__all__ = ["MAX_GATE_QUBITS", "MAX_DENSE_QUBITS", "SLOT_GATES", "Program", "lower", "refusal", "program_for"]

#: A lowered gate acts on at most this many qubits (targets; controls are a mask and do not count) ...
MAX_GATE_QUBITS = 16
#: ... and a dense k-qubit matrix on at most this many (its 2^k amplitudes gathered into scratch).
MAX_DENSE_QUBITS = 6

_LOWER = LOWER.table

#: The parameterised gates a slot may hold, and their codes in :func:`slot_matrices`.
SLOT_GATES = ("rx", "ry", "rz", "p", "u")


class Program(NamedTuple):
    """A lowered circuit: per gate ``code``, ``nq`` (number of qubits in ``qubits``), ``qubits``
    (``(gates, MAX_GATE_QUBITS)``), control ``mask`` and required ``value`` (bit masks of the state
    index), ``offset`` into ``coeffs`` and ``slot`` (-1, or the parameter slot whose matrix the gate
    reads); ``slots``: for each slot, the index of its gate in ``gate_slots`` order of the source."""

    num_qubits: int
    code: np.ndarray
    nq: np.ndarray
    qubits: np.ndarray
    mask: np.ndarray
    value: np.ndarray
    offset: np.ndarray
    slot: np.ndarray
    coeffs: np.ndarray
    num_slots: int
    width: np.ndarray  # per gate: 1 + the highest qubit it touches, controls included

    @property
    def num_gates(self) -> int:
        return int(self.code.size)


class _Refused(Exception):
    """What the lowering does not take (the message says what and why)."""


class _Builder:
    def __init__(self, n: int, slot_of=None):
        self.n = n
        self.code, self.nq, self.qubits, self.mask, self.value, self.offset, self.slot, self.width = \
            ([] for _ in range(8))
        self.coeffs: list = []  # every gate's coefficients, one flat list of complex numbers
        self.slot_of = slot_of  # id(instruction) -> slot index, for parameter sweeps
        self.num_slots = 0

    def gate(self, code, qubits, controls, ctrl_state, coeffs=(), slot=-1) -> None:
        qs = tuple(qubits)
        limit = MAX_DENSE_QUBITS if code == DENSE else MAX_GATE_QUBITS
        if len(qs) > limit:
            raise _Refused(f"a {'dense ' if code == DENSE else ''}gate on {len(qs)} qubits (the compiled "
                           f"path takes at most {limit})")
        every = qs + tuple(controls)
        if len(set(every)) != len(every) or any(not 0 <= q < self.n for q in every):
            raise _Refused(f"qubits {qs} and controls {tuple(controls)} are not distinct qubits of "
                           f"0..{self.n - 1}")
        mask = value = 0
        for j, c in enumerate(controls):
            mask |= 1 << c
            if (ctrl_state >> j) & 1:
                value |= 1 << c
        self.code.append(code)
        self.nq.append(len(qs))
        self.qubits.append(qs + (0,) * (MAX_GATE_QUBITS - len(qs)))
        self.mask.append(mask)
        self.value.append(value)
        self.width.append(max(every) + 1)
        self.offset.append(len(self.coeffs))
        self.slot.append(slot)
        self.coeffs.extend(coeffs.ravel().tolist() if isinstance(coeffs, np.ndarray) else coeffs)

    def matrix_1q(self, m: np.ndarray, qubit, controls, ctrl_state) -> None:
        code, coeffs = _classify_1q(m)
        if code is not None:  # (None: the identity)
            self.gate(code, (qubit,), controls, ctrl_state, coeffs)

    def program(self) -> Program:
        g = len(self.code)
        qubits = np.array(self.qubits, dtype=np.int64).reshape(g, MAX_GATE_QUBITS)
        coeffs = np.array(self.coeffs, dtype=complex)
        return Program(self.n, np.array(self.code, dtype=np.int64), np.array(self.nq, dtype=np.int64),
                       qubits, np.array(self.mask, dtype=np.int64), np.array(self.value, dtype=np.int64),
                       np.array(self.offset, dtype=np.int64), np.array(self.slot, dtype=np.int64),
                       np.ascontiguousarray(coeffs, dtype=complex), self.num_slots,
                       np.array(self.width, dtype=np.int64))


def _classify_1q(m: np.ndarray) -> tuple:
    """(op code, coefficients) of a 2x2 matrix: X, a diagonal (its two entries), a real or a complex
    2x2 (its four, row-major); code None for the identity."""
    a, b, c, d = (complex(v) for v in m.ravel())
    if b == 0 and c == 0:
        return (None, ()) if a == 1 and d == 1 else (DIAG1, (a, d))
    if a == 0 and d == 0 and b == 1 and c == 1:
        return X, ()
    real = not (a.imag or b.imag or c.imag or d.imag)
    return (REAL1 if real else CPLX1), (a, b, c, d)


@functools.lru_cache(maxsize=4096)
def _standard_1q(name: str, params: tuple) -> tuple:
    """:func:`_classify_1q` of a standard gate's matrix, once per (name, parameters)."""
    return _classify_1q(standard_matrix(name, params))


def _lower_op(b: _Builder, op, qubits, controls, ctrl_state, inst=None) -> None:
    try:
        lower_gate = _LOWER[type(op)]
    except TypeError:
        raise _Refused(f"{op.name!r} ({type(op).__name__}) is not lowered") from None
    lower_gate(op, b, qubits, controls, ctrl_state, inst)


@LOWER.register(gates.Barrier)
def _lower_nothing(op, b, qubits, controls, ctrl_state, inst) -> None:
    return


@LOWER.register(gates.ControlledGate)
def _lower_controlled(op, b, qubits, controls, ctrl_state, inst) -> None:
    k = op.num_ctrl_qubits
    _lower_op(b, op.base, qubits[k:], tuple(controls) + tuple(qubits[:k]),
              ctrl_state | (op.ctrl_state << len(controls)), inst)


@LOWER.register(gates.StandardGate)
def _lower_standard(op, b, qubits, controls, ctrl_state, inst) -> None:
    if op.name == "swap":
        b.gate(SWAP, qubits, controls, ctrl_state)
        return
    if op.name == "id":
        return
    if op.parameters:
        slot = b.slot_of.get(id(inst)) if b.slot_of is not None else None
        if slot is None or op.name not in SLOT_GATES:
            raise _Refused(f"gate {op.name!r} has unbound parameters")
        code = DIAG1 if op.name in ("rz", "p") else REAL1 if op.name == "ry" else CPLX1
        b.gate(code, qubits, controls, ctrl_state, slot=slot)
        return
    code, coeffs = _standard_1q(op.name, op.params)
    if code is not None:
        b.gate(code, qubits, controls, ctrl_state, coeffs)


@LOWER.register(gates.UnitaryGate)
def _lower_unitary(op, b, qubits, controls, ctrl_state, inst) -> None:
    if op.num_qubits == 1:
        b.matrix_1q(op.matrix, qubits[0], controls, ctrl_state)
    else:
        b.gate(DENSE, qubits, controls, ctrl_state, op.matrix)


@LOWER.register(gates.DiagonalGate, gates.UCRZGate)
def _lower_diagonal(op, b, qubits, controls, ctrl_state, inst) -> None:
    b.gate(DIAG, qubits, controls, ctrl_state, op.diag)


@LOWER.register(gates.UCRYGate)
def _lower_ucry(op, b, qubits, controls, ctrl_state, inst) -> None:
    half = 0.5 * op.angles
    b.gate(UCRY, qubits, controls, ctrl_state, np.cos(half) + 1j * np.sin(half))


@LOWER.register(gates.CircuitGate)
def _lower_circuit(op, b, qubits, controls, ctrl_state, inst) -> None:
    for sub in op.definition.data:
        if not getattr(sub, "is_unitary", True) and not isinstance(sub.operation, gates.Barrier):
            raise _Refused(f"sub-circuit {op.name!r} holds the non-unitary instruction {sub.name!r}")
        _lower_op(b, sub.operation, tuple(qubits[q] for q in sub.qubits), controls, ctrl_state)


_refusals: dict = {}


def lower(data, n: int, mapping=None, slot_of=None) -> Program | None:
    """The :class:`Program` of the instruction list ``data`` on an n-qubit state (circuit qubit q on
    state qubit ``mapping[q]``), or None when some instruction is not lowered (:func:`refusal` then
    says which and why). ``slot_of``: ``{id(instruction): slot}`` for the parameterised gates of a
    sweep (:func:`run_sweep`)."""
    b = _Builder(n, slot_of)
    if slot_of:
        b.num_slots = max(slot_of.values()) + 1
    try:
        for inst in data:
            op = inst.operation
            if not isinstance(op, gates.Barrier) and not getattr(inst, "is_unitary", True):
                raise _Refused(f"instruction {inst.name!r} is not a plain unitary gate")
            qubits = inst.qubits if mapping is None else tuple(mapping[q] for q in inst.qubits)
            _lower_op(b, op, qubits, (), 0, inst)
    except _Refused as exc:
        _refusals[threading.get_ident()] = str(exc)
        return None
    return b.program()


def refusal() -> str | None:
    """Why the last :func:`lower` on this thread returned None."""
    return _refusals.get(threading.get_ident())


# ---- the cache: a circuit lowered once ----------------------------------------------------------------
_cache: dict = {}  # id(circuit) -> (weak reference to it, {key: (snapshot, program, refusal)})


def circuit_entries(cache: dict, circuit) -> dict | None:
    """The entries of ``circuit`` in ``cache`` (``id(circuit) -> (weak reference, entries)``: circuits
    are mutable and unhashable, so keyed by identity, the entry dropped when the circuit is collected);
    None for an object without weak references. Shared by this module's programs and
    :func:`statevector.simulate.run_circuit`'s plans."""
    ident = id(circuit)
    hit = cache.get(ident)
    if hit is not None and hit[0]() is circuit:
        return hit[1]
    try:
        ref = weakref.ref(circuit, lambda _, k=ident: cache.pop(k, None))
    except TypeError:
        return None
    entries: dict = {}
    cache[ident] = (ref, entries)
    return entries


def program_for(circuit, n: int, mapping=None, fusion: bool = False,
                fusion_max_qubits: int | None = None) -> Program | None:
    """:func:`lower` of ``circuit.data`` (first fused by :func:`statevector.fusion.fuse` if ``fusion``,
    its dense groups on at most ``fusion_max_qubits`` qubits: None for fuse's own choice), cached on
    ``circuit`` while its instruction list holds the same instruction objects (a snapshot, compared
    item by item: identical objects compare at once), so a circuit run many times is lowered once. A
    refusal is cached too (None)."""
    key = (n, None if mapping is None else tuple(mapping), fusion, fusion_max_qubits if fusion else None)
    snapshot = tuple(circuit.data)
    entries = circuit_entries(_cache, circuit)  # None: lowered every time
    if entries is not None:
        hit = entries.get(key)
        if hit is not None and hit[0] == snapshot:
            if hit[1] is None:
                _refusals[threading.get_ident()] = hit[2]
            return hit[1]
    data = snapshot
    if fusion:
        data = fuse(snapshot, circuit.num_qubits, max_qubits=fusion_max_qubits)
    prog = lower(data, n, mapping)
    if entries is not None:
        entries[key] = (snapshot, prog, None if prog is not None else refusal())
    return prog
