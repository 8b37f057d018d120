"""The oscillating elastic plate (``plate-2d``) and held particles (docs/equations.md, held
particles; the oscillating plate).

Cost tiers: the theory and the configuration in milliseconds; one small run (spacing 0.004, 5
rows, 315 particles, to t = 0.2: about 20 s) shared by the physics tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.cases import make_run
from pipeline.config import ConfigError
from pipeline.twod import plate as P
from pipeline.twod.cases import BUILTIN, plate
from pipeline.twod.layouts import initial_particles


# --------------------------------------------------------------------------------------------
# Theory
# --------------------------------------------------------------------------------------------


def test_mode_shape_is_clamped_and_normalised_at_the_tip():
    assert P.mode_shape(0.0, 0.2) == pytest.approx(0.0, abs=1e-15)
    # kL = 1.875 is the first root of cos kL cosh kL = -1 to 1e-4 (1.87510), so f(L) = 1 to 1e-4
    assert P.mode_shape(0.2, 0.2) == pytest.approx(1.0, abs=1e-4)
    x = np.linspace(0.0, 0.2, 201)
    assert np.all(np.diff(P.mode_shape(x, 0.2)) > 0.0)  # the first mode has no node beyond the clamp


def test_period_of_the_paper_plate():
    # omega^2 = E H^2 k^4 / (12 rho0 (1 - nu^2)), k = 1.875 / 0.2, written out by hand
    E, nu, H, rho0, k = 2.0e6, 0.3975, 0.02, 1000.0, 1.875 / 0.2
    omega = math.sqrt(E * H * H * k ** 4 / (12.0 * rho0 * (1.0 - nu * nu)))
    assert P.period(0.2, H, rho0, E, nu) == pytest.approx(2.0 * math.pi / omega, rel=1e-14)
    assert P.period(0.2, H, rho0, E, nu) == pytest.approx(0.25406, abs=1e-5)
    K, G = P.moduli(E, nu)
    assert P.elastic_constants(K, G) == pytest.approx((E, nu), rel=1e-14)


def test_measured_period_of_a_sampled_sine():
    T = 0.254
    t = np.linspace(0.0, 2.1 * T, 106)
    d = 0.02 * np.sin(2.0 * math.pi * t / T)
    # linear interpolation of the crossings: error O((dt/T)^2) of a sine near its zero
    assert P.measured_period(t, d) == pytest.approx(T, rel=1e-3)
    assert math.isnan(P.measured_period(t[:10], d[:10]))  # before half a period: no second crossing


# --------------------------------------------------------------------------------------------
# Configuration
# --------------------------------------------------------------------------------------------


def _case(**change):
    c = plate()
    for i, r in change.pop("regions", {}).items():
        c["regions"][i].update(r)
    c.update(change)
    return {"p": c}


@pytest.mark.parametrize("change, match", [
    ({"regions": {0: {"held": "yes"}}}, r"regions\[0\]\.held: got 'yes'; allowed: true or false"),
    ({"regions": {0: {"held": 1}}}, r"held: got 1; allowed: true or false"),
    ({"regions": {0: {"held": False}}}, r"a plate window needs one region with profile: plate and a held region"),
    ({"regions": {1: {"held": True}}}, r"a plate profile needs a rect region that is not held"),
    ({"regions": {0: {"profile": "plate"}}}, r"a plate profile needs a rect region that is not held"),
    ({"window": {"kind": "plate", "band": 1.0}}, r"band"),
])
def test_bad_plate_configurations_raise_one_line(change, match):
    with pytest.raises(ConfigError, match=match) as err:
        make_run("p", extra=_case(**change), timestep="cfl")
    assert "\n" not in str(err.value)


def test_held_particles_come_first_and_start_at_rest():
    p = initial_particles(make_run("plate-2d", timestep="cfl"))
    assert (p.n, p.n_held) == (1250, 250)
    assert np.all(p.x[:250] < 0.0) and np.all(p.x[250:] > 0.0)
    assert np.all(p.vx == 0.0) and np.all(p.vy[:250] == 0.0)
    c0 = math.sqrt(P.moduli(2.0e6, 0.3975)[0] / 1000.0)
    tip = np.argmax(p.x)
    assert p.vy[tip] == pytest.approx(0.002 * c0 * P.mode_shape(0.199, 0.2), rel=1e-12)  # V_f 0.002


def test_a_case_without_held_regions_has_no_held_key_nor_held_particles():
    # ``held`` is written only when true: the built-ins' canonical dicts have no such key
    for name, data in BUILTIN.items():
        if name in ("plate-2d", "plate-2d-large"):
            continue
        assert '"held"' not in make_run(name).to_json()
    for name in ("test1-2d", "ep-piston-2d"):
        assert initial_particles(make_run(name)).n_held == 0


# --------------------------------------------------------------------------------------------
# A small run
# --------------------------------------------------------------------------------------------

#: the test's resolution: spacing 0.004 (5 rows), to t = 0.2 (past the first half period)
SMALL = {"p": plate(spacing=0.004, t_end=0.2)}


@pytest.fixture(scope="module")
def small_run():
    from pipeline.twod.metrics import run_metrics
    from pipeline.twod.solver import run_case

    cfg = make_run("p", extra=SMALL, timestep="cfl", alpha_p=0.0, snapshots=51)
    ds = run_case(cfg, threads=1, progress=False)
    return cfg, ds, run_metrics(ds)


def test_held_particles_do_not_move_but_their_state_evolves(small_run):
    cfg, ds, rec = small_run
    n_held = initial_particles(cfg).n_held
    assert ds.attrs["status"] == "ok"
    held = slice(0, n_held)
    x, y = ds["x"].isel(particle=held).values, ds["y"].isel(particle=held).values
    assert np.array_equal(x, np.broadcast_to(x[0], x.shape)) and np.array_equal(y, np.broadcast_to(y[0], y.shape))
    assert np.all(ds["vx"].isel(particle=held).values == 0.0) and np.all(ds["vy"].isel(particle=held).values == 0.0)
    assert rec["plate_held_motion"] == 0.0
    # the clamp carries the plate's bending moment: its density and stress do change
    assert np.max(np.abs(ds["rho"].isel(particle=held).values[-1] - 1000.0)) > 1e-3
    assert np.max(np.abs(ds["sxx"].isel(particle=held).values[-1])) > 1e2


def test_held_runs_report_no_momentum_drift(small_run):
    _, _, rec = small_run
    assert math.isnan(rec["momentum_drift"]) and math.isnan(rec["angular_momentum_drift"])
    assert "held particles" in rec["note"]
    # the clamp is at rest, so it does no work: energy is still conserved (measured 7.6e-6)
    assert rec["energy_drift"] < 1e-4


def test_plate_period_against_thin_plate_theory(small_run):
    _, _, rec = small_run
    assert rec["plate_period_theory"] == pytest.approx(0.25406, abs=1e-5)
    # Measured at this resolution (5 rows, eta 1.2, alpha_p 0): +22% (the whole run to 0.8
    # gives the same over 2.5 periods; V_f 0.002 and 0.01 alike); at the study's (10 rows)
    # +3.9% (test_plate_period_at_the_study_resolution). Five rows are too few for the
    # bending (a free slab's flexural wave of 5 rows is 18% slow too, docs/equations.md, the
    # oscillating plate), so the bound is the measured bias with room: it fails if the clamp
    # lets go (a free plate has no such mode), if the mass flux is on (+134% at alpha_p 0.3)
    # or if the stress were lost (no restoring force: no crossing, NaN).
    assert 0.10 < rec["plate_period_error"] < 0.30
    # amplitude v_tip / omega: the softer plate swings further, by about its period ratio
    ratio = rec["plate_amplitude"] / rec["plate_amplitude_theory"]
    assert ratio == pytest.approx(1.0 + rec["plate_period_error"], rel=0.1)


@pytest.mark.slow
def test_plate_period_at_the_study_resolution():
    """The acceptance's 5%: at the study's spacing 0.002 (10 rows), the linear amplitude of the
    case (V_f 0.002) and alpha_p 0, the m-scheme's period is within 5% of thin-plate theory
    (measured +3.9%; +3.9% at V_f 0.001 too, so the amplitude is in the linear regime). The
    run reaches the crossing at one period (t = 0.264 of the SPH plate)."""
    from pipeline.twod.metrics import run_metrics
    from pipeline.twod.solver import run_case

    cfg = make_run("p", extra={"p": plate(t_end=0.28)}, timestep="cfl", alpha_p=0.0, snapshots=57)
    rec = run_metrics(run_case(cfg, threads=1, progress=False))  # beside another test process, 2 threads ran 4x slower
    assert abs(rec["plate_period_error"]) < 0.05, rec["plate_period_error"]


def test_show_draws_the_tip_against_theory(small_run):
    from pipeline.figures.run import run_figure

    _, ds, _ = small_run
    drawn = run_figure(ds)
    t, d = drawn.artists["profile"].get_data()
    assert np.asarray(t).size == ds.sizes["time"]
    # the clamp is an external force: no momentum drift drawn, the energy's is
    assert not any(k.startswith("drift_momentum") or k == "drift_angular_momentum" for k in drawn.artists)
    assert any(k.startswith("drift_") for k in drawn.artists)
    te, de = drawn.artists["profile_exact"].get_data()
    # v_tip / omega = 0.002 c0 / omega = 0.00461 (t <= 0.2 reaches past T/4)
    assert np.max(np.abs(de)) == pytest.approx(0.00461, abs=4e-5)


def test_exact_dataset_of_the_plate():
    from pipeline.registry import exact_solution

    ex = exact_solution(make_run("plate-2d").case, 0.3).to_dataset(101)
    assert ex.attrs["period"] == pytest.approx(0.25406, abs=1e-5)
    assert ex["tip_displacement"].values[0] == 0.0 and ex.attrs["coordinate"] == "t"
