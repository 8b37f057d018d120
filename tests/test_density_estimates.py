"""Kernel, density estimates, Omega and smoothing lengths (docs/equations.md:
kernel and smoothing length; density estimates and the Omega terms; cases, layouts and particle counts).

The number-density estimate ``rho_i = m_i sum_j W_ij(h_i)`` (n-scheme) sees only the particle
*arrangement*: on an equal-spacing lattice with ``h = eta dx`` everywhere it returns every
particle's own density times the lattice sum ``S = dx sum_k W(k dx, eta dx)``, jump or no jump.
``S - 1 = -1.3e-5`` for eta = 1.2, q_max = 3 (Gaussian truncated at 3h: erf(3) - 1 = -2.2e-5,
plus the lattice correction), which is why "exact" means ``|S - 1| < 1e-4`` here. The summation
estimate ``sum_j m_j W_ij`` (m-scheme) convolves the density with the kernel and smears a jump
over the kernel's support; this is the paper's reason for the n-scheme (§2.3, §3.1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _physics_helpers import (ALL_DISSIPATION, LAYOUTS, PAPER_CASES, initial, kernel_dwdh,
                              kernel_w, make_case, material, perturbed, run_config, snapshot,
                              summation_density, uniform_gas_case)
from pipeline.config import SCHEME_CODE, SCHEMES, Region
from pipeline.sph1d import density_estimate, kernel_dwdh as k_dwdh, kernel_dwdx, kernel_w as k_w, omega

Q = 3.0


# ----------------------------------------------------------------------------------------------
# Kernel (docs/equations.md, kernel and smoothing length)
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("h", [0.003, 0.5, 2.0])
def test_kernel_values_normalisation_and_derivatives(h):
    r = np.linspace(0.0, 3.2 * h, 97)
    r = r[np.abs(r - Q * h) > 1e-9 * h]  # the cut-off itself is a floating-point tie (q <= 3)
    for ri in r:
        want = math.exp(-((ri / h) ** 2)) / (math.sqrt(math.pi) * h) if ri <= Q * h else 0.0
        assert math.isclose(k_w(ri, h, Q), want, rel_tol=1e-14, abs_tol=0.0)
    # normalisation: the integral over [-3h, 3h] is erf(3); Gauss-Legendre (interior nodes, so
    # the floating-point tie at r = 3h plays no role) with 100 nodes is exact to ~1e-15
    nodes, weights = np.polynomial.legendre.leggauss(100)
    integral = Q * h * sum(wt * k_w(abs(Q * h * u), h, Q) for u, wt in zip(nodes, weights))
    assert abs(integral - math.erf(Q)) < 1e-12
    # derivatives against central differences (step 1e-6 h: truncation 1e-12, round-off 1e-10)
    d = 1e-6 * h
    for q in (0.1, 0.7, 1.3, 2.5):
        for sgn in (1.0, -1.0):
            dx = sgn * q * h
            fd = (k_w(abs(dx + d), h, Q) - k_w(abs(dx - d), h, Q)) / (2 * d)
            assert math.isclose(kernel_dwdx(dx, h, Q), fd, rel_tol=1e-7)
            assert math.isclose(kernel_dwdx(dx, h, Q), -2 * dx / h**2 * k_w(abs(dx), h, Q), rel_tol=1e-13)
        fdh = (k_w(q * h, h + d, Q) - k_w(q * h, h - d, Q)) / (2 * d)
        assert math.isclose(k_dwdh(q * h, h, Q), fdh, rel_tol=1e-7, abs_tol=1e-9 / h**2)
    assert kernel_dwdx(0.0, h, Q) == 0.0, "no self-force"
    assert k_w(3.01 * h, h, Q) == 0.0 and kernel_dwdx(3.01 * h, h, Q) == 0.0


# ----------------------------------------------------------------------------------------------
# Density estimates against their definitions (docs/equations.md, density estimates and the Omega terms table)
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("case,layout", [("test1", "equal-spacing"), ("test2", "equal-mass"), ("test3", "equal-spacing")])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_density_estimate_and_omega_are_the_spec_definitions(scheme, case, layout):
    config = run_config(case, scheme=scheme, layout=layout)
    p = perturbed(initial(config), config.numerics.eta, seed=2)
    x, m, rho, h = (np.asarray(a) for a in (p.x, p.m, p.rho, p.h))
    code = SCHEME_CODE[scheme]
    est = density_estimate(code, x, m, rho, h, Q)
    if scheme == "v":
        want = rho * (kernel_w(x[:, None] - x[None, :], h[:, None], Q) @ (m / rho))
    else:
        want = summation_density(scheme, x, m, h, Q)
    assert np.allclose(est, want, rtol=1e-13, atol=0)

    # Omega_i = 1 + (h_i/rho_i) d(estimate_i)/dh_i for m, n, v (docs/equations.md, density estimates and the Omega terms table, n = 1): the
    # estimate of particle i depends on h_i only, so one central difference in all h at once
    om = omega(code, x, m, rho, h, Q)
    if scheme == "traditional":
        assert np.all(om == 1.0)
        return
    d = 1e-7
    dest = (density_estimate(code, x, m, rho, h * (1 + d), Q) - density_estimate(code, x, m, rho, h * (1 - d), Q)) / (2 * d * h)
    # FD error ~ eps/d ~ 1e-9 relative to rho; no neighbour crosses r = 3h for a relative change 1e-7
    assert np.allclose(om, 1 + h / rho * dest, rtol=0, atol=1e-6)
    # and the analytic form, with dW/dh = W (2q^2 - 1)/h
    dW = kernel_dwdh(x[:, None] - x[None, :], h[:, None], Q)
    s = {"m": dW @ m, "n": m * dW.sum(axis=1), "v": rho * (dW @ (m / rho))}[scheme]
    assert np.allclose(om, 1 + h / rho * s, rtol=1e-12, atol=1e-13)


def _two_density_state(dx=0.01):
    mats = (material("gas", "ideal", gamma=5.0 / 3.0),)
    regions = (Region(0.0, 0.5, "gas", rho=1.0, P=1.0), Region(0.5, 1.0, "gas", rho=0.25, P=1.0))
    case = make_case("two-density", mats, regions, spacing=dx, t_end=0.01)
    config = run_config(case, layout="equal-spacing")
    return config, initial(config)


def _lattice_sum(eta, q_max):
    k = np.arange(-int(q_max * eta) - 1, int(q_max * eta) + 2)
    return float(np.sum(kernel_w(k * 1.0, eta, q_max)))


def test_number_density_is_exact_on_equal_spacing_where_the_summation_smears():
    config, p = _two_density_state()
    eta = config.numerics.eta
    x, m, rho, h = (np.asarray(a) for a in (p.x, p.m, p.rho, p.h))
    dx = 0.01
    assert np.allclose(np.diff(x), dx, rtol=1e-9, atol=0) and np.allclose(h, eta * dx, rtol=1e-14)
    S = _lattice_sum(eta, Q)
    assert abs(S - 1) < 1e-4  # the truncated Gaussian's lattice sum (module docstring)
    support = Q * eta * dx
    inner = (x > support + dx) & (x < 1.0 - support - dx)  # away from the free ends only
    near_jump = np.abs(x - 0.5) < support
    away = inner & ~near_jump

    rho_n = density_estimate(SCHEME_CODE["n"], x, m, rho, h, Q)
    rho_v = density_estimate(SCHEME_CODE["v"], x, m, rho, h, Q)
    rho_m = density_estimate(SCHEME_CODE["m"], x, m, rho, h, Q)
    # n and v: both densities, right up to the jump, to the lattice sum (round-off 1e-12)
    for est in (rho_n, rho_v):
        assert np.max(np.abs(est[inner] / rho[inner] - S)) < 1e-12
        assert np.max(np.abs(est[inner] / rho[inner] - 1)) < 1e-4
    # m: the same far from the jump, but smeared within one kernel support of it
    assert np.max(np.abs(rho_m[away] / rho[away] - S)) < 1e-12
    err = np.abs(rho_m / rho - 1)
    left, right = inner & (x < 0.5), inner & (x > 0.5)
    assert np.max(err[left & near_jump]) > 0.1 and np.max(err[right & near_jump]) > 0.1
    assert np.all(err[inner & (err > 1e-2)] >= 0) and np.all(np.abs(x[inner & (err > 1e-2)] - 0.5) < support)
    # the smeared profile is monotone across the jump (a convolution of a step with W >= 0)
    seg = inner & (np.abs(x - 0.5) < support + 2 * dx)
    assert np.all(np.diff(rho_m[seg]) <= 1e-12)


def test_each_scheme_h_follows_its_own_estimate():
    """Iterate rho <- estimate(h = eta m / rho) (docs/equations.md: kernel and smoothing length; density estimates;
    the explicit estimates solved with
    their h): the n-scheme's fixed point keeps both densities and one h = eta dx; the
    m-scheme's fixed point keeps the smeared jump, and its h differs there."""
    config, p = _two_density_state()
    eta = config.numerics.eta
    x, m, rho = (np.asarray(a) for a in (p.x, p.m, p.rho))
    dx = 0.01
    support = Q * 2 * eta * dx  # h may grow up to ~2x at the free ends' and the jump's low side
    inner = (x > 2 * support) & (x < 1.0 - 2 * support)
    fixed = {}
    for scheme in ("m", "n"):
        r = rho.copy()
        for _ in range(200):
            h = eta * m / r
            r_new = density_estimate(SCHEME_CODE[scheme], x, m, r, h, Q)
            if np.max(np.abs(r_new / r - 1)) < 1e-14:
                break
            r = r_new
        else:
            pytest.fail(f"{scheme}: fixed point not reached")
        fixed[scheme] = (r_new, eta * m / r_new)
    rho_n, h_n = fixed["n"]
    rho_m, h_m = fixed["m"]
    # S is the lattice sum at h = eta dx; the fixed point rescales h by 1/S, a change of 1e-5
    assert np.max(np.abs(rho_n[inner] / rho[inner] - 1)) < 1e-4
    assert np.max(np.abs(h_n[inner] / (eta * dx) - 1)) < 1e-4
    jump = inner & (np.abs(x - 0.5) < 2 * dx)
    assert np.max(np.abs(rho_m[jump] / rho[jump] - 1)) > 0.1
    assert np.max(np.abs(h_m[jump] / h_n[jump] - 1)) > 0.1


