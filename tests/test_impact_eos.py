"""Impact equations of state (docs/equations.md, equations of state for impacts): stiffened gas,
Mie-Gruneisen, Tillotson, in the Numba layer (pipeline.sph.eos), their validation, the named
materials (pipeline.materials) and a state outside an EOS's domain failing the run.

Expected values come from the formulas of docs/equations.md written out again here (``spec_p``), from hand
computations at reference states, and from finite differences of ``spec_p`` along the isentrope
``de = P/rho^2 drho`` (first law with ds = 0), integrated by RK4: never from the code's
``sound_speed2``.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from _physics_helpers import make_case, material, run_config
from pipeline import cases, materials
from pipeline.config import EOS_CODE, Case, ConfigError, Material, Region, material_table
from pipeline.sph import eos

# docs/equations.md, equations of state for impacts parameter sets (cm, g, us, Mbar; energies in Mbar cm^3/g), typed from that section
WATER = dict(gamma=4.4, P_inf=6e-3)
AL_MG = dict(rho0=2.703, C0=0.524, S=1.40, Gamma0=1.97)
CU_MG = dict(rho0=8.93, C0=0.394, S=1.489, Gamma0=2.02)
AL_T = dict(rho0=2.7, A=0.752, B=0.65, a=0.5, b=1.63, alpha=5.0, beta=5.0, e0=0.05, e_iv=0.03, e_cv=0.139)


# ----------------------------------------------------------------------------------------------
# The pressures of docs/equations.md, written out again
# ----------------------------------------------------------------------------------------------


def _till_pc(p, rho, e):
    eta = rho / p["rho0"]
    mu = eta - 1.0
    om = e / (p["e0"] * eta**2) + 1.0
    return (p["a"] + p["b"] / om) * rho * e + p["A"] * mu + p["B"] * mu**2


def _till_pe(p, rho, e):
    eta = rho / p["rho0"]
    mu = eta - 1.0
    om = e / (p["e0"] * eta**2) + 1.0
    z = p["rho0"] / rho - 1.0
    return p["a"] * rho * e + (p["b"] * rho * e / om + p["A"] * mu * math.exp(-p["beta"] * z)) * math.exp(-p["alpha"] * z**2)


def spec_p(kind: str, p: dict, rho: float, e: float) -> float:
    if kind == "stiffened":
        return (p["gamma"] - 1.0) * rho * e - p["gamma"] * p["P_inf"]
    if kind == "mie-gruneisen":
        eta = 1.0 - p["rho0"] / rho
        ph = p["rho0"] * p["C0"] ** 2 * eta / (1.0 - p["S"] * eta) ** 2
        eh = ph * eta / (2.0 * p["rho0"])
        return ph + p["Gamma0"] * p["rho0"] * (e - eh)
    assert kind == "tillotson"
    if rho >= p["rho0"] or e <= p["e_iv"]:
        return _till_pc(p, rho, e)
    if e >= p["e_cv"]:
        return _till_pe(p, rho, e)
    return ((e - p["e_iv"]) * _till_pe(p, rho, e) + (p["e_cv"] - e) * _till_pc(p, rho, e)) / (p["e_cv"] - p["e_iv"])


def isentrope_e(kind: str, p: dict, rho: float, e: float, rho_to: float, steps: int = 64) -> float:
    """``e`` at ``rho_to`` along ``de/drho = P/rho^2`` by RK4 (error ~ (d/steps)^4: nil)."""
    f = lambda r, u: spec_p(kind, p, r, u) / (r * r)  # noqa: E731
    h = (rho_to - rho) / steps
    r, u = rho, e
    for _ in range(steps):
        k1 = f(r, u)
        k2 = f(r + h / 2, u + h / 2 * k1)
        k3 = f(r + h / 2, u + h / 2 * k2)
        k4 = f(r + h, u + h * k3)
        u += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        r += h
    return u


def row(kind: str, par: dict) -> tuple[int, np.ndarray]:
    k, table = material_table([material("x", kind, **par)])
    return int(k[0]), table[0]


# (kind, parameters, rho, e, what): every new kind compressed and expanded, each Tillotson regime
# well inside it (the isentrope moves e by ~P/rho^2 * 1e-4 rho ~ 1e-5 at most, far less than the
# distance to e_iv, e_cv or rho0)
STATES = [
    ("stiffened", WATER, 1.0, 7.8e-3, "water near 1 bar"),
    ("stiffened", WATER, 1.2, 0.012, "water compressed"),
    ("stiffened", WATER, 0.9, 7.0e-3, "water in tension, P > -P_inf"),
    ("stiffened", dict(gamma=1.4, P_inf=0.0), 0.125, 2.0, "P_inf = 0: an ideal gas"),
    ("mie-gruneisen", AL_MG, 2.703, 0.0, "aluminium reference state"),
    ("mie-gruneisen", AL_MG, 3.5, 0.03, "aluminium shocked (eta 0.23)"),
    ("mie-gruneisen", AL_MG, 2.5, 0.001, "aluminium in tension"),
    ("mie-gruneisen", CU_MG, 11.0, 0.05, "copper shocked (eta 0.19)"),
    ("tillotson", AL_T, 3.2, 0.02, "compressed"),
    ("tillotson", AL_T, 3.2, 0.3, "compressed and hot"),
    ("tillotson", AL_T, 2.4, 0.01, "expanded cold (e < e_iv)"),
    ("tillotson", AL_T, 2.2, 0.08, "expanded, between e_iv and e_cv"),
    ("tillotson", AL_T, 1.5, 0.5, "expanded hot (e > e_cv)"),
    ("tillotson", AL_T, 0.3, 2.0, "vapour (e > e_cv, rho = 0.11 rho0)"),
]
IDS = [f"{s[0]}: {s[4]}" for s in STATES]


@pytest.mark.parametrize("kind,par,rho,e,what", STATES, ids=IDS)
def test_pressure_is_the_spec_formula(kind, par, rho, e, what):
    k, r = row(kind, par)
    got = eos.pressure(k, r, rho, e)
    want = spec_p(kind, par, rho, e)
    # the same formula, terms evaluated in another order: a few ulps of the largest term
    # (P_H, rho0 Gamma0 e, A mu, ... are all <= ~10 in these units)
    assert abs(got - want) <= 1e-14 * (1.0 + abs(want) + 10.0), (got, want)


@pytest.mark.parametrize("kind,par,rho,e,what", STATES, ids=IDS)
def test_c2_is_the_isentropic_derivative_of_pressure(kind, par, rho, e, what):
    """c^2 = (dP/drho)_s by a central difference of the documented P along the isentrope."""
    k, r = row(kind, par)
    c2 = eos.sound_speed2(k, r, rho, e)
    d = 1e-4 * rho
    pp = spec_p(kind, par, rho + d, isentrope_e(kind, par, rho, e, rho + d))
    pm = spec_p(kind, par, rho - d, isentrope_e(kind, par, rho, e, rho - d))
    fd = (pp - pm) / (2 * d)
    # central difference: truncation (d/rho)^2 * (rho^2 P'''/P') ~ 1e-8 relative for these
    # smooth pressures (exponentials of z <= 8 in the vapour state: still < 1e-7); round-off
    # eps * |P| / d ~ 1e-12 relative to c^2
    assert c2 > 0.0
    assert abs(c2 - fd) <= 1e-7 * abs(fd), (c2, fd)


@pytest.mark.parametrize("kind,par,rho,e,what", STATES + [
    ("tillotson", AL_T, 2.9, -0.005, "compressed, e < 0 (root below e = 0)"),
    ("tillotson", AL_T, 2.5, 0.0, "expanded cold at e = 0"),
    ("tillotson", AL_T, 2.2, 0.03, "expanded at e = e_iv"),
    ("tillotson", AL_T, 2.2, 0.139, "expanded at e = e_cv"),
], ids=IDS + ["tillotson: e < 0", "tillotson: e = 0", "tillotson: e = e_iv", "tillotson: e = e_cv"])
def test_energy_from_pressure_inverts_pressure(kind, par, rho, e, what):
    k, r = row(kind, par)
    p = spec_p(kind, par, rho, e)
    back = eos.energy_from_pressure(k, r, rho, p)
    # closed forms: a few ulps; Tillotson's Newton solve converges to a bracket of 4 ulps in e,
    # and P has slope >= a rho = O(1) in e, so P(e) is matched to ~1e-16 * max(P, 1)
    assert abs(back - e) <= 1e-12 * (1e-3 + abs(e)), (back, e)


def test_stiffened_gas_with_zero_p_inf_is_the_ideal_gas_bit_for_bit():
    """P_inf = 0: the same floating-point operations as the ideal gas (docs/equations.md, equations of state for impacts)."""
    ks, rs = row("stiffened", dict(gamma=1.4, P_inf=0.0))
    ki, ri = row("ideal", dict(gamma=1.4))
    for rho, e in ((1.0, 2.5), (0.125, 2.0), (3.7, 1e-3), (1e-3, 40.0)):
        assert eos.pressure(ks, rs, rho, e) == eos.pressure(ki, ri, rho, e)
        assert eos.sound_speed2(ks, rs, rho, e) == eos.sound_speed2(ki, ri, rho, e)
        p = eos.pressure(ki, ri, rho, e)
        assert eos.energy_from_pressure(ks, rs, rho, p) == eos.energy_from_pressure(ki, ri, rho, p)


def test_stiffened_gas_sound_speed_closed_form():
    """docs/equations.md, equations of state for impacts: c^2 = gamma (P + P_inf)/rho. Water at 1 g/cm^3 and 1 bar (1e-6 Mbar):
    c^2 = 4.4 (1e-6 + 6e-3) = 0.0264044, c = 1625 m/s."""
    k, r = row("stiffened", WATER)
    e = eos.energy_from_pressure(k, r, 1.0, 1e-6)
    assert e == pytest.approx((1e-6 + 4.4 * 6e-3) / 3.4, rel=1e-15)
    assert eos.sound_speed2(k, r, 1.0, e) == pytest.approx(4.4 * (1e-6 + 6e-3), rel=1e-14)


@pytest.mark.parametrize("par", [AL_MG, CU_MG])
def test_mie_gruneisen_reference_and_hugoniot(par):
    """At rho0, e = 0: P = 0 and c = C0 (eta = 0: dP_H/deta = rho0 C0^2, so dP/drho = C0^2).
    On the reference curve e = e_H(rho): P = P_H = rho0 C0^2 eta/(1 - S eta)^2."""
    k, r = row("mie-gruneisen", par)
    rho0, c0, s = par["rho0"], par["C0"], par["S"]
    assert eos.pressure(k, r, rho0, 0.0) == 0.0
    assert eos.sound_speed2(k, r, rho0, 0.0) == pytest.approx(c0**2, rel=1e-14)
    for eta in (0.05, 0.2, 0.5):
        rho = rho0 / (1.0 - eta)
        ph = rho0 * c0**2 * eta / (1.0 - s * eta) ** 2
        eh = ph * eta / (2.0 * rho0)
        assert eos.pressure(k, r, rho, eh) == pytest.approx(ph, rel=1e-13)


def test_tillotson_reference_state_and_regime_joins():
    """At rho0, e = 0: P = 0, c^2 = A/rho0 (hand: 0.752/2.7). P is continuous across every
    regime boundary (rho = rho0; e = e_iv and e = e_cv for rho < rho0), and so is c^2 across
    rho = rho0 (there z = mu = 0 makes P_e and P_c agree to first order in rho)."""
    k, r = row("tillotson", AL_T)
    assert eos.pressure(k, r, 2.7, 0.0) == 0.0
    assert eos.sound_speed2(k, r, 2.7, 0.0) == pytest.approx(0.752 / 2.7, rel=1e-14)
    d = 1e-9
    for rho in (2.0, 2.4, 2.69):
        for eb in (0.03, 0.139):
            # P has slope dP/de = O(1) and a kink: a jump larger than ~1e-8 would be a bug
            assert abs(eos.pressure(k, r, rho, eb + d) - eos.pressure(k, r, rho, eb - d)) < 1e-8
    for e in (0.0, 0.02, 0.1, 0.3):
        lo, hi = 2.7 * (1 - d), 2.7 * (1 + d)
        assert abs(eos.pressure(k, r, hi, e) - eos.pressure(k, r, lo, e)) < 1e-8
        # c^2 has a bounded slope in rho: O(1) * 2.7e-9 difference at most
        assert abs(eos.sound_speed2(k, r, hi, e) - eos.sound_speed2(k, r, lo, e)) < 1e-7


# ----------------------------------------------------------------------------------------------
# Outside the domain: c^2 <= 0 and a reason in words
# ----------------------------------------------------------------------------------------------


def test_mie_gruneisen_past_eta_one_over_s_is_outside():
    k, r = row("mie-gruneisen", AL_MG)
    rho = 2.703 / (1.0 - 0.73)  # eta = 0.73 >= 1/S = 0.714
    assert eos.sound_speed2(k, r, rho, 0.0) <= 0.0
    assert eos.domain_reason(k, r, rho, 0.0) == "Mie-Gruneisen compression eta = 0.73 >= 1/S = 0.714"
    # just inside: c^2 > 0 (P_H grows without bound towards the pole) and no reason
    rho_in = 2.703 / (1.0 - 0.70)
    assert eos.sound_speed2(k, r, rho_in, 0.0) > 0.0
    assert eos.domain_reason(k, r, rho_in, 0.0) == ""
    assert eos.max_density(k, r) == pytest.approx(2.703 * 1.4 / 0.4, rel=1e-15)


def test_tillotson_cold_expanded_spinodal():
    """rho = 0.3 rho0, e = 0 (P_c regime, omega = 1), by hand: mu = -0.7,
    P = A mu + B mu^2 = -0.20790, dP/drho = (A + 2 B mu)/rho0 = -0.058519,
    dP/de = rho (a + b) = 1.72530, c^2 = dP/drho + P/rho^2 dP/de = -0.60522 < 0."""
    k, r = row("tillotson", AL_T)
    rho = 0.81
    mu = -0.7
    p = 0.752 * mu + 0.65 * mu**2
    c2 = (0.752 + 2 * 0.65 * mu) / 2.7 + p / rho**2 * rho * (0.5 + 1.63)
    assert eos.sound_speed2(k, r, rho, 0.0) == pytest.approx(c2, rel=1e-12)
    reason = eos.domain_reason(k, r, rho, 0.0)
    assert reason.startswith("c^2 = -0.605 <= 0 (Tillotson expanded cold")
    assert "\n" not in reason


def test_tillotson_negative_omega_is_outside():
    k, r = row("tillotson", AL_T)
    e = -0.06  # omega = e/(e0 eta^2) + 1 = -0.2 at rho = rho0
    assert eos.sound_speed2(k, r, 2.7, e) <= 0.0
    assert np.isfinite(eos.pressure(k, r, 2.7, e))
    assert eos.domain_reason(k, r, 2.7, e).startswith("Tillotson omega = e/(e0 eta^2) + 1 = -0.2 <= 0")


def test_stiffened_below_minus_p_inf_and_ideal_cold_reasons():
    k, r = row("stiffened", WATER)
    e = 1e-3  # P = 3.4e-3 - 2.64e-2 < -P_inf
    assert eos.sound_speed2(k, r, 1.0, e) <= 0.0
    assert "stiffened gas P = -0.023 <= -P_inf = -0.006" in eos.domain_reason(k, r, 1.0, e)
    ki, ri = row("ideal", dict(gamma=1.4))
    assert "ideal gas e = -1 <= 0" in eos.domain_reason(ki, ri, 1.0, -1.0)


FAILURE_FORMAT = re.compile(r".+ at t=\S+ \(step \d+\)")


def _failed_with_c2(ds):
    assert ds.attrs["status"] == "failed"
    failure = str(ds.attrs["failure"])
    assert FAILURE_FORMAT.fullmatch(failure), failure
    assert "c^2" in failure or "sound" in failure.lower(), failure
    for name in ("x", "v", "rho", "P", "e", "h"):
        assert np.all(np.isfinite(ds[name].values)), name
    return failure


def test_mie_gruneisen_state_past_its_domain_fails_the_run():
    """A slab given at eta = 0.75 > 1/S: the run reports failure at step 0, it does not crash."""
    from pipeline.oned.solver import run_case

    mats = (material("al", "mie-gruneisen", **AL_MG),)
    case = make_case("past-pole", mats, (Region(0.0, 0.2, "al", rho=2.703 / 0.25, e=0.0),),
                     spacing=0.01, t_end=0.001)
    ds = run_case(run_config(case, layout="equal-spacing"), progress=False)
    failure = _failed_with_c2(ds)
    assert "(step 0)" in failure
    # the reason names the domain's limit (eta = 1 - rho0/rho = 0.75, 1/S = 1/1.4 = 0.714)
    assert failure.startswith("squared sound speed c^2 <= 0 at particle 0 (material al, x=0.005): "
                              "Mie-Gruneisen compression eta = 0.75 >= 1/S = 0.714 at t=0"), failure


def test_tillotson_state_past_the_spinodal_fails_the_run():
    """A cold aluminium slab at rho = 0.3 rho0 (c^2 = -0.605 by hand, above): failure at
    step 0. (Receding halves do not reach the spinodal mid-run in SPH: with v = -+0.05 ... 0.5
    the particles detach at P ~ -0.07 ... -0.12 Mbar, before the exact isentrope's c^2 = 0
    near -0.15 Mbar.)"""
    from pipeline.oned.solver import run_case

    mats = (material("al", "tillotson", **AL_T),)
    case = make_case("spall", mats, (Region(0.0, 0.2, "al", rho=0.81, e=0.0),), spacing=0.01, t_end=0.001)
    ds = run_case(run_config(case, layout="equal-spacing"), progress=False)
    failure = _failed_with_c2(ds)
    assert "(step 0)" in failure
    # c^2 = -0.605 by hand (test_tillotson_cold_expanded_spinodal), named in the reason
    assert ": c^2 = -0.605 <= 0 (Tillotson expanded cold" in failure, failure


def test_stiffened_p_inf_zero_run_is_the_ideal_gas_run_bit_for_bit():
    """A small shock tube run once with an ideal gas and once with a stiffened gas of
    P_inf = 0: every stored array is identical (same EOS operations, same kernel)."""
    from pipeline.oned.solver import run_case

    out = []
    for kind, par in (("ideal", dict(gamma=1.4)), ("stiffened", dict(gamma=1.4, P_inf=0.0))):
        mats = (material("gas", kind, **par),)
        regions = (Region(0.0, 0.5, "gas", rho=1.0, P=1.0), Region(0.5, 1.0, "gas", rho=0.5, P=0.1))
        case = make_case("tube", mats, regions, spacing=0.01, t_end=0.02)
        out.append(run_case(run_config(case, layout="equal-spacing", snapshots=2), progress=False))
    a, b = out
    assert a.attrs["status"] == b.attrs["status"] == "ok"
    for name in ("x", "v", "rho", "P", "e", "h", "total_energy", "momentum"):
        if name in a:
            assert np.array_equal(a[name].values, b[name].values), name


# ----------------------------------------------------------------------------------------------
# Validation: one-line ConfigErrors
# ----------------------------------------------------------------------------------------------

BAD = [
    ("stiffened", dict(WATER, P_inf=-1e-3), "P_inf"),
    ("stiffened", dict(WATER, gamma=1.0), "gamma"),
    ("mie-gruneisen", dict(AL_MG, S=0.0), "S"),
    ("mie-gruneisen", dict(AL_MG, S=-1.4), "S"),
    ("mie-gruneisen", dict(AL_MG, C0=0.0), "C0"),
    ("mie-gruneisen", dict(AL_MG, rho0=-2.7), "rho0"),
    ("mie-gruneisen", dict(AL_MG, Gamma0=0.0), "Gamma0"),
    ("tillotson", dict(AL_T, e_cv=0.03), "e_cv"),
    ("tillotson", dict(AL_T, e_cv=0.01), "e_cv"),
    ("tillotson", dict(AL_T, rho0=0.0), "rho0"),
    ("tillotson", dict(AL_T, e0=0.0), "e0"),
    ("tillotson", dict(AL_T, a=0.0), "a"),
    ("tillotson", dict(AL_T, A=-0.7), "A"),
    ("tillotson", dict(AL_T, alpha=-5.0), "alpha"),
]


@pytest.mark.parametrize("kind,par,key", BAD, ids=[f"{k}.{key}={p[key]}" for k, p, key in BAD])
def test_bad_parameters_are_refused_in_one_line(kind, par, key):
    with pytest.raises(ConfigError) as err:
        Material.from_dict("slab", {"eos": kind, **par})
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"materials.slab.{key}: got "), msg
    assert "allowed" in msg


def test_missing_and_unknown_parameters_are_refused():
    with pytest.raises(ConfigError, match=r"materials.w: EOS 'stiffened' needs parameters gamma, P_inf; missing P_inf"):
        Material.from_dict("w", {"eos": "stiffened", "gamma": 4.4})
    with pytest.raises(ConfigError, match=r"materials.w.Pinf: unknown key"):
        Material.from_dict("w", {"eos": "stiffened", "gamma": 4.4, "Pinf": 0.0, "P_inf": 0.0})


# ----------------------------------------------------------------------------------------------
# Named materials
# ----------------------------------------------------------------------------------------------

SPEC_PRESETS = {
    "water": ("stiffened", WATER),
    "air": ("ideal", dict(gamma=1.4)),
    "al-6061-mg": ("mie-gruneisen", AL_MG),
    "cu-mg": ("mie-gruneisen", CU_MG),
    "al-tillotson": ("tillotson", AL_T),
    "al-polynomial": ("polynomial", cases.BUILTIN["test3"]["materials"]["aluminium"]),
    "light-polynomial": ("polynomial", cases.BUILTIN["test3"]["materials"]["light"]),
}


@pytest.mark.parametrize("name", list(SPEC_PRESETS))
def test_presets_hold_the_reference_values(name):
    kind, par = SPEC_PRESETS[name]
    m = Material.from_dict("m", {"preset": name})
    assert m.eos == kind
    assert m.to_dict() == {"eos": kind, **{k: v for k, v in par.items() if k != "eos"}}
    pre = materials.get(name)
    assert pre.source and pre.rho_ref > 0.0
    # at the reference density and 1 bar (1e-6 Mbar) the material is a valid state
    k, r = material_table([m])
    e = eos.energy_from_pressure(k[0], r[0], pre.rho_ref, 1e-6)
    assert eos.sound_speed2(k[0], r[0], pre.rho_ref, e) > 0.0


def test_the_shipped_set_is_complete():
    assert set(materials.names()) == set(SPEC_PRESETS)


def test_preset_with_an_override_resolves_at_load_time():
    """{preset: al-6061-mg, Gamma0: 2.0}: the canonical case holds the resolved parameters, so
    the run is the same run (same run_id) as the one written out in full."""
    def case(mat):
        return {"materials": {"plate": mat},
                "regions": [{"x0": 0.0, "x1": 1.0, "material": "plate", "rho": 2.703, "P": 0.0}],
                "t_end": 0.1, "spacing": 0.01, "mass": 0.027}

    by_preset = Case.from_dict("u", case({"preset": "al-6061-mg", "Gamma0": 2.0}))
    in_full = Case.from_dict("u", case({"eos": "mie-gruneisen", "rho0": 2.703, "C0": 0.524, "S": 1.40, "Gamma0": 2.0}))
    assert by_preset.to_dict()["materials"]["plate"] == {"eos": "mie-gruneisen", "rho0": 2.703, "C0": 0.524,
                                                          "S": 1.40, "Gamma0": 2.0}
    assert run_config(by_preset).run_id == run_config(in_full).run_id
    assert "preset" not in run_config(by_preset).to_json()


@pytest.mark.parametrize("entry,pattern", [
    ({"preset": "unobtainium"}, r"materials.m.preset: got 'unobtainium'; allowed: water, air, al-6061-mg, cu-mg, "
                                r"al-tillotson, al-polynomial, light-polynomial"),
    ({"preset": "al-6061-mg", "gamma": 1.4}, r"materials.m.gamma: unknown key; allowed keys are C0, Gamma0, S, preset, rho0"),
    ({"preset": "al-6061-mg", "eos": "ideal"}, r"materials.m.eos: unknown key"),
    ({"preset": "al-6061-mg", "S": -1.0}, r"materials.m.S: got -1.0; allowed: a number > 0"),
    ({"preset": "al-tillotson", "e_cv": 0.01}, r"materials.m.e_cv: got 0.01; allowed: a number > e_iv = 0.03"),
])
def test_bad_preset_entries_are_refused_in_one_line(entry, pattern):
    with pytest.raises(ConfigError, match=pattern) as err:
        Material.from_dict("m", entry)
    assert "\n" not in str(err.value)


# ----------------------------------------------------------------------------------------------
# The solver with the impact EOS: a run reaches the exact star state
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("what,mats,regions", [
    ("copper onto aluminium (Mie-Gruneisen), 2 km/s",
     (material("cu", "mie-gruneisen", **CU_MG), material("al", "mie-gruneisen", **AL_MG)),
     (Region(0.0, 0.5, "cu", rho=8.93, v=0.2, P=0.0), Region(0.5, 1.0, "al", rho=2.703, P=0.0))),
    ("aluminium onto aluminium (Tillotson), 5 km/s",
     (material("a", "tillotson", **AL_T), material("b", "tillotson", **AL_T)),
     (Region(0.0, 0.5, "a", rho=2.7, v=0.5, P=0.0), Region(0.5, 1.0, "b", rho=2.7, P=0.0))),
], ids=["cu-al-mg", "al-al-tillotson"])
def test_impact_run_reaches_the_exact_star_pressure(what, mats, regions):
    """200 particles, t = 0.3 us: between the two shocks (3 kernel widths, 0.05 cm, away from
    each shock and from the contact) the SPH pressure is the exact p* of the two-material
    Riemann problem. Measured: within 0.3 % (Mie-Gruneisen) and 0.07 % (Tillotson); 1 % is
    three times the post-shock ringing of SPH with the default viscosity at this resolution,
    while a wrong Hugoniot fails (aluminium's S 10 % high moves p* by 1.8 %; Tillotson's B 50 %
    high by 3.4 %). Energy is conserved by the scheme."""
    from _physics_helpers import energy_drift
    from pipeline.exact import riemann
    from pipeline.oned.solver import run_case

    t = 0.3
    case = make_case("impact", mats, regions, spacing=0.005, t_end=t)
    ds = run_case(run_config(case, layout="equal-spacing", snapshots=2), progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]
    sol = riemann(*[dict(rho=r.rho, v=r.v, P=r.P) for r in regions], *mats)
    assert sol.wave_kinds == ("shock", "shock")
    x = ds["x"].isel(time=-1).values
    p = ds["P"].isel(time=-1).values
    x_l, x_c, x_r = (0.5 + s * t for s in (sol.left_wave.speed, sol.v_star, sol.right_wave.speed))
    plateau = (x > x_l + 0.05) & (x < x_r - 0.05) & (np.abs(x - x_c) > 0.05)
    assert plateau.sum() >= 20
    assert np.max(np.abs(p[plateau] / sol.P_star - 1.0)) < 0.01
    # kdk with dt = 1e-4: the drift is round-off plus O(dt^2) (measured < 3e-7)
    assert energy_drift(ds) < 1e-5


def test_eval_material_fills_each_material_with_its_own_eos():
    """Six materials of the six kinds interleaved: eval_material (one loop per kind) writes,
    for the particles of material k only, exactly what pressure/sound_speed2 give."""
    mats = [material("b", "barotropic", rho0=1.0, Ma=1.0), material("i", "ideal", gamma=1.4),
            material("p", "polynomial", **{k: v for k, v in cases.BUILTIN["test3"]["materials"]["aluminium"].items() if k != "eos"}),
            material("s", "stiffened", **WATER), material("m", "mie-gruneisen", **AL_MG),
            material("t", "tillotson", **AL_T)]
    kinds, par = material_table(mats)
    n = 60
    mat = np.arange(n, dtype=np.int64) % 6
    rho = np.linspace(2.6, 3.1, n)
    e = np.linspace(0.01, 0.2, n)
    P, c2 = np.full(n, np.nan), np.full(n, np.nan)
    for k in range(6):
        before = P.copy()
        eos.eval_material(kinds[k], par[k], k, mat, rho, e, P, c2)
        others = mat != k
        assert np.array_equal(P[others], before[others], equal_nan=True)  # untouched
    want_p = [eos.pressure(kinds[m], par[m], r, x) for m, r, x in zip(mat, rho, e)]
    want_c2 = [eos.sound_speed2(kinds[m], par[m], r, x) for m, r, x in zip(mat, rho, e)]
    assert np.array_equal(P, want_p) and np.array_equal(c2, want_c2)
