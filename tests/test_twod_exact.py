"""Exact solutions of the 2D cases: planar = 1D, Noh's closed form, the impact's release time."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from pipeline import cases
from pipeline import exact as exact_1d
from pipeline.config import ConfigError
from pipeline.twod import exact
from pipeline.twod.config import case_from_dict

# --------------------------------------------------------------------------------------------
# planar cases: the 1D solution in x
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name, one, mach, t", [
    ("test1-2d", "test1", None, 0.4), ("test1-2d", "test1", 0.5, 0.3), ("test2-2d", "test2", None, 0.2),
    ("test3-2d", "test3", None, 0.3), ("test3-2d", "test3", None, 0.05),
])
def test_planar_exact_is_the_1d_exact(name, one, mach, t):
    c2 = cases.make_run(name, mach_ratio=mach).case
    c1 = cases.make_run(one, mach_ratio=mach).case
    s2, s1 = exact.solve_case(c2, t), exact_1d.solve_case(c1, t)
    x = np.linspace(c1.domain[0] - 0.1, c1.domain[1] + 0.1, 3001)
    q2, q1 = s2.sample(x), s1.sample(x)
    for k in ("rho", "v", "P", "e", "material"):
        np.testing.assert_array_equal(q2[k], q1[k])
    assert s2.coord == "x"
    assert s2.valid_until == exact_1d.valid_until(c1) == exact.valid_until(c2)
    assert s2.interface_position(c1.blip_interface) == s1.interface_position(c1.blip_interface)
    ds = s2.to_dataset(n=201)
    assert ds.sizes["x"] == 201 and ds.attrs["valid_until"] == s2.valid_until
    assert ds.attrs["case"] == name and ds.attrs["dimension"] == 2 and ds.attrs["Conventions"] == "CF-1.10"
    np.testing.assert_array_equal(ds["P"].values, s1.sample(ds["x"].values)["P"])


def test_planar_exact_units_follow_the_unit_system():
    ds = exact.solve_case(cases.get("test3-2d"), 0.1).to_dataset(n=11)
    assert (ds["x"].attrs["units"], ds["rho"].attrs["units"], ds["P"].attrs["units"]) == ("cm", "g cm-3", "Mbar")
    assert (ds["v"].attrs["units"], ds["e"].attrs["units"]) == ("cm us-1", "Mbar cm3 g-1")
    ds1 = exact.solve_case(cases.get("test1-2d"), 0.1).to_dataset(n=11)
    assert all(ds1[k].attrs["units"] == "1" for k in ("x", "rho", "v", "P", "e"))


# --------------------------------------------------------------------------------------------
# Noh
# --------------------------------------------------------------------------------------------


def test_noh_closed_form_values():
    """gamma 5/3, rho0 = u0 = 1: inside r < t/3 rho 16, v 0, P 16/3, e 1/2; outside
    rho = 1 + t/r, v = -1, P = 1e-6 (1 + t/r)^(5/3)."""
    t = 0.6
    s = exact.solve_case(cases.get("noh-2d"), t)
    assert s.coord == "r" and s.shock_radius == pytest.approx(0.2, rel=1e-15)
    q = s.sample(np.array([0.0, 0.1, 0.199]))
    np.testing.assert_allclose(q["rho"], 16.0, rtol=1e-14)
    np.testing.assert_allclose(q["P"], 16.0 / 3.0, rtol=1e-14)
    np.testing.assert_allclose(q["e"], 0.5, rtol=1e-14)
    np.testing.assert_array_equal(q["vr"], 0.0)
    r = np.array([0.201, 0.3, 0.35, 0.5])
    q = s.sample(r)
    np.testing.assert_allclose(q["rho"], 1.0 + t / r, rtol=1e-14)
    np.testing.assert_array_equal(q["vr"], -1.0)
    np.testing.assert_allclose(q["P"], 1e-6 * (1.0 + t / r) ** (5.0 / 3.0), rtol=1e-12)
    np.testing.assert_allclose(q["e"], q["P"] / (2.0 / 3.0 * q["rho"]), rtol=1e-12)
    # t = 0: the initial state
    q0 = exact.solve_case(cases.get("noh-2d"), 0.0).sample(np.array([0.0, 0.5]))
    np.testing.assert_array_equal(q0["rho"], 1.0)
    np.testing.assert_allclose(q0["P"], 1e-6, rtol=1e-14)


@pytest.mark.parametrize("t", [0.3, 0.6])
@pytest.mark.parametrize("radius", [0.25, 0.35, 0.6])
def test_noh_closed_form_conserves_mass(t, radius):
    """For R > t/3: int_0^R rho 2 pi r dr = 16 pi (t/3)^2 + pi (R^2 - t^2/9) + 2 pi t (R - t/3)
    = pi (R + t)^2, the initial mass (rho0 = 1) within R + t, which has fallen inside R."""
    s = exact.solve_case(cases.get("noh-2d"), t)
    mass, _ = quad(lambda r: float(s.sample(np.array([r]))["rho"][0]) * 2.0 * math.pi * r, 0.0, radius,
                   points=[t / 3.0], epsabs=0.0, epsrel=1e-12, limit=200)
    # quadrature of a smooth integrand on each side of the jump: 1e-10 relative is loose
    assert mass == pytest.approx(math.pi * (radius + t) ** 2, rel=1e-10)


def test_noh_valid_until_by_hand_and_dataset():
    """The free edge's rarefaction moves in at u0 + c, c the pre-shock sound speed, largest at
    r_max: c^2 = gamma P0 (rho/rho0)^(gamma - 1) / rho0 with rho = 1 + T/0.35; T solves
    1 - 0.35 = (1 + c(T)) T (a fixed point: c is about 1.8e-3)."""
    T = 0.65
    for _ in range(50):
        c = math.sqrt(5.0 / 3.0 * 1e-6 * (1.0 + T / 0.35) ** (2.0 / 3.0))
        T = 0.65 / (1.0 + c)
    case = cases.get("noh-2d")
    assert exact.valid_until(case) == pytest.approx(T, rel=1e-12)
    assert case.t_end < T  # the window is exact up to t_end
    ds = exact.solve_case(case, 0.6).to_dataset(n=101)
    assert set(ds.data_vars) == {"rho", "vr", "P", "e"} and ds["r"].values[0] == 0.0
    assert ds.attrs["valid_until"] == pytest.approx(T, rel=1e-12)
    # the profile reaches the radius where the closed form still holds: 1 - (1 + c) 0.6
    c06 = math.sqrt(5.0 / 3.0 * 1e-6 * (1.0 + 0.6 / 0.35) ** (2.0 / 3.0))
    assert ds["r"].values[-1] == pytest.approx(1.0 - (1.0 + c06) * 0.6, rel=1e-12)
    assert ds.attrs["shock_radius"] == pytest.approx(0.2, rel=1e-15)


# --------------------------------------------------------------------------------------------
# the impact: 1D on the axis band until the release wave arrives
# --------------------------------------------------------------------------------------------


def _barotropic_impact() -> dict:
    return {
        "dimension": 2,
        "materials": {"m": {"eos": "barotropic", "rho0": 1.0, "Ma": 1.0}},
        "regions": [
            {"shape": "rect", "x0": 0.0, "x1": 0.6, "y0": -0.3, "y1": 0.3, "material": "m", "rho": 1.0, "vx": 1.0},
            {"shape": "rect", "x0": 0.6, "x1": 1.4, "y0": -1.0, "y1": 1.0, "material": "m", "rho": 1.0},
        ],
        "t_end": 0.2, "spacing": 0.05, "mass": 0.0025,
        "window": {"kind": "axis", "band": 0.05},
    }


def test_release_time_by_hand_barotropic():
    """c = 1/Ma = 1 in every state. States: the projectile (v 1: c + |v| = 2), the plate at rest
    (1), the shocked state (v 1/2 by symmetry: 1.5). So s = 2 until the 1D solution ends, and the
    wave from the projectile's edge |y| = 0.3 reaches the band |y| = 0.05 at 0.25 / 2."""
    case = case_from_dict("baro", _barotropic_impact())
    rel = exact.release(case)
    assert rel["edge"] == 0.3 and rel["distance"] == pytest.approx(0.25, rel=1e-15)
    assert rel["speed"] == pytest.approx(2.0, rel=1e-12)
    assert rel["time"] == pytest.approx(0.125, rel=1e-12)
    # the 1D solution (the shocks reach the free ends later) does not cut it shorter
    assert exact.valid_until(case) == pytest.approx(0.125, rel=1e-12)
    ds = exact.solve_case(case, 0.1).to_dataset(n=51)
    assert ds.attrs["valid_until"] == pytest.approx(0.125, rel=1e-12)
    assert ds.attrs["release_time"] == pytest.approx(0.125, rel=1e-12)


