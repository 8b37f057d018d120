"""The neighbour list with a skin, mirror ghosts and periodic images (2D).

Rebuild (:func:`rebuild`), done when the list is no longer valid or when asked:

1. periodic coordinates are wrapped into the box; each particle's search radius is
   ``R_i = q_max (1 + skin) h_i``; a periodic period not above ``2 q_max max h`` fails the run
   (``PERIOD_TOO_SMALL``);
2. the fine grid of :mod:`.search` (cells at least ``min_i R_i / 2`` wide, over the period, or
   elsewhere over the particles' extent widened by ``max R`` beyond a wall); the real particles
   are re-sorted by the fine cells' Morton key (a stable counting sort), so that memory access
   follows the space-filling curve; ``Const2.order`` keeps each slot's original index;
3. mirror ghosts: for every wall side, the real particles (and, for the bottom and top walls,
   the ghosts of the left and right walls: corner images) within ``max(R_i, reach)`` of the
   wall, ``reach`` the farthest any real's own radius reaches beyond it (``max_j R_j - d_j``):
   a ghost further away is out of reach of every real particle, since ``|r_j - g| >= d_i +
   d_j``. A ghost carries the index of its real source and which mirrors it went through
   (``gflip``: 1 left, 2 right, 4 bottom, 8 top) and its source's ``h``; its state is refreshed
   from the source at every rate evaluation (:func:`refresh_ghosts`) with the normal velocity
   reversed and every other quantity copied; ghosts are sorted by Morton key too;
4. the list (:mod:`.search`: each point searches the cell level that fits its own radius, then
   the list is made symmetric by transposition): for each real particle ``i``, every real
   ``j != i`` and every ghost with ``|r_ij| <= max(R_i, R_j)`` (minimum image on periodic axes),
   in CSR form ``nbr[start[i]:start[i+1]]`` (int32); first the real partners in increasing
   slot, then the ghosts (slots ``N + g``) in increasing slot. The criterion is symmetric, so
   ``j`` is in ``i``'s row exactly when ``i`` is in ``j``'s: ``rev[k]`` is the position of
   ``i`` in ``j``'s row for the entry ``k = (i, j)`` (-1 for a ghost ``j``).

Validity (:func:`list_valid`): with ``d_i`` the displacement since the rebuild, ``U`` any
common displacement, ``dh_i = max(0, h_i - h_i^0)`` the growth of ``h_i`` and ``H =
max(h_i^0, h_j^0)``, a pair ``(i, j)`` that was not listed (``|r_ij^0| > q_max (1 + skin) H``)
is now at ``|r_ij| >= |r_ij^0| - |d_i - U| - |d_j - U|``; it cannot interact
(``|r_ij| > q_max max(h_i, h_j)``) while ``|d_i - U| + |d_j - U| + q_max max(dh_i, dh_j) <=
q_max skin H``. With ``a_i = |d_i - U| / h_i^0`` and ``g_i = q_max dh_i / h_i^0``, that holds
for every pair when ``max_i a_i + max_i (a_i + g_i) <= q_max skin``: the test, passed with
``U = 0`` or with ``U`` the middle of the range of the displacements along each axis without a
wall (a flow that moves as a whole keeps its list) and 0 along an axis with a wall (a ghost
moves by the mirror image ``M d_j`` of its source's displacement, and ``|M d_j - U| = |d_j -
U|`` only when ``M U = U``). The ghosts not made at the rebuild were out of every real's reach
(step 3), so the same bound covers them. Periodic coordinates are wrapped at rebuilds only, so
``d_i`` is continuous.

``U`` may differ from pair to pair, so when that global test refuses, a local one
(:func:`_local_valid`) tries a ``U`` per block: cells at least ``w = q_max max_i h_i`` wide over
the current positions (the period on a periodic axis), so that a pair interacting now lies in
two cells adjacent along each axis, hence in some block of 2 x 2 cells. Each block takes the
test above over its own particles with its own ``U_B``, the middle of the range of their
displacements. Across a wall, ``U_B`` has no normal component in the first and last two blocks:
a real particle interacts with a ghost of ``s`` only when both lie within ``w`` of the wall, in
the first cell (the second at rounding), and ``s`` is the ghost's partner in the bound. A flow
whose parts move apart while neighbours move together (a release into vacuum, a shear) keeps
its list.
"""

import math

import numpy as np
from numba import njit, prange

from pipeline.sph.dimension import smoothing_length  # h = eta (m/rho)^(1/2): the rule of every dimension

from .kernel import NDIM
from .search import (CHUNK, build_tables, fine_key, gather_chunks, make_grid,  # noqa: F401
                     merge_rows, min_image, row_lengths, transpose)
from .state import (FREE, INFO_CHUNK_CAP, INFO_FAIL_AXIS, INFO_NGHOST, INFO_NPAIRS,
                    INFO_LOW_MEMORY, INFO_REBUILDS, INFO_THREADS, OK, PAIR_WIDTH, PERIODIC,
                    PERIOD_TOO_SMALL, Q_WIDTH, QC, QE, QH, QIH, QM, QP, QRHO, QSW, QVX, QVY, QX, QY,
                    SCHEME_TRADITIONAL, WALL, Nbr2, Work2, pair_once, pair_width)


