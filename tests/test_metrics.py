"""Scores of runs whose answers are known (docs/equations.md, metrics), on synthetic Run datasets.

The synthetic runs follow the Run dataset contract (datasets.md): particles on (time, particle),
conservation series on diag_time, the configuration as JSON. No solver is run here.
"""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
import xarray as xr

from pipeline import cases, metrics
from pipeline.oned import metrics as metrics_1d
from pipeline.config import RunConfig


def synthetic_run(config: RunConfig, x, m, rho, v, P, e, *, t=None, diag_time=None, momentum=None,
                  abs_momentum=None, total_energy=None, abs_energy=None, status="ok", failure=""):
    """A Run dataset with one initial and one final snapshot (the final one given)."""
    t = config.t_end if t is None else t
    x = np.asarray(x, float)
    n = x.size
    snap = {k: np.asarray(val, float) * np.ones(n) for k, val in dict(x=x, v=v, rho=rho, P=P, e=e).items()}
    data = {k: (("time", "particle"), np.stack([snap[k], snap[k]])) for k in snap}
    data["h"] = (("time", "particle"), np.full((2, n), 0.003))
    data["m"] = (("particle",), np.asarray(m, float) * np.ones(n))
    data["material"] = (("particle",), np.zeros(n, dtype=np.int64))
    dt_ = np.linspace(0.0, t, 11) if diag_time is None else np.asarray(diag_time, float)
    const = np.ones(dt_.size)
    data["momentum"] = (("diag_time",), const if momentum is None else np.asarray(momentum, float))
    data["abs_momentum"] = (("diag_time",), const if abs_momentum is None else np.asarray(abs_momentum, float))
    data["total_energy"] = (("diag_time",), const if total_energy is None else np.asarray(total_energy, float))
    data["abs_energy"] = (("diag_time",), const if abs_energy is None else np.asarray(abs_energy, float))
    return xr.Dataset(data, coords={"time": [0.0, t], "diag_time": dt_},
                      attrs={"run_id": config.run_id, "config": config.to_json(), "status": status,
                             "failure": failure, "n_particles": n, "wall_time_s": 1.5})


class StepExact:
    """A known exact solution: P = 1 left of x0 and 3 right of it (a pressure jump, not a contact);
    the interface sits at x_I with interface pressure p_I; material everywhere in [a, b]."""

    def __init__(self, x_i=0.8, p_i=2.0, a=0.0, b=1.4):
        self.x_i, self.p_i, self.a, self.b = x_i, p_i, a, b

    def sample(self, x):
        x = np.asarray(x, float)
        inside = (x >= self.a) & (x <= self.b)
        nan = np.where(inside, 1.0, np.nan)
        return {"rho": 1.0 * nan, "v": 0.5 * nan, "P": np.where(x < self.x_i, 1.0, 3.0) * nan,
                "e": 0.0 * nan, "material": np.where(inside, 0, -1)}

    def interface_position(self, x0):
        return self.x_i

    @property
    def domain(self):
        return (self.a, self.b)


def test_run_equal_to_a_known_solution_scores_zero():
    cfg = cases.make_run("test1", t_end=0.1)
    ex = StepExact(x_i=0.8, p_i=1.0)
    x = np.linspace(0.01, 1.39, 200)
    truth = ex.sample(x)
    ds = synthetic_run(cfg, x, m=0.002, rho=truth["rho"], v=truth["v"], P=truth["P"], e=truth["e"])
    rec = metrics_1d.run_metrics(ds, exact=ex)
    for q in metrics.QUANTITIES:
        assert rec[f"L1_{q}"] == 0.0 and rec[f"L1p_{q}"] == 0.0
    assert rec["blip_P"] == 0.0
    assert rec["momentum_drift"] == 0.0 and rec["energy_drift"] == 0.0
    assert rec["status"] == "ok" and rec["n_scored"] == 200 and rec["n_outside"] == 0


def test_known_offset_gives_its_volume_weighted_and_particle_averaged_L1():
    cfg = cases.make_run("test1", t_end=0.1)
    ex = StepExact()
    # two volume classes: 100 particles of V = 0.002 on [0, 0.2], 50 of V = 0.008 on [0.4, 0.8]
    x = np.concatenate([np.linspace(0.001, 0.199, 100), np.linspace(0.404, 0.796, 50)])
    rho = np.concatenate([np.full(100, 1.0), np.full(50, 0.25)])
    m = 0.002 * np.ones(150)
    truth = ex.sample(x)
    off = 0.01
    P = truth["P"] + np.where(rho < 1.0, off, 0.0)  # only the large-volume particles are off
    ds = synthetic_run(cfg, x, m=m, rho=rho, v=truth["v"], P=P, e=truth["e"])
    rec = metrics_1d.run_metrics(ds, exact=ex)
    vol = m / rho
    want_v = off * vol[rho < 1.0].sum() / vol.sum()  # = 0.01 * 0.4 / 0.6
    want_p = off * 50 / 150
    # tolerance: floating-point summation only
    assert rec["L1_P"] == pytest.approx(want_v, rel=1e-12)
    assert rec["L1p_P"] == pytest.approx(want_p, rel=1e-12)
    assert rec["L1_P"] == pytest.approx(0.01 * 2 / 3, rel=1e-12)  # the two weightings really differ
    assert rec["L1_rho"] != 0.0  # rho 0.25 against exact 1: the density error is scored too
    assert rec["L1_v"] == 0.0


