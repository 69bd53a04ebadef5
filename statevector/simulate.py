"""Running circuits: dispatch each instruction to the cheapest exact kernel of :mod:`statevector.kernels`.

Three methods, all exact and tested against each other:

* ``"fast"`` (default): the circuit is first fused (:mod:`statevector.fusion`); structured kernels; a
  (controlled) power of a sub-circuit on few qubits is applied through the sub-circuit's unitary raised
  to that power (repeated squaring), instead of walking the sub-circuit gate by gate ``exponent``
  times; and a run of consecutive (controlled) powers of one sub-circuit on the same qubits, as in
  phase estimation, goes through its eigendecomposition ``U = V D V^dagger``: since ``V^dagger V = I``
  on every control branch, the run is ``V . prod_j C-D^(e_j) . V^dagger``, two dense applications and
  one diagonal pass per power (:mod:`statevector.powers`: :func:`~statevector.powers.eigen_route`,
  with a guard that falls back when U's eigendecomposition does not reproduce U to 1e-12), on the few
  eigen-rows that hold the state where the rest are empty to
  :data:`~statevector.powers.EIGEN_DROP_TOL`; and while
  the gates so far touch only the lowest w qubits of a state that is zero beyond its first 2^w
  amplitudes (|0...0>), they run on that prefix alone (:func:`run_circuit`);
* ``"gates"``: the same kernels, every sub-circuit and power walked gate by gate;
* ``"dense"``: the reference path, every top-level instruction through its full matrix (built by
  :func:`statevector.apply_gate.reference_matrix`, gate by gate) and :func:`apply_dense`.

One gate onto a state is :func:`statevector.apply_gate.apply_operation` (re-exported here).
"""

from __future__ import annotations

import contextlib
import weakref
from typing import NamedTuple

import numpy as np

from . import compiled_circuit, first_touch, lowering, powers
from .apply_gate import apply_operation, flat_size, refuse_composite, standard_matrix
from .blas import blas_threads
from .fusion import fuse, plan_costs
from .gates import Gate, PowerGate
from .instruction import Instruction
from .kernels import apply_matrix
from .limits import check_gate_count
from .memory import KERNEL_OVERHEAD, check_amplitudes
from .ops import APPLY

__all__ = ["METHODS", "FUSION_THRESHOLD", "run_circuit", "apply_operation", "unitary", "flat_size",
           "standard_matrix", "MAX_OPERATOR_QUBITS", "OPERATOR_PEAK_COPIES"]

METHODS = ("fast", "gates", "dense")

#: Unitaries (``Operator``, :func:`unitary`) are built for at most this many qubits (a 2^n x 2^n matrix).
MAX_OPERATOR_QUBITS = 13
#: Peak of building a unitary, in copies of its 4^n complex128 entries (tests/statevector/test_memory.py).
OPERATOR_PEAK_COPIES = 2.25  # measured 2.0-2.04 since the block-wise dense kernels (was 3)

