"""The standard problems (pipeline/oned/standard_cases.py): each case's exact solution against what
the physics fixes - Toro's tabulated star states, Noh's post-shock state, the symmetric impact's
u* = v/2, the Mie-Gruneisen Hugoniot U_s = C0 + S u_p - and the padding that keeps the free
ends' waves out of the window; the reference-run mechanism of wc-blast."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from pipeline import cases, registry
from pipeline.config import Case, ConfigError
from pipeline.exact import ExactError, riemann, solve_case, valid_until
from pipeline.exact import events as exact_events
from pipeline.oned.standard_cases import BUILTIN

STANDARD = tuple(BUILTIN)
TUBES = ("sod", "vacuum", "blast", "colliding", "water-air")

#: Toro (2009), Table 4.3: p*, u*, rho*_L, rho*_R of tests 1, 2, 3 and 5 (printed to 5-6 digits)
TORO = {
    "sod": (0.30313, 0.92745, 0.42632, 0.26557),
    "vacuum": (0.00189, 0.0, 0.02185, 0.02185),
    "blast": (460.894, 19.5975, 0.57506, 5.99924),
    "colliding": (1691.64, 8.68975, 14.2823, 31.0426),
}


def first_riemann(case):
    return next(e for e in exact_events(case) if e["kind"] == "riemann")


def test_every_standard_case_is_a_builtin_and_loads():
    for name in STANDARD:
        assert name in cases.names()
        case = cases.get(name)
        assert case.description
        run = cases.make_run(name)
        assert run.t_end == case.t_end


@pytest.mark.parametrize("name", sorted(TORO))
def test_toro_star_states(name):
    case = cases.get(name)
    ev = first_riemann(case)
    p, u, rl, rr = TORO[name]
    # tolerance: Toro prints 5-6 significant digits (half a unit in the last one: 2e-5 relative
    # for 0.30313); test 2's p* = 0.00189 has 3 (3e-3), its u* is 0 by symmetry
    rel = 3e-3 if name == "vacuum" else 2e-5
    assert ev["P_star"] == pytest.approx(p, rel=rel)
    assert ev["v_star"] == pytest.approx(u, rel=rel, abs=1e-12)
    res = ev["result"]
    assert res[0]["right"]["rho"] == pytest.approx(rl, rel=rel)
    assert res[1]["left"]["rho"] == pytest.approx(rr, rel=rel)


@pytest.mark.parametrize("name", TUBES + ("noh-1d",))
def test_padding_keeps_the_free_ends_out_of_the_window(name):
    """Until t_end nothing without a closed form happens, and inside the window the tracked
    solution is the single Riemann problem of the two initial states (solved here), sampled
    at xi = (x - x0)/t: the free ends' rarefactions have not reached the window."""
    case = cases.get(name)
    assert valid_until(case) > case.t_end
    t = case.t_end
    a, b = case.window
    x = np.linspace(a, b, 2001)
    got = solve_case(case, t).sample(x)
    mats = [case.material(r.material) for r in case.regions]
    states = [(r.rho, r.v, r.P) for r in case.regions]
    ref = riemann(states[0], states[1], mats[0], mats[1])
    x0 = case.regions[1].x0
    want = ref.sample((x - x0) / t)
    # tolerance: the same solver evaluated twice; 1e-10 covers the spline of a generic (ODE) fan
    for q in ("rho", "v", "P"):
        np.testing.assert_allclose(got[q], want[q], rtol=1e-9, atol=1e-12 * np.max(np.abs(want[q])))


