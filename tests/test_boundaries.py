"""Walls and periodic ends of the 1D solver (docs/equations.md, boundaries): a wall is the
mirror problem, reflects a shock into the exact reflected state, exerts the wall's impulse and
conserves energy; periodic ends keep a uniform state uniform and a sound wave's amplitude."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pipeline.config import ConfigError, Region
from pipeline.exact.riemann import riemann
from pipeline.oned.solver import initial_particles, run_case

from _physics_helpers import NO_DISSIPATION, make_case, material, run_config, with_arrays

GAS = material("gas", "ideal", gamma=1.4)


def _with_ends(case, left, right):
    return dataclasses.replace(case, boundaries=(left, right))


def _inflow_case(length, spacing, t_end):
    """Gas (rho 1, P 1, gamma 1.4) moving at v = -1 onto a wall at x = 0; free right end."""
    case = make_case("inflow", (GAS,), (Region(0.0, length, "gas", rho=1.0, P=1.0, v=-1.0),),
                     spacing=spacing, t_end=t_end)
    return _with_ends(case, "wall", "free")


@pytest.mark.parametrize("scheme", ["m", "n", "v", "traditional"])
def test_a_wall_is_the_mirror_problem(scheme):
    """The wall run on [0, 0.5] equals the right half of the free run on [-0.5, 0.5] whose left
    half is its mirror image (v -> -v), to round-off: the ghosts are exactly the mirror
    particles within reach, and beyond the kernel's truncation the mirror adds nothing.
    So the wall's momentum is the mirror's right half's (the wall's impulse = the force of the
    left half). Tolerance 1e-12: sums in another order over ~1000 steps (measured ~2e-14)."""
    wall = _inflow_case(0.5, 0.005, 0.1)
    mirror = make_case("mirror", (GAS,), (Region(-0.5, 0.0, "gas", rho=1.0, P=1.0, v=1.0),
                                          Region(0.0, 0.5, "gas", rho=1.0, P=1.0, v=-1.0)),
                       spacing=0.005, t_end=0.1)
    a = run_case(run_config(wall, layout="equal-mass", scheme=scheme), progress=False)
    b = run_case(run_config(mirror, layout="equal-mass", scheme=scheme), progress=False)
    assert a.attrs["status"] == b.attrs["status"] == "ok"
    n = a.sizes["particle"]
    assert b.sizes["particle"] == 2 * n
    for k in ("x", "v", "rho", "e", "h"):
        assert np.abs(a[k].values - b[k].values[:, n:]).max() < 1e-12, k
    j_half = (b["m"].values[n:] * b["v"].values[-1, n:]).sum()
    assert a["momentum"].values[-1] == pytest.approx(j_half, abs=1e-12)
    # and the momentum did change: the wall pushed (by ~P* t = 0.29, below)
    assert a["momentum"].values[-1] - a["momentum"].values[0] > 0.2


@pytest.mark.parametrize("timestep", ["fixed", "cfl"])
@pytest.mark.parametrize("scheme", ["m", "traditional"])
def test_a_wall_reflects_a_shock_into_the_exact_state(scheme, timestep):
    """Gas at v = -1 onto a wall: the mirrored Riemann problem (left state v = +1 against the
    right state v = -1, pipeline.exact) gives the reflected shock's state, v* = 0,
    P* = 2.9266, rho* = 2.2...; compared between the wall and the shock, 4 h_max away from
    the shock (its smeared ramp; h of the shocked gas). P within 3 % L1 (measured 0.3-1.6 %:
    the post-shock oscillations of SPH); rho also 4 h away from the wall (the known
    wall-heating dip of artificial viscosity), within 5 % L1 (measured 0.3-1.5 %); |v| < 1e-2
    (measured 2e-3 - 5e-3). Momentum: the only external force is the wall's, P_wall = P* once
    the shock has formed, so J(t) - J(0) = P* t to within the start-up (measured below 0.3 %;
    asserted 1 %). Energy is conserved up to the integrator's drift: |dE|/E below 1e-4
    (measured 3e-7 / 9e-7 with the fixed step, 8e-6 / 1.5e-5 with cfl, whose variable step
    makes the leapfrog no longer time-symmetric)."""
    t = 0.3
    case = _inflow_case(1.0, 0.0025, t)
    ds = run_case(run_config(case, layout="equal-mass", scheme=scheme, timestep=timestep),
                  progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]
    sol = riemann((1.0, 1.0, 1.0), (1.0, -1.0, 1.0), GAS, GAS)
    assert sol.v_star == pytest.approx(0.0, abs=1e-12)
    x, P, rho, v = (ds[k].values[-1] for k in ("x", "P", "rho", "v"))
    x_shock = sol.right_wave.speed * t
    hmax = ds["h"].values[-1][x < x_shock].max()
    behind = x < x_shock - 4 * hmax
    assert behind.sum() >= 20
    assert np.mean(np.abs(P[behind] / sol.P_star - 1.0)) < 0.03
    assert np.abs(v[behind]).max() < 1e-2
    inner = behind & (x > 4 * hmax)
    assert np.mean(np.abs(rho[inner] / sol.rho_star_right - 1.0)) < 0.05
    J, E = ds["momentum"].values, ds["total_energy"].values
    assert (J[-1] - J[0]) / (sol.P_star * t) == pytest.approx(1.0, abs=0.01)
    assert abs(E[-1] - E[0]) / E[0] < 1e-4


def test_a_box_at_rest_stays_at_rest():
    """Walls at both ends of a uniform gas at rest: every particle's neighbourhood, ghosts
    included, is the uniform lattice, so the state stays uniform and at rest to round-off
    (tolerance 1e-12 after 100 steps); with free ends the gas expands (the check can fail)."""
    case = _with_ends(make_case("box", (GAS,), (Region(0.0, 1.0, "gas", rho=1.0, P=1.0),),
                                spacing=0.01, t_end=0.01), "wall", "wall")
    ds = run_case(run_config(case, layout="equal-mass"), progress=False)
    assert ds.attrs["status"] == "ok"
    assert np.abs(ds["v"].values[-1]).max() < 1e-12
    assert np.abs(ds["rho"].values[-1] - 1.0).max() < 1e-12
    free = run_case(run_config(_with_ends(case, "free", "free"), layout="equal-mass"), progress=False)
    assert np.abs(free["v"].values[-1]).max() > 0.1


def _periodic(case):
    return _with_ends(case, "periodic", "periodic")


@pytest.mark.parametrize("scheme", ["m", "traditional"])
def test_a_periodic_uniform_flow_stays_uniform(scheme):
    """A uniform gas moving at v = 0.3 through a periodic box for one time unit (the chain
    travels 0.3 of its period, across the end): v, rho, e unchanged and x advanced by 0.3 to
    round-off. The rates of a uniform ring cancel pair by pair to ~eps; 360 cfl steps
    accumulate ~1e-13 (measured); tolerance 1e-11. With free ends the gas expands (rho
    changes by ~0.7 in 0.1): the check can fail."""
    gas = material("gas", "ideal", gamma=5.0 / 3.0)
    case = _periodic(make_case("ring", (gas,), (Region(0.0, 1.0, "gas", rho=1.0, P=1.0, v=0.3),),
                               spacing=0.01, t_end=1.0))
    ds = run_case(run_config(case, layout="equal-mass", timestep="cfl", scheme=scheme), progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]
    for k in ("v", "rho", "e"):
        assert np.abs(ds[k].values[-1] - ds[k].values[0]).max() < 1e-11, k
    assert np.abs(ds["x"].values[-1] - ds["x"].values[0] - 0.3).max() < 1e-11
    free = run_case(run_config(_with_ends(case, "free", "free"), layout="equal-mass",
                               scheme=scheme, t_end=0.1), progress=False)
    assert np.abs(free["rho"].values[-1] - 1.0).max() > 0.1


def _sound_wave(scheme, dissipation):
    """A right-moving sound wave of amplitude A = 1e-4 in a periodic box of length 1 (gamma
    5/3, rho 1, P 1, c = 1.291), 100 particles, run for one period L/c with cfl steps."""
    gamma, A = 5.0 / 3.0, 1e-4
    c = np.sqrt(gamma)
    gas = material("gas", "ideal", gamma=gamma)
    case = _periodic(make_case("wave", (gas,), (Region(0.0, 1.0, "gas", rho=1.0, P=1.0),),
                               spacing=0.01, t_end=1.0 / c))
    cfg = run_config(case, layout="equal-spacing", timestep="cfl", scheme=scheme, snapshots=2,
                     **dissipation)
    p = initial_particles(cfg)
    k = 2.0 * np.pi
    s = np.sin(k * p.x)
    rho = 1.0 + A * s
    P = rho**gamma  # isentropic perturbation
    p = with_arrays(p, rho=rho, v=c * A * s, e=P / ((gamma - 1.0) * rho), m=rho * 0.01,
                    h=cfg.numerics.eta * 0.01 * np.ones_like(rho))
    ds = run_case(cfg, particles=p, progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]

    def mode(i):
        return np.sum(ds["v"].values[i] * np.exp(-1j * k * ds["x"].values[i])) * 2 / ds.sizes["particle"]

    return mode(-1) / mode(0)


@pytest.mark.parametrize("scheme", ["m", "n", "v", "traditional"])
def test_a_periodic_sound_wave_keeps_its_amplitude(scheme):
    """Without dissipation nothing removes energy: after one period the wave's complex
    amplitude has modulus 1 within 1e-3 (the leapfrog's bounded energy error is O((omega
    dt)^2) = (2 pi 1.29 * 0.0028)^2 = 5e-4; nonlinear transfer to harmonics is O(A) = 1e-4;
    measured 4e-6) and it is back where it started within 0.05 rad (SPH's dispersion at
    h/lambda = 0.012; measured below 7e-3 rad). With the default viscosity the same wave
    loses more than 1 % of its amplitude (the check can fail)."""
    ratio = _sound_wave(scheme, NO_DISSIPATION)
    assert abs(ratio) == pytest.approx(1.0, abs=1e-3)
    assert abs(np.angle(ratio)) < 0.05
    damped = _sound_wave(scheme, {})
    assert abs(damped) < 0.99


def test_a_period_shorter_than_the_kernel_support_is_refused():
    """Period 0.05 with h = 0.012: 2 q_max h = 0.072 > 0.05: a one-line ConfigError."""
    case = _periodic(make_case("tiny", (GAS,), (Region(0.0, 0.05, "gas", rho=1.0, P=1.0),),
                               spacing=0.01, t_end=0.01))
    with pytest.raises(ConfigError, match=r"periodic needs a period above 2 q_max h_max = 0\.072") as err:
        run_case(run_config(case, layout="equal-mass"), progress=False)
    assert "\n" not in str(err.value)


def test_a_particle_reaching_a_wall_fails_the_run():
    """Cold gas (P = 1e-6, no dissipation: forces of ~1e-4) driven onto a wall at v = -50 with
    the fixed step 1e-3: every particle moves by -0.05 in the first drift, so the first one,
    0.005 from the wall, is past it while the order holds: a failed run naming the particle
    and the wall, not a crash."""
    case = _inflow_case(0.2, 0.01, 0.01)
    case = dataclasses.replace(case, regions=(dataclasses.replace(case.regions[0], v=-50.0, P=1e-6),))
    ds = run_case(run_config(case, layout="equal-mass", dt0=1e-3, **NO_DISSIPATION), progress=False)
    assert ds.attrs["status"] == "failed"
    assert ds.attrs["failure"].startswith("particle 0 reached a wall"), ds.attrs["failure"]
    assert ds.attrs["failure"].endswith("(step 0)")
