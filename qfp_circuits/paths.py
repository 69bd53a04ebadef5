"""Paths a user names, checked before use: each problem is a ``ValueError`` naming the path and the cause
(a directory where a file is wanted, a regular file where a directory is wanted, no permission, a
truncated or corrupt JSON file), never a bare ``OSError`` or ``JSONDecodeError`` from deep inside.

>>> import tempfile, pathlib; d = pathlib.Path(tempfile.mkdtemp())
>>> input_file(d, "--qasm-file")
Traceback (most recent call last):
ValueError: --qasm-file ...: is a directory, not a file
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

__all__ = ["input_file", "output_dir", "output_file", "read_json"]


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def input_file(path, what: str = "file") -> Path:
    """``path`` as a Path if it is a readable regular file, else ValueError naming ``what`` and why."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{what} {str(p)!r}: is a directory, not a file")
    if not p.exists():
        raise ValueError(f"{what} {str(p)!r}: no such file")
    if not p.is_file():
        raise ValueError(f"{what} {str(p)!r}: not a regular file")
    if not os.access(p, os.R_OK):
        raise ValueError(f"{what} {str(p)!r}: permission denied (not readable)")
    return p


def output_dir(path, what: str = "--out") -> Path:
    """Create the directory ``path`` (and its parents) if needed and check it is writable."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{what} {str(p)!r}: is an existing file, not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{what} {str(p)!r}: cannot create the directory ({_why(exc)}"
                         f"{'' if exc.filename in (None, str(p)) else ': ' + str(exc.filename)})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise ValueError(f"{what} {str(p)!r}: the directory is not writable (permission denied)")
    return p


def output_file(path, what: str = "--out") -> Path:
    """Check that ``path`` can be written as a file: not a directory, its folder created and writable."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{what} {str(p)!r}: is a directory, not a file")
    output_dir(p.parent if str(p.parent) else Path("."), f"{what} {str(p)!r}: its folder")
    if p.exists() and not os.access(p, os.W_OK):
        raise ValueError(f"{what} {str(p)!r}: the file is not writable (permission denied)")
    return p


def read_json(path) -> Any:
    """The JSON value in the file ``path``; a ValueError naming the file if it is unreadable, truncated
    or not JSON."""
    p = input_file(path, "JSON file")
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read {p}: {exc}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        hint = "; the file is empty" if not text.strip() else "; the file may be truncated or corrupt"
        raise ValueError(f"cannot read {p}: not valid JSON ({exc.msg} at line {exc.lineno}, column "
                         f"{exc.colno}){hint}") from None
