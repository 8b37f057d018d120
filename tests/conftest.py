"""Shared test set-up: one Numba cache in the repo, and one warm-up per test session."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# before anything imports numba: the cache lives in the repo (ignored), as in the Makefile
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
os.environ.setdefault("MPLBACKEND", "Agg")


def _clear_stale_numba_cache() -> None:
    """The Makefile's rule, for a direct pytest call: Numba's cache does not notice an edit to a
    jitted helper in another file, so the repo's cache is cleared when pipeline/sph,
    pipeline/sph1d or pipeline/sph2d changed."""
    cache = Path(os.environ["NUMBA_CACHE_DIR"])
    if cache != ROOT / ".numba_cache":
        return  # someone else's cache directory: not ours to clear
    stamp = cache / ".sources"
    newest = max(p.stat().st_mtime for d in ("sph", "sph1d", "sph2d") for p in (ROOT / "pipeline" / d).glob("*.py"))
    if not stamp.exists() or stamp.stat().st_mtime < newest:
        shutil.rmtree(cache, ignore_errors=True)
        cache.mkdir(parents=True, exist_ok=True)
        stamp.touch()


_clear_stale_numba_cache()


@pytest.fixture(scope="session", autouse=True)
def _warm_numba():
    """Compile every kernel variant once per session, so no test pays (or times) compilation."""
    from pipeline.oned import solver

    solver.warmup()
    yield


@pytest.fixture(scope="session")
def cli_env():
    """Environment for subprocess calls of ``python -m pipeline``: same cache, no colour."""
    env = dict(os.environ)
    env["NUMBA_CACHE_DIR"] = os.environ["NUMBA_CACHE_DIR"]
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


@pytest.fixture(scope="session")
def python():
    return sys.executable
