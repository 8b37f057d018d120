"""Exact solutions of the paper's cases: wave tracking, events, conservation, Rankine-Hugoniot,
rarefaction invariants, interface positions and the Exact dataset (docs/equations.md:
cases, layouts and particle counts; exact solutions)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pipeline import cases
from pipeline.config import material_table
from pipeline.exact import ExactError, solve_case, valid_until
from pipeline.exact import events as exact_events
from pipeline.sph import eos

from test_exact_riemann import check_fan, rh_residuals

#: the paper's cases with the mach ratios it ran (test1: Figs. 1-2 at 2, Fig. 3 at 0.5)
PAPER = [("test1", None), ("test1", 0.5), ("test2", None), ("test2-price", None), ("test3", None)]


def run_of(name, ratio=None):
    return cases.make_run(name, mach_ratio=ratio)


def eos_of(case, material_name):
    k, par = material_table(case.materials)
    i = case.material_index(material_name)
    return int(k[i]), par[i]


def c_at(case, st):
    k, par = eos_of(case, st["material"])
    return math.sqrt(eos.sound_speed2(k, par, st["rho"], st["e"]))


def initial_totals(case):
    """Mass, momentum, energy and sum rho|v| of the initial data, from the case's regions."""
    m = J = E = A = 0.0
    for r in case.regions:
        k, par = eos_of(case, r.material)
        if r.e is not None:
            e = r.e
        elif case.material(r.material).eos == "barotropic":
            e = 0.0  # the barotropic default (pipeline.config.Region)
        else:
            e = eos.energy_from_pressure(k, par, r.rho, r.P)
        L = r.x1 - r.x0
        m += r.rho * L
        J += r.rho * r.v * L
        A += r.rho * abs(r.v) * L
        E += r.rho * (e + 0.5 * r.v**2) * L
    return m, J, E, A


def breakpoints(sol):
    xs = [*sol.domain]
    for w in sol.waves:
        xs.extend(w["position"] if isinstance(w["position"], list) else [w["position"]])
    return np.unique(np.clip(xs, *sol.domain))


def totals_piecewise(sol, n_total):
    """Totals by the trapezoid rule on each smooth piece between the reported wave positions,
    ``n_total`` points in all (each piece gets points in proportion to its length)."""
    xb = breakpoints(sol)
    L = xb[-1] - xb[0]
    m = J = E = 0.0
    for a, b in zip(xb[:-1], xb[1:]):
        if b - a <= 0:
            continue
        n = max(3, int(round(n_total * (b - a) / L)))
        # stay a hair inside the piece so that each end samples the piece's own state
        x = np.linspace(a, b, n)
        x[0], x[-1] = a + 1e-13 * L, b - 1e-13 * L
        q = sol.sample(x)
        rho, v, e = q["rho"], q["v"], q["e"]
        m += np.trapezoid(rho, x)
        J += np.trapezoid(rho * v, x)
        E += np.trapezoid(rho * (e + 0.5 * v * v), x)
    return m, J, E


def totals_uniform(sol, n):
    x = np.linspace(*sol.domain, n)
    q = sol.sample(x)
    rho, v, e = q["rho"], q["v"], q["e"]
    return (np.trapezoid(rho, x), np.trapezoid(rho * v, x), np.trapezoid(rho * (e + 0.5 * v * v), x)), x[1] - x[0]


# --------------------------------------------------------------------------------------------
# valid_until and the event lists
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name,ratio", PAPER + [("test1", 1.0), ("test1", 4.0)])
def test_valid_until_covers_paper_t_end(name, ratio):
    run = run_of(name, ratio)
    vu = valid_until(run.case)
    assert vu >= run.t_end
    evs = exact_events(run.case)
    # the tracker stops at its first unsolved interaction, exactly at valid_until
    unsolved = [e for e in evs if e["kind"] == "unsolved"]
    assert len(unsolved) == 1 and unsolved[0] is not None and evs[-1]["kind"] == "unsolved"
    assert evs[-1]["time"] == vu
    assert all(e["time"] <= vu for e in evs)
    # events come in time order
    times = [e["time"] for e in evs]
    assert times == sorted(times)


