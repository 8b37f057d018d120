"""The two-material exact Riemann solver (pipeline.exact.riemann), checked against published
values and against relations evaluated independently in the test (docs/equations.md, equations of state, exact solutions)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from pipeline.config import Material, material_table
from pipeline.exact import ExactError, riemann
from pipeline.sph import eos

GAMMA_14 = Material("air", "ideal", (("gamma", 1.4),))
AL = Material("aluminium", "polynomial", (("rho0", 2.785), ("K1", 0.791), ("K2", 1.325), ("K3", 0.8058),
                                         ("B0", 2.03), ("B1", 2.03)))
LIGHT = Material("light", "polynomial", (("rho0", 0.696), ("K1", 2.0), ("K2", 3.0), ("K3", 1.6),
                                         ("B0", 4.0), ("B1", 4.0)))
OUTER = Material("outer", "barotropic", (("rho0", 1.0), ("Ma", 1.0)))


def _row(m: Material):
    k, par = material_table([m])
    return int(k[0]), par[0]


def c_of(m: Material, rho, e):
    k, par = _row(m)
    return np.sqrt(np.array([eos.sound_speed2(k, par, float(r), float(x)) for r, x in zip(np.atleast_1d(rho), np.atleast_1d(e))]))


def p_of(m: Material, rho, e):
    k, par = _row(m)
    return np.array([eos.pressure(k, par, float(r), float(x)) for r, x in zip(np.atleast_1d(rho), np.atleast_1d(e))])


# --------------------------------------------------------------------------------------------
# Sod (Toro, Riemann Solvers, 3rd ed., Table 4.3, test 1)
# --------------------------------------------------------------------------------------------

TORO = {"p": 0.30313, "u": 0.92745, "rhoL": 0.42632, "rhoR": 0.26557}


@pytest.mark.parametrize("method", ["auto", "generic"])
def test_sod_star_state_matches_toro(method):
    sol = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA_14, GAMMA_14, method=method)
    # Toro prints 5 decimals: half a unit in the last place plus round-off
    tol = 6e-6
    assert sol.P_star == pytest.approx(TORO["p"], abs=tol)
    assert sol.v_star == pytest.approx(TORO["u"], abs=tol)
    assert sol.rho_star_left == pytest.approx(TORO["rhoL"], abs=tol)
    assert sol.rho_star_right == pytest.approx(TORO["rhoR"], abs=tol)
    assert sol.wave_kinds == ("rarefaction", "shock")


def test_sod_wave_positions_at_t02():
    """Head, tail, contact and shock at t = 0.2 from x0 = 0.5, computed here from Toro's star
    values with the ideal-gas relations (Toro eqs. 4.53-4.55, 4.59), and the sampled profile
    switching state exactly there."""
    g, t, x0 = 1.4, 0.2, 0.5
    cl, cr = math.sqrt(g * 1.0 / 1.0), math.sqrt(g * 0.1 / 0.125)
    cstar = cl * (TORO["p"] / 1.0) ** ((g - 1) / (2 * g))
    expect = {
        "head": x0 - cl * t,
        "tail": x0 + (TORO["u"] - cstar) * t,
        "contact": x0 + TORO["u"] * t,
        "shock": x0 + cr * math.sqrt((g + 1) / (2 * g) * TORO["p"] / 0.1 + (g - 1) / (2 * g)) * t,
    }
    sol = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA_14, GAMMA_14)
    got = {
        "head": x0 + sol.left_wave.head_speed * t,
        "tail": x0 + sol.left_wave.tail_speed * t,
        "contact": x0 + sol.v_star * t,
        "shock": x0 + sol.right_wave.speed * t,
    }
    for k in expect:
        # Toro's 5-digit star values propagate to ~1e-5 in the positions
        assert got[k] == pytest.approx(expect[k], abs=3e-5), k
    # the sampler switches states at those positions
    d = 1e-6
    s = sol.sample((np.array([got["head"] - d, got["tail"] + d, got["contact"] - d, got["contact"] + d,
                              got["shock"] - d, got["shock"] + d]) - x0) / t)
    assert s["rho"][0] == 1.0 and s["P"][0] == 1.0
    assert s["rho"][1] == pytest.approx(TORO["rhoL"], abs=6e-6)
    assert s["rho"][2] == pytest.approx(TORO["rhoL"], abs=6e-6)
    assert s["rho"][3] == pytest.approx(TORO["rhoR"], abs=6e-6)
    assert s["rho"][4] == pytest.approx(TORO["rhoR"], abs=6e-6)
    assert s["rho"][5] == 0.125
    # energy from the EOS: e = P / ((gamma - 1) rho)
    np.testing.assert_allclose(s["e"], s["P"] / (0.4 * s["rho"]), rtol=1e-13)


def test_generic_isentrope_agrees_with_closed_form():
    """The ODE isentrope (used for the polynomial EOS) reproduces the ideal-gas closed forms."""
    a = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA_14, GAMMA_14)
    b = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA_14, GAMMA_14, method="generic")
    assert b.P_star == pytest.approx(a.P_star, rel=1e-11)  # ODE rtol 1e-13, root xtol 1e-15
    assert b.v_star == pytest.approx(a.v_star, rel=1e-11)
    xi = np.linspace(a.left_wave.head_speed, a.left_wave.tail_speed, 201)[1:-1]
    sa, sb = a.sample(xi), b.sample(xi)
    for q in ("rho", "v", "P", "e"):
        np.testing.assert_allclose(sb[q], sa[q], rtol=1e-9, atol=1e-12)  # spline inversion ~1e-13


# --------------------------------------------------------------------------------------------
# Two ideal gases with different gamma, checked with formulas written out here
# --------------------------------------------------------------------------------------------


def _ideal_shock_u(p, rho, u, pk, g, sign):
    """Toro eq. 4.6: velocity behind a shock of family sign (+1: right) into (rho, u, pk)."""
    A, B = 2.0 / ((g + 1.0) * rho), (g - 1.0) / (g + 1.0) * pk
    return u + sign * (p - pk) * math.sqrt(A / (p + B))


def _ideal_rare_u(p, rho, u, pk, g, sign):
    c = math.sqrt(g * pk / rho)
    return u + sign * 2.0 * c / (g - 1.0) * ((p / pk) ** ((g - 1.0) / (2.0 * g)) - 1.0)


@pytest.mark.parametrize("left,right", [
    ((1.0, 0.0, 1.0), (0.5, 0.0, 0.2)),   # rarefaction left, shock right, u* > 0
    ((1.0, 0.0, 0.1), (1.0, 0.0, 1.0)),   # shock left, rarefaction right, u* < 0
])
def test_two_gammas(left, right):
    gl, gr = 1.4, 3.0
    ml, mr = GAMMA_14, Material("mono", "ideal", (("gamma", gr),))
    sol = riemann(left, right, ml, mr)
    p, u = sol.P_star, sol.v_star
    (rl, ul, pl), (rr, ur, pr) = left, right
    # each side's wave curve, evaluated here, gives the same u* (to the root tolerance)
    u_from_l = (_ideal_rare_u if p < pl else _ideal_shock_u)(p, rl, ul, pl, gl, -1)
    u_from_r = (_ideal_rare_u if p < pr else _ideal_shock_u)(p, rr, ur, pr, gr, +1)
    assert u_from_l == pytest.approx(u, rel=1e-10, abs=1e-12)
    assert u_from_r == pytest.approx(u, rel=1e-10, abs=1e-12)
    # densities: isentrope rho* = rho (p*/p)^(1/g) or the Hugoniot ratio (Toro eq. 4.50)
    for rho_star, rho, pk, g in ((sol.rho_star_left, rl, pl, gl), (sol.rho_star_right, rr, pr, gr)):
        if p < pk:
            expect = rho * (p / pk) ** (1.0 / g)
        else:
            q = (g - 1.0) / (g + 1.0)
            expect = rho * (p / pk + q) / (q * p / pk + 1.0)
        assert rho_star == pytest.approx(expect, rel=1e-12)
    # energies from the EOS on each side of the contact: different gamma, different e*
    assert sol.e_star_left == pytest.approx(p / ((gl - 1.0) * sol.rho_star_left), rel=1e-12)
    assert sol.e_star_right == pytest.approx(p / ((gr - 1.0) * sol.rho_star_right), rel=1e-12)
    # the material switches at the contact xi = u*, not at xi = 0
    eps = 1e-9
    s = sol.sample(np.array([u - eps, u + eps, 0.5 * u]))
    assert list(s["material"][:2]) == [0, 1]
    assert s["material"][2] == (1 if u < 0 else 0)
    assert s["rho"][0] == pytest.approx(sol.rho_star_left, rel=1e-14)
    assert s["rho"][1] == pytest.approx(sol.rho_star_right, rel=1e-14)


# --------------------------------------------------------------------------------------------
# Symmetric impact, each EOS
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mat,state", [
    (OUTER, (1.0, None, 0.0)),
    (Material("gas", "ideal", (("gamma", 5.0 / 3.0),)), (1.0, None, 0.3)),
    (AL, (2.785, None, 0.0)),
])
def test_symmetric_impact_contact_at_rest_in_impact_frame(mat, state):
    rho, _, p = state
    U = 0.5328 if mat is AL else 1.0
    sol = riemann((rho, U, p), (rho, 0.0, p), mat, mat)
    assert sol.wave_kinds == ("shock", "shock")
    assert sol.v_star == pytest.approx(U / 2.0, rel=1e-12)
    # mirror images in the frame moving with U/2
    assert (sol.left_wave.speed - sol.v_star) == pytest.approx(-(sol.right_wave.speed - sol.v_star), rel=1e-12)
    assert sol.rho_star_left == pytest.approx(sol.rho_star_right, rel=1e-13)
    assert sol.e_star_left == pytest.approx(sol.e_star_right, rel=1e-12)


# --------------------------------------------------------------------------------------------
# Rankine-Hugoniot and entropy condition of constructed shocks, all EOS kinds
# --------------------------------------------------------------------------------------------


def rh_residuals(mat: Material, a: dict, b: dict, s: float) -> tuple[float, float, float]:
    """Relative mass, momentum and energy flux jumps across a shock of speed s (shock frame)."""
    wa, wb = a["v"] - s, b["v"] - s
    mass = (a["rho"] * wa - b["rho"] * wb) / abs(a["rho"] * wa)
    mom_a, mom_b = a["rho"] * wa**2 + a["P"], b["rho"] * wb**2 + b["P"]
    mom = (mom_a - mom_b) / (abs(a["rho"] * wa**2) + abs(a["P"]) + abs(b["P"]))
    en_a = a["rho"] * wa * (a["e"] + 0.5 * wa**2) + a["P"] * wa
    en_b = b["rho"] * wb * (b["e"] + 0.5 * wb**2) + b["P"] * wb
    scale = abs(a["rho"] * wa) * (abs(a["e"]) + abs(b["e"]) + 0.5 * wa**2) + abs(a["P"] * wa) + abs(b["P"] * wb)
    return mass, mom, (en_a - en_b) / scale


@pytest.mark.parametrize("mats,left,right", [
    ((LIGHT, AL), (0.696, 1.0, 0.0), (2.785, 0.0, 0.0)),
    ((AL, LIGHT), (2.785, 0.0, 0.0, 0.0), (0.696, -1.0, 0.0, 0.0)),
    ((OUTER, Material("mid", "barotropic", (("rho0", 0.25), ("Ma", 2.0)))), (1.0, 2.0, 0.0), (0.25, 0.0, 0.0)),
])
def test_constructed_shocks_satisfy_rankine_hugoniot(mats, left, right):
    sol = riemann(left, right, *mats)
    for w in (sol.waves[0], sol.waves[2]):
        assert w["kind"] == "shock"
        mat = mats[0] if w["family"] == "left" else mats[1]
        for r in rh_residuals(mat, w["left"], w["right"], w["speed"]):
            assert abs(r) < 1e-10
        behind = w["right"] if w["family"] == "left" else w["left"]
        if mat.eos != "barotropic":  # the state behind lies on the EOS surface
            assert p_of(mat, behind["rho"], behind["e"])[0] == pytest.approx(behind["P"], rel=1e-11, abs=1e-13)


# --------------------------------------------------------------------------------------------
# Rarefactions: self-similarity, the Riemann invariant and the isentrope, each EOS
# --------------------------------------------------------------------------------------------


def cumint(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``int_{x[0]}^{x[i]} f dx`` by cumulative Simpson, for monotone ``x`` either way."""
    if x[-1] > x[0]:
        return cumulative_simpson(f, x=x, initial=0.0)
    F = cumulative_simpson(f[::-1], x=x[::-1], initial=0.0)
    return F[::-1] - F[-1]


