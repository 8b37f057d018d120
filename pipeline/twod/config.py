"""The 2D case as data: rectangles, discs and annuli of materials, the box and its boundaries, the window.

A 2D case is loaded from the same kind of mapping as a 1D one (a study's ``cases:`` entry, or a
built-in of :mod:`pipeline.twod.cases`), with ``dimension: 2``:

.. code-block:: yaml

    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.6667}}   # as in 1D (pipeline.config.Material)
    regions:                                         # later regions are cut out of earlier ones
      - {shape: rect, x0: 0, x1: 0.5, y0: 0, y1: 0.05, material: gas, rho: 1, P: 1}
      - {shape: disc, cx: 0, cy: 0, r: 1, material: gas, rho: 1, P: 1.0e-6, v_radial: -1}
      - {shape: annulus, cx: 2, cy: 0, r_in: 0.5, r: 1, material: gas, rho: 1, P: 1.0e-6}
    width: 0.05            # optional: the box is [0, width] in y (the y-period of extruded cases)
    boundaries: {left: free, right: free, bottom: periodic, top: periodic}
    t_end: 0.2
    spacing: 0.0025        # equal-spacing lattice spacing at refine 1
    mass: 1.0e-6           # equal-mass particle mass (per unit depth) at refine 1
    window: {kind: planar, x: [0, 1]}   # or {kind: noh, r_max: 0.35}, {kind: axis, band: 0.05}
    blip_interface: 0.5
    units: dimensionless   # or cm-g-us (cm, g, microsecond, Mbar)

Regions: a ``rect`` covers ``[x0, x1) x [y0, y1)`` (``y0``, ``y1`` default to ``0`` and
``width`` when the case has a width); a ``disc`` covers ``(x - cx)^2 + (y - cy)^2 <= r^2``, an
``annulus`` ``r_in^2 <= (x - cx)^2 + (y - cy)^2 <= r^2`` (``0 < r_in < r``; the rings). Each
has ``material``, ``rho``, a velocity ``(vx, vy)`` (default 0) plus, for a disc or an annulus,
``v_radial`` times the unit vector from its centre (Noh: ``v_radial = -1``), and ``P`` or ``e`` (not both;
barotropic: neither needed). The box is the regions' bounding box, with ``[0, width]`` in ``y``
when ``width`` is given; a periodic axis has the box's length as its period.

The window says how a run of the case is scored and which exact solution it is scored against
(:mod:`pipeline.twod.exact`; docs/equations.md, 2D cases):

- ``planar``: every particle (with ``x`` in ``x: [a, b]`` if given), against the 1D solution in
  ``x`` of the case's cross-section; every region must be a rectangle spanning the box in ``y``.
- ``noh``: particles with ``r <= r_max`` from the centre of the case's one disc, against the Noh
  closed form.
- ``axis``: particles with ``|y| <= band``, against the 1D solution along ``y = 0``, up to the
  time the first release wave from the nearest region edge reaches the band.
- ``sedov``: particles with ``r <= r_factor R(t)`` from the centre of the last region (the hot
  one), against the Sedov-Taylor similarity solution of the energy it holds above the first.
- ``gresho``: particles with ``r <= r_max`` from the centre of the region with the ``gresho``
  profile, against that (steady) profile.
- ``square``: the dense last rectangle of a periodic box, against the initial state advected
  with the regions' common velocity; ``band``: the distance from the square's edges within which
  the pressure blip is taken.
- ``rings``: colliding bodies (the rubber rings), one per region, against their initial state:
  each body's centre-of-mass velocity at the end against its initial one (the bounce, a
  coefficient of restitution) and the fragments of the final snapshot, particles linked within
  ``link`` initial spacings (``spacing / refine``).
- ``plate`` (no parameters): the oscillating cantilever plate: the region with ``profile:
  plate``, clamped at its left end ``x0`` by held regions, scored on its tip's period against
  thin-plate theory (:mod:`pipeline.twod.plate`).

A region may carry ``profile: gresho`` (an ideal gas with ``P`` its central pressure): the
Gresho-Chan vortex about the region's centre, ``v_phi(r)`` added to ``(vx, vy)`` and
``P(r) = P + p_gresho(r)`` (:mod:`pipeline.twod.vortex`); or ``profile: plate`` (a rectangle):
its ``vy`` scaled by the clamped-free plate's first mode shape along ``x`` from ``x0`` (0 there,
1 at ``x1``: :func:`pipeline.twod.plate.mode_shape`).

A region with ``held: true`` is held: its particles keep their initial velocity for the whole
run (at rest: a clamp) while still taking part in every sum, their density, energy and stress
evolving (docs/equations.md, held particles). The layouts put held particles first.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..config import (LAYOUTS, CaseQueries, ConfigError, Material, _where, as_choice, as_float, as_str,
                      check_keys)
from .particles import BOUNDARY_KINDS, SIDES, Box

SHAPES = ("rect", "disc", "annulus")
#: the shapes with a centre and a radius (``v_radial`` allowed; the disc lattice)
ROUND = ("disc", "annulus")
WINDOW_KINDS = ("planar", "noh", "axis", "sedov", "gresho", "square", "rings", "plate")
#: closed-form initial profiles a region may carry (pipeline.twod.vortex about its centre; the
#: plate's mode shape along it, pipeline.twod.plate)
PROFILES = ("gresho", "plate")
#: unit systems: dimensionless, or test3's cm, g, microsecond, Mbar
UNIT_SYSTEMS = ("dimensionless", "cm-g-us")


def _opt_float(data: Mapping[str, Any], key: str, ctx: str, **bounds: Any) -> float | None:
    v = data.get(key)
    return None if v is None else as_float(v, _where(ctx, key), **bounds)


# --------------------------------------------------------------------------------------------
# Regions
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Region2D:
    """A rectangle ``[x0, x1) x [y0, y1)``, a disc ``|p - c| <= r`` or an annulus
    ``r_in <= |p - c| <= r`` of one material in a uniform state (velocity
    ``(vx, vy) + v_radial rhat``, ``rhat`` from the centre)."""

    shape: str
    material: str
    rho: float
    x0: float | None = None
    x1: float | None = None
    y0: float | None = None
    y1: float | None = None
    cx: float | None = None
    cy: float | None = None
    r: float | None = None
    r_in: float | None = None
    vx: float = 0.0
    vy: float = 0.0
    v_radial: float = 0.0
    P: float | None = None
    e: float | None = None
    profile: str | None = None
    held: bool = False

    GEOMETRY = {"rect": ("x0", "x1", "y0", "y1"), "disc": ("cx", "cy", "r"), "annulus": ("cx", "cy", "r_in", "r")}
    STATE = ("material", "rho", "vx", "vy", "P", "e", "profile", "held")

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` of the shape."""
        if self.shape == "rect":
            return (self.x0, self.x1, self.y0, self.y1)
        return (self.cx - self.r, self.cx + self.r, self.cy - self.r, self.cy + self.r)

    @property
    def area(self) -> float:
        if self.shape == "rect":
            return (self.x1 - self.x0) * (self.y1 - self.y0)
        if self.shape == "annulus":
            return math.pi * (self.r * self.r - self.r_in * self.r_in)
        return math.pi * self.r * self.r

    @property
    def centre(self) -> tuple[float, float]:
        """The rectangle's, the disc's or the annulus's centre (the centre of a ``profile``)."""
        if self.shape == "rect":
            return (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1))
        return (self.cx, self.cy)

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Whether each point ``(x, y)`` lies in the region (rectangles half-open)."""
        if self.shape == "rect":
            return (x >= self.x0) & (x < self.x1) & (y >= self.y0) & (y < self.y1)
        d2 = (x - self.cx) ** 2 + (y - self.cy) ** 2
        if self.shape == "annulus":
            return (d2 >= self.r_in * self.r_in) & (d2 <= self.r * self.r)
        return d2 <= self.r * self.r

    def velocity(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(vx, vy)`` at the points: the uniform part plus ``v_radial rhat`` (0 at the centre)."""
        vx = np.full(x.shape, self.vx)
        vy = np.full(x.shape, self.vy)
        if self.v_radial != 0.0:
            dx, dy = x - self.cx, y - self.cy
            d = np.hypot(dx, dy)
            safe = np.where(d > 0.0, d, 1.0)
            vx += np.where(d > 0.0, self.v_radial * dx / safe, 0.0)
            vy += np.where(d > 0.0, self.v_radial * dy / safe, 0.0)
        return vx, vy

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"shape": self.shape}
        for k in self.GEOMETRY[self.shape]:
            d[k] = getattr(self, k)
        d.update({"material": self.material, "rho": self.rho, "vx": self.vx, "vy": self.vy})
        if self.shape in ROUND:
            d["v_radial"] = self.v_radial
        for k in ("P", "e", "profile"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        if self.held:  # written only when set: a case without held regions keeps its run_id
            d["held"] = True
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], ctx: str, width: float | None) -> "Region2D":
        if not isinstance(data, Mapping):
            raise ConfigError(f"{ctx}: expected a mapping with key 'shape' ({', '.join(SHAPES)}), got {data!r}")
        shape = as_choice(data.get("shape"), _where(ctx, "shape"), SHAPES)
        geometry = cls.GEOMETRY[shape]
        extra = ("v_radial",) if shape in ROUND else ()
        check_keys(data, ("shape",) + geometry + cls.STATE + extra, ctx)
        geo = dict(data)
        if shape == "rect" and width is not None:
            geo.setdefault("y0", 0.0)
            geo.setdefault("y1", width)
        missing = [k for k in geometry + ("material", "rho") if geo.get(k) is None]
        if missing:
            raise ConfigError(f"{_where(ctx, missing[0])}: missing; {'an' if shape == 'annulus' else 'a'} {shape} region needs "
                              f"{', '.join(geometry + ('material', 'rho'))}")
        if data.get("P") is not None and data.get("e") is not None:
            raise ConfigError(f"{ctx}: give P or e, not both")
        kw = {k: as_float(geo[k], _where(ctx, k)) for k in geometry}
        kw.update(
            material=as_str(data["material"], _where(ctx, "material")),
            rho=as_float(data["rho"], _where(ctx, "rho"), minimum=0.0, exclusive=True),
            vx=as_float(data.get("vx", 0.0), _where(ctx, "vx")),
            vy=as_float(data.get("vy", 0.0), _where(ctx, "vy")),
            v_radial=as_float(data.get("v_radial", 0.0), _where(ctx, "v_radial")),
            P=_opt_float(data, "P", ctx), e=_opt_float(data, "e", ctx),
            profile=None if data.get("profile") is None else as_choice(data["profile"], _where(ctx, "profile"), PROFILES),
            held=_as_bool(data.get("held", False), _where(ctx, "held")),
        )
        r = cls(shape=shape, **kw)
        if shape == "rect" and not (r.x1 > r.x0 and r.y1 > r.y0):
            raise ConfigError(f"{ctx}: need x1 > x0 and y1 > y0, got x [{r.x0:g}, {r.x1:g}], y [{r.y0:g}, {r.y1:g}]")
        if shape in ROUND and not r.r > 0.0:
            raise ConfigError(f"{_where(ctx, 'r')}: got {r.r!r}; allowed: a number > 0")
        if shape == "annulus" and not 0.0 < r.r_in < r.r:
            raise ConfigError(f"{_where(ctx, 'r_in')}: got {r.r_in!r}; allowed: 0 < r_in < r ({r.r:g})")
        if r.profile == "plate" and (shape != "rect" or r.held):
            raise ConfigError(f"{_where(ctx, 'profile')}: a plate profile needs a rect region that is not held")
        return r


