"""Aggregation: the Summary dataset's cells, the per-run cache, report and figures.

Small real studies (t = 0.01, a few hundred particles) are run in this process with
the real solver and scored against the real exact solution; only the Dask test is slow.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline import aggregate as agg
from pipeline import figures, metrics
from pipeline import io as pio
from pipeline.study import load_study, loads_study

ROOT = Path(__file__).resolve().parents[1]

EXCLUSION_STUDY = """
name: excl
groups:
  - case: test1
    t_end: 0.01
    axes:
      scheme: [m, n]
      layout: [equal-mass, equal-spacing]
      alpha_p: [0.0, 0.3]
    exclude:
      - scheme: n
        layout: equal-mass
  - case: test2
    t_end: 0.01
    fixed:
      scheme: m
    axes:
      alpha_e: [0.0, 0.5]
"""


def _record(spec, status="ok", value=0.0, failure=""):
    rec = {"run_id": spec.run_id, "status": status, "failure": failure, "note": "",
           "config": spec.config.to_json(), "wall_time_s": 1.0, "n_particles": 560, **metrics.nan_scores()}
    if status == "ok":
        rec.update({k: value for k in metrics.SCORES})
    return rec


def test_summary_dimensions_and_missing_cells_on_a_study_with_exclusions(tmp_path):
    study = loads_study(EXCLUSION_STUDY, "excl.yaml")
    runs = study.runs()
    assert len(runs) == 6 + 2  # 8 test1 combinations less 2 excluded, and 2 test2 runs
    expected = [agg.Expected(r.run_id, r.coords, r.config) for r in runs]
    # every run but the last scored, each with its own value; run 1 failed
    records = [_record(r, value=float(i + 1)) for i, r in enumerate(runs[:-1])]
    records[1] = _record(runs[1], status="failed", failure="blow-up at t=0.005 (step 50)")
    s = agg.build_summary(records, study.axes, expected)

    # case and mach_ratio are one problem dimension: test1 at its own Mach ratio 2, and test2
    # (which has none) as a problem of its own, not a NaN row of a case x mach_ratio product
    assert list(study.axes) == ["case", "scheme", "layout", "alpha_p", "alpha_e", "mach_ratio"]
    assert list(s.dims) == ["problem", "scheme", "layout", "alpha_p", "alpha_e"]
    assert s["problem"].values.tolist() == ["test1 Ma=2", "test2"]
    assert s["case"].values.tolist() == ["test1", "test2"]
    assert s["mach_ratio"].values[0] == 2.0 and np.isnan(s["mach_ratio"].values[1])
    assert s["L1_P"].shape == (2, 2, 2, 2, 2)
    # each scored run sits at its own coordinates
    for i, r in enumerate(runs[:-1]):
        c = dict(r.coords)
        cell = s.sel(problem=agg.problem_label(c.pop("case"), c.pop("mach_ratio")), **c)
        assert str(cell["run_id"].item()) == r.run_id
        if i == 1:
            assert cell["status"].item() == "failed" and math.isnan(float(cell["L1_P"]))
            assert cell["failure"].item() == "blow-up at t=0.005 (step 50)"
        else:
            assert cell["status"].item() == "ok" and float(cell["L1_P"]) == i + 1
    # the excluded combinations are missing values, not zeros, and belong to no run
    excl = s.sel(problem="test1 Ma=2", scheme="n", layout="equal-mass", alpha_e=0.0)
    assert (excl["status"] == "missing").all() and (excl["run_id"] == "").all()
    assert np.isnan(excl["L1_P"]).all() and np.isnan(excl["momentum_drift"]).all()
    # the run not scored yet is missing but keeps its run_id
    last = runs[-1]
    cell = s.sel(problem="test2", scheme="m", layout="equal-mass", alpha_p=0.3, alpha_e=last.coords["alpha_e"])
    assert cell["status"].item() == "missing" and cell["run_id"].item() == last.run_id
    assert math.isnan(float(cell["L1_P"]))
    # counts: every cell is ok, failed or missing; no cell holds a zero
    assert int((s["status"] == "ok").sum()) == 6 and int((s["status"] == "failed").sum()) == 1
    assert not (s["L1_P"] == 0).any()
    assert s.attrs["n_runs"] == 8 and s.attrs["n_missing_runs"] == 1

    # it survives a round trip through NetCDF (strings, NaN coordinates, missing values)
    pio.write_dataset(s, tmp_path / "summary.nc")
    with xr.open_dataset(tmp_path / "summary.nc") as back:
        assert back["status"].sel(problem="test1 Ma=2", scheme="n", layout="equal-mass").values.ravel().tolist().count("missing") \
            == back["status"].sel(problem="test1 Ma=2", scheme="n", layout="equal-mass").size
        assert np.isnan(back["mach_ratio"].values[-1])
        assert float(back["L1_P"].sel(problem="test1 Ma=2", scheme="m", layout="equal-mass", alpha_p=0.0,
                                      alpha_e=0.0)) == 1.0
        assert float(agg.case_view(back, "test1").L1_P.sel(mach_ratio=2.0, scheme="m", layout="equal-mass",
                                                            alpha_p=0.0, alpha_e=0.0)) == 1.0
        for k in ("L1_P", "L1p_P", "blip_P", "status", "run_id", "failure", "problem", "case", "mach_ratio"):
            assert back[k].attrs["long_name"]


def _make_study_dir(tmp_path: Path, text: str, run: slice) -> tuple[Path, list]:
    from pipeline.oned.solver import run_case
    from pipeline.sweep import prepare_directory

    study = loads_study(text, "small.yaml")
    d = tmp_path / study.name
    prepare_directory(study, d)
    specs = study.runs()
    for r in specs[run]:
        pio.write_dataset(run_case(r.config, progress=False), d / "runs" / f"{r.run_id}.nc")
    return d, specs


# the shock tube: its contact carries the star pressure from t = 0, so the blip is defined at
# once (in test1 the shock reaches the interface only at t ~ 0.1)
SMALL_STUDY = """
name: small
case: test2
t_end: 0.01
fixed:
  layout: equal-spacing