def check_fan(mat: Material, sample, xi: np.ndarray, sign: int) -> None:
    """Along a fan sampled at xi (strictly inside): xi = u + sign c; the Riemann invariant
    u - sign int c/rho drho and the isentrope e - int P/rho^2 drho constant (Simpson in rho)."""
    s = sample(xi)
    rho, u, p, e = s["rho"], s["v"], s["P"], s["e"]
    c = c_of(mat, rho, e)
    du = abs(u[-1] - u[0])
    np.testing.assert_allclose(u + sign * c, xi, rtol=0, atol=1e-10 * (abs(xi).max() + du))
    inv = u - sign * cumint(c / rho, rho)
    assert np.max(np.abs(inv - inv[0])) <= 1e-8 * du
    isen = e - cumint(p / rho**2, rho)
    assert np.max(np.abs(isen - isen[0])) <= 1e-8 * max(abs(e[-1] - e[0]), 1e-300)
    if mat.eos != "barotropic":
        np.testing.assert_allclose(p_of(mat, rho, e), p, rtol=1e-11, atol=1e-13)


@pytest.mark.parametrize("mats,left,right", [
    ((GAMMA_14, GAMMA_14), (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)),                       # ideal
    ((OUTER, OUTER), (1.0, -0.3, 0.0), (1.0, 0.3, 0.0)),                            # barotropic, tension
    ((AL, LIGHT), (3.6, 0.0, 0.6, None), (0.696, 0.0, 0.0)),                        # polynomial, strong
    ((LIGHT, AL), (0.696, -0.03, 0.0), (2.785, 0.03, 0.0)),                         # polynomial, both fans (tension)
])
def test_rarefaction_invariants(mats, left, right):
    sol = riemann(left if left[-1] is not None else left[:3], right, *mats)
    n_fans = 0
    for w, mat in ((sol.left_wave, mats[0]), (sol.right_wave, mats[1])):
        if w.kind != "rarefaction":
            continue
        n_fans += 1
        xi = np.linspace(w.head_speed, w.tail_speed, 4001)[1:-1]
        check_fan(mat, sol.sample, xi, w.sign)
    assert n_fans >= 1


