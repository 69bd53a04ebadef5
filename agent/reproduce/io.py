"""Reading and writing the pipeline's files: one atomic JSON/text writer (temporary file, fsync,
``os.replace``), so a reader never sees half a file, and the readers of JSON and CSV that treat a
missing file as "not measured" (None / no rows)."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["jsonable", "read_csv", "read_json", "write_json", "write_text"]


def jsonable(o: Any) -> Any:
    """``json.dumps(default=...)`` hook: numpy arrays and scalars, and paths."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-able: {type(o).__name__}")


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (parents created; temporary file fsynced, then renamed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def write_json(path, obj: Any) -> Path:
    """``obj`` as indented JSON at ``path``, atomically (numpy values converted by :func:`jsonable`)."""
    return write_text(path, json.dumps(obj, indent=1, default=jsonable) + "\n")


def read_json(path) -> Any:
    """The JSON at ``path``, or None when the file does not exist."""
    path = Path(path)
    return json.loads(path.read_text()) if path.exists() else None


def read_csv(path) -> list[dict[str, str]]:
    """The rows of the CSV at ``path`` as dicts of strings ([] when the file does not exist)."""
    path = Path(path)
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