def test_blip_is_the_largest_deviation_near_the_interface_over_its_pressure():
    cfg = cases.make_run("test1", t_end=0.1)
    ex = StepExact(x_i=0.8, p_i=2.0)
    x = np.linspace(0.5, 1.1, 601)  # spacing 0.001
    truth = ex.sample(x)
    P = truth["P"].copy()
    P[np.argmin(abs(x - 0.83))] += 0.5  # a spike 0.03 from the interface: counted
    P[np.argmin(abs(x - 0.70))] += 5.0  # a larger one 0.1 away: outside the 0.05 band
    ds = synthetic_run(cfg, x, m=0.001, rho=1.0, v=0.5, P=P, e=0.0)
    rec = metrics_1d.run_metrics(ds, exact=ex)
    # the interface pressure is sampled from the exact solution at x_I (right-continuous: 3)
    p_at_interface = float(ex.sample(np.array([0.8]))["P"][0])
    assert rec["blip_P"] == pytest.approx(0.5 / p_at_interface, rel=1e-12)
    assert metrics.interface_blip(x, P, truth["P"], 0.8, 2.0) == pytest.approx(0.25, rel=1e-12)


def test_window_and_particles_outside_the_exact_material():
    cfg = cases.make_run("test2", t_end=0.1)  # window [0, 1]
    ex = StepExact(x_i=0.5, a=-0.5, b=1.2)
    x = np.linspace(-0.45, 1.45, 191)
    truth = ex.sample(x)
    P = np.where(np.isfinite(truth["P"]), truth["P"], 0.0)
    P = P + np.where((x < 0.0) | (x > 1.0), 100.0, 0.0)  # huge errors outside the window: ignored
    ds = synthetic_run(cfg, x, m=0.01, rho=1.0, v=0.5, P=P, e=0.0)
    rec = metrics_1d.run_metrics(ds, exact=ex)
    assert rec["L1_P"] == 0.0
    assert rec["n_scored"] == int(np.sum((x >= 0) & (x <= 1)))
    # a particle beyond the exact material extent is counted, not scored
    rec2 = metrics_1d.run_metrics(ds, exact=StepExact(x_i=0.5, a=-0.5, b=0.9))
    assert rec2["n_outside"] == int(np.sum((x > 0.9) & (x <= 1.0)))
    assert rec2["L1_P"] == 0.0


def test_known_drift_gives_its_drift():
    cfg = cases.make_run("test1", t_end=0.4)
    t = np.linspace(0.0, 0.4, 41)
    J = 0.6 + 1e-3 * np.sin(10 * t)  # max |J - J0| = 1e-3 (sin reaches 1 at t = pi/20 < 0.4)
    S = 0.6 + 0.1 * t  # max_t sum m|v| = 0.64
    E = 0.3 - 2e-4 * t  # max |E - E0| = 8e-5
    A = np.full(t.size, 0.4)
    x = np.linspace(0.01, 1.39, 50)
    ds = synthetic_run(cfg, x, 0.002, 1.0, 0.0, 0.0, 0.0, diag_time=t, momentum=J, abs_momentum=S,
                       total_energy=E, abs_energy=A)
    rec = metrics_1d.run_metrics(ds, exact=StepExact())
    assert rec["momentum_drift"] == pytest.approx(np.max(np.abs(1e-3 * np.sin(10 * t))) / 0.64, rel=1e-12)
    assert rec["momentum_drift"] == pytest.approx(1e-3 / 0.64, rel=1e-3)  # sampled peak of the sine
    assert rec["energy_drift"] == pytest.approx(8e-5 / 0.4, rel=1e-9)


def test_drift_series_without_a_scale_is_nan_not_a_division_warning():
    # a state at rest with e = 0 has sum m|v| = 0 at every time: no scale, so no drift value
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = metrics.drift_series(np.zeros(5), np.zeros(5))
    assert out.shape == (5,) and np.isnan(out).all()
    # and with a scale it is the signed drift over the largest scale
    assert np.allclose(metrics.drift_series(np.array([1.0, 1.5, 0.5]), np.array([2.0, 4.0, 3.0])),
                       [0.0, 0.125, -0.125])


def test_failed_run_has_nan_scores_and_keeps_its_reason():
    cfg = cases.make_run("test1", t_end=0.4)
    x = np.linspace(0.01, 1.39, 50)
    reason = "non-positive c^2 in particle 17 at t=0.1234 (step 1234)"
    ds = synthetic_run(cfg, x, 0.002, 1.0, 0.0, 0.0, 0.0, t=0.1234, status="failed", failure=reason)
    rec = metrics_1d.run_metrics(ds, exact=StepExact())
    assert rec["status"] == "failed" and rec["failure"] == reason
    assert all(math.isnan(rec[k]) for k in metrics.SCORES)