# --------------------------------------------------------------------------------------------
# Failures are loud, on one line, with the states
# --------------------------------------------------------------------------------------------


def test_vacuum_is_an_error_naming_the_states():
    with pytest.raises(ExactError) as err:
        riemann((1.0, -10.0, 1.0), (1.0, 10.0, 1.0), GAMMA_14, GAMMA_14)
    msg = str(err.value)
    assert "\n" not in msg and "vacuum" in msg
    assert "air(rho=1, v=-10" in msg and "air(rho=1, v=10" in msg


def test_cavitation_is_an_error():
    """Aluminium pulled apart faster than its isentrope allows reaches rho = 0 at finite P."""
    with pytest.raises(ExactError) as err:
        riemann((2.785, -5.0, 0.0), (2.785, 5.0, 0.0), AL, AL)
    assert "cavitat" in str(err.value) and "\n" not in str(err.value)


def test_inconsistent_state_is_an_error():
    with pytest.raises(ExactError):
        riemann((1.0, 0.0, 0.5), (1.0, 0.0, 0.0), OUTER, OUTER)  # barotropic P must be (rho-rho0)/Ma^2


# --------------------------------------------------------------------------------------------
# Galilean invariance: a moving frame (the fan formulas carry u_K, which Sod's u = 0 hides)
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("U", [0.75, -1.3])
def test_sod_in_a_moving_frame_is_sod_shifted(U):
    """Euler's equations are Galilean invariant: adding U to both velocities of Sod's problem
    leaves p*, rho*_L, rho*_R (Toro Table 4.3) and every wave's kind unchanged and adds U to
    u* and to every wave speed; the profile at xi + U is Sod's at xi with v + U. The ideal-gas
    fan (Toro eq. 4.56: u = 2/(g+1) (c_L + (g-1)/2 u_L + xi)) is checked along the way with the
    characteristic and Riemann invariant of :func:`check_fan`."""
    sod = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA_14, GAMMA_14)
    mov = riemann((1.0, U, 1.0), (0.125, U, 0.1), GAMMA_14, GAMMA_14)
    tol = 6e-6  # Toro's 5 printed decimals
    assert mov.P_star == pytest.approx(TORO["p"], abs=tol)
    assert mov.v_star == pytest.approx(TORO["u"] + U, abs=tol)
    assert mov.wave_kinds == ("rarefaction", "shock")
    # against the solver's own frame-at-rest solution: only round-off of the root (xtol 1e-15)
    assert mov.P_star == pytest.approx(sod.P_star, rel=1e-12)
    assert mov.left_wave.head_speed == pytest.approx(sod.left_wave.head_speed + U, abs=1e-12)
    assert mov.left_wave.tail_speed == pytest.approx(sod.left_wave.tail_speed + U, abs=1e-12)
    assert mov.right_wave.speed == pytest.approx(sod.right_wave.speed + U, abs=1e-12)
    # head: u_L - c_L exactly (c_L = sqrt(1.4))
    assert mov.left_wave.head_speed == pytest.approx(U - math.sqrt(1.4), abs=1e-14)
    xi = np.linspace(-1.5, 2.0, 701)
    a, b = sod.sample(xi), mov.sample(xi + U)
    for q in ("rho", "P", "e"):
        np.testing.assert_allclose(b[q], a[q], rtol=1e-11, atol=1e-13)  # round-off only
    np.testing.assert_allclose(b["v"], a["v"] + U, rtol=1e-11, atol=1e-12)
    w = mov.left_wave
    check_fan(GAMMA_14, mov.sample, np.linspace(w.head_speed, w.tail_speed, 4001)[1:-1], w.sign)


