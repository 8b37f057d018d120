"""Centroidal tessellations of a disc with equal cell volumes (the ``cvt-*`` layouts).

Lloyd's iteration moves every site to the centroid of its cell; on its own it converges to a
centroidal Voronoi tessellation whose cells are *not* of equal area (about 4 % spread on a disc
of 1,300 cells: hexagons inside, distorted cells along the edge). To make every cell hold the
same volume (equal-volume layout) or, in a uniform region, the same mass (equal-mass layout),
the cells are power cells (a weighted Voronoi diagram: site ``i`` owns the points ``p`` where
``|p - s_i|^2 - w_i`` is smallest), and before every Lloyd step the weights are solved by
Newton's method so that all cells have the same area (a capacity-constrained centroidal
tessellation, as in de Goes, Breeden, Ostromoukhov and Desbrun, "Blue noise through optimal
transport"). With equal weights it is the ordinary Voronoi diagram.

- Power diagram: the lower convex hull of the lifted sites ``(x, y, x^2 + y^2 - w)``
  (``scipy.spatial.ConvexHull``); each lower facet ``n . X + d = 0`` is dual to the cell vertex
  ``(-n_x / (2 n_z), -n_y / (2 n_z))``. Cell areas and centroids by the shoelace formula.
- The disc's edge: every site within ``3 d`` of the circle ``|p - c| = R`` has a mirror site
  ``c + (s - c) (2R - rho)/rho`` (``rho = |s - c|``) with the same weight; the bisector of a
  site and its mirror is the tangent to the circle at radius ``R``, so the cells of the real
  sites tile the disc up to the thin caps between the circle and the tangents (relative area
  error about ``d / (12 R)``). The final volumes are scaled so they sum to ``pi R^2``.
- Newton for the weights: ``dA_i/dw_j = -L_ij / (2 |s_i - s_j|)`` for neighbouring cells (``L``
  the shared edge), ``dA_i/dw_i = -sum_j dA_i/dw_j``; the symmetrised system is solved with
  ``scipy.sparse`` and the step halved until the largest area error falls.
- Start: concentric rings (``K = round(R/d)`` rings of width ``R/K``, ring ``k`` with
  ``round(2 pi r_k K / R)`` sites), already close to equal areas. Deterministic: the same
  input gives the same sites.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_matrix, identity
from scipy.sparse.linalg import spsolve
from scipy.spatial import ConvexHull

#: sites this close to the edge (in units of the spacing) get a mirror site
MIRROR_BAND = 3.0


class Cells(NamedTuple):
    """Power cells of the real sites: ``area``, centroid ``cx, cy``, and the Hessian
    ``dA/dw`` (``scipy.sparse`` matrix, real sites only); ``hidden`` counts empty cells."""

    area: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    hessian: object
    hidden: int


class CVTResult(NamedTuple):
    x: np.ndarray
    y: np.ndarray
    volume: np.ndarray
    weight: np.ndarray
    iterations: int
    shift: float


def rings(cx: float, cy: float, radius: float, d: float) -> tuple[np.ndarray, np.ndarray]:
    """Sites on concentric rings of a disc, about ``d`` apart (the start of the iteration)."""
    k_rings = max(1, int(round(radius / d)))
    dr = radius / k_rings
    xs, ys = [], []
    for k in range(k_rings):
        rk = (k + 0.5) * dr
        n = max(1, int(round(2.0 * math.pi * rk / dr)))
        phi = (np.arange(n) + 0.5 * (k % 2)) * (2.0 * math.pi / n)
        xs.append(cx + rk * np.cos(phi))
        ys.append(cy + rk * np.sin(phi))
    return np.concatenate(xs), np.concatenate(ys)


def _with_mirrors(x, y, w, cx, cy, radius, d):
    """Real sites followed by the mirrors of those near the edge; ``owner`` maps every site to
    its real site."""
    dx, dy = x - cx, y - cy
    rho = np.hypot(dx, dy)
    near = np.nonzero(rho > radius - MIRROR_BAND * d)[0]
    f = (2.0 * radius - rho[near]) / rho[near]
    px = np.concatenate([x, cx + dx[near] * f])
    py = np.concatenate([y, cy + dy[near] * f])
    owner = np.concatenate([np.arange(x.size), near])
    return px, py, w[owner], owner


def power_cells(px, py, pw, owner, n_real: int) -> Cells:
    """Power cells (areas, centroids, Hessian in the weights) of the first ``n_real`` sites."""
    z = px * px + py * py - pw
    hull = ConvexHull(np.column_stack([px, py, z]))
    lower = hull.equations[:, 2] < 0.0
    tri, eq = hull.simplices[lower], hull.equations[lower]
    vx, vy = -eq[:, 0] / (2.0 * eq[:, 2]), -eq[:, 1] / (2.0 * eq[:, 2])
    site = tri.ravel()
    t_of = np.repeat(np.arange(tri.shape[0]), 3)
    keep = site < n_real
    site, t_of = site[keep], t_of[keep]
    count = np.bincount(site, minlength=n_real)
    hidden = int(np.count_nonzero(count == 0))
    safe = np.maximum(count, 1)
    mx = np.bincount(site, vx[t_of], n_real) / safe
    my = np.bincount(site, vy[t_of], n_real) / safe
    ang = np.arctan2(vy[t_of] - my[site], vx[t_of] - mx[site])
    order = np.lexsort((ang, site))
    site, t_of = site[order], t_of[order]
    start = np.searchsorted(site, site, side="left")
    end = np.searchsorted(site, site, side="right")
    nxt = np.arange(site.size) + 1
    nxt[nxt == end] = start[nxt == end]
    x0, y0 = vx[t_of] - mx[site], vy[t_of] - my[site]
    x1, y1 = x0[nxt], y0[nxt]
    cross = x0 * y1 - x1 * y0
    area = 0.5 * np.bincount(site, cross, n_real)
    sa = np.where(area > 0.0, area, 1.0)
    cxs = mx + np.bincount(site, (x0 + x1) * cross, n_real) / (6.0 * sa)
    cys = my + np.bincount(site, (y0 + y1) * cross, n_real) / (6.0 * sa)
    return Cells(area, cxs, cys, _hessian(tri, vx, vy, px, py, owner, n_real), hidden)


def _hessian(tri, vx, vy, px, py, owner, n_real: int):
    """``dA_i/dw_j`` from the edges shared by two lower facets (see the module docstring)."""
    a = tri[:, [0, 1, 2]].ravel()
    b = tri[:, [1, 2, 0]].ravel()
    t = np.repeat(np.arange(tri.shape[0]), 3)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((hi, lo))
    lo, hi, t = lo[order], hi[order], t[order]
    pair = np.nonzero((lo[1:] == lo[:-1]) & (hi[1:] == hi[:-1]))[0]
    i, j = lo[pair], hi[pair]
    t1, t2 = t[pair], t[pair + 1]
    length = np.hypot(vx[t1] - vx[t2], vy[t1] - vy[t2])
    coef = length / (2.0 * np.hypot(px[i] - px[j], py[i] - py[j]))
    rows, cols, vals = [], [], []
    for p, q in ((i, j), (j, i)):
        m = (p < n_real) & (owner[q] != p)
        rows += [p[m], p[m]]
        cols += [p[m], owner[q[m]]]
        vals += [coef[m], -coef[m]]
    return coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n_real, n_real)).tocsc()


def _area_error(cells: Cells) -> float:
    """RMS relative deviation of the cell areas from their mean (inf with an empty cell)."""
    if cells.hidden:
        return math.inf
    return float(np.sqrt(np.mean((cells.area / cells.area.mean() - 1.0) ** 2)))


def _equalise(x, y, w, geom, tol: float, max_newton: int):
    """Newton steps on the weights until the cell areas' RMS deviation is below ``tol``.

    The Jacobian's rows sum to zero (a common shift of every weight changes nothing), so the
    system is regularised and the step's mean removed; a step is halved until the error falls.
    """
    cx, cy, radius, d = geom
    n = x.size
    cells = power_cells(*_with_mirrors(x, y, w, cx, cy, radius, d), n)
    err = _area_error(cells)
    for _ in range(max_newton):
        if err <= tol:
            break
        h = cells.hessian
        reg = 1e-9 * float(h.diagonal().mean())
        step = spsolve(h + reg * identity(n, format="csc"), cells.area.mean() - cells.area)
        step -= step.mean()
        for _halving in range(20):
            trial = power_cells(*_with_mirrors(x, y, w + step, cx, cy, radius, d), n)
            err_try = _area_error(trial)
            if err_try < err:
                w, cells, err = w + step, trial, err_try
                break
            step = 0.5 * step
        else:
            break  # no descent: keep the best weights found
    return w, cells, err


def cvt_disc(cx: float, cy: float, radius: float, d: float, *, max_iter: int = 200,
             shift_tol: float = 1e-2, area_tol: float = 1e-4, max_newton: int = 12) -> CVTResult:
    """Sites of a disc about ``d`` apart in cells of equal area (module docstring).

    Lloyd steps stop when the largest move is below ``shift_tol * d`` or after ``max_iter``;
    the weights are re-solved at the final sites, whose volumes are returned scaled to sum to
    ``pi radius^2``.
    """
    x, y = rings(cx, cy, radius, d)
    w = np.zeros(x.size)
    geom = (cx, cy, radius, d)
    shift, it = math.inf, 0
    for it in range(1, max_iter + 1):
        w, cells, _ = _equalise(x, y, w, geom, area_tol, max_newton)
        nx, ny = cells.cx, cells.cy
        # a centroid never leaves the disc by more than the tangent caps; keep sites inside
        rr = np.hypot(nx - cx, ny - cy)
        f = np.where(rr > radius * (1.0 - 1e-9), radius * (1.0 - 1e-9) / np.maximum(rr, 1e-300), 1.0)
        nx, ny = cx + (nx - cx) * f, cy + (ny - cy) * f
        shift = float(np.max(np.hypot(nx - x, ny - y)) / d)
        x, y = nx, ny
        if shift < shift_tol:
            break
    w, cells, _ = _equalise(x, y, w, geom, area_tol, max_newton)
    volume = cells.area * (math.pi * radius * radius / cells.area.sum())
    return CVTResult(x, y, volume, w, it, shift)