@pytest.mark.parametrize("case", ["test1", "test2", "test2-price"])  # test3's light layer rounds its count
def test_equal_mass_makes_the_m_and_n_estimates_identical(case):
    """With one particle mass, m_j factors out of sum_j m_j W_ij: the m- and n-estimates (and
    Omega) coincide (paper §3, 'use of either ... results to the same equations')."""
    config = run_config(case, layout="equal-mass")
    p = perturbed(initial(config), config.numerics.eta, seed=4)
    x, m, rho, h = (np.asarray(a) for a in (p.x, p.m, p.rho, p.h))
    assert np.allclose(m, m[0], rtol=1e-14, atol=0)  # rho L / n per region: equal to round-off
    a = density_estimate(SCHEME_CODE["m"], x, m, rho, h, Q)
    b = density_estimate(SCHEME_CODE["n"], x, m, rho, h, Q)
    assert np.allclose(a, b, rtol=1e-13, atol=0)
    assert np.allclose(omega(SCHEME_CODE["m"], x, m, rho, h, Q), omega(SCHEME_CODE["n"], x, m, rho, h, Q), rtol=1e-12, atol=1e-13)


# ----------------------------------------------------------------------------------------------
# Initial state (docs/equations.md: kernel and smoothing length; layouts) and h in runs
# ----------------------------------------------------------------------------------------------

