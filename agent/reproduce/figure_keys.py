"""When a figure's PNG is up to date: each PNG is drawn under a key, the SHA-256 of what the drawing reads
(the figure's numbers, as data/fig_<figure>.json holds them, and the study files it reads beside them)
and of the drawing code (the source of every project module that :mod:`agent.reproduce.figures`
imports, directly or not, and matplotlib's version). ``data/figure_keys.json`` keeps the key each PNG
was drawn under; a figure whose key is unchanged and whose PNG exists is not drawn again, so rendering a
report again (``--report-only``, a rerun) redraws only the figures whose data or code moved.
Not in the key: the fonts matplotlib finds on the machine."""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib
import json
from importlib.metadata import version
from pathlib import Path

from agent.reproduce.io import read_json, write_json
from qfp_circuits.files import jsonable

__all__ = ["KEYS_FILE", "drawing_code_digest", "drawing_modules", "figure_key", "read_keys", "write_keys"]

KEYS_FILE = Path("data") / "figure_keys.json"
"""Where, under a reproduction's directory, the key of each drawn PNG is kept (figure name -> key)."""

PROJECT_PACKAGES = ("agent", "qfp_circuits", "statevector")
"""The packages whose modules count as drawing code when the figures import them."""


def _is_module(name: str) -> bool:
    try:
        importlib.import_module(name)
    except ImportError:
        return False
    return True


def _imported(module) -> set[str]:
    """The project modules ``module``'s source imports: ``import a.b`` names ``a.b``; ``from a import b``
    names ``a.b`` where that is a module, else ``a`` (a package's ``__init__`` counts only where a name is
    taken from it)."""
    found = set()
    for node in ast.walk(ast.parse(Path(module.__file__).read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            subs = [f"{node.module}.{a.name}" for a in node.names]
            names = [n if _is_module(n) else node.module for n in subs]
        else:
            continue
        found.update(n for n in names if n.split(".")[0] in PROJECT_PACKAGES)
    return found


@functools.cache
def drawing_modules() -> tuple[str, ...]:
    """:mod:`agent.reproduce.figures` and every project module it imports, directly or not, by name."""
    seen: set[str] = set()
    todo = ["agent.reproduce.figures"]
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo += sorted(_imported(importlib.import_module(name)) - seen)
    return tuple(sorted(seen))


@functools.cache
def drawing_code_digest() -> str:
    """SHA-256 of matplotlib's version (its installed metadata: matplotlib itself is not imported here)
    and of the source of every module of ``drawing_modules()``."""
    h = hashlib.sha256(f"matplotlib {version('matplotlib')}\n".encode())
    for name in drawing_modules():
        h.update(f"{name}\n".encode())
        h.update(Path(importlib.import_module(name).__file__).read_bytes())
    return h.hexdigest()


def figure_key(numbers, inputs=()) -> str:
    """The key of a figure drawn from ``numbers`` (serialised as the figure's data file is) and the files
    ``inputs`` by today's drawing code."""
    h = hashlib.sha256(drawing_code_digest().encode())
    h.update(json.dumps(numbers, default=jsonable).encode())
    for path in inputs:
        h.update(Path(path).read_bytes())
    return h.hexdigest()


def read_keys(out) -> dict[str, str]:
    """The keys the PNGs under ``out`` were drawn under (empty when none were recorded)."""
    return read_json(Path(out) / KEYS_FILE) or {}


def write_keys(out, keys: dict[str, str]) -> None:
    """Record ``keys`` (figure name -> the key its PNG was drawn under) under ``out``."""
    write_json(Path(out) / KEYS_FILE, keys)
