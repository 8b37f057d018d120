"""The Sedov-Taylor similarity solution (pipeline.twod.sedov) against independent checks:
published energy integrals, Kamm and Timmes' table of the similarity functions, the Euler
equations by finite differences, the mass and energy behind the shock, Rankine-Hugoniot."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from pipeline.twod.sedov import SedovBlast, profile

GAMMA = 1.4


def test_alpha_cylindrical_gamma_14_matches_exactpack_and_kamm_timmes():
    a = profile(GAMMA, 2).alpha
    # ExactPack's sedov module (lanl/ExactPack, quadrature of Kamm and Timmes' closed-form
    # energy integrals, epsabs 1e-12) gives 0.98407401700; ours integrates the ODEs instead.
    # The ODE tolerance (rtol 1e-12) bounds the difference near 1e-10: 1e-9 leaves room.
    assert a == pytest.approx(0.98407401700, rel=1e-9)
    # Kamm and Timmes' Table 4 prints 0.984041: its J2 (4.95650e-2) is 2e-6 below the value both
    # ExactPack (4.95670e-2) and these ODEs find, which moves alpha by 3.3e-5 (ExactPack's own
    # test marks the 1e-6 comparison as an expected failure); 4e-5 accepts the table's value
    assert a == pytest.approx(0.984041, rel=4e-5)


def test_alpha_spherical_gamma_14_matches_kamm_timmes():
    # Kamm and Timmes' Table 4, spherical: 0.851072 (six digits: 1e-6 is its rounding)
    assert profile(GAMMA, 3).alpha == pytest.approx(0.851072, abs=1e-6)


def test_alpha_cylindrical_gamma_53_matches_exactpack():
    # ExactPack's sedov module for gamma 5/3, geometry 2: 0.56428343690 (see above for 1e-9)
    assert profile(5.0 / 3.0, 2).alpha == pytest.approx(0.56428343690, rel=1e-9)


# Kamm and Timmes (LA-UR-07-2849), Table 2: cylindrical, gamma 1.4, the similarity functions
# normalised to 1 at the shock (u / u2, rho / rho2, P / P2) at the tabulated lambda = r / R
LAMBDA = [0.9998, 0.9802, 0.9644, 0.9476, 0.9295, 0.9096, 0.8725, 0.8442, 0.8094, 0.7629, 0.7242,
          0.6894, 0.6390, 0.5745, 0.5180, 0.4748, 0.4222, 0.3654, 0.3000, 0.2500, 0.2000, 0.1500, 0.1000]
F_REF = [0.9996, 0.9645, 0.9374, 0.9097, 0.8812, 0.8514, 0.7999, 0.7638, 0.7226, 0.6720, 0.6327,
         0.5990, 0.5521, 0.4943, 0.4448, 0.4074, 0.3620, 0.3133, 0.2572, 0.2143, 0.1714, 0.1286, 0.0857]
G_REF = [0.9972, 0.7651, 0.6281, 0.5161, 0.4233, 0.3450, 0.2427, 0.1892, 0.1415, 0.0974, 0.0718,
         0.0545, 0.0362, 0.0208, 0.0123, 0.0079, 0.0044, 0.0021, 0.0008, 0.0003, 0.0001, 0.0000, 0.0000]
H_REF = [0.9984, 0.8658, 0.7829, 0.7122, 0.6513, 0.5982, 0.5266, 0.4884, 0.4545, 0.4241, 0.4074,
         0.3969, 0.3867, 0.3794, 0.3760, 0.3746, 0.3737, 0.3732, 0.3730, 0.3729, 0.3729, 0.3729, 0.3729]


def test_similarity_functions_match_kamm_timmes_table_2():
    q = profile(GAMMA, 2).functions(LAMBDA)
    gp, gm = GAMMA + 1.0, GAMMA - 1.0
    # the table has four decimals (rounding 5e-5) in the functions and in lambda itself: 1e-4
    np.testing.assert_allclose(q["f"] / (2.0 / gp), F_REF, atol=1e-4)
    np.testing.assert_allclose(q["g"] / (gp / gm), G_REF, atol=1e-4)
    np.testing.assert_allclose(q["h"] / (2.0 / gp), H_REF, atol=1e-4)


def test_shock_radius_of_kamm_timmes_energy_and_rankine_hugoniot():
    b = SedovBlast(GAMMA, 1.0, 0.311357, 1.0)
    # Kamm and Timmes chose E = 0.311357 so that R(1) = 0.75 (their Table 5); the rounding of E
    # (6 digits) and their alpha's 3.3e-5 (above) allow 1e-5 in R = (E/alpha)^(1/4)
    assert b.shock_radius == pytest.approx(0.75, rel=1e-5)
    # the shock speed by differentiating R(t) numerically (central, step 1e-6: error ~1e-10)
    dt = 1e-6
    U = (SedovBlast(GAMMA, 1.0, 0.311357, 1.0 + dt).shock_radius
         - SedovBlast(GAMMA, 1.0, 0.311357, 1.0 - dt).shock_radius) / (2 * dt)
    q = b.sample([b.shock_radius * (1.0 - 1e-12)])
    # strong-shock jump conditions into gas at rest: rho2/rho0 = (g+1)/(g-1) = 6,
    # u2 = 2U/(g+1), P2 = 2 rho0 U^2/(g+1); Table 5 lists 6, 0.3125, P2 1.17188e-1
    assert q["rho"][0] == pytest.approx(6.0, rel=1e-9)
    assert q["vr"][0] == pytest.approx(2.0 * U / (GAMMA + 1.0), rel=1e-8)
    assert q["P"][0] == pytest.approx(2.0 * U * U / (GAMMA + 1.0), rel=1e-8)
    # against Table 5: our R is 8e-6 below their 0.75 (above), u2 ~ R and P2 ~ R^2, and the
    # table has six digits: 3e-5
    assert q["vr"][0] == pytest.approx(0.3125, rel=3e-5)
    assert q["P"][0] == pytest.approx(0.117188, rel=3e-5)


def _blast(t):
    return SedovBlast(GAMMA, 1.0, 0.311357, t)


@pytest.mark.parametrize("xi", [0.2, 0.5, 0.8, 0.95])
def test_profile_satisfies_the_euler_equations(xi):
    """Mass, momentum and entropy equations in (r, t) by central differences of the sampled
    solution: a check of the ODEs' derivation and integration that never uses them."""
    t, R = 1.0, _blast(1.0).shock_radius
    r = xi * R
    d = 1e-5

    def q(rr, tt):
        s = _blast(tt).sample([rr])
        return s["rho"][0], s["vr"][0], s["P"][0]

    rho, u, P = q(r, t)
    (rp, up, pp), (rm, um, pm) = q(r + d, t), q(r - d, t)
    (rtp, utp, ptp), (rtm, utm, ptm) = q(r, t + d), q(r, t - d)
    rho_r, u_r, P_r = (rp - rm) / (2 * d), (up - um) / (2 * d), (pp - pm) / (2 * d)
    rho_t, u_t, P_t = (rtp - rtm) / (2 * d), (utp - utm) / (2 * d), (ptp - ptm) / (2 * d)
    mass = rho_t + u * rho_r + rho * (u_r + u / r)
    momentum = u_t + u * u_r + P_r / rho
    entropy = (P_t + u * P_r) - GAMMA * P / rho * (rho_t + u * rho_r)
    # residuals relative to each equation's own terms; central differences at step 1e-5 carry
    # ~1e-10 truncation and ~1e-11 / 1e-5 = 1e-6 round-off: 1e-5 is their bound
    assert abs(mass) <= 1e-5 * (abs(rho_t) + abs(u * rho_r) + abs(rho * u_r) + abs(rho * u / r))
    assert abs(momentum) <= 1e-5 * (abs(u_t) + abs(u * u_r) + abs(P_r / rho))
    assert abs(entropy) <= 1e-5 * (abs(P_t) + abs(u * P_r) + abs(GAMMA * P / rho * rho_t))


