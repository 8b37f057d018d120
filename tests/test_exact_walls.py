"""Exact solutions with walls and free-end reflections (docs/exact.md, walls and reflections):
the reflected states against mirrored Riemann problems solved here, the jump conditions, the
wall's impulse in the momentum balance, and the interactions that stay without a closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.config import Case, Material
from pipeline.exact import ExactError, riemann, solve_case, valid_until
from pipeline.exact import events as exact_events

from test_exact_cases import initial_totals, totals_piecewise
from test_exact_riemann import rh_residuals

GAS = Material("g", "ideal", (("gamma", 1.4),))


def sod_case(boundaries, xl=-0.5, xr=1.0):
    """Sod's states (Toro test 1) on [xl, xr], discontinuity at 0.5."""
    return Case.from_dict("sod-walls", {
        "materials": {"g": {"eos": "ideal", "gamma": 1.4}},
        "regions": [{"x0": xl, "x1": 0.5, "material": "g", "rho": 1.0, "P": 1.0},
                    {"x0": 0.5, "x1": xr, "material": "g", "rho": 0.125, "P": 0.1}],
        "t_end": 0.3, "spacing": 0.01, "mass": 0.01, "boundaries": boundaries,
    })


def test_shock_reflects_from_a_wall_into_the_mirrored_riemann_state():
    """Sod's shock reaches a right wall at x = 1 at t = 0.5/s. The state behind the reflected
    shock is the star state of the Riemann problem between the incident post-shock state and its
    mirror image (solved here with pipeline.exact.riemann, independently of the tracker): v = 0,
    and the reflected shock satisfies the Rankine-Hugoniot relations written out in the test."""
    case = sod_case({"right": "wall"})
    sod = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAS, GAS)
    s = sod.waves[2]["speed"]
    refl = [e for e in exact_events(case) if e["kind"] == "reflection"]
    assert len(refl) == 1
    ev = refl[0]
    # tolerance: the meeting time gap/speed, a few round-offs
    assert ev["time"] == pytest.approx(0.5 / s, rel=1e-12) and ev["x"] == pytest.approx(1.0, abs=1e-12)
    b = sod.star_right
    mirrored = riemann((b.rho, b.v, b.P), (b.rho, -b.v, b.P), GAS, GAS)
    assert mirrored.v_star == pytest.approx(0.0, abs=1e-12)
    (w,) = ev["result"]
    assert w["kind"] == "shock" and w["family"] == "left"
    # the same root from two solves: brentq's xtol 1e-15 of the pressure scale
    assert ev["P_star"] == pytest.approx(mirrored.P_star, rel=1e-12) and ev["v_star"] == 0.0
    assert w["speed"] == pytest.approx(mirrored.waves[0]["speed"], rel=1e-10)
    assert w["speed"] < 0.0  # it travels back into the tube
    for r in rh_residuals(GAS, w["left"], w["right"], w["speed"]):
        assert abs(r) < 1e-10
    sol = solve_case(case, ev["time"] + 0.02)
    q = sol.sample(np.array([1.0 - 1e-9]))
    assert q["v"][0] == 0.0 and q["P"][0] == pytest.approx(mirrored.P_star, rel=1e-12)


def test_wall_conserves_mass_and_energy_and_momentum_changes_by_its_impulse():
    """Between t = 0 and t = 0.38 (after the reflection at 0.2854 and the reflected shock's
    meeting with the contact at 0.4068 would be too late; valid until 0.42), mass and energy are
    conserved (the wall does no work, the free end is at P = 0) and momentum changes by minus
    the wall's impulse int P_wall dt: P_R = 0.1 until the shock arrives, then the mirrored star
    pressure (computed here with pipeline.exact.riemann)."""
    case = sod_case({"right": "wall"})
    t = 0.38
    assert valid_until(case) > t
    sod = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAS, GAS)
    t_hit = 0.5 / sod.waves[2]["speed"]
    b = sod.star_right
    p_wall = riemann((b.rho, b.v, b.P), (b.rho, -b.v, b.P), GAS, GAS).P_star
    impulse = 0.1 * t_hit + p_wall * (t - t_hit)
    m0, J0, E0, _ = initial_totals(case)
    m, J, E = totals_piecewise(solve_case(case, t), 56001)
    # tolerance: trapezoids on each smooth piece between the fronts (docs/exact.md: 1e-11 to 3e-9
    # measured; the vacuum fan of the free end thins to rho = 0), 1e-6 of the totals
    assert m == pytest.approx(m0, rel=1e-6) and E == pytest.approx(E0, rel=1e-6)
    assert J - J0 == pytest.approx(-impulse, abs=1e-6 * m0)
    assert impulse > 0.1 * t  # the reflection raised the wall pressure