# ============================================================================================
# Impact EOS (stiffened, Mie-Gruneisen, Tillotson): the general Rankine-Hugoniot and
# integrated-isentrope path (docs/equations.md, equations of state for impacts)
# ============================================================================================


def preset(name: str, **override) -> Material:
    return Material.from_dict(name, {"preset": name, **override})


WATER, AIR = preset("water"), preset("air")
AL_MG, CU_MG, AL_T = preset("al-6061-mg"), preset("cu-mg"), preset("al-tillotson")
#: Tillotson aluminium's regime boundaries (docs/equations.md, equations of state for impacts)
T_RHO0, T_EIV, T_ECV = 2.7, 0.03, 0.139


def _st(rho, v, P=None, e=None) -> dict:
    d = {"rho": rho, "v": v}
    if P is not None:
        d["P"] = P
    if e is not None:
        d["e"] = e
    return d


IMPACT_SHOCKS = [
    ("water 10 kbar into water at 1 bar", (WATER, WATER), _st(1.0, 0.0, 1e-2), _st(1.0, 0.0, 1e-6)),
    ("water hits water at 0.1 cm/us", (WATER, WATER), _st(1.0, 0.1, 1e-6), _st(1.0, 0.0, 1e-6)),
    ("copper onto aluminium, 2 km/s", (CU_MG, AL_MG), _st(8.93, 0.2, 0.0), _st(2.703, 0.0, 0.0)),
    ("copper onto aluminium, 10 km/s", (CU_MG, AL_MG), _st(8.93, 1.0, 0.0), _st(2.703, 0.0, 0.0)),
    ("Tillotson Al, 10 km/s (compressed, e* > e_iv)", (AL_T, AL_T), _st(2.7, 1.0, 0.0), _st(2.7, 0.0, 0.0)),
    ("Tillotson Al, hot expanded states collide", (AL_T, AL_T), _st(2.0, 0.3, e=0.2), _st(2.0, -0.3, e=0.2)),
    ("Tillotson Al into Mie-Gruneisen copper", (AL_T, CU_MG), _st(2.7, 0.5, 0.0), _st(8.93, 0.0, 0.0)),
]