_unitary_cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: ``run_circuit`` holds OpenBLAS to one thread from this state size on (below it the kernels' BLAS
#: calls are too small to be threaded, and setting the pool twice per call costs more than a gate).
BLAS_PIN_MIN_QUBITS = 12
#: Fusion is on by default from this state size on (Aer's ``fusion_threshold``, also 14): below it,
#: planning and building the fused matrices cost more than the kernel calls they save (fusion on /
#: off 1.3-1.9x slower at 4-12 qubits on six circuit shapes, 1.34x faster at 14 and 2.1x at 16;
#: ``benchmarks/bench_fusion_threshold.py``).
FUSION_THRESHOLD = 14
#: ... and a circuit of at most this many gates per qubit (sub-circuits counted by their gates) runs
#: unfused: planning cost more than it saved on GHZ, Bernstein-Vazirani, Deutsch-Jozsa and graph-state
#: files at 16 qubits (fusion on / off 1.5-3.7x, MQT Bench, benchmarks/README.md), where no qubit sees
#: a run of gates to merge.
FUSION_MIN_GATES_PER_QUBIT = 2

#: Above the compiled program's own default (:data:`statevector.compiled_circuit.MAX_QUBITS` qubits) and
#: up to this many, ``run_circuit(compiled=None, fusion=None)`` runs a circuit through the compiled
#: program with its own light fusion (:data:`COMPILED_FUSION_MAX_QUBITS`) where :func:`_compiled_pays`
#: says so, else on the numpy kernels (fused by default). The compiled program splits the state over
#: ``statevector.threads``' threads from :data:`statevector.compiled_circuit.THREADS_MIN_QUBITS` (20)
#: on, the numpy path's 1-qubit loops from :data:`statevector.kernels.compiled.LOOP_THREADS_MIN_QUBITS`
#: (23). Measured up to 24 qubits (benchmarks/README.md, "Generated benchmark circuits", 24 qubits; one
#: thread, loaded): the light plan took 0.24-0.79x the numpy path's time on 19 of the 20 MQT Bench files
#: where the estimate chose it (multiplier 1.15x), and the estimate kept the numpy path for ae (0.90x)
#: and bmw_quark_copula (2.0x); not above 24 (unmeasured: 26 qubits is a 1 GB state).
COMPILED_MAX_QUBITS = 24
#: ... fusing there only runs of 1-qubit gates on one qubit (dense groups of this many qubits) and runs of
#: diagonals (one pass each in the compiled loop): a dense multi-qubit group it would apply amplitude by
#: amplitude through a gather. On the MQT Bench files at 16 and 20 qubits this light plan took 0.4-1.0x
#: the CPU time of the compiled program unfused (grover 16 0.45, the QFT family 0.4-0.6; ghz 20, which
#: has no run to merge, 1.15: noise).
COMPILED_FUSION_MAX_QUBITS = 1
#: ... where the compiled program's estimate (the light plan's kernel time, no per-call overhead) is
#: below this multiple of the numpy path's (the fused plan's, or the gates unfused where fusion is off or
#: dropped). Read from the MQT Bench files at 16 and 20 qubits (benchmarks/README.md, "Generated
#: benchmark circuits"), once the compiled loops visited only the control-satisfied runs: the light plan
#: measured 0.2-1.0x the numpy path's CPU time on the 39 of 46 files whose estimates were 0.77-1.83 with
#: the weights below; the estimates of 1.96-4.94 were ae 16 and 20 (measured 1.2-1.3x), bmw_quark_copula
#: (2.1-4.1x), multiplier 16 (1.03x), modular_adder 16 and vqe_su2 16 (0.9x, 0.7x: two gains left).
COMPILED_GAIN = 1.9
#: ... with the dense multi-qubit gates (cost kind "other") weighed this much more in the compiled
#: program's estimate: it applies them amplitude by amplitude through a gather, the numpy kernels through
#: BLAS (bmw_quark_copula, 180 two-qubit unitaries: the compiled program unfused 1.2x the numpy kernels
#: unfused at 16 qubits and 1.27x at 20).
COMPILED_DENSE_WEIGHT = 2.0
#: ... and the uncontrolled 1-qubit gates with complex entries (u, u2, sx, ...) this much more: the compiled
#: loop's complex 2x2 took 2.5-3.5x its real one at 16 qubits (83-99 against 21-39 us a gate), where the
#: numpy path merges them into dense groups (ae: 1.2-1.3x slower on the compiled program at 16 and 20
#: qubits without this weight).
COMPILED_COMPLEX_WEIGHT = 2.0

def _unitary(op) -> np.ndarray:
    """The unitary of a gate, computed once per gate object by the simulator itself (read-only)."""
    if op not in _unitary_cache:
        mat = unitary(op)
        mat.setflags(write=False)
        _unitary_cache[op] = mat
    return _unitary_cache[op]


def _apply_power_run(psi, n, run, mapping, low: int | None = None) -> bool:
    """A run of :func:`statevector.powers.power_runs` through its base's eigendecomposition; False
    (nothing done) where the eigen route's guard refuses it."""
    base = run[0][0][0]
    return powers.apply_power_run(psi, n, run, mapping, powers.eigen_route(base, _unitary(base)), low)


@APPLY.register(PowerGate)
def _apply_power(psi, n, op, qubits, controls, ctrl_state, method) -> None:
    """``APPLY`` of a power: through the base's matrix power (``"fast"``, where
    :func:`statevector.powers.use_matrix_power` says so), else the base ``exponent`` times."""
    refuse_composite(op, method)
    if method == "fast" and powers.use_matrix_power(op, 1 << (n - op.num_qubits - len(controls)),
                                                    op.base in _unitary_cache):
        apply_matrix(psi, n, powers.power_matrix(op, _unitary(op.base)), qubits, controls, ctrl_state)
        return
    check_gate_count(op.exponent * flat_size(op.base), f"walking {op.name} gate by gate")
    base = op.base
    kernel = APPLY.table[type(base)]
    for _ in range(op.exponent):
        kernel(psi, n, base, qubits, controls, ctrl_state, method)


def run_circuit(circuit, psi: np.ndarray, method: str = "fast", qubits=None, fusion=None,
                compiled=None) -> np.ndarray:
    """Run ``circuit`` on the vector ``psi`` in place (on ``qubits`` of it if given); return ``psi``.

    ``fusion`` (default: on for ``"fast"`` on a state of at least :data:`FUSION_THRESHOLD` qubits and a
    circuit of more than :data:`FUSION_MIN_GATES_PER_QUBIT` gates per qubit, off otherwise; True or
    False forces it) first merges runs of small gates with
    :func:`statevector.fusion.fuse`. ``compiled`` (``"fast"`` only; default: on a state of at most
    :data:`statevector.compiled_circuit.MAX_QUBITS` qubits when numba is installed; True requires it,
    False turns it off) runs the whole circuit as one compiled program
    (:mod:`statevector.compiled_circuit`), with fusion decided there by
    :func:`~statevector.compiled_circuit.fusion_pays` unless forced; a circuit it does not lower runs
    on the numpy kernels below (with ``compiled=True``: a ValueError naming what it does not lower).
    Above that size and up to :data:`COMPILED_MAX_QUBITS` qubits, with both ``compiled`` and ``fusion``
    left to it, the compiled program runs (light fusion) where :func:`_compiled_pays` estimates it cheaper
    than the numpy kernels. What a circuit's run needs (fusion plan, power runs, mapped qubits, that
    decision) is made once per circuit and kept while its instructions stay the same (:func:`_plan_for`).
    BLAS is held to one thread meanwhile (:mod:`statevector.blas`) for states of at least
    :data:`BLAS_PIN_MIN_QUBITS` qubits. ``circuit`` is anything with ``data`` (a list of
    :class:`~statevector.instruction.Instruction`) and ``num_qubits``."""
    if method not in METHODS:
        raise ValueError(f"unknown simulation method {method!r}; choose one of {METHODS}")
    if fusion is not None and not isinstance(fusion, bool):
        raise ValueError(f"fusion must be True, False or None, got {fusion!r}")
    n = psi.size.bit_length() - 1
    if compiled is not None and method != "fast" and compiled_circuit.use_compiled(n, compiled):
        raise ValueError(f"compiled=True runs the 'fast' method only, not {method!r}")
    if method == "fast" and (start := first_touch.start_for(circuit, n, qubits)) is not None \
            and first_touch.can_start(psi):
        run_circuit(start.phase, psi[:1 << len(start.touched)], fusion=fusion, compiled=compiled)
        first_touch.place(psi, n, start.touched)
        return run_circuit(start.rest, psi, qubits=qubits, fusion=fusion, compiled=compiled)
    if method == "fast" and compiled_circuit.use_compiled(n, compiled) and _run_compiled(
            circuit, psi, n, qubits, fusion, compiled):
        return psi
    if method == "fast" and compiled is None and fusion is None and _compiled_pays(circuit, n, qubits) \
            and _run_compiled(circuit, psi, n, qubits, True, None, COMPILED_FUSION_MAX_QUBITS):
        return psi
    mapping = list(range(circuit.num_qubits)) if qubits is None else list(qubits)
    plan = _plan_for(circuit, mapping, method, fusion, n)
    # "fast": while the gates so far touch only the lowest `low` qubits and psi is zero beyond its
    # first 2^low amplitudes (as |0...0> is), they run on that prefix as a `low`-qubit state
    low = _prefix_width(plan.items, mapping, psi, n) if method == "fast" else n
    with blas_threads(1) if n >= BLAS_PIN_MIN_QUBITS else contextlib.nullcontext():
        for item, width, gate in zip(plan.items, plan.widths, plan.gates):
            before = low
            if low < n:
                low = max(low, width)
            sub = psi[:1 << low] if low < n else psi
            if gate is not None:
                apply_operation(sub, low, gate[0], gate[1], method=method)
            elif not _apply_power_run(sub, low, item, mapping, before):
                for _, inst in item:
                    apply_operation(sub, low, inst.operation, tuple(mapping[q] for q in inst.qubits),
                                    method=method)
    return psi


class _Plan(NamedTuple):
    """What :func:`run_circuit` walks: the items of :func:`_power_runs` (over the fused instructions
    where fusion is on), the width each needs (:func:`_item_width`) and, for an item of one
    instruction, its gate and the state qubits it acts on (None for a run of powers)."""

    items: list
    widths: list
    gates: list


#: ``id(circuit) -> (weak reference to it, {key: (snapshot of its instructions, plan)})``: the plans of
#: the circuits run so far, each dropped with its circuit.
_plans: dict = {}


def _plan_entries(circuit) -> dict | None:
    """The plan cache entries of ``circuit``; None for an object without weak references (a plan is
    then made on every run)."""
    return lowering.circuit_entries(_plans, circuit)


def _plan_for(circuit, mapping, method, fusion, n) -> _Plan:
    """The :class:`_Plan` of ``circuit`` on an n-qubit state, made once per circuit, mapping, method and
    fusion setting and reused while the circuit's instruction list holds the same instructions.

    The key is a snapshot of ``circuit.data`` compared item by item (instructions and gates are frozen
    values: an appended, removed or replaced instruction, or parameters bound anew, which replaces the
    instructions they touch, makes another snapshot), so no run sees the plan of another circuit. What
    a plan costs to make (fusion planning and its matrices, the power runs) is paid by the first run."""
    snapshot = tuple(circuit.data)
    key = (n, circuit.num_qubits, tuple(mapping), method, fusion)
    entries = _plan_entries(circuit)
    hit = entries.get(key) if entries is not None else None
    if hit is not None and hit[0] == snapshot:
        return hit[1]
    if fusion is None:
        fusion = method == "fast" and _fusion_default(snapshot, n)
    data = fuse(snapshot, circuit.num_qubits) if fusion and method != "dense" else snapshot
    items = list(powers.power_runs(data, mapping)) if method == "fast" else [[i] for i in data]
    plan = _Plan(items, [_item_width(item, mapping) for item in items],
                 [(item[0].operation, tuple(mapping[q] for q in item[0].qubits)) if len(item) == 1 else None
                  for item in items])
    if entries is not None:
        entries[key] = (snapshot, plan)
    return plan


def _compiled_pays(circuit, n, qubits) -> bool:
    """Whether the compiled program with its light fusion (:data:`COMPILED_FUSION_MAX_QUBITS`) is
    estimated cheaper than the numpy kernels on this circuit
    (:data:`COMPILED_GAIN`), for states of more than ``compiled_circuit.MAX_QUBITS`` and at most
    :data:`COMPILED_MAX_QUBITS` qubits; decided once per circuit and kept with its plans (never for an
    object without weak references, which the numpy kernels run as before)."""
    if not compiled_circuit.MAX_QUBITS < n <= COMPILED_MAX_QUBITS or not compiled_circuit.available():
        return False
    entries = _plan_entries(circuit)
    if entries is None:
        return False
    snapshot = tuple(circuit.data)
    key = ("compiled pays", n, circuit.num_qubits, None if qubits is None else tuple(qubits))
    hit = entries.get(key)
    if hit is not None and hit[0] == snapshot:
        return hit[1]
    costs = plan_costs(snapshot, circuit.num_qubits)
    numpy_cost = costs.fused if _fusion_default(snapshot, n) else costs.unfused
    compiled_cost = costs.light - costs.light_calls + (COMPILED_DENSE_WEIGHT - 1.0) * costs.dense \
        + (COMPILED_COMPLEX_WEIGHT - 1.0) * costs.complex_1q
    pays = compiled_cost < COMPILED_GAIN * numpy_cost
    entries[key] = (snapshot, pays)
    return pays


def _fusion_default(snapshot, n) -> bool:
    """Fusion's default on the numpy kernels: Aer's fusion_threshold, and enough gates per qubit to pay
    for the planning."""
    return n >= FUSION_THRESHOLD and \
        sum(flat_size(inst.operation) for inst in snapshot) > FUSION_MIN_GATES_PER_QUBIT * n


def _run_compiled(circuit, psi, n, qubits, fusion, compiled, fusion_max_qubits=None) -> bool:
    """``circuit`` on psi through its compiled program (fused with dense groups of at most
    ``fusion_max_qubits`` qubits where fused; None: fuse's own choice); False (nothing done) where it
    does not lower."""
    if psi.dtype == np.complex128 and psi.flags.c_contiguous:
        if fusion is None:
            fusion = compiled_circuit.fusion_pays(n)
        prog = lowering.program_for(circuit, n, qubits, fusion, fusion_max_qubits)
        if prog is not None:
            compiled_circuit.run_program(prog, psi)
            return True
        reason = lowering.refusal()
    else:
        reason = f"the state is {psi.dtype}{'' if psi.flags.c_contiguous else ', not contiguous'}"
    if compiled:
        raise ValueError(f"compiled=True, but the circuit does not lower to a compiled program: {reason}")
    return False


def _item_width(item, mapping) -> int:
    """1 + the highest qubit of psi that an item of :func:`_power_runs` touches."""
    insts = item if len(item) == 1 else [inst for _, inst in item]
    return 1 + max((mapping[q] for inst in insts for q in inst.qubits), default=-1)


#: :func:`run_circuit` runs a prefix of the circuit on a prefix of psi only from this many qubits on.
PREFIX_MIN_QUBITS = 12


def _prefix_width(items, mapping, psi, n) -> int:
    """The width the first item needs, if psi is zero beyond its first 2^width amplitudes; else n."""
    if n < PREFIX_MIN_QUBITS or not items:
        return n
    low = _item_width(items[0], mapping)
    start, step = 1 << low, 64
    while start < psi.size:  # blocks growing to 2^16: a state that is not zero above stops at once
        if psi[start:start + step].any():
            return n
        start, step = start + step, min(2 * step, 1 << 16)
    return low


class _OneGate(NamedTuple):
    """A gate on its own qubits, as the circuit that :func:`unitary` runs."""

    data: list
    num_qubits: int


def unitary(obj, method: str = "fast") -> np.ndarray:
    """The unitary matrix of a circuit or a gate (a fresh array), computed by pushing all 2^n basis
    states through :func:`run_circuit` at once: the columns of I are a 2n-qubit state whose high n
    qubits (the column index) the circuit never touches. What ``Operator(obj).data`` holds."""
    if isinstance(obj, Gate):
        circuit = _OneGate([Instruction(obj, tuple(range(obj.num_qubits)))], obj.num_qubits)
    else:
        obj.require_unitary("Operator")
        obj.require_bound("Operator")
        circuit = obj
    n = circuit.num_qubits
    if n > MAX_OPERATOR_QUBITS:
        raise ValueError(f"Operator of {n} qubits refused: at most {MAX_OPERATOR_QUBITS} qubits")
    # the 2n-qubit state and a dense kernel's two temporaries; then the state and its transpose
    check_amplitudes(2 * n, OPERATOR_PEAK_COPIES, f"Operator of a {n}-qubit circuit",
                     overhead=KERNEL_OVERHEAD)
    dim = 1 << n
    psi = np.eye(dim, dtype=complex).ravel()  # symmetric, so index = col * dim + row
    run_circuit(circuit, psi, method=method)
    return psi.reshape(dim, dim).T.copy()