def test_noh_post_shock_state():
    """Planar Noh (1987): behind both shocks rho 4, P 4/3, e 1/2, v 0; shocks at +-t/3."""
    case = cases.get("noh-1d")
    sol = solve_case(case, case.t_end)
    shocks = [w for w in sol.waves if w["kind"] == "shock"]
    assert len(shocks) == 2
    # tolerance: P0 = 1e-6 shifts the strong-shock limit by O(gamma P0 / rho u^2) ~ 2e-6
    for w, sign in zip(shocks, (-1, 1)):
        behind = w["right"] if sign < 0 else w["left"]
        assert behind["rho"] == pytest.approx(4.0, rel=1e-5) and behind["P"] == pytest.approx(4.0 / 3.0, rel=1e-5)
        assert behind["e"] == pytest.approx(0.5, rel=1e-5) and abs(behind["v"]) < 1e-12
        assert w["position"] == pytest.approx(sign * case.t_end / 3.0, rel=1e-5)


def test_water_air_jumps_and_water_isentrope():
    """Air's shock by the ideal-gas Hugoniot (Toro eq. 4.50), written out here; water's
    rarefaction along the stiffened-gas isentrope (P + P_inf) rho^-gamma = const."""
    case = cases.get("water-air")
    ev = first_riemann(case)
    fan, shock = ev["result"]
    assert (fan["kind"], shock["kind"]) == ("rarefaction", "shock")
    g, p_r, rho_r = 1.4, 1e-6, 0.05
    r = ev["P_star"] / p_r
    rho_star = rho_r * ((g + 1) * r + (g - 1)) / ((g - 1) * r + (g + 1))
    # tolerance: the Hugoniot root (brentq, xtol 1e-15 rho)
    assert shock["left"]["rho"] == pytest.approx(rho_star, rel=1e-10)
    water = case.material("water")
    gw, pinf = water.param("gamma"), water.param("P_inf")
    sol = solve_case(case, case.t_end)
    (wf,) = [w for w in sol.waves if w["kind"] == "rarefaction" and w["family"] == "left" and w["left"]["material"] == "water"
             and w["position"][0] > 0.0]
    x = np.linspace(wf["position"][0], wf["position"][1], 101)[1:-1]
    q = sol.sample(x)
    k = (q["P"] + pinf) / q["rho"] ** gw
    # tolerance: the ODE isentrope (DOP853, rtol 1e-13) and its spline table: 1e-8 as for every fan
    assert np.ptp(k) <= 1e-8 * np.mean(k)


def test_cu_al_impact_on_the_mie_gruneisen_hugoniots():
    """Both materials start at rho0, P = 0, e = 0: the reference state of their principal
    Hugoniots, along which U_s = C0 + S u_p holds exactly (docs/equations.md). Aluminium is hit at
    rest (u_p = v*), copper moves at 0.2 (u_p = 0.2 - v*); momentum P* = rho0 U_s u_p on each side."""
    case = cases.get("cu-al-impact")
    ev = first_riemann(case)
    left, right = ev["result"]
    v, vs, ps = 0.2, ev["v_star"], ev["P_star"]
    cu, al = case.material("copper"), case.material("aluminium")
    us_al = al.param("C0") + al.param("S") * vs
    us_cu = cu.param("C0") + cu.param("S") * (v - vs)
    # tolerance: Hugoniot and star-pressure roots at 1e-15, a few operations of round-off
    assert right["speed"] == pytest.approx(us_al, rel=1e-9)
    assert v - left["speed"] == pytest.approx(us_cu, rel=1e-9)
    assert ps == pytest.approx(al.param("rho0") * us_al * vs, rel=1e-9)
    assert ps == pytest.approx(cu.param("rho0") * us_cu * (v - vs), rel=1e-9)
    assert v / 2.0 < vs < v  # copper has the higher impedance: the contact keeps more than half of v


def test_tillotson_symmetric_impact_u_star_is_half_v():
    case = cases.get("al-impact-tillotson")
    ev = first_riemann(case)
    # tolerance: the symmetric root; round-off of the star-pressure brentq
    assert ev["v_star"] == pytest.approx(0.25, rel=1e-12)
    left, right = ev["result"]
    assert left["kind"] == right["kind"] == "shock"
    # mirror images: each shock runs at the same speed relative to the material ahead of it
    assert 0.5 - left["speed"] == pytest.approx(right["speed"], rel=1e-10)


