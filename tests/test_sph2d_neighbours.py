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


def _largest_accepted(mach, fx, fy, grow, hi):
    """Move the machine's particles to ``r_0 + t f`` with ``h_i`` grown by ``1 + t grow_i``
    (densities lowered) for the largest ``t`` in ``(0, hi)`` the validity test accepts
    (bisection: the test is monotone in ``t``); asserts that it refuses ``hi`` and
    ``1.001 t``. Returns the mover ``at(t)``, with ``at.t`` the ``t`` found (the state left there)."""
    from pipeline.sph2d.neighbours import list_valid
    st = mach.st
    x0, y0, rho0 = st.x.copy(), st.y.copy(), st.rho.copy()

    def at(t):
        st.x[:], st.y[:] = x0 + t * fx, y0 + t * fy
        st.rho[:] = rho0 / (1 + t * grow) ** 2  # h = eta (m/rho)^(1/2)
        return list_valid(mach.params, mach.box, st, mach.cst, mach.nb)

    lo, top = 0.0, hi
    assert at(lo) and not at(top)
    for _ in range(40):
        mid = 0.5 * (lo + top)
        lo, top = (mid, top) if at(mid) else (lo, mid)
    assert not at(1.001 * lo)
    assert at(lo)
    at.t = lo
    return at


@pytest.mark.parametrize("sides", [("periodic",) * 4, ("wall", "wall", "periodic", "periodic"),
                                   ("free", "wall", "free", "wall")])
def test_every_state_the_test_accepts_is_held_by_the_list(sides):
    """Random displacements (with a common drift) and a random growth of h (densities
    lowered), scaled to the largest the test accepts (bisection: the test is monotone in the
    scale), on eight random sets per box: the list holds every pair interacting at that state,
    ghosts included; a little beyond, the test refuses it."""
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    for seed in range(8):
        mach = Machine(random_set(300, seed=100 + seed, box=box), Numerics())
        assert mach.evaluate() == (0, -1)
        st, n, h0 = mach.st, mach.n, mach.nb.href.copy()
        rng = np.random.default_rng(seed)
        drift = np.where([box.left != "wall", box.bottom != "wall"], rng.normal(0, 1, 2), 0.0)
        dx = h0 * (rng.normal(0, 0.2, n) + drift[0])
        dy = h0 * (rng.normal(0, 0.2, n) + drift[1])
        grow = rng.uniform(0.0, 0.1, n) * (rng.uniform(0, 1, n) < 0.3)  # h_i (1 + t grow_i)
        _largest_accepted(mach, dx, dy, grow, 8.0)
        _check(mach, box, at=(st.x, st.y, _h_now(mach)))


def _smooth_field(rng, box, x, y):
    """A smooth random displacement field of unit scale: along each axis an affine term (a
    sine of the period on a periodic axis) in each coordinate, times ``x`` or ``1 - x`` for
    each wall across the axis (no particle can cross it), plus a little noise."""
    def term(v, periodic):
        if periodic:
            return np.sin(2 * np.pi * v + rng.uniform(0, 2 * np.pi))
        return v - 0.5

    px, py = box.left == "periodic", box.bottom == "periodic"
    out = []
    for v, pv, w, pw, walls in ((x, px, y, py, (box.left, box.right)),
                                (y, py, x, px, (box.bottom, box.top))):
        a, b = rng.normal(0, 1, 2)
        d = a * term(v, pv) + b * term(w, pw)
        d *= v if walls[0] == "wall" else 1.0
        d *= 1.0 - v if walls[1] == "wall" else 1.0
        out.append(d + rng.normal(0, 0.01, x.size))
    return out


@pytest.mark.parametrize("sides, shear", [
    (("free",) * 4, False),
    (("free", "free", "periodic", "periodic"), False),
    (("wall", "free", "periodic", "periodic"), True),
])
def test_a_flow_moving_apart_smoothly_keeps_the_list(sides, shear):
    """A uniform expansion (or a shear along a wall) that carries the particles several h
    apart from end to end, neighbours moving together: no single ``U`` bounds it, so the
    global test refuses; the local test (a ``U`` per block of cells) accepts, and the list
    does hold every interacting pair, ghosts included."""
    from pipeline.sph2d.neighbours import _global_valid, list_valid
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    mach = Machine(random_set(1500, seed=9, box=box), Numerics())
    assert mach.evaluate() == (0, -1)
    st, k = mach.st, 0.02  # displacements k (r - r_c): 0.6 h from end to end of 30 h
    if shear:
        st.y[:] += k * st.x  # along the wall, 0 at it
    else:
        st.x[:] += k * (st.x - 0.5)
        if box.bottom != "periodic":
            st.y[:] += k * (st.y - 0.5)
    assert not _global_valid(mach.params, mach.box, st, mach.cst, mach.nb)
    assert list_valid(mach.params, mach.box, st, mach.cst, mach.nb)
    _check(mach, box, at=(st.x, st.y, _h_now(mach)))


