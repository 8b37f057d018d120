"""The mass-flux limiter (docs/equations.md, the mass-flux limiter): its pair function, the
bound it puts on the density rate, conservation with it on, run_id stability of the paper's
flux, and the 1D targets at coarse resolution (the standard problems complete with the mass
flux on; the interface benefit on test1 and test3 kept)."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from _physics_helpers import ALL_DISSIPATION, initial, perturbed, rates, run_config
from pipeline.cases import make_run
from pipeline.config import RunConfig
from pipeline.oned.metrics import run_metrics
from pipeline.registry import run
from pipeline.sph.dissipation import FLUX_LIMIT, SHARP_FREE, flux_limit, limited_jump


def _random_pairs(n, seed):
    rng = np.random.default_rng(seed)
    dP = rng.normal(size=n) * 10.0 ** rng.uniform(-3, 3, n)
    rho = 10.0 ** rng.uniform(-2, 1, (n, 2))
    c = 10.0 ** rng.uniform(-2, 1, (n, 2))
    return dP, rho, c


def test_limited_jump_is_odd_bounded_and_the_paper_flux_untouched():
    """Exchanging i and j negates the limited jump exactly (so the pair's flux cancels to the
    bit); its size is at most FLUX_LIMIT min(rho c^2) and never above |dP|, with the sign of
    dP; a sharpening jump (from the less dense particle to the denser) keeps its part within
    SHARP_FREE min(rho c^2) and has the rest scaled by (rho_min/rho_max)^2; flux_limit 0
    returns dP itself."""
    dP, rho, c = _random_pairs(2000, 3)
    clipped = sharpened = free = 0
    for k in range(dP.size):
        ri, rj = rho[k]
        ci, cj = c[k]
        d = limited_jump(dP[k], FLUX_LIMIT, ri, ci, rj, cj)
        assert limited_jump(-dP[k], FLUX_LIMIT, rj, cj, ri, ci) == -d
        assert limited_jump(dP[k], 0.0, ri, ci, rj, cj) == dP[k]
        bound = FLUX_LIMIT * min(ri * ci * ci, rj * cj * cj)
        assert abs(d) <= min(abs(dP[k]), bound) and d * dP[k] >= 0.0
        q = min(ri, rj) / max(ri, rj)
        if dP[k] * (ri - rj) < 0:  # i (higher P) is the less dense: a sharpening flux
            clip = max(-bound, min(bound, dP[k]))
            kept = math.copysign(min(abs(clip), SHARP_FREE * bound / FLUX_LIMIT), clip)
            assert d == pytest.approx(kept + (clip - kept) * q * q, rel=1e-15)
            sharpened += 1
            free += abs(dP[k]) <= SHARP_FREE * bound / FLUX_LIMIT
        clipped += abs(dP[k]) > bound
    assert clipped > 200 and sharpened > 200 and free > 50  # every branch exercised
    assert flux_limit("paper") == 0.0 and flux_limit("limited") == FLUX_LIMIT


def _flux_bound_state():
    """The blast's initial state (pressure jump 1e5) perturbed in x, v, rho and e: pairs
    inside and far beyond the limiter's bound."""
    config = run_config("blast", scheme="m", **ALL_DISSIPATION)
    p = perturbed(initial(config), config.numerics.eta, seed=11, rho_frac=0.2)
    return config, p


def _sum_v_abs_f(p, h):
    """sum_j V_j |F_ij| with F_ij = -(G_ij(h_i) + G_ij(h_j))/2 (1D Gaussian, q_max 3), dense."""
    x, V = p.x, p.m / p.rho
    r = x[:, None] - x[None, :]

    def G(hh):
        q2 = (r / hh) ** 2
        return np.where(q2 <= 9.0, 2.0 * np.abs(r) / hh ** 2 * np.exp(-q2) / (math.sqrt(math.pi) * hh), 0.0)

    return (V[None, :] * 0.5 * (G(h[:, None]) + G(h[None, :]))).sum(1)


def test_limited_flux_rate_is_bounded_by_the_sound_speed():
    """|drho_i/dt|_flux <= 4 alpha_p FLUX_LIMIT rho_i c_i sum_j V_j |F_ij| (from |dP_lim| <=
    FLUX_LIMIT rho_i c_i^2, cbar >= c_i/2 and m_j/rhobar <= 2 V_j; docs/equations.md): the
    share of its density a particle can lose in a CFL step (dt <= cfl h/c_i) is bounded. The
    paper's flux breaks the bound by more than 10x on the blast's jump; the limited flux
    conserves sum_i m_i drho_i (antisymmetric pairs) to round-off."""
    config, p = _flux_bound_state()
    alpha_p = config.numerics.alpha_p
    r_lim = rates(config, p)
    r_pap = rates(run_config("blast", scheme="m", mass_flux="paper", **ALL_DISSIPATION), p)
    c = r_lim["c"]
    bound = 4.0 * alpha_p * FLUX_LIMIT * p.rho * c * _sum_v_abs_f(p, r_lim["h"])
    flux_lim = r_lim["drho"] - r_lim["drho_scheme"]
    flux_pap = r_pap["drho"] - r_pap["drho_scheme"]
    # 1e-12 relative: the bound is an inequality; the sums differ by round-off only
    assert np.all(np.abs(flux_lim) <= bound * (1 + 1e-12))
    assert np.max(np.abs(flux_pap) / bound) > 10.0  # measured 23
    scale = np.sum(p.m * np.abs(flux_lim))
    assert abs(np.sum(p.m * flux_lim)) <= 1e-13 * scale


