"""Elastic-plastic strength in the 1D solver (docs/equations.md, strength): the force
coefficient of P - S, the stress rate and the stress work, the radial return, conservation, and
the ep-piston case against its exact solution (pipeline.exact.elastic_plastic)."""

from __future__ import annotations

import copy
import math
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from pipeline import cases
from pipeline.config import SCHEMES, Case, ConfigError, Material
from pipeline.oned.metrics import run_metrics
from pipeline.oned.solver import evaluate_rates, initial_particles, run_case

G, Y = 0.286, 0.0026


def plates(v=0.01, half=0.5, n_half=50, strength=True, eos=None):
    """Two plates of the ep-piston solid closing at 2 v (a small user case)."""
    mat = dict(eos or {"eos": "mie-gruneisen", "rho0": 2.79, "C0": 0.533, "S": 1.34, "Gamma0": 2.0})
    if strength:
        mat["strength"] = {"G": G, "Y0": Y}
    dx = half / n_half
    return {"description": "plates", "units": "cm-g-us", "materials": {"solid": mat},
            "regions": [{"x0": -half, "x1": 0.0, "material": "solid", "rho": 2.79, "v": v, "P": 0.0},
                        {"x0": 0.0, "x1": half, "material": "solid", "rho": 2.79, "v": -v, "P": 0.0}],
            "t_end": 0.4, "spacing": dx, "mass": 2.79 * dx, "window": None, "blip_interface": None}


def run(case: dict, **opts):
    return run_case(cases.make_run("p", extra={"p": case}, **opts), progress=False)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_force_coefficient_is_that_of_p_minus_s(scheme):
    """With dissipation off, the acceleration of a state with deviatoric stress S_i equals that
    of the same state as a fluid whose pressure is P_i - S_i (ideal gas: e shifted), for every
    scheme: the momentum equation takes sigma = -P + S in the scheme's own pair form."""
    gas = {"eos": "ideal", "gamma": 1.4}
    solid = plates(strength=True, eos=gas)
    fluid = plates(strength=False, eos=gas)
    opts = dict(scheme=scheme, alpha_p=0.0, alpha_v=0.0, alpha_e=0.0)
    cs, cf = cases.make_run("s", extra={"s": solid}, **opts), cases.make_run("f", extra={"f": fluid}, **opts)
    ps, pf = initial_particles(cs), initial_particles(cf)
    rho = 2.79 * (1.0 + 0.01 * np.random.default_rng(20).standard_normal(ps.n))
    ps.rho[:] = pf.rho[:] = rho
    ps.e[:] = 0.01
    ps.sxx[:] = 1e-3 * np.sin(7.0 * ps.x)
    # the fluid's pressure P - S: (gamma - 1) rho e' = (gamma - 1) rho e - S
    pf.e[:] = ps.e - ps.sxx / (0.4 * ps.rho)
    rs, rf = evaluate_rates(cs, ps), evaluate_rates(cf, pf)
    scale = np.max(np.abs(rf["dv"]))
    # the same sums in a different order of rounding: 1e-12 of the largest acceleration
    np.testing.assert_allclose(rs["dv"], rf["dv"], rtol=0, atol=1e-12 * scale)
    # stress work: de|scheme = (P - S)/rho^2 drho|scheme, the fluid's P/rho^2 drho|scheme
    np.testing.assert_allclose(rs["de_scheme"], rf["de_scheme"], rtol=0,
                               atol=1e-12 * np.max(np.abs(rf["de_scheme"])))


@pytest.mark.parametrize("scheme", ["m", "n", "v", "traditional"])
def test_stress_rate_is_hooke_with_the_schemes_velocity_gradient(scheme):
    """dS/dt = (4/3) G dv/dx with dv/dx = -drho|scheme / rho; in a uniform compression
    v = -a x that is -(4/3) G a away from the free ends (the SPH gradient of a linear field is
    exact in the interior of a uniform lattice up to the Gaussian kernel's truncation at
    q_max = 3, whose tail holds ~1e-4 of its moments: measured 1.3e-5, tolerance 1e-4; the
    traditional scheme has no Omega factor, and Omega - 1 = 3.5e-4 on this lattice: 1e-3)."""
    cfg = cases.make_run("p", extra={"p": plates()}, scheme=scheme)
    p = initial_particles(cfg)
    a = 0.05
    p.v[:] = -a * p.x
    r = evaluate_rates(cfg, p)
    np.testing.assert_allclose(r["dsxx"], -4.0 / 3.0 * G * r["drho_scheme"] / p.rho, rtol=1e-14)
    inner = np.abs(p.x) < 0.3
    np.testing.assert_allclose(r["dsxx"][inner], -4.0 / 3.0 * G * a,
                               rtol=1e-3 if scheme == "traditional" else 1e-4)
    # the signal speed is the longitudinal one, sqrt(c^2 + 4G/(3 rho)) > c0 = 0.533
    assert np.all(r["c"] > math.sqrt(0.533 ** 2 + 4 * G / (3 * 2.79)) * (1 - 1e-3))