def test_wall_at_rest_next_to_still_gas_emits_nothing_and_a_receding_gas_a_rarefaction():
    """A wall beside gas at rest emits no wave. Gas moving away from a right wall at 0.5 (rho 1,
    P 1): the mirrored problem (1, -0.5, 1) | (1, 0.5, 1) gives two rarefactions with v* = 0;
    the wall's side keeps the left one (its head at -c = -sqrt(1.4))."""
    still = sod_case({"left": "wall", "right": "wall"})
    assert [e["kind"] for e in exact_events(still, 0.0)] == ["riemann"]
    case = Case.from_dict("recede", {
        "materials": {"g": {"eos": "ideal", "gamma": 1.4}},
        "regions": [{"x0": 0.0, "x1": 1.0, "material": "g", "rho": 1.0, "v": -0.5, "P": 1.0}],
        "t_end": 0.1, "spacing": 0.01, "mass": 0.01, "boundaries": {"right": "wall"},
    })
    ev = [e for e in exact_events(case) if e["kind"] == "wall"][0]
    mirrored = riemann((1.0, -0.5, 1.0), (1.0, 0.5, 1.0), GAS, GAS)
    (w,) = ev["result"]
    assert w["kind"] == "rarefaction" and w["family"] == "left"
    assert ev["P_star"] == pytest.approx(mirrored.P_star, rel=1e-12) and ev["v_star"] == 0.0
    assert w["head_speed"] == pytest.approx(-0.5 - math.sqrt(1.4), rel=1e-13)
    sol = solve_case(case, 0.1)
    near_wall = sol.sample(np.array([1.0 - 1e-9]))
    assert near_wall["v"][0] == pytest.approx(0.0, abs=1e-12)
    assert near_wall["P"][0] == pytest.approx(mirrored.P_star, rel=1e-10)


def test_planar_noh_against_a_wall():
    """Gas (ideal 5/3, rho 1, P 1e-6) moving at v = -1 onto a left wall: the wall emits a shock
    of speed 1/3 with rho 4, P 4/3, e 1/2, v 0 behind it (Noh 1987, strong-shock limit:
    rho2/rho1 = (g+1)/(g-1) = 4, P = rho1 u^2 (g+1)/2 ... = 4/3)."""
    case = Case.from_dict("noh-wall", {
        "materials": {"g": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [{"x0": 0.0, "x1": 1.0, "material": "g", "rho": 1.0, "v": -1.0, "P": 1e-6}],
        "t_end": 0.5, "spacing": 0.01, "mass": 0.01, "boundaries": {"left": "wall"},
    })
    sol = solve_case(case, 0.3)
    (shock,) = [w for w in sol.waves if w["kind"] == "shock"]
    behind = shock["left"]
    # tolerance: the initial pressure 1e-6 shifts the strong-shock values by O(gamma P0/rho) ~ 2e-6
    assert shock["speed"] == pytest.approx(1.0 / 3.0, rel=1e-5)
    assert behind["rho"] == pytest.approx(4.0, rel=1e-5) and behind["P"] == pytest.approx(4.0 / 3.0, rel=1e-5)
    assert behind["e"] == pytest.approx(0.5, rel=1e-5) and behind["v"] == 0.0


def test_a_rarefaction_reaching_a_wall_stays_unsolved_with_time_place_and_waves():
    """Sod with a left wall at -0.5: its rarefaction head (speed -c_L = -sqrt(1.4)) reaches the
    wall at t = 1/sqrt(1.4): a non-centred reflection, no closed form; valid_until is then."""
    case = sod_case({"left": "wall", "right": "wall"}, xl=-0.5, xr=3.0)
    want = 1.0 / math.sqrt(1.4)
    assert valid_until(case) == pytest.approx(want, rel=1e-12)
    last = exact_events(case)[-1]
    assert last["kind"] == "unsolved" and "rarefaction reaches the left wall" in last["reason"]
    assert last["x"] == pytest.approx(-0.5, abs=1e-12)
    assert [f["kind"] for f in last["incoming"]] == ["wall", "head"]
    with pytest.raises(ExactError, match="rarefaction reaches the left wall"):
        solve_case(case, want + 0.01)


def test_periodic_ends_are_not_tracked():
    case = sod_case("periodic")
    assert valid_until(case) == 0.0
    assert "periodic" in exact_events(case)[-1]["reason"]
    solve_case(case, 0.0)  # the initial data still samples
    with pytest.raises(ExactError, match="periodic"):
        solve_case(case, 0.01)
