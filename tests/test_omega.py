"""Omega (the grad-h term) of each scheme, from the scheme's own density estimate (docs/equations.md, density estimates and the Omega terms).

Derivation (n = 1). Each variational scheme defines its density implicitly by its estimate
``rho_i = est_i(x, h_i)`` with ``h_i = eta m_i / rho_i``, so ``dh_i/drho_i = -h_i/(n rho_i)``.
Differentiating ``rho_i = est_i(x, h_i(rho_i))`` in time,

    drho_i/dt = sum_j (d est_i/d x_j) dx_j/dt + (d est_i/d h_i)(dh_i/drho_i) drho_i/dt,

hence ``Omega_i drho_i/dt = sum_j m_j v_ij G_ij(h_i)`` (for m) with

    Omega_i = 1 - (dh_i/drho_i) d est_i/d h_i = 1 + h_i/(n rho_i) d est_i/d h_i.

``est_i`` depends on ``h_i`` only (not on the other ``h_j``), so perturbing all ``h`` at once by
a factor ``1 +- eps`` gives every ``d est_i/d h_i`` by a central difference. For the v-scheme
the estimate is ``rho_i sum_j V_j W_ij(h_i)`` with the prefactor ``rho_i`` and the volumes
``V_j`` held at their given values (docs/equations.md: ``Omega = 1 + h/n sum_j V_j dW/dh``); for
traditional ``Omega = 1``.

Two tests check the production pair loop (``evaluate_rates``) rather than the reference
function: its Omega agrees with :func:`pipeline.sph1d.omega`; and on a self-consistent state
(``rho = est``) its ``drho/dt|scheme`` equals the finite-difference time derivative of the
self-consistent density along the particle motion (m and n: their ``V_j``-free estimates are
fixed points of the particle positions alone).
"""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.cases import make_run
from pipeline.config import SCHEME_CODE, SCHEMES, material_table, Material
from pipeline.oned.solver import Particles, evaluate_rates
from pipeline import sph1d as sph
from pipeline.sph1d import density_estimate, omega

# q_max = 6 makes the truncation jump (W(6h) ~ exp(-36)) far below the finite-difference
# resolution, so that moving particles or changing h never crosses a visible discontinuity.
Q_MAX = 6.0
ETA = 1.2


def _state(n=40, seed=3):
    """Irregular particles: spacings and masses vary by a factor ~3, smooth velocity field."""
    rng = np.random.default_rng(seed)
    dx = rng.uniform(0.5, 1.5, n) * 0.01
    x = np.cumsum(dx)
    m = rng.uniform(0.5, 1.5, n) * 0.01
    rho = m / dx * rng.uniform(0.9, 1.1, n)
    v = np.sin(2 * np.pi * x / x[-1]) + 0.3 * rng.standard_normal(n)
    return x, m, rho, v


def test_scheme_codes_match_config():
    assert (sph.SCHEME_M, sph.SCHEME_N, sph.SCHEME_V, sph.SCHEME_TRADITIONAL) == tuple(
        SCHEME_CODE[s] for s in ("m", "n", "v", "traditional"))
    assert set(SCHEMES) == {"m", "n", "v", "traditional"}


@pytest.mark.parametrize("scheme", ["m", "n", "v"])
def test_omega_is_one_plus_h_over_rho_destimate_dh(scheme):
    x, m, rho, _ = _state()
    rng = np.random.default_rng(7)
    h = ETA * m / rho * rng.uniform(0.8, 1.25, x.size)  # h need not be eta m/rho here
    code = SCHEME_CODE[scheme]
    eps = 1e-5
    est_p = density_estimate(code, x, m, rho, h * (1 + eps), Q_MAX)
    est_m = density_estimate(code, x, m, rho, h * (1 - eps), Q_MAX)
    dest_dh = (est_p - est_m) / (2 * eps * h)
    expected = 1.0 + h / rho * dest_dh
    got = omega(code, x, m, rho, h, Q_MAX)
    # central difference in h: relative truncation error ~ eps^2 = 1e-10 of h d est/dh (which is
    # O(rho)); round-off ~ 1e-16/eps = 1e-11. Omega - 1 is O(0.1-1) here, so 1e-8 is tight.
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8)
    assert np.max(np.abs(got - 1.0)) > 1e-2  # the test would see a missing Omega term