def _poly_c(mat, rho, e):
    """Polynomial EOS sound speed, written out: c^2 = (dP/drho)_e + P/rho^2 (dP/de)_rho."""
    rho0, k1, k2, k3, b0, b1 = (mat.param(k) for k in ("rho0", "K1", "K2", "K3", "B0", "B1"))
    mu = rho / rho0 - 1.0
    p = k1 * mu + k2 * mu ** 2 + k3 * mu ** 3 + (b0 + b1 * mu) * rho0 * e
    dpdrho = (k1 + 2 * k2 * mu + 3 * k3 * mu ** 2) / rho0 + b1 * e
    return math.sqrt(dpdrho + p / rho ** 2 * (b0 + b1 * mu) * rho0)


def test_impact_release_time_by_hand():
    """impact-2d: edge 0.6, band 0.05, distance 0.55.

    - The aluminium-on-aluminium impact is symmetric: u* = 0.5328/2. The shock into the plate at
      rest has e* = u*^2/2, P* = rho0 U u*, rho* = rho0 U/(U - u*) with P(rho*, e*) = P*; it
      reaches x = 0.8 at t1 = 0.2/U.
    - Before t1 the fastest state is the light layer at rest, c = sqrt(K1/rho0) = sqrt(2/0.696)
      (aluminium: c0 + |v| = 0.533 + 0.533, and the shocked state's is smaller still).
    - From t1, the light layer behind the transmitted shock: its c + |v| from the exact state.
    - Release time: t1 + (0.55 - s0 t1) / s1, before the next event of the 1D solution.
    """
    case = cases.get("impact-2d")
    al, light = case.material("aluminium"), case.material("light")
    rho0, u_star = 2.785, 0.5328 / 2.0

    def mismatch(U):
        rho_s = rho0 * U / (U - u_star)
        mu = rho_s / rho0 - 1.0
        p_eos = (0.791 * mu + 1.325 * mu ** 2 + 0.8058 * mu ** 3 + (2.03 + 2.03 * mu) * rho0 * u_star ** 2 / 2)
        return p_eos - rho0 * U * u_star

    U = brentq(mismatch, 1.001 * u_star, 10.0, xtol=1e-15)
    t1 = 0.2 / U
    s0 = math.sqrt(2.0 / 0.696)
    assert _poly_c(light, 0.696, 0.0) == pytest.approx(s0, rel=1e-14)
    assert _poly_c(al, 2.785, 0.0) + 0.5328 < s0
    # the states after t1, from the exact solution: c + |v| by the formula above
    states = [st for w in exact_1d.solve_case(exact.counterpart_1d(case), 0.5 * (t1 + 0.3)).waves
              for st in (w["left"], w["right"]) if st is not None]
    s1 = max(_poly_c(case.material(st["material"]), st["rho"], st["e"]) + abs(st["v"]) for st in states)
    assert s1 > 3.0  # the shocked light layer (c about 2.7, v about 0.32)
    t_rel = t1 + (0.55 - s0 * t1) / s1
    rel = exact.release(case)
    assert rel["time"] == pytest.approx(t_rel, rel=1e-9)  # U solved to 1e-15: t1 to ~1e-12
    assert rel["speed"] == pytest.approx(s1, rel=1e-12)
    # no event of the 1D solution between t1 and the release time, so s stays s1 there
    later = [e["time"] for e in exact_1d.events(exact.counterpart_1d(case)) if e["time"] > t1 * (1 + 1e-9)]
    assert min(later) > t_rel
    assert exact.valid_until(case) == rel["time"] < case.t_end
    ds = exact.solve_case(case, 0.25).to_dataset(n=101)
    assert ds.attrs["valid_until"] == rel["time"] and ds.attrs["release_speed"] == rel["speed"]
    assert ds.attrs["band"] == 0.05 and ds["x"].attrs["units"] == "cm"