@pytest.mark.parametrize("what,mats,left,right", IMPACT_SHOCKS, ids=[c[0] for c in IMPACT_SHOCKS])
def test_impact_eos_shocks_satisfy_rankine_hugoniot(what, mats, left, right):
    sol = riemann(left, right, *mats)
    n_shocks = 0
    for w in (sol.waves[0], sol.waves[2]):
        if w["kind"] != "shock":
            continue
        n_shocks += 1
        mat = mats[0] if w["family"] == "left" else mats[1]
        for r in rh_residuals(mat, w["left"], w["right"], w["speed"]):
            # the root finders work to ~1e-15 relative in rho* and p*: residuals are round-off
            assert abs(r) < 1e-10
        behind = w["right"] if w["family"] == "left" else w["left"]
        ahead = w["left"] if w["family"] == "left" else w["right"]
        assert behind["rho"] > ahead["rho"] and behind["P"] > ahead["P"]  # compressive
        assert p_of(mat, behind["rho"], behind["e"])[0] == pytest.approx(behind["P"], rel=1e-11, abs=1e-13)
    assert n_shocks >= 1
    if what.startswith("Tillotson Al, hot"):
        # the shocked state crosses from the expanded hot regime into compression
        assert sol.rho_star_left > T_RHO0 > left["rho"]