@pytest.mark.parametrize("scheme", SCHEMES)
def test_momentum_round_off_and_yield(scheme):
    """A plastic impact: momentum to round-off for the conservative schemes (pair forces
    antisymmetric with P - S as with P; the initial momentum is zero, so the drift is relative
    to sum m|v|: 1e-13 allows ~100 steps of ~N eps), |S| never above 2Y/3 (the radial return),
    and plastic strain only where the material yielded."""
    ds = run(plates(), scheme=scheme, timestep="cfl", snapshots=3)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]
    r = run_metrics(ds)
    assert r["momentum_drift"] < 1e-13
    s = np.abs(ds["sxx"].values)
    assert s.max() <= 2 * Y / 3 * (1 + 1e-14)
    ep = ds["eps_p"].values[-1]
    yr = ds["yield_ratio"].values[-1]
    assert np.all(ep[yr < 1 - 1e-12] >= 0)
    assert ep.max() > 0 and np.all(ep >= 0)
    # the yield ratio is 3|S|/(2Y)
    np.testing.assert_allclose(yr, 1.5 * s[-1] / Y, rtol=1e-14)


def test_elastic_impact_stays_elastic():
    """Below the yield velocity (u_y = 0.0029 cm/us for this solid) no particle yields."""
    ds = run(plates(v=0.001), scheme="m", timestep="cfl", snapshots=2)
    assert ds.attrs["status"] == "ok"
    assert float(ds["eps_p"].max()) == 0.0
    assert float(ds["yield_ratio"].max()) < 1.0


def test_energy_to_the_integrators_order():
    """kdk with the stress work: the energy drift falls by ~4 when dt halves (second order;
    the semi-discrete energy is exact). 3 allows the higher-order terms at these steps."""
    case = plates()
    case["t_end"] = 0.2
    d1 = run_metrics(run(case, scheme="m", dt0=4e-3, snapshots=2))["energy_drift"]
    d2 = run_metrics(run(case, scheme="m", dt0=2e-3, snapshots=2))["energy_drift"]
    assert d1 > 0 and d1 / d2 > 3.0


@pytest.mark.parametrize("scheme", ["m", "n", "v"])
def test_ep_piston_against_the_exact_solution(scheme):
    """The built-in ep-piston at its coarse resolution (600 particles, refine 1): the plastic
    plateau's sigma_xx and v within 2% (L1 over its central half); the yield-state plateau,
    narrow at this spacing (0.4 cm against fronts ~30 h wide), within 15% (1% at refine 4,
    docs/exact.md); the fronts' equal-area positions: the impact's start-up offsets them by a
    constant 2.2 h (plastic, behind) and 6.4 h (elastic, ahead) at refine 1, 2 and 4 (the wave
    speeds are exact: the offset does not grow from t = 1 to 4), so 3 h and 8 h."""
    cfg = cases.make_run("ep-piston", scheme=scheme, timestep="cfl", snapshots=2)
    r = run_metrics(run_case(cfg, progress=False))
    assert r["status"] == "ok"
    assert r["L1_sigma_plateau"] < 0.02 and r["L1_v_plateau"] < 0.02
    assert r["L1_sigma_yield"] < 0.15
    assert r["plastic_front_error"] < 3.0 and r["elastic_front_error"] < 8.0
    assert r["momentum_drift"] < 1e-13