def test_impact_axis_solution_is_test3():
    s = exact.solve_case(cases.get("impact-2d"), 0.2)
    x = np.linspace(0.0, 1.4, 701)
    q, q1 = s.sample(x), exact_1d.solve_case(cases.get("test3"), 0.2).sample(x)
    for k in ("rho", "v", "P", "e"):
        np.testing.assert_array_equal(q[k], q1[k])


# --------------------------------------------------------------------------------------------
# cases without an exact solution of that kind
# --------------------------------------------------------------------------------------------


def test_exact_refuses_what_it_cannot_solve():
    base = _barotropic_impact()
    with pytest.raises(ConfigError, match="no window, so no exact solution"):
        exact.solve_case(case_from_dict("a", {**base, "window": None}), 0.1)
    with pytest.raises(ConfigError, match="a noh window needs exactly one region, a disc"):
        exact.solve_case(case_from_dict("b", {**base, "window": {"kind": "noh", "r_max": 0.1}}), 0.1)
    with pytest.raises(ConfigError, match=r"regions\[0\] does not span the box in y"):
        exact.solve_case(case_from_dict("c", {**base, "window": {"kind": "planar"}}), 0.1)
    with pytest.raises(ConfigError, match=r"edge at y = -0.3 inside the axis band"):
        exact.valid_until(case_from_dict("d", {**base, "window": {"kind": "axis", "band": 0.4}}))
    with pytest.raises(ConfigError, match="t: got -1.0"):
        exact.solve_case(cases.get("noh-2d"), -1.0)
