"""The exact elastic-plastic piston and symmetric impact (pipeline.exact.elastic_plastic):
Rankine-Hugoniot residuals written out here, the linear-elastic limit of the Hugoniot elastic
limit, and the published values of LANL's ExactPack ``ep_piston`` solver
(exactpack/tests/test_ep_piston.py and exactpack/examples/ep_piston.py, github.com/lanl/ExactPack)."""

import math

import numpy as np
import pytest

from pipeline.config import Material
from pipeline.exact.elastic_plastic import (ElasticPlasticPiston, SymmetricImpact, deviator,
                                            yield_density)


def mg(rho0, c0, s, g0, name="solid"):
    return Material(name, "mie-gruneisen", (("rho0", rho0), ("C0", c0), ("S", s), ("Gamma0", g0)))


class ExactPackGruneisen:
    """ExactPack's Mie-Gruneisen variant, ``P = P_H + Gamma rho (e - e_H)`` (constant Gamma,
    not the project's constant ``Gamma rho``), written from the formula its tests document, so
    that its published numbers can be checked to round-off."""

    def __init__(self, rho0=2.79, c0=0.533, s0=1.34, gamma=2.0):
        self.rho0, self.c0, self.s0, self.gamma = rho0, c0, s0, gamma
        # its P_H (1 - Gamma eta/(2(1 - eta))) falls again beyond eta = 1/3 for these values
        self.rho_max = 1.5 * rho0

    def pressure(self, rho, e):
        eta = 1.0 - self.rho0 / rho
        ph = self.rho0 * self.c0 ** 2 * eta / (1.0 - self.s0 * eta) ** 2
        return ph + self.gamma * rho * (e - eta * ph / (2.0 * self.rho0))


# ExactPack's default problem: G 0.286, Y 0.0026 (Mbar), rho0 2.79, u_p 0.01 (cm/us)
G_EP, Y_EP, UP_EP = 0.286, 0.0026, 0.01


def test_exactpack_yield_densities():
    # test_yield_density_funcs: hypo and infinitesimal-strain hyperelastic ("hyperIfin" =
    # this module's "linear"); the closed forms agree to round-off
    assert yield_density("hypo", G_EP, Y_EP, 2.79) == pytest.approx(2.8027106842157106, abs=1e-12)
    assert yield_density("linear", G_EP, Y_EP, 2.79) == pytest.approx(2.802739726027397, abs=1e-12)


def test_exactpack_piston_values():
    """ExactPack's test_residual state (infinitesimal hyperelastic): the yield state's
    ``e_y, p_y, vel_y, sdev_y`` and the plastic wave speed 0.5505600903624002 (its plastic
    residual < 1e-12 there, so D_p is known to ~1e-10: dR/dD = rho_y (u_p - u_y) ~ 0.02)."""
    p = ElasticPlasticPiston(ExactPackGruneisen(), G_EP, Y_EP, UP_EP, law="linear", rho0=2.79)
    y = p.yield_state
    # the jump solution is found by bisection to ~1e-15 relative: 1e-12 leaves room for the
    # different root finders (ExactPack solves the energy jump in closed form)
    assert y.e == pytest.approx(4.3893303503475645e-06, rel=1e-10)
    assert y.P == pytest.approx(0.003655008604753384, rel=1e-10)
    assert y.u == pytest.approx(0.0029628804735755254, rel=1e-10)
    assert y.S == pytest.approx(-0.0017333333333333333, rel=1e-14)
    assert p.D_p == pytest.approx(0.5505600903624002, abs=1e-9)


