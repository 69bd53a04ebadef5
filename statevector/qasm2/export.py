"""OpenQASM 2.0 export: gates by their qelib1 names (others through their exact decompositions),
``creg``, ``measure``, ``reset``, ``barrier`` and ``if (creg == value)`` conditions."""

from __future__ import annotations

from ..circuit import QuantumCircuit
from ..decompose import TranspileContext, count_ops_transpiled, flatten
from ..gates import Barrier
from .limits import Limits

__all__ = ["dumps", "dump"]

#: Our gate name -> its name in the original qelib1.inc (Cross et al. 2017), which every OpenQASM 2
#: reader knows, ``qiskit.qasm2.loads`` with its default arguments included.
_STRICT_NAMES = {
    **{n: n for n in "id h x y z s sdg t tdg rx ry rz cx cy cz ch ccx crz".split()},
    "u": "u3", "p": "u1", "cp": "cu1", "cu": "cu3",
}
#: With ``extended=True`` also the gates Qiskit's qelib1 adds (``qiskit.qasm2.dumps`` writes them;
#: ``qiskit.qasm2.loads`` reads them with ``custom_instructions=LEGACY_CUSTOM_INSTRUCTIONS``).
_EXTENDED_NAMES = {
    **_STRICT_NAMES, **{n: n for n in "sx sxdg swap cswap crx cry csx".split()},
    "u": "u", "p": "p", "cp": "cp",
}


def _fmt(value: float) -> str:
    text = repr(float(value))
    if "e" in text and "." not in text:  # OpenQASM 2 reals need a decimal point: 1e-05 -> 1.0e-05
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


def _condition_text(circuit: QuantumCircuit, condition) -> str:
    bits, value = condition
    for reg in circuit.cregs:
        if tuple(circuit.find_bit(c) for c in reg) == tuple(bits):
            return f"if({reg.name}=={value}) "
    raise ValueError(f"OpenQASM 2 can only condition on a whole classical register; clbits {list(bits)} "
                     "are not one register of the circuit")


def dumps(circuit: QuantumCircuit, extended: bool = False, limits: Limits | None = None) -> str:
    """The circuit as OpenQASM 2.0 text (exact up to a global phase).

    By default only the gates of the original qelib1.inc are written (u as ``u3``, p as ``u1``, cp as
    ``cu1``, controlled u as ``cu3``; sx, swap, crx, ... through their decompositions), so that any
    OpenQASM 2 reader, ``qiskit.qasm2.loads(text)`` included, accepts the text. ``extended=True``
    also writes ``sx sxdg swap cswap crx cry csx`` and ``u p cp`` by name, as ``qiskit.qasm2.dumps``.
    The number of gates to write is counted first (without expanding anything) and refused above
    ``limits.max_gate_applications``.
    """
    limits = limits if limits is not None else Limits()
    names = _EXTENDED_NAMES if extended else _STRICT_NAMES
    total = sum(count_ops_transpiled(circuit, tuple(names)).values())
    if total > limits.max_gate_applications:
        raise ValueError(f"the export would write {total} gate applications, above the limit of "
                         f"{limits.max_gate_applications} (Limits.max_gate_applications)")
    lines = ["OPENQASM 2.0;", 'include "qelib1.inc";']
    wires: list[str] = []
    for reg in circuit.qregs:
        lines.append(f"qreg {reg.name}[{reg.size}];")
        wires.extend(f"{reg.name}[{i}]" for i in range(reg.size))
    bits: list[str] = []
    for reg in circuit.cregs:
        lines.append(f"creg {reg.name}[{reg.size}];")
        bits.extend(f"{reg.name}[{i}]" for i in range(reg.size))
    ctx = TranspileContext(names)
    for inst in circuit.data:
        prefix = "" if inst.condition is None else _condition_text(circuit, inst.condition)
        if inst.kind == "measure":
            lines.append(f"{prefix}measure {wires[inst.qubits[0]]} -> {bits[inst.clbits[0]]};")
            continue
        if inst.kind == "reset":
            lines.append(f"{prefix}reset {wires[inst.qubits[0]]};")
            continue
        leaves, _ = flatten(inst.operation, ctx)
        for op, local in leaves:
            args = ",".join(wires[inst.qubits[q]] for q in local)
            if isinstance(op, Barrier):
                lines.append(f"barrier {args};")
                continue
            params = f"({','.join(_fmt(p) for p in op.params)})" if op.params else ""
            lines.append(f"{prefix}{names[op.name]}{params} {args};")
    return "\n".join(lines) + "\n"


def dump(circuit: QuantumCircuit, path, extended: bool = False) -> None:
    """Write :func:`dumps` of ``circuit`` to the file ``path``."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(dumps(circuit, extended))