axes:
  scheme: [m, n]
  alpha_p: [0.0, 0.3]
exclude:
  - scheme: n
    alpha_p: 0.0
"""


def test_aggregate_a_small_real_study_and_rescore_only_new_runs(tmp_path, monkeypatch):
    d, specs = _make_study_dir(tmp_path, SMALL_STUDY, slice(0, 2))
    assert len(specs) == 3
    res = agg.aggregate(d)
    s = res.summary
    assert res.collected.n_scored == 2 and res.collected.n_cached == 0
    assert list(s.dims) == ["problem", "scheme", "alpha_p"] and s["problem"].values.tolist() == ["test2"]
    # each run's status in its cell is the run file's: the m-scheme with equal spacing and no mass
    # flux fails on the shock tube (a particle overtakes its neighbour, as the paper reports for
    # unequal masses without the mass flux); its reason is kept and reported
    file_status = {r.run_id: pio.open_run(d / "runs" / f"{r.run_id}.nc").attrs for r in specs[:2]}
    for r in specs[:2]:
        cell = s.sel(problem=r.coords["case"], scheme=r.coords["scheme"], alpha_p=r.coords["alpha_p"])
        assert cell["status"].item() == file_status[r.run_id]["status"]
        assert cell["failure"].item() == file_status[r.run_id]["failure"]
    n_ok = sum(a["status"] == "ok" for a in file_status.values())
    assert n_ok >= 1
    assert int((s["status"] == "ok").sum()) == n_ok and int((s["status"] == "missing").sum()) == 2
    ok = s.where(s["status"] == "ok")
    assert np.isnan(s["L1_P"].where(s["status"] != "ok")).all()  # failed and missing: NaN, not 0
    # physics of the completed runs: the pressure error of waves smeared over a few smoothing
    # lengths (h = 0.003, pressure jump 0.9, on [0, 1]) is far below 0.05 and not zero; momentum
    # is conserved to round-off by every scheme (docs/equations.md, density estimates and the Omega terms), here within 1e-12 relative
    l1 = ok["L1_P"].values[np.isfinite(ok["L1_P"].values)]
    assert l1.size == n_ok and np.all((l1 > 0) & (l1 < 0.05))
    md = ok["momentum_drift"].values[np.isfinite(ok["momentum_drift"].values)]
    assert md.size == n_ok and np.all(md < 1e-12)
    for name in ("summary.nc", "summary.csv", "report.md"):
        assert (d / name).is_file()
    csv_lines = (d / "summary.csv").read_text().splitlines()
    assert len(csv_lines) == 1 + 3  # header and one row per run of the study (one missing)
    assert sum(",missing," in line for line in csv_lines) == 1
    report = (d / "report.md").read_text()
    for heading in ("## Best setting per problem", "## Best settings per problem, scheme and layout",
                    "## `L1_P` against `alpha_p`", "## `blip_P` against `alpha_p`",
                    "## Conservation drift per scheme and integrator", "## Failures", "## Missing runs (1)"):
        assert heading in report
    for a in file_status.values():
        if a["status"] == "failed":
            assert a["failure"] in report
    assert len(list((d / "metrics").glob("*.json"))) == 2

    # figures: files exist, PNG and PDF, and the plotted arrays are not empty
    for stem in ("L1_P_test2", "blip_P_test2", "drift", "failures"):
        for ext in ("png", "pdf"):
            assert (d / "figures" / f"{stem}.{ext}").stat().st_size > 1000
    figs = figures.study_figures(s, res.rows)
    heat = figs["L1_P_test2"]
    meshes = [c for ax in heat.axes if ax.get_label() != "<colorbar>" for c in ax.collections]
    assert meshes and all(np.ma.count(c.get_array()) > 0 for c in meshes[:1])
    values = np.concatenate([np.ma.compressed(c.get_array()) for c in meshes])
    assert np.allclose(np.sort(values), np.sort(l1))  # the heat map shows exactly the completed runs' L1_P
    drift_pts = [ln.get_ydata() for ax in figs["drift"].axes for ln in ax.get_lines()]
    assert sum(len(y) for y in drift_pts) == 2 * n_ok  # completed runs x (momentum, energy)
    fail_map = figs["failures"].axes[0].collections[0].get_array()
    assert np.ma.count(fail_map) > 0 and int(np.sum(np.asarray(fail_map) == 2)) == 2 - n_ok  # red cells

    # one more run: only it is scored, the others come from the cache, values unchanged
    from pipeline.oned.solver import run_case
    r = specs[2]
    pio.write_dataset(run_case(r.config, progress=False), d / "runs" / f"{r.run_id}.nc")
    res2 = agg.aggregate(d, figures=False)
    assert res2.collected.n_scored == 1 and res2.collected.n_cached == 2
    assert int((res2.summary["status"] == "missing").sum()) == 1  # the excluded cell only
    both = np.isfinite(s["L1_P"].values)
    assert np.array_equal(res2.summary["L1_P"].values[both], s["L1_P"].values[both])
    # a rewritten run file (new mtime) is rescored
    p = d / "runs" / f"{specs[0].run_id}.nc"
    st = p.stat()
    os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    assert agg.aggregate(d, figures=False).collected.n_scored == 1
    # an edit to the scoring code (metrics, exact solutions) invalidates every cached score
    monkeypatch.setattr(agg, "scoring_code_hash", lambda: "edited-code")
    assert agg.aggregate(d, figures=False).collected.n_scored == 3


def test_every_paper_run_the_figures_draw_is_exactly_one_run_of_the_paper_study(tmp_path):
    """The figures name their runs by group and axis values of studies/paper.yaml (the only
    place the configurations are written): each name must select exactly one run there."""
    store = figures.RunStore(tmp_path)  # no study.yaml of its own: the repository's paper study
    assert store.study_path == ROOT / "studies" / "paper.yaml"
    ids = {r.run_id for r in store.study.runs()}
    picked = {n: store.spec(n).run_id for n in figures.PAPER_RUNS}
    assert set(picked.values()) <= ids and len(set(picked.values())) == len(picked)  # distinct runs
    refines = store.group_values("beyond-a-own", "refine")
    assert refines == [1, 2, 4]
    own = {store.spec(store.own(lay, integ, ref)).run_id for lay in ("equal-mass", "equal-spacing")
           for integ in ("paper", "kdk") for ref in refines}
    assert len(own) == 12 and own <= ids
    # what a selection pins down is the configuration the caption describes
    cfg = store.spec("fig3_top").config
    assert (cfg.case.name, cfg.numerics.scheme, cfg.numerics.layout, cfg.numerics.mach_ratio,
            cfg.numerics.alpha_p, cfg.numerics.integrator, cfg.t_end) == ("test1", "m", "equal-mass", 0.5, 0.3, "paper", 0.3)
    with pytest.raises(figures.MissingRuns, match="2 runs"):
        store.spec(figures.PaperRun.of("fig1", layout="equal-mass"))  # two alpha_p values


def test_paper_figures_from_short_runs(tmp_path):
    """Figs. 1, 4, 6 and beyond (a) drawn from short versions of their runs (t_end 0.01): the
    paper study with every end time set to 0.01, as the directory's own study.yaml."""
    from pipeline.oned.solver import run_case

    text = re.sub(r"t_end: [0-9.]+", "t_end: 0.01", (ROOT / "studies" / "paper.yaml").read_text())
    (tmp_path / "study.yaml").write_text(text)
    names = ["fig1_top", "fig1_top_inset", "fig1_bottom", "fig1_bottom_inset", "fig4", "fig4_inset",
             "fig5", "fig5_inset_no_flux", "fig5_inset_m", "trad_equal_mass", "trad_equal_spacing"]
    store = figures.RunStore(tmp_path)
    for n in names:
        spec = store.spec(n)
        assert spec.config.t_end == 0.01
        pio.write_dataset(run_case(spec.config, progress=False), tmp_path / "runs" / f"{spec.run_id}.nc")

    d1 = figures.fig1(store)
    main_axes = d1.fig.axes[:6]
    assert len(main_axes) >= 6
    for ax in main_axes:
        lines = ax.get_lines()
        assert len(lines) >= 2  # particles and the exact solution
        assert all(len(ln.get_xdata()) > 0 for ln in lines)
    insets = [a for ax in main_axes for a in ax.child_axes]
    assert len(insets) == 2 and all(len(a.get_lines()[0].get_xdata()) > 0 for a in insets)
    assert "L1_P = " in d1.caption and "blip_P" in d1.caption

    d4 = figures.fig4(store)
    assert len([a for ax in d4.fig.axes for a in ax.child_axes]) == 4
    d6 = figures.fig6(store)
    ys = [ln.get_ydata() for ax in d6.fig.axes for ln in ax.get_lines()]
    assert len(ys) == 6 and all(len(y) > 1 for y in ys)
    # momentum is conserved to round-off (docs/equations.md, rates): the plotted relative variation shows it
    momentum_lines = d6.fig.axes[0].get_lines()
    assert len(momentum_lines) == 3
    assert max(float(np.max(np.abs(ln.get_ydata()))) for ln in momentum_lines) < 1e-12
    db = figures.beyond_momentum(store)
    assert "REFUTED" in db.caption or "CONFIRMED" in db.caption

    drawn, skipped = figures.draw_paper_figures(tmp_path, tmp_path / "out", None, only=["fig1", "fig2"])
    assert set(drawn) == {"fig1"} and len(skipped) == 1 and "fig2_top" in skipped[0]
    assert (tmp_path / "out" / "fig1.png").is_file() and (tmp_path / "out" / "fig1.pdf").is_file()
    assert not (tmp_path / "out" / "README.md").exists()  # --only leaves the README alone
    drawn, skipped = figures.draw_paper_figures(tmp_path, tmp_path / "out", None)
    assert {"fig1", "fig4", "fig6", "beyond_momentum"} <= set(drawn)
    readme = (tmp_path / "out" / "README.md").read_text()
    assert "**Fig. 1**" in readme and "**Fig. 6**" in readme and "Not drawn" in readme and "fig2" in readme


