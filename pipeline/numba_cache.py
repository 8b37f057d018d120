"""Numba's on-disk cache, keyed on the package's Numba sources (imported by ``pipeline/__init__``).

Numba keys a cached function on its own file's time stamp and size only. A cached caller in an
unchanged file keeps the machine code of a helper it compiled in, or links against, from
another file, so after an edit of that helper (a ``git pull``, a branch switch) the caller runs
stale code; with changed signatures or array layouts that corrupts the heap ("free(): invalid
next size"). Numba has no dependency tracking across files.

The cure here: every process that imports :mod:`pipeline` points ``NUMBA_CACHE_DIR`` at a
directory named by a digest of the contents of the package's Numba layer
(``<root>/numba-<digest>``, :func:`sources_digest`), so any edit there starts a fresh cache. ``<root>`` is the user's
``NUMBA_CACHE_DIR`` when set, else ``.numba_cache`` beside the package (a source checkout) or
``~/.cache/sph-pipeline`` when that is not writable. Child processes (Dask workers, the A/B
bench's base tree) inherit the keyed directory and re-key it on their own sources. The four
most recent keyed directories of a root are kept, older ones removed.

This module must not import numba: it runs before numba reads its configuration.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
from pathlib import Path

#: the environment variable that marks a ``NUMBA_CACHE_DIR`` set by this module (its value is
#: that directory), so a child process re-keys under the same root
MARK = "PIPELINE_NUMBA_CACHE_KEYED"
PREFIX = "numba-"
#: keyed directories kept per root (the current one included)
KEEP = 4


#: a line that decorates a function for Numba: what makes a file part of the Numba layer (the
#: mere word, as in this module, does not: editing the pipeline's own modules beside it, the
#: cluster, the sweep, the configuration, then no longer discards the whole cache)
_JITTED = re.compile(rb"^[ \t]*@(?:numba\.)?(?:njit|jit|vectorize|guvectorize|stencil|cfunc|register_jitable)\b", re.M)


def numba_layer(files: dict[Path, bytes]) -> set[Path]:
    """The directories of ``files`` (path -> contents) that hold a function decorated for
    Numba (:data:`_JITTED`)."""
    return {p.parent for p, data in files.items() if _JITTED.search(data)}


def layer_files(package: Path) -> dict[Path, bytes]:
    """Every ``.py`` file (path -> contents, in sorted path order) of each directory of
    ``package`` that holds a jitted function (:func:`numba_layer`; every file there: the named
    tuples and codes the kernels compile in live beside them)."""
    files = {p: p.read_bytes() for p in sorted(package.rglob("*.py"))}
    layer = numba_layer(files)
    return {p: data for p, data in files.items() if p.parent in layer}


def sources_digest(package: Path) -> str:
    """A digest (16 hex digits) of the path and contents of every file of :func:`layer_files`."""
    h = hashlib.sha256()
    for path, data in layer_files(package).items():
        h.update(path.relative_to(package).as_posix().encode())
        h.update(b"\0")
        h.update(data)
        h.update(b"\0")
    return h.hexdigest()[:16]


def sources_stamp(package: Path | None = None) -> str:
    """What Numba's own cache index checks of the Numba layer's files: a digest of each
    file's path, modification time and size (the files of :func:`layer_files`). A checkout
    that rewrites a file with the same contents keeps the keyed directory but makes Numba
    recompile that file's functions; the warm-up marks (:func:`pipeline.cluster.warm_marker`)
    hold this stamp to tell."""
    package = Path(__file__).resolve().parent if package is None else Path(package)
    h = hashlib.sha256()
    for path in layer_files(package):
        st = path.stat()
        h.update(f"{path.relative_to(package).as_posix()}\0{st.st_mtime_ns}\0{st.st_size}\0".encode())
    return h.hexdigest()[:16]


def _default_root(package: Path) -> Path:
    checkout = package.parent / ".numba_cache"
    if os.access(package.parent, os.W_OK):
        return checkout
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sph-pipeline"


def keyed_dir(package: Path, environ=os.environ) -> Path:
    """The cache directory for the sources under ``package`` given the environment."""
    current = environ.get("NUMBA_CACHE_DIR")
    if current and environ.get(MARK) == current:
        root = Path(current).parent  # keyed by a pipeline process, maybe of other sources
    elif current:
        root = Path(current)
    else:
        root = _default_root(package)
    return root / (PREFIX + sources_digest(package))


def _prune(root: Path, keep: Path) -> None:
    """Remove all but the :data:`KEEP` most recently used keyed directories of ``root``."""
    try:
        dirs = [p for p in root.iterdir() if p.is_dir() and p.name.startswith(PREFIX) and p != keep]
        dirs.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    except OSError:
        return
    for p in dirs[KEEP - 1:]:
        shutil.rmtree(p, ignore_errors=True)


def configure(package: Path | None = None, environ=os.environ) -> Path:
    """Point ``NUMBA_CACHE_DIR`` (and a numba already imported) at the keyed directory."""
    package = Path(__file__).resolve().parent if package is None else Path(package)
    path = keyed_dir(package, environ)
    if not path.is_dir():
        try:
            path.mkdir(parents=True, exist_ok=True)
            _prune(path.parent, path)
        except OSError:
            pass  # Numba falls back to its own locators and warns if nothing is writable
    environ["NUMBA_CACHE_DIR"] = str(path)
    environ[MARK] = str(path)
    config = sys.modules.get("numba.core.config")
    if config is not None:  # numba imported first: it read the variable already
        config.CACHE_DIR = str(path)
    return path
