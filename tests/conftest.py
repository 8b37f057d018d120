"""Shared test set-up: one Numba cache in the repo, and one warm-up per test session."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# before anything imports numba: the cache lives in the repo (ignored), as in the Makefile
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session", autouse=True)
def _warm_numba():
    """Compile every kernel variant once per session, so no test pays (or times) compilation."""
    from pipeline import solver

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