@pytest.mark.parametrize("sides", [("free",) * 4, ("periodic",) * 4,
                                   ("free", "free", "periodic", "periodic"),
                                   ("wall", "wall", "periodic", "periodic"),
                                   ("free", "wall", "free", "wall")])
def test_every_state_the_local_test_accepts_is_held_by_the_list(sides):
    """Smooth random displacement fields (several h from end to end, so that only the local
    test can accept them) with a random growth of h, scaled by bisection to the largest state
    the test accepts, on four random sets per box: the list holds every pair interacting there,
    ghosts included, and a little beyond the test refuses. (With 1,500 particles the local
    test accepts 1.1-3.4 times the displacements the global one does.)"""
    from pipeline.sph2d.neighbours import _global_valid
    box = Box(0.0, 1.0, 0.0, 1.0, *sides)
    local = 0
    for seed in range(4):
        mach = Machine(random_set(1500, seed=200 + seed, box=box), Numerics())
        assert mach.evaluate() == (0, -1)
        st, n = mach.st, mach.n
        rng = np.random.default_rng(seed)
        fx, fy = _smooth_field(rng, box, st.x.copy(), st.y.copy())
        grow = rng.uniform(0.0, 0.3, n) * (rng.uniform(0, 1, n) < 0.3)
        _largest_accepted(mach, fx, fy, grow, 1.0)
        local += not _global_valid(mach.params, mach.box, st, mach.cst, mach.nb)
        _check(mach, box, at=(st.x, st.y, _h_now(mach)))
    assert local >= 3  # the local test decided (the global one refuses those states)


def _two_clumps():
    """1,500 particles in ``[0, 1]^2`` and 375 as dense in ``[2.5, 3] x [0, 0.5]``, on free
    sides, all with the same mass and density (so the same ``h``)."""
    import dataclasses
    box = Box(-1.0, 4.0, -1.0, 2.0, "free", "free", "free", "free")
    a, b = random_set(1500, seed=41, box=box), random_set(375, seed=42, box=box, spread=0.5)
    b.x += 2.5
    for q in (a, b):  # one h for all (the largest h sets the local cells)
        q.rho[:], q.m[:] = 1.0, 1.0 / 1500
    fields = ("x", "y", "vx", "vy", "rho", "e", "h", "m", "material", "sxx", "sxy", "syy", "eps_p")
    cat = {f: np.concatenate([getattr(a, f), getattr(b, f)]) for f in fields}
    return box, dataclasses.replace(a, **cat)


def test_the_local_test_is_tight_for_pairs_pushed_together():
    """The worst case of the local test: pairs just beyond the skin radius at the rebuild (one
    h for all, so that the cells are no wider than the pairs need), pushed straight at each
    other, farther apart from one another than a block of cells, while a distant clump moves
    away as a whole (so that no single ``U`` serves: the global test refuses). The largest push
    the test accepts (bisection) leaves the list complete; pushing 10 % further brings a pair
    inside the support (a pair within 0.5 % of the skin radius, pushed 1.1 x 0.3 h: so the
    test's bound is within 10 % of tight, and a bound looser by more fails here)."""
    from pipeline.sph2d.neighbours import _global_valid
    box, p = _two_clumps()
    mach = Machine(p, Numerics())
    assert mach.evaluate() == (0, -1)
    st, n, h0, q = mach.st, mach.n, mach.nb.href, mach.params.q_max
    x0, y0 = st.x.copy(), st.y.copy()
    fx, fy = np.zeros(n), np.zeros(n)
    fx[x0 > 2.0] = 5.0  # the far clump, away from the first one
    pairs = []
    for i in np.argsort((x0 - 0.5) ** 2 + (y0 - 0.5) ** 2):  # from the centre outwards
        if x0[i] > 1.0 or any(np.hypot(x0[i] - x0[a], y0[i] - y0[a]) < 0.4 for a, _ in pairs):
            continue
        H = np.maximum(h0[i], h0)
        r = np.hypot(x0 - x0[i], y0 - y0[i]) / (q * (1 + SKIN) * H)
        r[(r <= 1.0) | (x0 > 1.0)] = np.inf
        j = int(np.argmin(r))
        if r[j] < 1.005 and max(abs(x0[i] - 0.5), abs(y0[i] - 0.5)) < 0.4:
            e = np.array([x0[j] - x0[i], y0[j] - y0[i]]) / np.hypot(x0[j] - x0[i], y0[j] - y0[i])
            fx[i], fy[i], fx[j], fy[j] = e[0] * H[j], e[1] * H[j], -e[0] * H[j], -e[1] * H[j]
            pairs.append((i, j))
    assert len(pairs) >= 5

    at = _largest_accepted(mach, fx, fy, np.zeros(n), 1.0)
    assert at.t > 0.0 and not _global_valid(mach.params, mach.box, st, mach.cst, mach.nb)
    _check(mach, box, at=(st.x, st.y, h0))
    at(1.1 * at.t)
    assert _missing(mach, box, at=(st.x, st.y, h0))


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