# docs/equations.md, cases, layouts and particle counts: 400 per unit length over test1's 1.4 (560, not the printed 550); test3 200 per unit
# (280); test1 equal-mass m = 0.002: 300 + 100 + 50 + 100 = 550; the shock tubes padded to
# [-0.5, 1.5]: 800 at equal spacing, m = 0.001: 1000 + 100 (test2), 1000 + 125 (test2-price)
EXPECTED_COUNT = {("test1", "equal-spacing"): 560, ("test3", "equal-spacing"): 280,
                  ("test1", "equal-mass"): 550, ("test2", "equal-spacing"): 800,
                  ("test2", "equal-mass"): 1100, ("test2-price", "equal-spacing"): 800,
                  ("test2-price", "equal-mass"): 1125}


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("case", PAPER_CASES)
def test_initial_state_is_the_exact_piecewise_data(case, layout):
    from pipeline.sph import eos

    config = run_config(case, layout=layout)
    p = initial(config)
    x, m, rho, h, v, e = (np.asarray(a) for a in (p.x, p.m, p.rho, p.h, p.v, p.e))
    assert np.all(np.diff(x) > 0)
    assert np.allclose(h, config.numerics.eta * m / rho, rtol=1e-15, atol=0), "h = eta m / rho"
    for reg in config.case.regions:
        sel = (x >= reg.x0) & (x < reg.x1)
        assert sel.sum() > 0
        assert np.all(rho[sel] == reg.rho), "exact piecewise-constant density, never a summation"
        assert np.all(v[sel] == reg.v)
        assert math.isclose(math.fsum(m[sel]), reg.rho * (reg.x1 - reg.x0), rel_tol=1e-12), "region mass"
        k = config.case.material_index(reg.material)
        assert np.all(np.asarray(p.material)[sel] == k)
        mat = config.case.material(reg.material)
        if reg.P is not None and mat.eos != "barotropic":
            kind, par = p.mat_kind[k], p.mat_par[k]
            P = np.array([eos.pressure(kind, par, r, ei) for r, ei in zip(rho[sel], e[sel])])
            assert np.allclose(P, reg.P, rtol=1e-12, atol=1e-14), "e from P via the EOS"
        # the layout's nominal mass or spacing, up to rounding the region's particle count
        # (docs/equations.md, cases, layouts and particle counts: round the count and keep the region's density exact)
        n_reg = int(sel.sum())
        length = reg.x1 - reg.x0
        assert np.allclose(m[sel], reg.rho * length / n_reg, rtol=1e-12, atol=0)
        nominal = config.case.mass if layout == "equal-mass" else reg.rho * config.case.spacing
        assert abs(m[sel][0] / nominal - 1) <= 0.5 / n_reg + 1e-12
        if n_reg > 1:
            assert np.allclose(np.diff(x[sel]), length / n_reg, rtol=1e-9, atol=0)
    n = EXPECTED_COUNT.get((case, layout))
    if n is not None:
        assert x.size == n
        p2 = initial(run_config(case, layout=layout, refine=2))
        assert p2.x.size == 2 * n, "refine multiplies the particle count"


