"""Parameter expressions to and from Qiskit, for :mod:`statevector.interop.circuits`' converters.

One :class:`Params` per conversion maps each Qiskit parameter to one of ours and back (same name, same
uuid; a vector element keeps its vector and index); :func:`expr_from_qiskit` rebuilds a Qiskit
expression from its replay (Qiskit >= 1.4; sympy before) in this package's functions, refusing by name
a function with no counterpart here; :func:`expr_to_qiskit` goes the other way.
"""

from __future__ import annotations

import operator

import numpy as np
import qiskit.circuit as qcirc

from ..parameter import Parameter, ParameterExpression, ParameterVector, ParameterVectorElement

__all__ = ["Params", "expr_from_qiskit", "expr_to_qiskit"]

class Params:
    """Qiskit parameters <-> ours, one object per parameter for the whole conversion (same name, same
    uuid; a vector element stays an element of a vector of the same name and length)."""

    def __init__(self):
        self.ours: dict = {}
        self.vectors: dict = {}

    def from_qiskit(self, p):
        if p not in self.ours:
            if isinstance(p, qcirc.ParameterVectorElement):
                vec = p.vector
                key = (vec.name, len(vec))
                if key not in self.vectors:
                    self.vectors[key] = ParameterVector(vec.name, len(vec), uuids=[e.uuid for e in vec])
                self.ours[p] = self.vectors[key][p.index]
            else:
                self.ours[p] = Parameter(p.name, p.uuid)
        return self.ours[p]

    def to_qiskit(self, p):
        if p not in self.ours:
            if isinstance(p, ParameterVectorElement):
                vec = p.vector
                if vec not in self.vectors:
                    self.vectors[vec] = qcirc.ParameterVector(vec.name, len(vec))
                self.ours[p] = self.vectors[vec][p.index]
            else:
                self.ours[p] = qcirc.Parameter(p.name, uuid=p.uuid)
        return self.ours[p]


_SYMPY_FUNCTIONS = {"sin": "sin", "cos": "cos", "tan": "tan", "asin": "arcsin", "acos": "arccos",
                    "atan": "arctan", "exp": "exp", "log": "log", "Abs": "abs", "sign": "sign"}


def expr_from_qiskit(value, params: Params):
    """A Qiskit angle (number, Parameter or ParameterExpression) as ours."""
    if isinstance(value, qcirc.Parameter):
        return params.from_qiskit(value)
    if isinstance(value, qcirc.ParameterExpression):
        if not value.parameters:
            return float(value.numeric().real)
        replayed = _from_replay(value, params)
        if replayed is not None:
            return replayed
        names = {p.name: params.from_qiskit(p) for p in value.parameters}
        return _from_sympy(value.sympify(), names, value)
    return value


_BINARY_REPLAY = {"ADD": operator.add, "SUB": operator.sub, "MUL": operator.mul, "DIV": operator.truediv,
                  "POW": operator.pow, "RSUB": lambda a, b: b - a, "RDIV": lambda a, b: b / a,
                  "RPOW": lambda a, b: b ** a}
_UNARY_REPLAY = {"SIN": "sin", "COS": "cos", "TAN": "tan", "ASIN": "arcsin", "ACOS": "arccos",
                 "ATAN": "arctan", "EXP": "exp", "LOG": "log", "ABS": "abs", "SIGN": "sign",
                 "CONJ": "conjugate"}


def _from_replay(value, params: Params):
    """The expression rebuilt from Qiskit's record of how it was built (``_qpy_replay``, what QPY writes:
    a stack machine, operands pushed left then right, a binary operation popping right then left), or
    None where the record has what this does not read (the caller then goes through sympy)."""
    replay = getattr(value, "_qpy_replay", None)
    if not replay:
        return None
    stack = []
    for step in replay:
        for operand in (step.lhs, step.rhs):
            if operand is None:
                continue
            if isinstance(operand, qcirc.Parameter):
                stack.append(params.from_qiskit(operand))
            elif isinstance(operand, (int, float)) or (isinstance(operand, complex) and not operand.imag):
                stack.append(float(operand.real))
            else:
                return None
        name = getattr(step.op, "name", str(step.op).rpartition(".")[2])
        if name in _BINARY_REPLAY and len(stack) >= 2:
            right, left = stack.pop(), stack.pop()
            stack.append(_BINARY_REPLAY[name](left, right))
        elif name in _UNARY_REPLAY and stack:
            arg = stack.pop()
            stack.append(getattr(arg, _UNARY_REPLAY[name])() if isinstance(arg, ParameterExpression) else
                         float(getattr(np, _UNARY_REPLAY[name].replace("conjugate", "conj"))(arg)))
        else:
            return None
    return stack[0] if len(stack) == 1 else None


def _from_sympy(e, names, whole):
    if e.is_Symbol:
        return names[e.name]
    if e.is_number:
        c = complex(e)
        if c.imag:
            raise ValueError(f"the Qiskit expression {whole} has a complex constant {e}; gate angles here "
                             "are real")
        return c.real
    args = [_from_sympy(a, names, whole) for a in e.args]
    if e.is_Add:
        out = args[0]
        for a in args[1:]:
            out = out + a
        return out
    if e.is_Mul:
        out = args[0]
        for a in args[1:]:
            out = out * a
        return out
    if e.is_Pow:
        return args[0] ** args[1]
    fname = type(e).__name__
    if fname in _SYMPY_FUNCTIONS and len(args) == 1:
        arg = args[0]
        return getattr(arg, _SYMPY_FUNCTIONS[fname])() if isinstance(arg, ParameterExpression) \
            else float(getattr(np, _SYMPY_FUNCTIONS[fname])(arg))
    raise ValueError(f"the Qiskit expression {whole} uses {fname}, which has no counterpart here "
                     f"(supported: + - * / ** and {sorted(set(_SYMPY_FUNCTIONS.values()))})")


def expr_to_qiskit(value, params: Params):
    if not isinstance(value, ParameterExpression):
        return value
    if isinstance(value, Parameter):
        return params.to_qiskit(value)
    args = [expr_to_qiskit(a, params) for a in value.args]
    op = value.op
    if op == "neg":
        return -args[0]
    if op in ("+", "-", "*", "/", "**"):
        a, b = args
        return {"+": a + b, "-": a - b, "*": a * b, "/": a / b}[op] if op != "**" else a ** b
    return getattr(args[0], op)()