def test_convergence_order_recovers_a_power_law():
    n = np.array([560, 1120, 2240, 4480])
    assert metrics.convergence_order(n, 3.0 * n ** -1.5) == pytest.approx(1.5, rel=1e-12)
    assert metrics.convergence_order(n, 0.2 * n ** -0.5) == pytest.approx(0.5, rel=1e-12)
    # a NaN level (a failed run) is dropped; one level left is no order
    assert metrics.convergence_order(n, np.array([1e-2, np.nan, 2.5e-3, np.nan])) == pytest.approx(1.0, rel=1e-12)
    assert math.isnan(metrics.convergence_order(n[:1], np.array([1e-2])))


def test_real_run_equal_to_the_exact_solution_scores_zero():
    """With the real exact solver: particles carrying the exact state at their positions."""
    from pipeline.exact import solve_case

    for name, t in (("test1", 0.4), ("test2", 0.2), ("test3", 0.3)):
        cfg = cases.make_run(name, t_end=t)
        ex = solve_case(cfg.case, t)
        a, b = cfg.case.window or ex.domain
        x = np.linspace(a + 1e-3, b - 1e-3, 700)
        s = ex.sample(x)
        ds = synthetic_run(cfg, x, m=0.002, rho=s["rho"], v=s["v"], P=s["P"], e=s["e"])
        rec = metrics_1d.run_metrics(ds)
        for q in metrics.QUANTITIES:
            assert rec[f"L1_{q}"] == 0.0, (name, q)
        assert rec["blip_P"] == 0.0
        # an offset of the pressure by 1 % of the interface pressure everywhere gives L1 and blip
        p_i = float(ex.sample(np.array([rec["x_interface"]]))["P"][0])
        ds2 = synthetic_run(cfg, x, m=0.002, rho=s["rho"], v=s["v"], P=s["P"] + 0.01 * p_i, e=s["e"])
        rec2 = metrics_1d.run_metrics(ds2)
        assert rec2["L1_P"] == pytest.approx(0.01 * p_i, rel=1e-9)  # summation round-off
        assert rec2["blip_P"] == pytest.approx(0.01, rel=1e-9)


def test_run_beyond_the_exact_solution_keeps_its_drifts_and_says_why():
    from pipeline.exact import valid_until

    cfg = cases.make_run("test3", t_end=0.7)
    assert valid_until(cfg.case) < 0.7  # a reflected rarefaction meets a shock first (docs/exact.md)
    x = np.linspace(0.2, 1.39, 100)
    t = np.linspace(0.0, 0.6, 7)
    ds = synthetic_run(cfg, x, 0.007, 2.785, 0.0, 0.0, 0.0, diag_time=t, momentum=1 + 1e-3 * t)
    rec = metrics_1d.run_metrics(ds)
    assert rec["status"] == "ok" and "no exact solution" in rec["note"]
    assert all(math.isnan(rec[k]) for k in ("L1_P", "L1_rho", "L1p_P", "blip_P"))
    assert rec["momentum_drift"] == pytest.approx(6e-4, rel=1e-9)


def test_only_the_figures_module_imports_matplotlib(cli_env):
    code = ("import sys, pipeline.metrics, pipeline.aggregate, pipeline.cli.aggregate, pipeline.cli.figures; "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'; "
            "import pipeline.figures; assert 'matplotlib' in sys.modules")
    r = subprocess.run([sys.executable, "-c", code], env=cli_env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_blip_is_measured_around_the_interface_where_it_is_at_t_not_where_it_started():
    """test1's blip interface starts at x = 0.8; at t the exact solution has moved it (here a
    known solution puts it at 0.9). The band |x - x_I| <= 0.05 and the scale P_exact(x_I) are
    taken there (docs/equations.md, metrics): a spike 0.03 right of x = 0.9 (0.13 from 0.8) is the blip, a spike
    0.02 left of the initial position 0.8 (0.12 from 0.9) is not."""
    cfg = cases.make_run("test1", t_end=0.1)
    assert cfg.case.blip_interface == 0.8
    ex = StepExact(x_i=0.9)
    x = np.linspace(0.5, 1.3, 801)  # spacing 0.001
    truth = ex.sample(x)
    P = truth["P"].copy()
    P[np.argmin(abs(x - 0.93))] += 0.6
    P[np.argmin(abs(x - 0.78))] += 7.0
    ds = synthetic_run(cfg, x, m=0.001, rho=1.0, v=0.5, P=P, e=0.0)
    rec = metrics_1d.run_metrics(ds, exact=ex)
    assert rec["x_interface"] == 0.9
    # P_exact at x_I = 0.9 is 3 (StepExact is right-continuous); tolerance: one division
    assert rec["blip_P"] == pytest.approx(0.6 / 3.0, rel=1e-12)
