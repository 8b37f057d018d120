"""Provenance: the one version string every output of the pipeline carries.

Run datasets (attribute ``version``), study directories (``DIR/VERSION``) and failure logs all
take it from :func:`version`, so a file says exactly which code wrote it.
"""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

from . import __version__


@functools.lru_cache(maxsize=1)
def version() -> str:
    """``pipeline.__version__`` plus the git revision of the source tree when available:
    ``0.1.0+g<12 hex digits>``, with ``+dirty`` when tracked files under ``pipeline/`` differ
    from that revision; plain ``0.1.0`` outside a git checkout."""
    try:
        here = Path(__file__).resolve().parent
        rev = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=here,
                             capture_output=True, text=True, timeout=5)
        if rev.returncode == 0 and rev.stdout.strip():
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "."],
                                   cwd=here, capture_output=True, text=True, timeout=5)
            tag = "+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else ""
            return f"{__version__}+g{rev.stdout.strip()}{tag}"
    except (OSError, subprocess.SubprocessError):
        pass
    return __version__


def version_line() -> str:
    """``pipeline <version()>``: the line of ``DIR/VERSION`` and of the failure-log headers."""
    return f"pipeline {version()}"