@pytest.mark.parametrize("mat", [AL_MG, CU_MG], ids=["al-6061", "copper"])
@pytest.mark.parametrize("v", [0.05, 0.2, 0.5, 1.0])
def test_mie_gruneisen_principal_hugoniot_is_linear_in_us_up(mat, v):
    """A symmetric impact at v from (rho0, e = 0, P = 0): on the principal Hugoniot the documented
    P_H is exactly U_s = C0 + S u_p (mass u_p = eta U_s and momentum P = rho0 U_s u_p give
    U_s (1 - S eta) = C0), and the Rankine-Hugoniot energy e = P eta/(2 rho0) is e_H, so
    P = P_H. Tolerance: rho* is found to 1e-15 relative, and eta = 1 - rho0/rho* loses
    ~1/eta of that (eta >= 0.04 here), i.e. ~1e-13; 1e-11 leaves a margin."""
    c0, s, rho0 = mat.param("C0"), mat.param("S"), mat.param("rho0")
    sol = riemann((rho0, v, 0.0), (rho0, 0.0, 0.0), mat, mat)
    up = sol.v_star
    assert sol.right_wave.speed == pytest.approx(c0 + s * up, rel=1e-11)
    # the left shock, seen from the projectile: the same line
    assert v - sol.left_wave.speed == pytest.approx(c0 + s * (v - up), rel=1e-11)
    assert sol.P_star == pytest.approx(rho0 * (c0 + s * up) * up, rel=1e-11)


