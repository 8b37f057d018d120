"""Initial 2D particles of a case: lattices, shapes cut from them, centroidal tessellations.

:func:`initial_particles` turns a 2D :class:`~pipeline.config.RunConfig` into the
:class:`~pipeline.twod.particles.Particles2D` the 2D time loop advances (docs/equations.md,
2D layouts). With ``refine`` the spacing is divided by ``refine`` (the particle count grows as
``refine^2``); with ``Delta = spacing / refine`` and ``m = mass / refine^2``:

- ``equal-spacing``: one square lattice of spacing ``Delta``, ``m_i = rho Delta^2``. A
  rectangle holds the cell centres of ``n_x x n_y`` equal cells, ``n = round(L / Delta)``
  per side (at least 1): where a side is not a whole number of spacings the cells stretch
  slightly and the region's density stays exact (``m_i = rho L_x L_y / (n_x n_y)``), as in 1D.
  Every built-in is commensurate, so its rectangles share one lattice.
- ``equal-mass``: one mass ``m``; a rectangle's rows are ``Delta_y = L_y / round(L_y / D)``
  apart with ``D = sqrt(m / rho)`` (so rows tile the region, and the ``y``-period where the
  region spans it), its columns ``Delta_x = m / (rho Delta_y)`` rounded the same way;
  ``m_i = rho Delta_x Delta_y``.
- discs and annuli (lattice layouts): the square lattice of spacing ``D`` (``Delta``, or
  ``sqrt(m/rho)`` for equal mass) whose cell corners include the centre, cut to ``|p - c| <= r``
  (an annulus: ``r_in <= |p - c| <= r``); ``m_i = rho D^2``.
- ``cvt-equal-volume`` / ``cvt-equal-mass``: rectangles as ``equal-spacing`` /
  ``equal-mass``; a disc is tessellated into cells of equal area about ``D`` wide by Lloyd
  iterations (:mod:`pipeline.twod.cvt`), and each particle's mass is ``rho`` times its final
  cell's area (the disc is uniform, so equal volumes are equal masses there); an annulus has
  no tessellation (a one-line error).

A later region is cut out of every earlier one (its particles replace theirs). Particles are
ordered by region, then by lattice column and row (``x`` major; CVT sites in ring order), so
the same configuration always gives the same arrays; the particles of held regions come first
(``Particles2D.n_held`` of them), the others after, each in that order. ``e`` comes from ``e``, or from ``P``
through :func:`pipeline.sph.eos.energy_from_pressure`, or is 0 (barotropic); a region with a
``profile`` (the Gresho vortex) takes its velocity and pressure at each particle (the plate:
its ``vy`` times the mode shape, :func:`pipeline.twod.plate.mode_shape`); the initial
smoothing length is ``h = eta (m / rho)^(1/2)``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..config import ConfigError, RunConfig, material_table, strength_table
from ..sph import eos as _eos
from ..sph.dimension import h_from_density_array
from ..sph2d.kernel import NDIM
from . import cvt
from .config import Case2D, Region2D
from .particles import Particles2D


def _count(length: float, spacing: float) -> int:
    """``length / spacing`` rounded to the nearest integer, halves up (a ratio of exactly
    ``k + 1/2`` may come out of floating point either side of it), at least 1."""
    return max(1, int(math.floor(length / spacing + 0.5 + 1e-9)))


def _centres(a: float, b: float, n: int) -> np.ndarray:
    return a + (np.arange(n, dtype=np.float64) + 0.5) * ((b - a) / n)


def rect_lattice(region: Region2D, layout: str, delta: float, mass: float):
    """Cell centres ``(x, y)`` and cell areas of a rectangle (module docstring)."""
    lx, ly = region.x1 - region.x0, region.y1 - region.y0
    if layout in ("equal-spacing", "cvt-equal-volume"):
        nx, ny = _count(lx, delta), _count(ly, delta)
    else:
        ny = _count(ly, math.sqrt(mass / region.rho))
        nx = _count(lx, mass / (region.rho * (ly / ny)))
    xs, ys = np.meshgrid(_centres(region.x0, region.x1, nx), _centres(region.y0, region.y1, ny), indexing="ij")
    return xs.ravel(), ys.ravel(), np.full(nx * ny, (lx / nx) * (ly / ny))


def disc_lattice(region: Region2D, d: float):
    """The square lattice of spacing ``d`` with the disc's (annulus's) centre at a cell corner,
    cut to it (:meth:`Region2D.contains`)."""
    k = int(math.ceil(region.r / d))
    offsets = (np.arange(-k, k, dtype=np.float64) + 0.5) * d
    xs, ys = np.meshgrid(region.cx + offsets, region.cy + offsets, indexing="ij")
    xs, ys = xs.ravel(), ys.ravel()
    inside = region.contains(xs, ys)
    return xs[inside], ys[inside], np.full(int(inside.sum()), d * d)


@functools.lru_cache(maxsize=8)
def _cvt_cached(cx: float, cy: float, r: float, d: float):
    res = cvt.cvt_disc(cx, cy, r, d)
    return res.x, res.y, res.volume


def region_points(region: Region2D, layout: str, delta: float, mass: float):
    """``(x, y, cell area)`` of one region's particles for ``layout``."""
    if region.shape == "rect":
        return rect_lattice(region, layout, delta, mass)
    d = delta if layout in ("equal-spacing", "cvt-equal-volume") else math.sqrt(mass / region.rho)
    if layout.startswith("cvt-"):
        if region.shape != "disc":
            raise ConfigError(f"layout {layout}: an {region.shape} region has no centroidal tessellation; "
                              "allowed: equal-spacing, equal-mass")
        x, y, vol = _cvt_cached(region.cx, region.cy, region.r, d)
        return x.copy(), y.copy(), vol.copy()
    return disc_lattice(region, d)