def test_cli_aggregate_rejects_bad_input(tmp_path, cli_env):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "pipeline", "aggregate", *args], capture_output=True,
                              text=True, env=cli_env, cwd=tmp_path, timeout=120)

    r = run(str(tmp_path / "nope"))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "no such study directory" in r.stderr
    (tmp_path / "runs").mkdir()
    r = run(str(tmp_path))
    assert r.returncode == 2 and "no study.yaml" in r.stderr and "Traceback" not in r.stderr
    r = run(str(tmp_path), "--workers", "-1")
    assert r.returncode == 2 and "--workers" in r.stderr
    assert not (tmp_path / "summary.nc").exists()


@pytest.mark.slow
def test_aggregate_on_a_dask_cluster_gives_the_same_summary(tmp_path):
    from pipeline.cluster import connect

    d, _ = _make_study_dir(tmp_path, SMALL_STUDY, slice(0, 3))
    local = agg.aggregate(d, figures=False).summary
    for f in (d / "metrics").glob("*.json"):
        f.unlink()
    client, cluster = connect(workers=2, warmup=False)
    try:
        res = agg.aggregate(d, client=client, figures=False)
    finally:
        client.close()
        cluster.close()
    assert res.collected.n_scored == 3
    for k in metrics.SCORES:
        assert np.array_equal(res.summary[k].values, local[k].values, equal_nan=True), k