@pytest.mark.parametrize("name,ratio,impact", [("test1", 2.0, 1.0), ("test1", 0.5, 1.0), ("test3", None, 0.5328)])
def test_impact_event_list(name, ratio, impact):
    run = run_of(name, ratio)
    case = run.case
    evs = exact_events(case)
    # 1. the impact at x = 0.6: symmetric, two shocks, contact at u = impact / 2
    e0 = evs[0]
    assert (e0["time"], e0["x"], e0["kind"]) == (0.0, 0.6, "riemann")
    assert [(w["kind"], w["family"]) for w in e0["result"]] == [("shock", "left"), ("shock", "right")]
    assert e0["v_star"] == pytest.approx(impact / 2.0, rel=1e-12)
    s_right = e0["result"][1]["speed"]
    # 2. that shock reaches x = 0.8 after 0.2 / s and splits into reflected + transmitted waves
    e1 = evs[1]
    assert e1["kind"] == "riemann"
    assert e1["x"] == pytest.approx(0.8, abs=1e-12)
    assert e1["time"] == pytest.approx(0.2 / s_right, rel=1e-12)
    assert [f["kind"] for f in e1["incoming"]] == ["shock", "contact"]
    assert e1["incoming"][1]["origin"] == [0.8]
    fams = [w["family"] for w in e1["result"]]
    assert fams == ["left", "right"]
    assert e1["result"][1]["kind"] == "shock"  # transmitted into the uncompressed layer
    # the reflected wave: a rarefaction iff shocking the light layer to the incident pressure p1
    # would push it faster than u1 (independent test with the light layer's Hugoniot)
    p1, u1 = e0["P_star"], e0["v_star"]
    light = case.material(case.regions[2].material)
    k, par = eos_of(case, light.name)
    rho0 = case.regions[2].rho
    from scipy.optimize import brentq

    def g(rho):
        return eos.pressure(k, par, rho, 0.5 * p1 * (1.0 / rho0 - 1.0 / rho)) - p1

    rho_s = brentq(g, rho0, 100.0 * rho0, xtol=1e-15)
    u_light = math.sqrt(p1 * (1.0 / rho0 - 1.0 / rho_s))
    expect = "rarefaction" if u_light > u1 else "shock"
    assert e1["result"][0]["kind"] == expect
    # 3. nothing without a closed form before the paper's t_end
    before = [e for e in evs if e["time"] <= run.t_end]
    assert all(e["kind"] in ("riemann", "crossing", "enter_fan", "exit_fan") for e in before)
    assert valid_until(case) >= run.t_end


def test_test1_reflected_wave_is_a_rarefaction_for_both_paper_mach_ratios():
    """Spec: Ma = 2 (c = 1/2, impedance 0.25 * 0.5) gives a reflected rarefaction. Ma = 0.5
    (c = 2, impedance 0.25 * 2 = 0.5 < 1) does too: the light layer is softer either way."""
    for ratio in (2.0, 0.5):
        e1 = exact_events(run_of("test1", ratio).case)[1]
        assert e1["result"][0]["kind"] == "rarefaction"
        assert e1["P_star"] < exact_events(run_of("test1", ratio).case)[0]["P_star"]


def test_beyond_valid_until_is_a_one_line_error():
    case = run_of("test1").case
    vu = valid_until(case)
    with pytest.raises(ExactError) as err:
        solve_case(case, vu + 0.01)
    msg = str(err.value)
    assert "\n" not in msg and "valid_until" in msg and "rarefaction meets another wave" in msg
    solve_case(case, vu)  # at valid_until itself the solution still holds


def test_test2_free_ends_emit_vacuum_rarefactions_out_of_reach():
    run = run_of("test2")
    sol = solve_case(run.case, run.t_end)
    fans = [w for w in sol.waves if w["kind"] == "rarefaction" and w["vacuum"]]
    assert len(fans) == 2
    gamma = 5.0 / 3.0
    c_left = math.sqrt(gamma)  # rho = 1, P = 1
    # vacuum front speed u - 2c/(gamma - 1) (Toro eq. 4.77): the domain end
    assert sol.domain[0] == pytest.approx(-0.5 - 2.0 * c_left / (gamma - 1.0) * run.t_end, rel=1e-13)
    # the fans' heads stay outside the measurement window [0, 1] at t_end
    heads = [w["head"] for w in fans]
    assert heads[0] < 0.0 and heads[1] > 1.0


