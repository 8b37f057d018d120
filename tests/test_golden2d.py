"""2D results are bit-identical to the golden fixture (``tests/golden/golden_2d.npz``), with one
thread and with two.

The fixture holds the final arrays, snapshot times, conservation series, step sizes and
status/failure strings of short 2D runs (four schemes x two lattice layouts x two integrators;
the traditional scheme's three gradient averages; CFL and fixed steps; periodic, wall and free
sides; both centroidal Voronoi layouts; two checkpoint-restarts; one run per failure kind a
valid state reaches) and the rates of fixed particle sets in periodic, walled and free boxes.
A refactor that claims to change no result must pass this unchanged: the comparison is exact
(``np.array_equal`` with ``equal_nan``, same dtype and shape; strings equal), with no tolerance,
because reordering one floating-point sum already changes the last bits. Every entry is
re-computed with one and with two threads: each particle sums its terms in a fixed order, so
the thread count must not change a bit.

The fixture is regenerated only deliberately (``make golden2d``, see
``tests/golden/make_golden2d.py``), never by a test.
"""

from __future__ import annotations

import numpy as np
import pytest

from golden import make_golden2d as golden
from test_golden import _assert_identical


@pytest.fixture(scope="module")
def fixture():
    if not golden.FIXTURE.is_file():
        pytest.fail(f"{golden.FIXTURE.name} missing: run `make golden2d` (deliberately) to create it")
    from pipeline.twod.solver import warmup

    warmup()
    with np.load(golden.FIXTURE) as z:
        return {k: z[k] for k in z.files}


def test_fixture_covers_the_run_list(fixture):
    """Every run, restart and rate evaluation of the lists has its arrays in the fixture, and
    the fixture has nothing else (a new entry means a deliberate regeneration); it stays small."""
    labels = {k.split("/")[0] for k in fixture}
    assert labels == set(golden.RUNS) | set(golden.RESTARTS) | set(golden.RATES)
    assert golden.FIXTURE.stat().st_size < 1e6


def test_fixture_covers_every_failure_kind(fixture):
    """The failed runs reach every failure a valid state can reach (the module docstring says
    why the CFL step's own failure is not among them)."""
    reasons = " | ".join(str(fixture[k]) for k in fixture if k.endswith("/failure"))
    for what in ("density rho <= 0", "smoothing length h <= 0", "squared sound speed c^2 <= 0",
                 "non-finite value", "particle crossed a wall", "does not exceed 2 q_max h"):
        assert what in reasons, what


@pytest.mark.parametrize("threads", golden.THREADS)
@pytest.mark.parametrize("label", sorted(golden.RUNS))
def test_run_is_bit_identical(label, threads, fixture):
    _assert_identical(label, golden.run_arrays(label, threads), fixture)


@pytest.mark.parametrize("threads", golden.THREADS)
@pytest.mark.parametrize("label", sorted(golden.RESTARTS))
def test_restart_is_bit_identical(label, threads, fixture):
    """A run interrupted after a snapshot and resumed from its checkpoint equals the fixture,
    and the fixture's resumed run equals its uninterrupted run."""
    _assert_identical(label, golden.run_arrays(label, threads), fixture)
    whole = golden.RESTARTS[label][0]
    resumed = {k[len(label) + 1:]: a for k, a in fixture.items() if k.startswith(label + "/")}
    _assert_identical(whole, resumed, fixture)


@pytest.mark.parametrize("threads", golden.THREADS)
@pytest.mark.parametrize("label", sorted(golden.RATES))
def test_rates_are_bit_identical(label, threads, fixture):
    _assert_identical(label, golden.rate_arrays(label, threads), fixture)
