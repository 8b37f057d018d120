"""The colliding rubber rings of Gray, Monaghan and Swift (2001), ``rings-2d``: the annulus shape,
the rings window's scores (the fragment counter, the bounce) on synthetic data, bad input, and
one small run (docs/equations.md, the colliding rings)."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from pipeline import cases
from pipeline.config import ConfigError
from pipeline.twod import cases as cases_2d
from pipeline.twod.config import Case2D
from pipeline.twod.exact import solve_case
from pipeline.twod.layouts import initial_particles
from pipeline.twod.metrics import fragments, rings_scores


def _lattice(x0, y0, nx, ny, d=1.0):
    xs, ys = np.meshgrid(x0 + d * np.arange(nx), y0 + d * np.arange(ny), indexing="ij")
    return xs.ravel(), ys.ravel()


# --- the fragment counter -----------------------------------------------------------------


def test_fragments_of_synthetic_point_sets():
    """Friends of friends with the link 1.5 spacings: a lattice is one fragment (its diagonal
    neighbours at sqrt(2) < 1.5 link it even through a missing row's ends); two lattices 1.6
    apart are two, 1.4 apart one; a lone point is its own; the labels number the components."""
    x, y = _lattice(0.0, 0.0, 10, 6)
    assert fragments(x, y, 1.5)[0] == 1
    # a diagonal chain: each step sqrt(2) = 1.414 < 1.5 joins
    assert fragments(np.arange(8.0), np.arange(8.0), 1.5)[0] == 1
    assert fragments(np.arange(8.0), np.arange(8.0), 1.4)[0] == 8
    for gap, count in ((1.6, 2), (1.4, 1)):
        x2, y2 = _lattice(9.0 + gap, 0.0, 4, 6)
        n, label = fragments(np.r_[x, x2], np.r_[y, y2], 1.5)
        assert n == count
        if count == 2:
            assert set(label[:x.size]) != set(label[x.size:])
    n, label = fragments(np.r_[x, 30.0], np.r_[y, 30.0], 1.5)
    assert n == 2 and label[-1] != label[0] and np.all(label[:-1] == label[0])
    assert fragments(np.zeros(0), np.zeros(0), 1.5)[0] == 0


def test_rings_scores_of_synthetic_velocities():
    """An elastic bounce (velocities reversed) gives restitution 1 and velocity ratio -1; a
    perfectly plastic one (both at rest) 0 and 0; still closing at half speed -0.5 and 0.5; one
    ring reversed and the other not: the ratio is the worse ring's. Largest fragment: its mass
    over the total."""
    v0 = np.array([[2.0, 0.0], [-2.0, 0.0]])
    m = np.ones(6)
    two = np.array([0, 0, 0, 1, 1, 1])
    s = rings_scores(v0, -v0, m, two, 2)
    assert s["rings_restitution"] == pytest.approx(1.0, rel=1e-15)
    assert s["rings_velocity_ratio"] == pytest.approx(-1.0, rel=1e-15)
    assert s["rings_fragments"] == 2.0 and s["rings_largest_fragment"] == 0.5
    s = rings_scores(v0, np.zeros((2, 2)), m, np.zeros(6, dtype=np.int64), 1)
    assert s["rings_restitution"] == 0.0 and s["rings_velocity_ratio"] == 0.0
    assert s["rings_fragments"] == 1.0 and s["rings_largest_fragment"] == 1.0
    s = rings_scores(v0, 0.5 * v0, m, two, 2)
    assert s["rings_restitution"] == pytest.approx(-0.5) and s["rings_velocity_ratio"] == pytest.approx(0.5)
    s = rings_scores(v0, np.array([[-1.0, 0.5], [-1.0, 0.0]]), m, np.array([0, 0, 0, 0, 1, 2]), 3)
    assert s["rings_restitution"] == 0.0  # the same x velocity: no relative motion along x
    assert s["rings_velocity_ratio"] == pytest.approx(0.5)  # the right ring still moves left
    assert s["rings_largest_fragment"] == pytest.approx(4.0 / 6.0)


# --- the case, the annulus, bad input -------------------------------------------------------


def test_the_case_follows_the_paper():
    """Rubber E = 1e7, nu = 0.3975: K = E/(3(1 - 2 nu)), G = E/(2(1 + nu)), P = K (rho - 1)
    (barotropic Ma = 1/c0); annuli 0.03 to 0.04, centres 0.082 apart, each at 0.059 c0 towards
    the other; the equal-spacing lattice cut to the annuli: about pi (0.04^2 - 0.03^2)/Delta^2
    particles each, mass rho Delta^2."""
    case = cases.get("rings-2d")
    K, G = 1e7 / (3 * (1 - 2 * 0.3975)), 1e7 / (2 * 1.3975)
    mat = case.material("rubber")
    assert mat.param("Ma") == pytest.approx(1.0 / math.sqrt(K), rel=1e-15)
    assert dict(mat.strength)["G"] == pytest.approx(G, rel=1e-15)
    a, b = case.regions
    assert (a.shape, a.r_in, a.r, b.cx - a.cx) == ("annulus", 0.03, 0.04, pytest.approx(0.082, rel=1e-15))
    assert a.vx == pytest.approx(0.059 * math.sqrt(K), rel=1e-15) and b.vx == -a.vx
    p = initial_particles(cases.make_run("rings-2d", layout="equal-spacing"))
    d = case.spacing
    for k, ring in enumerate(case.regions):
        sel = ring.contains(p.x, p.y)
        # the lattice cut to the ring: its area over Delta^2 to within the cells along its two
        # edges (perimeter / Delta), a loose bound; measured 980 against 977.4
        assert abs(sel.sum() - ring.area / d ** 2) < 2.0 * math.pi * (ring.r + ring.r_in) / d
        r = np.hypot(p.x[sel] - ring.cx, p.y[sel] - ring.cy)
        assert r.min() >= ring.r_in and r.max() <= ring.r
    assert np.all(p.m == pytest.approx(d * d, rel=1e-15))
    sol = solve_case(case, 0.0)
    assert np.array_equal(sol.body_of(p.x, p.y) >= 0, np.ones(p.n, dtype=bool))


def _rings(**changes) -> dict:
    data = copy.deepcopy(cases_2d.BUILTIN["rings-2d"])
    for path, value in changes.items():
        *head, last = path.split(".")
        node = data
        for k in head:
            node = node[int(k)] if k.isdigit() else node[k]
        if value is None:
            del node[last]
        else:
            node[last] = value
    return data


@pytest.mark.parametrize("changes, fragment", [
    ({"regions.0.r_in": 0.05}, "regions[0].r_in: got 0.05; allowed: 0 < r_in < r"),
    ({"regions.0.r_in": 0.0}, "regions[0].r_in: got 0.0; allowed: 0 < r_in < r"),
    ({"regions.0.r_in": None}, "regions[0].r_in: missing; an annulus region needs cx, cy, r_in, r"),
    ({"regions.0.x0": 0.0}, "unknown key"),
    ({"window.link": 0.5}, "window.link: got 0.5; allowed: a number >= 1"),
    ({"window.band": 0.5}, "unknown key"),
])
def test_bad_input_is_a_one_line_error(changes, fragment):
    with pytest.raises(ConfigError) as err:
        Case2D.from_dict("rings-x", _rings(**changes))
    assert fragment in str(err.value) and "\n" not in str(err.value)


def test_a_disc_refuses_r_in_and_annuli_refuse_the_cvt_layouts():
    data = copy.deepcopy(cases_2d.BUILTIN["noh-2d"])
    data["regions"][0]["r_in"] = 0.5
    with pytest.raises(ConfigError, match="unknown key"):
        Case2D.from_dict("noh-x", data)
    with pytest.raises(ConfigError, match="an annulus region has no centroidal tessellation"):
        initial_particles(cases.make_run("rings-2d", layout="cvt-equal-volume"))


def test_the_rings_window_needs_bodies_apart():
    one = _rings()
    one["regions"] = one["regions"][:1]
    with pytest.raises(ConfigError, match="two or more regions"):
        solve_case(Case2D.from_dict("rings-x", one), 0.0)
    near = _rings(**{"regions.1.cx": 0.0})
    with pytest.raises(ConfigError, match="bodies apart"):
        solve_case(Case2D.from_dict("rings-x", near), 0.0)


# --- two small runs -----------------------------------------------------------------------

#: the small runs: the rings at 0.002 (1,096 particles, 5 rows across a ring; the built-in has
#: 0.0015), Gray et al.'s numerics (no mass flux), with and without the artificial stress, to
#: the built-in's t_end (about 7 s each)
SMALL_SPACING = 0.002


def _small_run(epsilon: float):
    from pipeline.twod.metrics import run_metrics
    from pipeline.twod.solver import run_case

    case = Case2D.from_dict("rings-small", cases_2d.rings(spacing=SMALL_SPACING))
    config = cases.make_run(case, timestep="cfl", alpha_p=0.0, artificial_stress=epsilon, snapshots=8)
    ds = run_case(config, threads=1)
    return ds, run_metrics(ds)


@pytest.fixture(scope="module")
def bounced():
    return _small_run(0.3)


@pytest.fixture(scope="module")
def broken():
    return _small_run(0.0)


def test_with_the_artificial_stress_the_rings_bounce_and_stay_whole(bounced):
    """Measured at this spacing: restitution 0.70, 2 fragments at every snapshot. Asserted: each
    ring's centre-of-mass velocity reversed with restitution above 0.5 (rings glued together or
    broken, as below, give about 0.1 or less), two fragments of half the mass each at the end
    and never more than two (a broken ring adds fragments)."""
    ds, rec = bounced
    assert rec["status"] == "ok"
    assert rec["rings_velocity_ratio"] < -0.5 and rec["rings_restitution"] > 0.5
    assert rec["rings_fragments"] == 2.0 and rec["rings_fragments_max"] == 2.0
    assert rec["rings_largest_fragment"] == pytest.approx(0.5, abs=1e-12)


def test_without_the_artificial_stress_the_rings_break(broken):
    """The tensile instability: measured 7 fragments (the largest 0.43 of the mass) and
    restitution 0.12. Asserted: more than 2 fragments at some snapshot and at the end, the
    largest below the 0.5 of a whole ring, and no elastic bounce (restitution below 0.3)."""
    ds, rec = broken
    assert rec["status"] == "ok"
    assert rec["rings_fragments_max"] > 2 and rec["rings_fragments"] > 2
    assert rec["rings_largest_fragment"] < 0.5 - 1e-12
    assert rec["rings_restitution"] < 0.3


@pytest.mark.parametrize("which", ["bounced", "broken"])
def test_the_rings_conserve_momentum_to_round_off(which, request):
    """Free surfaces and no external force: the total momentum stays 0 in x and y (the rings'
    momenta are opposite) to round-off, below 1e-13 of sum m |v| at every snapshot (measured
    below 1e-15; the pressure, deviatoric and artificial-stress pair forces are antisymmetric
    in the pair)."""
    ds, rec = request.getfixturevalue(which)
    assert rec["momentum_drift"] < 1e-13 and rec["momentum_y_drift"] < 1e-13
    m = np.asarray(ds["m"])
    for k in range(ds.sizes["time"]):
        s = ds.isel(time=k)
        vx, vy = np.asarray(s["vx"]), np.asarray(s["vy"])
        scale = float(np.sum(m * np.hypot(vx, vy)))
        assert abs(float(np.sum(m * vx))) < 1e-13 * scale
        assert abs(float(np.sum(m * vy))) < 1e-13 * scale


def test_the_rings_maps_draw_the_runs_at_four_times(bounced, broken, tmp_path):
    """``pipeline aggregate``'s rings maps: the first scheme's runs at the smallest alpha_p, one
    row per artificial stress, the particles of the snapshot nearest each fraction of t_end."""
    from pipeline import io as pio
    from pipeline.figures.study import RINGS_MAP_TIMES, rings_maps, rings_runs

    runs_dir = tmp_path / "runs"
    runs_dir.mkdir()
    rows = []
    for k, (eps, (ds, rec)) in enumerate(((0.3, bounced), (0.0, broken))):
        pio.write_dataset(ds, runs_dir / f"run{k}.nc")
        rows.append({"run_id": f"run{k}", "status": "ok", "problem": "rings-small", "scheme": "m",
                     "alpha_p": 0.0, "artificial_stress": eps})
    rows.append({"run_id": "gone", "status": "ok", "problem": "rings-small", "scheme": "m", "alpha_p": 0.0,
                 "artificial_stress": 0.5})  # no file: left out
    runs = rings_runs(rows, runs_dir)
    assert list(runs) == ["m artificial_stress 0", "m artificial_stress 0.3"]
    fig = rings_maps(runs)
    axes = fig.get_axes()
    assert len(axes) == 2 * len(RINGS_MAP_TIMES)
    ds = runs["m artificial_stress 0.3"]
    last = ds.isel(time=-1)
    drawn = axes[-1].collections[0].get_offsets()
    assert np.array_equal(np.asarray(drawn), np.column_stack([last["x"].values, last["y"].values]))
    for d in runs.values():
        d.close()


def test_the_report_tabulates_the_rings():
    """report.md's rings section: one row per completed rings run with its swept setting and
    scores; runs of other problems (no rings score) and failed runs are left out."""
    import xarray as xr

    from pipeline.report import _rings, _Study

    summary = xr.Dataset({"status": (("problem", "artificial_stress"), np.full((2, 2), "ok"))},
                         coords={"problem": ["rings-2d", "sedov-2d"], "artificial_stress": [0.0, 0.3]})
    scores = {"rings_restitution": 0.75, "rings_fragments": 2.0, "rings_fragments_max": 2.0, "rings_largest_fragment": 0.5}
    rows = [{"run_id": "a", "status": "ok", "problem": "rings-2d", "artificial_stress": 0.3, **scores},
            {"run_id": "b", "status": "ok", "problem": "rings-2d", "artificial_stress": 0.0, **scores,
             "rings_restitution": 0.01, "rings_fragments": 10.0},
            {"run_id": "c", "status": "failed", "problem": "rings-2d", "artificial_stress": 0.0, **scores},
            {"run_id": "d", "status": "ok", "problem": "sedov-2d", "artificial_stress": 0.0,
             **{k: math.nan for k in scores}}]
    text = "\n".join(_rings(_Study.of(summary, rows)))
    assert text.startswith("## The colliding rings")
    lines = [ln for ln in text.splitlines() if ln.startswith("| rings-2d")]
    assert lines == ["| rings-2d | 0.3 | 0.75 | 2 | 2 | 0.5 |", "| rings-2d | 0 | 0.01 | 10 | 2 | 0.5 |"]
    assert "sedov" not in text