def test_mie_gruneisen_hugoniot_of_two_materials():
    """Copper onto aluminium at 0.2 cm/us: each material's shock lies on its own line, and
    u* matches the impedance match P = rho0_al (C0_al + S_al u*) u*
    = rho0_cu (C0_cu + S_cu (v - u*)) (v - u*), solved here as a quadratic in u*."""
    v = 0.2
    sol = riemann((8.93, v, 0.0), (2.703, 0.0, 0.0), CU_MG, AL_MG)
    # rho_a (C_a + S_a u) u = rho_c (C_c + S_c (v - u)) (v - u): a u^2 + b u + c = 0
    ra, ca, sa, rc, cc, sc = 2.703, 0.524, 1.40, 8.93, 0.394, 1.489
    qa = ra * sa - rc * sc
    qb = ra * ca + rc * cc + 2 * rc * sc * v
    qc = -rc * (cc + sc * v) * v
    u = (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    assert sol.v_star == pytest.approx(u, rel=1e-11)
    assert sol.P_star == pytest.approx(ra * (ca + sa * u) * u, rel=1e-11)


@pytest.mark.parametrize("mat,state,v", [
    (WATER, (1.0, 1e-6), 0.05),
    (AL_MG, (2.703, 0.0), 0.5),
    (CU_MG, (8.93, 0.0), 0.3),
    (AL_T, (2.7, 0.0), 0.5),
    (AL_T, (2.7, 0.0), 1.5),                  # e* = v^2/8 = 0.28 > e_cv (compressed: P_c)
    (AL_T, (2.0, None), 0.2),                 # hot expanded target (e = 0.2 below)
], ids=["water", "al-mg", "cu-mg", "al-tillotson", "al-tillotson 15 km/s", "tillotson hot"])
def test_symmetric_impact_of_impact_eos(mat, state, v):
    rho, p = state
    left = _st(rho, v, p) if p is not None else _st(rho, v, e=0.2)
    right = _st(rho, 0.0, p) if p is not None else _st(rho, 0.0, e=0.2)
    sol = riemann(left, right, mat, mat)
    assert sol.wave_kinds == ("shock", "shock")
    # mirror symmetry in the frame moving at v/2; the root is found to ~1e-15 in p
    assert sol.v_star == pytest.approx(v / 2.0, rel=1e-12)
    assert (sol.left_wave.speed - sol.v_star) == pytest.approx(-(sol.right_wave.speed - sol.v_star), rel=1e-12)
    assert sol.rho_star_left == pytest.approx(sol.rho_star_right, rel=1e-13)
    # Hugoniot energy with u_p = v/2: e* - e = (p* + p)/2 (1/rho - 1/rho*) and
    # u_p^2 = (p* - p)(1/rho - 1/rho*), so e* - e = (v/2)^2/2 (p* + p)/(p* - p)
    pk = sol.right.P
    expect = (v / 2.0) ** 2 / 2.0 * (sol.P_star + pk) / (sol.P_star - pk)
    assert sol.e_star_right - sol.right.e == pytest.approx(expect, rel=1e-11)


IMPACT_FANS = [
    ("water, both sides", WATER, _st(1.0, -0.005, 1e-2), _st(1.0, 0.005, 1e-2), None),
    ("al-6061 MG tension", AL_MG, _st(2.703, -0.02, 0.0), _st(2.703, 0.02, 0.0), None),
    ("copper MG from compression", CU_MG, _st(9.5, -0.05, e=0.0), _st(9.5, 0.05, e=0.0), None),
    ("Tillotson compressed -> expanded cold", AL_T, _st(2.9, -0.1, e=0.0), _st(2.9, 0.1, e=0.0), "cold"),
    ("Tillotson between e_iv and e_cv", AL_T, _st(2.0, -0.05, e=0.1), _st(2.0, 0.05, e=0.1), "between"),
    ("Tillotson expanded hot", AL_T, _st(2.0, -0.05, e=0.2), _st(2.0, 0.05, e=0.2), "hot"),
]


@pytest.mark.parametrize("what,mat,left,right,regime", IMPACT_FANS, ids=[c[0] for c in IMPACT_FANS])
def test_impact_eos_rarefaction_invariants_on_both_sides(what, mat, left, right, regime):
    """Receding states: two fans, each with xi = u -/+ c, the Riemann invariant and the
    isentrope constant (:func:`check_fan`), in the Tillotson regime named."""
    sol = riemann(left, right, mat, mat)
    assert sol.wave_kinds == ("rarefaction", "rarefaction")
    for w in (sol.left_wave, sol.right_wave):
        xi = np.linspace(w.head_speed, w.tail_speed, 4001)[1:-1]
        check_fan(mat, sol.sample, xi, w.sign)
        s = sol.sample(xi)
        if regime == "cold":  # starts compressed, ends expanded with e <= e_iv
            assert s["rho"].max() > T_RHO0 > s["rho"].min() and s["e"].max() <= T_EIV
        elif regime == "between":
            assert s["rho"].max() < T_RHO0 and T_EIV < s["e"].min() and s["e"].max() < T_ECV
        elif regime == "hot":
            assert s["rho"].max() < T_RHO0 and s["e"].min() > T_ECV


def test_stiffened_gas_with_zero_p_inf_is_the_ideal_gas_exactly():
    """Sod with a stiffened gas of P_inf = 0 (integrated isentrope) against the ideal gas (closed
    forms): the same solution to the ODE tolerance (rtol 1e-13) and spline inversion (~1e-13)."""
    stiff = Material("air", "stiffened", (("gamma", 1.4), ("P_inf", 0.0)))
    a = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), GAMMA_14, GAMMA_14)
    b = riemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), stiff, stiff)
    assert b.wave_kinds == a.wave_kinds == ("rarefaction", "shock")
    assert b.P_star == pytest.approx(a.P_star, rel=1e-11)
    assert b.v_star == pytest.approx(a.v_star, rel=1e-11)
    assert b.right_wave.speed == pytest.approx(a.right_wave.speed, rel=1e-11)
    xi = np.linspace(-1.5, 2.0, 1401)
    sa, sb = a.sample(xi), b.sample(xi)
    for q in ("rho", "v", "P", "e"):
        np.testing.assert_allclose(sb[q], sa[q], rtol=1e-9, atol=1e-12)


def _stiff_f(p, rho, pk, g, pinf):
    """Stiffened gas = ideal gas in pbar = p + P_inf (the P_inf terms cancel in the energy
    jump): Toro eqs. 4.6-4.7 with pbar, c^2 = gamma pbar_K / rho_K."""
    pb, pbk = p + pinf, pk + pinf
    if p > pk:
        A, B = 2.0 / ((g + 1.0) * rho), (g - 1.0) / (g + 1.0) * pbk
        return (pb - pbk) * math.sqrt(A / (pb + B))
    c = math.sqrt(g * pbk / rho)
    return 2.0 * c / (g - 1.0) * ((pb / pbk) ** ((g - 1.0) / (2.0 * g)) - 1.0)