def test_convergence_orders_along_refine_from_known_power_laws():
    """Per cell, the order p of L1 ~ N^-p over the refine axis (metrics.convergence_order): the
    records carry L1_P = 3 N^-2 for scheme m and 0.2 N^-0.5 for scheme n (orders 2 and 1/2,
    chosen != 1 so that fitting log N on log L1 instead would show), and L1_rho = N^-1.5 with
    one level missing (a failed run): still fitted from the other two levels."""
    study = loads_study("name: conv\ncase: test2\nt_end: 0.01\naxes: {scheme: [m, n], refine: [1, 2, 4]}\n", "c.yaml")
    runs = study.runs()
    assert len(runs) == 6 and list(study.axes) == ["case", "scheme", "refine"]
    records = []
    for r in runs:
        n = 400.0 * r.coords["refine"]  # any N growing with refine
        rec = _record(r, value=0.5)
        rec["n_particles"] = n
        rec["L1_P"] = 3.0 * n**-2.0 if r.coords["scheme"] == "m" else 0.2 * n**-0.5
        rec["L1_rho"] = math.nan if r.coords["refine"] == 2 else n**-1.5
        records.append(rec)
    s = agg.build_summary(records, study.axes, [agg.Expected(r.run_id, r.coords, r.config) for r in runs])
    assert "refine" not in s["order_L1_P"].dims
    # tolerance: a least-squares line through exact power-law points, round-off only
    assert float(s["order_L1_P"].sel(case="test2", scheme="m").squeeze()) == pytest.approx(2.0, rel=1e-10)
    assert float(s["order_L1_P"].sel(case="test2", scheme="n").squeeze()) == pytest.approx(0.5, rel=1e-10)
    assert float(s["order_L1_rho"].sel(case="test2", scheme="m").squeeze()) == pytest.approx(1.5, rel=1e-10)
    # L1_v = 0.5 at every level: no convergence, order 0 (to the round-off of the fit)
    assert np.allclose(s["order_L1_v"].values, 0.0, atol=1e-12)


