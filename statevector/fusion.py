"""Gate fusion: runs of small gates merged into few dense unitaries before simulation.

:func:`fuse` rewrites a list of instructions (a circuit's ``data``) into an equivalent one:

* gates are collected into *open groups*, each on a set of at most ``max_qubits`` qubits; the open
  groups act on disjoint qubits, so they commute with each other and with whatever is emitted while
  they stay open. A gate joins (and merges) the open groups it touches when the union stays within
  ``max_qubits`` (maximal runs); otherwise the largest of those groups are emitted until the rest
  fits. By default the pass plans with every bound 2..:data:`MAX_QUBITS` and keeps the cheapest plan;
* a group is emitted as one :class:`UnitaryGate` on its qubits (its matrix built by running the group's
  gates on the identity with the simulator's own kernels) when the cost model says the dense
  application is cheaper than the gates one by one, else as its original gates; a group of diagonal
  gates becomes one :class:`DiagonalGate` (on up to ``max_diagonal_qubits`` qubits);
* only plain unitary gates are fused (:func:`is_fusable`: standard gates, explicit unitaries,
  diagonals, ucry, and those under controls); a gate on more qubits than ``max_qubits`` (a
  multi-controlled X, say) is kept as it is, so its control structure still reaches the kernels;
* an uncontrolled sub-circuit (:class:`CircuitGate`) is inlined first, its gates mapped onto the
  circuit's qubits, so that its gates fuse with their neighbours;
* anything else (barriers, controlled sub-circuits, powers, and any instruction that is not a plain
  unitary gate: measurements, resets, gates under a classical condition, i.e. every instruction whose
  ``is_unitary`` is False) is a fusion barrier: the open groups on its qubits (on all qubits for a
  barrier or a non-unitary instruction) are emitted before it.

A plan estimated less than :data:`MIN_GAIN` cheaper than the gates unfused is dropped (the
instructions come back as they are, sub-circuits inlined). The cost model (:func:`dense_cost`,
:func:`gate_cost`) is in microseconds on one core, from the
measurements in ``benchmarks/README.md``: a call overhead plus a per-amplitude cost that grows with
the number of qubits of the dense matrix.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from . import gates
from .apply_gate import apply_leaf, standard_matrix
from .instruction import Instruction
from .ops import FUSION

__all__ = ["fuse", "plan_costs", "PlanCosts", "FusionInfo", "fusion_info", "is_fusable", "is_diagonal",
           "dense_cost", "gate_cost", "MAX_QUBITS", "MAX_DIAGONAL_QUBITS", "MIN_GAIN"]

#: Largest dense group the pass plans with (it tries every bound 2..MAX_QUBITS, see fuse).
MAX_QUBITS = 5
#: Default largest merged diagonal (qubits); a diagonal costs one broadcast pass whatever its size.
MAX_DIAGONAL_QUBITS = 10

#: Microseconds: the Python overhead of one kernel call; ns per amplitude of the dense kernel on k
#: qubits (k = 1..5, then doubling per qubit) and of the structured kernels, per amplitude the kernel
#: touches (2^(n - controls)). Recalibrated at 15, 18 and 20 qubits once the compiled 1-qubit loops
#: had made the unfused gates 3-5x cheaper than the first calibration (medians at 18 qubits, BLAS on
#: one thread: 1-qubit 1.4-2.3 ns, cx 1.5 and cz 1.2 per touched amplitude, rz 1.5, dense 2-5 qubits
#: 3.7, 4.8, 6.5, 8.9; benchmarks/README.md, "Generated benchmark circuits"). From
#: DENSE_LARGE_QUBITS on the state leaves the cache and the blocked dense kernel (gather, GEMM,
#: scatter) costs 3-6x more per amplitude while the in-place 1-qubit loops do not (medians at 19-21
#: qubits: dense 2 qubits 4.2-13.5 ns, 5 qubits 25-32 ns; 1-qubit 1.4-1.6 ns): DENSE_NS_LARGE. Dense
#: groups now pay only where they replace several passes, as a run of 1-qubit gates on one qubit does.
CALL_US = 12.0
DENSE_NS = (1.8, 3.7, 4.8, 6.5, 8.9)
DENSE_NS_LARGE = (1.8, 10.0, 15.0, 21.0, 28.0)
DENSE_LARGE_QUBITS = 19
GATE_NS = {"1q": 1.8, "x": 1.5, "diag": 1.4, "other": 3.7}
#: The pass keeps the instructions as they are unless its best plan is estimated at least this much
#: cheaper than the gates unfused (the model's error is tens of percent; below that margin building
#: the matrices and reordering the gates is not a measured gain: benchmarks/README.md).
MIN_GAIN = 0.1


def dense_cost(k: int, n: int) -> float:
    """Estimated microseconds of one dense k-qubit matrix on an n-qubit state."""
    table = DENSE_NS_LARGE if n >= DENSE_LARGE_QUBITS else DENSE_NS
    per = table[k - 1] if k <= len(table) else table[-1] * 2 ** (k - len(table))
    return CALL_US + per * (1 << n) * 1e-3


class FusionInfo(NamedTuple):
    """What the pass needs of a fusable gate (the ``FUSION`` registrations below, one per gate class;
    None for a gate that is not fusable)."""

    diagonal: bool  #: diagonal by construction (not by inspecting a matrix)
    kind: str  #: its unfused cost class in :data:`GATE_NS`
    controls: int  #: controls that shrink the slice it touches
    one_qubit: np.ndarray | None = None  #: the 2x2 matrix of an uncontrolled 1-qubit gate, else None
    key: tuple | None = None  #: a hashable key of a standard gate (possibly controlled), else None


_FUSION = FUSION.table


def fusion_info(op) -> FusionInfo | None:
    """The :class:`FusionInfo` of ``op``, None if the pass must not merge it."""
    return _FUSION[type(op)](op)


@FUSION.register(gates.StandardGate)
def _standard_info(op):
    return _standard_info_of(op.name, op.params)


@functools.lru_cache(maxsize=4096)
def _standard_info_of(name: str, params: tuple) -> FusionInfo:
    """:func:`_standard_info`, built once per (name, parameters): the pass asks twice per gate."""
    gate = gates.StandardGate(name, params)
    diagonal, one = gate.is_diagonal, gate.num_qubits == 1
    kind = "diag" if diagonal else "x" if name in ("x", "swap") else "1q" if one else "other"
    return FusionInfo(diagonal, kind, 0, standard_matrix(name, params) if one else None, (name, params))


@FUSION.register(gates.UnitaryGate)
def _unitary_info(op):
    one = op.num_qubits == 1
    return FusionInfo(False, "1q" if one else "other", 0, op.matrix if one else None)


@FUSION.register(gates.UCRYGate)
def _ucry_info(op):
    return FusionInfo(False, "1q" if op.num_qubits == 1 else "other", 0)


@FUSION.register(gates.DiagonalGate, gates.UCRZGate)
def _diagonal_info(op):
    return FusionInfo(True, "diag", 0)


@FUSION.register(gates.ControlledGate)
def _controlled_info(op):
    base = _FUSION[type(op.base)](op.base)
    if base is None:
        return None
    if base.key is not None:  # a controlled standard gate (cx, cz, ccx, ...): built once
        return _controlled_standard_info(base.key, base.diagonal, base.kind, op.num_ctrl_qubits,
                                         op.ctrl_state)
    return FusionInfo(base.diagonal, base.kind, base.controls + op.num_ctrl_qubits)


@functools.lru_cache(maxsize=4096)
def _controlled_standard_info(key: tuple, diagonal: bool, kind: str, k: int, ctrl_state: int) -> FusionInfo:
    return FusionInfo(diagonal, kind, k, None, key + (k, ctrl_state))


@FUSION.register(gates.Barrier, gates.CircuitGate, gates.PowerGate)
def _not_fusable(op):
    return None


def is_diagonal(op: gates.Gate) -> bool:
    """True for gates whose matrix is diagonal by construction (not by inspecting a matrix)."""
    info = fusion_info(op)
    return info is not None and info.diagonal


def is_fusable(op) -> bool:
    """True for a plain unitary gate the pass may merge (anything else is a fusion barrier)."""
    return fusion_info(op) is not None


def gate_cost(op: gates.Gate, n: int, info: FusionInfo | None = None) -> float:
    """Estimated microseconds of applying the fusable ``op`` unfused on an n-qubit state (controls
    shrink it)."""
    info = info or fusion_info(op)
    return CALL_US + GATE_NS[info.kind] * (1 << max(n - info.controls, 0)) * 1e-3


class _Group:
    __slots__ = ("qubits", "insts", "diagonal", "cost")

    def __init__(self, inst, diagonal: bool, cost: float):
        self.qubits = set(inst.qubits)
        self.insts = [inst]
        self.diagonal = diagonal
        self.cost = cost  # sum of the members' unfused costs


def _fused_matrix(group: _Group, qubits: list[int]) -> np.ndarray:
    """The group's unitary (index ``sum_j b(qubits[j]) 2^j``), or its diagonal for a diagonal group.

    Runs of 1-qubit gates on one qubit are multiplied as 2x2 matrices first; each product and each
    other gate is then applied with the simulator's own kernels to the identity."""
    k = len(qubits)
    local = {q: j for j, q in enumerate(qubits)}
    if group.diagonal:
        vec = np.ones(1 << k, dtype=complex)
        for inst in group.insts:
            apply_leaf(vec, k, inst.operation, tuple(local[q] for q in inst.qubits))
        return vec
    # U row-major is a 2k-qubit "state" whose high k qubits are the row index, so a kernel applies a
    # gate to all columns at once (on the row qubits j + k). A pending run of 1-qubit gates on row bit j
    # is one batched 2x2 product over the rows seen as (higher bits, bit j, lower bits and columns); a
    # standard gate whose action is a row permutation or scaling (cx, cz, swap, ...: cached) one pass
    dim = 1 << k
    u = np.eye(dim, dtype=complex)
    pending: dict[int, np.ndarray] = {}

    def flush(j: int) -> np.ndarray:
        return np.matmul(pending.pop(j), u.reshape(1 << (k - 1 - j), 2, dim << j)).reshape(dim, dim)

    for inst in group.insts:
        js = tuple(local[q] for q in inst.qubits)
        info = fusion_info(inst.operation)
        g = info.one_qubit
        if g is not None:
            pending[js[0]] = g if js[0] not in pending else g @ pending[js[0]]
            continue
        for j in js:
            if j in pending:
                u = flush(j)
        key = info.key
        kind, data = _embedded(key, js, k) if key is not None else ("", None)
        if kind == "perm":
            u = u[data]
        elif kind == "diag":
            u *= data[:, None]
        else:
            apply_leaf(u.ravel(), 2 * k, inst.operation, tuple(j + k for j in js))
    for j in list(pending):
        u = flush(j)
    return u


