"""The 2D answer's verdicts on synthetic summaries whose answers are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from pipeline.figures import answer2d as A

SCHEMES = ["m", "n", "v", "traditional"]
LAYOUTS = ["equal-mass", "equal-spacing"]
ALPHA_P = [0.0, 0.3, 1.0]


def summary(problems, blip=0.1, l1=0.01, drift=1e-15, status="ok") -> xr.Dataset:
    """A summary of the aggregate's shape with every score constant (then edited per test)."""
    dims = ("problem", "scheme", "layout", "alpha_p", "alpha_e")
    shape = (len(problems), len(SCHEMES), len(LAYOUTS), len(ALPHA_P), 2)
    coords = {"problem": problems, "scheme": SCHEMES, "layout": LAYOUTS, "alpha_p": ALPHA_P, "alpha_e": [0.0, 1.0]}
    return xr.Dataset({"blip_P": (dims, np.full(shape, blip)), "L1_P": (dims, np.full(shape, l1)),
                       "momentum_drift": (dims, np.full(shape, drift)),
                       "status": (dims, np.full(shape, status, dtype=object))}, coords=coords)


P1 = ["test1 Ma=0.5", "test1 Ma=2", "test2"]
P2 = [A.problem_2d(p) for p in P1]


def test_problem_label_2d():
    assert A.problem_2d("test1 Ma=0.5") == "test1-2d Ma=0.5"
    assert A.problem_2d("test2") == "test2-2d"
    assert A.problem_2d("test1-200 Ma=2") == "test1-2d-200 Ma=2"
    s = summary(["test1-200 Ma=0.5", "test1-200 Ma=2", "test2-price", "test2-100"])
    assert A.find_problem(s, "test1", 2.0) == "test1-200 Ma=2"
    assert A.find_problem(s, "test2") == "test2-100"      # not the Price variant
    assert A.find_problem(summary(["test2-2d-100"]), "test2") == "test2-2d-100"
    assert A.find_problem(s, "test3") is None
    pairs = A.pairs(s, summary(["test1-2d-200 Ma=2", "test2-2d-100"]))
    assert pairs == [("test1-200 Ma=2", "test1-2d-200 Ma=2"), ("test2-100", "test2-2d-100")]


def test_cell_defaults_alpha_e_zero_and_requires_named_axes():
    s = summary(P1)
    s["L1_P"].loc[dict(problem="test2", scheme="n", layout="equal-mass", alpha_p=0.3, alpha_e=0.0)] = 7.0
    assert A.cell(s, "L1_P", "test2", scheme="n", layout="equal-mass", alpha_p=0.3) == 7.0
    assert math.isnan(A.cell(s, "L1_P", "test3", scheme="n", layout="equal-mass", alpha_p=0.3))
    with pytest.raises(KeyError):
        A.cell(s, "L1_P", "test2", scheme="n", layout="equal-mass")
    # an axis of another group of a combined study (snapshots): the one value the cell has
    s2 = xr.concat([s, s.where(s.L1_P < 0)], dim=xr.DataArray([5, 7], dims="snapshots", name="snapshots"))
    s2["L1_P"].loc[dict(problem="test2", snapshots=5)] = np.nan
    s2["L1_P"].loc[dict(problem="test2", snapshots=7)] = 3.0
    assert A.cell(s2, "L1_P", "test2", scheme="n", layout="equal-mass", alpha_p=0.3) == 3.0
    assert A.cell(s2, "L1_P", "test1 Ma=2", scheme="n", layout="equal-mass", alpha_p=0.3) == 0.01


def _flux(s, problem, factor_blip, factor_l1):
    """Blip and L1 at alpha_p 0.3 set to factor x their alpha_p 0 value in every setting."""
    s["blip_P"].loc[dict(problem=problem, alpha_p=0.3)] = 0.1 * factor_blip
    s["L1_P"].loc[dict(problem=problem, alpha_p=0.3)] = 0.01 * factor_l1
    return s


def test_mass_flux_holds_when_blip_halves_at_small_cost():
    s = _flux(summary(P1), "test1 Ma=2", 0.1, 1.05)   # blip 10x lower, L1 +5 %: holds
    side = A.mass_flux_blip(s)
    assert side.holds is True and side.numbers["settings where it holds"] == 8
    s = _flux(summary(P1), "test1 Ma=2", 0.6, 1.05)   # blip only 40 % lower: not "removed"
    assert A.mass_flux_blip(s).holds is False
    s = _flux(summary(P1), "test1 Ma=2", 0.1, 1.5)    # removed, but L1 +50 %: not "little cost"
    assert A.mass_flux_blip(s).holds is False
    assert A.mass_flux_blip(summary(P1), "absent").holds is None


