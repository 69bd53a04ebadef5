"""A seed's checkpoint on disk: ``checkpoints/seed_<s>.json`` and, for states that hold arrays, an ``.npz``
beside it. No pickle is written or read.

An agent's ``state_dict()`` is JSON values plus, for SB3 agents, numpy arrays (networks, optimiser
moments, the replay buffer, RNG key arrays). :func:`write_checkpoint` moves every array into
``seed_<s>.<episodes_done>.npz`` (uncompressed, built in memory, written atomically: tmp + fsync +
os.replace), replaces it in the JSON by ``{"__npz__": key}``, records ``"arrays": {"file", "sha256"}``
and then writes the JSON atomically; only after that is the previous npz deleted, so a kill at any
moment leaves a JSON whose npz is on disk. A state without arrays (QuantFPFlow, Random) is written as
before, all in the JSON. When a seed ends (finished or stopped) its arrays are not kept: the JSON's
``agent_state`` is null (such a seed is never resumed) and the seed's npz files are removed.

:func:`read_agent_state` is the inverse (``np.load(..., allow_pickle=False)``; the npz must match the
recorded sha256); a missing or different npz is a ValueError naming the file (``agent.training`` then
restarts that seed from scratch, with a warning).
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from qfp_circuits.files import atomic_write_bytes, atomic_write_text

__all__ = ["ARRAY_REF", "join_arrays", "read_agent_state", "remove_arrays", "split_arrays",
           "write_checkpoint"]

ARRAY_REF = "__npz__"
"""Key of the JSON stand-in ``{"__npz__": name}`` of an array stored in the npz."""


def split_arrays(state: Any, prefix: str = "") -> tuple[Any, dict[str, np.ndarray]]:
    """(``state`` with every numpy array replaced by ``{ARRAY_REF: key}``, ``{key: array}``); keys are the
    array's path in ``state`` (``a/b/0``)."""
    arrays: dict[str, np.ndarray] = {}

    def walk(obj: Any, path: str) -> Any:
        if isinstance(obj, np.ndarray):
            arrays[path] = obj
            return {ARRAY_REF: path}
        if isinstance(obj, dict):
            if ARRAY_REF in obj:
                raise ValueError(f"a state may not use the key {ARRAY_REF!r} (at {path or 'the top'})")
            return {k: walk(v, f"{path}/{k}" if path else str(k)) for k, v in obj.items()}
        if isinstance(obj, (list, tuple)):
            return [walk(v, f"{path}/{i}" if path else str(i)) for i, v in enumerate(obj)]
        return obj

    return walk(state, prefix), arrays


def join_arrays(state: Any, arrays) -> Any:
    """Inverse of :func:`split_arrays` (``arrays``: a mapping such as an ``NpzFile``)."""
    if isinstance(state, dict):
        if set(state) == {ARRAY_REF}:
            return np.asarray(arrays[state[ARRAY_REF]])
        return {k: join_arrays(v, arrays) for k, v in state.items()}
    if isinstance(state, list):
        return [join_arrays(v, arrays) for v in state]
    return state


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def remove_arrays(ck_path, keep: str | None = None) -> None:
    """Delete the npz files of checkpoint ``ck_path`` (``<stem>.*.npz``, and the ``.tmp`` a kill mid-write
    leaves) except ``keep`` (a file name)."""
    ck_path = Path(ck_path)
    for pattern in (f"{ck_path.stem}.*.npz", f"{ck_path.stem}.*.npz.tmp"):
        for path in ck_path.parent.glob(pattern):
            if path.name != keep:
                path.unlink(missing_ok=True)


def write_checkpoint(ck_path, record: dict[str, Any], state: Any, ended: bool) -> None:
    """Write ``{**record, "agent_state": ...}`` to ``ck_path`` (module docstring); ``ended``: the seed is
    finished or stopped, so a state holding arrays is not kept. ``record`` needs ``episodes_done``."""
    ck_path = Path(ck_path)
    json_state, arrays = split_arrays(state)
    doc = {**record, "agent_state": json_state}
    keep = None
    if arrays and ended:
        doc["agent_state"] = None
    elif arrays:
        data = _npz_bytes(arrays)
        keep = f"{ck_path.stem}.{int(record['episodes_done'])}.npz"
        atomic_write_bytes(ck_path.parent / keep, data)
        doc["arrays"] = {"file": keep, "sha256": hashlib.sha256(data).hexdigest()}
    atomic_write_text(ck_path, json.dumps(doc))
    remove_arrays(ck_path, keep)


def read_agent_state(ck_path, ck: dict[str, Any]) -> Any:
    """The agent state of checkpoint ``ck`` (read from ``ck_path``), its arrays loaded from the npz."""
    ref = ck.get("arrays")
    if not ref:
        return ck.get("agent_state")
    path = Path(ck_path).parent / ref["file"]
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"cannot resume from {ck_path}: its arrays file {path.name} is missing") from None
    if hashlib.sha256(data).hexdigest() != ref["sha256"]:
        raise ValueError(f"cannot resume from {ck_path}: {path.name} is not the arrays file it was written "
                         f"with (sha256 differs)")
    with np.load(io.BytesIO(data), allow_pickle=False) as npz:
        return join_arrays(ck["agent_state"], {k: npz[k] for k in npz.files})