def test_two_runs_in_one_cell_keep_the_first_and_list_the_clash():
    """build_summary's contract: a cell two runs map to (an option varies that is not an axis)
    keeps the first run of the study's order and names both in the 'collisions' attribute."""
    study = loads_study("name: one\ncase: test2\nt_end: 0.01\naxes: {scheme: [m]}\n", "o.yaml")
    (r,) = study.runs()
    first = agg.Expected("first0000000000a", dict(r.coords), r.config)
    second = agg.Expected("second000000000b", dict(r.coords), r.config)
    recs = [dict(_record(r, value=1.0), run_id=first.run_id), dict(_record(r, value=2.0), run_id=second.run_id)]
    s = agg.build_summary(recs, study.axes, [first, second])
    cell = s.isel({d: 0 for d in s.dims})
    assert cell["run_id"].item() == "first0000000000a" and float(cell["L1_P"]) == 1.0
    assert "first0000000000a" in s.attrs["collisions"] and "second000000000b" in s.attrs["collisions"]


# test1 at two Mach ratios (to t = 0.3: the shock has crossed the interface at 0.8, so the blip
# is defined), and test2 (no Mach ratio) with conduction, where the m-scheme with equal spacing
# and no mass flux blows up (particles overtake at the contact, as the paper reports)
MIXED_STUDY = """
name: mixed
groups:
  - case: test1
    t_end: 0.3
    axes: {scheme: [m, n], layout: [equal-mass, equal-spacing], alpha_p: [0.0, 0.3], mach_ratio: [0.5, 2.0]}
  - case: test2
    t_end: 0.01
    axes: {scheme: [m, n], layout: [equal-mass, equal-spacing], alpha_p: [0.0, 0.3], alpha_e: [0.0, 0.5]}
"""


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    d, specs = _make_study_dir(tmp_path_factory.mktemp("mixed"), MIXED_STUDY, slice(None))
    return d, specs, agg.aggregate(d)