@njit(cache=True, error_model="numpy")
def counting_sort(keys, ncell, perm, cstart):
    """Stable sort of ``keys`` (in ``[0, ncell)``): ``perm`` (slot -> old index), ``cstart``."""
    cstart[:] = 0
    for i in range(keys.shape[0]):
        cstart[keys[i] + 1] += 1
    for c in range(ncell):
        cstart[c + 1] += cstart[c]
    fill = cstart[:ncell].copy()
    for i in range(keys.shape[0]):
        c = keys[i]
        perm[fill[c]] = i
        fill[c] += 1


@njit(cache=True, error_model="numpy")
def permute(a, perm, tmp):
    """``a[:] = a[perm]`` in place through ``tmp`` (same dtype, at least as long)."""
    n = perm.shape[0]
    for i in range(n):
        tmp[i] = a[perm[i]]
    for i in range(n):  # a loop, not ``a[:n] = tmp[:n]``: no shape check to compile (its error
        a[i] = tmp[i]   # message code took 3 s of a cold compile)


@njit(cache=True, error_model="numpy")
def _wrap(v, lo, period):
    if v < lo or v >= lo + period:
        v = lo + (v - lo) % period
        if v >= lo + period:
            v = lo
    return v


@njit(cache=True, error_model="numpy")
def _wrap_and_h(prm, box, ev, cst, href):
    """Wrap periodic coordinates in place; ``href`` = the rebuild's ``h``; returns ``max h``."""
    n = ev.x.shape[0]
    Lx = box.xmax - box.xmin
    Ly = box.ymax - box.ymin
    hmax = 0.0
    for i in range(n):
        if box.left == PERIODIC:
            ev.x[i] = _wrap(ev.x[i], box.xmin, Lx)
        if box.bottom == PERIODIC:
            ev.y[i] = _wrap(ev.y[i], box.ymin, Ly)
        h = smoothing_length(NDIM, prm.scheme, prm.eta, cst.m[i], ev.rho[i], ev.h[i])
        href[i] = h
        hmax = max(hmax, h)
    return hmax


@njit(cache=True, error_model="numpy")
def _sort_reals(st, pred, cst, href, grid, wk):
    """Re-sort the real particles by fine Morton key; permute the state, the prediction and the
    constants; returns the sorted keys."""
    n = st.x.shape[0]
    keys = np.empty(n, dtype=np.int64)
    for i in range(n):
        keys[i] = fine_key(grid, st.x[i], st.y[i])
    perm = np.empty(n, dtype=np.int64)
    cstart = np.empty((1 << (grid.kx + grid.ky)) + 1, dtype=np.int64)
    counting_sort(keys, cstart.shape[0] - 1, perm, cstart)
    for a in (st.x, st.y, st.vx, st.vy, st.rho, st.e, st.h, pred.vx, pred.vy, pred.rho, pred.e,
              pred.h, cst.m, href):
        permute(a, perm, wk.tmp)
    permute(cst.material, perm, wk.itmp)
    permute(cst.order, perm, wk.itmp)
    permute(keys, perm, wk.itmp)
    return keys


@njit(cache=True, error_model="numpy")
def _mirror(v, flip, lo_bit, lo, hi):
    """Coordinate ``v`` mirrored by the wall bits of ``flip`` (``lo_bit``: the low wall's bit)."""
    if flip & lo_bit:
        return 2.0 * lo - v
    if flip & (2 * lo_bit):
        return 2.0 * hi - v
    return v


@njit(cache=True, error_model="numpy")
def _wall_distance(box, x, y, i, side):
    """Distance of point ``(x[i], y[i])`` to wall side 0 left, 1 right, 2 bottom, 3 top."""
    if side == 0:
        return x[i] - box.xmin
    if side == 1:
        return box.xmax - x[i]
    if side == 2:
        return y[i] - box.ymin
    return box.ymax - y[i]


@njit(cache=True, error_model="numpy")
def _reach(box, x, y, r):
    """For each side, ``max_i (R_i - d_i)`` over the reals (``d_i``: distance to that side): how
    far beyond the wall a real particle's own search reaches."""
    out = np.zeros(4)
    for side in range(4):
        for i in range(x.shape[0]):
            out[side] = max(out[side], r[i] - _wall_distance(box, x, y, i, side))
    return out


@njit(cache=True, error_model="numpy")
def _select_ghosts(box, x, y, r, gsrc, gflip):
    """Fill ``gsrc``/``gflip`` with the mirror ghosts (module docstring); return their count,
    which may exceed the capacity (then only counted). ``r``: the search radii ``R_i``."""
    n = x.shape[0]
    cap = gsrc.shape[0]
    walls = (box.left, box.right, box.bottom, box.top)
    reach = _reach(box, x, y, r)
    ng = 0
    nx = 0
    for side in range(4):  # left, right; then bottom, top over the reals and the x-ghosts
        if side == 2:
            nx = min(ng, cap)
        if walls[side] != WALL:
            continue
        for k in range(n if side < 2 else n + nx):
            i = k if k < n else gsrc[k - n]
            if _wall_distance(box, x, y, i, side) <= max(r[i], reach[side]):
                if ng < cap:
                    gsrc[ng] = i
                    gflip[ng] = (1 << side) | (0 if k < n else gflip[k - n])
                ng += 1
    return ng


