"""The 2D standard problems (sedov-2d, gresho-2d, square-2d): their exact solutions against
independent checks, their metrics on synthetic runs with known scores, and each case through the
command line (run a few steps, exact, show)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from pipeline.config import ConfigError, Numerics, RunConfig
from pipeline.registry import case_from_dict, exact_solution
from pipeline.twod import cases as builtin
from pipeline.twod import metrics as M
from pipeline.twod.vortex import gresho

ROOT = Path(__file__).resolve().parents[1]

# --------------------------------------------------------------------------------------------
# Exact solutions
# --------------------------------------------------------------------------------------------


def _case(name, data=None):
    return case_from_dict(name, data if data is not None else builtin.BUILTIN[name])


def test_gresho_profile_is_in_centrifugal_balance_and_continuous():
    r = np.linspace(0.01, 0.6, 300)
    r = r[(np.abs(r - 0.2) > 2e-3) & (np.abs(r - 0.4) > 2e-3)]  # the kinks of v_phi
    d = 1e-6
    vphi, _ = gresho(r)
    dpdr = (gresho(r + d)[1] - gresho(r - d)[1]) / (2 * d)
    # dP/dr = rho v_phi^2 / r (rho = 1); central differences at 1e-6 of a smooth P: ~1e-9
    np.testing.assert_allclose(dpdr, vphi ** 2 / r, atol=1e-7)
    for edge in (0.2, 0.4):  # P and v_phi continuous at the ring's edges (to 1e-9 over 1e-10)
        lo, hi = gresho(np.array([edge - 1e-10])), gresho(np.array([edge + 1e-10]))
        assert lo[0][0] == pytest.approx(hi[0][0], abs=1e-8)
        assert lo[1][0] == pytest.approx(hi[1][0], abs=1e-8)
    # the usual normalisation: v_phi = 1 at r = 0.2, P(0) = 5 so P = 3 + 4 ln 2 outside
    ex = exact_solution(_case("gresho-2d"), 0.7)
    assert ex.sample(np.array([0.2]))["vphi"][0] == pytest.approx(1.0, rel=1e-12)
    assert ex.sample(np.array([0.45]))["P"][0] == pytest.approx(3.0 + 4.0 * math.log(2.0), rel=1e-12)


def test_gresho_initial_particles_carry_the_profile():
    from pipeline.twod.layouts import initial_particles

    data = builtin.gresho(spacing=0.05)
    p = initial_particles(RunConfig(_case("g", data), Numerics(layout="equal-spacing")))
    r = np.hypot(p.x, p.y)
    vphi, dp = gresho(r)
    # (vx, vy) is v_phi along phi-hat, e = P / ((gamma - 1) rho) (round-off only)
    np.testing.assert_allclose(p.x * p.vy - p.y * p.vx, r * vphi, atol=1e-14)
    np.testing.assert_allclose(p.x * p.vx + p.y * p.vy, 0.0, atol=1e-14)
    np.testing.assert_allclose(p.e, (5.0 + dp) / (2.0 / 3.0), rtol=1e-14)


def test_square_exact_is_the_advected_initial_state():
    data = builtin.square(vx=1.0, vy=0.5)
    ex = exact_solution(_case("sq", data), 0.5)
    # after t = 0.5 the square's centre moved by (0.5, 0.25): x wraps to -0.5 in the unit box
    assert ex.centre[0] == pytest.approx(-0.5) or ex.centre[0] == pytest.approx(0.5)
    assert ex.centre[1] == pytest.approx(0.25)
    q = ex.sample_xy(np.array([0.45, 0.0, -0.45]), np.array([0.25, 0.25, 0.1]))
    assert list(q["rho"]) == [4.0, 1.0, 4.0]  # both sides of the periodic seam are inside
    assert np.all(q["P"] == 2.5) and np.all(q["vx"] == 1.0)
    # a point 0.1 outside the square's side, and its corner at distance sqrt(2) 0.1
    rest = exact_solution(_case("square-2d"), 1.0)
    np.testing.assert_allclose(rest.edge_distance(np.array([0.35, 0.35, 0.0]), np.array([0.0, 0.35, 0.0])),
                               [0.1, math.sqrt(2) * 0.1, 0.25], rtol=1e-12)


def test_sedov_case_deposits_exactly_its_energy():
    from pipeline.twod.layouts import initial_particles

    data = builtin.sedov(spacing=0.05)
    case = _case("s", data)
    ex = exact_solution(case, 1.0)
    for layout in ("equal-mass", "equal-spacing", "cvt-equal-volume"):
        p = initial_particles(RunConfig(case, Numerics(layout=layout)))
        e_amb = 1e-6 / 0.4
        # the hot square is lattice cells: sum m (e - e_amb) is E to round-off
        assert float(np.sum(p.m * (p.e - e_amb))) == pytest.approx(builtin.SEDOV_ENERGY, rel=1e-12)
    assert ex.blast.energy == pytest.approx(builtin.SEDOV_ENERGY, rel=1e-12)
    # the shock (R = 0.75 at t = 1) reaches 1 / 1.1 of the half-box at t = (0.909 / 0.75)^2
    assert ex.valid_until == pytest.approx((1.0 / 1.1 / ex.shock_radius) ** 2, rel=1e-9)


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["regions"].pop(), "two regions"),
    (lambda d: d["regions"][1].update(rho=2.0), "ambient density"),
    (lambda d: d["regions"][1].update(e=1e-7), "hotter"),
])
def test_sedov_window_errors(edit, match):
    from pipeline.exact import ExactError

    data = builtin.sedov(spacing=0.05)
    edit(data)
    with pytest.raises(ExactError, match=match):
        exact_solution(_case("s", data), 1.0)


def test_profile_needs_an_ideal_gas_with_p():
    data = builtin.gresho(spacing=0.05)
    data["regions"][0].pop("P")
    data["regions"][0]["e"] = 1.0
    with pytest.raises(ConfigError, match="profile"):
        _case("g", data)
    data = builtin.gresho(spacing=0.05)
    data["regions"][0]["profile"] = "kelvin"
    with pytest.raises(ConfigError, match="allowed: gresho"):
        _case("g", data)


# --------------------------------------------------------------------------------------------
# Metrics on synthetic runs
# --------------------------------------------------------------------------------------------


def _dataset(config, times, snaps, m):
    keys = ("x", "y", "vx", "vy", "rho", "P", "e", "h")
    data = {k: (("time", "particle"), np.array([s[k] for s in snaps])) for k in keys}
    data["m"] = (("particle",), np.asarray(m, dtype=float))
    return xr.Dataset(data, coords={"time": np.asarray(times, dtype=float)},
                      attrs={"config": config.to_json(), "run_id": config.run_id, "status": "ok",
                             "failure": "", "dimension": 2})


def _lattice(half, n):
    c = (np.arange(n) + 0.5) * (2 * half / n) - half
    x, y = np.meshgrid(c, c, indexing="ij")
    return x.ravel(), y.ravel()


def test_shock_radius_finds_a_ring_peak():
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-1, 1, 40000), rng.uniform(-1, 1, 40000)
    r = np.hypot(x, y)
    rho = 1.0 + 5.0 * np.exp(-((r - 0.6137) / 0.03) ** 2)
    # the parabola through the peak ring and its neighbours: within a quarter ring width
    assert M.shock_radius(r, rho, 0.02) == pytest.approx(0.6137, abs=0.005)


def test_sedov_run_equal_to_the_exact_solution():
    data = builtin.sedov(spacing=0.005)
    config = RunConfig(_case("s", data), Numerics(layout="equal-spacing"))
    ex = exact_solution(config.case, 1.0)
    x, y = _lattice(1.0, 400)
    q = ex.sample(np.hypot(x, y))
    r = np.hypot(x, y)
    st = {"x": x, "y": y, "vx": q["vr"] * x / r, "vy": q["vr"] * y / r, "rho": q["rho"], "P": q["P"],
          "e": q["e"], "h": np.full(x.size, 0.006)}
    rec = M.run_metrics(_dataset(config, [0.0, 1.0], [st, st], np.full(x.size, 2.5e-5)))
    assert rec["L1_rho"] == 0.0 and rec["L1_P"] == 0.0 and rec["L1_v"] < 1e-15
    assert math.isnan(rec["L1_e"])  # not scored: the exact e diverges at the centre
    # the exact density peaks at R (the shock): the ring of width 0.005 holding it is found,
    # so within one ring width; in units of h (0.006) below 1
    assert rec["sedov_shock_radius"] == pytest.approx(ex.shock_radius, abs=0.005)
    assert abs(rec["sedov_shock_offset_h"]) < 1.0
    assert rec["sedov_shock_radius_error"] == pytest.approx(rec["sedov_shock_radius"] / ex.shock_radius - 1, rel=1e-12)


def test_gresho_metrics_of_a_slowed_vortex():
    data = builtin.gresho(spacing=0.02)
    config = RunConfig(_case("g", data), Numerics(layout="equal-spacing"))
    ex = exact_solution(config.case, 1.0)
    x, y = _lattice(0.5, 50)
    r = np.hypot(x, y)
    q = ex.sample(r)
    vphi = q["vphi"]
    st0 = {"x": x, "y": y, "vx": -vphi * y / r, "vy": vphi * x / r, "rho": q["rho"], "P": q["P"], "e": q["e"],
           "h": np.full(x.size, 0.024)}
    st1 = dict(st0, vx=0.9 * st0["vx"], vy=0.9 * st0["vy"])
    m = np.full(x.size, 4e-4)
    rec = M.run_metrics(_dataset(config, [0.0, 0.5, 1.0], [st0, st0, st1], m))
    inside = r <= 0.5
    # every particle's v_phi is 10% low: the volume-weighted (equal volumes) mean of 0.1 |v_phi|
    assert rec["L1_vphi"] == pytest.approx(0.1 * np.mean(np.abs(vphi[inside])), rel=1e-12)
    assert rec["L1_v"] == rec["L1_vphi"]
    assert rec["L1_P"] == 0.0
    # L = sum m r v_phi falls by 10% at the last snapshot
    assert rec["gresho_angular_momentum_drift"] == pytest.approx(0.1, rel=1e-12)
    # a periodic box: the origin's angular momentum is not conserved, so not scored
    assert math.isnan(rec["angular_momentum_drift"])


def test_square_metrics_of_a_blip_and_a_lost_corner():
    data = builtin.square(spacing=1.0 / 32.0)
    config = RunConfig(_case("q", data), Numerics(layout="equal-spacing"))
    ex = exact_solution(config.case, 2.0)
    x, y = _lattice(0.5, 64)
    q = ex.sample_xy(x, y)
    st = {"x": x, "y": y, "vx": q["vx"], "vy": q["vy"], "rho": q["rho"], "P": q["P"], "e": q["e"],
          "h": np.full(x.size, 0.02)}
    m = q["rho"] / 64 ** 2
    rec = M.run_metrics(_dataset(config, [0.0, 2.0], [st, st], m))
    assert rec["blip_P"] == 0.0 and rec["square_shape_error"] == 0.0 and rec["L1_rho"] == 0.0
    # a 10% pressure excess on one particle at the edge; a corner patch 0.1 x 0.1 gone ambient
    bad = dict(st, P=st["P"].copy(), rho=st["rho"].copy())
    edge = int(np.argmin(np.hypot(x - 0.2422, y)))  # 0.0078 inside the right side (band 0.05)
    bad["P"][edge] *= 1.1
    corner = (x > 0.15) & (x < 0.25) & (y > 0.15) & (y < 0.25)
    bad["rho"][corner] = 1.0
    rec = M.run_metrics(_dataset(config, [0.0, 2.0], [st, bad], m))
    assert rec["blip_P"] == pytest.approx(0.1, rel=1e-12)
    # the corner's particles (V = m / rho = 4 / 64^2 each) over the square's area 0.25
    assert rec["square_shape_error"] == pytest.approx(np.sum(m[corner]) / 0.25, rel=1e-12)


# --------------------------------------------------------------------------------------------
# Through the command line
# --------------------------------------------------------------------------------------------

COARSE = {"sedov-c": builtin.sedov(spacing=0.05),          # 1,600 particles
          "gresho-c": builtin.gresho(spacing=0.025),       # 1,600
          "square-c": builtin.square(spacing=1.0 / 32.0)}  # 1,024 (equal spacing)


def _pipeline(*args, cwd):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=cwd, capture_output=True, text=True)


@pytest.mark.slow
@pytest.mark.parametrize("name, scores", [
    ("sedov-c", ("L1_rho", "L1_v", "L1_P", "sedov_shock_radius", "sedov_shock_offset_h")),
    ("gresho-c", ("L1_vphi", "L1_P", "gresho_angular_momentum_drift")),
    ("square-c", ("L1_rho", "blip_P", "square_shape_error")),
])
def test_case_runs_a_few_steps_shows_and_scores_through_the_cli(tmp_path, name, scores):
    (tmp_path / "cases.yaml").write_text(yaml.safe_dump({"cases": COARSE}))
    out = tmp_path / "run.nc"
    res = _pipeline("run", name, "--cases", "cases.yaml", "--t-end", "0.02", "--timestep", "cfl",
                    "--layout", "equal-spacing", "--threads", "1", "--out", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(out) as ds:
        ds.load()
    assert ds.attrs["status"] == "ok"
    rec = M.run_metrics(ds)
    for k in scores:
        assert math.isfinite(rec[k]), k
    res = _pipeline("show", str(out), "--out", str(tmp_path / "run.png"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "run.png").stat().st_size > 0


@pytest.mark.parametrize("name, var", [("sedov-2d", "vr"), ("gresho-2d", "vphi"), ("square-2d", "v")])
def test_exact_cli_writes_the_profile(tmp_path, name, var):
    out = tmp_path / "exact.nc"
    res = _pipeline("exact", name, "--points", "201", "--out", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(out) as ds:
        assert var in ds and ds.sizes[ds.attrs["coordinate"]] == 201
        assert ds.attrs["case"] == name


def test_exact_cli_past_valid_until_is_a_one_line_error(tmp_path):
    res = _pipeline("exact", "sedov-2d", "--t", "2.0", "--out", str(tmp_path / "x.nc"), cwd=tmp_path)
    assert res.returncode == 2 and "valid_until" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "x.nc").exists()
    res = _pipeline("exact", "sedov-2d", "--events", cwd=tmp_path)
    assert res.returncode == 2 and "1D case" in res.stderr


# --------------------------------------------------------------------------------------------
# The study and its report
# --------------------------------------------------------------------------------------------


def _report_inputs():
    """A 2-problem, 2-scheme, 3-alpha_p study: on `blast` the flux halves L1_P for m and fails
    for n at alpha_p 1; on `sq` it doubles L1_P at 0.3 and ties at 1."""
    problems, schemes, aps = ["blast", "sq"], ["m", "n"], [0.0, 0.3, 1.0]
    l1 = {("blast", 0.3): 0.5, ("blast", 1.0): 0.5, ("sq", 0.3): 2.0, ("sq", 1.0): 1.01}
    rows = []
    for p in problems:
        for sc in schemes:
            for ap in aps:
                failed = p == "blast" and sc == "n" and ap == 1.0
                rows.append({"problem": p, "scheme": sc, "alpha_p": ap, "run_id": f"{p}-{sc}-{ap:g}",
                             "status": "failed" if failed else "ok", "failure": "rho <= 0" if failed else "",
                             "note": "", "L1_P": math.nan if failed else 0.1 * l1.get((p, ap), 1.0),
                             "blip_P": 0.2, "square_shape_error": 0.1 if sc == "n" else 0.3,
                             "momentum_drift": 0.0, "energy_drift": 0.0})
    summary = xr.Dataset(coords={"problem": problems, "scheme": schemes, "alpha_p": aps})
    return summary, rows


def test_report_says_where_the_mass_flux_wins_or_loses_and_each_problem_score():
    from pipeline.report import _Study, flux_outcomes, report_markdown

    summary, rows = _report_inputs()
    out = {(r[0], r[1]): r[2:] for r in flux_outcomes(_Study.of(summary, rows))}
    # pairs, wins, ties, losses, breaks, rescues, median L1_P ratio, median blip_P ratio
    assert out[("blast", 0.3)][:6] == [2, 2, 0, 0, 0, 0] and out[("blast", 0.3)][6] == pytest.approx(0.5)
    assert out[("blast", 1.0)][:6] == [2, 1, 0, 0, 1, 0]
    assert out[("sq", 0.3)][:6] == [2, 0, 0, 2, 0, 0] and out[("sq", 0.3)][6] == pytest.approx(2.0)
    assert out[("sq", 1.0)][:6] == [2, 0, 2, 0, 0, 0]  # 1% is a tie (TIE = 5%)
    text = report_markdown(summary, rows, name="t")
    first = text.index("## Best setting per problem")
    assert first < text.index("## The mass flux against none") < text.index("## Failures (1)")
    own = text[text.index("## Best setting by each problem's own score"):text.index("## Failures (1)")]
    assert "`square_shape_error` | scheme=n" in own
    assert "`pipeline show runs/blast-n-1.nc`" in text


def test_standard2d_study_expands_to_every_scheme_and_dissipation():
    from pipeline.study import load_study

    study = load_study(ROOT / "studies" / "standard2d.yaml")
    runs = study.runs()
    by_case: dict = {}
    for r in runs:
        by_case.setdefault(r.config.case.name, []).append(r)
    # 4 schemes x 3 alpha_p x 2 alpha_e, and the square in both lattice layouts
    assert {k: len(v) for k, v in by_case.items()} == {"sedov-2d-25": 24, "gresho-2d-50": 24, "square-2d-48": 48,
                                                       "noh-2d-40": 24}
    assert {r.config.numerics.timestep for r in runs} == {"cfl"}
    assert {r.config.case.window.kind for r in runs} == {"sedov", "gresho", "square", "noh"}
    assert study.axes["alpha_p"] == [0.0, 0.3, 1.0] and study.axes["alpha_e"] == [0.0, 1.0]
    # the study's Sedov deposits Kamm and Timmes' energy (so R = 0.75 at its t_end 1)
    sed = by_case["sedov-2d-25"][0].config
    assert exact_solution(sed.case, sed.t_end).blast.energy == pytest.approx(builtin.SEDOV_ENERGY, rel=1e-12)


def test_make_standard2d_runs_the_study_and_aggregates_it():
    res = subprocess.run(["make", "-n", "standard2d"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "pipeline sweep studies/standard2d.yaml" in res.stdout
    assert "pipeline aggregate results/standard2d" in res.stdout