def test_wc_blast_has_no_exact_solution_and_names_its_reference():
    case = cases.get("wc-blast")
    assert case.boundaries == ("wall", "wall")
    assert valid_until(case) < case.t_end  # the first rarefaction reaches a wall at 0.0027
    assert dict(case.reference)["refine"] >= 4
    # the reference key labels the case: it changes no run, so no run_id
    d = copy.deepcopy(BUILTIN["wc-blast"])
    d.pop("reference")
    assert cases.make_run(case).run_id == cases.make_run(Case.from_dict("wc-blast", d)).run_id


def test_missing_reference_is_a_one_line_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    case = cases.get("wc-blast")
    with pytest.raises(ExactError) as err:
        registry.exact_solution(case, case.t_end)
    assert "\n" not in str(err.value) and "pipeline reference wc-blast" in str(err.value)


def test_bad_reference_key_is_refused():
    d = copy.deepcopy(BUILTIN["sod"])
    d["reference"] = {"scheme": "q"}
    with pytest.raises(ConfigError, match="scheme"):
        Case.from_dict("bad", d)
    d["reference"] = 8
    with pytest.raises(ConfigError, match="reference"):
        Case.from_dict("bad", d)


def test_metrics_against_a_reference_agree_with_the_exact_ones_within_the_reference_error(tmp_path, monkeypatch):
    """Sod to t = 0.1 with a reference (n-scheme, equal spacing, refine 4): a refine-1 run scored
    against the reference differs from its score against the exact solution by at most the
    reference's own L1 distance to the exact solution (triangle inequality for the L1 norm, up
    to the interpolation between reference particles, allowed 20 %). The convergence check
    shows the levels' differences falling."""
    from pipeline.oned import reference
    from pipeline.io import write_dataset
    from pipeline.oned.metrics import run_metrics

    monkeypatch.chdir(tmp_path)
    d = copy.deepcopy(BUILTIN["sod"])
    d.update(t_end=0.1, reference={"scheme": "n", "layout": "equal-spacing", "refine": 4})
    case = Case.from_dict("sod-ref", d)
    ref_ds, table = reference.build(case)
    assert [row["refine"] for row in table] == [1, 2]
    assert all(table[1][k] < table[0][k] for k in ("L1_rho", "L1_v", "L1_P"))
    write_dataset(ref_ds, reference.reference_path(case))
    run = registry.run(cases.make_run(case, scheme="n", layout="equal-spacing"))
    m_ref = run_metrics(run)  # through the registry: the stored reference
    exact = solve_case(case, 0.1)
    m_ex = run_metrics(run, exact=exact)
    ref_err = run_metrics(ref_ds, exact=exact)
    for q in ("rho", "v", "P"):
        assert m_ref[f"L1_{q}"] != m_ex[f"L1_{q}"]  # it did use the reference
        assert abs(m_ref[f"L1_{q}"] - m_ex[f"L1_{q}"]) <= 1.2 * ref_err[f"L1_{q}"]


def test_sweep_note_on_runs_past_valid_until_skips_a_case_scored_by_its_reference():
    """wc-blast's shock tracker stops at its first wall interaction (t ~ 0.0027 < t_end 0.038),
    but the case is scored by its reference run, so the sweep's note must not count its runs;
    sod keeps its finite exact-solution limit (its first interaction lies after t_end)."""
    from types import SimpleNamespace

    from pipeline.cli.sweep import valid_until_or_inf

    wc = SimpleNamespace(config=cases.make_run(cases.get("wc-blast"), timestep="cfl"))
    sod = SimpleNamespace(config=cases.make_run(cases.get("sod"), timestep="cfl"))
    assert math.isinf(valid_until_or_inf(wc))
    assert math.isfinite(valid_until_or_inf(sod)) and valid_until_or_inf(sod) > sod.config.t_end
