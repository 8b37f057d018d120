"""The traditional scheme's gradient options (docs/equations.md, density estimates and the Omega terms; pipeline.config.GRADIENT_AVERAGES).

- ``mean`` (``Gbar_ij = (G_ij(h_i)+G_ij(h_j))/2``) and ``hbar`` (``G_ij((h_i+h_j)/2)``) are the
  documented forms: antisymmetric, so ``sum_i m_i dv_i/dt = 0`` to round-off on any state.
- ``own`` is NOT a momentum-conserving scheme (kept for the comparison with the paper's "traditional
  schemes fluctuate at 0.2 % of momentum", docs/aggregate.md beyond (a)): each particle uses its
  own smoothing length, ``dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) G_ij(h_i)`` and
  ``drho_i/dt = sum_j m_j v_ij G_ij(h_i)``. Checked here against an independent numpy sum of
  exactly those formulas; shown to break momentum conservation where ``h`` jumps, and to equal
  ``mean`` where ``h`` is the same everywhere (the forms then coincide).
- A whole run with ``own`` differs from one with ``mean`` (this guards the compiled time loop,
  which embeds the rate kernel, against a stale Numba cache as well).
- The option is accepted by the configuration and the CLI, and a wrong value is a one-line
  error naming the allowed ones.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from _physics_helpers import (EPS, NO_DISSIPATION, initial, make_case, material, momentum_balance,
                              rates, run_config, uniform_gas_case, with_arrays)
from pipeline import sph1d as sph
from pipeline.config import GRADIENT_AVERAGE_CODE, GRADIENT_AVERAGES, ConfigError, Numerics, Region
from pipeline.oned.solver import run_case

#: the documented forms conserve momentum to round-off: a sum over N ~ 10^2..10^3 particles of pair
#: terms carries an error ~ sqrt(10 N) eps ~ 1e-14 relative to sum m|dv/dt| (test_conservation.py
#: gives the same argument); 1e-12 leaves two orders of margin
CONSERVED_TOL = 1e-12
#: 'own' must be clearly non-conservative: the imbalance of one pair across an h jump of a factor
#: 1.6-4 is of the order of its force itself, so sum m dv/dt / sum m|dv/dt| is of the order of
#: (pairs at the jumps) / (pairs under force): measured 0.45 on the contact state below (where
#: only the contact and the free ends carry net force) and 1.7e-2 on test1 at t = 0.25; 1e-6 is
#: eight orders of magnitude above round-off and four below the smaller of these
BROKEN_MIN = 1e-6


def _contact_case():
    """A contact of an ideal gas at equal pressure, density 1 | 0.25, equal-mass layout: ``h``
    jumps by 4x at x = 0.5 while ``P`` is continuous (a state test1 reaches once its shock has
    crossed the 0.8 interface)."""
    mats = (material("gas", "ideal", gamma=1.4),)
    regions = (Region(0.0, 0.5, "gas", rho=1.0, v=0.2, P=1.0),
               Region(0.5, 1.0, "gas", rho=0.25, v=0.2, P=1.0))
    return make_case("contact", mats, regions, spacing=0.01, mass=0.005)


def _perturbed_contact(config):
    """The contact state with smooth velocity and energy variations, so that every term of the
    rates is non-zero; ``h = eta m / rho`` keeps its 4x jump."""
    p = initial(config)
    x = np.asarray(p.x)
    v = np.asarray(p.v) + 0.05 * np.sin(7.0 * x)
    e = np.asarray(p.e) * (1.0 + 0.02 * np.cos(5.0 * x))
    return with_arrays(p, v=v, e=e)


def _reference_own(p, r_P, q_max):
    """numpy sums of the 'own' formulas (no dissipation): ``(dv, drho_scheme)``.

    ``G_ij(h) = dW_ij(h)/dx_i = -2 (x_i - x_j)/h^2 W(|x_i - x_j|, h)`` with the Gaussian of spec
    §1 truncated at ``q_max h``; pressures from the solver's EOS output (not under test here).
    """
    x, v, rho, h, m = (np.asarray(getattr(p, k), dtype=float) for k in ("x", "v", "rho", "h", "m"))
    dx = x[:, None] - x[None, :]
    hi = h[:, None]
    q = np.abs(dx) / hi
    w = np.where(q <= q_max, np.exp(-q * q) / (math.sqrt(math.pi) * hi), 0.0)
    g = -2.0 * dx / hi**2 * w  # G_ij(h_i): row i uses its own h
    pc = r_P / rho**2
    dv = -np.sum(m[None, :] * (pc[:, None] + pc[None, :]) * g, axis=1)
    drho = np.sum(m[None, :] * (v[:, None] - v[None, :]) * g, axis=1)
    scale_dv = np.sum(np.abs(m[None, :] * (pc[:, None] + pc[None, :]) * g), axis=1)
    scale_rho = np.sum(np.abs(m[None, :] * (v[:, None] - v[None, :]) * g), axis=1)
    return dv, drho, scale_dv, scale_rho


def test_codes_agree_with_the_numba_layer():
    assert GRADIENT_AVERAGES == ("mean", "hbar", "own")
    assert GRADIENT_AVERAGE_CODE == {"mean": sph.GRAD_MEAN, "hbar": sph.GRAD_HBAR, "own": sph.GRAD_OWN}


def test_own_matches_its_formula_and_breaks_momentum_where_h_jumps():
    case = _contact_case()
    cfg = {ga: run_config(case, scheme="traditional", gradient_average=ga, **NO_DISSIPATION)
           for ga in GRADIENT_AVERAGES}
    p = _perturbed_contact(cfg["own"])
    assert np.max(p.h) / np.min(p.h) > 3.9, "the state must have a smoothing-length jump"

    r = rates(cfg["own"], p)
    dv_ref, drho_ref, s_dv, s_rho = _reference_own(p, r["P"], cfg["own"].numerics.q_max)
    # same sums in another order: round-off ~ (pair count ~ 10) eps relative to each particle's
    # sum of |terms|; 1e-12 leaves a wide margin, a wrong h or sign gives O(1)
    assert np.all(np.abs(r["dv"] - dv_ref) <= 1e-12 * s_dv + 1e-300)
    assert np.all(np.abs(r["drho_scheme"] - drho_ref) <= 1e-12 * s_rho + 1e-300)
    # energy stays P_i/rho_i^2 drho_i|scheme (docs/equations.md, rates), whatever the gradient option
    assert np.allclose(r["de_scheme"], r["P"] / p.rho**2 * r["drho_scheme"], rtol=1e-14, atol=0.0)

    dJ, Jscale = momentum_balance(p, r)
    assert Jscale > 0
    assert dJ > BROKEN_MIN * Jscale, f"'own' should not conserve momentum: {dJ:.3e} / {Jscale:.3e}"
    for ga in ("mean", "hbar"):
        dJ, Jscale = momentum_balance(p, rates(cfg[ga], p))
        assert dJ <= CONSERVED_TOL * Jscale, f"{ga}: sum m dv/dt = {dJ:.3e} vs {Jscale:.3e}"


@pytest.fixture(scope="module")
def test1_shocked_state():
    """test1, equal spacing, traditional/mean at t = 0.25: the evolved h (docs/equations.md, kernel and smoothing length:
    dh/dt = -h/rho drho/dt) differs between shocked and unshocked particles, and the right shock
    has crossed the x = 0.8 interface. (Earlier, e.g. at t = 0.05, the impact at x = 0.6 is
    mirror-symmetric, its two shocks' momentum errors cancel exactly and 'own' still sums to
    round-off: measured 2.7e-15 relative.)"""
    cfg = run_config("test1", scheme="traditional", layout="equal-spacing", t_end=0.25, snapshots=2)
    ds = run_case(cfg, progress=False)
    assert ds.attrs["status"] == "ok"
    p = initial(cfg)
    p = with_arrays(p, **{k: ds[k].values[-1] for k in ("x", "v", "rho", "e", "h")})
    return p


def test_own_breaks_momentum_on_test1_after_the_shock(test1_shocked_state):
    p = test1_shocked_state
    assert np.max(p.h) / np.min(p.h) > 1.2  # shocked particles have a smaller h
    results = {}
    for ga in GRADIENT_AVERAGES:
        cfg = run_config("test1", scheme="traditional", layout="equal-spacing", gradient_average=ga)
        results[ga] = momentum_balance(p, rates(cfg, p))
    dJ, Jscale = results["own"]
    assert dJ > BROKEN_MIN * Jscale, results
    for ga in ("mean", "hbar"):
        dJ, Jscale = results[ga]
        assert dJ <= CONSERVED_TOL * Jscale, (ga, results[ga])


def test_own_equals_mean_where_h_is_the_same_everywhere():
    # uniform density and mass, so h = eta m / rho is the same number for every particle; the
    # positions, velocities and energies vary, so the rates are not trivially zero. With
    # h_i = h_j the two gradients are the same float, (g + g)/2 = g exactly, and the two code
    # paths do the same multiplications: the results agree to the last bit in practice; the
    # tolerance allows a few eps of the largest term should a compiler reorder a product
    case = uniform_gas_case(length=0.6, spacing=0.01, P=1.0)
    cfg = {ga: run_config(case, scheme="traditional", gradient_average=ga, alpha_e=0.5)
           for ga in ("mean", "own")}
    p = initial(cfg["own"])
    rng = np.random.default_rng(3)
    n = p.x.size
    x = np.asarray(p.x) + 0.1 * 0.01 * rng.uniform(-1.0, 1.0, n)
    v = 0.1 * rng.uniform(-1.0, 1.0, n)
    e = np.asarray(p.e) * (1.0 + 0.05 * rng.uniform(-1.0, 1.0, n))
    p = with_arrays(p, x=x, v=v, e=e)
    assert np.all(p.h == p.h[0])
    a, b = rates(cfg["mean"], p), rates(cfg["own"], p)
    for k in ("dv", "drho", "de", "dh", "drho_scheme", "de_scheme"):
        scale = np.max(np.abs(a[k]))
        assert scale > 0, k
        assert np.max(np.abs(a[k] - b[k])) <= 8 * EPS * scale, k


def test_whole_run_with_own_drifts_and_mean_does_not():
    # test1 equal mass: h jumps 4x at x = 0.8; until the shock gets there (t ~ 0.16) the
    # mirror-symmetric impact keeps 'own' at round-off, then it gains momentum (measured: 1.7e-11
    # at t = 0.1, 1.6e-4 at 0.15, 3.1e-3 at 0.25, 6.6e-3 at 0.4); mean stays at round-off
    # (~1e-15 relative over 2500 steps; 1e-12 is the margin of CONSERVED_TOL)
    out = {}
    for ga in ("mean", "own"):
        cfg = run_config("test1", scheme="traditional", layout="equal-mass", gradient_average=ga,
                         t_end=0.25, snapshots=2)
        ds = run_case(cfg, progress=False)
        assert ds.attrs["status"] == "ok"
        assert ds.attrs["gradient_average"] == ga
        J = ds["momentum"].values
        out[ga] = float(np.max(np.abs(J - J[0])) / abs(J[0]))
    assert out["mean"] < 1e-12, out
    assert out["own"] > 1e-5, out


def test_config_accepts_own_and_rejects_others():
    assert Numerics(scheme="traditional", gradient_average="own").gradient_average == "own"
    with pytest.raises(ConfigError) as err:
        Numerics(gradient_average="gather")
    msg = str(err.value)
    assert "\n" not in msg
    assert "gradient_average" in msg and "'gather'" in msg and "mean, hbar, own" in msg
    with pytest.raises(ConfigError) as err:
        Numerics.from_dict({"gradient_average": 2}, "numerics")
    assert "numerics.gradient_average" in str(err.value) and "mean, hbar, own" in str(err.value)


def test_cli_gradient_average(cli_env, tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "pipeline", "run", "test1", "--scheme", "traditional",
                               "--t-end", "0.001", "--snapshots", "2", *args],
                              env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=300)

    bad = tmp_path / "bad.nc"
    proc = run("--gradient-average", "gather", "--out", str(bad))
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "gradient_average" in lines[0] and "'gather'" in lines[0] and "mean, hbar, own" in lines[0]
    assert not bad.exists()

    good = tmp_path / "own.nc"
    proc = run("--gradient-average", "own", "--out", str(good))
    assert proc.returncode == 0, proc.stderr
    import xarray as xr
    with xr.open_dataset(good) as ds:
        assert ds.attrs["gradient_average"] == "own"
        assert '"gradient_average":"own"' in ds.attrs["config"]
