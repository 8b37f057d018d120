"""The 2D rates: the four schemes against an independent dense implementation, Omega against a
finite difference in h, semi-discrete conservation, rotation invariance, a uniform state,
mirror walls (docs/equations.md, two dimensions)."""

import math

import numpy as np
import pytest

import _sph2d_reference as ref
from _sph2d_helpers import lattice, random_set, warm
from pipeline.config import Numerics
from pipeline.sph2d import reference
from pipeline.twod.particles import Box, Particles2D
from pipeline.twod.solver import evaluate_rates

SCHEMES = ("m", "n", "v", "traditional")
ALL_ON = dict(alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.5)
KEYS = ("drho", "dvx", "dvy", "de", "omega")


@pytest.fixture(scope="module", autouse=True)
def _warm():
    warm()


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("scheme,grad,flux", [("m", "mean", "limited"), ("m", "mean", "paper"),
                                              ("n", "mean", "limited"), ("v", "mean", "limited"),
                                              ("traditional", "mean", "limited"),
                                              ("traditional", "hbar", "paper"),
                                              ("traditional", "own", "limited")])
def test_rates_match_dense_reference(scheme, grad, flux):
    """Every rate of the neighbour-list code equals the dense all-pairs implementation written
    from the equations; two materials (ideal gas and a polynomial solid), on which the limited
    and the paper's mass flux differ (checked). Tolerance 1e-12 relative to the largest value:
    the two differ only in summation order (round-off ~1e-15 times the number of terms)."""
    p = random_set(160, seed=3, two_materials=True)
    got = evaluate_rates(p, Numerics(scheme=scheme, gradient_average=grad, mass_flux=flux, **ALL_ON))
    want = ref.rates(p, scheme, grad=grad, mass_flux=flux, **ALL_ON)
    other = ref.rates(p, scheme, grad=grad, mass_flux="paper" if flux == "limited" else "limited", **ALL_ON)
    assert _rel(other["drho"], want["drho"]) > 1e-3  # the limiter acts on this set
    for k in KEYS:
        if k == "omega" and scheme == "traditional":
            assert np.all(got[k] == 1.0)
            continue
        assert _rel(got[k], want[k]) < 1e-12, k


def test_periodic_images_match_dense_reference():
    """Periodic in x and y (minimum image): the same agreement on a random set filling the box."""
    p = random_set(200, seed=5, box=Box(0.0, 1.0, 0.0, 1.0, *("periodic",) * 4))
    for scheme in SCHEMES:
        got = evaluate_rates(p, Numerics(scheme=scheme, **ALL_ON))
        want = ref.rates(p, scheme, **ALL_ON)
        for k in ("drho", "dvx", "dvy", "de"):
            assert _rel(got[k], want[k]) < 1e-12, (scheme, k)


@pytest.mark.parametrize("scheme", ("m", "n", "v"))
def test_omega_is_the_h_derivative_of_the_estimate(scheme):
    """Omega_i = 1 - (h_i/(n rho_i)) ... i.e. 1 + h_i/(2 rho_i) d(rho_est_i)/dh_i: the code's
    Omega against a central difference of the brute-force estimate in h_i (step 1e-6 h;
    truncation error ~1e-12, the cut's kink far from the step)."""
    p = random_set(120, seed=7)
    got = evaluate_rates(p, Numerics(scheme=scheme))
    code = {"m": 0, "n": 1, "v": 2}[scheme]
    h = got["h"]
    eps = 1e-6 * h
    up = reference.density_estimate(code, p.x, p.y, p.m, p.rho, h + eps, 3.0)
    dn = reference.density_estimate(code, p.x, p.y, p.m, p.rho, h - eps, 3.0)
    fd = 1.0 + h / (2.0 * p.rho) * (up - dn) / (2 * eps)
    assert np.max(np.abs(got["omega"] - fd)) < 1e-7
    assert np.max(np.abs(got["omega"] - reference.omega(code, p.x, p.y, p.m, p.rho, h, 3.0))) < 1e-13


@pytest.mark.parametrize("scheme", SCHEMES)
def test_semi_discrete_conservation(scheme):
    """With every dissipation term on and free boundaries: sum m_i dv_i = 0 (both components),
    sum m_i (x_i dvy_i - y_i dvx_i) = 0 and sum m_i (v_i . dv_i + de_i) = 0, to round-off: below
    1e-13 of the sum of the absolute terms (each pair's contributions are exact negatives)."""
    p = random_set(150, seed=11, two_materials=True)
    r = evaluate_rates(p, Numerics(scheme=scheme, **ALL_ON))
    m = p.m
    fx, fy = m * r["dvx"], m * r["dvy"]
    assert abs(fx.sum()) < 1e-13 * np.abs(fx).sum()
    assert abs(fy.sum()) < 1e-13 * np.abs(fy).sum()
    torque = m * (p.x * r["dvy"] - p.y * r["dvx"])
    assert abs(torque.sum()) < 1e-13 * np.abs(torque).sum()
    power = m * (p.vx * r["dvx"] + p.vy * r["dvy"] + r["de"])
    assert abs(power.sum()) < 1e-13 * (np.abs(m * (p.vx * r["dvx"] + p.vy * r["dvy"])).sum() + np.abs(m * r["de"]).sum())


