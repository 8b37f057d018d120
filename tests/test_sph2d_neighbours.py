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


def _missing(mach, box, at=None):
    """The interacting pairs the list lacks: real-real by the minimum image, real-ghost by
    brute-force mirrors, ``(i, j)`` or ``(i, source, mirror)``. At the rebuild's state (``at``
    None: its positions and ``h``) every row entry must also lie within the skin radius (it
    raises otherwise); ``at = (x, y, h)`` a later state of the same slots, for the validity
    test (the list then holds more than it needs)."""
    nb, n = mach.nb, mach.n
    if at is None:
        x, y, h = mach.wk.Q[:n, 0].copy(), mach.wk.Q[:n, 1].copy(), mach.nb.href
    else:
        x, y, h = at
    q = mach.params.q_max
    order = mach.cst.order
    ng = int(nb.info[0])
    ghosts = {(int(order[s]), int(f)): g for g, (s, f) in enumerate(zip(nb.gsrc[:ng], nb.gflip[:ng]))}
    assert len(ghosts) == ng  # no ghost twice
    images = _images(box, x, y)
    missing = []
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
        got = set(reals.tolist())
        missing += [(i, j) for j in sorted(need - got)]
        if at is None:
            allowed = set(np.nonzero(r2 <= (q * (1 + SKIN) * hm) ** 2 * (1 + 1e-12))[0].tolist())
            assert got <= allowed, i
        # ghosts: every interacting image is listed (found by source and mirror)
        listed = {int(j) - n for j in row[row >= n]}
        for gx, gy, src, f in images:
            r2g = (x[i] - gx) ** 2 + (y[i] - gy) ** 2
            hit = np.nonzero(r2g <= (q * np.maximum(h[i], h[src])) ** 2)[0]
            missing += [(i, int(s), int(f[s])) for s in hit
                        if ghosts.get((int(order[s]), int(f[s]))) not in listed]
        # rev: the same pair seen from the partner's row
        for k in range(nb.start[i], nb.start[i + 1]):
            j = nb.nbr[k]
            if j < n:
                assert nb.nbr[nb.rev[k]] == i
    return missing


def _check(mach, box, at=None):
    """The list holds every interacting pair (:func:`_missing`)."""
    missing = _missing(mach, box, at)
    assert not missing, missing[:5]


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
    assert list_valid(mach.params, mach.box, mach.st, mach.cst, mach.nb)
    mach.evaluate()
    _check(mach, box)


def _h_now(mach):
    """Each slot's smoothing length at the machine's state (the rule the passes use)."""
    from pipeline.sph.dimension import smoothing_length
    st, prm, m = mach.st, mach.params, mach.cst.m
    return np.array([smoothing_length(2, prm.scheme, prm.eta, m[i], st.rho[i], st.h[i])
                     for i in range(mach.n)])


@pytest.mark.parametrize("sides, shift, valid", [
    (("periodic",) * 4, (1.0, 0.6), True),
    (("free",) * 4, (-0.8, 1.0), True),
    (("wall", "wall", "periodic", "periodic"), (0.0, 1.0), True),   # along the walls
    (("wall", "wall", "periodic", "periodic"), (1.0, 0.0), False),  # towards a wall
    (("periodic", "periodic", "free", "wall"), (0.0, 1.0), False),
])
def test_a_common_displacement_keeps_the_list_but_not_towards_a_wall(sides, shift, valid):
    """Every particle moved by the same vector, an h long (seven times the 0.15 h a particle
    may move on its own): the list stays valid and holds every pair, on any axis without a
    wall. Towards a wall it is not valid, and indeed it lacks pairs: the ghosts of the
    particles that came within reach of the wall (why the common displacement is 0 across a
    wall)."""
    from pipeline.sph2d.neighbours import list_valid
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    mach = Machine(random_set(300, seed=5, box=box), Numerics())
    assert mach.evaluate() == (0, -1)
    hmin = mach.nb.href.min()
    mach.st.x[:] += shift[0] * hmin
    mach.st.y[:] += shift[1] * hmin
    assert list_valid(mach.params, mach.box, mach.st, mach.cst, mach.nb) == valid
    missing = _missing(mach, box, at=(mach.st.x, mach.st.y, _h_now(mach)))
    assert (not missing) == valid, missing[:5]


@pytest.mark.parametrize("sides", [("periodic",) * 4, ("wall", "wall", "periodic", "periodic"),
                                   ("free", "wall", "free", "wall")])
def test_every_state_the_test_accepts_is_held_by_the_list(sides):
    """Random displacements (with a common drift) and a random growth of h (densities
    lowered), scaled to the largest the test accepts (bisection: the test is monotone in the
    scale), on eight random sets per box: the list holds every pair interacting at that state,
    ghosts included; a little beyond, the test refuses it."""
    from pipeline.sph2d.neighbours import list_valid
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    for seed in range(8):
        mach = Machine(random_set(300, seed=100 + seed, box=box), Numerics())
        assert mach.evaluate() == (0, -1)
        st, n, h0 = mach.st, mach.n, mach.nb.href.copy()
        rng = np.random.default_rng(seed)
        x0, y0, rho0 = st.x.copy(), st.y.copy(), st.rho.copy()
        drift = np.where([box.left != "wall", box.bottom != "wall"], rng.normal(0, 1, 2), 0.0)
        dx = h0 * (rng.normal(0, 0.2, n) + drift[0])
        dy = h0 * (rng.normal(0, 0.2, n) + drift[1])
        grow = rng.uniform(0.0, 0.1, n) * (rng.uniform(0, 1, n) < 0.3)  # h_i (1 + t grow_i)

        def at(t):
            st.x[:], st.y[:] = x0 + t * dx, y0 + t * dy
            st.rho[:] = rho0 / (1 + t * grow) ** 2  # h = eta (m/rho)^(1/2)
            return list_valid(mach.params, mach.box, st, mach.cst, mach.nb)

        lo, hi = 0.0, 8.0
        assert at(lo) and not at(hi)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if at(mid) else (lo, mid)
        assert not at(1.001 * lo)
        assert at(lo)
        _check(mach, box, at=(st.x, st.y, _h_now(mach)))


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