# --------------------------------------------------------------------------------------------
# Every shock: Rankine-Hugoniot and Lax; every rarefaction: the Riemann invariant
# --------------------------------------------------------------------------------------------


def all_shocks(case, t):
    shocks = [w for w in solve_case(case, t).waves if w["kind"] == "shock"]
    for ev in exact_events(case):
        shocks += [w for w in ev.get("result", []) if w["kind"] == "shock"]
    return shocks


@pytest.mark.parametrize("name,ratio", PAPER)
def test_every_shock_satisfies_rankine_hugoniot_and_lax(name, ratio):
    run = run_of(name, ratio)
    case = run.case
    shocks = all_shocks(case, run.t_end)
    assert shocks
    for w in shocks:
        a, b = w["left"], w["right"]
        assert a["material"] == b["material"]
        for r in rh_residuals(case.material(a["material"]), a, b, w["speed"]):
            assert abs(r) < 1e-10
        if case.material(a["material"]).eos != "barotropic":
            for st in (a, b):
                k, par = eos_of(case, st["material"])
                assert eos.pressure(k, par, st["rho"], st["e"]) == pytest.approx(st["P"], rel=1e-11, abs=1e-12)
        s, ca, cb = w["speed"], c_at(case, a), c_at(case, b)
        if w["family"] == "right":  # ahead = right state
            assert b["v"] + cb < s < a["v"] + ca
            assert a["P"] > b["P"]
        else:
            assert b["v"] - cb < s < a["v"] - ca
            assert b["P"] > a["P"]


@pytest.mark.parametrize("name,ratio", PAPER)
def test_every_rarefaction_keeps_its_riemann_invariant(name, ratio):
    run = run_of(name, ratio)
    case = run.case
    t = run.t_end
    sol = solve_case(case, t)
    fans = [w for w in sol.waves if w["kind"] == "rarefaction"]
    assert fans  # test1: reflected at 0.8; test2: the tube and both free ends; test3: at 0.8
    for w in fans:
        xc, tc = w["centre"]
        sign = -1 if w["family"] == "left" else 1
        x = np.linspace(w["head"], w["tail"], 4001)[1:-1]
        if w["vacuum"]:
            x = x[:-50]  # keep off rho -> 0, where c/rho is singular for the quadrature
        mat = case.material((w["left"] or w["right"])["material"])
        check_fan(mat, lambda xi: sol.sample(xc + xi * (t - tc)), (x - xc) / (t - tc), sign)


def test_polynomial_rarefaction_present_in_test3():
    run = run_of("test3")
    sol = solve_case(run.case, run.t_end)
    fans = [w for w in sol.waves if w["kind"] == "rarefaction"]
    assert len(fans) == 1 and fans[0]["left"]["material"] == "aluminium"
    assert fans[0]["right"]["P"] < fans[0]["left"]["P"]


# --------------------------------------------------------------------------------------------
# Conservation of the sampled solution, and sampling error falling with the grid
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name,ratio", PAPER)
def test_sampled_totals_equal_initial_totals(name, ratio):
    """The ends are free (P = 0 outside, moving with the material), so nothing crosses them:
    mass, momentum and energy over the material domain at t_end equal the initial totals."""
    run = run_of(name, ratio)
    sol = solve_case(run.case, run.t_end)
    m0, J0, E0, A0 = initial_totals(run.case)
    m, J, E = totals_piecewise(sol, 56001)
    # 56001 points on the smooth pieces: trapezoid error O(h^2) inside fans, ~1e-9
    assert m == pytest.approx(m0, rel=1e-6)
    assert abs(J - J0) <= 1e-6 * A0 if A0 > 0 else abs(J) <= 1e-6 * m0
    assert E == pytest.approx(E0, rel=1e-6)