def _as_bool(value: Any, ctx: str) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(f"{ctx}: got {value!r}; allowed: true or false")
    return value


# --------------------------------------------------------------------------------------------
# The window (how a run is scored, and against which exact solution)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Window2D:
    """``planar`` (every particle, ``x`` within ``x`` if given), ``noh`` (``r <= r_max``) or
    ``axis`` (``|y| <= band`` up to the release time). See the module docstring."""

    kind: str
    x: tuple[float, float] | None = None
    r_max: float | None = None
    band: float | None = None
    r_factor: float | None = None
    link: float | None = None

    PARAMS = {"planar": ("x",), "noh": ("r_max",), "axis": ("band",), "sedov": ("r_factor",),
              "gresho": ("r_max",), "square": ("band",), "rings": ("link",), "plate": ()}

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind}
        if self.kind == "planar":
            d["x"] = None if self.x is None else list(self.x)
        else:
            for k in self.PARAMS[self.kind]:
                d[k] = getattr(self, k)
        return d

    @classmethod
    def from_dict(cls, data: Any, ctx: str) -> "Window2D":
        if not isinstance(data, Mapping):
            raise ConfigError(f"{ctx}: expected a mapping with key 'kind' ({', '.join(WINDOW_KINDS)}) or null, got {data!r}")
        kind = as_choice(data.get("kind"), _where(ctx, "kind"), WINDOW_KINDS)
        check_keys(data, ("kind",) + cls.PARAMS[kind], ctx)
        if kind == "planar":
            x = data.get("x")
            if x is None:
                return cls("planar")
            if not isinstance(x, (list, tuple)) or len(x) != 2:
                raise ConfigError(f"{ctx}.x: expected [a, b] or null, got {x!r}")
            a, b = as_float(x[0], f"{ctx}.x[0]"), as_float(x[1], f"{ctx}.x[1]")
            if not a < b:
                raise ConfigError(f"{ctx}.x: expected [a, b] with a < b, got {list(x)}")
            return cls("planar", x=(a, b))
        if not cls.PARAMS[kind]:
            return cls(kind)
        key = cls.PARAMS[kind][0]
        if data.get(key) is None:
            raise ConfigError(f"{ctx}.{key}: missing; a {kind} window needs {key}")
        value = as_float(data[key], f"{ctx}.{key}", minimum=0.0, exclusive=True)
        if kind == "rings" and value < 1.0:
            raise ConfigError(f"{ctx}.link: got {value:g}; allowed: a number >= 1 (initial spacings: "
                              "a shorter link joins no lattice neighbour)")
        return cls(kind, **{key: value})