def _gate_key(op):
    """A hashable key of a standard gate (possibly controlled), else None."""
    info = fusion_info(op)
    return None if info is None else info.key


def _embed(op, js: tuple, k: int) -> tuple:
    """The action of ``op`` on local qubits ``js`` of k as ``("perm", src)`` (``(E U)[r] = U[src[r]]``),
    ``("diag", d)`` or ``("dense", None)``; E built with the simulator's own kernel on the identity."""
    dim = 1 << k
    cols = np.eye(dim, dtype=complex).ravel()
    apply_leaf(cols, 2 * k, op, js)
    e = cols.reshape(dim, dim).T
    if np.count_nonzero(e) == dim:
        src = np.argmax(e != 0, axis=1)  # the one column each row reads
        if np.all(e[np.arange(dim), src] == 1):
            return "perm", src
        if np.array_equal(src, np.arange(dim)):
            return "diag", np.ascontiguousarray(e.diagonal())
    return "dense", None


@functools.lru_cache(maxsize=4096)
def _embedded(key, js: tuple, k: int) -> tuple:
    """:func:`_embed` of the standard gate that ``key`` (:func:`_gate_key`) names, built once (read-only)."""
    base = gates.StandardGate(key[0], key[1])
    kind, data = _embed(base if len(key) == 2 else gates.ControlledGate.of(base, key[2], key[3]), js, k)
    if data is not None:
        data.setflags(write=False)
    return kind, data