def test_run_ids_of_the_paper_flux_are_those_before_the_option():
    """The paper's flux is left out of the canonical JSON, so its runs keep the run_ids they
    had before ``mass_flux`` existed (this id is the blast run of the standard study as run
    then); the limited flux is written, and a stored configuration without the key reads back
    as the paper's flux."""
    old = make_run("blast", scheme="m", layout="equal-mass", alpha_p=0.3, timestep="cfl",
                   t_end=0.012, mass_flux="paper")
    new = make_run("blast", scheme="m", layout="equal-mass", alpha_p=0.3, timestep="cfl", t_end=0.012)
    assert new.numerics.mass_flux == "limited"
    assert old.run_id == "cc5e135d13bc62a1"
    assert "mass_flux" not in old.to_json() and '"mass_flux":"limited"' in new.to_json()
    assert RunConfig.from_json(old.to_json()).numerics.mass_flux == "paper"
    assert RunConfig.from_json(new.to_json()).run_id == new.run_id != old.run_id


def _scores(case, **opts):
    ds = run(make_run(case, timestep="cfl", **opts), progress=False)
    rec = run_metrics(ds)
    return rec


#: the 1D standard problems of the targets (docs/aggregate.md, standard problems)
TARGET_CASES = ("blast", "wc-blast", "colliding", "vacuum", "noh-1d", "cu-al-impact",
                "al-impact-tillotson")


@pytest.mark.slow
@pytest.mark.parametrize("case", TARGET_CASES)
def test_standard_problems_complete_with_the_limited_flux(case):
    """With the limiter (the default) the m-, n- and v-schemes complete every target problem at
    alpha_p 0.3 and 1 (refine 1, cfl step, equal-mass layout; m and n coincide there on the
    single-mass tubes, and both are run). Under the paper's flux blast and wc-blast fail
    for m at both (the issue this limiter answers)."""
    for scheme in ("m", "n", "v"):
        for alpha_p in (0.3, 1.0):
            rec = _scores(case, scheme=scheme, alpha_p=alpha_p, layout="equal-mass")
            assert rec["status"] == "ok", f"{case} {scheme} alpha_p {alpha_p}: {rec['failure']}"
    if case in ("blast", "wc-blast"):
        for alpha_p in (0.3, 1.0):
            rec = _scores(case, scheme="m", alpha_p=alpha_p, layout="equal-mass", mass_flux="paper")
            assert rec["status"] == "failed" and "order violated" in rec["failure"]


@pytest.mark.slow
def test_test1_blip_reduction_kept():
    """test1, m-scheme, equal mass, cfl step: the limited flux at alpha_p 0.3 lowers the
    interface blip at least 10x against alpha_p 0 (measured 24.6x; the paper's flux 19.8x),
    with L1_P within 15% of alpha_p 0 (measured +4%)."""
    none = _scores("test1", scheme="m", layout="equal-mass", alpha_p=0.0)
    lim = _scores("test1", scheme="m", layout="equal-mass", alpha_p=0.3)
    assert none["blip_P"] / lim["blip_P"] >= 10.0
    assert lim["L1_P"] <= 1.15 * none["L1_P"]


@pytest.mark.slow
@pytest.mark.parametrize("scheme, layout, timestep, alpha_e", [
    ("m", "equal-mass", "cfl", 0.0),       # measured 1.45x against the paper flux's 1.44x
    ("n", "equal-spacing", "cfl", 0.0),    # measured 14.7x against 14.9x
    ("n", "equal-spacing", "fixed", 4.0),  # the paper's setting (README): 3.11x against 3.11x
])
def test_test3_blip_reduction_within_20_percent_of_the_paper_flux(scheme, layout, timestep, alpha_e):
    """test3, alpha_p 0.3: the blip reduction against alpha_p 0 of the limited flux is at
    least 0.8 of the paper's flux's (the limiter issue's threshold), for the m-scheme with
    equal mass and the n-scheme with equal spacing, where the blip is removed by a flux from
    the light layer into the denser aluminium (scaling the whole of that sharpening jump by
    (rho_min/rho_max)^2 kept only 0.23x and 0.50x of it: SHARP_FREE)."""
    opts = dict(scheme=scheme, layout=layout, alpha_e=alpha_e)
    rec = {}
    for name, extra in (("none", dict(alpha_p=0.0)), ("paper", dict(alpha_p=0.3, mass_flux="paper")),
                        ("limited", dict(alpha_p=0.3))):
        rec[name] = run_metrics(run(make_run("test3", timestep=timestep, **opts, **extra), progress=False))
    none, paper, lim = (rec[k]["blip_P"] for k in ("none", "paper", "limited"))
    assert none / lim >= 0.8 * none / paper


def test_mass_flux_flag_on_the_command_line(tmp_path):
    """``pipeline run blast --mass-flux paper`` (m, alpha_p 1, cfl) is the paper's blow-up
    (exit 1, the run written as failed); the default (limited) completes; a bad value is a
    one-line error naming the choices, exit 2, nothing written."""
    args = ["blast", "--scheme", "m", "--alpha-p", "1", "--timestep", "cfl", "--snapshots", "2"]

    def cli(*extra, out):
        return subprocess.run([sys.executable, "-m", "pipeline", "run", *args, *extra, "--out", str(out)],
                              capture_output=True, text=True, timeout=600)

    paper = cli("--mass-flux", "paper", out=tmp_path / "paper.nc")
    assert paper.returncode == 1 and "order violated" in paper.stderr
    limited = cli(out=tmp_path / "limited.nc")
    assert limited.returncode == 0, limited.stderr
    bad = cli("--mass-flux", "none", out=tmp_path / "bad.nc")
    assert bad.returncode == 2 and "limited, paper" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1 and not (tmp_path / "bad.nc").exists()
