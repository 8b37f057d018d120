"""Neighbour lists against brute force: free, periodic wrap, walls (ghosts), rev index."""

import numpy as np
import pytest

from _sph2d_helpers import random_set, warm
from pipeline.config import Numerics
from pipeline.twod.particles import Box
from pipeline.twod.solver import SKIN, Machine, run_particles


@pytest.fixture(scope="module", autouse=True)
def _warm():
    warm()


def _images(box, x, y):
    """Brute-force ghost images: ``(x, y, source, flip)`` of every wall mirror (corners too)."""
    out = [(x, y, np.arange(x.size), np.zeros(x.size, dtype=int))]
    for side, bit in (("left", 1), ("right", 2)):
        if getattr(box, side) == "wall":
            at = box.xmin if side == "left" else box.xmax
            out.append((2 * at - x, y, np.arange(x.size), np.full(x.size, bit)))
    base = list(out)
    for side, bit in (("bottom", 4), ("top", 8)):
        if getattr(box, side) == "wall":
            at = box.ymin if side == "bottom" else box.ymax
            for gx, gy, src, f in base:
                out.append((gx, 2 * at - gy, src, f | bit))
    return [o for o in out[1:]]


def _check(mach, box):
    """Every interacting pair (real-real by the minimum image, real-ghost by brute-force
    mirrors) is in the row, and every row entry is within the skin radius."""
    nb, n = mach.nb, mach.n
    x, y = mach.wk.Q[:n, 0].copy(), mach.wk.Q[:n, 1].copy()
    h = mach.nb.href
    q = mach.params.q_max
    order = mach.cst.order
    ng = int(nb.info[0])
    ghosts = {(int(order[s]), int(f)): g for g, (s, f) in enumerate(zip(nb.gsrc[:ng], nb.gflip[:ng]))}
    assert len(ghosts) == ng  # no ghost twice
    images = _images(box, x, y)
    for i in range(n):
        row = nb.nbr[nb.start[i]:nb.start[i + 1]]
        assert len(set(row.tolist())) == row.size  # no pair twice
        reals = row[row < n]
        assert np.all(np.diff(reals) > 0)  # in increasing index (the cell order)
        dx = x[i] - x
        dy = y[i] - y
        if box.periodic_x:
            dx -= (box.xmax - box.xmin) * np.round(dx / (box.xmax - box.xmin))
        if box.periodic_y:
            dy -= (box.ymax - box.ymin) * np.round(dy / (box.ymax - box.ymin))
        r2 = dx * dx + dy * dy
        hm = np.maximum(h[i], h)
        need = set(np.nonzero((r2 <= (q * hm) ** 2) & (np.arange(n) != i))[0].tolist())
        allowed = set(np.nonzero(r2 <= (q * (1 + SKIN) * hm) ** 2 * (1 + 1e-12))[0].tolist())
        got = set(reals.tolist())
        assert need <= got <= allowed, i
        # ghosts: every interacting image is listed (found by source and mirror)
        listed = {int(j) - n for j in row[row >= n]}
        for gx, gy, src, f in images:
            r2g = (x[i] - gx) ** 2 + (y[i] - gy) ** 2
            hit = np.nonzero(r2g <= (q * np.maximum(h[i], h[src])) ** 2)[0]
            for s in hit:
                assert ghosts.get((int(order[s]), int(f[s]))) in listed, (i, s, f[s])
        # rev: the same pair seen from the partner's row
        for k in range(nb.start[i], nb.start[i + 1]):
            j = nb.nbr[k]
            if j < n:
                assert nb.nbr[nb.rev[k]] == i


@pytest.mark.parametrize("sides", [
    ("free",) * 4,
    ("periodic", "periodic", "free", "free"),
    ("periodic",) * 4,
    ("wall", "wall", "periodic", "periodic"),
    ("wall", "free", "wall", "wall"),
])
def test_neighbour_sets_match_brute_force(sides):
    """On a random set of 300 particles in [0,1]^2 (h varying by 20 % so that the larger h
    decides), for each boundary combination."""
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    p = random_set(300, seed=21, box=box)
    mach = Machine(p, Numerics())
    assert mach.evaluate() == (0, -1)
    _check(mach, box)


@pytest.mark.parametrize("sides", [("periodic",) * 4, ("wall",) * 4, ("free", "wall", "periodic", "periodic")])
def test_tenfold_range_of_h_matches_brute_force(sides):
    """h over a tenfold range (a low-density disc with four times the spacing's h, a dense band
    with a third of it), so that small-h particles must list the far big-h ones that reach them
    (the transposed half of the adaptive search), on periodic, walled (corners) and mixed
    boxes. 1600 particles: the big-h disc is still a few dozen particles."""
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    p = random_set(1600, seed=31, box=box)
    r = np.hypot(p.x - 0.3, p.y - 0.6)
    p.rho[r < 0.15] /= 16.0  # h = eta (m/rho)^(1/2): four times larger
    p.rho[p.y < 0.15] *= 9.0  # a third
    mach = Machine(p, Numerics())
    assert mach.evaluate() == (0, -1)
    h = mach.nb.href
    assert h.max() / h.min() > 10.0
    _check(mach, box)


def test_list_follows_moving_particles():
    """After steps with rebuilds (particles re-sorted), the list still holds every pair."""
    box = Box(0.0, 1.0, 0.0, 1.0, "periodic", "periodic", "wall", "wall")
    p = random_set(250, seed=23, box=box)
    p.vx[:] *= 3
    mach = Machine(p, Numerics(dt0=5e-4))
    c = mach.ctl
    from pipeline.sph2d import state as S
    c.iv[S.IV_NSTEPS], c.fs[S.FS_DT_LAST], c.fs[S.FS_T_END] = 40, 5e-4, 0.02
    c.iv[S.IV_TARGET_STEP], c.iv[S.IV_REBUILD] = 40, 1
    mach.advance(40)
    assert c.iv[S.IV_STATUS] == S.OK and mach.nb.info[S.INFO_REBUILDS] >= 2  # rebuilt along the way
    from pipeline.sph2d.neighbours import list_valid
    assert list_valid(mach.params, mach.st, mach.cst, mach.nb)
    mach.evaluate()
    _check(mach, box)


def test_period_too_small_is_a_failed_run():
    """A period not above 2 q_max h fails the run with a message naming the period."""
    box = Box(0.0, 1.0, 0.0, 0.3, "free", "free", "periodic", "periodic")
    p = random_set(100, seed=2, box=box, spread=1.0)
    p.y[:] = p.y * 0.3
    p.h[:] = 0.2
    ds = run_particles(p, Numerics(scheme="traditional", dt0=1e-3, snapshots=2), 2e-3, threads=1, progress=False)
    assert ds.attrs["status"] == "failed"
    assert "periodic y period 0.3 does not exceed 2 q_max h" in ds.attrs["failure"]
    assert ds.sizes["time"] == 1