def test_mass_behind_the_shock_is_the_swept_gas():
    """The gas within R is all the gas the shock has swept: rho0 pi R^2 (to 1e-10)."""
    b = _blast(0.7)
    R = b.shock_radius
    mass = quad(lambda r: b.sample([r])["rho"][0] * 2 * math.pi * r, 0.0, R, epsabs=0, epsrel=1e-13, limit=400)[0]
    # the ODEs' rtol 1e-12 and the quadrature's 1e-13: 1e-10 relative
    assert mass == pytest.approx(math.pi * R * R, rel=1e-10)


def test_energy_of_the_sampled_profile_is_e_to_1e8():
    b = _blast(0.4)

    def density(r):
        s = b.sample([r])
        return (0.5 * s["rho"][0] * s["vr"][0] ** 2 + s["P"][0] / (GAMMA - 1.0)) * 2 * math.pi * r

    energy = quad(density, 0.0, b.shock_radius, epsabs=0, epsrel=1e-12, limit=400)[0]
    # the quadrature's epsrel 1e-12 and the profile's ~1e-10: the 1e-8 the profile is built to
    assert energy == pytest.approx(0.311357, rel=1e-8)


def test_self_similar_and_centre_asymptotes():
    b1, b2 = _blast(0.5), _blast(2.0)
    xi = np.array([0.1, 0.4, 0.7, 0.99])
    q1, q2 = b1.sample(xi * b1.shock_radius), b2.sample(xi * b2.shock_radius)
    # rho depends on xi alone; u scales as Rdot ~ t^(-1/2), P as Rdot^2 ~ t^(-1) (j = 2);
    # the dense output is accurate to ~1e-10, so 1e-9 relative
    np.testing.assert_allclose(q1["rho"], q2["rho"], rtol=1e-9)
    np.testing.assert_allclose(q1["vr"] * math.sqrt(0.5), q2["vr"] * math.sqrt(2.0), rtol=1e-9)
    np.testing.assert_allclose(q1["P"] * 0.5, q2["P"] * 2.0, rtol=1e-9)
    # near the centre u = 2 r / ((j + 2) gamma t) (Kamm and Timmes' V0 = 2 / ((j + 2) gamma):
    # the hot core expands homologously); its next term is O(r^2 / R^2): 1e-4 relative
    c = _blast(1.0).sample([1e-4, 1e-3])
    np.testing.assert_allclose(c["vr"], np.array([1e-4, 1e-3]) / (2.0 * GAMMA), rtol=1e-4)


def test_bad_parameters_are_one_line_errors():
    with pytest.raises(ValueError, match="allowed: 2"):
        profile(GAMMA, 1)
    with pytest.raises(ValueError, match="gamma"):
        profile(0.9, 2)
