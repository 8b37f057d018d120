"""Symmetries and invariances of the discrete equations (docs/equations.md, density estimates and the Omega terms; artificial dissipation):

- mirror symmetry ``x -> a + b - x``, ``v -> -v``: every pair term is built from ``x_i - x_j``,
  ``v_i - v_j`` and ``xhat_ij`` so that rho, e, P, h are even and x - s/2, v, dv odd;
- Galilean invariance: rates depend on velocities only through ``v_ij``;
- a uniform state has zero rates away from the free ends and stays uniform in a run;
- determinism: the same configuration gives bit-identical arrays (common.md).

Tolerances: "to round-off" for one evaluation is ``1e-10`` of each field's largest magnitude
(a handful of ulps of the ~10 pair terms per particle, summed in a different order after the
reflection; far below any real asymmetry, e.g. a sign error in ``xhat`` or using ``G(h_i)`` for
both gradients, which is O(1e-2 .. 1)). For whole runs of <= 200 steps, round-off is amplified
by the dynamics at most like exp(lambda t) with lambda ~ c/h; on these short, dissipative runs
that stays far below the ``1e-9`` bound used.
"""

from __future__ import annotations


import numpy as np
import pytest

from _physics_helpers import (ALL_DISSIPATION, initial, mirrored_case, mirrored_particles,
                              perturbed, rates, run_config, snapshot, uniform_gas_case,
                              with_arrays)
from pipeline import cases
from pipeline.config import SCHEMES

RATE_FIELDS_EVEN = ("drho", "de", "dh", "drho_scheme", "de_scheme", "P", "c", "omega")


def _close(a, b, rel):
    scale = max(np.max(np.abs(a)), np.max(np.abs(b)), 1e-300)
    return np.max(np.abs(a - b)) <= rel * scale


@pytest.mark.parametrize("case,layout", [("test1", "equal-spacing"), ("test1", "equal-mass"),
                                         ("test2", "equal-mass"), ("test3", "equal-spacing")])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_mirrored_state_gives_mirrored_rates(scheme, case, layout):
    config = run_config(case, scheme=scheme, layout=layout, **ALL_DISSIPATION)
    p = perturbed(initial(config), config.numerics.eta, seed=11)
    a, b = config.case.domain
    q = mirrored_particles(p, a + b)
    r, rq = rates(config, p), rates(config, q)
    assert _close(rq["dv"], -r["dv"][::-1], 1e-10), "dv must be odd under reflection"
    for k in RATE_FIELDS_EVEN:
        assert _close(rq[k], r[k][::-1], 1e-10), f"{k} must be even under reflection"