@pytest.mark.parametrize("name,ratio", [("test1", None), ("test2", None), ("test3", None)])
def test_uniform_grid_sampling_error_falls_with_points(name, ratio):
    """On a uniform grid each discontinuity costs at most |jump| h / 2 in the trapezoid rule:
    the measured error obeys that bound, which falls as 1/N."""
    run = run_of(name, ratio)
    sol = solve_case(run.case, run.t_end)
    exact = totals_piecewise(sol, 200001)
    L = sol.domain[1] - sol.domain[0]
    xb = breakpoints(sol)[1:-1]
    d = 1e-12 * L
    ql, qr = sol.sample(xb - d), sol.sample(xb + d)

    def dens(q):
        return [q["rho"], q["rho"] * q["v"], q["rho"] * (q["e"] + 0.5 * q["v"] ** 2)]

    jumps = [np.sum(np.abs(a - b)) for a, b in zip(dens(ql), dens(qr))]
    errs = []
    for n in (5601, 56001, 560001):
        got, h = totals_uniform(sol, n)
        err = [abs(g - e) for g, e in zip(got, exact)]
        for k in range(3):
            assert err[k] <= 0.5 * h * jumps[k] * (1 + 1e-6) + 1e-9
        errs.append(max(e / max(abs(x), 1e-300) for e, x in zip(err, exact)))
    assert errs[2] < errs[0] / 10.0


# --------------------------------------------------------------------------------------------
# Interfaces, sampling, determinism, the dataset
# --------------------------------------------------------------------------------------------


def test_interface_positions_test1():
    run = run_of("test1")
    case, t = run.case, run.t_end
    sol = solve_case(case, t)
    e0, e1 = exact_events(case)[:2]
    # the contact that started at 0.8: at rest until the shock arrives, then at u*
    assert sol.interface_position(0.8) == pytest.approx(0.8 + e1["v_star"] * (t - e1["time"]), rel=1e-13)
    assert sol.interface_position(1.2) == 1.2  # nothing reached it yet
    assert sol.interface_position(0.0) == pytest.approx(t, rel=1e-14)  # free end moving at v = 1
    # a material point between the lines keeps the mass to its left (Lagrangian coordinate)
    x06, x07, x08 = (sol.interface_position(x) for x in (0.6, 0.7, 0.8))
    assert x06 < x07 < x08
    xg = np.linspace(x06, x07, 20001)
    assert np.trapezoid(sol.sample(xg)["rho"], xg) == pytest.approx(0.1, rel=1e-6)
    # the line from 0.6 crossed the reflected fan: now at its exit point + u* (t - t_exit)
    exit_ev = [e for e in exact_events(case) if e["kind"] == "exit_fan"][0]
    assert x06 == pytest.approx(exit_ev["x"] + e1["v_star"] * (t - exit_ev["time"]), rel=1e-12)


def test_sample_outside_and_materials():
    run = run_of("test1")
    sol = solve_case(run.case, run.t_end)
    xl, xr = sol.domain
    q = sol.sample(np.array([xl - 1e-9, xl, 0.5 * (xl + xr), xr, xr + 1e-9]))
    assert np.isnan(q["rho"][0]) and np.isnan(q["P"][-1])
    assert list(q["material"][[0, -1]]) == [-1, -1]
    assert np.all(np.isfinite(q["rho"][1:-1]))
    # the material switches at the tracked contacts
    x08, x12 = sol.interface_position(0.8), sol.interface_position(1.2)
    mid, out = run.case.material_index("middle"), run.case.material_index("outer")
    assert mid != out
    q = sol.sample(np.array([x08 - 1e-9, x08 + 1e-9, x12 - 1e-9, x12 + 1e-9]))
    assert list(q["material"]) == [out, mid, mid, out]


def test_deterministic_bit_identical():
    run = run_of("test3")
    a = solve_case(run.case, run.t_end, cached=False).to_dataset(1001)
    b = solve_case(run.case, run.t_end, cached=False).to_dataset(1001)
    for v in ("x", "rho", "v", "P", "e", "material"):
        assert a[v].values.tobytes() == b[v].values.tobytes()
    assert a.attrs["waves"] == b.attrs["waves"]


def test_exact_dataset_contract():
    run = run_of("test2")
    ds = solve_case(run.case, run.t_end).to_dataset()
    assert ds.sizes["x"] == 5601
    for v in ("x", "rho", "v", "P", "e"):
        assert "units" in ds[v].attrs and "long_name" in ds[v].attrs
    assert ds.attrs["case"] == "test2" and ds.attrs["t"] == 0.2
    waves = json.loads(ds.attrs["waves"])
    assert [w["kind"] for w in waves] == ["rarefaction", "rarefaction", "contact", "shock", "rarefaction"]
    x = ds["x"].values
    assert np.all(np.diff(x) > 0) and (x[0], x[-1]) == solve_case(run.case, run.t_end).domain