def _first_table(report: str) -> list[dict[str, str]]:
    """The rows of the report's first table, by column name."""
    lines = report.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("| "))
    assert "## Best setting per problem" in "\n".join(lines[:start])  # the first section
    header = [c.strip() for c in lines[start].strip("|").split("|")]
    rows = []
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        rows.append(dict(zip(header, [c.strip() for c in ln.strip("|").split("|")])))
    return rows


def test_mixed_study_summary_is_selected_by_problem(mixed):
    d, specs, res = mixed
    s = agg.open_summary(d)
    assert s["problem"].values.tolist() == ["test1 Ma=0.5", "test1 Ma=2", "test2"]
    assert "mach_ratio" not in s.dims and "case" not in s.dims
    # test2 has no Mach ratio: it is one problem, with no NaN row beside it
    t2 = s.sel(problem="test2")
    assert t2["case"].item() == "test2" and math.isnan(float(t2["mach_ratio"]))
    ran = t2["run_id"].values[t2["run_id"].values != ""]
    assert sorted(ran.tolist()) == sorted(r.run_id for r in specs if r.config.case.name == "test2")
    # test1 at Ma 0.5: by its problem label, and by case and Mach ratio (case_view)
    by_label = s.L1_P.sel(problem="test1 Ma=0.5")
    by_case = agg.case_view(s, "test1").L1_P.sel(mach_ratio=0.5)
    assert by_label.dims == by_case.dims and np.array_equal(by_label.values, by_case.values, equal_nan=True)
    for r in specs:
        if r.config.case.name == "test1" and r.config.numerics.mach_ratio == 0.5:
            c = {k: v for k, v in r.coords.items() if k in s.dims}
            assert s["run_id"].sel(problem="test1 Ma=0.5", **c).item() == r.run_id
    assert agg.case_view(s, "test2")["case"].item() == "test2"  # no Mach dimension to select