def _assert_mirrored_runs(ds, dm, s, rel):
    assert ds.attrs["status"] == dm.attrs["status"] == "ok", (ds.attrs["failure"], dm.attrs["failure"])
    assert np.array_equal(ds["time"].values, dm["time"].values)
    for k in range(ds.sizes["time"]):
        x, xm = snapshot(ds, k, "x"), snapshot(dm, k, "x")[::-1]
        assert np.max(np.abs((s - xm) - x)) <= rel * max(abs(s), 1.0), f"x at snapshot {k}"
        assert _close(snapshot(dm, k, "v")[::-1], -snapshot(ds, k, "v"), rel), f"v at snapshot {k}"
        for name in ("rho", "P", "e", "h"):
            assert _close(snapshot(dm, k, name)[::-1], snapshot(ds, k, name), rel), f"{name} at snapshot {k}"
    assert np.array_equal(dm["m"].values[::-1], ds["m"].values)
    # J is odd (on the scale sum m|v|: test2's J is zero up to round-off), E even
    m = ds["m"].values
    jscale = max(float(np.sum(m * np.abs(snapshot(ds, k, "v")))) for k in range(ds.sizes["time"]))
    assert np.allclose(dm["momentum"].values, -ds["momentum"].values, rtol=0, atol=rel * jscale)
    assert np.allclose(dm["total_energy"].values, ds["total_energy"].values, rtol=rel, atol=0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_mirrored_case_gives_mirrored_run(scheme):
    """test1 (unequal masses) built from the mirrored Case (regions reversed, v negated)."""
    from pipeline.oned.solver import run_case

    base = cases.get("test1")
    opts = dict(scheme=scheme, layout="equal-spacing", t_end=0.02, snapshots=3, **ALL_DISSIPATION)
    ds = run_case(run_config(base, **opts), progress=False)
    dm = run_case(run_config(mirrored_case(base), **opts), progress=False)
    a, b = base.domain
    _assert_mirrored_runs(ds, dm, a + b, 1e-9)


def test_mirrored_shock_tube_equal_mass():
    from pipeline.oned.solver import run_case

    base = cases.get("test2")
    opts = dict(scheme="m", layout="equal-mass", t_end=0.02, snapshots=3, **ALL_DISSIPATION)
    ds = run_case(run_config(base, **opts), progress=False)
    dm = run_case(run_config(mirrored_case(base), **opts), progress=False)
    a, b = base.domain
    _assert_mirrored_runs(ds, dm, a + b, 1e-9)


@pytest.mark.parametrize("case,layout", [("test1", "equal-spacing"), ("test2", "equal-mass"),
                                         ("test3", "equal-spacing")])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_galilean_invariance_of_rates(scheme, case, layout):
    """Adding a uniform velocity changes no rate (all enter through v_ij)."""
    config = run_config(case, scheme=scheme, layout=layout, **ALL_DISSIPATION)
    p = perturbed(initial(config), config.numerics.eta, seed=5)
    boosted = with_arrays(p, v=np.asarray(p.v) + 0.7)
    r, rb = rates(config, p), rates(config, boosted)
    for k in ("drho", "dv", "de", "dh", "drho_scheme", "de_scheme"):
        # v_ij = (v_i + V) - (v_j + V) differs from v_i - v_j by an ulp of |v| + V
        assert _close(rb[k], r[k], 1e-10), k


# ----------------------------------------------------------------------------------------------
# A uniform state stays uniform (away from the free ends)
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scheme", SCHEMES)
def test_uniform_state_has_zero_interior_rates(scheme):
    """Uniform ideal gas moving at v0 = 0.5, all dissipation on. Interior particles (more than
    two kernel supports, 2 q_max h, from either end, since dv_i involves Omega_j of neighbours
    j) have zero rates to round-off; the ends do not (free surfaces accelerate outwards)."""
    case = uniform_gas_case(length=1.0, spacing=0.01, rho=1.0, P=1.0, v=0.5)
    config = run_config(case, scheme=scheme, layout="equal-spacing", **ALL_DISSIPATION)
    p = initial(config)
    r = rates(config, p)
    h = float(np.max(p.h))
    inner = (p.x > 2 * config.numerics.q_max * h + h) & (p.x < 1.0 - 2 * config.numerics.q_max * h - h)
    assert inner.sum() > 50
    c = np.sqrt(5.0 / 3.0)
    # scales: dv ~ c^2/h, drho ~ rho c/h, de ~ (P/rho) c/h; round-off is ~1e-15 of the pair terms
    assert np.max(np.abs(r["dv"][inner])) <= 1e-12 * c**2 / h
    assert np.max(np.abs(r["drho"][inner])) <= 1e-12 * c / h
    assert np.max(np.abs(r["de"][inner])) <= 1e-12 * c / h
    assert np.max(np.abs(r["dh"][inner])) <= 1e-12 * c
    # free ends: the end particles accelerate outwards (P > 0 against vacuum)
    # (about P/(rho h); 1e-2 c^2/h is a loose lower bound that only rules out "no force")
    assert r["dv"][0] < -1e-2 * c**2 / h and r["dv"][-1] > 1e-2 * c**2 / h


@pytest.mark.parametrize("scheme", SCHEMES)
def test_uniform_state_stays_uniform_in_a_run(scheme):
    """Over t = 0.01 (100 steps) the free ends' rarefaction moves c t = 0.013 inwards; particles
    starting 0.3 from the ends (~8 kernel supports beyond it) must stay exactly uniform:
    rho = 1, e = e0, v = v0, x = x0 + v0 t, to 1e-12 relative."""
    from pipeline.oned.solver import run_case

    v0 = 0.5
    case = uniform_gas_case(length=1.0, spacing=0.01, rho=1.0, P=1.0, v=v0, t_end=0.01)
    config = run_config(case, scheme=scheme, layout="equal-spacing", snapshots=3, **ALL_DISSIPATION)
    ds = run_case(config, progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs.get("failure")
    x0 = snapshot(ds, 0, "x")
    inner = (x0 > 0.3) & (x0 < 0.7)
    e0 = 1.0 / ((5.0 / 3.0 - 1.0) * 1.0)
    for k in range(ds.sizes["time"]):
        t = float(ds["time"].values[k])
        assert np.max(np.abs(snapshot(ds, k, "rho")[inner] - 1.0)) <= 1e-12
        assert np.max(np.abs(snapshot(ds, k, "e")[inner] / e0 - 1.0)) <= 1e-12
        assert np.max(np.abs(snapshot(ds, k, "v")[inner] - v0)) <= 1e-12
        assert np.max(np.abs(snapshot(ds, k, "x")[inner] - (x0[inner] + v0 * t))) <= 1e-12
    # the ends did move (so the test is not vacuous)
    assert snapshot(ds, -1, "v")[0] < v0 - 1e-3 and snapshot(ds, -1, "v")[-1] > v0 + 1e-3


# ----------------------------------------------------------------------------------------------
# Determinism
# ----------------------------------------------------------------------------------------------


def _assert_identical(a, b):
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        assert np.array_equal(a[name].values, b[name].values), f"{name} differs"
    skip = {"wall_time_s"}
    assert set(a.attrs) == set(b.attrs)
    for k in set(a.attrs) - skip:
        va, vb = a.attrs[k], b.attrs[k]
        same = (va == vb) or (isinstance(va, float) and isinstance(vb, float) and np.isnan(va) and np.isnan(vb))
        assert np.all(same), f"attribute {k}: {va!r} != {vb!r}"


@pytest.mark.parametrize("scheme", SCHEMES)
def test_run_case_is_deterministic(scheme):
    from pipeline.oned.solver import run_case

    config = run_config("test1", scheme=scheme, layout="equal-spacing", t_end=0.005, **ALL_DISSIPATION)
    _assert_identical(run_case(config, progress=False), run_case(config, progress=False))


def test_particles_override_with_the_initial_state_is_the_same_run():
    from pipeline.oned.solver import run_case

    config = run_config("test3", scheme="n", layout="equal-spacing", t_end=0.005, **ALL_DISSIPATION)
    a = run_case(config, progress=False)
    b = run_case(config, particles=initial(config), progress=False)
    _assert_identical(a, b)