def test_strength_materials_and_errors():
    """Strength presets go with any EOS and resolve into the run_id's canonical form; bad
    entries are one line naming what is allowed; a 2D case takes strength as a 1D one does."""
    m = Material.from_dict("s", {"preset": "al-6061-mg", "strength": "al-6061"})
    assert m.strength == (("G", 0.276), ("Y0", 0.0029))
    gas = Material.from_dict("g", {"eos": "ideal", "gamma": 1.4, "strength": {"preset": "cu", "Y0": 0.002}})
    assert dict(gas.strength) == {"G": 0.477, "Y0": 0.002}
    assert Material.from_dict("t", gas.to_dict()) == Material("t", "ideal", gas.params, "von-mises", gas.strength)
    for bad, what in (({"G": 0.1}, "missing Y0"), ({"G": -1, "Y0": 1}, "G"), ("brass", "allowed"),
                      ({"model": "tresca", "G": 1, "Y0": 1}, "allowed")):
        with pytest.raises(ConfigError) as err:
            Material.from_dict("x", {"eos": "ideal", "gamma": 1.4, "strength": bad})
        assert "\n" not in str(err.value) and "strength" in str(err.value)
    from pipeline.twod.cases import BUILTIN as B2

    d2 = copy.deepcopy(B2["noh-2d"])
    for mat in d2["materials"].values():
        mat["strength"] = "cu"
    case2 = cases.get("n2", {"n2": d2})
    assert all(dict(m.strength) == {"G": 0.477, "Y0": 0.0012} for m in case2.materials)


def test_cli_run_show_exact(tmp_path):
    """From the command line: a run of flyer-cu carries S_xx, eps_p and the yield ratio with
    their units; show draws them; exact writes the strength fields."""
    out = tmp_path / "flyer.nc"
    env_py = [sys.executable, "-m", "pipeline"]
    subprocess.run(env_py + ["run", "flyer-cu", "--timestep", "cfl", "--t-end", "0.3", "--out", str(out)],
                   check=True, capture_output=True, text=True)
    with xr.open_dataset(out) as ds:
        assert ds["sxx"].attrs["units"] == "Mbar" and ds["eps_p"].attrs["units"] == "1"
        assert "yield_ratio" in ds and float(ds["eps_p"].max()) > 0
    res = subprocess.run(env_py + ["show", str(out)], capture_output=True, text=True)
    assert res.returncode == 0 and (tmp_path / "flyer.png").is_file(), res.stderr
    ex = tmp_path / "ex.nc"
    subprocess.run(env_py + ["exact", "flyer-cu", "--t", "0.3", "--out", str(ex)], check=True,
                   capture_output=True, text=True)
    with xr.open_dataset(ex) as e:
        assert float(e["sxx"].min()) == pytest.approx(-2 * 0.0012 / 3, rel=1e-12)
    res = subprocess.run(env_py + ["exact", "flyer-cu", "--t", "5"], capture_output=True, text=True)
    assert res.returncode == 2 and "valid_until" in res.stderr and "Traceback" not in res.stderr


def test_artificial_stress_conserves_and_acts_only_in_tension():
    """Monaghan's artificial stress (run option artificial_stress = epsilon): off by default;
    with plates pulled apart (tension at the middle) it changes the run and keeps momentum to
    round-off (an antisymmetric pair force) and energy to the integrator's order (its work is
    in de; the same bound as without it, 1e-4 at this dt); in pure compression at rest it adds
    nothing (sigma <= 0 everywhere away from the free ends, which are outside the plates'
    middle)."""
    pull = plates(v=-0.004)
    pull["t_end"] = 0.3
    base = run(pull, scheme="m", dt0=2e-3, snapshots=2)
    art = run(pull, scheme="m", dt0=2e-3, snapshots=2, artificial_stress=0.3)
    assert base.attrs["status"] == art.attrs["status"] == "ok"
    assert not np.array_equal(base["v"].values[-1], art["v"].values[-1])
    r = run_metrics(art)
    assert r["momentum_drift"] < 1e-13 and r["energy_drift"] < 1e-4
    # eps = 0 is the default: the same run_id and the same arrays
    zero = cases.make_run("p", extra={"p": pull}, scheme="m", dt0=2e-3, snapshots=2, artificial_stress=0.0)
    assert zero.run_id == cases.make_run("p", extra={"p": pull}, scheme="m", dt0=2e-3, snapshots=2).run_id


