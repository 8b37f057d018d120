"""The cfl time step (docs/equations.md, time step): the formula on a hand-built state, exact
snapshot times, the step log of the Run dataset, and what the step buys on a strong shock."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.config import Region
from pipeline.oned.solver import evaluate_rates, initial_particles, run_case

from _physics_helpers import make_case, material, run_config, with_arrays

GAMMA = 1.4
Q_MAX = 3.0


def _state():
    """40 particles of an ideal gas, equal spacing 0.01, with a velocity jump (approaching pairs:
    the viscosity's signal velocity exceeds c) and a pressure jump (a large acceleration)."""
    mats = (material("gas", "ideal", gamma=GAMMA),)
    case = make_case("hand", mats, (Region(0.0, 0.2, "gas", rho=1.0, P=1.0, v=0.8),
                                    Region(0.2, 0.4, "gas", rho=0.5, P=0.1, v=-0.5)),
                     spacing=0.01, t_end=0.01)
    return case


def _vsig_brute_force(x, v, rho, e, h, beta_v):
    """``vsig_i = max(c_i, max_j vsig_ij)``, ``vsig_ij = cbar - beta_v min(w_ij, 0)/2`` over every
    pair within ``q_max max(h_i, h_j)`` (docs/equations.md), ``c^2 = gamma (gamma-1) e``."""
    c = np.sqrt(GAMMA * (GAMMA - 1.0) * e)
    n = x.shape[0]
    vs = c.copy()
    for i in range(n):
        for j in range(n):
            r = abs(x[i] - x[j])
            if i == j or r > Q_MAX * max(h[i], h[j]):
                continue
            xhat = (x[i] - x[j]) / r
            w = (v[i] - v[j]) * xhat
            vs[i] = max(vs[i], 0.5 * (c[i] + c[j]) - beta_v * min(w, 0.0) / 2.0)
    return vs


@pytest.mark.parametrize("options, binding", [
    (dict(), "courant"),
    (dict(cfl_force=0.01), "force"),
    (dict(dt_max=1e-4), "dt_max"),
])
def test_first_step_is_the_formula(options, binding):
    """The first cfl step (kdk: chosen from the rates at t = 0) equals
    ``min_i min(C h_i/vsig_i, C_f sqrt(h_i/|a_i|))`` capped at dt_max, with vsig by a brute-force
    pair loop and the accelerations of the rates at t = 0."""
    case = _state()
    cfg = run_config(case, layout="equal-spacing", timestep="cfl", **options)
    p = initial_particles(cfg)
    r = evaluate_rates(cfg, p)
    h = r["h"]
    num = cfg.numerics
    vsig = _vsig_brute_force(p.x, p.v, p.rho, p.e, h, num.beta_v)
    # the approaching pair at the jump: vsig above c there, so the viscosity's term is tested
    assert vsig.max() > np.sqrt(GAMMA * (GAMMA - 1.0) * p.e).max() + 0.5
    courant = (num.cfl * h / vsig).min()
    a = np.abs(r["dv"])
    force = (num.cfl_force * np.sqrt(h[a > 0] / a[a > 0])).min()  # a = 0 sets no limit
    dt_max = math.inf if num.dt_max is None else num.dt_max
    want = min(courant, force, dt_max)
    chosen = {"courant": courant, "force": force, "dt_max": dt_max}
    assert want == chosen[binding]  # the case really exercises the intended limit
    ds = run_case(cfg, progress=False)
    assert ds.attrs["status"] == "ok"
    # the same formula, evaluated in another order: a few ulps
    assert float(ds["dt_step"][0]) == pytest.approx(want, rel=1e-13)
    assert ds.attrs["n_steps"] == ds.sizes["step"]
    assert ds.attrs["dt_smallest"] == float(ds["dt_step"].min())
    assert ds.attrs["dt_largest"] == float(ds["dt_step"].max())


def test_snapshots_and_t_end_are_hit_exactly():
    """Snapshot times are the equally spaced ones, bit for bit; the steps add up to each of them
    (to round-off of the sum), and no step is longer than the cfl choice allows (the ones cut
    short at a snapshot are shorter, never longer)."""
    case = _state()
    cfg = run_config(case, layout="equal-spacing", timestep="cfl", t_end=0.0137, snapshots=6)
    ds = run_case(cfg, progress=False)
    assert ds.attrs["status"] == "ok"
    want = [k * 0.0137 / 5 for k in range(5)] + [0.0137]
    assert list(ds["time"].values) == want
    assert ds["diag_time"].values[-1] == 0.0137
    t = np.cumsum(ds["dt_step"].values)
    for ts in want[1:]:
        # some step ends at the snapshot: partial sums agree to the sum's round-off
        assert np.min(np.abs(t - ts)) < 1e-14 * len(t)
    assert t[-1] == pytest.approx(0.0137, rel=1e-13)
    # a cap: steps stay at or below dt_max, the last one (shortened) included
    capped = run_case(run_config(case, layout="equal-spacing", timestep="cfl", dt_max=3e-4,
                                 t_end=0.0137, snapshots=6), progress=False)
    assert capped["dt_step"].max() <= 3e-4 * (1.0 + 1e-9)  # stretched by at most 1e-9 to a stop


def test_fixed_step_log_is_the_plan():
    """``timestep: fixed`` (the default) logs ``dt0 / refine`` for every step and the shortened
    last step (t_end = 0.00125 is 12.5 steps of 1e-4: 13 steps, the last 0.5e-4)."""
    case = _state()
    ds = run_case(run_config(case, layout="equal-spacing", t_end=0.00125), progress=False)
    dts = ds["dt_step"].values
    assert ds.attrs["n_steps"] == 13 == dts.shape[0]
    assert np.all(dts[:-1] == 1e-4)
    assert dts[-1] == pytest.approx(0.5e-4, rel=1e-9)


def _blast_case():
    """Sod-like tube of an ideal gas (gamma 1.4), equal densities, pressure ratio 1e5
    (P 1000 | 0.01), 200 particles."""
    mats = (material("gas", "ideal", gamma=GAMMA),)
    return make_case("blast", mats, (Region(0.0, 0.5, "gas", rho=1.0, P=1000.0),
                                     Region(0.5, 1.0, "gas", rho=1.0, P=0.01)),
                     spacing=0.005, t_end=0.012)


def test_strong_shock_completes_with_cfl_and_blows_up_with_the_fixed_step():
    """With dt = 1e-4 the left state's sound speed c = sqrt(1.4 * 1000) = 37.4 and h = 0.006 give
    a Courant number c dt / h = 0.62 at t = 0, before the shock's viscous signal velocity and
    accelerations shorten the stable step further (the cfl run's steps fall to ~2e-6 while the
    shock forms). The cfl step keeps C h / vsig = 0.3 and the m-scheme without mass flux
    completes. Measured: every scheme, with or without mass flux, fails at the fixed step
    within 50 steps; the m-scheme is the one asserted (with the mass flux on, the cfl run
    fails too: a separate finding, not a property of the time step)."""
    case = _blast_case()
    fixed = run_case(run_config(case, layout="equal-mass", alpha_p=0.0), progress=False)
    assert fixed.attrs["status"] == "failed"
    cfl = run_case(run_config(case, layout="equal-mass", alpha_p=0.0, timestep="cfl"),
                   progress=False)
    assert cfl.attrs["status"] == "ok", cfl.attrs["failure"]
    assert cfl["time"].values[-1] == 0.012
    # every chosen step is below the fixed one, by more than 2x: the fixed run never met the
    # condition the cfl run keeps (C h / vsig with C = 0.3)
    assert cfl.attrs["dt_largest"] < 0.5e-4
