"""Tokens of OpenQASM 2.0 and the located error every stage of :mod:`statevector.qasm2` raises."""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["QASM2ParseError", "Token", "tokenize", "iter_tokens"]


class QASM2ParseError(ValueError):
    """Malformed, unsupported or too-large OpenQASM 2 input; the message starts with ``line L, column C``."""

    def __init__(self, message: str, line: int, column: int):
        super().__init__(f"line {line}, column {column}: {message}")
        self.line, self.column = line, column


@dataclass(frozen=True)
class Token:
    kind: str  # "id", "real", "int", "string", "op", "eof"
    text: str
    line: int
    column: int

    def error(self, message: str) -> QASM2ParseError:
        return QASM2ParseError(message, self.line, self.column)


_TOKEN_RE = re.compile(
    r"""(?P<nl>\n)|(?P<ws>[ \t\r\f\v]+)|(?P<comment>//[^\n]*)
    |(?P<real>(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|[0-9]+[eE][-+]?[0-9]+)
    |(?P<int>[0-9]+)|(?P<id>[A-Za-z][A-Za-z0-9_]*)|(?P<string>"[^"\n]*")
    |(?P<op>->|==|[;,()\[\]{}+\-*/^])""",
    re.VERBOSE,
)


def tokenize(text: str) -> list[Token]:
    """The tokens of ``text`` (comments ``// ...`` and white space dropped), ending with an ``eof`` token."""
    return list(iter_tokens(text))


def iter_tokens(text: str):
    """:func:`tokenize` lazily: a parser that stops at an error never reads the rest of the file."""
    pos, line, line_start = 0, 1, 0
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        col = pos - line_start + 1
        if m is None:
            raise QASM2ParseError(f"unexpected character {text[pos]!r}", line, col)
        kind = m.lastgroup
        if kind == "nl":
            line, line_start = line + 1, m.end()
        elif kind not in ("ws", "comment"):
            yield Token(kind, m.group(), line, col)
        pos = m.end()
    yield Token("eof", "end of input", line, len(text) - line_start + 1)