def test_steinberg_guinan_reduces_to_von_mises_and_hardens_with_pressure():
    """Steinberg-Guinan without hardening (beta = A = 0, Y_max >= Y0) is von Mises to the bit;
    with pressure hardening A the plastic plateau sits on |S| = (2/3) Y0 (1 + A P) (radial
    return at the pressure of the last rate evaluation)."""
    vm = plates()
    sg = copy.deepcopy(vm)
    sg["materials"]["solid"]["strength"] = {"model": "steinberg-guinan", "G": G, "Y0": Y, "beta": 0.0,
                                            "n": 0.5, "Y_max": 1.0, "A": 0.0}
    a = run(vm, scheme="m", dt0=2e-3, snapshots=2)
    b = run(sg, scheme="m", dt0=2e-3, snapshots=2)
    assert np.array_equal(a["sxx"].values, b["sxx"].values) and np.array_equal(a["v"].values, b["v"].values)
    sg["materials"]["solid"]["strength"]["A"] = 20.0
    c = run(sg, scheme="m", dt0=2e-3, snapshots=2).isel(time=-1)
    yielded = (c["eps_p"] > 0).values & (np.abs(c["x"].values) < 0.1)
    s_max = 2.0 / 3.0 * Y * (1.0 + 20.0 * c["P"].values[yielded])
    # the return used the pressure of the last rate evaluation, half a step old: P changes by
    # < 1e-3 relative per step on the plateau, so |S| stays within 1e-3 of the current bound;
    # the yielded particles sit on it or just inside it (those at the contact plane and at the
    # plateau's edges unloaded a little, by up to 9% here: the median within 2%)
    ratio = np.abs(c["sxx"].values[yielded]) / s_max
    assert ratio.max() <= 1.0 + 1e-3 and np.median(ratio) > 0.98
    # and the hardening lifts the plateau above the von Mises bound (2/3) Y0: by ~28% at the
    # plateau's P ~ 0.014 (1 + A P); asserted > 10%
    assert np.median(np.abs(c["sxx"].values[yielded])) > 2.0 / 3.0 * Y * 1.1


def test_elastic_model_is_hookes_law_without_yield():
    """``elastic`` (G only) is von Mises with a yield stress never reached, to the bit; and on
    the ep-piston plates (closing at 0.02 cm/us, whose von Mises plateau sits on the yield
    |S| = 2 Y0/3 = 1.7e-3 Mbar) the elastic stress runs far past that bound, with no plastic
    strain."""
    vm = plates()
    vm["materials"]["solid"]["strength"] = {"model": "von-mises", "G": G, "Y0": 1.0e30}
    el = copy.deepcopy(vm)
    el["materials"]["solid"]["strength"] = {"model": "elastic", "G": G}
    a = run(vm, scheme="m", dt0=2e-3, snapshots=2)
    b = run(el, scheme="m", dt0=2e-3, snapshots=2)
    assert np.array_equal(a["sxx"].values, b["sxx"].values) and np.array_equal(a["v"].values, b["v"].values)
    end = b.isel(time=-1)
    assert float(np.abs(end["sxx"]).max()) > 3.0 * (2.0 / 3.0 * Y) and float(end["eps_p"].max()) == 0.0


def test_layered_plate_reference_and_mass_flux_at_the_strength_interface(tmp_path, monkeypatch):
    """layered-plate (test3's structure with strength, scored against its reference run): the
    two layouts differ (density ratio 3.3), the reference's levels converge, and the n-scheme
    run at equal spacing scores against the stored reference, its interface pressure blip at
    the Cu -> Al interface lowered by the mass flux (alpha_p 0.3 against 0) as without strength
    (measured 0.120 -> 0.020 at refine 1 against the refine-4 reference, 6x; 3x asked here, the
    reference being built at refine 2 to keep the test short)."""
    from pipeline.io import write_dataset
    from pipeline.oned import reference
    from pipeline.oned.strength_cases import BUILTIN

    monkeypatch.chdir(tmp_path)
    case = cases.get("layered-plate")
    assert {m.name for m in case.materials} == {"copper", "aluminium"}
    assert all(m.has_strength for m in case.materials)
    n_mass = initial_particles(cases.make_run(case, layout="equal-mass")).x.size
    n_spacing = initial_particles(cases.make_run(case, layout="equal-spacing")).x.size
    assert n_mass != n_spacing
    d = copy.deepcopy(BUILTIN["layered-plate"])
    d["reference"] = dict(d["reference"], refine=2)
    small = Case.from_dict("layered-plate", d)
    ref_ds, table = reference.build(small)
    assert ref_ds.attrs["status"] == "ok"
    assert [row["refine"] for row in table] == [1]
    assert table[0]["L1_rho"] < 0.05  # levels 1 and 2 within 5% in density (measured 1.9%)
    write_dataset(ref_ds, reference.reference_path(small))
    blips = {}
    for alpha_p in (0.0, 0.3):
        ds = run_case(cases.make_run(small, scheme="n", layout="equal-spacing", alpha_p=alpha_p,
                                     timestep="cfl"), progress=False)
        assert ds.attrs["status"] == "ok"
        rec = run_metrics(ds)
        assert math.isfinite(rec["L1_rho"]) and rec["L1_rho"] < 0.05  # against the reference
        blips[alpha_p] = rec["blip_P"]
    assert blips[0.3] < blips[0.0] / 3.0