def test_omega_traditional_is_one():
    x, m, rho, _ = _state()
    assert np.all(omega(SCHEME_CODE["traditional"], x, m, rho, ETA * m / rho, Q_MAX) == 1.0)


def _particles(x, m, rho, v):
    gas = Material("gas", "ideal", (("gamma", 5.0 / 3.0),))
    kinds, par = material_table([gas])
    n = x.size
    return Particles(x=x.copy(), v=v.copy(), rho=rho.copy(), e=np.ones(n), h=ETA * m / rho,
                     m=m.copy(), material=np.zeros(n, dtype=np.int64), mat_kind=kinds, mat_par=par,
                     material_names=("gas",))


def _config(scheme, q_max=Q_MAX):
    return make_run("test2", scheme=scheme, q_max=q_max, eta=ETA, alpha_p=0.0, alpha_v=0.0,
                    alpha_e=0.0)


@pytest.mark.parametrize("scheme", ["m", "n", "v"])
def test_pair_loop_omega_matches_reference(scheme):
    """The production pair loop (symmetric pass, j > i, both supports) against the brute force."""
    x, m, rho, v = _state()
    for q_max in (3.0, Q_MAX):  # 3: pairs seen through only one particle's support matter
        rates = evaluate_rates(_config(scheme, q_max), _particles(x, m, rho, v))
        ref = omega(SCHEME_CODE[scheme], x, m, rho, ETA * m / rho, q_max)
        np.testing.assert_allclose(rates["omega"], ref, rtol=1e-13, atol=0)


def _self_consistent_rho(code, x, m, rho0):
    """Solve rho_i = est_i(x, eta m_i / rho_i) for every particle (Newton with Omega)."""
    rho = rho0.copy()
    for _ in range(60):
        h = ETA * m / rho
        f = rho - density_estimate(code, x, m, rho, h, Q_MAX)
        rho = rho - f / omega(code, x, m, rho, h, Q_MAX)  # d f/d rho = Omega
        if np.max(np.abs(f / rho)) < 1e-15:
            break
    return rho


@pytest.mark.parametrize("scheme", ["m", "n"])
def test_drho_dt_is_time_derivative_of_self_consistent_estimate(scheme):
    code = SCHEME_CODE[scheme]
    x, m, rho0, v = _state()
    rho = _self_consistent_rho(code, x, m, rho0)
    h = ETA * m / rho
    assert np.max(np.abs(density_estimate(code, x, m, rho, h, Q_MAX) / rho - 1)) < 1e-13
    rates = evaluate_rates(_config(scheme), _particles(x, m, rho, v))
    dt = 1e-6 * 0.005 / np.max(np.abs(v))  # moves each particle by < 1e-6 of a spacing
    rho_p = _self_consistent_rho(code, x + dt * v, m, rho)
    rho_m = _self_consistent_rho(code, x - dt * v, m, rho)
    fd = (rho_p - rho_m) / (2 * dt)
    scale = np.max(np.abs(fd))
    # central difference: O(dt^2) truncation ~ 1e-12 relative; round-off of rho (1e-16 relative,
    # converged to 1e-15) over 2 dt gives ~ 1e-15 rho / dt ~ 1e-7 of scale here
    np.testing.assert_allclose(rates["drho_scheme"], fd, rtol=0, atol=1e-6 * scale)
    # without the 1/Omega factor the rate would be off by |1 - Omega| (several per cent here)
    assert np.max(np.abs(rates["drho_scheme"] * rates["omega"] - fd)) > 1e-3 * scale
