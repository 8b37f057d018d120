"""The cvt layouts: Lloyd iterations to equal-volume centroidal cells on a disc.

The cells are checked independently of the tessellation code: a fine lattice of sample points
is given to the site with the smallest power distance ``|p - s_i|^2 - w_i`` (a k-d tree on the
lifted sites ``(x, y, sqrt(W - w_i))``, W = max w), so each cell's area and centroid are
counted, not taken from the convex-hull construction.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from pipeline import cases
from pipeline.twod import cvt
from pipeline.twod.config import case_from_dict
from pipeline.twod.layouts import initial_particles

R, D = 0.2, 0.01  # about 1,260 cells


@pytest.fixture(scope="module")
def tess():
    return cvt.cvt_disc(0.0, 0.0, R, D)


@pytest.fixture(scope="module")
def sampled(tess):
    """Areas and centroids of the power cells counted on 900 samples per cell."""
    ds = D / 30.0
    g = (np.arange(-int(round(R / ds)), int(round(R / ds))) + 0.5) * ds
    sx, sy = np.meshgrid(g, g, indexing="ij")
    keep = np.hypot(sx, sy) <= R
    sx, sy = sx[keep], sy[keep]
    lift = np.sqrt(tess.weight.max() - tess.weight)
    _, owner = cKDTree(np.column_stack([tess.x, tess.y, lift])).query(np.column_stack([sx, sy, np.zeros(sx.size)]))
    n = tess.x.size
    count = np.bincount(owner, minlength=n).astype(float)
    area = count * (math.pi * R * R / sx.size)
    cx = np.bincount(owner, sx, n) / count
    cy = np.bincount(owner, sy, n) / count
    return area, cx, cy


def test_cell_volume_spread_below_one_percent(tess, sampled):
    area, _, _ = sampled
    # the counted cells: a cell's count errs by the samples its edge cuts, about
    # perimeter / sample spacing = 4 x 30 of 900 samples crossed, each half in: a few tenths
    # of a percent RMS (measured: 0.65 % at 400 samples per cell, 0.23 % at 1,600)
    assert area.std() / area.mean() < 0.01
    # and agree with the tessellation's own volumes cell by cell to that sampling error
    # (measured worst: 2.8 % at 400 samples per cell, 1.2 % at 1,600)
    assert np.max(np.abs(area / tess.volume - 1.0)) < 0.03
    # the tessellation's volumes: equal to its Newton tolerance (1e-4 RMS), and summing to the
    # disc's area
    assert (tess.volume.max() - tess.volume.min()) / tess.volume.mean() < 0.01
    assert tess.volume.std() / tess.volume.mean() < 1e-3
    assert tess.volume.sum() == pytest.approx(math.pi * R * R, rel=1e-12)
    # the counted cells cover the disc (the samples are inside it: their total is pi R^2 up to
    # the lattice's staircase along the circle)
    assert area.sum() == pytest.approx(math.pi * R * R, rel=1e-3)


def test_sites_are_centroids_inside_the_disc(tess, sampled):
    _, cx, cy = sampled
    # Lloyd stops when no site moves by more than 1e-2 D; the counted centroid adds its own
    # sampling error (< D/20 / sqrt(400) per coordinate, far below 0.05 D)
    assert np.max(np.hypot(cx - tess.x, cy - tess.y)) < 0.05 * D
    r = np.hypot(tess.x, tess.y)
    assert r.max() < R
    # the cells follow the circle: the outer sites sit about half a spacing inside it
    assert r.max() > R - D
    # about pi R^2 / D^2 cells
    assert abs(tess.x.size - math.pi * R * R / D ** 2) < 2 * math.pi * R / D


def test_cvt_layout_masses_are_rho_times_the_cells(tess):
    d = {
        "dimension": 2,
        "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [{"shape": "disc", "cx": 0.0, "cy": 0.0, "r": R, "material": "gas", "rho": 2.0,
                     "P": 1e-6, "v_radial": -1.0}],
        "t_end": 0.1, "spacing": D, "mass": 2.0 * D * D,
        "window": {"kind": "noh", "r_max": 0.1},
    }
    case = case_from_dict("small-noh", d)
    vol = initial_particles(cases.make_run(case, layout="cvt-equal-volume"))
    mass = initial_particles(cases.make_run(case, layout="cvt-equal-mass"))
    # mass = rho D^2 gives the same spacing sqrt(m / rho) = D: the same tessellation
    assert np.array_equal(vol.x, mass.x) and np.array_equal(vol.m, mass.m)
    assert vol.m.sum() == pytest.approx(2.0 * math.pi * R * R, rel=1e-12)
    assert vol.m.std() / vol.m.mean() < 1e-3
    np.testing.assert_allclose(vol.h, 1.2 * np.sqrt(vol.m / 2.0), rtol=1e-14)
    np.testing.assert_allclose(np.hypot(vol.vx, vol.vy), 1.0, rtol=1e-12)
    # deterministic: the fixture's tessellation, computed separately, is bit-identical
    assert np.array_equal(tess.x, vol.x) and np.array_equal(tess.y, vol.y)
    assert np.array_equal(2.0 * tess.volume, vol.m)