@pytest.mark.parametrize("name", ["test1", "test2", "test3"])
def test_t0_reproduces_initial_data(name):
    case = run_of(name).case
    sol = solve_case(case, 0.0)
    assert sol.domain == case.domain
    mids = np.array([0.5 * (r.x0 + r.x1) for r in case.regions])
    q = sol.sample(mids)
    assert list(q["rho"]) == [r.rho for r in case.regions]
    assert list(q["v"]) == [r.v for r in case.regions]
    assert list(q["material"]) == [case.material_index(r.material) for r in case.regions]
    ends = sol.sample(np.array(case.domain))
    assert list(ends["rho"]) == [case.regions[0].rho, case.regions[-1].rho]


def test_user_case_free_ends_of_a_compressed_slab():
    """A user-defined case: an aluminium slab at rest under P = 0.2 Mbar. Both free ends emit
    a rarefaction to P = 0 (polynomial EOS: a finite density at P = 0, not vacuum); the heads
    meet in the middle at t = (L/2)/c, which is then valid_until. Before that, mass and
    energy are conserved and the ends move outwards at the speed behind the fans."""
    from pipeline.config import Case

    al = dict(cases.BUILTIN["test3"]["materials"]["aluminium"])
    case = Case.from_dict("slab", {
        "materials": {"al": al},
        "regions": [{"x0": 0.0, "x1": 1.0, "material": "al", "rho": 3.0, "P": 0.2}],
        "t_end": 0.5, "spacing": 0.01, "mass": 0.03,
    })
    k, par = eos_of(case, "al")
    e0 = eos.energy_from_pressure(k, par, 3.0, 0.2)
    c0 = math.sqrt(eos.sound_speed2(k, par, 3.0, e0))
    vu = valid_until(case)
    assert vu == pytest.approx(0.5 / c0, rel=1e-12)
    assert exact_events(case)[-1]["reason"].startswith("a rarefaction meets another wave")
    t = 0.9 * vu
    sol = solve_case(case, t)
    kinds = [w["kind"] for w in sol.waves]
    assert kinds == ["rarefaction", "rarefaction"]
    left_fan = sol.waves[0]
    assert left_fan["left"]["P"] == pytest.approx(0.0, abs=1e-12) and not left_fan["vacuum"]
    u_end = left_fan["left"]["v"]
    assert u_end < 0 and sol.domain[0] == pytest.approx(u_end * t, rel=1e-12)
    assert sol.domain[1] == pytest.approx(1.0 - u_end * t, rel=1e-12)  # mirror image
    m0, J0, E0, _ = initial_totals(case)
    m, J, E = totals_piecewise(sol, 56001)
    assert m == pytest.approx(m0, rel=1e-6) and E == pytest.approx(E0, rel=1e-6)
    assert abs(J) <= 1e-9 * m0 * abs(u_end)