# --------------------------------------------------------------------------------------------
# The case
# --------------------------------------------------------------------------------------------


def _check_state(case: "Case2D", i: int, r: Region2D) -> None:
    ctx = f"cases.{case.name}.regions[{i}]"
    names = [m.name for m in case.materials]
    if r.material not in names:
        raise ConfigError(f"{ctx}.material: got {r.material!r}; allowed: {', '.join(sorted(names))}")
    mat = case.material(r.material)
    if mat.eos == "barotropic" and r.P is not None:
        p = (r.rho - mat.param("rho0")) / mat.param("Ma") ** 2
        if not math.isclose(p, r.P, rel_tol=1e-12, abs_tol=1e-12):
            raise ConfigError(f"{ctx}.P: barotropic pressure follows from rho ({p:g}); got {r.P:g}")
    elif mat.eos != "barotropic" and r.P is None and r.e is None:
        raise ConfigError(f"{ctx}: give P or e for the {mat.eos} material {r.material!r}")
    if r.profile == "gresho" and (r.P is None or mat.eos != "ideal"):
        raise ConfigError(f"{ctx}.profile: a {r.profile} profile needs an ideal-gas region with P (its central pressure)")


@dataclass(frozen=True)
class Case2D(CaseQueries):
    """A 2D test problem as data (the module docstring gives the format).

    - ``regions``: rectangles, discs and annuli; a later region is cut out of every earlier one.
    - ``width``: the box's extent ``[0, width]`` in ``y`` (the y-period of extruded cases).
    - ``boundaries``: ``(left, right, bottom, top)``, each ``free``, ``periodic`` or ``wall``.
    - ``spacing``: the ``equal-spacing`` lattice spacing at ``refine = 1``; ``mass``: the
      ``equal-mass`` particle mass (per unit depth) at ``refine = 1``.
    - ``window``: how runs are scored (:class:`Window2D`), or ``None`` (no exact solution).
    - ``blip_interface``: initial ``x`` of the material interface the blip metric follows.
    - ``mach_material``, ``t_end_by_mach``: as in 1D (test1's ``mach_ratio``).
    - ``units``: ``dimensionless`` or ``cm-g-us``.

    :attr:`has_held`: whether any region is held (its runs then have an external force).
    """

    name: str
    materials: tuple[Material, ...]
    regions: tuple[Region2D, ...]
    t_end: float
    spacing: float
    mass: float
    width: float | None = None
    boundaries: tuple[str, str, str, str] = ("free", "free", "free", "free")
    window: Window2D | None = None
    blip_interface: float | None = None
    mach_material: str | None = None
    t_end_by_mach: tuple[tuple[float, float], ...] = ()
    units: str = "dimensionless"
    description: str = ""

    dimension = 2
    #: layouts a 2D run may use (the 1D ones plus the centroidal Voronoi layouts)
    LAYOUTS = LAYOUTS
    KEYS = ("dimension", "materials", "regions", "t_end", "spacing", "mass", "width", "boundaries",
            "window", "blip_interface", "mach_material", "t_end_by_mach", "units", "description")

    def __post_init__(self) -> None:
        ctx = f"cases.{self.name}"
        self._number_materials()
        if not self.regions:
            raise ConfigError(f"{ctx}.regions: a case needs at least one region")
        for i, r in enumerate(self.regions):
            _check_state(self, i, r)
        as_float(self.t_end, f"{ctx}.t_end", minimum=0.0, exclusive=True)
        as_float(self.spacing, f"{ctx}.spacing", minimum=0.0, exclusive=True)
        as_float(self.mass, f"{ctx}.mass", minimum=0.0, exclusive=True)
        as_choice(self.units, f"{ctx}.units", UNIT_SYSTEMS)
        if self.width is not None:
            as_float(self.width, f"{ctx}.width", minimum=0.0, exclusive=True)
        for side, kind in zip(SIDES, self.boundaries):
            as_choice(kind, f"{ctx}.boundaries.{side}", BOUNDARY_KINDS)
        try:
            box = self.box
        except ValueError as err:
            raise ConfigError(f"{ctx}.{err}") from None
        self._check_inside(box, ctx)
        if self.window is not None and self.window.kind == "plate":
            plates = [r for r in self.regions if r.profile == "plate"]
            if len(plates) != 1 or not any(r.held for r in self.regions):
                raise ConfigError(f"{ctx}.window: a plate window needs one region with profile: plate and a held "
                                  f"region (the clamp); got {len(plates)} plate regions, "
                                  f"{sum(r.held for r in self.regions)} held")
        if self.mach_material is not None:
            names = sorted(m.name for m in self.materials)
            if self.mach_material not in names:
                raise ConfigError(f"{ctx}.mach_material: got {self.mach_material!r}; allowed: {', '.join(names)}")
            if self.material(self.mach_material).eos != "barotropic":
                raise ConfigError(f"{ctx}.mach_material: {self.mach_material!r} is not barotropic; only a barotropic material has Ma")

    def _check_inside(self, box: Box, ctx: str) -> None:
        """With a width or a periodic axis, every region lies inside the box along that axis."""
        eps = 1e-12 * max(box.xmax - box.xmin, box.ymax - box.ymin)
        for i, r in enumerate(self.regions):
            xmin, xmax, ymin, ymax = r.bounds
            if (self.width is not None or box.periodic_y) and (ymin < box.ymin - eps or ymax > box.ymax + eps):
                raise ConfigError(f"{ctx}.regions[{i}]: y from {ymin:g} to {ymax:g} leaves the box's "
                                  f"[{box.ymin:g}, {box.ymax:g}] (width, periodic y)")

    # --- geometry ----------------------------------------------------------------------------

    @property
    def box(self) -> Box:
        """The regions' bounding box (``[0, width]`` in ``y`` with a width) and the boundaries."""
        b = np.array([r.bounds for r in self.regions])
        xmin, xmax = float(b[:, 0].min()), float(b[:, 1].max())
        ymin, ymax = (0.0, float(self.width)) if self.width is not None else (float(b[:, 2].min()), float(b[:, 3].max()))
        left, right, bottom, top = self.boundaries
        return Box(xmin, xmax, ymin, ymax, left=left, right=right, bottom=bottom, top=top)

    @property
    def has_held(self) -> bool:
        """Whether a region is held (docs/equations.md, held particles)."""
        return any(r.held for r in self.regions)

    @property
    def domain(self) -> tuple[float, float]:
        """The box's extent in ``x``."""
        box = self.box
        return (box.xmin, box.xmax)

    # --- queries (as pipeline.config.Case) -----------------------------------------------------

    # --- (de)serialisation -------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "dimension": 2,
            "materials": {m.name: m.to_dict() for m in self.materials},
            "regions": [r.to_dict() for r in self.regions],
            "t_end": self.t_end,
            "spacing": self.spacing,
            "mass": self.mass,
            "width": self.width,
            "boundaries": dict(zip(SIDES, self.boundaries)),
            "window": None if self.window is None else self.window.to_dict(),
            "blip_interface": self.blip_interface,
            "mach_material": self.mach_material,
            "t_end_by_mach": [list(p) for p in self.t_end_by_mach],
        }
        if self.units != "dimensionless":
            d["units"] = self.units
        if self.description:
            d["description"] = self.description
        return d

    @classmethod
    def from_dict(cls, name: str, data: Mapping[str, Any]) -> "Case2D":
        ctx = f"cases.{name}"
        check_keys(data, cls.KEYS, ctx)
        if data.get("dimension", 2) != 2 or isinstance(data.get("dimension"), bool):
            raise ConfigError(f"{ctx}.dimension: got {data.get('dimension')!r}; allowed: 2 for a 2D case")
        for k in ("materials", "regions", "t_end", "spacing", "mass"):
            if k not in data:
                raise ConfigError(f"{_where(ctx, k)}: missing; a case needs materials, regions, t_end, spacing, mass")
        mats, regions = data["materials"], data["regions"]
        if not isinstance(mats, Mapping) or not mats:
            raise ConfigError(f"{ctx}.materials: expected a non-empty mapping of material name to EOS parameters")
        if not isinstance(regions, (list, tuple)) or not regions:
            raise ConfigError(f"{ctx}.regions: expected a non-empty list of regions")
        width = _opt_float(data, "width", ctx, minimum=0.0, exclusive=True)
        tbm = data.get("t_end_by_mach") or []
        if not isinstance(tbm, (list, tuple)) or any(not isinstance(p, (list, tuple)) or len(p) != 2 for p in tbm):
            raise ConfigError(f"{ctx}.t_end_by_mach: expected a list of [mach_ratio, t_end] pairs, got {tbm!r}")
        window = data.get("window")
        materials = tuple(Material.from_dict(str(k), v) for k, v in mats.items())
        return cls(
            name=name,
            materials=materials,
            regions=tuple(Region2D.from_dict(r, f"{ctx}.regions[{i}]", width) for i, r in enumerate(regions)),
            t_end=as_float(data["t_end"], f"{ctx}.t_end", minimum=0.0, exclusive=True),
            spacing=as_float(data["spacing"], f"{ctx}.spacing", minimum=0.0, exclusive=True),
            mass=as_float(data["mass"], f"{ctx}.mass", minimum=0.0, exclusive=True),
            width=width,
            boundaries=_boundaries(data.get("boundaries"), f"{ctx}.boundaries"),
            window=None if window is None else Window2D.from_dict(window, f"{ctx}.window"),
            blip_interface=_opt_float(data, "blip_interface", ctx),
            mach_material=None if data.get("mach_material") is None else as_str(data["mach_material"], f"{ctx}.mach_material"),
            t_end_by_mach=tuple((as_float(a, f"{ctx}.t_end_by_mach"), as_float(b, f"{ctx}.t_end_by_mach", minimum=0.0, exclusive=True)) for a, b in tbm),
            units=as_choice(data.get("units", "dimensionless"), f"{ctx}.units", UNIT_SYSTEMS),
            description=str(data.get("description", "")),
        )


def _boundaries(data: Any, ctx: str) -> tuple[str, str, str, str]:
    """``{left, right, bottom, top}`` (each free, periodic or wall; missing sides are free)."""
    if data is None:
        return ("free", "free", "free", "free")
    check_keys(data, SIDES, ctx)
    return tuple(as_choice(data.get(s, "free"), f"{ctx}.{s}", BOUNDARY_KINDS) for s in SIDES)  # type: ignore[return-value]


def case_from_dict(name: str, data: Mapping[str, Any]) -> Case2D:
    """The 2D case ``name`` from its mapping (the solver registry's ``case_from_dict``)."""
    return Case2D.from_dict(name, data)
