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
    """Compile every kernel of both solvers, the strength paths included, once per session, so
    that no test pays (or times) compilation. Through :func:`pipeline.cluster.warmup`, as a
    Dask worker does: the test processes of ``make test`` (pytest-xdist's workers) share one
    Numba cache, and on a cold one two processes compiling the same kernels at once is a race
    in Numba (:func:`pipeline.cluster.cache_lock`); its locks let one compile while the other
    waits, and the 2D parts go to both side by side."""
    from pipeline import cluster

    cluster.warmup((1, 2), strength=(1, 2))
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


def pytest_collection_modifyitems(config, items):
    """The files with tests of the slow tier first (they hold the long end-to-end tests), the
    others after them, each whole and in collection order: ``make test``'s two processes take
    whole files in this order (``--dist loadfile``), so the short files fill the end instead of
    one process finishing a long file alone while the other waits. (Whole files: a file split
    in two would build its module fixtures twice in a single process.)"""
    slow = {item.path for item in items if item.get_closest_marker("slow") is not None}
    items.sort(key=lambda item: item.path not in slow)  # a stable sort
