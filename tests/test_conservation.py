"""Conservation of momentum and energy (docs/equations.md: rates,
artificial dissipation, time step and integrators, metrics).

What is asserted, and why it must hold:

- Semi-discrete rates (``evaluate_rates``), every scheme, every paper case and layout, all
  dissipation on, initial and perturbed state:
  ``sum_i m_i dv_i/dt = 0`` (pair forces are antisymmetric: ``G_ij(h) = -G_ji(h)`` at one ``h``,
  and ``F_ij`` is symmetric) and ``sum_i m_i (v_i dv_i/dt + de_i/dt) = 0`` (the energy equation
  pairs ``P_i/rho_i^2`` with the same ``drho_i/dt|scheme`` the momentum equation is the
  Euler-Lagrange partner of; viscosity and heating cancel pairwise, conduction is
  antisymmetric, the mass flux does not enter ``de/dt``).
- Over a whole run of an unequal-mass three-EOS case, ``J(t)`` stays constant to round-off.
- ``kdk`` is second order: the energy drift of a smooth sound wave falls as ``dt^2``.
- ``paper`` integrator (eqs. 28-31 as printed): ``v^{k+1} = v^k + dt a^k`` and
  ``e^{k+1} = e^k + dt de^k``, so with the semi-discrete balance one step raises the energy by
  exactly ``dt^2/2 sum_i m_i (a_i^k)^2`` (first order over a run, as the paper's §3.3 says).
- Variational consistency (m and n schemes): with ``rho`` the self-consistent density estimate
  and ``h = eta m/rho``, ``drho/dt|scheme`` is the time derivative of that estimate and
  ``m_k dv_k/dt = -dU/dx_k`` for ``U = sum_j m_j u_j(rho_j(x))`` on fixed isentropes (paper
  eqs. 10-17 with the corrections of docs/equations.md). Checked by finite differences of an independent
  numpy implementation of the *density estimates* only.

Round-off tolerances: a sum over N ~ 10^3 particles of rates that are themselves sums of ~10
pair terms carries an error of order sqrt(10 N) eps times a pair term; relative to the sum of
absolute values (which the free ends, jumps and perturbations make comparable to N pair terms)
this is < 1e-14, so ``1e-12`` leaves two orders of margin while any wrong index or h (the
paper's misprints) gives O(1e-3 .. 1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _physics_helpers import (ALL_DISSIPATION, EPS, LAYOUTS, NO_DISSIPATION, PAPER_CASES,
                              energy_balance, energy_drift, ideal_potential, initial,
                              momentum_balance, multi_material_case, perturbed, rates,
                              run_config, self_consistent_density, snapshot, total_energy,
                              uniform_gas_case, with_arrays)
from pipeline.config import SCHEMES, Region
from _physics_helpers import make_case, material

RATE_TOL = 1e-12

# every scheme, and the traditional scheme's alternative averaged gradient G_ij((h_i+h_j)/2)
SCHEME_VARIANTS = [dict(scheme=s) for s in SCHEMES] + [dict(scheme="traditional", gradient_average="hbar")]
CASE_VARIANTS = [(c, {}) for c in PAPER_CASES] + [("test1", dict(mach_ratio=0.5))]


def _vid(d):
    return "-".join(f"{v}" for v in d.values())


@pytest.mark.parametrize("state", ["initial", "perturbed"])
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("case,case_opts", CASE_VARIANTS, ids=[c + _vid(o) for c, o in CASE_VARIANTS])
@pytest.mark.parametrize("variant", SCHEME_VARIANTS, ids=_vid)
def test_semi_discrete_rates_conserve_momentum_and_energy(variant, case, case_opts, layout, state):
    config = run_config(case, layout=layout, **case_opts, **variant, **ALL_DISSIPATION)
    p = initial(config)
    if state == "perturbed":
        p = perturbed(p, config.numerics.eta, seed=7)
    before = {k: np.array(getattr(p, k)) for k in ("x", "v", "rho", "e", "h", "m")}
    r = rates(config, p)
    for k, a in before.items():  # evaluate_rates is pure (solver_api.md)
        assert np.array_equal(a, getattr(p, k)), f"evaluate_rates modified particles.{k}"
    for k in ("drho", "dv", "de", "dh", "drho_scheme", "de_scheme", "P", "c", "omega"):
        assert r[k].shape == p.x.shape and np.all(np.isfinite(r[k])), k

    dJ, Jscale = momentum_balance(p, r)
    dE, Escale = energy_balance(p, r)
    assert Jscale > 0, "the state must have non-trivial forces"
    if state == "perturbed" or case != "test2":
        # test2's initial state has v = 0 and equal e on both sides (P/rho is 1 on both), so
        # every energy rate vanishes exactly there; all other states exercise every term
        assert Escale > 0, "the state must have non-trivial energy rates"
    assert dJ <= RATE_TOL * Jscale, f"sum m dv/dt = {dJ:.3e} vs sum m|dv/dt| = {Jscale:.3e}"
    assert dE <= RATE_TOL * Escale, f"dE/dt = {dE:.3e} vs scale {Escale:.3e}"

    # the energy equation uses the non-dissipative part of drho/dt (docs/equations.md, rates)
    de_rev = r["P"] / p.rho**2 * r["drho_scheme"]
    assert np.allclose(r["de_scheme"], de_rev, rtol=1e-13, atol=1e-13 * np.max(np.abs(de_rev)) + 1e-300)
    if variant["scheme"] != "traditional":
        assert np.all(r["dh"] == 0.0), "h is not a state variable of the variational schemes"
    else:
        # dh/dt = -h/(n rho) drho/dt, n = 1 (docs/equations.md, rates); either drho (total or scheme part) pairs
        # with it, so accept the one the solver uses but require one of them exactly
        cand = [-p.h / p.rho * r["drho"], -p.h / p.rho * r["drho_scheme"]]
        scale = max(np.max(np.abs(c)) for c in cand) + 1e-300
        assert any(np.max(np.abs(r["dh"] - c)) <= 1e-13 * scale for c in cand)
        assert np.all(r["omega"] == 1.0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_momentum_conserved_over_a_multi_material_run(scheme):
    """Three EOS kinds, unequal masses, all dissipation on: |J(t) - J(0)| / max sum m|v| < 1e-12.

    Each step changes J by dt/2 sum m (a^k + a^{k+1}) = round-off; ~500 steps of N = 80
    particles accumulate ~ sqrt(500 * 80) eps ~ 2e-14, 50 times below the 1e-12 bound.
    """
    from pipeline.oned.solver import run_case

    case = multi_material_case(t_end=0.05)
    config = run_config(case, scheme=scheme, layout="equal-spacing", **ALL_DISSIPATION)
    ds = run_case(config, progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs.get("failure")
    m = ds["m"].values
    assert len(np.unique(m)) == 3, "equal spacing over three densities gives three masses"
    assert len(np.unique(ds["material"].values)) == 3

    t = ds["diag_time"].values
    J = ds["momentum"].values
    dt = config.numerics.dt
    assert t[0] == 0.0 and math.isclose(t[-1], config.t_end, rel_tol=1e-12)
    assert np.max(np.diff(t)) <= 10 * dt * (1 + 1e-9), "diagnostics at least every 10 steps"
    # the diagnostics are the totals of the state at those times (first and last snapshot)
    for k, i in ((0, 0), (-1, -1)):
        v, e = snapshot(ds, k, "v"), snapshot(ds, k, "e")
        assert math.isclose(J[i], math.fsum(m * v), rel_tol=1e-13, abs_tol=1e-15)
        E = ds["total_energy"].values[i]
        assert math.isclose(E, total_energy(m, v, e), rel_tol=1e-13)
        assert math.isclose(E, ds["kinetic_energy"].values[i] + ds["internal_energy"].values[i], rel_tol=1e-13)
    scale = max(math.fsum(m * np.abs(snapshot(ds, k, "v"))) for k in range(ds.sizes["time"]))
    if "abs_momentum" in ds:
        scale = max(scale, float(np.max(ds["abs_momentum"].values)))
    drift = float(np.max(np.abs(J - J[0]))) / scale
    assert drift < 1e-12, f"momentum drift {drift:.3e}"
    # the state did evolve (the test would be empty otherwise)
    assert np.max(np.abs(snapshot(ds, -1, "v") - snapshot(ds, 0, "v"))) > 1e-2


def _sound_wave(config, amplitude=0.01, wavelength=0.25):
    """Right-moving linear sound wave in a uniform ideal gas, as a displacement of the lattice:
    x = X + (A/k) cos kX, rho = rho0 / (1 - A sin kX), v = c0 A sin kX, e on the isentrope."""
    p = initial(config)
    gas = config.case.materials[0]
    g = gas.param("gamma")
    rho0 = config.case.regions[0].rho
    P0 = config.case.regions[0].P
    c0 = math.sqrt(g * P0 / rho0)
    e0 = P0 / ((g - 1) * rho0)
    X = np.asarray(p.x)
    k = 2 * math.pi / wavelength
    s = np.sin(k * X)
    x = X + amplitude / k * np.cos(k * X)
    rho = rho0 / (1 - amplitude * s)
    return with_arrays(p, x=x, rho=rho, v=c0 * amplitude * s, e=e0 * (rho / rho0) ** (g - 1),
                       h=config.numerics.eta * np.asarray(p.m) / rho)


DTS = [4e-4, 2e-4, 1e-4]


def _sound_wave_drifts(scheme, integrator, dissipation):
    from pipeline.oned.solver import run_case

    case = uniform_gas_case(length=1.0, spacing=0.01, rho=1.0, P=1.0, t_end=0.1)
    drifts, series = [], []
    for dt0 in DTS:
        config = run_config(case, scheme=scheme, layout="equal-spacing", integrator=integrator,
                            dt0=dt0, snapshots=2, diag_every=5, **dissipation)
        ds = run_case(config, particles=_sound_wave(config), progress=False)
        assert ds.attrs["status"] == "ok", ds.attrs.get("failure")
        drifts.append(energy_drift(ds))
        series.append(np.asarray(ds["total_energy"].values))
    slope = np.polyfit(np.log(DTS), np.log(drifts), 1)[0]
    return drifts, slope, series


@pytest.mark.parametrize("dissipation", [NO_DISSIPATION, ALL_DISSIPATION], ids=["bare", "dissipative"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_kdk_energy_drift_falls_as_dt_squared(scheme, dissipation):
    """Smooth problem (sound wave of amplitude 1e-2, free ends 0.5 from the wave's centre):
    energy drift over t = 0.1 at dt = 4e-4, 2e-4, 1e-4; log-log slope 2 +- 0.25.

    Tolerance: a second-order method in its asymptotic range gives slope 2 up to O(dt omega)
    with omega ~ c/h ~ 100, i.e. a few percent at the largest dt; a first-order integrator
    (the printed scheme, below) gives 1. The drift must also stand far above the round-off
    floor (~ sqrt(steps) eps ~ 1e-14), or the slope would measure noise. With dissipation on,
    the viscosity switch (approaching pairs only) makes the rates only Lipschitz at w_ij = 0;
    each switching event costs O(dt^2) locally, a fixed number of events, so still O(dt^2).
    """
    drifts, slope, _ = _sound_wave_drifts(scheme, "kdk", dissipation)
    assert drifts[-1] > 1e-11, f"drift {drifts} at the round-off floor: the test measures nothing"
    assert 1.75 < slope < 2.25, f"energy drift {drifts} at dt {DTS}: slope {slope:.3f}, expected 2"


@pytest.mark.parametrize("scheme", SCHEMES)
def test_paper_integrator_energy_grows_linearly_in_dt(scheme):
    """The printed scheme (eqs. 28-31) raises E by dt^2/2 sum m a^2 > 0 every step (see the
    one-step test below), so E(t) increases monotonically and E(T) - E(0) = dt/2 int sum m a^2
    is first order: slope 1 +- 0.2 (the paper's §3.3 attributes its 1e-7 energy error to this)."""
    drifts, slope, series = _sound_wave_drifts(scheme, "paper", ALL_DISSIPATION)
    assert 0.8 < slope < 1.2, f"energy drift {drifts} at dt {DTS}: slope {slope:.3f}, expected 1"
    for E in series:
        assert np.all(np.diff(E) >= -1e-14 * np.abs(E).max()), "E must increase monotonically"


@pytest.mark.parametrize("case,layout", [("test1", "equal-spacing"), ("test2", "equal-mass"),
                                         ("test3", "equal-spacing")])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_paper_integrator_one_step_energy_increment(scheme, case, layout):
    """Eqs. (28)-(31) as printed: E^{k+1} - E^k = dt sum m (v a + de) + dt^2/2 sum m a^2, and
    the first sum vanishes (semi-discrete conservation), so one step from the initial state
    raises E by dt^2/2 sum m a^2 exactly. Tolerance 1e-6 relative: round-off in E is ~1e-16 E,
    at least 1e-9 of the increment in these states (impact or contact accelerations)."""
    from pipeline.oned.solver import run_case

    dt0 = 1e-4
    config = run_config(case, scheme=scheme, layout=layout, integrator="paper", dt0=dt0,
                        t_end=dt0, snapshots=2, **ALL_DISSIPATION)
    p0 = initial(config)
    a0 = rates(config, p0)["dv"]
    ds = run_case(config, progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs.get("failure")
    assert ds.sizes["time"] == 2 and math.isclose(float(ds["time"].values[-1]), dt0, rel_tol=1e-12)
    m = ds["m"].values
    E0 = total_energy(m, snapshot(ds, 0, "v"), snapshot(ds, 0, "e"))
    E1 = total_energy(m, snapshot(ds, 1, "v"), snapshot(ds, 1, "e"))
    want = 0.5 * dt0**2 * math.fsum(np.asarray(p0.m) * a0**2)
    assert want > 1e3 * EPS * abs(E0)
    assert abs((E1 - E0) - want) <= 1e-6 * want, (E1 - E0, want)


# ----------------------------------------------------------------------------------------------
# Variational consistency by finite differences (m and n schemes)
# ----------------------------------------------------------------------------------------------


def _variational_state(scheme, seed=3):
    """Two ideal-gas layers at equal spacing (unequal masses), positions jittered, densities the
    *self-consistent* estimate of the scheme, each particle on its own isentrope P = K rho^g."""
    g = 5.0 / 3.0
    mats = (material("gas", "ideal", gamma=g),)
    regions = (Region(0.0, 0.5, "gas", rho=1.0, P=1.0), Region(0.5, 1.0, "gas", rho=0.25, P=0.1))
    case = make_case("layers", mats, regions, spacing=0.025, t_end=0.01)
    config = run_config(case, scheme=scheme, layout="equal-spacing", **NO_DISSIPATION)
    p = initial(config)
    rng = np.random.default_rng(seed)
    n = p.x.size
    x = np.asarray(p.x) + 0.15 * 0.025 * rng.uniform(-1, 1, n)
    m = np.asarray(p.m)
    eta, q_max = config.numerics.eta, config.numerics.q_max
    rho = self_consistent_density(scheme, x, m, eta, q_max, np.asarray(p.rho))
    K = np.where(np.asarray(p.x) < 0.5, 1.0, 0.1 / 0.25**g) * (1 + 0.05 * rng.uniform(-1, 1, n))
    e = K * rho ** (g - 1) / (g - 1)
    v = 0.3 * rng.uniform(-1, 1, n)
    state = with_arrays(p, x=x, rho=rho, e=e, v=v, h=eta * m / rho)
    return config, state, K, g


@pytest.mark.parametrize("scheme", ["m", "n"])
def test_variational_schemes_are_the_euler_lagrange_equations(scheme):
    config, p, K, g = _variational_state(scheme)
    eta, q_max = config.numerics.eta, config.numerics.q_max
    x, m, rho, v = (np.asarray(a) for a in (p.x, p.m, p.rho, p.v))
    r = rates(config, p)

    # Omega_i = 1 + (h_i/rho_i) dS_i/dh (docs/equations.md, density estimates and the Omega terms table) = the Newton derivative at the solution
    from _physics_helpers import kernel_dwdh

    h = eta * m / rho
    dWdh = kernel_dwdh(x[:, None] - x[None, :], h[:, None], q_max)
    dS = dWdh @ m if scheme == "m" else m * dWdh.sum(axis=1)
    assert np.allclose(r["omega"], 1 + h / rho * dS, rtol=1e-12, atol=0)

    # drho/dt|scheme = d/d(eps) rho(x + eps v): the time derivative of the estimate (eq. 7-8)
    eps = 1e-6 * 0.025 / np.max(np.abs(v))
    rp = self_consistent_density(scheme, x + eps * v, m, eta, q_max, rho)
    rm = self_consistent_density(scheme, x - eps * v, m, eta, q_max, rho)
    drho_fd = (rp - rm) / (2 * eps)
    # FD error: round-off eps64/(1e-6 relative step) ~ 1e-10, truncation (1e-6)^2 -> 1e-6 bound
    assert np.max(np.abs(r["drho_scheme"] - drho_fd)) <= 1e-6 * np.max(np.abs(drho_fd))
    assert np.array_equal(r["drho"], r["drho_scheme"]), "alpha_p = 0: no mass flux"

    # m_k dv_k/dt = -dU/dx_k (eq. 12), U on fixed isentropes: the Lagrangian's potential
    d = 1e-5 * 0.025
    force = np.empty_like(x)
    for k in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[k] += d
        xm[k] -= d
        Up, _ = ideal_potential(scheme, xp, m, K, g, eta, q_max, rho)
        Um, _ = ideal_potential(scheme, xm, m, K, g, eta, q_max, rho)
        force[k] = -(Up - Um) / (2 * d)
    acc_fd = force / m
    # FD error: round-off ~ eps U / d ~ 1e-9 of the largest force, truncation (d/h)^2 ~ 1e-10
    assert np.max(np.abs(r["dv"] - acc_fd)) <= 1e-6 * np.max(np.abs(acc_fd)), (
        np.max(np.abs(r["dv"] - acc_fd)), np.max(np.abs(acc_fd)))