def test_water_against_air_matches_the_stiffened_closed_form():
    """Water at 10 kbar against air at 1 bar (a water-air shock tube): p*, u* and the star
    densities against the closed form solved here, and the water fan against the ideal-gas fan
    in pbar (Toro eq. 4.56 with pbar): the integrated isentrope must reproduce both."""
    from scipy.optimize import brentq

    (rl, pl), (rr, pr) = (1.0, 1e-2), (1.2e-3, 1e-6)
    gw, pinf, ga = 4.4, 6e-3, 1.4
    p = brentq(lambda q: _stiff_f(q, rl, pl, gw, pinf) + _stiff_f(q, rr, pr, ga, 0.0), 1e-9, 1e-2, xtol=1e-20, rtol=1e-15)
    u = -_stiff_f(p, rl, pl, gw, pinf)  # u* = u_L - f_L
    sol = riemann((rl, 0.0, pl), (rr, 0.0, pr), WATER, AIR)
    assert sol.wave_kinds == ("rarefaction", "shock")
    # ODE isentrope (rtol 1e-13) against the closed form: 1e-10 relative
    assert sol.P_star == pytest.approx(p, rel=1e-10)
    assert sol.v_star == pytest.approx(u, rel=1e-10)
    assert sol.rho_star_left == pytest.approx(rl * ((p + pinf) / (pl + pinf)) ** (1.0 / gw), rel=1e-10)
    q = (ga - 1.0) / (ga + 1.0)
    assert sol.rho_star_right == pytest.approx(rr * (p / pr + q) / (q * p / pr + 1.0), rel=1e-10)
    # the fan: rho = rho_L B^(2/(g-1)), B = 2/(g+1) - (g-1)/((g+1) c_L) xi (u_L = 0, left family)
    w = sol.left_wave
    cl = math.sqrt(gw * (pl + pinf) / rl)
    assert w.head_speed == pytest.approx(-cl, rel=1e-13)
    xi = np.linspace(w.head_speed, w.tail_speed, 801)[1:-1]
    base = 2.0 / (gw + 1.0) - (gw - 1.0) / ((gw + 1.0) * cl) * xi
    s = sol.sample(xi)
    np.testing.assert_allclose(s["rho"], rl * base ** (2.0 / (gw - 1.0)), rtol=1e-9)
    np.testing.assert_allclose(s["v"], 2.0 / (gw + 1.0) * (cl + xi), rtol=1e-9, atol=1e-12 * cl)


def test_state_past_the_mie_gruneisen_pole_is_refused_by_the_exact_solver():
    with pytest.raises(ExactError) as err:
        riemann(_st(2.703 / 0.25, 0.0, e=0.0), _st(2.703, 0.0, 0.0), AL_MG, AL_MG)
    assert "sound speed squared" in str(err.value) and "\n" not in str(err.value)


def test_tillotson_tension_past_the_spinodal_cavitates():
    """Receding at -+0.5 cm/us asks for more tension than the cold isentrope holds before
    c^2 = 0 (at P ~ -0.15 Mbar, rho ~ 1.9): no solution, a one-line error."""
    with pytest.raises(ExactError) as err:
        riemann((2.7, -0.5, 0.0), (2.7, 0.5, 0.0), AL_T, AL_T)
    assert "cavitat" in str(err.value) and "\n" not in str(err.value)


def test_tillotson_release_across_e_cv_has_no_simple_wave():
    """For rho < rho0, Tillotson's c^2 jumps at e = e_cv (the blend's slope
    (P_e - P_c)/(e_cv - e_iv) enters dP/de below e_cv only): at rho = 2.0 it is 17% higher just
    below e_cv than just above. A release from the hot regime through e_cv therefore has a
    non-monotone characteristic speed; the solver says so rather than sample a wrong fan."""
    k, r = material_table([AL_T])
    below = eos.sound_speed2(int(k[0]), r[0], 2.0, T_ECV - 1e-9)
    above = eos.sound_speed2(int(k[0]), r[0], 2.0, T_ECV + 1e-9)
    assert below > 1.1 * above
    with pytest.raises(ExactError) as err:
        riemann(_st(2.2, -0.1, e=0.15), _st(2.2, 0.1, e=0.15), AL_T, AL_T)
    assert "not monotone" in str(err.value) and "\n" not in str(err.value)
