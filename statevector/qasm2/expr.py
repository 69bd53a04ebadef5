"""Parameter expressions: trees of tuples built by the parser, evaluated without ever calling Python's
``eval``. Every node records its depth, so a tree deeper than the limit is refused where it is built
(a located error), never by a ``RecursionError`` while evaluating."""

from __future__ import annotations

import math

from .lexer import QASM2ParseError, Token

__all__ = ["FUNCTIONS", "node", "depth", "evaluate", "check_names"]

FUNCTIONS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "exp": math.exp, "ln": math.log,
             "sqrt": math.sqrt}


def depth(n) -> int:
    return n[-1]


def node(tok: Token, limit: int, kind: str, *parts):
    """A tree node ``(kind, *parts, depth)``; refused at ``tok`` when deeper than ``limit``."""
    d = 1 + max((depth(p) for p in parts if isinstance(p, tuple)), default=0)
    if d > limit:
        raise tok.error(f"expression nested deeper than {limit} levels (Limits.max_expression_depth)")
    return (kind, *parts, d)


def evaluate(n, env: dict[str, float]) -> float:
    """The value of a tree; errors carry the node's token."""
    kind = n[0]
    if kind == "num":
        return n[1]
    if kind == "var":
        tok = n[1]
        if tok.text not in env:
            raise tok.error(f"unknown parameter {tok.text!r} in an expression")
        return env[tok.text]
    if kind == "neg":
        return -evaluate(n[1], env)
    tok = n[1]
    try:
        if kind == "call":
            value = FUNCTIONS[tok.text](evaluate(n[2], env))
        else:
            a, b = evaluate(n[2], env), evaluate(n[3], env)
            value = {"+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b, "/": lambda: a / b,
                     "^": lambda: a ** b}[tok.text]()
    except (ValueError, ZeroDivisionError, OverflowError) as exc:
        raise QASM2ParseError(f"cannot evaluate {tok.text!r}: {exc}", tok.line, tok.column) from None
    if isinstance(value, complex) or not math.isfinite(value):
        raise tok.error(f"{tok.text!r} gives a non-finite or complex value")
    return float(value)


def check_names(n, names) -> None:
    """Refuse a parameter name that is not in ``names`` (a set)."""
    if n[0] == "var" and n[1].text not in names:
        raise n[1].error(f"unknown parameter {n[1].text!r} in an expression")
    for child in n[1:-1]:
        if isinstance(child, tuple):
            check_names(child, names)