def _emitted_cost(group: _Group, n: int) -> float:
    if len(group.insts) == 1:
        return group.cost
    if group.diagonal:
        return min(group.cost, CALL_US + GATE_NS["diag"] * (1 << n) * 1e-3)
    return min(group.cost, dense_cost(len(group.qubits), n))


def _materialise(item, n: int, out: list, memo: dict) -> None:
    """Append an instruction, or a group as one fused gate (or as its gates where that is cheaper).

    ``memo`` holds the fused gates built so far in this pass, by the group's gates (the objects
    themselves, alive for the whole pass) and their positions on the group's sorted qubits: a repeated
    block (the iterations of a Grover search, the layers of an ansatz) builds its matrices once."""
    if not isinstance(item, _Group):
        out.append(item)
    elif len(item.insts) == 1 or _emitted_cost(item, n) >= item.cost:
        out.extend(item.insts)
    else:
        qubits = sorted(item.qubits)
        local = {q: j for j, q in enumerate(qubits)}
        key = (item.diagonal, tuple((id(i.operation), tuple(local[q] for q in i.qubits)) for i in item.insts))
        gate = memo.get(key)
        if gate is None:
            mat = _fused_matrix(item, qubits)
            gate = memo[key] = gates.DiagonalGate(mat) if item.diagonal else gates.UnitaryGate(mat, "fused")
        out.append(Instruction(gate, tuple(qubits)))