def _energy(case: Case2D, region: Region2D, kinds, par) -> float:
    if region.e is not None:
        return float(region.e)
    if region.P is None:
        return 0.0
    k = case.material_index(region.material)
    return float(_eos.energy_from_pressure(kinds[k], par[k], region.rho, region.P))


def _profiled(case: Case2D, region: Region2D, kinds, par, x, y, vx, vy):
    """``(vx, vy, e)`` of a region with a ``profile`` (:mod:`pipeline.twod.vortex`): the
    profile's velocity added to the region's, ``e`` from the profile's pressure."""
    from .vortex import gresho_state

    dvx, dvy, pressure = gresho_state(x, y, region.centre, region.rho, region.P)
    k = case.material_index(region.material)
    e = np.array([_eos.energy_from_pressure(kinds[k], par[k], region.rho, p) for p in pressure])
    return vx + dvx, vy + dvy, e


def initial_particles(config: RunConfig) -> Particles2D:
    """The particles of a 2D run at ``t = 0`` (module docstring)."""
    case, num = config.case, config.numerics
    if not isinstance(case, Case2D):
        raise ConfigError(f"case {case.name!r}: the 2D layouts need a case with dimension 2")
    delta, mass = case.spacing / num.refine, case.mass / num.refine ** 2
    kinds, par = material_table(case.materials)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("x", "y", "vx", "vy", "rho", "e", "m", "material")}
    held: list[np.ndarray] = []
    for i, region in enumerate(case.regions):
        x, y, area = region_points(region, num.layout, delta, mass)
        keep = np.ones(x.shape, dtype=bool)
        for later in case.regions[i + 1:]:
            keep &= ~later.contains(x, y)
        x, y, area = x[keep], y[keep], area[keep]
        if x.size == 0:
            raise ConfigError(f"cases.{case.name}.regions[{i}]: no particle left at spacing {delta:g} "
                              f"(layout {num.layout}); allowed: a larger region or a finer spacing")
        vx, vy = region.velocity(x, y)
        e = np.full(x.size, _energy(case, region, kinds, par))
        if region.profile == "gresho":
            vx, vy, e = _profiled(case, region, kinds, par, x, y, vx, vy)
        elif region.profile == "plate":
            from .plate import mode_shape
            vy = region.vy * mode_shape(x - region.x0, region.x1 - region.x0)
        held.append(np.full(x.size, region.held))
        parts["x"].append(x)
        parts["y"].append(y)
        parts["vx"].append(vx)
        parts["vy"].append(vy)
        parts["rho"].append(np.full(x.size, region.rho))
        parts["e"].append(e)
        parts["m"].append(region.rho * area)
        parts["material"].append(np.full(x.size, case.material_index(region.material), dtype=np.int64))
    arr = {k: np.concatenate(v) for k, v in parts.items()}
    is_held = np.concatenate(held)
    n_held = int(is_held.sum())
    if n_held:  # held first, each group in region order (a case without any is untouched)
        order = np.concatenate([np.flatnonzero(is_held), np.flatnonzero(~is_held)])
        arr = {k: v[order] for k, v in arr.items()}
    h = h_from_density_array(NDIM, num.eta, arr["m"], arr["rho"])
    s_model, s_par = strength_table(case.materials)
    return Particles2D(h=h, mat_kind=kinds, mat_par=par, box=case.box,
                       material_names=tuple(m.name for m in case.materials),
                       str_model=s_model, str_par=s_par, n_held=n_held, **arr)
