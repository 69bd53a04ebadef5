"""One dispatch per operation concept: type-keyed registries of per-gate-class implementations.

Every concept that treats the gate classes differently (how to apply one, its reference matrix, its
sub-gates, its complex conjugate, its label, its decomposition, ...) is a :class:`Registry` here: a
table from the gate's class to the function that implements the concept for that class. The
functions are registered next to the concept's code, one module per concept (the column "module"
below), so that a new gate kind is one class in :mod:`statevector.gates` plus one registration in
each of those modules, and ``tests/statevector/test_registries.py`` checks that every concrete gate
class has every registration and that every apply kernel equals the reference matrix.

Lookup is ``registry.table[type(op)]``: one dict subscription on the hot path (cheaper than
``functools.singledispatch``, which walks a cache keyed by weak references). A subclass that is not
registered itself resolves, once, to the nearest registered class of its MRO (and is cached), so a
user's subclass of a gate keeps its parent's behaviour; the completeness test asks for explicit
registrations of the package's own classes.

=====================  ============================  =====================================================
registry               module                        implementation signature
=====================  ============================  =====================================================
``APPLY``              :mod:`statevector.apply_gate`  ``f(psi, n, op, qubits, controls, ctrl_state, method)``
``MATRIX``             :mod:`statevector.apply_gate`  ``f(op) -> ndarray`` (the plain reference matrix)
``SUBGATES``           :mod:`statevector.apply_gate`  ``f(op) -> ((sub-op, multiplicity), ...)`` or None
``CONJUGATE``          :mod:`statevector.density`    ``f(op) -> gate`` whose matrix is ``conj(op)``
``LABEL``              :mod:`statevector.draw`       ``f(op) -> str`` (the text in a drawn box)
``EXPAND``             :mod:`statevector.decompose.rules`  ``f(op, mode) -> (subs, phase)``
``EXPAND_CONTROLLED``  :mod:`statevector.decompose.rules`  ``f(op, k, ctrls, targets, mode) -> subs``,
                                                      keyed by the class of a ControlledGate's base
``BASIS``              :mod:`statevector.decompose.context`  ``f(op) -> name | True | None`` (basis use)
``MEMO_KEY``           :mod:`statevector.decompose.context`  ``f(op, key) -> hashable`` (memo tables)
``POWER_FORM``         :mod:`statevector.decompose.counts`   ``f(op) -> (gate, exponent) | None``
``FUSION``             :mod:`statevector.fusion`     ``f(op) -> FusionInfo | None`` (None: not fusable)
``TO_QISKIT``          :mod:`statevector.interop.ours_to_qiskit`  ``f(op, params) -> qiskit operation``
                                                      (registered when the ``[qiskit]`` extra is imported)
=====================  ============================  =====================================================

**Partial registries** (:data:`PARTIAL_REGISTRIES`) serve a path that knows some gate classes only and
refuses the rest by name (the lookup's TypeError, turned into the path's own refusal); the completeness
test pins the classes each one refuses on purpose and asks every other gate class to be registered, so
a new gate kind is a decision there, not a silent refusal:

=====================  ============================  =====================================================
registry               module                        implementation signature
=====================  ============================  =====================================================
``LOWER``              :mod:`statevector.lowering`   ``f(op, builder, qubits, controls, ctrl_state, inst)``
                                                      (appends the gate's op codes to a compiled program)
``PERMUTE``            :mod:`statevector.permutation`  ``f(op, qubits, rows, ones, controls, ctrl_state,
                                                      name)`` (a reversible gate on basis-state bit rows)
``BODY_KEY``           :mod:`statevector.qasm2.recognise`  ``f(op) -> hashable`` (the gate's value, to cache
                                                      the check of an OpenQASM 2 gate body)
=====================  ============================  =====================================================

``FROM_QISKIT`` (:mod:`statevector.interop.qiskit_to_ours`, ``f(converter, qiskit_op) -> gate``) is keyed by
Qiskit's operation classes (``Operation``, ``Gate``, ``ControlledGate``, ``AnnotatedOperation``,
``ControlFlowOp``), registered when the ``[qiskit]`` extra is imported.
"""

from __future__ import annotations

from .gates import Gate

