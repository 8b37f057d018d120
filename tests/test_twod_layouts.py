"""2D layouts: lattices, periodic tiling, shapes cut from lattices, masses, h, e (docs/equations.md, 2D layouts)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline import cases
from pipeline.oned import solver
from pipeline.twod.config import case_from_dict
from pipeline.twod.layouts import initial_particles


def _rows(p):
    return np.unique(p.y)


def test_test1_2d_equal_spacing_is_the_1d_layout_in_every_row():
    """Spacing 1/400 over 1.4 x 0.05: 560 columns (the 1D count) x 20 rows, m = rho Delta^2,
    and each row's x equals the 1D layout's x (the same cell centres)."""
    p = initial_particles(cases.make_run("test1-2d", layout="equal-spacing"))
    assert p.n == 560 * 20
    rows = _rows(p)
    assert rows.size == 20
    np.testing.assert_allclose(np.diff(rows), 0.05 / 20, rtol=1e-12)  # rows tile the period
    assert rows[0] == pytest.approx(0.05 / 40, rel=1e-12)
    x1d = solver.initial_particles(cases.make_run("test1", layout="equal-spacing")).x
    for y in rows:
        assert np.array_equal(np.sort(p.x[p.y == y]), x1d)
    delta = 1.0 / 400.0
    rho = np.where((p.x >= 0.8) & (p.x < 1.2), 0.25, 1.0)
    np.testing.assert_allclose(p.rho, rho, rtol=0)
    np.testing.assert_allclose(p.m, rho * delta ** 2, rtol=1e-12)
    np.testing.assert_allclose(p.h, 1.2 * delta, rtol=1e-12)  # h = eta (m/rho)^(1/2)
    np.testing.assert_array_equal(p.vx, np.where(p.x < 0.6, 1.0, 0.0))
    assert np.all(p.vy == 0.0) and np.all(p.e == 0.0)  # barotropic: e = 0
    assert (p.box.bottom, p.box.top, p.box.ymax - p.box.ymin) == ("periodic", "periodic", 0.05)


def test_test1_2d_equal_mass_rounds_rows_to_tile_the_period():
    """m = 4e-6 (1D m = 0.002 at rho 1, squared). rho 1: spacing 0.002, 25 rows, 500 columns
    over the outer length 1.0. rho 0.25: sqrt(m/rho) = 0.004, 0.05/0.004 = 12.5 rows -> 13
    (halves up), Delta_y = 0.05/13, Delta_x = m/(rho Delta_y) = 0.00416 -> 0.4/0.00416 = 96.15
    -> 96 columns."""
    p = initial_particles(cases.make_run("test1-2d", layout="equal-mass"))
    mid = (p.x >= 0.8) & (p.x < 1.2)
    assert np.count_nonzero(~mid) == 500 * 25
    assert np.count_nonzero(mid) == 96 * 13
    assert np.unique(p.y[mid]).size == 13
    np.testing.assert_allclose(p.m[~mid], 4e-6, rtol=1e-12)
    np.testing.assert_allclose(p.m[mid], 0.25 * (0.4 / 96) * (0.05 / 13), rtol=1e-12)
    # every region's density is exact: mass per region = rho * area
    np.testing.assert_allclose(p.m[mid].sum(), 0.25 * 0.4 * 0.05, rtol=1e-12)
    np.testing.assert_allclose(p.m[~mid].sum(), 1.0 * 1.0 * 0.05, rtol=1e-12)


def test_test2_2d_energy_from_pressure_and_refine():
    """Ideal gas 5/3: e = P/((gamma - 1) rho) = 1.5 on both sides; refine 2 halves the spacing
    (4x the particles) and divides the mass by 4."""
    p1 = initial_particles(cases.make_run("test2-2d", layout="equal-spacing"))
    p2 = initial_particles(cases.make_run("test2-2d", layout="equal-spacing", refine=2))
    np.testing.assert_allclose(p1.e, 1.5, rtol=1e-14)
    assert p1.n == 800 * 20 and p2.n == 4 * p1.n
    assert p2.m.max() == pytest.approx(p1.m.max() / 4, rel=1e-12)
    # equal-mass, rho 0.1: sqrt(1e-6/0.1) = 0.00316 -> 16 rows of 0.003125, Delta_x = 0.0032,
    # 1.0/0.0032 = 312.5 -> 313 columns
    pm = initial_particles(cases.make_run("test2-2d", layout="equal-mass"))
    light = pm.rho == 0.1
    assert np.count_nonzero(light) == 313 * 16
    assert np.count_nonzero(~light) == 1000 * 50


def test_impact_2d_counts_and_states():
    """Spacing 1/200: projectile 0.6 x 1.2 -> 120 x 240, plate 0.8 x 2.4 -> 160 x 480."""
    p = initial_particles(cases.make_run("impact-2d", layout="equal-spacing"))
    assert p.n == 120 * 240 + 160 * 480
    proj = p.x < 0.6
    assert np.count_nonzero(proj) == 120 * 240
    assert np.all(np.abs(p.y[proj]) < 0.6) and np.abs(p.y[~proj]).max() == pytest.approx(1.2 - 1 / 400, rel=1e-12)
    np.testing.assert_array_equal(p.vx, np.where(proj, 0.5328, 0.0))
    # P = 0 at the reference density of the polynomial EOS: e = 0
    assert np.all(p.e == 0.0)
    assert p.material_names == ("aluminium", "light")
    np.testing.assert_array_equal(p.material, np.where((p.x >= 0.8) & (p.x < 1.2), 1, 0))
    assert (p.box.xmin, p.box.xmax, p.box.ymin, p.box.ymax) == (0.0, 1.4, -1.2, 1.2)


def test_noh_disc_cut_from_a_lattice():
    """The lattice with the centre at a cell corner, cut to r <= 1: every kept point inside,
    every dropped lattice point outside, the 4-fold symmetry of the lattice, v = -rhat,
    e = P/((gamma - 1) rho) = 1e-6/(2/3)."""
    p = initial_particles(cases.make_run("noh-2d", layout="equal-spacing"))
    r = np.hypot(p.x, p.y)
    assert r.max() <= 1.0
    g = (np.arange(-100, 100) + 0.5) * 0.01
    gx, gy = np.meshgrid(g, g, indexing="ij")
    assert p.n == np.count_nonzero(np.hypot(gx, gy) <= 1.0)
    # about pi / Delta^2 = 31,416 particles (within the boundary's staircase, ~perimeter/Delta)
    assert abs(p.n - math.pi / 1e-4) < 2 * math.pi / 0.01
    pts = {(round(x, 9), round(y, 9)) for x, y in zip(p.x, p.y)}
    assert {(round(-y, 9), round(x, 9)) for x, y in pts} == pts
    np.testing.assert_allclose(p.vx * p.x + p.vy * p.y, -r, rtol=1e-12)  # v . r = -r
    np.testing.assert_allclose(np.hypot(p.vx, p.vy), 1.0, rtol=1e-12)
    np.testing.assert_allclose(p.e, 1.5e-6, rtol=1e-12)
    np.testing.assert_allclose(p.m, 1e-4, rtol=1e-12)


def test_later_regions_are_cut_out_of_earlier_ones():
    """A disc inside a rectangle: no rectangle particle inside it; the disc's own lattice
    (centre at a cell corner) fills it."""
    d = {
        "dimension": 2,
        "materials": {"gas": {"eos": "ideal", "gamma": 1.4}},
        "regions": [
            {"shape": "rect", "x0": 0.0, "x1": 0.4, "y0": 0.0, "y1": 0.4, "material": "gas", "rho": 1.0, "P": 1.0},
            {"shape": "disc", "cx": 0.2, "cy": 0.2, "r": 0.1, "material": "gas", "rho": 4.0, "P": 1.0},
        ],
        "t_end": 0.1, "spacing": 0.01, "mass": 1e-4,
    }
    case = case_from_dict("cut", d)
    p = initial_particles(cases.make_run(case, layout="equal-spacing"))
    inside = np.hypot(p.x - 0.2, p.y - 0.2) <= 0.1
    assert np.all(p.rho[inside] == 4.0) and np.all(p.rho[~inside] == 1.0)
    # the rectangle's lattice and the disc's lattice coincide here (both have cell corners at
    # multiples of 0.01), so the count is just the 40 x 40 lattice
    assert p.n == 1600
    # e from P: P / ((gamma - 1) rho)
    np.testing.assert_allclose(p.e[inside], 1.0 / (0.4 * 4.0), rtol=1e-14)
    # equal mass: the disc's spacing is sqrt(m / rho) = 0.005 (4x the particles per area)
    pm = initial_particles(cases.make_run(case, layout="equal-mass"))
    ins = np.hypot(pm.x - 0.2, pm.y - 0.2) <= 0.1
    np.testing.assert_allclose(pm.m, 1e-4, rtol=1e-12)
    assert abs(np.count_nonzero(ins) - math.pi * 0.01 / 0.005 ** 2) < 2 * math.pi * 0.1 / 0.005


def test_layout_is_deterministic():
    a = initial_particles(cases.make_run("test3-2d", layout="equal-mass"))
    b = initial_particles(cases.make_run("test3-2d", layout="equal-mass"))
    for k in ("x", "y", "vx", "vy", "rho", "e", "h", "m", "material"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
