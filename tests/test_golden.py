"""Results are bit-identical to the golden fixture (``tests/golden/golden_1d.npz``).

The fixture holds the final arrays, snapshot times, conservation series and status/failure
strings of short runs (four schemes x two layouts x two integrators on test1; test2, test2-price
and test3; the traditional scheme's three gradient averages; one run per kind of failure), the
rates at initial states, and the summary of ``studies/smoke.yaml``. A refactor that claims to
change no result must pass this unchanged: the comparison is exact (``np.array_equal`` with
``equal_nan``, same dtype and shape; strings equal), with no tolerance, because reordering
one floating-point sum already changes the last bits.

The fixture is regenerated only deliberately (``make golden``, see
``tests/golden/make_golden.py``), never by a test.
"""

from __future__ import annotations

import numpy as np
import pytest

from golden import make_golden as golden


@pytest.fixture(scope="module")
def fixture():
    if not golden.FIXTURE.is_file():
        pytest.fail(f"{golden.FIXTURE.name} missing: run `make golden` (deliberately) to create it")
    with np.load(golden.FIXTURE) as z:
        return {k: z[k] for k in z.files}


def _assert_identical(prefix: str, got: dict[str, np.ndarray], fixture: dict[str, np.ndarray]) -> None:
    stored = sorted(k[len(prefix) + 1:] for k in fixture if k.startswith(prefix + "/"))
    assert sorted(got) == stored, f"{prefix}: arrays {sorted(got)} against the fixture's {stored}"
    bad = []
    for name, a in got.items():
        want = fixture[f"{prefix}/{name}"]
        a = np.asarray(a)
        if a.dtype.kind in "US" or want.dtype.kind in "US":
            same = a.shape == want.shape and a.dtype.kind == want.dtype.kind and np.array_equal(a, want)
        else:
            same = a.dtype == want.dtype and a.shape == want.shape and np.array_equal(a, want, equal_nan=True)
        if not same:
            detail = ""
            if a.shape == want.shape and a.dtype.kind == "f" and want.dtype.kind == "f":
                diff = np.abs(a - want)
                detail = f" (max |diff| {np.nanmax(diff):.3g}, {int(np.sum(~(diff == 0) & ~(np.isnan(a) & np.isnan(want))))} values differ)"
            elif a.dtype.kind in "US":
                detail = f" ({a!r} != {want!r})"
            bad.append(f"{name}{detail}")
    assert not bad, f"{prefix}: not bit-identical to the golden fixture: {', '.join(bad)}"


def test_fixture_covers_the_run_list(fixture):
    """Every run, rate evaluation and the summary of the lists has its arrays in the fixture,
    and the fixture has nothing else (a new entry means a deliberate regeneration)."""
    labels = {k.split("/")[0] for k in fixture}
    assert labels == set(golden.RUNS) | set(golden.RATES) | {"smoke"}
    assert golden.FIXTURE.stat().st_size < 2e6


@pytest.mark.parametrize("label", sorted(golden.RUNS))
def test_run_is_bit_identical(label, fixture):
    case, opts = golden.RUNS[label]
    _assert_identical(label, golden.run_arrays(case, opts), fixture)


@pytest.mark.parametrize("label", sorted(golden.RATES))
def test_rates_are_bit_identical(label, fixture):
    case, opts = golden.RATES[label]
    _assert_identical(label, golden.rate_arrays(case, opts), fixture)


def test_smoke_summary_is_bit_identical(fixture):
    _assert_identical("smoke", golden.smoke_summary(), fixture)
