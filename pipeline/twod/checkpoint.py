"""Checkpoints of a 2D run: one atomic ``.npz`` per run, written at snapshot times.

A checkpoint holds everything the time loop needs to continue as if it had never stopped: the
state in its current slot order and the slot -> particle map, the rates ``kdk`` carries into
the next step (and the CFL steps of the last evaluation), the step counter and time, the
snapshots, diagnostics and time steps so far. Every later chunk starts with a neighbour
rebuild, in an uninterrupted run as in a resumed one, so the resumed run's arrays are
bit-identical to the uninterrupted run's (a test checks it). The file is removed when the run
completes. Written through :func:`pipeline.io.atomic_target`: a crash while writing leaves the
previous checkpoint, never a half-written one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_target

#: format version; a checkpoint of another version is ignored (the run starts afresh)
VERSION = 1
_META = "__meta__"


def checkpoint_path(directory: str | Path, key: str) -> Path:
    """The checkpoint file of the run ``key`` (its run_id) in ``directory``."""
    return Path(directory) / f"{key}.ckpt.npz"


def save(path: str | Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> Path:
    """Write ``arrays`` and the JSON-able ``meta`` atomically to ``path``."""
    path = Path(path)
    payload = dict(arrays)
    payload[_META] = np.array(json.dumps({"version": VERSION, **meta}))
    with atomic_target(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **payload)
    return path


def load(path: str | Path, key: str) -> tuple[dict[str, np.ndarray], dict[str, Any]] | None:
    """``(arrays, meta)`` of the checkpoint at ``path`` if it exists, has this format version
    and belongs to the run ``key``; else ``None``."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data[_META]))
            arrays = {k: data[k].copy() for k in data.files if k != _META}
    except (OSError, ValueError, KeyError):
        return None
    if meta.get("version") != VERSION or meta.get("key") != key:
        return None
    return arrays, meta


def remove(path: str | Path) -> None:
    """Remove the checkpoint (run completed)."""
    Path(path).unlink(missing_ok=True)
