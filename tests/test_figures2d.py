"""The 2D figures from a small real 2D study (three coarse cases, two schemes): each figure's
plotted arrays are the run datasets' and the summaries' values."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import xarray as xr

from pipeline import io as pio
from pipeline import registry
from pipeline.cases import make_run
from pipeline.figures import answer2d as A
from pipeline.figures import twod as T
from pipeline.twod import cases as C

SCHEMES = ("m", "n")


def _small_cases():
    """Coarse versions of the built-ins (at most 1,400 particles): the impact at spacing 0.05,
    Noh on a disc of radius 0.6 at 0.04, test1-2d at 0.01 with 10 rows (a y-period of 0.1
    exceeds 2 q_max h, which 5 rows would not)."""
    impact = copy.deepcopy(C.BUILTIN["impact-2d"])
    impact.update(spacing=0.05, mass=2.785 * 0.05 ** 2, t_end=0.1)
    noh = copy.deepcopy(C.BUILTIN["noh-2d"])
    noh.update(spacing=0.04, mass=0.04 ** 2, t_end=0.15, window={"kind": "noh", "r_max": 0.2})
    noh["regions"][0]["r"] = 0.6
    t1 = C.extrude("test1", width=0.1)
    t1.update(spacing=0.01, mass=1e-4, t_end=0.1)
    return {name: registry.case_from_dict(name, d)
            for name, d in (("impact-small", impact), ("noh-small", noh), ("test1-small", t1))}


#: the study directory each small case's runs go to (as `make figures2d` lays them out)
DIRS = {"impact-small": "impact2d", "noh-small": "noh2d", "test1-small": "planar2d"}


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    root = tmp_path_factory.mktemp("study2d")
    for name, case in _small_cases().items():
        for scheme in SCHEMES:
            ds = registry.run(make_run(case, scheme=scheme, layout="equal-spacing", timestep="cfl", snapshots=4,
                                       alpha_p=0.3))
            assert ds.attrs["status"] == "ok", ds.attrs["failure"]
            pio.write_dataset(ds, root / DIRS[name] / "runs" / f"{ds.attrs['run_id']}.nc")
    return root


@pytest.fixture(scope="module")
def study(root):
    return T.RunIndex.scan(*(root / d for d in DIRS.values()))


def _runs(index, case):
    return {s: index.open(case=case, scheme=s) for s in SCHEMES}


def test_index_finds_each_run(study):
    assert len(study.rows) == 6
    assert study.find(case="noh-small", scheme="n") is not None
    assert study.find(case="noh-small", scheme="v") is None


def test_impact_maps_plot_the_snapshots(study):
    runs = _runs(study, "impact-small")
    d = T.impact_maps(runs)
    for s, ds in runs.items():
        last = ds.isel(time=-1)
        sc = d.artists[f"{s}_P_2"]                     # the last of three times is the end time
        assert np.array_equal(sc.get_offsets()[:, 0], last["x"].values)
        assert np.array_equal(sc.get_array(), last["P"].values)
        assert np.array_equal(d.artists[f"{s}_rho_2"].get_array(), last["rho"].values)
        assert d.artists[f"{s}_P_0"].get_array().size == ds.sizes["particle"] > 0


def test_impact_axis_band_and_exact(study):
    runs = _runs(study, "impact-small")
    d = T.impact_axis(runs)
    for s, ds in runs.items():
        x = d.artists[f"{s}_P"].get_xdata()
        assert x.size > 0
        snap = ds.isel(time=-1)                        # t 0.1 is before the release time 0.268
        band = np.abs(snap["y"].values) <= 0.05
        assert np.array_equal(x, snap["x"].values[band])
        ex = d.artists[f"{s}_exact"].get_ydata()
        assert ex.max() > 0.5                          # the exact axis solution carries the shock


def test_planar_and_noh_plot_every_particle(study):
    runs = _runs(study, "test1-small")
    d = T.planar_particles({"test1-small Ma=2": runs})
    for s, ds in runs.items():
        line = d.artists[f"test1-small Ma=2|{s}"]
        assert np.array_equal(line.get_ydata(), ds.isel(time=-1)["P"].values)
        assert f"test1-small Ma=2|{s}|exact" in d.artists
    noh = _runs(study, "noh-small")
    d = T.noh_density(noh)
    for s, ds in noh.items():
        last = ds.isel(time=-1)
        r = np.hypot(last["x"].values, last["y"].values)
        assert np.allclose(d.artists[f"{s}_rho"].get_xdata(), r, rtol=0, atol=1e-15)
        # the closed form behind the shock: 16 (gamma 5/3)
        assert d.artists[f"{s}_exact"].get_ydata()[0] == pytest.approx(16.0)


def _summary(problems, refine=(1,)):
    dims = ("problem", "scheme", "layout", "alpha_p", "alpha_e", "refine")
    coords = {"problem": problems, "scheme": list(T.SCHEMES), "layout": list(T.LAYOUTS), "alpha_p": [0.0, 0.3],
              "alpha_e": [0.0], "refine": list(refine)}
    shape = tuple(len(coords[k]) for k in dims)
    rng = np.random.default_rng(1)
    n = np.broadcast_to(np.array(refine, float) ** 2 * 1000, shape).copy()
    return xr.Dataset({"blip_P": (dims, rng.uniform(0.01, 1, shape)), "L1_P": (dims, rng.uniform(0.01, 1, shape)),
                       "L1_rho": (dims, 1.0 / np.sqrt(n)), "n_particles": (dims, n)}, coords=coords)


def test_bars_are_the_summaries_cells():
    s1, s2 = _summary(["test1 Ma=2"]), _summary(["test1-2d Ma=2"])
    d = T.bars(s1, s2, "blip_P", [("test1 Ma=2", "test1-2d Ma=2")])
    v1, v2 = d.artists["test1 Ma=2|values"]
    assert v1[1] == s1.blip_P.sel(problem="test1 Ma=2", scheme="m", layout="equal-spacing", alpha_p=0.3).item()
    assert v2[-1] == s2.blip_P.sel(problem="test1-2d Ma=2", scheme="traditional", layout="equal-spacing",
                                   alpha_p=0.3).item()
    heights = [b.get_height() for b in d.artists["test1 Ma=2|2D"]]
    assert np.allclose(heights, v2)


def test_convergence_2d_and_order():
    s = _summary(["noh-2d"], refine=(1, 2))
    d = T.convergence_2d(s)
    assert np.allclose(d.artists["n"].get_xdata(), [1000, 4000])
    # L1 = N^-1/2 = spacing^1 (N ~ spacing^-2): first order in the spacing, by construction
    assert T.order(d.artists["n"].get_xdata(), d.artists["n"].get_ydata()) == pytest.approx(1.0)


def _write(s: xr.Dataset, path):
    s = s.copy()
    if "status" in s:
        s["status"] = s["status"].astype(str)
    path.parent.mkdir(parents=True, exist_ok=True)
    s.to_netcdf(path)


def test_draw_2d_writes_figures_and_the_computed_answer(root, tmp_path):
    """End to end: the small runs plus summaries in which the mass flux halves the blip in 1D
    but not in 2D; the README states exactly that, with both numbers."""
    from pipeline.figures import draw2d as D

    s1, s2 = _summary(["test1-200 Ma=2"]), _summary(["test1-2d-200 Ma=2"])
    s1["blip_P"].loc[dict(alpha_p=0.0)] = 0.5
    s1["blip_P"].loc[dict(alpha_p=0.3)] = 0.05    # 10x lower with the flux
    s1["L1_P"][:] = 0.01
    s2["blip_P"].loc[dict(alpha_p=0.0)] = 0.5
    s2["blip_P"].loc[dict(alpha_p=0.3)] = 0.4     # barely lower in 2D
    s2["L1_P"][:] = 0.01
    _write(s1.isel(refine=0), root / "match1d" / "summary.nc")
    _write(s2.isel(refine=0), root / "planar2d" / "summary.nc")
    inp = D.Inputs(root / "planar2d", root / "impact2d", root / "noh2d", root / "match1d")
    figs, text = D.draw_2d(inp, tmp_path / "out")
    for name in ("impact_maps", "impact_axis", "noh_density", "planar_particles_equal-spacing", "bars_blip_P"):
        assert (tmp_path / "out" / f"{name}.png").stat().st_size > 0, name
        assert (tmp_path / "out" / f"{name}.pdf").is_file()
    assert (tmp_path / "out" / "README.md").read_text() == text
    first = text.split("### 1. ")[1].split("### 2. ")[0]
    assert "1D: holds; 2D: does not hold. **Does NOT hold in 2D.**" in first
    assert "| blip m equal-spacing | 0.05 | 0.4 |" in first
    assert "Largest 1D-to-2D changes" in first


def test_cli_2d_without_runs_is_one_line(tmp_path):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "pipeline", "figures", "--2d", "--planar-dir", str(tmp_path / "a"),
                        "--impact-dir", str(tmp_path / "b"), "--noh-dir", str(tmp_path / "c"),
                        "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "runs/" in r.stderr
    assert not (tmp_path / "out").exists()