__all__ = ["Registry", "REGISTRIES", "APPLY", "MATRIX", "SUBGATES", "CONJUGATE", "LABEL", "EXPAND",
           "EXPAND_CONTROLLED", "BASIS", "MEMO_KEY", "POWER_FORM", "FUSION", "TO_QISKIT", "LOWER",
           "PERMUTE", "BODY_KEY", "FROM_QISKIT", "PARTIAL_REGISTRIES", "gate_classes"]


class _Table(dict):
    """``{class: implementation}``; a miss resolves through the class's MRO once, else TypeError."""

    __slots__ = ("registry",)

    def __init__(self, registry: Registry):
        super().__init__()
        self.registry = registry

    def __missing__(self, cls):
        for base in getattr(cls, "__mro__", (cls,))[1:]:
            if dict.__contains__(self, base):
                fn = dict.__getitem__(self, base)
                self[cls] = fn
                return fn
        raise TypeError(self.registry.error(cls))


class Registry:
    """The per-class implementations of one concept (see the module docstring)."""

    def __init__(self, concept: str, message: str):
        self.concept = concept
        self.message = message  #: the error for an unregistered class, formatted with ``cls``
        self.table = _Table(self)
        self.registered: set[type] = set()  #: the classes registered explicitly

    def register(self, *classes: type):
        """Decorator: ``fn`` implements the concept for each of ``classes`` (each at most once)."""
        if not classes:
            raise ValueError(f"{self.concept}: register needs at least one class")

        def deco(fn):
            for cls in classes:
                if cls in self.registered:
                    raise ValueError(f"{self.concept}: {cls.__name__} is registered twice")
                self.registered.add(cls)
                self.table[cls] = fn
            for cls in list(self.table):  # drop MRO resolutions made before this registration
                if cls not in self.registered:
                    del self.table[cls]
            return fn

        return deco

    def error(self, cls) -> str:
        return self.message.format(cls=getattr(cls, "__name__", cls))

    def __call__(self, op, *args):
        return self.table[type(op)](op, *args)

    def __repr__(self) -> str:
        return f"Registry({self.concept!r}, {len(self.registered)} classes)"


APPLY = Registry("apply", "the simulator does not know how to apply a {cls}")
MATRIX = Registry("matrix", "no reference matrix for a {cls}")
SUBGATES = Registry("subgates", "no sub-gate structure registered for a {cls}")
CONJUGATE = Registry("conjugate", "cannot conjugate a {cls}")
LABEL = Registry("label", "no drawing label for a {cls}")
EXPAND = Registry("expand", "do not know how to decompose a {cls}")
EXPAND_CONTROLLED = Registry("expand_controlled", "do not know how to decompose a controlled {cls}")
BASIS = Registry("basis", "no basis rule for a {cls}")
MEMO_KEY = Registry("memo_key", "no memo key for a {cls}")
POWER_FORM = Registry("power_form", "no power form registered for a {cls}")
FUSION = Registry("fusion", "no fusion rule for a {cls}")
TO_QISKIT = Registry("to_qiskit", "a {cls} has no Qiskit counterpart here")

#: Every registry; each concrete gate class must be registered in all of them.
REGISTRIES = (APPLY, MATRIX, SUBGATES, CONJUGATE, LABEL, EXPAND, EXPAND_CONTROLLED, BASIS, MEMO_KEY,
              POWER_FORM, FUSION, TO_QISKIT)


LOWER = Registry("lower", "a {cls} is not lowered")
PERMUTE = Registry("permute", "a {cls} is not a classical reversible gate")
BODY_KEY = Registry("body_key", "a {cls} has no value key")
#: Keyed by Qiskit's operation classes (not ours): registered by :mod:`statevector.interop.qiskit_to_ours`.
FROM_QISKIT = Registry("from_qiskit", "the Qiskit operation class {cls} has no counterpart here")

#: The registries that know some gate classes only (their modules refuse the others by name).
PARTIAL_REGISTRIES = (LOWER, PERMUTE, BODY_KEY)


def gate_classes() -> list[type]:
    """The package's concrete gate classes: every subclass of :class:`~statevector.gates.Gate` defined
    in ``statevector`` and imported, ordered by name."""
    out, todo = set(), [Gate]
    while todo:
        for sub in todo.pop().__subclasses__():
            todo.append(sub)
            if sub.__module__.startswith("statevector.") and not sub.__name__.startswith("_"):
                out.add(sub)
    return sorted(out, key=lambda c: c.__name__)