def test_n_equal_spacing_best_at_stiff_mach():
    s = summary(P1)
    s["blip_P"].loc[dict(problem="test1 Ma=0.5", scheme="n", layout="equal-spacing", alpha_p=0.0)] = 1e-3
    assert A.n_equal_spacing_best(s).holds is True
    s["blip_P"].loc[dict(problem="test1 Ma=0.5", scheme="m", layout="equal-mass", alpha_p=1.0)] = 1e-4
    assert A.n_equal_spacing_best(s).holds is False   # another setting is lower


def test_shock_tube_failures():
    s = summary(P1)
    assert A.shock_tube_needs_flux(s).holds is False  # nothing fails: the flux is not needed
    s["status"].loc[dict(problem="test2", scheme="m", layout="equal-spacing", alpha_p=0.0)] = "failed"
    side = A.shock_tube_needs_flux(s)
    assert side.holds is True and side.numbers["failed equal-spacing alpha_p 0"] == 2  # two alpha_e
    s["status"].loc[dict(problem="test2", scheme="m", layout="equal-spacing", alpha_p=0.3)] = "failed"
    assert A.shock_tube_needs_flux(s).holds is False  # the flux does not help


def test_momentum_round_off_per_component():
    s = summary(P1)
    s["momentum_y_drift"] = s["momentum_drift"].copy()
    assert A.momentum_round_off(s).holds is True
    s["momentum_y_drift"].loc[dict(scheme="v", problem="test2")] = 1e-8  # one component, one scheme
    assert A.momentum_round_off(s).holds is False
    # the traditional scheme's drift does not count against m, n, v
    s = summary(P1)
    s["momentum_drift"].loc[dict(scheme="traditional")] = 1e-3
    assert A.momentum_round_off(s).holds is True


def test_traditional_and_answer_side_by_side():
    s1 = summary(P1)
    s1["L1_P"].loc[dict(scheme="traditional")] = 0.02
    s1["status"].loc[dict(problem="test2", scheme="traditional", alpha_p=0.0)] = "failed"
    s2 = summary(P2)                                 # 2D: the traditional scheme is as good as the others
    one, two = A.traditional(s1), A.traditional(s2, "test1-2d Ma=2")
    assert one.holds is True and two.holds is False
    verdicts = {v.key: v for v in A.answer(s1, s2)}
    assert set(verdicts) == set(A.FINDINGS)
    assert verdicts["traditional"].carries_over is False
    assert verdicts["momentum"].carries_over is True


def test_lattice_noise_and_equal_mass_lattices():
    s1, s2 = summary(P1, blip=0.02), summary(P2, blip=0.02)
    pairs = A.pairs(s1, s2)
    assert len(pairs) == 3
    assert A.lattice_noise(s1, s2, pairs).holds is False     # ratio 1
    s2["blip_P"][:] = 0.06
    side = A.lattice_noise(s1, s2, pairs)
    assert side.holds is True and side.numbers["median ratio"] == pytest.approx(3.0)
    s2["blip_P"].loc[dict(layout="equal-mass")] = 0.2
    assert A.equal_mass_lattices(s2, P2[:2]).holds is True
    s2["blip_P"].loc[dict(layout="equal-mass")] = 0.01
    assert A.equal_mass_lattices(s2, P2[:2]).holds is False


def test_transverse():
    assert A.transverse_ratio(np.array([1.0, -2.0]), np.array([0.0, 0.1])) == pytest.approx(0.05)
    assert A.transverse({"a": 0.01, "b": 0.02}).holds is False
    side = A.transverse({"a": 0.01, "b": 0.2})
    assert side.holds is True and side.numbers["runs above 0.05"] == 1
    assert A.transverse({}).holds is None


# --------------------------------------------------------------------------------------------
# The 2D standard problems (studies/standard2d.yaml)
# --------------------------------------------------------------------------------------------

STD = ["gresho-2d-50", "noh-2d-40", "sedov-2d-25", "square-2d-48"]


