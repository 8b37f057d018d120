"""2D metrics on synthetic Run datasets whose scores are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from pipeline.config import Numerics, RunConfig
from pipeline.registry import case_from_dict, exact_solution, load, solver_for
from pipeline.twod import cases as builtin
from pipeline.twod import metrics as M
from pipeline.twod.exact import valid_until


def _config(name: str) -> RunConfig:
    return RunConfig(case_from_dict(name, builtin.BUILTIN[name]), Numerics(timestep="cfl"))


def _dataset(config: RunConfig, times, snaps: list[dict], m, diag: dict | None = None) -> xr.Dataset:
    """A Run dataset: ``snaps[k]`` holds x, y, vx, vy, rho, P, e of snapshot k."""
    data = {k: (("time", "particle"), np.array([s[k] for s in snaps]))
            for k in ("x", "y", "vx", "vy", "rho", "P", "e")}
    data["m"] = (("particle",), np.asarray(m, dtype=float))
    coords = {"time": np.asarray(times, dtype=float)}
    if diag:
        data.update({k: (("diag_time",), np.asarray(v, dtype=float)) for k, v in diag.items()})
        coords["diag_time"] = np.linspace(0.0, times[-1], len(next(iter(diag.values()))))
    return xr.Dataset(data, coords=coords, attrs={"config": config.to_json(), "run_id": config.run_id,
                                                  "status": "ok", "failure": "", "dimension": 2})


def _exact_state(exact, x, y, v_key="v"):
    q = exact.sample(x)
    return {"x": x, "y": y, "vx": np.asarray(q[v_key], dtype=float), "vy": np.zeros_like(x),
            "rho": np.asarray(q["rho"], dtype=float), "P": np.asarray(q["P"], dtype=float),
            "e": np.asarray(q["e"], dtype=float)}


def _planar(offset: float = 0.0):
    cfg = _config("test1-2d")
    t = cfg.t_end
    ex = exact_solution(cfg.case, t)
    a, b = ex.domain
    x, y = np.meshgrid(np.linspace(a + 0.01, b - 0.01, 400), np.linspace(0.0, 0.05, 4, endpoint=False))
    x, y = x.ravel(), y.ravel()
    st = _exact_state(ex, x, y)
    st0 = dict(st)
    st["P"] = st["P"] + offset
    return cfg, ex, _dataset(cfg, [0.0, t], [st0, st], np.full(x.size, 1e-5))


def test_registry_names_these_metrics():
    assert load(solver_for(2).metrics) is M.run_metrics


def test_planar_run_equal_to_the_exact_solution_scores_zero():
    _, _, ds = _planar()
    rec = M.run_metrics(ds)
    assert rec["status"] == "ok" and rec["n_scored"] == ds.sizes["particle"]
    for q in ("rho", "v", "P", "e"):
        assert rec[f"L1_{q}"] == 0.0
    assert rec["blip_P"] == 0.0


def test_planar_pressure_offset_gives_its_l1_and_blip():
    delta = 0.01
    _, ex, ds = _planar(delta)
    rec = M.run_metrics(ds)
    # every particle is off by delta: the volume-weighted mean of |delta| is delta (to round-off
    # of the sums of ~1600 terms: 1e-12 relative)
    assert rec["L1_P"] == pytest.approx(delta, rel=1e-12)
    assert rec["L1_rho"] == 0.0
    p_i = float(ex.sample(np.array([rec["x_interface"]]))["P"][0])
    assert rec["blip_P"] == pytest.approx(delta / p_i, rel=1e-12)


def test_axis_band_is_scored_at_the_last_snapshot_before_release():
    cfg = _config("impact-2d")
    t_end = cfg.t_end
    times = [0.0, 0.075, 0.15, 0.225, t_end]
    # the release time of impact-2d is 0.2684 (docs/equations.md): the snapshot at 0.225 is the last
    assert valid_until(cfg.case) == pytest.approx(0.2684, abs=1e-4)
    ex = exact_solution(cfg.case, 0.225)
    a, b = ex.domain  # the material's extent at 0.225 (the free ends have moved)
    x, y = np.meshgrid(np.linspace(a + 0.01, b - 0.01, 200), np.array([-0.2, -0.04, 0.0, 0.04, 0.2]))
    x, y = x.ravel(), y.ravel()
    good = _exact_state(ex, x, y)
    off = np.abs(y) > 0.05
    good["P"] = np.where(off, 1e3, good["P"])  # off the band: never scored
    bad = {k: (v + 1.0 if k != "x" and k != "y" else v) for k, v in good.items()}
    ds = _dataset(cfg, times, [good, good, good, good, bad], np.full(x.size, 1e-4))
    rec = M.run_metrics(ds)
    assert rec["snapshot"] == 3 and rec["t"] == 0.225
    assert rec["n_scored"] == int(np.sum(~off))
    assert rec["L1_P"] == 0.0 and rec["L1_v"] == 0.0 and rec["blip_P"] == 0.0


def _noh_state(cfg, t, rho_centre=None):
    ex = exact_solution(cfg.case, t)
    g = np.linspace(-0.5, 0.5, 41)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    r = np.hypot(x, y)
    q = ex.sample(r)
    safe = np.where(r > 0, r, 1.0)
    st = {"x": x, "y": y, "vx": q["vr"] * x / safe, "vy": q["vr"] * y / safe,
          "rho": q["rho"].copy(), "P": q["P"], "e": q["e"]}
    if rho_centre is not None:
        st["rho"][np.argmin(r)] = rho_centre
    return st, r


def test_noh_exact_state_scores_zero_and_central_density_is_read():
    cfg = _config("noh-2d")
    t = cfg.t_end
    st, r = _noh_state(cfg, t)
    ds = _dataset(cfg, [0.0, t], [st, st], np.full(r.size, 1e-4))
    rec = M.run_metrics(ds)
    assert rec["n_scored"] == int(np.sum(r <= 0.35))
    for q in ("rho", "v", "P", "e"):
        # the radial velocity is recomputed from vx, vy: round-off of a division (1e-15)
        assert rec[f"L1_{q}"] < 1e-14
    assert rec["noh_central_density"] == pytest.approx(16.0, rel=1e-12)  # (gamma+1)/(gamma-1) squared
    assert rec["noh_central_density_error"] == pytest.approx(0.0, abs=1e-12)
    assert math.isnan(rec["blip_P"])  # Noh has no interface

    st2, _ = _noh_state(cfg, t, rho_centre=12.0)
    rec2 = M.run_metrics(_dataset(cfg, [0.0, t], [st2, st2], np.full(r.size, 1e-4)))
    assert rec2["noh_central_density"] == 12.0
    assert rec2["noh_central_density_error"] == pytest.approx(0.25, rel=1e-12)  # 1 - 12/16


def test_rigid_rotation_conserves_angular_momentum_not_linear_momentum():
    cfg = _config("noh-2d")  # free boundaries: angular momentum about the origin is scored
    rng = np.random.default_rng(3)
    n = 50
    m = rng.uniform(0.5, 1.5, n)
    x0, y0 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    vx0, vy0 = rng.normal(size=n), rng.normal(size=n)
    series = {k: [] for k in ("momentum_x", "momentum_y", "angular_momentum", "abs_momentum",
                              "abs_angular_momentum", "total_energy", "abs_energy")}
    for th in np.linspace(0.0, 1.0, 11):
        c, s = math.cos(th), math.sin(th)
        x, y, vx, vy = c * x0 - s * y0, s * x0 + c * y0, c * vx0 - s * vy0, s * vx0 + c * vy0
        lz = m * (x * vy - y * vx)
        ke = 0.5 * m * (vx ** 2 + vy ** 2)
        for k, v in (("momentum_x", np.sum(m * vx)), ("momentum_y", np.sum(m * vy)),
                     ("angular_momentum", np.sum(lz)), ("abs_momentum", np.sum(m * np.hypot(vx, vy))),
                     ("abs_angular_momentum", np.sum(np.abs(lz))), ("total_energy", np.sum(ke)),
                     ("abs_energy", np.sum(ke))):
            series[k].append(v)
    st, r = _noh_state(cfg, cfg.t_end)
    ds = _dataset(cfg, [0.0, cfg.t_end], [st, st], np.full(r.size, 1e-4), diag=series)
    rec = M.run_metrics(ds)
    # a rotation leaves x vy - y vx and |v| of every particle unchanged: only round-off (1e-15)
    assert rec["angular_momentum_drift"] < 1e-14
    assert rec["energy_drift"] < 1e-14
    # the momentum vector P turns by up to 1 rad: its x component changes by max |P_x(th) - P_x(0)|
    px0, py0 = np.sum(m * vx0), np.sum(m * vy0)
    ths = np.linspace(0.0, 1.0, 11)
    want = np.max(np.abs(np.cos(ths) * px0 - np.sin(ths) * py0 - px0)) / np.sum(m * np.hypot(vx0, vy0))
    assert rec["momentum_drift"] == pytest.approx(want, rel=1e-10)  # sums of 50 terms: 1e-10 is ample


def test_periodic_case_has_no_angular_momentum_drift():
    _, _, ds = _planar()
    ds["angular_momentum"] = ("diag_time", [0.0, 1.0])
    ds["abs_angular_momentum"] = ("diag_time", [1.0, 1.0])
    ds = ds.assign_coords(diag_time=[0.0, 0.4])
    assert math.isnan(M.run_metrics(ds)["angular_momentum_drift"])  # test1-2d is periodic in y


def test_failed_run_keeps_its_reason_and_has_nan_scores():
    _, _, ds = _planar()
    ds.attrs.update(status="failed", failure="rho <= 0 at t=0.1")
    rec = M.run_metrics(ds)
    assert rec["status"] == "failed" and rec["failure"] == "rho <= 0 at t=0.1"
    assert all(math.isnan(rec[k]) for k in M.SCORES)
