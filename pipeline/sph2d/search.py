"""The adaptive neighbour search (2D): a Morton-ordered cell hierarchy, each point searching the
level that fits its own radius, then the list made symmetric by transposition.

Points are the real particles (slots ``0..N-1``) and the mirror ghosts (slots ``N..N+G-1``),
each with its search radius ``R_s = q_max (1 + skin) h_s`` (``R2[s] = R_s^2``). The list row of
a real particle ``i`` must hold every point ``j`` with ``|r_ij| <= max(R_i, R_j)``.

1. **Fine grid.** ``2^Kx x 2^Ky`` cells of widths ``wx, wy`` over the period (periodic axis) or
   over the points' extent; the widths are the smallest that are at least ``min_s R_s / 2``,
   with at most about ``4 N`` cells in all (wider cells beyond that). A fine cell ``(cx, cy)``
   has the Morton key interleaving the low ``min(Kx, Ky)`` bits of ``cx`` and ``cy``, the
   longer axis's remaining high bits above.
2. **Levels.** The cells of level ``L`` are ``2^L x 2^L`` blocks of fine cells; the key of the
   block is the fine key shifted right by ``2L``, so with the points sorted by fine key (the
   particles are re-sorted in that order at every rebuild: neighbours are near in memory) every
   cell of every level is one contiguous run of slots; ``tab[off[L] + key]`` is its first slot.
   One table for the reals and one for the ghosts (``L <= min(Kx, Ky)``; at most ``4/3`` of the
   fine cells in all).
3. **Own-radius gather** (``A``): point ``s`` searches the level ``L_s``, the lowest whose cells
   are at least ``R_s / 2`` wide: the cells covering ``[x - R_s, x + R_s] x [y - R_s, y + R_s]``
   (at most 5 or 6 per axis; wrapped on periodic axes, all of them once when the range covers
   the period), visited in increasing key, hence increasing slot. A real ``i`` keeps every real
   ``j != i`` and every ghost with ``|r_ij|^2 <= R2[i]``; an entry with ``|r_ij|^2 > R2[j]`` is
   one-sided (``i`` is not in ``A_j``) and marked (stored as ``-1 - j``). A ghost keeps only the
   reals ``i`` with ``R2[i] < |r|^2 <= R2[g]`` (the pairs ``i`` itself did not find).
   The cost per point does not depend on how ``h`` varies: each search covers about
   ``(2 R_s + w)^2`` with ``w < R_s`` whatever the other points' ``h``. One pass over the
   points (:func:`gather_chunks`, in chunks of :data:`CHUNK` points, each writing into its own
   room of the buffer; a chunk over its room is counted and gathered again into room of its
   exact size): the entries of a point need not follow those of the point before.
4. **Transposition** (serial, over the points in increasing slot): every marked entry ``(s, j)``
   adds ``s`` to ``j``'s extra list, so the extra lists are in increasing slot (reals, then
   ghosts); the gather counts each point's marked entries, and a point without any (every
   point where ``h`` is uniform) is skipped.
5. **Merge** (parallel over rows): row ``i`` = the merge of its reals of ``A`` and its extra
   reals (both increasing), then the merge of its ghosts. The row holds exactly the points with
   ``|r_ij|^2 <= max(R2[i], R2[j])``, reals in increasing slot, then ghosts in increasing slot;
   the criterion is symmetric, so ``j`` is in ``i``'s row exactly when ``i`` is in ``j``'s.

Every row depends only on the points, never on the thread that built it.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange


#: ``Grid2``: fine-cell origin and widths, bits per axis, highest level, the level offsets of
#: the tables (int64[levels + 1]), periodic flags
Grid2 = namedtuple("Grid2", "ox oy wx wy kx ky top off px py")
#: a search visits at most this many cells without allocating
SCRATCH = 256
#: rows per parallel chunk (one scratch array per chunk)
CHUNK = 64
#: the search range is widened by this relative amount, so that rounding in the cell index never
#: drops a point within the radius (the distance test decides)
WIDEN = 1e-9


@njit(cache=True, error_model="numpy")
def min_image(d, period, periodic):
    """The minimum-image separation along one axis (``|d| < 1.5 period`` assumed)."""
    if periodic:
        half = 0.5 * period
        if d > half:
            return d - period
        if d < -half:
            return d + period
    return d


@njit(cache=True, error_model="numpy")
def _spread(v):
    """The low 16 bits of ``v`` spread to the even bits."""
    v &= 0xFFFF
    v = (v | (v << 8)) & 0x00FF00FF
    v = (v | (v << 4)) & 0x0F0F0F0F
    v = (v | (v << 2)) & 0x33333333
    v = (v | (v << 1)) & 0x55555555
    return v


@njit(cache=True, error_model="numpy")
def morton(cx, cy, kx, ky):
    """The Morton key of cell ``(cx, cy)`` of a ``2^kx x 2^ky`` grid (module docstring)."""
    m = min(kx, ky)
    mask = (1 << m) - 1
    low = _spread(cx & mask) | (_spread(cy & mask) << 1)
    high = (cx >> m) if kx > ky else (cy >> m)
    return low | (high << (2 * m))


@njit(cache=True, error_model="numpy")
def _bits(extent, target):
    """The largest ``k`` with ``extent / 2^k >= target`` (0 when none), at most 30."""
    k = 0
    while k < 30 and extent / (2.0 ** (k + 1)) >= target:
        k += 1
    return k


@njit(cache=True, error_model="numpy")
def make_grid(lo_x, hi_x, lo_y, hi_y, px, py, r_min, n):
    """The fine grid over ``[lo_x, hi_x] x [lo_y, hi_y]`` (module docstring, 1)."""
    ex = max(hi_x - lo_x, 1e-300)
    ey = max(hi_y - lo_y, 1e-300)
    if not px:
        ex *= 1.0 + 1e-12
    if not py:
        ey *= 1.0 + 1e-12
    target = 0.5 * r_min
    kx = _bits(ex, target)
    ky = _bits(ey, target)
    cap = 4 * n + 64
    while (1 << (kx + ky)) > cap:
        if kx >= ky:
            kx -= 1
        else:
            ky -= 1
    top = min(kx, ky)
    off = np.zeros(top + 2, dtype=np.int64)
    for lev in range(top + 1):
        off[lev + 1] = off[lev] + (1 << (kx + ky - 2 * lev)) + 1
    return Grid2(lo_x, lo_y, ex / (1 << kx), ey / (1 << ky), kx, ky, top, off, px, py)


@njit(cache=True, error_model="numpy")
def fine_key(g, x, y):
    """The fine Morton key of the point ``(x, y)`` (clamped into the grid)."""
    cx = min(max(int(math.floor((x - g.ox) / g.wx)), 0), (1 << g.kx) - 1)
    cy = min(max(int(math.floor((y - g.oy) / g.wy)), 0), (1 << g.ky) - 1)
    return morton(cx, cy, g.kx, g.ky)


@njit(cache=True, error_model="numpy")
def build_tables(g, keys, lo, hi, tab):
    """``tab[off[L] + c]``: the first of the slots ``lo..hi-1`` (sorted by fine key ``keys``)
    whose level-``L`` key is at least ``c`` (a cell's slots: ``tab[.. c] .. tab[.. c + 1]``)."""
    for lev in range(g.top + 1):
        base = g.off[lev]
        ncell = g.off[lev + 1] - base - 1
        s = lo
        for c in range(ncell + 1):
            while s < hi and (keys[s - lo] >> (2 * lev)) < c:
                s += 1
            tab[base + c] = s


@njit(cache=True, error_model="numpy")
def level_of(g, r2):
    """The lowest level whose cells are at least ``R / 2`` wide (``R^2 = r2``), or the top."""
    w = min(g.wx, g.wy)
    lev = 0
    while lev < g.top and (2.0 * w) * (2.0 * w) < r2:
        w *= 2.0
        lev += 1
    return lev


@njit(cache=True, error_model="numpy")
def _axis_range(v, R, o, w, n, periodic):
    """``(first, count, wrap)``: the cells ``first .. first + count - 1`` of a level (``n`` per
    axis, width ``w``) covering ``[v - R, v + R]``; ``wrap``: indices are taken modulo ``n``."""
    a = int(math.floor((v - R - o) / w))
    b = int(math.floor((v + R - o) / w))
    if periodic:
        if b - a + 1 >= n:
            return 0, n, False
        return a, b - a + 1, True
    a = min(max(a, 0), n - 1)
    b = min(max(b, 0), n - 1)
    return a, b - a + 1, False


@njit(cache=True, error_model="numpy")
def _insertion_sort(a, m):
    for i in range(1, m):
        v = a[i]
        j = i - 1
        while j >= 0 and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@njit(cache=True, error_model="numpy")
def cell_keys(g, x, y, r2, scratch):
    """The level and the sorted level keys of the cells a search of radius ``sqrt(r2)`` around
    ``(x, y)`` visits; ``(level, keys, count)`` (``keys`` is ``scratch`` when it is large
    enough)."""
    lev = level_of(g, r2)
    R = math.sqrt(r2) * (1.0 + WIDEN)
    wx = g.wx * (1 << lev)
    wy = g.wy * (1 << lev)
    kx = g.kx - lev
    ky = g.ky - lev
    ax, nx, wrx = _axis_range(x, R, g.ox, wx, 1 << kx, g.px)
    ay, ny, wry = _axis_range(y, R, g.oy, wy, 1 << ky, g.py)
    keys = scratch if nx * ny <= scratch.shape[0] else np.empty(nx * ny, dtype=np.int64)
    m = 0
    for jy in range(ny):
        cy = ay + jy
        if wry:
            cy %= 1 << ky
        for jx in range(nx):
            cx = ax + jx
            if wrx:
                cx %= 1 << kx
            keys[m] = morton(cx, cy, kx, ky)
            m += 1
    _insertion_sort(keys, m)
    return lev, keys, m


@njit(cache=True, error_model="numpy")
def _images(v, R, o, w, n, period):
    """Whether a search of radius ``R`` around ``v`` on a periodic axis (cells of width ``w``
    from ``o``, ``n`` of them) may meet a point whose separation the minimum image changes:
    False when the cells it visits do not wrap and lie within less than half a period of ``v``
    (margin ``1e-9``, above the rounding of a point's cell), so that :func:`min_image` would
    return every separation unchanged."""
    a = math.floor((v - R - o) / w)
    b = math.floor((v + R - o) / w)
    if a < 0 or b >= n:
        return True
    lim = 0.5 * period * (1.0 - 1e-9)
    return not (v - (o + a * w) < lim and (o + (b + 1) * w) - v < lim)


@njit(cache=True, error_model="numpy")
def gather(s, n, g, pts, tabs, scratch, out, k0, lim):
    """Point ``s``'s own-radius gather (module docstring, 3): ``(reals, ghosts, marked)`` kept,
    written from ``out[k0]`` (reals first) while the position is below ``lim`` (counted beyond
    it); ``marked``: the one-sided entries among them. ``pts = (x, y, R2)``, ``tabs = (reals',
    ghosts' tables)``."""
    xs, ys, r2s = pts
    tab_r, tab_g = tabs
    xi = xs[s]
    yi = ys[s]
    ri2 = r2s[s]
    lev, keys, m = cell_keys(g, xi, yi, ri2, scratch)
    base = g.off[lev]
    Lx = g.wx * (1 << g.kx)
    Ly = g.wy * (1 << g.ky)
    # the minimum image only where it can differ from the plain separation
    R = math.sqrt(ri2) * (1.0 + WIDEN)
    px = g.px and _images(xi, R, g.ox, g.wx * (1 << lev), 1 << (g.kx - lev), Lx)
    py = g.py and _images(yi, R, g.oy, g.wy * (1 << lev), 1 << (g.ky - lev), Ly)
    ghost = s >= n
    k = k0
    nr = 0
    nm = 0
    for part in range(1 if ghost else 2):
        tab = tab_r if part == 0 else tab_g
        for c in range(m):
            key = keys[c]
            for j in range(tab[base + key], tab[base + key + 1]):
                dx = xi - xs[j]
                dy = yi - ys[j]
                if px:
                    dx = min_image(dx, Lx, px)
                if py:
                    dy = min_image(dy, Ly, py)
                r2 = dx * dx + dy * dy
                if r2 <= ri2 and j != s and (r2 > r2s[j] or not ghost):
                    one_sided = part == 0 and r2 > r2s[j]
                    if k < lim:
                        out[k] = -1 - j if one_sided else j
                    nm += one_sided
                    k += 1
        if part == 0:
            nr = k - k0
    return nr, k - k0 - nr, nm


@njit(parallel=True, cache=True, error_model="numpy")
def gather_chunks(n, g, pts, tabs, chunks, cstart, clim, cnt_r, cnt_g, cnt_m, astart, out):
    """:func:`gather` of the points of the chunks ``chunks`` (of :data:`CHUNK` points each):
    chunk ``chunks[q]`` written from ``out[cstart[q]]`` while below ``clim[q]`` (counted
    beyond); per point the counts (reals, ghosts, marked) and ``astart`` (its first entry);
    returns each chunk's
    entries (a chunk over its room is to be gathered again)."""
    npts = cnt_r.shape[0]
    nq = chunks.shape[0]
    used = np.zeros(nq, dtype=np.int64)
    for q in prange(nq):
        scratch = np.empty(SCRATCH, dtype=np.int64)
        c = chunks[q]
        k = cstart[q]
        lim = clim[q]
        for s in range(c * CHUNK, min(npts, (c + 1) * CHUNK)):
            astart[s] = k
            a, b, c_m = gather(s, n, g, pts, tabs, scratch, out, k, lim)
            cnt_r[s] = a
            cnt_g[s] = b
            cnt_m[s] = c_m
            k += a + b
        used[q] = k - cstart[q]
    return used


@njit(cache=True, error_model="numpy")
def transpose(n, cnt_r, cnt_m, astart, A):
    """The extra lists (module docstring, 4): ``(estart, ext, ext_r)`` with row ``i``'s extras
    ``ext[estart[i]:estart[i+1]]``, of which the first ``ext_r[i]`` are reals (``cnt_m``: the
    marked entries of each point; the points without any are skipped)."""
    npts = cnt_r.shape[0]
    ext_r = np.zeros(n, dtype=np.int64)
    estart = np.zeros(n + 1, dtype=np.int64)
    for s in range(npts):
        if cnt_m[s] == 0:
            continue
        for k in range(astart[s], astart[s] + cnt_r[s]):
            v = A[k]
            if v < 0:
                estart[-1 - v + 1] += 1
                if s < n:
                    ext_r[-1 - v] += 1
    for i in range(n):
        estart[i + 1] += estart[i]
    ext = np.empty(estart[n], dtype=np.int32)
    fill = estart[:n].copy()
    for s in range(npts):
        if cnt_m[s] == 0:
            continue
        for k in range(astart[s], astart[s] + cnt_r[s]):
            v = A[k]
            if v < 0:
                j = -1 - v
                ext[fill[j]] = s
                fill[j] += 1
    return estart, ext, ext_r


@njit(cache=True, error_model="numpy")
def _merge(a, a0, a1, b, b0, b1, out, k):
    """Merge the increasing runs ``|a[a0:a1]|`` (marked entries decoded) and ``b[b0:b1]`` into
    ``out[k:]``; returns the next ``k``."""
    while a0 < a1 or b0 < b1:
        va = a[a0] if a0 < a1 else 0
        if va < 0:
            va = -1 - va
        if b0 >= b1 or (a0 < a1 and va < b[b0]):
            out[k] = va
            a0 += 1
        else:
            out[k] = b[b0]
            b0 += 1
        k += 1
    return k


@njit(parallel=True, cache=True, error_model="numpy")
def merge_rows(n, cnt_r, cnt_g, astart, A, estart, ext, ext_r, start, nbr):
    """Row ``i`` of the list (module docstring, 5) into ``nbr[start[i]:start[i+1]]``."""
    for i in prange(n):
        a0 = astart[i]
        e0 = estart[i]
        k = _merge(A, a0, a0 + cnt_r[i], ext, e0, e0 + ext_r[i], nbr, start[i])
        _merge(A, a0 + cnt_r[i], a0 + cnt_r[i] + cnt_g[i], ext, e0 + ext_r[i], estart[i + 1], nbr, k)


@njit(cache=True, error_model="numpy")
def row_lengths(n, cnt_r, cnt_g, estart, start):
    """``start`` (CSR offsets of the rows) from the counts; returns the number of entries."""
    start[0] = 0
    for i in range(n):
        start[i + 1] = start[i] + cnt_r[i] + cnt_g[i] + (estart[i + 1] - estart[i])
    return start[n]