def standard_summary() -> xr.Dataset:
    """The standard study's shape: every blast safe with the flux (L1_P equal, shock at 0.5 h),
    the square's blip halved by the flux and the n-scheme's the lowest."""
    s = summary(STD, blip=0.2, l1=0.01)
    dims = tuple(s["L1_P"].dims)
    s["sedov_shock_offset_h"] = (dims, np.full(s["L1_P"].shape, 0.5))
    s["sedov_shock_offset_h"].loc[dict(problem=["gresho-2d-50", "noh-2d-40", "square-2d-48"])] = np.nan
    s["square_shape_error"] = (dims, np.full(s["L1_P"].shape, 0.1))
    sq = dict(problem="square-2d-48")
    s["blip_P"].loc[dict(**sq, alpha_p=[0.3, 1.0])] = 0.05
    s["blip_P"].loc[dict(**sq, scheme="n")] = 0.02
    # Sedov and Noh ran in one layout: the other is a missing cell
    for p in ("sedov-2d-25", "noh-2d-40"):
        s["status"].loc[dict(problem=p, layout="equal-mass")] = "missing"
        for v in ("L1_P", "blip_P", "sedov_shock_offset_h"):
            s[v].loc[dict(problem=p, layout="equal-mass")] = np.nan
    return s


def test_standard_findings_hold_on_a_summary_built_to_hold():
    got = {k: side for k, _, side in A.standard_answer(standard_summary())}
    assert set(got) == set(A.STANDARD_FINDINGS)
    assert got["sedov-flux"].holds is True and got["noh-flux"].holds is True
    assert got["sedov-flux"].numbers["settings"] == 4.0  # one layout ran, four schemes
    assert got["square-flux"].holds is True  # 0.05 < 0.5 x 0.2 at an equal L1_P
    assert got["square-n"].holds is True
    assert got["square-n"].numbers["n's lowest blip / the others' lowest"] == pytest.approx(0.02 / 0.05)


def test_blast_flux_fails_on_breaks_cost_or_a_shock_out_of_place():
    s = standard_summary()
    sed = dict(problem="sedov-2d-25", layout="equal-spacing", alpha_p=0.3, alpha_e=0.0)
    # three of four schemes broken three ways: a failure, 20% more L1_P, the shock 3 h ahead
    s["status"].loc[dict(sed, scheme="m")] = "failed"
    s["L1_P"].loc[dict(sed, scheme="n")] = 0.012
    s["sedov_shock_offset_h"].loc[dict(sed, scheme="v")] = 3.0
    side = A.blast_flux_worth(s, "sedov-2d-25")
    assert side.holds is False
    assert side.numbers["settings where it holds"] == 1.0 and side.numbers["failed at alpha_p 0.3: m"] == 1.0
    assert side.numbers["L1_P ratio n"] == pytest.approx(1.2)
    # a failure at alpha_p 0 takes the setting out (no baseline to compare with)
    s["status"].loc[dict(sed, scheme="traditional", alpha_p=0.0)] = "failed"
    assert A.blast_flux_worth(s, "sedov-2d-25").numbers["settings"] == 3.0


def test_square_n_advantage_lost_when_another_scheme_is_lower():
    s = standard_summary()
    s["blip_P"].loc[dict(problem="square-2d-48", scheme="v", layout="equal-mass", alpha_p=1.0, alpha_e=0.0)] = 0.01
    side = A.square_n_advantage(s, "square-2d-48")
    assert side.holds is False and side.numbers["lowest blip v"] == 0.01
    assert side.numbers["n's lowest blip / the others' lowest"] == pytest.approx(2.0)
    assert A.square_n_advantage(s.sel(scheme=["n"]), "square-2d-48").holds is None  # nobody to beat


def test_standard_section_of_the_readme_formats_the_verdicts(tmp_path):
    from pipeline.figures.draw2d import standard_lines

    text = "\n".join(standard_lines(standard_summary(), "results/standard2d"))
    assert text.count("### S") == len(A.STANDARD_FINDINGS) and "**Holds.**" in text
    assert "Not available" in "\n".join(standard_lines(None, tmp_path))


def test_round_off_blips_are_ties_and_not_blips_to_remove():
    s = standard_summary()
    sq = dict(problem="square-2d-48", layout="equal-spacing")
    # n and v in equal spacing keep the square exactly: blips at round-off, v's slightly lower
    s["blip_P"].loc[dict(sq, scheme="n")] = 2.2e-14
    s["blip_P"].loc[dict(sq, scheme="v")] = 2.0e-14
    side = A.square_n_advantage(s, "square-2d-48")
    assert side.holds is True and side.numbers["lowest blip v"] == 2.0e-14
    flux = A.mass_flux_blip(s, "square-2d-48")
    # 8 settings, 2 without a blip to remove: judged on the other 6 (all remove it: 0.05 < 0.1)
    assert flux.numbers["settings"] == 6.0 and flux.numbers["settings without a blip (round-off)"] == 2.0
    assert flux.holds is True