@pytest.mark.parametrize("x0", [0.3, 0.7])
def test_first_shock_at_a_free_end_reflects_a_rarefaction_to_zero_pressure(x0):
    """A barotropic slab (rho0 1, Ma 1: c = 1, docs/equations.md, equations of state) on [0, 1], its part left of x0 moving at
    v = 1 into the part at rest. Both ends are at P = 0 (rho = rho0), so they emit nothing and
    move with the material (docs/equations.md, cases, layouts and particle counts). By hand: symmetric impact, u* = 1/2; the right shock of
    speed s satisfies mass rho0 s = rho* (s - u*) and momentum P* = rho0 s u* with
    P* = c^2 (rho* - rho0), so s (s - u*) = c^2, s = (u* + sqrt(u*^2 + 4 c^2))/2; the left shock
    is its mirror image about u*, speed 1 - s. The left shock meets the left end (speed 1) at
    t = x0/s, the right shock the right end (at rest) at t = (1 - x0)/s. At the earlier one the
    end emits a rarefaction from the star state (rho* = s/(s - u*), u*) back to P = 0, i.e.
    rho = rho0; along it u -/+ c ln rho is constant (Riemann invariant of the barotropic EOS),
    so the end leaves at u* - c ln rho* (left end) or u* + c ln rho* (right end)."""
    from pipeline.config import Case

    case = Case.from_dict("slab-impact", {
        "materials": {"b": {"eos": "barotropic", "rho0": 1.0, "Ma": 1.0}},
        "regions": [{"x0": 0.0, "x1": x0, "material": "b", "rho": 1.0, "v": 1.0},
                    {"x0": x0, "x1": 1.0, "material": "b", "rho": 1.0}],
        "t_end": 0.1, "spacing": 0.01, "mass": 0.01,
    })
    v_star, c = 0.5, 1.0
    s = 0.5 * (v_star + math.sqrt(v_star**2 + 4.0 * c**2))
    t_left, t_right = x0 / s, (1.0 - x0) / s
    want = min(t_left, t_right)
    refl = [e for e in exact_events(case) if e["kind"] == "reflection"][0]
    # tolerance: the tracker's meeting time gap/ds is exact up to round-off of a few operations
    assert refl["time"] == pytest.approx(want, rel=1e-12)
    left_end = t_left < t_right
    x_meet = t_left if left_end else 1.0  # the left end has moved to x = t
    assert refl["x"] == pytest.approx(x_meet, abs=1e-12)
    rho_star = s / (s - v_star)
    u_end = v_star - c * math.log(rho_star) if left_end else v_star + c * math.log(rho_star)
    (fan,) = refl["result"]
    assert fan["kind"] == "rarefaction" and fan["family"] == ("right" if left_end else "left")
    # tolerance: the Hugoniot root (brentq, xtol 1e-15 rho) and a logarithm
    assert refl["P_star"] == pytest.approx(0.0, abs=1e-12) and refl["v_star"] == pytest.approx(u_end, rel=1e-11)
    # head into the star state at u* -/+ c, tail at the end's new speed -/+ c
    sign = 1.0 if left_end else -1.0
    assert fan["head_speed"] == pytest.approx(v_star + sign * c, rel=1e-12)
    assert fan["tail_speed"] == pytest.approx(u_end + sign * c, rel=1e-11)
    # afterwards the end moves at u_end
    t = want + 0.01
    end_x = solve_case(case, t).domain[0 if left_end else 1]
    assert end_x == pytest.approx(x_meet + u_end * 0.01, abs=1e-12)
    # the shock speeds the tracker uses are the hand values (round-off of the Hugoniot root)
    speeds = sorted(w["speed"] for w in solve_case(case, 0.5 * want).waves if w["kind"] == "shock")
    assert speeds == pytest.approx([1.0 - s, s], rel=1e-12)


def test_untracked_material_points_move_by_hand_kinematics_test1():
    """Material points that start inside a region (not at an interface) are located by their
    Lagrangian mass coordinate. At t = 0.1 in test1 (Ma = 2), by hand (barotropic, c = 1 in
    the outer layers, docs/equations.md, equations of state): the impact at 0.6 sends shocks of speed s and 1 - s,
    s (s - 1/2) = 1, behind which the material moves at u* = 1/2. The right shock reaches the
    light layer only at t = 0.2/s > 0.1, so the point from 1.0 (rho 0.25: its mass coordinate
    0.85 differs from its length coordinate) is still at rest; the point from 0.7 was hit at
    0.1/s and has since moved at 1/2; the point from 0.3 still moves at v = 1 (the left shock
    reaches it at 0.3/s = 0.234)."""
    run = run_of("test1")
    t = 0.1
    sol = solve_case(run.case, t)
    s = 0.5 * (0.5 + math.sqrt(0.25 + 4.0))
    assert 0.2 / s > t and 0.3 / s > t > 0.1 / s
    # tolerance: the brentq root in x (xtol 1e-14 L) and the Hugoniot round-off
    assert sol.interface_position(1.0) == pytest.approx(1.0, abs=1e-11)
    assert sol.interface_position(0.7) == pytest.approx(0.7 + 0.5 * (t - 0.1 / s), abs=1e-11)
    assert sol.interface_position(0.3) == pytest.approx(0.3 + t, abs=1e-11)