@pytest.mark.parametrize("scheme", ["m", "n", "v"])
def test_variational_schemes_recompute_h_from_rho(scheme):
    """docs/equations.md, kernel and smoothing length: for m, n, v, h = eta m / rho at every step (here: every snapshot)."""
    from pipeline.oned.solver import run_case

    config = run_config("test1", scheme=scheme, layout="equal-spacing", t_end=0.02, **ALL_DISSIPATION)
    ds = run_case(config, progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs.get("failure")
    m = ds["m"].values
    for k in range(ds.sizes["time"]):
        assert np.allclose(snapshot(ds, k, "h"), config.numerics.eta * m / snapshot(ds, k, "rho"), rtol=1e-14, atol=0)


def test_traditional_h_rho_is_invariant_up_to_time_discretisation():
    """Traditional: dh/dt = -h/(n rho) drho/dt, n = 1, makes h rho constant for the exact ODE, so
    h rho / (eta m) - 1 is pure time-integration error: it must fall as dt^2 (ratio ~4 when dt
    halves; asserted > 3). A wrong exponent (the text's eta for n: h rho^(1/eta) constant) would
    give a dt-independent O(10%) deviation in the free ends' rarefaction."""
    from pipeline.oned.solver import run_case

    case = uniform_gas_case(length=1.0, spacing=0.01, rho=1.0, P=1.0, t_end=0.05)
    dev = []
    for dt0 in (2e-4, 1e-4):
        config = run_config(case, scheme="traditional", layout="equal-spacing", dt0=dt0, snapshots=2,
                            **dict(ALL_DISSIPATION, alpha_p=0.0))
        ds = run_case(config, progress=False)
        assert ds.attrs["status"] == "ok", ds.attrs.get("failure")
        rho = snapshot(ds, -1, "rho")
        assert np.min(rho) < 0.8, "the free ends must have expanded"
        dev.append(float(np.max(np.abs(snapshot(ds, -1, "h") * rho / (config.numerics.eta * ds["m"].values) - 1))))
    assert dev[0] < 1e-3 and dev[1] < dev[0] / 3, dev
