"""Artificial dissipation (docs/equations.md, artificial dissipation; paper eqs. 25-27 with the conduction sign made diffusive).

Pair quantities (docs/equations.md, artificial dissipation): ``xhat_ij = sign(x_i - x_j)``, ``F_ij = xhat_ij (G_ij(h_i) +
G_ij(h_j))/2 <= 0``, ``rhobar``, ``cbar`` the pair means, ``w_ij = v_ij xhat_ij`` (< 0:
approaching), ``vsig = cbar - beta_v w_ij / 2``.

- Two-particle systems: each term against its formula evaluated by hand for N = 2 (unequal
  masses, smoothing lengths, densities and sound speeds, so every average is exercised), with
  the signs the physics demands: viscosity decelerates an approaching pair and heats it,
  conduction runs from hot to cold, the mass flux lowers the density of the high-pressure
  particle; none of them acts where it should not (receding pairs, de for the mass flux).
- Groups: receding groups get no viscous dv and no heating; approaching groups lose kinetic
  energy exactly at the rate heating adds internal energy.
- Conduction alone spreads an energy step as a diffusion: for the uniform equal-spacing state
  the operator is a symmetric random walk on the lattice, so the variance of the step's
  derivative grows exactly as ``2 D t`` with ``D = sum_k a_k (k dx)^2`` (the lattice form of
  ``alpha_e c h / sqrt(pi)``, 1.2% away from it at h = 1.2 dx, q_max = 3); sum m e is constant,
  the maximum falls and the minimum rises (the operator has non-negative weights).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _physics_helpers import (initial, kernel_w, make_case, material, rates, run_config,
                              snapshot, with_arrays)
from pipeline.config import SCHEMES, Region

OFF = dict(alpha_p=0.0, alpha_v=0.0, beta_v=0.0, alpha_e=0.0)


def _G(xi, xj, h):
    """docs/equations.md, kernel and smoothing length: dW_ij/dx_i = -2 (x_i - x_j)/h^2 W (q_max = 3 does not truncate at these r)."""
    return -2.0 * (xi - xj) / h**2 * float(kernel_w(xi - xj, h, 3.0))


def _two_particles(scheme, mats, rho, m, x, v, e, **opts):
    """Two particles of materials 0 and 1 with the given state; h = eta m / rho."""
    rho = np.asarray(rho, float)
    regions = tuple(
        Region(0.01 * i, 0.01 * (i + 1), mat.name, rho=float(rho[i]), P=1.0 if mat.eos == "ideal" else None)
        for i, mat in enumerate((mats[0], mats[-1])))
    case = make_case("pair", mats, regions, spacing=0.01, t_end=0.01)
    config = run_config(case, scheme=scheme, layout="equal-spacing", **opts)
    p = initial(config)
    assert p.x.size == 2
    eta = config.numerics.eta
    m = np.asarray(m, float)
    return config, with_arrays(p, x=x, v=v, rho=rho, e=e, m=m, h=eta * m / rho)


def _baro_pair():
    return (material("A", "barotropic", rho0=1.0, Ma=1.0), material("B", "barotropic", rho0=0.25, Ma=2.0))


def _pair_geometry():
    # x_0 < x_1; rho = rho0 of each material (P = 0: no pressure force), h_1 = 2 h_0 (h = eta m/rho)
    x = np.array([0.005, 0.015])
    rho = np.array([1.0, 0.25])
    m = np.array([0.01, 0.005])
    return x, rho, m


def _rates_with(scheme, mats, state, opts_on, opts_off=OFF):
    x, rho, m, v, e = state
    c_on, p = _two_particles(scheme, mats, rho, m, x, v, e, **opts_on)
    c_off, _ = _two_particles(scheme, mats, rho, m, x, v, e, **opts_off)
    return p, rates(c_on, p), rates(c_off, p)


@pytest.mark.parametrize("beta_v", [0.0, 2.0])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_viscosity_and_heating_of_an_approaching_pair(scheme, beta_v):
    x, rho, m = _pair_geometry()
    v = np.array([0.4, -0.3])  # approaching: w_01 = (v_0 - v_1) sign(x_0 - x_1) = -0.7
    e = np.array([0.2, 0.1])
    alpha_v = 1.3
    p, on, off = _rates_with(scheme, _baro_pair(), (x, rho, m, v, e), dict(OFF, alpha_v=alpha_v, beta_v=beta_v))
    eta = 1.2
    h = eta * m / rho
    F = -(_G(x[0], x[1], h[0]) + _G(x[0], x[1], h[1])) / 2  # xhat_01 = -1
    assert F < 0
    rhobar, cbar = (rho[0] + rho[1]) / 2, (1.0 + 0.5) / 2  # c = 1/Ma (docs/equations.md, equations of state)
    w = -(v[0] - v[1])
    vsig = cbar - beta_v * w / 2
    dv0 = m[1] * alpha_v * vsig * (v[0] - v[1]) / rhobar * F  # eq. 26
    dv1 = m[0] * alpha_v * vsig * (v[1] - v[0]) / rhobar * F
    de0 = m[1] / rhobar * (-alpha_v * vsig * w**2 / 2) * F  # eq. 27, first term
    de1 = m[0] / rhobar * (-alpha_v * vsig * w**2 / 2) * F
    dv = on["dv"] - off["dv"]
    de = on["de"] - off["de"]
    assert np.allclose(dv, [dv0, dv1], rtol=1e-12, atol=0), (dv, [dv0, dv1])
    assert np.allclose(de, [de0, de1], rtol=1e-12, atol=0), (de, [de0, de1])
    # signs: the pair decelerates (left one slows, right one too), both heat up
    assert dv[0] < 0 < dv[1] and de[0] > 0 and de[1] > 0
    # kinetic energy lost = internal energy gained (pairwise, docs/equations.md, artificial dissipation)
    assert math.isclose(float(np.sum(m * v * dv)), -float(np.sum(m * de)), rel_tol=1e-12)
    # P = 0 (rho = rho0): no pressure force at all, and nothing but viscosity acts on v
    assert np.all(off["dv"] == 0.0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_no_viscosity_or_heating_for_a_receding_pair(scheme):
    x, rho, m = _pair_geometry()
    v = np.array([-0.4, 0.3])  # receding: w_01 = +0.7
    e = np.array([0.2, 0.1])
    p, on, off = _rates_with(scheme, _baro_pair(), (x, rho, m, v, e), dict(OFF, alpha_v=1.0, beta_v=2.0))
    assert np.array_equal(on["dv"], off["dv"]) and np.array_equal(on["de"], off["de"])


@pytest.mark.parametrize("scheme", SCHEMES)
def test_conduction_of_a_pair_runs_from_hot_to_cold(scheme):
    x, rho, m = _pair_geometry()
    v = np.array([-0.2, 0.1])  # receding: conduction acts on all pairs, viscosity would not
    e = np.array([2.0, 0.5])
    alpha_e = 0.7
    p, on, off = _rates_with(scheme, _baro_pair(), (x, rho, m, v, e), dict(OFF, alpha_e=alpha_e))
    h = 1.2 * m / rho
    F = -(_G(x[0], x[1], h[0]) + _G(x[0], x[1], h[1])) / 2
    rhobar, cbar = (rho[0] + rho[1]) / 2, 0.75
    de0 = m[1] / rhobar * alpha_e * cbar * (e[0] - e[1]) * F  # eq. 27, diffusive sign (docs/equations.md, artificial dissipation)
    de1 = m[0] / rhobar * alpha_e * cbar * (e[1] - e[0]) * F
    de = on["de"] - off["de"]
    assert np.allclose(de, [de0, de1], rtol=1e-12, atol=0), (de, [de0, de1])
    assert de[0] < 0 < de[1], "heat must flow from the hot particle to the cold one"
    assert abs(m[0] * de[0] + m[1] * de[1]) <= 1e-14 * abs(m[0] * de[0])
    assert np.array_equal(on["dv"], off["dv"]) and np.array_equal(on["drho"], off["drho"])


@pytest.mark.parametrize("flux", ["paper", "limited"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_mass_flux_lowers_density_where_pressure_is_high(scheme, flux):
    """Eq. 25 for a pair; the limited flux (docs/equations.md, the mass-flux limiter) clips the
    jump 5/3 to 0.3 min(rho c^2) = 0.3 gamma P_1 = 1/6 (the denser particle has the higher
    pressure: no sharpening)."""
    g = 5.0 / 3.0
    mats = (material("gas", "ideal", gamma=g),)
    x = np.array([0.005, 0.015])
    rho = np.array([1.0, 0.5])
    m = np.array([0.01, 0.01])  # h_1 = 2 h_0
    e = np.array([3.0, 1.0])  # P_0 = 2, P_1 = 1/3
    v = np.zeros(2)
    alpha_p = 0.3
    p, on, off = _rates_with(scheme, mats, (x, rho, m, v, e), dict(OFF, alpha_p=alpha_p, mass_flux=flux))
    P = (g - 1) * rho * e
    c = np.sqrt(g * P / rho)
    h = 1.2 * m / rho
    F = -(_G(x[0], x[1], h[0]) + _G(x[0], x[1], h[1])) / 2
    rhobar, cbar = rho.mean(), c.mean()
    dP = P[0] - P[1]
    if flux == "limited":
        dP = min(dP, 0.3 * min(rho * c * c))
        assert dP == pytest.approx(1.0 / 6.0, rel=1e-14)
    d0 = m[1] * alpha_p * dP / (rhobar * cbar) * F  # eq. 25
    d1 = -m[0] * alpha_p * dP / (rhobar * cbar) * F
    flux = on["drho"] - on["drho_scheme"]
    assert np.allclose(flux, [d0, d1], rtol=1e-12, atol=0), (flux, [d0, d1])
    assert flux[0] < 0 < flux[1]
    assert np.all(on["drho_scheme"] == 0.0), "v = 0: no compression"
    # the mass flux does not enter de/dt or dv/dt (docs/equations.md, artificial dissipation)
    assert np.array_equal(on["de"], off["de"]) and np.array_equal(on["dv"], off["dv"])
    assert np.array_equal(on["drho_scheme"], off["drho_scheme"])


# ----------------------------------------------------------------------------------------------
# Groups of particles
# ----------------------------------------------------------------------------------------------


def _groups(scheme, u, **opts):
    """40 particles of a barotropic fluid at rho = rho0 (P = 0, c = 1), left half at v = u, right -u."""
    mats = (material("fluid", "barotropic", rho0=1.0, Ma=1.0),)
    regions = (Region(0.0, 0.2, "fluid", rho=1.0, v=u), Region(0.2, 0.4, "fluid", rho=1.0, v=-u))
    case = make_case("groups", mats, regions, spacing=0.01, t_end=0.01)
    config = run_config(case, scheme=scheme, layout="equal-spacing", **opts)
    return config, initial(config)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_viscosity_acts_only_between_approaching_groups(scheme):
    visc = dict(OFF, alpha_v=1.0, beta_v=2.0)
    # receding groups: nothing at all (u = 0.3: across the gap w = 0.6, so cbar - beta w/2 =
    # 0.4 != 0 and a viscosity acting on receding pairs would show)
    c_on, p = _groups(scheme, -0.3, **visc)
    c_off, _ = _groups(scheme, -0.3, **OFF)
    on, off = rates(c_on, p), rates(c_off, p)
    assert np.all(on["dv"] == off["dv"]) and np.all(on["de"] == off["de"])
    assert np.all(off["dv"] == 0.0), "P = 0 everywhere: no pressure force"

    # approaching groups
    c_on, p = _groups(scheme, 0.3, **visc)
    c_off, _ = _groups(scheme, 0.3, **OFF)
    on, off = rates(c_on, p), rates(c_off, p)
    dv, de = on["dv"] - off["dv"], on["de"] - off["de"]
    m, v = np.asarray(p.m), np.asarray(p.v)
    left = np.asarray(p.x) < 0.2
    assert np.all(dv[left] <= 0) and np.all(dv[~left] >= 0), "both groups decelerate"
    assert np.min(dv[left]) < 0 and np.max(dv[~left]) > 0
    assert np.all(de >= 0) and np.max(de) > 0, "viscous heating is non-negative"
    kin = math.fsum(m * v * dv)
    assert kin < 0, "viscosity dissipates kinetic energy"
    assert abs(kin + math.fsum(m * de)) <= 1e-12 * abs(kin), "heating = kinetic energy lost"
    assert abs(math.fsum(m * dv)) <= 1e-12 * math.fsum(np.abs(m * dv))
    # only pairs across the collision front interact: particles far from it feel nothing
    far = np.abs(np.asarray(p.x) - 0.2) > 3.0 * float(np.max(p.h)) + 0.01
    assert np.all(dv[far] == 0.0) and np.all(de[far] == 0.0)


# ----------------------------------------------------------------------------------------------
# Conduction alone: a diffusing energy step
# ----------------------------------------------------------------------------------------------


def _lattice_diffusivity(dx, h, c, alpha_e, q_max):
    """``D = (1/2) sum_{k != 0} a_k (k dx)^2`` for the rates ``a_k = dx alpha_e c |W'(k dx)|``."""
    k = np.arange(1, int(q_max * h / dx) + 2)
    r = k * dx
    a = dx * alpha_e * c * 2.0 * r / h**2 * kernel_w(r, h, q_max)
    return float(np.sum(a * r**2))