def inline(data):
    """The instructions with every uncontrolled :class:`CircuitGate` replaced by its definition's
    instructions (recursively), mapped onto the outer qubits; everything else as it is."""
    for inst in data:
        op = getattr(inst, "operation", None)
        if isinstance(op, gates.CircuitGate) and getattr(inst, "is_unitary", True):  # not a conditioned one
            for sub in inline(op.definition.data):
                yield Instruction(sub.operation, tuple(inst.qubits[q] for q in sub.qubits))
        else:
            yield inst


def _check_limit(name: str, val) -> None:
    if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or not 1 <= val <= 12:
        raise ValueError(f"{name} must be an integer in 1..12, got {val!r}")


def fuse(data, num_qubits: int, max_qubits: int | None = None,
         max_diagonal_qubits: int = MAX_DIAGONAL_QUBITS) -> list:
    """An instruction list equal to ``data`` (a circuit's instructions on ``num_qubits`` qubits) with
    runs of small gates fused; see the module docstring. ``max_qubits`` bounds a dense group; by
    default the pass plans with every bound 2..:data:`MAX_QUBITS` and keeps the plan of least
    estimated cost (planning is cheap; only the kept plan's matrices are built)."""
    if max_qubits is not None:
        _check_limit("max_qubits", max_qubits)
    _check_limit("max_diagonal_qubits", max_diagonal_qubits)
    insts = [_classify(inst, num_qubits) for inst in inline(data)]
    if sum(1 for item in insts if item[1] == _FUSE) < 2:  # nothing to merge: skip the planning
        return [item[0] for item in insts]
    items, cost = _best_plan(insts, num_qubits, max_qubits, max_diagonal_qubits)
    if cost > (1.0 - MIN_GAIN) * sum(item[4] for item in insts):  # not worth building: as they are
        return [item[0] for item in insts]
    out: list = []
    memo: dict = {}
    for item in items:
        _materialise(item, num_qubits, out, memo)
    return out


def _best_plan(insts, n, max_qubits, max_diagonal_qubits) -> tuple[list, float]:
    bounds = range(2, MAX_QUBITS + 1) if max_qubits is None else (max_qubits,)
    return min((_plan(insts, n, k, max_diagonal_qubits) for k in bounds), key=lambda p: p[1])


class PlanCosts(NamedTuple):
    """Estimated microseconds of an instruction list (:func:`plan_costs`)."""

    unfused: float  #: the fusable gates one by one
    fused: float  #: as :func:`fuse` would emit them (its kept plan, or the gates where it drops the plan)
    calls: float  #: the part of ``unfused`` that is the kernels' per-call overhead (:data:`CALL_US` a gate)
    dense: float  #: the part of ``unfused`` that is the kernel time of gates of kind "other" (dense k-qubit)
    light: float  #: as ``fuse(..., max_qubits=1)`` would emit them (runs on one qubit and diagonals merged)
    light_calls: float  #: the part of ``light`` that is per-call overhead (:data:`CALL_US` an emitted gate)
    complex_1q: float  #: the part of ``unfused`` that is uncontrolled 1-qubit gates with complex entries