def test_own_gradient_is_not_conservative():
    """The 'own' traditional variant (kept for comparison) does not cancel pair forces: its
    momentum sum is far above round-off on the same set (a check that the test above can fail)."""
    p = random_set(150, seed=11, two_materials=True)
    r = evaluate_rates(p, Numerics(scheme="traditional", gradient_average="own", **ALL_ON))
    fx = p.m * r["dvx"]
    assert abs(fx.sum()) > 1e-6 * np.abs(fx).sum()


@pytest.mark.parametrize("scheme", SCHEMES)
def test_rotation_invariance(scheme):
    """The state rotated by 30 degrees gives the rotated rates (scalars unchanged) to 1e-12
    relative to the largest value (round-off of the rotated coordinates only)."""
    p = random_set(150, seed=13)
    c, s = math.cos(math.pi / 6), math.sin(math.pi / 6)
    q = Particles2D(x=c * p.x - s * p.y, y=s * p.x + c * p.y, vx=c * p.vx - s * p.vy,
                    vy=s * p.vx + c * p.vy, rho=p.rho, e=p.e, h=p.h, m=p.m, material=p.material,
                    mat_kind=p.mat_kind, mat_par=p.mat_par, box=Box(-3.0, 3.0, -3.0, 3.0),
                    material_names=p.material_names)
    a = evaluate_rates(p, Numerics(scheme=scheme, **ALL_ON))
    b = evaluate_rates(q, Numerics(scheme=scheme, **ALL_ON))
    for k in ("drho", "de", "omega"):
        assert np.max(np.abs(a[k] - b[k])) <= 1e-12 * np.max(np.abs(a[k])), k
    scale = np.max(np.hypot(a["dvx"], a["dvy"]))
    assert np.max(np.abs(c * a["dvx"] - s * a["dvy"] - b["dvx"])) <= 1e-12 * scale
    assert np.max(np.abs(s * a["dvx"] + c * a["dvy"] - b["dvy"])) <= 1e-12 * scale


@pytest.mark.parametrize("scheme", SCHEMES)
def test_uniform_periodic_state_has_no_rates(scheme):
    """A uniform lattice at rest, periodic in x and y: every particle sees the same neighbourhood,
    so the accelerations, density and energy rates vanish (to round-off of sums of O(1/h)
    terms, 1e-10 of the largest single pair term)."""
    p = lattice(12, 12, box_sides=("periodic",) * 4)
    r = evaluate_rates(p, Numerics(scheme=scheme, **ALL_ON))
    h = 1.2 / 12
    for k in ("drho", "dvx", "dvy", "de"):
        assert np.max(np.abs(r[k])) < 1e-10 / h, k
    # and Omega is the same for every particle (exactly: the same sums in the same order are
    # not guaranteed, so to round-off)
    assert np.ptp(r["omega"]) < 1e-13


def _mirrored(p, axis, at):
    """``p`` plus its mirror images about ``x = at`` (axis 0) or ``y = at`` (axis 1)."""
    x, y, vx, vy = p.x, p.y, p.vx, p.vy
    mx = 2 * at - x if axis == 0 else x
    my = 2 * at - y if axis == 1 else y
    mvx = -vx if axis == 0 else vx
    mvy = -vy if axis == 1 else vy
    cat = np.concatenate
    return Particles2D(x=cat([x, mx]), y=cat([y, my]), vx=cat([vx, mvx]), vy=cat([vy, mvy]),
                       rho=cat([p.rho, p.rho]), e=cat([p.e, p.e]), h=cat([p.h, p.h]),
                       m=cat([p.m, p.m]), material=cat([p.material, p.material]),
                       mat_kind=p.mat_kind, mat_par=p.mat_par, box=Box(-5.0, 5.0, -5.0, 5.0),
                       material_names=p.material_names)


@pytest.mark.parametrize("scheme", ("m", "traditional"))
def test_walls_are_mirrors(scheme):
    """Walls on the left and bottom of [0,1]^2: the rates of the real particles equal those of
    the free set made of the particles and their mirror images about x = 0, y = 0 and the
    corner (normal velocity reversed), to 1e-12 relative (summation order only)."""
    p = random_set(120, seed=17, spread=1.0, box=Box(0.0, 1.0, 0.0, 1.0, "wall", "free", "wall", "free"))
    full = _mirrored(_mirrored(p, 0, 0.0), 1, 0.0)
    a = evaluate_rates(p, Numerics(scheme=scheme, **ALL_ON))
    b = evaluate_rates(full, Numerics(scheme=scheme, **ALL_ON))
    for k in ("drho", "dvx", "dvy", "de", "omega"):
        assert _rel(a[k], b[k][:p.n]) < 1e-12, k



