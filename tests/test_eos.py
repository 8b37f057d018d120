"""Equations of state (docs/equations.md, equations of state): pressure formula, c^2 as the isentropic derivative of P, and a
non-positive c^2 turning into a failed run with a clear reason (never a NaN).

The expected c^2 is a finite difference of the pressure of docs/equations.md along the isentrope
``de = P/rho^2 drho`` (first law with ds = 0, paper §2.2), integrated by RK4: it does not use
the code's ``sound_speed2`` at all.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from _physics_helpers import isentrope, make_case, material, run_config, snapshot, spec_pressure
from pipeline.config import EOS_CODE, Region
from pipeline.sph import eos

AL = dict(rho0=2.785, K1=0.791, K2=1.325, K3=0.8058, B0=2.03, B1=2.03)  # docs/equations.md, cases, layouts and particle counts, test3
LIGHT = dict(rho0=0.696, K1=2.0, K2=3.0, K3=1.6, B0=4.0, B1=4.0)  # docs/equations.md, cases, layouts and particle counts, test3

# (eos, parameters, rho, e): barotropic and ideal states, and test3's two materials
# compressed (mu = +0.3, a shocked state of the impact) and expanded (mu = -0.05), cold and hot.
STATES = [
    ("barotropic", dict(rho0=1.0, Ma=1.0), 1.0, 0.0),
    ("barotropic", dict(rho0=1.0, Ma=1.0), 1.4, 0.3),
    ("barotropic", dict(rho0=0.25, Ma=2.0), 0.2, 0.0),
    ("barotropic", dict(rho0=0.25, Ma=0.5), 0.4, 1.0),
    ("ideal", dict(gamma=5.0 / 3.0), 1.0, 1.5),
    ("ideal", dict(gamma=5.0 / 3.0), 0.1, 1.5),
    ("ideal", dict(gamma=1.4), 0.125, 2.0),
    ("polynomial", AL, 2.785, 0.0),
    ("polynomial", AL, 2.785 * 1.3, 0.0),
    ("polynomial", AL, 2.785 * 1.3, 0.05),
    ("polynomial", AL, 2.785 * 0.95, 0.0),
    ("polynomial", AL, 2.785 * 0.95, 0.02),
    ("polynomial", LIGHT, 0.696, 0.0),
    ("polynomial", LIGHT, 0.696 * 1.3, 0.1),
    ("polynomial", LIGHT, 0.696 * 0.95, 0.01),
    # negative effective stiffness: c^2 < 0, still the isentropic derivative
    ("polynomial", dict(rho0=1.0, K1=-1.0, K2=0.5, K3=0.0, B0=0.2, B1=0.0), 1.05, 0.1),
]


def _row(eos_kind: str, par: dict) -> np.ndarray:
    m = material("x", eos_kind, **par)
    return np.asarray(m.table_row(), dtype=np.float64)


@pytest.mark.parametrize("eos_kind,par,rho,e", STATES)
def test_pressure_is_the_spec_formula(eos_kind, par, rho, e):
    p = eos.pressure(EOS_CODE[eos_kind], _row(eos_kind, par), rho, e)
    want = spec_pressure(eos_kind, par, rho, e)
    # the same polynomial evaluated in another order: a few ulps of the largest term
    assert abs(p - want) <= 1e-14 * (1.0 + abs(want) + abs(rho) + abs(e) * rho)


@pytest.mark.parametrize("eos_kind,par,rho,e", STATES)
def test_c2_is_the_isentropic_derivative_of_pressure(eos_kind, par, rho, e):
    """c^2 = (dP/drho)_s, by a central difference along the isentrope through (rho, e)."""
    c2 = eos.sound_speed2(EOS_CODE[eos_kind], _row(eos_kind, par), rho, e)
    d = 1e-4 * rho
    ep = isentrope(eos_kind, par, rho, e, rho + d)
    em = isentrope(eos_kind, par, rho, e, rho - d)
    fd = (spec_pressure(eos_kind, par, rho + d, ep) - spec_pressure(eos_kind, par, rho - d, em)) / (2 * d)
    # central difference: truncation (d/rho)^2 ~ 1e-8 relative (P is a cubic in rho, smooth);
    # RK4 with 64 sub-steps over d is exact to ~1e-20; round-off eps*P/d ~ 1e-12 relative.
    scale = abs(fd) + 1e-3 * abs(spec_pressure(eos_kind, par, rho, e)) / rho
    assert abs(c2 - fd) <= 1e-7 * scale, (c2, fd)


def test_c2_closed_forms():
    """barotropic: c = 1/Ma (the paper's 'twice higher sound speed' for Ma = 2 is half; docs/equations.md, equations of state);
    ideal: c^2 = gamma P / rho."""
    assert eos.sound_speed2(EOS_CODE["barotropic"], _row("barotropic", dict(rho0=0.25, Ma=2.0)), 0.3, 0.0) == 0.25
    g = 5.0 / 3.0
    c2 = eos.sound_speed2(EOS_CODE["ideal"], _row("ideal", dict(gamma=g)), 0.125, 0.8)
    assert math.isclose(c2, g * (g - 1) * 0.125 * 0.8 / 0.125, rel_tol=1e-14)


@pytest.mark.parametrize("eos_kind,par,rho,e", [s for s in STATES if s[0] != "barotropic"])
def test_energy_from_pressure_inverts_pressure(eos_kind, par, rho, e):
    row = _row(eos_kind, par)
    p = spec_pressure(eos_kind, par, rho, e)
    back = eos.energy_from_pressure(EOS_CODE[eos_kind], row, rho, p)
    assert abs(back - e) <= 1e-12 * (1.0 + abs(e))


# ----------------------------------------------------------------------------------------------
# c^2 <= 0: a failed run with a clear reason (docs/equations.md, equations of state), never a NaN
# ----------------------------------------------------------------------------------------------

FAILURE_FORMAT = re.compile(r".+ at t=\S+ \(step \d+\)")


def _mentions_sound_speed(text: str) -> bool:
    t = text.lower()
    return any(w in t for w in ("sound", "c^2", "c2", "c**2"))


def _assert_clear_failure(ds):
    assert ds.attrs["status"] == "failed"
    failure = str(ds.attrs["failure"])
    assert FAILURE_FORMAT.fullmatch(failure), f"failure should read '<reason> at t=<time> (step k)', got {failure!r}"
    assert _mentions_sound_speed(failure), f"failure should name the sound speed, got {failure!r}"
    for name in ("x", "v", "rho", "P", "e", "h"):
        assert np.all(np.isfinite(ds[name].values)), f"{name}: stored snapshots must be finite"
    return failure


def test_negative_c2_at_the_start_fails_clearly():
    """A polynomial material with K1 < 0 at mu = 0, e = 0: c^2 = K1/rho0 < 0 from the start.

    docs/equations.md makes this "a failure of the run with a clear message"; a one-line ConfigError
    naming the sound speed would also be acceptable for a state that is bad from t = 0.
    """
    from pipeline.config import ConfigError
    from pipeline.oned.solver import run_case

    mats = (material("soft", "polynomial", rho0=1.0, K1=-1.0, K2=0.0, K3=0.0, B0=1.0, B1=0.0),)
    case = make_case("negc2", mats, (Region(0.0, 0.2, "soft", rho=1.0, P=0.0),), spacing=0.01, t_end=0.01)
    try:
        ds = run_case(run_config(case, layout="equal-spacing"), progress=False)
    except ConfigError as err:
        assert _mentions_sound_speed(str(err)) and "\n" not in str(err)
        return
    failure = _assert_clear_failure(ds)
    assert "(step 0)" in failure


def test_c2_crossing_zero_during_the_run_fails_clearly():
    """c^2 = (K1 + 2 K2 mu)/rho0 + P/rho^2 B0 rho0 with K1 = 1, K2 = 5: non-positive for
    mu <~ -0.1. Two receding halves (v = -+0.5, c = 1) open a rarefaction whose centre reaches
    mu ~ -0.5 in linear acoustics, so c^2 must cross zero mid-run; the run must stop there."""
    from pipeline.oned.solver import run_case

    mats = (material("brittle", "polynomial", rho0=1.0, K1=1.0, K2=5.0, K3=0.0, B0=0.1, B1=0.0),)
    regions = (Region(0.0, 0.5, "brittle", rho=1.0, v=-0.5, P=0.0),
               Region(0.5, 1.0, "brittle", rho=1.0, v=0.5, P=0.0))
    case = make_case("tension", mats, regions, spacing=0.01, t_end=0.1)
    ds = run_case(run_config(case, layout="equal-spacing", snapshots=3), progress=False)
    failure = _assert_clear_failure(ds)
    assert "(step 0)" not in failure
    # the snapshots reached start at t = 0 with the given initial state
    assert float(ds["time"].values[0]) == 0.0
    assert np.allclose(snapshot(ds, 0, "rho"), 1.0, rtol=0, atol=1e-15)