def plan_costs(data, num_qubits: int) -> PlanCosts:
    """The :class:`PlanCosts` of ``data`` on a ``num_qubits``-qubit state (the cost model above)."""
    insts = [_classify(inst, num_qubits) for inst in inline(data)]
    fusable = [item for item in insts if item[1] == _FUSE]
    unfused = sum(item[4] for item in insts)
    fused = light = unfused
    light_calls = CALL_US * len(fusable)
    if len(fusable) >= 2:
        fused = _best_plan(insts, num_qubits, None, MAX_DIAGONAL_QUBITS)[1]
        if fused > (1.0 - MIN_GAIN) * unfused:
            fused = unfused
        items, cost = _plan(insts, num_qubits, 1, MAX_DIAGONAL_QUBITS)
        if cost <= (1.0 - MIN_GAIN) * unfused:
            light = cost
            merged = sum(len(it.insts) - 1 for it in items if isinstance(it, _Group)
                         and len(it.insts) > 1 and _emitted_cost(it, num_qubits) < it.cost)
            light_calls = CALL_US * (len(fusable) - merged)
    infos = [_FUSION[type(item[0].operation)](item[0].operation) for item in fusable]
    dense = sum(item[4] - CALL_US for item, info in zip(fusable, infos) if info.kind == "other")
    complex_1q = sum(item[4] - CALL_US for item, info in zip(fusable, infos)
                     if info.one_qubit is not None and not info.diagonal and np.any(info.one_qubit.imag != 0))
    return PlanCosts(unfused, fused, CALL_US * len(fusable), dense, light, light_calls, complex_1q)


_BARRIER, _KEEP, _FUSE = 0, 1, 2


def _classify(inst, n: int) -> tuple:
    """(instruction, kind, diagonal, number of qubits, unfused cost), computed once for every plan."""
    op = getattr(inst, "operation", None)
    if not isinstance(op, gates.Gate) or isinstance(op, gates.Barrier) \
            or not getattr(inst, "is_unitary", True):
        return inst, _BARRIER, False, 0, 0.0  # a conditioned gate too: it must not merge
    info = _FUSION[type(op)](op)
    if info is None:
        return inst, _KEEP, False, op.num_qubits, 0.0
    return inst, _FUSE, info.diagonal, op.num_qubits, gate_cost(op, n, info)


def _plan(insts, n: int, max_qubits: int, max_diagonal_qubits: int) -> tuple[list, float]:
    """The greedy grouping with dense groups of at most ``max_qubits``: instructions and groups in
    emission order, and the estimated cost of the fusable part."""
    out: list = []
    total = 0.0
    owner: dict[int, _Group] = {}  # qubit -> its open group

    def flush(groups) -> None:
        nonlocal total
        for g in groups:
            for q in g.qubits:
                del owner[q]
            total += _emitted_cost(g, n)
            out.append(g)

    for inst, kind, diag, nq, cost in insts:
        if kind == _BARRIER:
            flush(list(dict.fromkeys(owner.values())))  # every open group, in opening order
            out.append(inst)
            continue
        limit = max_diagonal_qubits if diag else max_qubits
        if kind == _KEEP or nq > limit:
            flush(list(dict.fromkeys(owner[q] for q in inst.qubits if q in owner)))
            total += cost
            out.append(inst)
            continue
        if nq == 1:  # the common case, one group touched or none: no width arithmetic
            g = owner.get(inst.qubits[0])
            if g is None:
                owner[inst.qubits[0]] = _Group(inst, diag, cost)
                continue
            merged_diag = diag and g.diagonal
            if len(g.qubits) <= min(limit, max_diagonal_qubits if merged_diag else max_qubits):
                g.insts.append(inst)
                g.cost += cost
                g.diagonal = merged_diag
                continue
        touched = []
        for q in inst.qubits:
            g = owner.get(q)
            if g is not None and g not in touched:
                touched.append(g)
        if not touched:
            group = _Group(inst, diag, cost)
            for q in inst.qubits:
                owner[q] = group
            continue
        width = len(inst.qubits) + sum(len(g.qubits) for g in touched) \
            - sum(1 for q in inst.qubits if q in owner)
        while touched and width > limit:
            big = max(touched, key=lambda g: len(g.qubits))  # emit the largest until the rest fits
            touched.remove(big)
            width -= len(big.qubits) - sum(1 for q in inst.qubits if q in big.qubits)
            flush([big])
        merged_diag = diag and all(g.diagonal for g in touched)
        if touched and width <= (max_diagonal_qubits if merged_diag else max_qubits):
            # maximal runs: merge whenever the union fits (the emission decides); the first group
            # touched takes in the others (disjoint, so their order between them does not matter)
            group = touched[0]
            for g in touched[1:]:
                group.qubits |= g.qubits
                group.insts.extend(g.insts)
                group.cost += g.cost
            group.qubits.update(inst.qubits)
            group.insts.append(inst)
            group.cost += cost
            group.diagonal = merged_diag
        else:
            flush(touched)
            group = _Group(inst, diag, cost)
        for q in group.qubits:
            owner[q] = group
    flush(list(dict.fromkeys(owner.values())))
    return out, total