@pytest.mark.parametrize("scheme", ("m", "n", "v", "traditional", "traditional-hbar"))
@pytest.mark.parametrize("sides", (("wall",) * 4, ("periodic",) * 4))
@pytest.mark.parametrize("rows", (0, 1, 7, 64))
def test_pair_once_equals_the_whole_row_loop(scheme, sides, rows):
    """The force pass computes each pair once for m, n and v (a pair buffer, then every row
    summed in row order from it); its rates equal bit for bit those of the loop over every
    row's whole list (``_force_row``, which the traditional scheme runs): the same terms, the
    lower side's negated exactly, summed in the same order (the traditional scheme with the
    ``mean`` and ``hbar`` gradients too, its density sum included). ``rows = 0``: the one buffer of
    every pair (runs up to PAIR_ONCE_MAX particles); else blocks of ``rows`` rows, a pair
    computed once within a block and by both rows across blocks (larger runs), on the test's
    two threads and on one. On a random set with a range of ``h``, two materials and walls
    (ghosts) or periodic images. No tolerance: a reordered sum or a term computed differently
    would change the last bits."""
    import numba
    from pipeline.sph2d import rates as R
    from pipeline.sph2d.state import INFO_THREADS, PERIODIC, QM
    from pipeline.twod.solver import Machine
    box = Box(-0.05, 1.05, -0.05, 1.05, *sides)
    p = random_set(300, seed=11, box=box, two_materials=True)
    grad = "hbar" if scheme.endswith("-hbar") else "mean"
    mach = Machine(p, Numerics(scheme=scheme.split("-")[0], gradient_average=grad, **ALL_ON))
    assert mach.evaluate()[0] == 0
    n, Q, nb, rt = mach.n, mach.wk.Q, mach.nb, mach.rt
    assert (sides[0] != "wall") or nb.info[0] > 0  # the walls made ghosts
    b = mach.box
    geo = (b.xmax - b.xmin, b.ymax - b.ymin, b.left == PERIODIC, b.bottom == PERIODIC)
    if rows:
        args = (mach.params, mach.stp, mach.box, nb, mach.wk, rt, n, rows)
        R.pass_force(*args)
        two = [a.copy() for a in rt]
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        nb.info[INFO_THREADS] = 1  # as the solver sets it: one share of the blocks
        try:
            for a in (rt.dvx, rt.dvy, rt.drho, rt.de, rt.vsig):
                a[:] = np.nan
            R.pass_force(*args)
        finally:
            numba.set_num_threads(threads)
        assert all(np.array_equal(a, b) for a, b in zip(two, rt)), "the thread count changed a rate"
    for i in range(n):
        kx, ky, flux, dde, trho, vs = R._force_row(i, Q, (nb.start, nb.nbr, nb.rev, nb.w), n,
                                                   mach.params, geo)
        if scheme.startswith("traditional"):
            assert rt.drho_s[i] == -trho, i
        assert rt.dvx[i] == kx / Q[i, QM] and rt.dvy[i] == ky / Q[i, QM], i
        assert rt.drho[i] == rt.drho_s[i] + flux and rt.de[i] == rt.de_s[i] + dde, i
        assert rt.vsig[i] == vs, i


def test_the_memory_estimate_covers_the_pair_buffer():
    """The sweep's memory guard (pipeline/twod/cost.py) adds MEMORY_PAIR_COLUMN per particle and
    column to a run that keeps each pair's terms (6 columns for m, n, v; 8 for traditional with
    the ``mean`` or ``hbar`` gradient): the buffer (``Nbr.pair`` and ``lstart``) a real run
    allocates fits in it, and is no less than half of it (an estimate far above the arrays would
    refuse runs the machine can hold). The traditional scheme with ``own`` has no buffer."""
    from pipeline.benchmarks.solver2d import lattice
    from pipeline.sph2d.state import PAIR_WIDTH, PAIR_WIDTH_TRAD
    from pipeline.twod import cost
    from pipeline.twod.solver import Machine
    for scheme, grad, columns in (("m", "mean", PAIR_WIDTH), ("traditional", "mean", PAIR_WIDTH_TRAD),
                                  ("traditional", "own", 0)):
        mach = Machine(lattice(40), Numerics(scheme=scheme, gradient_average=grad, **ALL_ON))
        assert mach.evaluate()[0] == 0
        size = (mach.nb.pair.nbytes + mach.nb.lstart.nbytes) / mach.n
        if columns == 0:
            assert size <= 16, (scheme, grad)  # an empty buffer and lstart (1 int64 per particle)
        else:
            est = cost.MEMORY_PAIR_COLUMN * columns
            assert 0.5 * est <= size <= est, (scheme, grad, size, est)