@njit(cache=True, error_model="numpy")
def ghost_positions(box, x, y, nb, Q, n, ng):
    """Ghost positions ``Q[n+g, QX], Q[n+g, QY]`` mirrored from their sources."""
    for g in range(ng):
        s = nb.gsrc[g]
        f = nb.gflip[g]
        Q[n + g, QX] = _mirror(x[s], f, 1, box.xmin, box.xmax)
        Q[n + g, QY] = _mirror(y[s], f >> 2, 1, box.ymin, box.ymax)


@njit(cache=True, error_model="numpy")
def refresh_ghosts(box, nb, wk, n):
    """Every per-slot quantity of the ghosts from their sources: positions and velocities
    mirrored (normal component reversed), the rest copied (every column of ``Q`` but ``p``)."""
    ng = nb.info[INFO_NGHOST]
    Q = wk.Q
    for g in range(ng):
        s = nb.gsrc[g]
        f = nb.gflip[g]
        j = n + g
        Q[j, QX] = _mirror(Q[s, QX], f, 1, box.xmin, box.xmax)
        Q[j, QY] = _mirror(Q[s, QY], f >> 2, 1, box.ymin, box.ymax)
        Q[j, QVX] = -Q[s, QVX] if f & 3 else Q[s, QVX]
        Q[j, QVY] = -Q[s, QVY] if f & 12 else Q[s, QVY]
        for col in (QSW, QIH, QRHO, QP, QC, QE, QM, QH):
            Q[j, col] = Q[s, col]


@njit(cache=True, error_model="numpy")
def build_rev(n, start, nbr, rev, lstart):
    """``rev[k]``: position of ``i`` in ``j``'s row for the entry ``k = (i, j)``; -1 for ghosts.
    ``lstart[i]``: the lower entries (reals ``j < i``, the first entries of a row) of the rows
    before ``i`` (:func:`_pair_room`).

    Row ``j`` lists its real partners in increasing slot and the list is symmetric, so the
    partners of ``j`` met in increasing ``i`` fill row ``j`` in order (serial: a bisection per
    entry in parallel measured slower, ``pipeline bench --ab``); when row ``i`` is reached, its
    lower partners have all been met."""
    cursor = np.zeros(n, dtype=np.int64)
    lstart[0] = 0
    for i in range(n):
        lstart[i + 1] = lstart[i] + cursor[i]
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if j < n:
                rev[k] = start[j] + cursor[j]
                cursor[j] += 1
            else:
                rev[k] = -1