@pytest.mark.parametrize("law", ["hypo", "linear"])
def test_rankine_hugoniot_residuals(law):
    """Both waves (project Mie-Gruneisen, aluminium 6061 values) satisfy mass, momentum and
    energy jumps with Sigma = P - S, and the EOS; residuals relative to the jump sizes."""
    mat = mg(2.703, 0.524, 1.40, 1.97)
    from pipeline.exact.material import MaterialEOS
    eos = MaterialEOS(mat)
    p = ElasticPlasticPiston(mat, 0.276, 0.0029, 0.02, law=law)
    pairs = [(p.initial, p.yield_state, p.D_e), (p.yield_state, p.plateau, p.D_p)]
    for a, b, D in pairs:
        j = a.rho * (D - a.u)
        assert abs(j - b.rho * (D - b.u)) <= 1e-12 * abs(j)  # mass
        sa, sb = a.P - a.S, b.P - b.S
        assert abs((sb - sa) - j * (b.u - a.u)) <= 1e-11 * abs(sb - sa)  # momentum
        de = 0.5 * (sa + sb) * (1 / a.rho - 1 / b.rho)
        assert abs((b.e - a.e) - de) <= 1e-11 * abs(de)  # energy
        assert b.P == pytest.approx(eos.pressure(b.rho, b.e), rel=1e-12)  # EOS
    # the elastic law holds up to yield, perfect plasticity beyond
    assert p.yield_state.S == pytest.approx(deviator(law, 0.276, 2.703, p.rho_y), rel=1e-12)
    assert p.plateau.S == pytest.approx(-2 * 0.0029 / 3, rel=1e-14)
    assert p.plateau.u == 0.02 and p.D_p < p.D_e


def test_hugoniot_elastic_limit_linear_limit():
    """For a small yield strain the precursor is a linear elastic wave: sigma_HEL = Y (K + 4G/3)
    / (2G) with K = rho0 c0^2 and D_e = c_L = sqrt(c0^2 + 4G/(3 rho0)) (uniaxial strain).
    Corrections are first order in the strain eps_y = Y/(2G) (~ S eps_y from the Hugoniot's
    curvature): tolerance 10 eps_y."""
    rho0, c0, G = 8.93, 0.394, 0.477
    for Y in (1e-4, 1e-5):
        p = ElasticPlasticPiston(mg(rho0, c0, 1.489, 2.02), G, Y, 0.05)
        eps = Y / (2 * G)
        hel = p.yield_state.P - p.yield_state.S
        assert hel == pytest.approx(Y * (rho0 * c0 ** 2 + 4 * G / 3) / (2 * G), rel=10 * eps)
        assert p.D_e == pytest.approx(math.sqrt(c0 ** 2 + 4 * G / (3 * rho0)), rel=10 * eps)


def test_weak_piston_one_elastic_wave():
    """Below the yield velocity there is one elastic wave to u_p, below yield."""
    p = ElasticPlasticPiston(mg(8.93, 0.394, 1.489, 2.02), 0.477, 0.0012, 1e-4)
    assert p.D_p is None and p.plateau.u == 1e-4
    assert abs(p.plateau.S) < 2 * 0.0012 / 3
    c_l = math.sqrt(0.394 ** 2 + 4 * 0.477 / (3 * 8.93))
    assert p.D_e == pytest.approx(c_l, rel=1e-3)  # a weak shock: D - c_L = O(u_p)


def test_symmetric_impact_by_symmetry():
    """Two copper plates at +-V/2: at rest at the contact, the plateau state on both sides,
    undisturbed beyond the precursors, mirrored velocity; valid until the precursor reaches
    the nearer free end."""
    V = 0.04
    imp = SymmetricImpact(mg(8.93, 0.394, 1.489, 2.02), 0.477, 0.0012, V, -0.5, 0.0, 1.0)
    t = 0.5 * imp.valid_until
    xp, xe = imp.wave_positions(t)
    assert 0.0 < xp < xe
    x = np.array([-xe - 1e-6, -0.5 * (xp + xe), -0.5 * xp, 0.5 * xp, 0.5 * (xp + xe), xe + 1e-6])
    s = imp.sample(x, t)
    np.testing.assert_allclose(s["v"], [V / 2, V / 2 - imp.piston.yield_state.u, 0.0, 0.0,
                                        -(V / 2 - imp.piston.yield_state.u), -V / 2], atol=1e-15)
    np.testing.assert_allclose(s["rho"][[0, 5]], 8.93)
    assert s["sigma_xx"][2] == pytest.approx(imp.piston.plateau.sigma, rel=1e-14)
    assert imp.valid_until == pytest.approx(0.5 / (imp.piston.D_e - V / 2), rel=1e-14)
