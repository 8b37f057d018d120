"""The ``pipeline`` command as the end-to-end tests call it: a subprocess of this interpreter."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cli(*args, env, cwd=ROOT, timeout: float = 240) -> subprocess.CompletedProcess:
    """``python -m pipeline ARGS`` in ``cwd`` (the repository by default), its output captured."""
    return subprocess.run([sys.executable, "-m", "pipeline", *map(str, args)], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=timeout)
