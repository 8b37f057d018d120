"""``pipeline show RUN.nc``: one run's figure (pipeline/figures/run.py, pipeline/cli/show.py).

What is drawn is read back from the matplotlib artists :func:`run_figure` returns and compared
with the dataset (particles), with the exact solution (lines) and with hand-computed drifts.
1D runs are real solver runs (test2, a few dozen steps); the 2D runs are small synthetic
datasets with the 2D Run contract of docs/datasets.md (x, y, vx, vy, rho, P, e on
(time, particle), dimension = 2, the configuration of a built-in 2D case), since the 2D time
loop is not in this tree yet.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from pipeline import cli
from pipeline.cases import make_run
from pipeline.exact import ExactError, solve_case
from pipeline.figures.run import run_figure, snapshot_index
from pipeline.io import write_dataset
from pipeline.oned.solver import run_case

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
T_END = 0.01  # test2 at dt 1e-4: 100 steps


@pytest.fixture(scope="module")
def run_ok(tmp_path_factory):
    """test2, equal spacing, snapshots at 0, 0.005, 0.01."""
    ds = run_case(make_run("test2", layout="equal-spacing", t_end=T_END, snapshots=3))
    path = tmp_path_factory.mktemp("show") / "run.nc"
    write_dataset(ds, path)
    return path, ds


@pytest.fixture(scope="module")
def run_failed():
    """test2 without mass flux or viscosity: particles swap within ~40 steps (test_run_cli)."""
    ds = run_case(make_run("test2", layout="equal-spacing", alpha_p=0.0, alpha_v=0.0, t_end=0.02))
    assert ds.attrs["status"] == "failed"
    return ds


def _xy(line):
    return np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float)


def test_snapshot_index_is_the_nearest():
    times = np.array([0.0, 0.005, 0.01])
    assert snapshot_index(times, None) == 2
    assert snapshot_index(times, 0.0) == 0
    assert snapshot_index(times, 0.0024) == 0   # 0.0024 from 0, 0.0026 from 0.005
    assert snapshot_index(times, 0.0026) == 1
    assert snapshot_index(times, 0.01) == 2


def test_1d_figure_draws_the_snapshot_and_its_exact_solution(run_ok):
    _, ds = run_ok
    drawn = run_figure(ds, time=0.004)
    assert drawn.index == 1 and drawn.t == pytest.approx(0.005, rel=1e-12)
    snap = ds.isel(time=1)
    exact = solve_case(make_run("test2", layout="equal-spacing", t_end=T_END).case, 0.005)
    for q in ("rho", "v", "P", "e"):
        x, y = _xy(drawn.artists[q])
        np.testing.assert_array_equal(x, snap["x"].values)
        np.testing.assert_array_equal(y, snap[q].values)
        xe, ye = _xy(drawn.artists[f"{q}_exact"])
        # the exact line is the exact solution at the snapshot's time, at its own points
        np.testing.assert_allclose(ye, exact.sample(xe)[q], rtol=1e-12, atol=0.0)
    # test2's exact pressure at t = 0.005: 1 on the left end, 0.1 on the right (undisturbed)
    xe, pe = _xy(drawn.artists["P_exact"])
    assert pe[np.argmin(np.abs(xe - 0.0))] == pytest.approx(1.0, rel=1e-12)
    assert pe[np.argmin(np.abs(xe - 1.0))] == pytest.approx(0.1, rel=1e-12)
    assert drawn.notes == []


def test_1d_conservation_series_are_the_relative_drifts(run_ok):
    _, ds = run_ok
    drawn = run_figure(ds)
    assert drawn.index == ds.sizes["time"] - 1
    t = ds["diag_time"].values
    for series, scale in (("momentum", "abs_momentum"), ("total_energy", "abs_energy")):
        x, y = _xy(drawn.artists[f"drift_{series}"])
        s = ds[series].values
        np.testing.assert_array_equal(x, t)
        np.testing.assert_allclose(y, (s - s[0]) / np.max(np.abs(ds[scale].values)), rtol=1e-15, atol=0.0)
    # a run logs every step (fixed steps too): the dt series drawn is the file's
    x, y = _xy(drawn.artists["dt"])
    np.testing.assert_array_equal(y, ds["dt_step"].values)
    assert np.all(y[:-1] == 1e-4)  # the fixed step (only the last step may be shortened)


def test_a_dt_series_is_drawn_against_the_time_each_step_starts(run_ok):
    _, ds = run_ok
    dt = np.array([1e-3, 2e-3, 2e-3, 5e-3])
    without = ds.drop_vars([v for v in ("dt_step", "step") if v in ds.variables])
    with_dt = without.assign(dt_step=("step", dt, {"units": "1", "long_name": "time step"}))
    drawn = run_figure(with_dt)
    x, y = _xy(drawn.artists["dt"])
    np.testing.assert_array_equal(y, dt)
    np.testing.assert_allclose(x, [0.0, 1e-3, 3e-3, 5e-3], rtol=1e-15, atol=1e-18)  # by hand


def test_a_failed_run_shows_its_last_snapshot_and_reason(run_failed):
    drawn = run_figure(run_failed)
    assert drawn.index == run_failed.sizes["time"] - 1
    assert drawn.t < 0.02
    assert "FAILED: " + run_failed.attrs["failure"] in drawn.title
    assert "FAILED" in drawn.fig.get_suptitle()
    np.testing.assert_array_equal(_xy(drawn.artists["P"])[1], run_failed["P"].isel(time=-1).values)


def test_no_exact_solution_is_a_note_not_an_error(run_ok, monkeypatch):
    _, ds = run_ok

    def no_solution(case, t):
        raise ExactError("an interaction without a closed form")

    monkeypatch.setattr("pipeline.registry.exact_solution", no_solution)
    drawn = run_figure(ds)
    assert not [k for k in drawn.artists if k.endswith("_exact")]
    assert len(drawn.notes) == 1 and "without a closed form" in drawn.notes[0]
    assert "without a closed form" in drawn.fig.get_suptitle()


# --------------------------------------------------------------------------------------------
# 2D: synthetic Run datasets with the 2D contract
# --------------------------------------------------------------------------------------------


def _synthetic_2d(case: str, x: np.ndarray, y: np.ndarray, t: float, fields) -> xr.Dataset:
    """A 2D Run dataset: snapshots at 0 and t, fields(x, y) -> rho, P on each particle."""
    config = make_run(case)
    n = x.size
    rho, P = fields(x, y)
    snap = {k: (("time", "particle"), np.stack([v, v])) for k, v in
            {"x": x, "y": y, "vx": np.zeros(n), "vy": np.zeros(n), "rho": rho, "P": P, "e": P / rho}.items()}
    diag = np.linspace(0.0, t, 5)
    ds = xr.Dataset({**snap, "m": ("particle", np.full(n, 1e-4)),
                     "momentum_x": ("diag_time", np.array([0.0, 1e-12, 2e-12, 1e-12, 0.0])),
                     "momentum_y": ("diag_time", np.zeros(5)),
                     "abs_momentum": ("diag_time", np.full(5, 2.0)),
                     "total_energy": ("diag_time", np.array([1.0, 1.0, 1.0 + 1e-9, 1.0, 1.0 - 1e-9])),
                     "abs_energy": ("diag_time", np.full(5, 4.0))},
                    coords={"time": ("time", [0.0, t]), "particle": np.arange(n), "diag_time": diag})
    ds.attrs.update({"dimension": 2, "config": config.to_json(), "run_id": config.run_id, "status": "ok",
                     "failure": "", "t_end": t, "n_particles": n, "case": case, "dt": 1e-4})
    return ds


def test_2d_planar_maps_and_pressure_profile_against_x():
    gx, gy = np.meshgrid(np.linspace(0.0, 1.4, 57), np.linspace(0.0, 0.05, 5))
    x, y = gx.ravel(), gy.ravel()
    t = 0.1
    ds = _synthetic_2d("test1-2d", x, y, t, lambda x, y: (1.0 + 0.1 * x, 0.5 + x * y))
    drawn = run_figure(ds)
    for q in ("P", "rho"):
        sc = drawn.artists[f"map_{q}"]
        np.testing.assert_array_equal(np.asarray(sc.get_offsets()), np.column_stack([x, y]))
        np.testing.assert_array_equal(np.asarray(sc.get_array()), ds[q].isel(time=-1).values)
    px, pP = _xy(drawn.artists["profile"])
    np.testing.assert_array_equal(px, x)  # planar: every particle, P against x
    np.testing.assert_array_equal(pP, ds["P"].isel(time=-1).values)
    xe, Pe = _xy(drawn.artists["profile_exact"])
    # the planar exact solution is test1's 1D one: at t = 0.1 no wave has reached the right
    # end x = 1.4, still at its rest density, where the barotropic P = c^2 (rho - rho0) is 0
    assert Pe[np.argmax(xe)] == pytest.approx(0.0, abs=1e-12)
    one = solve_case(make_run("test1").case, t)
    np.testing.assert_allclose(Pe, one.sample(xe)["P"], rtol=1e-12, atol=1e-15)
    x_d, y_d = _xy(drawn.artists["drift_momentum_x"])
    np.testing.assert_allclose(y_d, ds["momentum_x"].values / 2.0, rtol=1e-15)  # (J - J0) / max scale
    _, e_d = _xy(drawn.artists["drift_total_energy"])
    np.testing.assert_allclose(e_d, [0.0, 0.0, 2.5e-10, 0.0, -2.5e-10], rtol=1e-6, atol=1e-22)


def test_2d_noh_density_profile_against_r():
    gx, gy = np.meshgrid(np.linspace(-0.9, 0.9, 37), np.linspace(-0.9, 0.9, 37))
    keep = np.hypot(gx, gy) <= 0.9
    x, y = gx[keep], gy[keep]
    t = 0.3
    ds = _synthetic_2d("noh-2d", x, y, t, lambda x, y: (1.0 + np.hypot(x, y), np.full(x.shape, 1e-6)))
    drawn = run_figure(ds)
    r, rho = _xy(drawn.artists["profile"])
    np.testing.assert_allclose(r, np.hypot(x, y), rtol=1e-15)  # the disc is centred at the origin
    np.testing.assert_array_equal(rho, ds["rho"].isel(time=-1).values)
    re, rhoe = _xy(drawn.artists["profile_exact"])
    # Noh by hand (gamma 5/3, speed 1): rho = ((g+1)/(g-1))^2 = 16 behind the shock r < t/3 = 0.1,
    # rho = 1 + t/r ahead of it: 1.6 at r = 0.5
    assert rhoe[np.argmin(np.abs(re - 0.05))] == pytest.approx(16.0, rel=1e-12)
    i = np.argmin(np.abs(re - 0.5))
    assert rhoe[i] == pytest.approx(1.0 + t / re[i], rel=1e-12)
    assert 1.0 + t / re[i] == pytest.approx(1.6, rel=1e-3)  # re[i] within a grid step of 0.5


def test_2d_impact_profile_uses_the_axis_band():
    gx, gy = np.meshgrid(np.linspace(0.0, 1.4, 29), np.linspace(-0.6, 0.6, 25))
    x, y = gx.ravel(), gy.ravel()
    ds = _synthetic_2d("impact-2d", x, y, 0.05, lambda x, y: (2.785 + 0 * x, 0.1 * x))
    drawn = run_figure(ds)
    px, pP = _xy(drawn.artists["profile"])
    band = np.abs(y) <= 0.05
    assert 0 < band.sum() < x.size
    np.testing.assert_array_equal(px, x[band])
    np.testing.assert_array_equal(pP, 0.1 * x[band])
    assert "profile_exact" in drawn.artists  # t = 0.05 is before the release time 0.268


# --------------------------------------------------------------------------------------------
# The command
# --------------------------------------------------------------------------------------------


def test_show_writes_a_png_beside_the_run(run_ok, cli_env):
    path, _ = run_ok
    proc = subprocess.run([sys.executable, "-m", "pipeline", "show", str(path), "--time", "0.005"],
                          env=cli_env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    png = path.with_suffix(".png")
    data = png.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 10_000
    assert "t = 0.005" in proc.stdout


def test_show_out_option(run_ok, tmp_path):
    path, _ = run_ok
    out = tmp_path / "sub" / "fig.png"
    assert cli.main(["show", str(path), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(PNG_SIGNATURE)
    assert [p.name for p in out.parent.iterdir()] == ["fig.png"]  # no temporary file left


def _error(capsys, argv):
    code = cli.main(argv)
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    return lines[0]


def test_errors_one_line_exit_2_nothing_written(run_ok, tmp_path, capsys):
    path, ds = run_ok
    out = tmp_path / "fig.png"
    assert "no such file" in _error(capsys, ["show", str(tmp_path / "nope.nc"), "--out", str(out)])
    text = tmp_path / "notes.nc"
    text.write_text("not netcdf\n")
    assert "not a readable NetCDF file" in _error(capsys, ["show", str(text), "--out", str(out)])
    exact = tmp_path / "exact.nc"
    write_dataset(solve_case(make_run("test2").case, 0.01).to_dataset(11), exact)
    assert "not a Run dataset" in _error(capsys, ["show", str(exact), "--out", str(out)])
    for bad in ("-0.001", "0.0101", "nan"):
        line = _error(capsys, ["show", str(path), "--time", bad, "--out", str(out)])
        assert "--time" in line and "[0, 0.01]" in line
    assert "--out" in _error(capsys, ["show", str(path), "--out", str(tmp_path / "fig.jpeg")])
    attrs_only = tmp_path / "exception.nc"
    failed = xr.Dataset(attrs={k: ds.attrs[k] for k in ("run_id", "config", "t_end")}
                        | {"status": "failed", "failure": "ValueError: boom", "failure_kind": "exception"})
    failed.to_netcdf(attrs_only)
    assert "no snapshot" in _error(capsys, ["show", str(attrs_only), "--out", str(out)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exact.nc", "exception.nc", "notes.nc"]


def test_show_subprocess_error_exit_2(cli_env, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pipeline", "show", str(tmp_path / "missing.nc")],
                          env=cli_env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [f"pipeline show: error: {tmp_path / 'missing.nc'}: no such file"]
    assert list(tmp_path.iterdir()) == []

