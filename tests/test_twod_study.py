"""The 2D studies: their expansion, and a small real 2D study through sweep runs and aggregation."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from pipeline import aggregate as agg
from pipeline.study import load_study, loads_study
from pipeline.sweep import execute_run, particle_count, prepare_directory
from pipeline.twod import cases as builtin
from pipeline.twod import metrics as M
from pipeline.twod.layouts import initial_particles

ROOT = Path(__file__).resolve().parents[1]
SCHEMES = ["m", "n", "v", "traditional"]


def test_extra_scores_of_the_summary_are_the_solvers_extra_scores():
    # the summary's extra variables: the 1D solver's strength scores, then the 2D metrics'
    # extra scores (registry order), nothing else
    from pipeline.oned import metrics as m1

    assert agg.extra_float_vars() == m1.STRENGTH_SCORES + M.EXTRA_SCORES


@pytest.mark.parametrize("name, n_runs", [("planar2d", 4 * 2 * 3 * (2 + 5 + 3)),  # test1 x 2 Ma, test2 x 5 alpha_e, test3 x 3
                                          ("impact2d", 4 * 2 * 3 * 2), ("noh2d", 4 * 2 * 2 * 2)])
def test_2d_study_files_expand_to_the_asked_runs(name, n_runs):
    study = load_study(ROOT / "studies" / f"{name}.yaml")
    runs = study.runs()
    assert len(runs) == n_runs
    assert {r.config.case.dimension for r in runs} == {2}
    assert {r.config.numerics.timestep for r in runs} == {"cfl"}
    assert sorted(study.axes["scheme"]) == sorted(SCHEMES)
    if name == "noh2d":
        assert study.axes["refine"] == [1, 2] and study.axes["alpha_p"] == [0.0, 0.3]
    else:
        assert study.axes["alpha_p"] == [0.0, 0.3, 1.0]
        assert study.axes["layout"] == ["equal-mass", "equal-spacing"]
    if name == "impact2d":
        # scored at the last snapshot before the release time 0.2684: t = 0.25 of 7 snapshots to 0.3
        assert {r.config.t_end for r in runs} == {0.3} and {r.config.numerics.snapshots for r in runs} == {7}


def test_sweep_particle_count_of_2d_lattices_matches_the_layout():
    study = load_study(ROOT / "studies" / "planar2d.yaml")
    for r in study.runs()[:2] + study.runs()[-2:]:
        # the estimate is area / spacing^2 per region; lattices round each side to whole cells
        n = initial_particles(r.config).n
        assert abs(particle_count(r.config) - n) <= 0.02 * n


def _tiny_cases() -> dict:
    t1 = copy.deepcopy(builtin.BUILTIN["test1-2d"])
    k, rows = 8, 16  # spacing 0.02, mass scaled by k^2; 16 rows keep the y-period above 2 q_max h
    t1["spacing"] *= k
    t1["mass"] *= k * k
    t1["width"] = rows * t1["spacing"]
    for r in t1["regions"]:
        r["y1"] = t1["width"]
    noh = copy.deepcopy(builtin.BUILTIN["noh-2d"])
    noh["spacing"], noh["mass"] = 0.1, 0.01  # 316 particles
    return {"tiny1": t1, "tinynoh": noh}


def _tiny_study_text() -> str:
    study = {
        "name": "tiny2d",
        "fixed": {"timestep": "cfl"},
        "cases": _tiny_cases(),
        "groups": [
            {"case": "tiny1", "t_end": 0.02, "fixed": {"layout": "equal-spacing"},
             "axes": {"scheme": ["m", "n"], "alpha_p": [0.0, 0.3]},
             "exclude": [{"scheme": "n", "alpha_p": 0.0}]},
            # t = 0.45: the four particles next to the centre (r = 0.0707) lie within t/6 = 0.075
            {"case": "tinynoh", "t_end": 0.45, "fixed": {"layout": "equal-spacing", "alpha_p": 0.0},
             "axes": {"scheme": ["m"]}},
        ]}
    return yaml.safe_dump(study, sort_keys=False)


@pytest.mark.slow
def test_summary_of_a_small_real_2d_study_with_exclusions(tmp_path):
    study = loads_study(_tiny_study_text(), "tiny2d.yaml")
    d = tmp_path / study.name
    prepare_directory(study, d)
    specs = study.runs()
    assert len(specs) == 4  # 3 of tiny1 (n at alpha_p 0 excluded) and 1 of tinynoh
    for s in specs:
        execute_run(s.config.to_json(), s.run_id, str(d / "runs" / f"{s.run_id}.nc"))
    # a sweep's worker is one thread: the 2D solver (default every core) is given one
    with xr.open_dataset(d / "runs" / f"{specs[0].run_id}.nc") as ds:
        assert int(ds.attrs["threads"]) == 1
    summary = agg.aggregate(d, figures=False).summary

    assert summary["L1_P"].dims == ("problem", "scheme", "alpha_p")
    assert list(summary["case"].values) == ["tiny1", "tinynoh"]  # test1's own Mach ratio labels its problem
    p1, pn = (str(p) for p in summary["problem"].values)
    assert list(summary["scheme"].values) == ["m", "n"] and list(summary["alpha_p"].values) == [0.0, 0.3]
    status = summary["status"]
    assert status.sel(problem=p1, scheme="n", alpha_p=0.0).item() == "missing"  # excluded
    assert status.sel(problem=pn, scheme="m", alpha_p=0.0).item() == "ok"
    assert summary.attrs["n_runs"] == 4 and summary.attrs["n_ok"] == 4

    planar = summary.sel(problem=p1, scheme="m", alpha_p=0.3)
    noh = summary.sel(problem=pn, scheme="m", alpha_p=0.0)
    for cell in (planar, noh):
        assert 0.0 <= float(cell["L1_P"]) < math.inf
    # 2D-only scores: the summary carries them; their meaning per window
    assert math.isnan(float(planar["angular_momentum_drift"]))  # periodic in y: not conserved
    assert math.isnan(float(planar["noh_central_density"]))
    # free boundaries, m-scheme: momenta and angular momentum conserved to round-off of ~20 steps
    assert float(noh["angular_momentum_drift"]) < 1e-10
    assert float(noh["momentum_y_drift"]) < 1e-10
    rho_c = float(noh["noh_central_density"])
    # a coarse run: a real density, below the post-shock 16 by the wall-heating deficit
    assert 0.0 < rho_c < 16.0
    assert float(noh["noh_central_density_error"]) == pytest.approx(1.0 - rho_c / 16.0, rel=1e-12)
    # at t = 0.02 test1's shock has not reached the interface (it does at t ~ 0.1): the exact
    # pressure there is 0, so the blip has no scale and is NaN, as in 1D
    assert np.isnan(summary["blip_P"].sel(problem=p1, scheme="m").values).all()
    assert np.isfinite(summary["L1_rho"].sel(problem=p1, scheme="m").values).all()
