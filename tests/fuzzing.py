"""Shared pieces of the parser fuzz tests (expressions, OpenQASM 2): grammar-aware mutations of valid
inputs, and an audit hook that records forbidden actions (exec, imports, file opens, process starts)
while a parser runs."""

from __future__ import annotations

import contextlib
import sys
import threading

from hypothesis import strategies as st

__all__ = ["AuditWatch", "mutations"]


def mutations(valid: list[str], tokens: list[str], span: int):
    """A strategy: one of ``valid`` with 1-6 edits, each inserting, deleting, replacing (by one of
    ``tokens``) or repeating (2-300 times) a piece of at most ``span`` characters."""

    @st.composite
    def mutated(draw):
        text = draw(st.sampled_from(valid))
        for _ in range(draw(st.integers(1, 6))):
            i = draw(st.integers(0, len(text)))
            j = draw(st.integers(i, min(len(text), i + span)))
            kind = draw(st.sampled_from(["insert", "delete", "replace", "repeat"]))
            token = draw(st.sampled_from(tokens))
            if kind == "insert":
                text = text[:i] + token + text[i:]
            elif kind == "delete":
                text = text[:i] + text[j:]
            elif kind == "replace":
                text = text[:i] + token + text[j:]
            else:
                text = text[:i] + text[i:j] * draw(st.integers(2, 300)) + text[j:]
        return text

    return mutated()


class AuditWatch:
    """Records the audit events in ``forbidden`` raised inside ``with watch.on():`` (this thread only;
    ``describe`` turns an event and its arguments into the recorded text)."""

    def __init__(self, forbidden, describe=lambda event, args: event):
        self.forbidden, self.describe = frozenset(forbidden), describe
        self.seen: list[str] = []
        self._local = threading.local()
        sys.addaudithook(self._hook)

    def _hook(self, event, args):
        if getattr(self._local, "on", False) and event in self.forbidden:
            self.seen.append(self.describe(event, args))

    @contextlib.contextmanager
    def on(self):
        self._local.on = True
        try:
            yield
        finally:
            self._local.on = False
