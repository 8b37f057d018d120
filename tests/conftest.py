"""Shared test set-up: the package's Numba cache, and one warm-up per test session."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("MPLBACKEND", "Agg")
import pipeline  # noqa: E402,F401  (sets NUMBA_CACHE_DIR, keyed on the sources, before numba loads)


@pytest.fixture(scope="session", autouse=True)
def _warm_numba():
    """Compile every kernel variant once per session, so no test pays (or times) compilation."""
    from pipeline.oned import solver

    solver.warmup()
    yield


@pytest.fixture(scope="session")
def cli_env():
    """Environment for subprocess calls of ``python -m pipeline``: the same (keyed) cache."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


@pytest.fixture(scope="session")
def python():
    return sys.executable