@njit(cache=True, error_model="numpy")
def _pair_room(n, nb, pairs, width):
    """``nb`` with its pair buffer grown to hold every upper entry (reals ``j > i``, ghosts;
    the upper entry ``k`` of row ``i`` is pair ``k - lstart[i + 1]``) of ``width`` columns
    when ``pairs`` (:func:`pair_once`)."""
    need = nb.start[n] - nb.lstart[n]
    if pairs and (need > nb.pair.shape[0] or nb.pair.shape[1] != width):
        nb = Nbr2(nb.start, nb.nbr, nb.rev, nb.w, nb.gsrc, nb.gflip, nb.xref, nb.yref, nb.href,
                  nb.info, nb.lstart, np.zeros((need + need // 32 + 64, width)))
    return nb


@njit(cache=True, error_model="numpy")
def new_work(n, gcap):
    """Work arrays for ``n`` real particles and up to ``gcap`` ghosts."""
    m = n + gcap
    return Work2(np.zeros((m, Q_WIDTH)), np.zeros(m), np.zeros(m, dtype=np.int64), np.zeros(m),
                 np.zeros(m, dtype=np.int64))


@njit(cache=True, error_model="numpy")
def new_nbr(n, cap, gcap):
    """An empty neighbour list for ``n`` particles, ``cap`` entries and ``gcap`` ghosts."""
    return Nbr2(np.zeros(n + 1, dtype=np.int64), np.zeros(cap, dtype=np.int32),
                np.zeros(cap, dtype=np.int32), np.zeros(cap), np.zeros(gcap, dtype=np.int64),
                np.zeros(gcap, dtype=np.int64), np.zeros(n), np.zeros(n), np.zeros(n),
                np.zeros(8, dtype=np.int64), np.zeros(n + 1, dtype=np.int64),
                np.zeros((0, PAIR_WIDTH)))


@njit(cache=True, error_model="numpy")
def _ghosts(box, st, r, nb, wk, grid):
    """Select the ghosts (growing the buffers when needed), sort them by fine key, place them in
    the work arrays; returns ``(sorted ghost keys, nb, wk)``."""
    n = st.x.shape[0]
    ng = _select_ghosts(box, st.x, st.y, r, nb.gsrc, nb.gflip)
    # a count beyond the capacity misses the corner images of the ghosts not stored: grow and
    # select again until every ghost fits
    while ng > nb.gsrc.shape[0] or n + ng > wk.Q.shape[0]:
        gcap = ng + ng // 4 + 16
        nb = Nbr2(nb.start, nb.nbr, nb.rev, nb.w, np.zeros(gcap, dtype=np.int64),
                  np.zeros(gcap, dtype=np.int64), nb.xref, nb.yref, nb.href, nb.info, nb.lstart,
                  nb.pair)
        wk = new_work(n, gcap)
        ng = _select_ghosts(box, st.x, st.y, r, nb.gsrc, nb.gflip)
    nb.info[INFO_NGHOST] = ng
    ghost_positions(box, st.x, st.y, nb, wk.Q, n, ng)
    keys = np.empty(ng, dtype=np.int64)
    for g in range(ng):
        keys[g] = fine_key(grid, wk.Q[n + g, QX], wk.Q[n + g, QY])
    perm = np.empty(ng, dtype=np.int64)
    cstart = np.empty((1 << (grid.kx + grid.ky)) + 1, dtype=np.int64)
    counting_sort(keys, cstart.shape[0] - 1, perm, cstart)
    permute(nb.gsrc, perm, wk.itmp)
    permute(nb.gflip, perm, wk.itmp)
    permute(keys, perm, wk.itmp)
    ghost_positions(box, st.x, st.y, nb, wk.Q, n, ng)
    for g in range(ng):
        wk.Q[n + g, QH] = nb.href[nb.gsrc[g]]
    return keys, nb, wk


@njit(cache=True, error_model="numpy")
def _extent(v, lo_wall, hi_wall, lo, hi, periodic, R):
    """The grid's span on one axis: the period, else the particles' extent widened by ``R``
    beyond a wall (where the ghosts lie)."""
    if periodic:
        return lo, hi
    a = v.min()
    b = v.max()
    if lo_wall:
        a = min(a, lo - R)
    if hi_wall:
        b = max(b, hi + R)
    return a, b


@njit(cache=True, error_model="numpy")
def _make_grid(box, st, R, r_min):
    px = box.left == PERIODIC
    py = box.bottom == PERIODIC
    ax, bx = _extent(st.x, box.left == WALL, box.right == WALL, box.xmin, box.xmax, px, R)
    ay, by = _extent(st.y, box.bottom == WALL, box.top == WALL, box.ymin, box.ymax, py, R)
    return make_grid(ax, bx, ay, by, px, py, r_min, st.x.shape[0])


@njit(cache=True, error_model="numpy")
def _grown(nb, need):
    """``nb`` with list buffers (``nbr``, ``rev``, ``w``) for ``need`` entries and a small margin
    (the list is the largest array)."""
    cap = need + need // 32 + 64
    return Nbr2(nb.start, np.zeros(cap, dtype=np.int32), np.zeros(cap, dtype=np.int32),
                np.zeros(cap), nb.gsrc, nb.gflip, nb.xref, nb.yref, nb.href, nb.info, nb.lstart,
                nb.pair)


@njit(cache=True, error_model="numpy")
def _search(n, ng, grid, Q, href, rkeys, gkeys, r2fac, nb):
    """The list (:mod:`.search`): ``(nb, entries)`` with the buffers grown when needed.

    One gather pass: chunk ``c`` of :data:`.search.CHUNK` points writes its entries ``A`` into
    its own room ``[c cap, (c + 1) cap)`` of the ``rev`` buffer (rebuilt from the list
    afterwards: no extra array of the list's size), ``cap`` the largest chunk of the previous
    rebuild with a margin (``INFO_CHUNK_CAP``); a chunk over its room (all of them at the first
    rebuild) has been counted and is gathered again into room of its exact size after the
    others. Where a point's entries lie changes no row."""
    npts = n + ng
    xs = np.empty(npts)
    ys = np.empty(npts)
    r2s = np.empty(npts)
    for s in range(npts):
        xs[s] = Q[s, QX]
        ys[s] = Q[s, QY]
        h = Q[s, QH]
        r2s[s] = r2fac * h * h
    ntab = grid.off[grid.top + 1]
    tab_r = np.empty(ntab, dtype=np.int64)
    tab_g = np.empty(ntab, dtype=np.int64)
    build_tables(grid, rkeys, 0, n, tab_r)
    build_tables(grid, gkeys, n, npts, tab_g)
    pts = (xs, ys, r2s)
    tabs = (tab_r, tab_g)
    cnt_r = np.empty(npts, dtype=np.int64)
    cnt_g = np.empty(npts, dtype=np.int64)
    cnt_m = np.empty(npts, dtype=np.int64)
    astart = np.empty(npts, dtype=np.int64)
    nchunk = (npts + CHUNK - 1) // CHUNK
    cap = nb.info[INFO_CHUNK_CAP]
    if nchunk * cap > nb.rev.shape[0]:
        nb = Nbr2(nb.start, nb.nbr, np.zeros(nchunk * cap, dtype=np.int32), nb.w, nb.gsrc,
                  nb.gflip, nb.xref, nb.yref, nb.href, nb.info, nb.lstart, nb.pair)
    chunks = np.arange(nchunk)
    cstart = chunks * cap
    used = gather_chunks(n, grid, pts, tabs, chunks, cstart, cstart + cap, cnt_r, cnt_g,
                         cnt_m, astart, nb.rev)
    big = 0
    nover = 0
    for c in range(nchunk):
        big = max(big, used[c])
        if used[c] > cap:
            nover += 1
    nb.info[INFO_CHUNK_CAP] = big + big // 16 + 16
    room = nchunk * nb.info[INFO_CHUNK_CAP]  # the gather rooms of the next rebuild
    if nover > 0:
        over = np.empty(nover, dtype=np.int64)
        ostart = np.empty(nover, dtype=np.int64)
        end = nchunk * cap
        q = 0
        for c in range(nchunk):
            if used[c] > cap:
                over[q] = c
                ostart[q] = end
                end += used[c]
                q += 1
        if end > nb.rev.shape[0]:
            # room for the next rebuild's chunks too: else that rebuild replaces this buffer
            # while the callers still hold it (two at the peak)
            rev = np.zeros(max(end + end // 32 + 64, room), dtype=np.int32)
            for k in range(nchunk * cap):
                rev[k] = nb.rev[k]
            nb = Nbr2(nb.start, nb.nbr, rev, nb.w, nb.gsrc, nb.gflip, nb.xref, nb.yref, nb.href,
                      nb.info, nb.lstart, nb.pair)
        gather_chunks(n, grid, pts, tabs, over, ostart, ostart + used[over], cnt_r, cnt_g,
                      cnt_m, astart, nb.rev)
    A = nb.rev
    estart, ext, ext_r = transpose(n, cnt_r, cnt_m, astart, A)
    total = row_lengths(n, cnt_r, cnt_g, estart, nb.start)
    if total > nb.nbr.shape[0]:
        # the rev buffer (A) is replaced after the merge if short; ``w`` by :func:`rebuild`, once
        # this function's temporaries are freed (a lower peak)
        cap2 = total + total // 32 + 64
        nb = Nbr2(nb.start, np.zeros(cap2, dtype=np.int32), A, nb.w, nb.gsrc, nb.gflip,
                  nb.xref, nb.yref, nb.href, nb.info, nb.lstart, nb.pair)
    merge_rows(n, cnt_r, cnt_g, astart, A, estart, ext, ext_r, nb.start, nb.nbr)
    if nb.rev.shape[0] < nb.nbr.shape[0]:
        nb = Nbr2(nb.start, nb.nbr, np.zeros(nb.nbr.shape[0], dtype=np.int32), nb.w, nb.gsrc,
                  nb.gflip, nb.xref, nb.yref, nb.href, nb.info, nb.lstart, nb.pair)
    return nb, total


@njit(cache=True, error_model="numpy")
def rebuild(prm, box, ev, st, pred, cst, nb, wk):
    """Wrap, re-sort, ghosts and list (module docstring); returns ``(status, nb, wk)`` with the
    buffers grown when needed. ``ev`` is the evaluation state (``ev.x is st.x``)."""
    n = st.x.shape[0]
    hmax = _wrap_and_h(prm, box, ev, cst, nb.href)
    Lx = box.xmax - box.xmin
    Ly = box.ymax - box.ymin
    px = box.left == PERIODIC
    py = box.bottom == PERIODIC
    for axis, per, L in ((0, px, Lx), (1, py, Ly)):
        if per and not L > 2.0 * prm.q_max * hmax:
            nb.info[INFO_FAIL_AXIS] = axis
            return PERIOD_TOO_SMALL, nb, wk
    rfac = prm.q_max * (1.0 + prm.skin)
    R = rfac * hmax
    grid = _make_grid(box, st, R, rfac * nb.href.min())
    rkeys = _sort_reals(st, pred, cst, nb.href, grid, wk)
    gkeys, nb, wk = _ghosts(box, st, rfac * nb.href, nb, wk, grid)
    for i in range(n):
        wk.Q[i, QX] = st.x[i]
        wk.Q[i, QY] = st.y[i]
        wk.Q[i, QH] = nb.href[i]
    nb, total = _search(n, nb.info[INFO_NGHOST], grid, wk.Q, nb.href, rkeys, gkeys, rfac * rfac, nb)
    if nb.w.shape[0] < nb.nbr.shape[0] and nb.info[INFO_LOW_MEMORY] == 0:
        nb = Nbr2(nb.start, nb.nbr, nb.rev, np.zeros(nb.nbr.shape[0]), nb.gsrc, nb.gflip,
                  nb.xref, nb.yref, nb.href, nb.info, nb.lstart, nb.pair)
    build_rev(n, nb.start, nb.nbr, nb.rev, nb.lstart)
    nb = _pair_room(n, nb, pair_once(prm.scheme, prm.grad_avg, n), pair_width(prm.scheme))
    for i in range(n):
        nb.xref[i] = st.x[i]
        nb.yref[i] = st.y[i]
    nb.info[INFO_NPAIRS] = total
    nb.info[INFO_REBUILDS] += 1
    return OK, nb, wk


@njit(cache=True, error_model="numpy")
def _valid_chunks(nb, n):
    """Chunks of particles of the validity tests' parallel loops: one per thread the caller
    runs (``Nbr.info[INFO_THREADS]``), at most one per particle. The answer does not depend on
    it (maxima and minima are exact); one chunk is the serial loop."""
    return max(1, min(nb.info[INFO_THREADS], n))


@njit(parallel=True, cache=True, error_model="numpy")
def _common_shift(box, ev, nb):
    """``U``: the middle of the range of the displacements along each axis without a wall,
    0 along an axis with one (module docstring, Validity). The ranges by chunks of particles
    in parallel (:func:`_valid_chunks`), then over the chunks."""
    fx = not (box.left == WALL or box.right == WALL)
    fy = not (box.bottom == WALL or box.top == WALL)
    if not (fx or fy):
        return 0.0, 0.0
    x = ev.x
    y = ev.y
    xref = nb.xref
    yref = nb.yref
    n = x.shape[0]
    nch = _valid_chunks(nb, n)
    rng = np.empty((nch, 4))
    for c in prange(nch):
        lx = ly = math.inf
        hx = hy = -math.inf
        for i in range(c * n // nch, (c + 1) * n // nch):
            dx = x[i] - xref[i]
            dy = y[i] - yref[i]
            lx = min(lx, dx)
            hx = max(hx, dx)
            ly = min(ly, dy)
            hy = max(hy, dy)
        rng[c, 0] = lx
        rng[c, 1] = hx
        rng[c, 2] = ly
        rng[c, 3] = hy
    lx = ly = math.inf
    hx = hy = -math.inf
    for c in range(nch):
        lx = min(lx, rng[c, 0])
        hx = max(hx, rng[c, 1])
        ly = min(ly, rng[c, 2])
        hy = max(hy, rng[c, 3])
    ux = 0.5 * (lx + hx) if fx and lx <= hx else 0.0
    uy = 0.5 * (ly + hy) if fy and ly <= hy else 0.0
    return ux, uy


@njit(parallel=True, cache=True, error_model="numpy")
def _global_valid(prm, box, ev, cst, nb):
    """The test with one ``U`` for every pair: the common displacement or 0, whichever accepts
    (module docstring, Validity). By chunks of particles in parallel (:func:`_valid_chunks`; a
    chunk stops at a particle that spends the budget alone), then the maxima over the chunks:
    the serial loop's answer for any number of threads."""
    q_max = prm.q_max
    budget = q_max * prm.skin
    scheme = prm.scheme
    eta = prm.eta
    ux, uy = _common_shift(box, ev, nb)
    shifted = ux != 0.0 or uy != 0.0
    x = ev.x
    y = ev.y
    rho = ev.rho
    h0 = ev.h
    m = cst.m
    xref = nb.xref
    yref = nb.yref
    href = nb.href
    n = x.shape[0]
    nch = _valid_chunks(nb, n)
    acc = np.empty((nch, 5))
    for c in prange(nch):
        spent = 0.0
        a_max = 0.0  # max_i a_i, a_i = |d_i - U| / h_i^0
        b_max = 0.0  # max_i a_i + g_i, g_i = q_max max(0, h_i - h_i^0) / h_i^0
        a0_max = 0.0  # the same with U = 0
        b0_max = 0.0
        for i in range(c * n // nch, (c + 1) * n // nch):
            h = smoothing_length(NDIM, scheme, eta, m[i], rho[i], h0[i])
            inv = 1.0 / href[i]
            dx = x[i] - xref[i]
            dy = y[i] - yref[i]
            g = q_max * max(0.0, h - href[i]) * inv
            a0 = math.sqrt(dx * dx + dy * dy) * inv
            a = a0
            if shifted:
                a = math.sqrt((dx - ux) * (dx - ux) + (dy - uy) * (dy - uy)) * inv
            if not (a + g <= budget or a0 + g <= budget):  # spent by this particle alone (or NaN)
                spent = 1.0
                break
            a_max = max(a_max, a)
            b_max = max(b_max, a + g)
            a0_max = max(a0_max, a0)
            b0_max = max(b0_max, a0 + g)
        acc[c, 0] = spent
        acc[c, 1] = a_max
        acc[c, 2] = b_max
        acc[c, 3] = a0_max
        acc[c, 4] = b0_max
    a_max = b_max = a0_max = b0_max = 0.0
    for c in range(nch):
        if acc[c, 0] != 0.0:
            return False
        a_max = max(a_max, acc[c, 1])
        b_max = max(b_max, acc[c, 2])
        a0_max = max(a0_max, acc[c, 3])
        b0_max = max(b0_max, acc[c, 4])
    return a_max + b_max <= budget or a0_max + b0_max <= budget


#: cells of the local test (:func:`_local_valid`) are at least this much wider than the
#: largest support, so that rounding in a cell index cannot separate an interacting pair by
#: two cells
_CELL_MARGIN = 1e-9


@njit(cache=True, error_model="numpy")
def _local_axis(v, lo, hi, periodic, w, cap):
    """One axis of the local test's cells, at least ``w`` wide: ``(origin, width, count)``;
    the period on a periodic axis, else the particles' range (at most ``cap`` cells)."""
    if periodic:
        a, b = lo, hi
    else:
        a, b = v.min(), v.max()
    nc = max(1, min(cap, int((b - a) / (w * (1.0 + _CELL_MARGIN)))))
    return a, (b - a) / nc, nc


@njit(cache=True, error_model="numpy")
def _cell(v, origin, width, nc, period):
    """The cell index of coordinate ``v`` on one axis (wrapped when ``period > 0``)."""
    u = v - origin
    if period > 0.0:
        u = u % period
    return min(nc - 1, max(0, int(u / width)))


@njit(parallel=True, cache=True, error_model="numpy")
def _cells_of(box, ev, grid):
    """Each particle's local cell (``ny`` rows of ``nx``; positions finite)."""
    ox, wx, nx, oy, wy, ny = grid
    px = box.xmax - box.xmin if box.left == PERIODIC else 0.0
    py = box.ymax - box.ymin if box.bottom == PERIODIC else 0.0
    x = ev.x
    y = ev.y
    cell = np.empty(x.shape[0], dtype=np.int64)
    for i in prange(x.shape[0]):
        cell[i] = _cell(y[i], oy, wy, ny, py) * nx + _cell(x[i], ox, wx, nx, px)
    return cell


@njit(cache=True, error_model="numpy")
def _blocks_of(c, nc, periodic):
    """The blocks (of two consecutive cells along one axis, numbered by their first cell) that
    hold cell ``c``; -1: none."""
    if nc <= 2:
        return 0, -1
    if periodic:
        return (c - 1) % nc, c
    return (c - 1 if c >= 1 else -1), (c if c <= nc - 2 else -1)


@njit(cache=True, error_model="numpy")
def _particle_blocks(c, nx, ny, perx, pery):
    """The (up to four) blocks of 2 x 2 cells that hold cell ``c``; -1: none."""
    y0, y1 = _blocks_of(c // nx, ny, pery)
    x0, x1 = _blocks_of(c % nx, nx, perx)
    return (y0 * nx + x0 if y0 >= 0 and x0 >= 0 else -1,
            y0 * nx + x1 if y0 >= 0 and x1 >= 0 else -1,
            y1 * nx + x0 if y1 >= 0 and x0 >= 0 else -1,
            y1 * nx + x1 if y1 >= 0 and x1 >= 0 else -1)


@njit(cache=True, error_model="numpy")
def _local_chunks(nb, n, blocks):
    """Chunks of particles of the local test's parallel loops, each with its own row per
    block, combined after: one per thread (:func:`_valid_chunks`), fewer where the blocks are
    many (at most one chunk per ``blocks`` particles: the chunks' rows, 32 bytes per block
    each, stay within 32 bytes per particle)."""
    return max(1, min(_valid_chunks(nb, n), n // max(1, blocks)))


@njit(parallel=True, cache=True, error_model="numpy")
def _block_shifts(box, ev, nb, cell, nx, ny):
    """``U_B`` of every block of 2 x 2 cells (``[block, 2]``, blocks numbered as cells): the
    middle of the range of its displacements along each axis, 0 across a wall in the first and
    last two blocks (module docstring, Validity). The ranges of chunks of particles in
    parallel (:func:`_local_chunks`), then over the chunks."""
    nbk = nx * ny
    n = ev.x.shape[0]
    nch = _local_chunks(nb, n, nbk)
    part = np.empty((nch, nbk, 4))
    perx = box.left == PERIODIC
    pery = box.bottom == PERIODIC
    x = ev.x
    y = ev.y
    xref = nb.xref
    yref = nb.yref
    for c in prange(nch):
        rng = part[c]
        for b in range(nbk):
            rng[b, 0] = math.inf
            rng[b, 1] = -math.inf
            rng[b, 2] = math.inf
            rng[b, 3] = -math.inf
        for i in range(c * n // nch, (c + 1) * n // nch):
            dx = x[i] - xref[i]
            dy = y[i] - yref[i]
            for b in _particle_blocks(cell[i], nx, ny, perx, pery):
                if b >= 0:
                    rng[b, 0] = min(rng[b, 0], dx)
                    rng[b, 1] = max(rng[b, 1], dx)
                    rng[b, 2] = min(rng[b, 2], dy)
                    rng[b, 3] = max(rng[b, 3], dy)
    rng = part[0]
    for c in range(1, nch):
        for b in range(nbk):
            rng[b, 0] = min(rng[b, 0], part[c, b, 0])
            rng[b, 1] = max(rng[b, 1], part[c, b, 1])
            rng[b, 2] = min(rng[b, 2], part[c, b, 2])
            rng[b, 3] = max(rng[b, 3], part[c, b, 3])
    U = np.zeros((nbk, 2))
    for by in range(ny):
        pin_y = (box.bottom == WALL and by <= 1) or (box.top == WALL and by >= ny - 3)
        for bx in range(nx):
            pin_x = (box.left == WALL and bx <= 1) or (box.right == WALL and bx >= nx - 3)
            b = by * nx + bx
            if rng[b, 0] <= rng[b, 1]:
                U[b, 0] = 0.0 if pin_x else 0.5 * (rng[b, 0] + rng[b, 1])
                U[b, 1] = 0.0 if pin_y else 0.5 * (rng[b, 2] + rng[b, 3])
    return U


@njit(parallel=True, cache=True, error_model="numpy")
def _blocks_valid(prm, box, ev, nb, hnow, cell, nx, ny):
    """The test of every block with its own ``U_B``: ``max a_i + max (a_i + g_i) <= q_max
    skin`` over the block's particles (``hnow``: each particle's ``h`` now). The maxima of
    chunks of particles in parallel (:func:`_local_chunks`; a chunk stops at a particle that
    spends the budget alone), then over the chunks."""
    U = _block_shifts(box, ev, nb, cell, nx, ny)
    nbk = nx * ny
    n = ev.x.shape[0]
    nch = _local_chunks(nb, n, nbk)
    part = np.zeros((nch, nbk, 2))  # max a_i, max a_i + g_i
    spent = np.zeros(nch, dtype=np.int64)
    perx = box.left == PERIODIC
    pery = box.bottom == PERIODIC
    q_max = prm.q_max
    budget = q_max * prm.skin
    x = ev.x
    y = ev.y
    xref = nb.xref
    yref = nb.yref
    href = nb.href
    for c in prange(nch):
        acc = part[c]
        for i in range(c * n // nch, (c + 1) * n // nch):
            inv = 1.0 / href[i]
            g = q_max * max(0.0, hnow[i] - href[i]) * inv
            dx = x[i] - xref[i]
            dy = y[i] - yref[i]
            ok = True
            for b in _particle_blocks(cell[i], nx, ny, perx, pery):
                if b >= 0:
                    a = math.sqrt((dx - U[b, 0]) ** 2 + (dy - U[b, 1]) ** 2) * inv
                    if not (a + g <= budget):  # spent by this particle alone (or NaN)
                        ok = False
                        break
                    acc[b, 0] = max(acc[b, 0], a)
                    acc[b, 1] = max(acc[b, 1], a + g)
            if not ok:
                spent[c] = 1
                break
    for c in range(nch):
        if spent[c]:
            return False
    for b in range(nbk):
        a_max = 0.0
        b_max = 0.0
        for c in range(nch):
            a_max = max(a_max, part[c, b, 0])
            b_max = max(b_max, part[c, b, 1])
        if not (a_max + b_max <= budget):
            return False
    return True


@njit(parallel=True, cache=True, error_model="numpy")
def _h_now(prm, ev, cst, nb):
    """``(h of each particle now, the largest, whether every position is finite)``, by
    chunks of particles in parallel (:func:`_valid_chunks`)."""
    scheme = prm.scheme
    eta = prm.eta
    x = ev.x
    y = ev.y
    rho = ev.rho
    h0 = ev.h
    m = cst.m
    n = x.shape[0]
    hnow = np.empty(n)
    nch = _valid_chunks(nb, n)
    acc = np.empty((nch, 2))
    for c in prange(nch):
        hmax = 0.0
        finite = True
        for i in range(c * n // nch, (c + 1) * n // nch):
            hnow[i] = smoothing_length(NDIM, scheme, eta, m[i], rho[i], h0[i])
            hmax = max(hmax, hnow[i])
            finite = finite and math.isfinite(x[i]) and math.isfinite(y[i])
        acc[c, 0] = hmax
        acc[c, 1] = 1.0 if finite else 0.0
    hmax = 0.0
    finite = True
    for c in range(nch):
        hmax = max(hmax, acc[c, 0])
        finite = finite and acc[c, 1] == 1.0
    return hnow, hmax, finite


@njit(cache=True, error_model="numpy")
def _local_valid(prm, box, ev, cst, nb):
    """The test with a ``U`` of each block of 2 x 2 cells at least ``q_max max h`` wide over
    the current positions (module docstring, Validity): a flow whose parts move apart (a
    release into vacuum) keeps its list while neighbours move together."""
    hnow, hmax, finite = _h_now(prm, ev, cst, nb)
    n = ev.x.shape[0]
    w = prm.q_max * hmax
    if not (finite and w > 0.0 and math.isfinite(w)):
        return False
    cap = 2 * n + 2  # at most about 4 n cells: a far particle only makes them coarser
    ox, wx, nx = _local_axis(ev.x, box.xmin, box.xmax, box.left == PERIODIC, w, cap)
    cap = max(1, min(cap, (4 * n + 16) // nx))
    oy, wy, ny = _local_axis(ev.y, box.ymin, box.ymax, box.bottom == PERIODIC, w, cap)
    cell = _cells_of(box, ev, (ox, wx, nx, oy, wy, ny))
    return _blocks_valid(prm, box, ev, nb, hnow, cell, nx, ny)


@njit(cache=True, error_model="numpy")
def list_valid(prm, box, ev, cst, nb):
    """Whether the list still holds every interacting pair (module docstring, Validity): the
    test with one ``U`` for all pairs, else the local test with a ``U`` per block of cells."""
    return _global_valid(prm, box, ev, cst, nb) or _local_valid(prm, box, ev, cst, nb)