@pytest.mark.parametrize("scheme", SCHEMES)
def test_conduction_spreads_an_energy_step_and_keeps_the_total(scheme):
    from pipeline.oned.solver import run_case

    dx, L, alpha_e, Ma = 0.0025, 0.2, 1.0, 1.0
    mats = (material("fluid", "barotropic", rho0=1.0, Ma=Ma),)
    case = make_case("step", mats, (Region(0.0, L, "fluid", rho=1.0),), spacing=dx, t_end=0.2)
    config = run_config(case, scheme=scheme, layout="equal-spacing", snapshots=9,
                        **dict(OFF, alpha_e=alpha_e))
    p0 = initial(config)
    e_init = np.where(np.asarray(p0.x) < L / 2, 1.0, 0.0)
    ds = run_case(config, particles=with_arrays(p0, e=e_init), progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs.get("failure")

    m = ds["m"].values
    h = config.numerics.eta * dx
    D = _lattice_diffusivity(dx, h, 1.0 / Ma, alpha_e, config.numerics.q_max)
    assert abs(D / (alpha_e * h / math.sqrt(math.pi) / Ma) - 1) < 0.02  # continuum limit
    total0 = math.fsum(m * snapshot(ds, 0, "e"))
    emax, emin, sig = [], [], []
    checked = 0
    for k in range(ds.sizes["time"]):
        x, e = snapshot(ds, k, "x"), snapshot(ds, k, "e")
        # barotropic at rho = rho0: P = 0, nothing moves, so only conduction acts
        assert np.max(np.abs(snapshot(ds, k, "v"))) == 0.0
        assert np.array_equal(x, snapshot(ds, 0, "x"))
        assert abs(math.fsum(m * e) - total0) <= 1e-12 * total0, "sum m e must stay constant"
        emax.append(float(e.max()))
        emin.append(float(e.min()))
        w = e[:-1] - e[1:]  # the step's derivative, at the midpoints
        xm = 0.5 * (x[:-1] + x[1:])
        mean = np.sum(w * xm) / np.sum(w)
        sig.append(math.sqrt(np.sum(w * (xm - mean) ** 2) / np.sum(w)))
        t = float(ds["time"].values[k])
        if t > 0 and L / 2 >= 5.0 * math.sqrt(2 * D * t):
            # random walk on the lattice: variance 2 D t exactly (for any one-step integrator,
            # since the walk's generator has zero mean), as long as the free ends (whose
            # missing neighbours break the lattice) lie beyond 5 sigma: the Gaussian tail there
            # carries < 1e-5 of the variance, so 1e-4 is the bound
            assert abs(sig[-1] ** 2 / (2 * D * t) - 1) < 1e-4, (t, sig[-1] ** 2, 2 * D * t)
            checked += 1
        assert abs(mean - L / 2) < 1e-3 * dx, "the step spreads symmetrically"
    assert checked >= 3
    assert np.all(np.diff(sig) > 0), "the step's width grows"
    tol = 1e-14
    assert np.all(np.diff(emax) <= tol) and np.all(np.diff(emin) >= -tol), "max principle"
    assert emax[-1] < 1.0 - 1e-6 and emin[-1] > 1e-6, "e_max decreases, e_min increases"


@pytest.mark.parametrize("beta_v", [0.0, 2.0])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_signal_velocity_is_the_largest_over_the_neighbours(scheme, beta_v):
    """``vsig_i = max(c_i, max_j vsig_ij)``, ``vsig_ij = cbar - beta_v min(w_ij, 0)/2`` over the
    partners within either particle's support (the viscosity's signal velocity of
    docs/equations.md, kept per particle for a CFL step), on a perturbed
    three-material state with approaching and receding pairs. The reference is a brute-force
    numpy loop over all pairs; the pair list's support test uses ``r/h`` where numpy uses the
    same ``r * (1/h)`` form, so both see the same partners. The values are maxima of the same
    float expressions, hence equal to round-off: 1e-14 relative (a few ulps of ``cbar``)."""
    from _physics_helpers import multi_material_case, perturbed

    config = run_config(multi_material_case(), scheme=scheme, layout="equal-spacing",
                        alpha_v=1.0, beta_v=beta_v)
    p = perturbed(initial(config), config.numerics.eta, v_amp=0.3)
    r = rates(config, p)
    x, v, c, h = p.x, p.v, r["c"], r["h"]
    q_max = config.numerics.q_max
    want = np.array(c)
    approaching = 0
    for i in range(x.size):
        for j in range(i + 1, x.size):
            d = x[j] - x[i]
            if d * (1.0 / h[i]) <= q_max or d * (1.0 / h[j]) <= q_max:
                w = -(v[i] - v[j])  # v_ij xhat_ij with xhat_ij = -1 (x_i < x_j)
                vs = 0.5 * (c[i] + c[j]) - 0.5 * beta_v * min(w, 0.0)
                approaching += w < 0.0
                want[i] = max(want[i], vs)
                want[j] = max(want[j], vs)
    assert approaching > 10  # the state exercises the beta_v term
    if beta_v > 0.0:
        assert np.any(want > c * (1.0 + 1e-3))  # and vsig differs from c somewhere
    np.testing.assert_allclose(r["vsig"], want, rtol=1e-14, atol=0.0)