def test_report_opens_with_the_summary_minima_per_problem_and_their_heat_maps(mixed):
    d, specs, res = mixed
    s, report = res.summary, (d / "report.md").read_text()
    rows = _first_table(report)
    assert [r["problem"] for r in rows] == s["problem"].values.tolist()
    for r in rows:
        sub = s.sel(problem=r["problem"])
        for metric in ("L1_P", "blip_P"):
            best = float(sub[metric].where(sub["status"] == "ok").min())
            # the table prints 3 significant digits: equal to 0.5 in the last digit
            assert float(r[metric]) == pytest.approx(best, rel=5e-3), (r["problem"], metric)
            at = sub.where(sub[metric] == best, drop=True)  # the setting named is the one at the minimum
            named = r[f"best by {metric}"]
            assert f"scheme={at['scheme'].values.ravel()[0]}" in named or sub.sizes["scheme"] == 1
            assert f"alpha_p={float(at['alpha_p'].values.ravel()[0]):g}" in named
        links = re.findall(r"\]\((figures/[^)]+\.png)\)", r["heat maps"])
        assert links and all((d / link).is_file() for link in links)
        slug = r["problem"].replace(" Ma=", "_Ma")
        assert {f"figures/L1_P_{slug}{y}.png" for y in ("", "_alpha_e")} & set(links)
    # then the failures, one short table with the command that shows each
    failed = [str(x) for x in s["run_id"].values[s["status"].values == "failed"]]
    assert failed and all(x.config.case.name == "test2" for x in specs if x.run_id in failed)
    head = report.index(f"## Failures ({len(failed)})")
    assert report.index("## Best setting per problem") < head < report.index("## Best settings per problem, scheme and layout")
    short = report[head:report.index("## Best settings per problem, scheme and layout")]
    assert all(f"`pipeline show runs/{x}.nc`" in short for x in failed)


def _readme_snippets() -> list[str]:
    """The Python blocks of README.md that read a summary."""
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    return [b for b in blocks if "summary.nc" in b]


def test_readme_summary_snippets_run_on_a_real_summary(mixed, monkeypatch):
    d, specs, res = mixed
    snippets = _readme_snippets()
    assert snippets
    monkeypatch.chdir(d.parent)
    (d.parent / "results").mkdir(exist_ok=True)
    link = d.parent / "results" / "sweep"
    if not link.exists():
        link.symlink_to(d)
    for code in snippets:
        env: dict = {}
        exec(compile(code, "README.md", "exec"), env)  # the README's own code, nothing else
        assert "s" in env and "problem" in env["s"].dims


def test_convergence_figure_of_a_large_study_keeps_its_axes(tmp_path):
    """The convergence figure of a study with 48 lines per case (the strength study's layered
    plate) lays out without collapsing its axes (matplotlib warned and dropped the layout when
    every legend sat inside its panel), and a case scored at one refinement only gets no panel."""
    import warnings

    from pipeline.figures.common import save
    from pipeline.figures.study import convergence

    schemes, alphas, refine = ["m", "n", "v", "traditional"], [0.0, 0.1, 0.3, 1.0, 2.0, 3.0], [1, 2]
    layouts = ["equal-mass", "equal-spacing"]
    shape = (2, len(schemes), len(layouts), len(alphas), len(refine))
    n = np.broadcast_to(np.array([400.0, 800.0]), shape).copy()
    l1 = 1e-2 / n * (1.0 + np.arange(np.prod(shape[:-1])).reshape(shape[:-1] + (1,)))
    l1[1, ..., 1] = np.nan  # the second case has its first refinement only
    dims = ("problem", "scheme", "layout", "alpha_p", "refine")
    s = xr.Dataset({"L1_P": (dims, l1), "L1_rho": (dims, 2.0 * l1), "n_particles": (dims, n)},
                   coords={"problem": ["a", "b"], "scheme": schemes, "layout": layouts, "alpha_p": alphas,
                           "refine": refine})
    fig = convergence(s)
    # one case: two panels (L1_P, L1_rho), each with the 48 lines
    assert len(fig.axes) == 2 and all(len(ax.get_lines()) == 48 for ax in fig.axes)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        save(fig, tmp_path / "convergence")
    assert (tmp_path / "convergence.png").stat().st_size > 1000
