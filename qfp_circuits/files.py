"""Writing files so that a crash never leaves half of one: the one atomic writer every package uses.

``atomic_write_text`` writes a sibling temporary file, flushes and fsyncs it, then ``os.replace``s it
onto the target: a reader sees the old file or the new one, never a torn one, and the new one is on
disk when the call returns. ``write_json`` is the same for a JSON document.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_bytes", "atomic_write_text", "jsonable", "write_json"]


def atomic_write_text(path, text: str) -> None:
    """Replace ``path`` by ``text`` atomically (tmp + flush + fsync + os.replace); makes the parent."""
    _atomic_write(path, text, "w")


def atomic_write_bytes(path, data: bytes) -> None:
    """``atomic_write_text`` for binary content (e.g. an ``.npz`` built in memory)."""
    _atomic_write(path, data, "wb")


def _atomic_write(path, data, mode: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, mode) as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def jsonable(obj: Any) -> Any:
    """``json.dumps``' ``default=``: numpy arrays as lists, numpy scalars as Python numbers."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def write_json(path, obj: Any, indent: int | None = 1) -> None:
    """``obj`` as JSON (numpy values converted, a final newline) written atomically to ``path``."""
    atomic_write_text(path, json.dumps(obj, indent=indent, default=jsonable) + "\n")
