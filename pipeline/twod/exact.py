"""Exact solutions of the 2D cases: the 1D solution in ``x``, Noh's closed form, the impact axis,
and the standard problems (Sedov-Taylor, Gresho-Chan, Saitoh-Makino's square).

Public API (the 2D entry of the solver registry points here):

- :func:`solve_case` ``(case, t)`` -> an object with ``.sample(coord)`` (``rho, v, P, e`` at
  positions ``x``; Noh: ``rho, vr, P, e`` at radii ``r``), ``.to_dataset(n=5601)`` (the Exact
  dataset of a 2D case, docs/datasets.md), ``.valid_until``, ``.coord`` (``"x"`` or ``"r"``)
- :func:`valid_until` ``(case)``: the time up to which the solution is exact in the window
- :func:`counterpart_1d` ``(case)``: the 1D case whose solution a planar or axis case uses
- :func:`release` ``(case)``: the impact's release time, speed and distance

Which solution a case has follows from its window (:class:`pipeline.twod.config.Window2D`):

``planar``
    Every region is a rectangle spanning the box in ``y``, so the flow stays one-dimensional:
    the exact solution is the 1D one (:func:`pipeline.exact.solve_case`) of the case's
    cross-section, with the same materials, states and window in ``x``.

``noh``
    Noh's implosion of a cold ideal gas (``gamma``, density ``rho0``, inflow speed
    ``u0 = -v_radial``) in two dimensions: a shock leaves the centre at ``D = (gamma - 1) u0 / 2``;
    behind it (``r < D t``) the gas is at rest with ``rho = rho0 ((gamma + 1)/(gamma - 1))^2``,
    ``e = u0^2 / 2``, ``P = (gamma - 1) rho e``; ahead of it (``r > D t``) the gas still falls
    in at ``-u0`` with ``rho = rho0 (1 + u0 t / r)`` (steady cylindrical convergence) and ``P``
    on the initial adiabat ``P0 (rho / rho0)^gamma``. For ``gamma = 5/3``, ``rho0 = u0 = 1``:
    ``D = 1/3``, ``rho 16``, ``P 16/3``, ``e 1/2`` inside, ``rho = 1 + t/r`` outside. The
    initial pressure enters only the pre-shock adiabat (the jump takes the gas as cold). The
    disc of radius ``R`` is finite: its free edge sends a rarefaction inwards at most at
    ``u0 + c`` (``c`` the largest pre-shock sound speed), so the closed form holds for
    ``r <= R - (u0 + c) t``; ``valid_until`` is the time that radius falls to the window's
    ``r_max`` (``0.649`` for noh-2d: ``R - r_max = 0.65``, ``c`` about 1.3e-3).

``axis``
    The 1D solution along ``y = 0`` (the cross-section of the rectangles crossing the band
    ``|y| <= band``) holds on the band until a wave from the nearest region edge off the axis,
    at ``|y| = y_e``, arrives. Between two events of the 1D solution (``t_k``, ``t_{k+1}``) its
    states are fixed and no signal is faster than ``s_k = max(c + |v|)`` over them (uniform
    states and the states bounding each rarefaction, within which ``c`` and ``v`` are
    monotone). A release wave leaving the edge at ``t = 0`` has covered at most
    ``sum_k s_k (t_{k+1} - t_k)`` by then, and the release time is when that sum reaches
    ``y_e - band``. For impact-2d (``y_e = 0.6``, the projectile's corners; ``band = 0.05``):
    ``s = 1.6952`` (the light layer at rest, ``sqrt(K1 / rho0) = sqrt(2 / 0.696)``) until the
    shock enters the light layer at ``t_1 = 0.19656``, then ``s = 3.0162`` (the shocked light
    layer), so the release time is ``t_1 + (0.55 - 1.6952 t_1) / 3.0162 = 0.2684`` us, before
    ``t_end = 0.3``. One speed for the whole run (the largest over every state up to t_end,
    3.0162) would give the shorter, more conservative ``0.55 / 3.0162 = 0.1824``. Both are
    bounds, not estimates: the release waves from the corners travel through aluminium, slower
    than the light layer's signals that set ``s``.

``rings``
    No closed form: :class:`RingsExact` holds the bodies' initial state (mass, centre,
    centre-of-mass velocity), which the bounce and fragment scores compare with.
``plate``
    :class:`PlateExact`: the oscillating plate's tip, ``A sin(omega t)`` of thin-plate theory
    (:mod:`pipeline.twod.plate`); its coordinate is the time.

``sedov``, ``gresho``, ``square``
    :class:`SedovExact` (the similarity solution of :mod:`pipeline.twod.sedov` for the energy the
    hot last region holds above the ambient first one), :class:`GreshoExact` (the steady vortex of
    :mod:`pipeline.twod.vortex`), :class:`SquareExact` (the initial state advected in the
    periodic box); docs/equations.md, 2D exact solutions.
"""

from __future__ import annotations

import functools
import json
import math
from typing import Any, Callable

import numpy as np
from scipy.optimize import brentq

from .. import exact as exact_1d
from ..config import Case, ConfigError, Region, material_table
from ..sph import eos as _eos
from .config import Case2D, Region2D

#: relative tolerance for "a region spans the box" and "an edge lies outside the band"
_GEOM_TOL = 1e-12

#: UDUNITS-2 units of each quantity in each unit system (docs/datasets.md, conventions)
UNITS = {
    "dimensionless": {"x": "1", "t": "1", "rho": "1", "v": "1", "P": "1", "e": "1"},
    "cm-g-us": {"x": "cm", "t": "us", "rho": "g cm-3", "v": "cm us-1", "P": "Mbar", "e": "Mbar cm3 g-1"},
}


def _error(case: Case2D, what: str) -> ConfigError:
    return exact_1d.ExactError(f"case {case.name!r}: {what}")


# --------------------------------------------------------------------------------------------
# The 1D counterpart (planar cases, the impact's axis)
# --------------------------------------------------------------------------------------------


def cross_section(case: Case2D, y: float) -> list[tuple[float, float, Region2D]]:
    """The regions met along the line ``y`` as ``(x0, x1, region)`` from left to right (a later
    region covering an earlier one wins); only rectangles may cross the line."""
    crossing = []
    for i, r in enumerate(case.regions):
        _, _, ymin, ymax = r.bounds
        if not ymin <= y < ymax:
            continue
        if r.shape != "rect":
            raise _error(case, f"regions[{i}] is a {r.shape} crossing y = {y:g}; a 1D exact solution needs rectangles there")
        crossing.append(r)
    if not crossing:
        raise _error(case, f"no region crosses y = {y:g}")
    cuts = sorted({v for r in crossing for v in (r.x0, r.x1)})
    pieces: list[tuple[float, float, Region2D]] = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        mid = 0.5 * (a + b)
        owner = [r for r in crossing if r.x0 <= mid < r.x1]
        if not owner:
            raise _error(case, f"a gap in x [{a:g}, {b:g}] along y = {y:g}; a 1D exact solution needs contiguous regions")
        if pieces and pieces[-1][2] is owner[-1]:
            pieces[-1] = (pieces[-1][0], b, owner[-1])
        else:
            pieces.append((a, b, owner[-1]))
    return pieces


def _check_band(case: Case2D) -> None:
    """Every region edge lies outside the band ``|y| <= band`` (the band sees a 1D flow)."""
    band = case.window.band
    tol = _GEOM_TOL * max(1.0, band)
    for i, r in enumerate(case.regions):
        _, _, ymin, ymax = r.bounds
        if r.shape != "rect" and abs(r.cy) - r.r < band - tol:
            raise _error(case, f"regions[{i}] (a {r.shape}) reaches into the axis band |y| <= {band:g}")
        for edge in (ymin, ymax):
            if abs(edge) < band - tol:
                raise _error(case, f"regions[{i}] has an edge at y = {edge:g} inside the axis band |y| <= {band:g}")


def _check_planar(case: Case2D) -> None:
    box = case.box
    tol = _GEOM_TOL * (box.ymax - box.ymin)
    for i, r in enumerate(case.regions):
        spans = r.shape == "rect" and abs(r.y0 - box.ymin) <= tol and abs(r.y1 - box.ymax) <= tol
        if not spans:
            raise _error(case, f"regions[{i}] does not span the box in y; a planar window needs every region to")
        if r.vy != 0.0:
            raise _error(case, f"regions[{i}] has vy = {r.vy:g}; a planar window needs vy = 0")


@functools.lru_cache(maxsize=64)
def counterpart_1d(case: Case2D) -> Case:
    """The 1D case of a planar case's cross-section, or of the axis ``y = 0`` (module docstring)."""
    kind = None if case.window is None else case.window.kind
    if kind == "planar":
        _check_planar(case)
        box = case.box
        line = 0.5 * (box.ymin + box.ymax)
    elif kind == "axis":
        _check_band(case)
        line = 0.0
    else:
        raise _error(case, f"a {kind or 'missing'} window has no 1D counterpart; allowed: planar, axis")
    regions = tuple(Region(x0=a, x1=b, material=r.material, rho=r.rho, v=r.vx, P=r.P, e=r.e)
                    for a, b, r in cross_section(case, line))
    try:
        return Case(name=case.name, materials=case.materials, regions=regions, t_end=case.t_end,
                    spacing=case.spacing, mass=case.mass / case.spacing,
                    window=case.window.x if kind == "planar" else None,
                    blip_interface=case.blip_interface)
    except ConfigError as err:
        raise _error(case, f"its 1D counterpart is invalid: {err}") from None


# --------------------------------------------------------------------------------------------
# The impact's release time
# --------------------------------------------------------------------------------------------


def _max_signal_speed(states, case: Case) -> float:
    """``max(c + |v|)`` over state dicts (``material`` name, ``rho``, ``v``, ``e``)."""
    kinds, par = material_table(case.materials)
    best = 0.0
    for st in states:
        if st is None:
            continue
        k = case.material_index(st["material"])
        c2 = float(_eos.sound_speed2(kinds[k], par[k], st["rho"], st["e"]))
        best = max(best, math.sqrt(max(c2, 0.0)) + abs(st["v"]))
    return best


def _states_at(case: Case, t: float) -> list[dict[str, Any]]:
    """Every state of the 1D solution at ``t``: those beside each wave, and (for a region no
    wave touches yet) the state at each initial region's centre."""
    sol = exact_1d.solve_case(case, t)
    states = [s for w in sol.waves for s in (w.get("left"), w.get("right"))]
    q = sol.sample(np.array([0.5 * (r.x0 + r.x1) for r in case.regions]))
    names = [m.name for m in case.materials]
    states += [{"material": names[int(q["material"][i])], "rho": float(q["rho"][i]), "v": float(q["v"][i]),
                "e": float(q["e"][i])} for i in range(len(case.regions)) if q["material"][i] >= 0]
    return states


@functools.lru_cache(maxsize=64)
def release(case: Case2D) -> dict[str, float]:
    """``time``, ``speed``, ``distance``, ``edge`` of the release wave reaching the axis band.

    ``edge`` is the nearest ``|y|`` of a region edge off the axis and ``distance = edge - band``.
    Between two events of the 1D axis solution its states are fixed, and no signal is faster
    than ``s_k = max(c + |v|)`` over them; ``time`` is when ``sum_k s_k (t_{k+1} - t_k)`` first
    reaches ``distance`` (module docstring), ``speed`` the ``s_k`` of that interval.
    """
    one = counterpart_1d(case)
    band = case.window.band
    edges = []
    for r in case.regions:
        _, _, ymin, ymax = r.bounds
        edges += [abs(ymin), abs(ymax)] if r.shape == "rect" else [abs(r.cy) - r.r]
    edge = min(e for e in edges if e >= band * (1.0 - _GEOM_TOL))
    distance = edge - band
    vu = exact_1d.valid_until(one)
    times = sorted({0.0} | {float(e["time"]) for e in exact_1d.events(one) if e["kind"] != "unsolved"})
    times = [t for t in times if t <= vu]
    covered, speed, time = 0.0, 0.0, math.inf
    for k, tk in enumerate(times):
        speed = _max_signal_speed(_states_at(one, tk), one)
        t_next = times[k + 1] if k + 1 < len(times) else math.inf
        if speed > 0.0 and covered + speed * (t_next - tk) >= distance:
            time = tk + (distance - covered) / speed
            break
        covered += speed * (t_next - tk)
    return {"time": time, "speed": speed, "distance": distance, "edge": edge}


# --------------------------------------------------------------------------------------------
# The solutions
# --------------------------------------------------------------------------------------------


def _finish(ds, case: Case2D, t: float, valid: float, coord: str):
    """The attributes and units every 2D Exact dataset carries."""
    units = UNITS[case.units]
    for name in ds.variables:
        if name in ("x", "r", "tip_displacement"):
            ds[name].attrs["units"] = units["x"]
        elif name == "t":
            ds[name].attrs["units"] = units["t"]
        elif name in ("rho", "P", "e"):
            ds[name].attrs["units"] = units[name]
        elif name in ("v", "vr", "vphi"):
            ds[name].attrs["units"] = units["v"]
        else:
            ds[name].attrs["units"] = "1"
    ds.attrs.update({
        "Conventions": "CF-1.10",
        "case": case.name,
        "t": float(t),
        "dimension": 2,
        "coordinate": coord,
        "valid_until": float(valid),
        "window": json.dumps(case.window.to_dict()),
        "case_def": json.dumps(case.to_dict(), sort_keys=True),
        "units_system": case.units,
    })
    return ds


class PlanarExact:
    """A planar case's exact solution: the 1D solution of its cross-section, sampled in ``x``."""

    coord = "x"

    def __init__(self, case: Case2D, t: float) -> None:
        self.case, self.t = case, float(t)
        self.case_1d = counterpart_1d(case)
        self.solution_1d = exact_1d.solve_case(self.case_1d, self.t)

    @property
    def valid_until(self) -> float:
        return exact_1d.valid_until(self.case_1d)

    @property
    def domain(self) -> tuple[float, float]:
        return self.solution_1d.domain

    @property
    def waves(self) -> list[dict[str, Any]]:
        return self.solution_1d.waves

    def interface_position(self, x0: float) -> float:
        return self.solution_1d.interface_position(x0)

    def sample(self, x) -> dict[str, np.ndarray]:
        """``rho, v, P, e`` (and ``material``) at positions ``x`` (any ``y``)."""
        return self.solution_1d.sample(x)

    def to_dataset(self, n: int = 5601):
        """The 1D profile in ``x`` the metrics use, with ``valid_until`` (docs/datasets.md)."""
        ds = self.solution_1d.to_dataset(n)
        return _finish(ds, self.case, self.t, self.valid_until, "x")


class AxisExact(PlanarExact):
    """The impact's exact solution on the axis band: the 1D solution along ``y = 0``, exact
    until :func:`release` ``(case)["time"]`` (and the 1D solution's own ``valid_until``)."""

    @property
    def valid_until(self) -> float:
        return min(release(self.case)["time"], exact_1d.valid_until(self.case_1d))

    def to_dataset(self, n: int = 5601):
        ds = super().to_dataset(n)
        rel = release(self.case)
        ds.attrs.update({"release_time": rel["time"], "release_speed": rel["speed"],
                         "release_distance": rel["distance"], "release_edge": rel["edge"],
                         "band": self.case.window.band,
                         "description": "exact solution on the axis band |y| <= band: the 1D solution "
                                        "along y = 0 until the release wave arrives (docs/equations.md)"})
        return ds


class NohExact:
    """Noh's closed form (module docstring) at time ``t``, sampled at radii ``r`` from the
    centre of the case's disc."""

    coord = "r"

    def __init__(self, case: Case2D, t: float) -> None:
        self.case, self.t = case, float(t)
        p = noh_parameters(case)
        self.gamma, self.rho0, self.u0, self.p0 = p["gamma"], p["rho0"], p["u0"], p["P0"]
        self.radius, self.centre = p["R"], (p["cx"], p["cy"])
        self.material = p["material"]

    @property
    def shock_speed(self) -> float:
        return 0.5 * (self.gamma - 1.0) * self.u0

    @property
    def shock_radius(self) -> float:
        return self.shock_speed * self.t

    @property
    def valid_until(self) -> float:
        return noh_valid_until(self.case)

    @property
    def domain(self) -> tuple[float, float]:
        """The radii the Exact dataset covers: ``[0, exact_radius(t)]`` (at least the window)."""
        return (0.0, max(self.exact_radius(self.t), self.case.window.r_max))

    def exact_radius(self, t: float) -> float:
        """Radius within which the closed form holds for the finite disc at ``t``."""
        return self.radius - (self.u0 + _noh_c_max(self.case, t)) * t

    def sample(self, r) -> dict[str, np.ndarray]:
        """``rho, vr, P, e`` at radii ``r >= 0``."""
        r = np.asarray(r, dtype=np.float64)
        g, rho0, u0, t = self.gamma, self.rho0, self.u0, self.t
        inside = r < self.shock_radius
        rho_post = rho0 * ((g + 1.0) / (g - 1.0)) ** 2
        safe = np.where(r > 0.0, r, 1.0)
        rho = np.where(inside, rho_post, np.where(r > 0.0, rho0 * (1.0 + u0 * t / safe), rho0))
        p_pre = self.p0 * (rho / rho0) ** g
        e_post = 0.5 * u0 * u0
        e = np.where(inside, e_post, p_pre / ((g - 1.0) * rho))
        return {"rho": rho, "vr": np.where(inside, 0.0, -u0), "P": (g - 1.0) * rho * e, "e": e}

    @property
    def waves(self) -> list[dict[str, Any]]:
        rs = self.shock_radius
        q = self.sample(np.array([0.0, rs * (1.0 + 1e-12) + 1e-300]))
        st = [{"material": self.material, "rho": float(q["rho"][i]), "v": float(q["vr"][i]),
               "P": float(q["P"][i]), "e": float(q["e"][i])} for i in (0, 1)]
        return [{"kind": "shock", "family": "right", "position": rs, "speed": self.shock_speed,
                 "left": st[0], "right": st[1], "coordinate": "r"}]

    def to_dataset(self, n: int = 5601):
        """The radial profile on ``[0, exact_radius(t)]`` (docs/datasets.md)."""
        import xarray as xr

        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise exact_1d.ExactError(f"n: got {n!r}; allowed: an integer >= 2")
        r_end = self.domain[1]
        r = np.linspace(0.0, r_end, int(n))
        q = self.sample(r)
        names = {"rho": "exact density", "vr": "exact radial velocity", "P": "exact pressure",
                 "e": "exact specific internal energy"}
        ds = xr.Dataset({k: ("r", q[k], {"long_name": names[k]}) for k in names},
                        coords={"r": ("r", r, {"long_name": "distance from the disc's centre"})})
        ds.attrs.update({"waves": json.dumps(self.waves, allow_nan=False), "domain": [0.0, float(r_end)],
                         "centre": list(self.centre), "shock_radius": self.shock_radius,
                         "materials": json.dumps([m.name for m in self.case.materials]),
                         "description": "Noh's closed form in 2D (docs/equations.md)"})
        return _finish(ds, self.case, self.t, self.valid_until, "r")


@functools.lru_cache(maxsize=64)
def noh_parameters(case: Case2D) -> dict[str, Any]:
    """``gamma, rho0, u0, P0, R, cx, cy, material`` of a Noh case (one disc of ideal gas at
    rest but for ``v_radial < 0``); a one-line error otherwise."""
    if len(case.regions) != 1 or case.regions[0].shape != "disc":
        raise _error(case, "a noh window needs exactly one region, a disc")
    d = case.regions[0]
    mat = case.material(d.material)
    if mat.eos != "ideal":
        raise _error(case, f"a noh window needs an ideal-gas disc; {d.material!r} is {mat.eos}")
    if not (d.v_radial < 0.0 and d.vx == 0.0 and d.vy == 0.0):
        raise _error(case, "a noh window needs v_radial < 0 and vx = vy = 0")
    if not case.window.r_max < d.r:
        raise _error(case, f"window.r_max = {case.window.r_max:g} must be below the disc's radius {d.r:g}")
    g = mat.param("gamma")
    p0 = d.P if d.P is not None else (g - 1.0) * d.rho * (d.e or 0.0)
    return {"gamma": g, "rho0": d.rho, "u0": -d.v_radial, "P0": p0, "R": d.r, "cx": d.cx, "cy": d.cy,
            "material": d.material}


def _noh_c_max(case: Case2D, t: float) -> float:
    """The largest pre-shock sound speed on ``r >= r_max`` at ``t``: ``c^2 = gamma P / rho`` on
    the adiabat, largest at ``r_max`` where ``rho = rho0 (1 + u0 t / r_max)``."""
    p = noh_parameters(case)
    rho = p["rho0"] * (1.0 + p["u0"] * t / case.window.r_max)
    pressure = p["P0"] * (rho / p["rho0"]) ** p["gamma"]
    return math.sqrt(p["gamma"] * pressure / rho)


@functools.lru_cache(maxsize=64)
def noh_valid_until(case: Case2D) -> float:
    """The ``T`` with ``R - (u0 + c_max(T)) T = r_max``: the free edge's rarefaction reaches
    the window (module docstring)."""
    p = noh_parameters(case)
    gap = p["R"] - case.window.r_max

    def f(t: float) -> float:
        return gap - (p["u0"] + _noh_c_max(case, t)) * t

    return float(brentq(f, 0.0, gap / p["u0"], xtol=1e-15, rtol=1e-14))


# --------------------------------------------------------------------------------------------
# The standard problems: Sedov's blast, Gresho's vortex, Saitoh and Makino's square
# --------------------------------------------------------------------------------------------


def _radial_dataset(sol, names: dict[str, str], n: int, attrs: dict[str, Any], what: str):
    """The Exact dataset of a radial solution on ``n`` radii over ``sol.domain``."""
    import xarray as xr

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise exact_1d.ExactError(f"n: got {n!r}; allowed: an integer >= 2")
    r = np.linspace(sol.domain[0], sol.domain[1], int(n))
    q = sol.sample(r)
    ds = xr.Dataset({k: ("r", np.asarray(q[k], dtype=float), {"long_name": names[k]}) for k in names},
                    coords={"r": ("r", r, {"long_name": "distance from the centre"})})
    ds.attrs.update({"domain": [float(sol.domain[0]), float(sol.domain[1])], "centre": list(sol.centre),
                     "waves": json.dumps(sol.waves, allow_nan=False),
                     "materials": json.dumps([m.name for m in sol.case.materials]),
                     "description": what, **attrs})
    return _finish(ds, sol.case, sol.t, sol.valid_until, "r")


def _box_half(case: Case2D, centre: tuple[float, float]) -> float:
    """The distance from ``centre`` to the nearest side of the box."""
    b = case.box
    return min(centre[0] - b.xmin, b.xmax - centre[0], centre[1] - b.ymin, b.ymax - centre[1])


@functools.lru_cache(maxsize=64)
def sedov_parameters(case: Case2D) -> dict[str, Any]:
    """``gamma, rho0, P0, E, centre`` of a Sedov case: the first region the ambient gas, the
    last one (a rectangle or disc of the same ideal gas and density, at rest) the hot one;
    ``E = rho (e_hot - e_ambient) area`` (what the particles hold, the layouts' masses sum to
    ``rho area`` on a rectangle)."""
    if len(case.regions) < 2:
        raise _error(case, "a sedov window needs two regions: the ambient gas first, the hot one last")
    amb, hot = case.regions[0], case.regions[-1]
    mat = case.material(amb.material)
    if mat.eos != "ideal" or hot.material != amb.material:
        raise _error(case, "a sedov window needs one ideal gas in the ambient and the hot region")
    if hot.rho != amb.rho or any(v != 0.0 for v in (amb.vx, amb.vy, hot.vx, hot.vy, amb.v_radial, hot.v_radial)):
        raise _error(case, "a sedov window needs the hot region at the ambient density, everything at rest")
    g = mat.param("gamma")

    def energy(r):
        return r.e if r.e is not None else r.P / ((g - 1.0) * r.rho)

    e_amb = energy(amb)
    E = (energy(hot) - e_amb) * hot.rho * hot.area
    if not E > 0.0:
        raise _error(case, "a sedov window needs the last region hotter than the first")
    return {"gamma": g, "rho0": amb.rho, "P0": (g - 1.0) * amb.rho * e_amb, "E": E, "centre": hot.centre,
            "material": amb.material}


class SedovExact:
    """The cylindrical Sedov-Taylor blast of the case's deposited energy
    (:mod:`pipeline.twod.sedov`), sampled at radii ``r`` from the hot region's centre; outside
    the shock the ambient gas. Exact (as a point blast) until ``r_factor R(t)`` reaches the
    nearest side of the box."""

    coord = "r"

    def __init__(self, case: Case2D, t: float) -> None:
        from .sedov import SedovBlast

        self.case, self.t = case, float(t)
        p = sedov_parameters(case)
        self.centre, self.p0, self.material = p["centre"], p["P0"], p["material"]
        self.blast = SedovBlast(p["gamma"], p["rho0"], p["E"], self.t, j=2)

    @property
    def shock_radius(self) -> float:
        return self.blast.shock_radius

    @property
    def valid_until(self) -> float:
        reach = _box_half(self.case, self.centre) / self.case.window.r_factor
        b = self.blast
        return math.sqrt(reach ** 4 * b.alpha * b.rho0 / b.energy)

    @property
    def domain(self) -> tuple[float, float]:
        return (0.0, max(self.case.window.r_factor * self.shock_radius, 1e-12))

    def sample(self, r) -> dict[str, np.ndarray]:
        return self.blast.sample(r, p_ambient=self.p0)

    @property
    def waves(self) -> list[dict[str, Any]]:
        post = self.blast.post_shock() if self.t > 0 else {"rho": math.nan, "v": math.nan, "P": math.nan}
        g = self.blast.gamma
        left = {"material": self.material, **post, "e": post["P"] / ((g - 1.0) * post["rho"])}
        right = {"material": self.material, "rho": self.blast.rho0, "v": 0.0, "P": self.p0,
                 "e": self.p0 / ((g - 1.0) * self.blast.rho0)}
        return [{"kind": "shock", "family": "right", "position": self.shock_radius,
                 "speed": self.blast.shock_speed if self.t > 0 else 0.0, "left": left, "right": right,
                 "coordinate": "r"}] if self.t > 0 else []

    def to_dataset(self, n: int = 5601):
        names = {"rho": "exact density", "vr": "exact radial velocity", "P": "exact pressure",
                 "e": "exact specific internal energy"}
        attrs = {"shock_radius": self.shock_radius, "energy": self.blast.energy, "alpha": self.blast.alpha}
        return _radial_dataset(self, names, n, attrs, "Sedov-Taylor similarity solution, cylindrical (docs/equations.md)")


class GreshoExact:
    """The Gresho-Chan vortex (:mod:`pipeline.twod.vortex`): steady, so at every ``t`` the
    initial profile about the profiled region's centre."""

    coord = "r"
    valid_until = math.inf

    def __init__(self, case: Case2D, t: float) -> None:
        self.case, self.t = case, float(t)
        regs = [r for r in case.regions if r.profile == "gresho"]
        if len(regs) != 1 or len(case.regions) != 1:
            raise _error(case, "a gresho window needs exactly one region, with profile: gresho")
        self.region = regs[0]
        if self.region.vx != 0.0 or self.region.vy != 0.0:
            raise _error(case, "a gresho window needs the vortex at rest (vx = vy = 0)")
        self.centre = self.region.centre
        self.gamma = case.material(self.region.material).param("gamma")
        self.waves: list[dict[str, Any]] = []

    @property
    def domain(self) -> tuple[float, float]:
        return (0.0, float(self.case.window.r_max))

    def sample(self, r) -> dict[str, np.ndarray]:
        """``rho, vphi, P, e`` at radii ``r``."""
        from .vortex import gresho

        r = np.asarray(r, dtype=np.float64)
        vphi, dp = gresho(r)
        rho = np.full(r.shape, self.region.rho)
        P = self.region.P + rho * dp
        return {"rho": rho, "vphi": vphi, "P": P, "e": P / ((self.gamma - 1.0) * rho)}

    def to_dataset(self, n: int = 5601):
        names = {"rho": "exact density", "vphi": "exact azimuthal velocity", "P": "exact pressure",
                 "e": "exact specific internal energy"}
        return _radial_dataset(self, names, n, {}, "Gresho-Chan vortex, steady (docs/equations.md)")


class SquareExact:
    """Saitoh and Makino's square: the initial state (the dense last rectangle in the ambient
    first one, one pressure) advected with the regions' common velocity in the periodic box."""

    coord = "x"
    valid_until = math.inf

    def __init__(self, case: Case2D, t: float) -> None:
        self.case, self.t = case, float(t)
        if len(case.regions) != 2 or any(r.shape != "rect" for r in case.regions):
            raise _error(case, "a square window needs two rectangles: the ambient box, then the square")
        self.ambient, self.square = case.regions
        b = case.box
        if not (b.periodic_x and b.periodic_y):
            raise _error(case, "a square window needs a box periodic in x and y")
        p = [r.P if r.P is not None else None for r in case.regions]
        if p[0] is None or p[0] != p[1] or (self.ambient.vx, self.ambient.vy) != (self.square.vx, self.square.vy):
            raise _error(case, "a square window needs one pressure P and one velocity in both regions")
        self.pressure = float(p[0])
        self.velocity = (self.ambient.vx, self.ambient.vy)
        self.gamma = case.material(self.ambient.material).param("gamma")
        self.material = self.ambient.material
        self.waves: list[dict[str, Any]] = []

    @property
    def centre(self) -> tuple[float, float]:
        """The square's centre at ``t`` (wrapped into the box)."""
        b, (cx, cy) = self.case.box, self.square.centre
        x = b.xmin + (cx + self.velocity[0] * self.t - b.xmin) % (b.xmax - b.xmin)
        y = b.ymin + (cy + self.velocity[1] * self.t - b.ymin) % (b.ymax - b.ymin)
        return (x, y)

    @property
    def half(self) -> tuple[float, float]:
        s = self.square
        return (0.5 * (s.x1 - s.x0), 0.5 * (s.y1 - s.y0))

    @property
    def domain(self) -> tuple[float, float]:
        return (self.case.box.xmin, self.case.box.xmax)

    def offsets(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """``(dx, dy)`` of points from the square's centre, nearest periodic image."""
        b, (cx, cy) = self.case.box, self.centre
        lx, ly = b.xmax - b.xmin, b.ymax - b.ymin
        dx = np.asarray(x, float) - cx
        dy = np.asarray(y, float) - cy
        return dx - lx * np.round(dx / lx), dy - ly * np.round(dy / ly)

    def inside(self, x, y) -> np.ndarray:
        dx, dy = self.offsets(x, y)
        hx, hy = self.half
        return (np.abs(dx) < hx) & (np.abs(dy) < hy)

    def edge_distance(self, x, y) -> np.ndarray:
        """Distance of each point from the square's boundary (nearest image)."""
        dx, dy = self.offsets(x, y)
        hx, hy = self.half
        ox, oy = np.abs(dx) - hx, np.abs(dy) - hy
        outside = np.hypot(np.maximum(ox, 0.0), np.maximum(oy, 0.0))
        return np.where((ox < 0.0) & (oy < 0.0), np.minimum(-ox, -oy), outside)

    def sample_xy(self, x, y) -> dict[str, np.ndarray]:
        """``rho, vx, vy, P, e`` at the points ``(x, y)``."""
        rho = np.where(self.inside(x, y), self.square.rho, self.ambient.rho)
        P = np.full(rho.shape, self.pressure)
        return {"rho": rho, "vx": np.full(rho.shape, self.velocity[0]), "vy": np.full(rho.shape, self.velocity[1]),
                "P": P, "e": P / ((self.gamma - 1.0) * rho)}

    def sample(self, x) -> dict[str, np.ndarray]:
        """The profile along the line through the square's centre parallel to ``x``; ``v`` is ``vx``."""
        x = np.asarray(x, dtype=np.float64)
        q = self.sample_xy(x, np.full(x.shape, self.centre[1]))
        return {"rho": q["rho"], "v": q["vx"], "P": q["P"], "e": q["e"]}

    def to_dataset(self, n: int = 5601):
        import xarray as xr

        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise exact_1d.ExactError(f"n: got {n!r}; allowed: an integer >= 2")
        x = np.linspace(*self.domain, int(n))
        q = self.sample(x)
        names = {"rho": "exact density", "v": "exact velocity x", "P": "exact pressure",
                 "e": "exact specific internal energy"}
        ds = xr.Dataset({k: ("x", q[k], {"long_name": names[k]}) for k in names},
                        coords={"x": ("x", x, {"long_name": "position along the square's centre line"})})
        ds.attrs.update({"domain": list(self.domain), "centre": list(self.centre), "half": list(self.half),
                         "waves": "[]", "materials": json.dumps([m.name for m in self.case.materials]),
                         "description": "Saitoh-Makino square: the initial state advected, along y = centre "
                                        "(docs/equations.md)"})
        return _finish(ds, self.case, self.t, self.valid_until, "x")


class RingsExact:
    """The reference of a ``rings`` window: no closed form, only what the scores compare with,
    the bodies' initial state. Each region is one body (the rings are annuli of one material,
    each in a uniform state): its mass per unit depth ``rho A``, its centre and its
    centre-of-mass velocity ``(vx, vy)`` (``v_radial`` averages to zero over an annulus or a
    disc about its centre)."""

    coord = "x"
    valid_until = math.inf

    def __init__(self, case: Case2D, t: float) -> None:
        self.case, self.t = case, float(t)
        if len(case.regions) < 2:
            raise _error(case, "a rings window needs two or more regions (the colliding bodies)")
        for i, r in enumerate(case.regions):
            for later in case.regions[i + 1:]:
                if _overlap(r, later):
                    raise _error(case, f"a rings window needs bodies apart; regions[{i}] overlaps a later one")
        self.bodies = case.regions
        self.mass = np.array([r.rho * r.area for r in case.regions])
        self.centres = np.array([r.centre for r in case.regions])
        self.velocity = np.array([(r.vx, r.vy) for r in case.regions])
        self.waves: list[dict[str, Any]] = []

    @property
    def domain(self) -> tuple[float, float]:
        return (self.case.box.xmin, self.case.box.xmax)

    def body_of(self, x, y) -> np.ndarray:
        """The index of the body holding each initial position (a later one where they meet;
        -1 outside every body)."""
        owner = np.full(np.shape(x), -1, dtype=np.int64)
        for k, r in enumerate(self.bodies):
            owner[r.contains(np.asarray(x, float), np.asarray(y, float))] = k
        return owner

    def sample(self, x) -> dict[str, np.ndarray]:
        raise exact_1d.ExactError(f"case {self.case.name!r}: the rings have no closed-form solution "
                                  "(scored by their bounce and fragments, docs/equations.md)")

    def to_dataset(self, n: int = 5601):
        self.sample(None)



class PlateExact:
    """Thin-plate theory of the oscillating plate (:mod:`pipeline.twod.plate`): the tip's
    displacement ``A sin(omega t)``, ``A = v_tip / omega``, of the region with ``profile:
    plate`` (length ``x1 - x0`` from its clamped end, thickness ``y1 - y0``, ``rho0`` its
    density); ``E`` and ``nu`` from the EOS's bulk modulus at ``rho`` (barotropic ``rho0 /
    Ma^2``, polynomial ``K1``) and the material's shear modulus ``G``."""

    coord = "t"
    valid_until = math.inf

    def __init__(self, case: Case2D, t: float) -> None:
        from . import plate

        self.case, self.t = case, float(t)
        regs = [r for r in case.regions if r.profile == "plate"]
        if len(regs) != 1:
            raise _error(case, "a plate window needs exactly one region with profile: plate")
        r = self.region = regs[0]
        mat = case.material(r.material)
        if mat.eos == "barotropic":
            K = mat.param("rho0") / mat.param("Ma") ** 2
        elif mat.eos == "polynomial":
            K = mat.param("K1")
        else:
            raise _error(case, f"a plate window needs a barotropic or polynomial EOS (a bulk modulus); got {mat.eos}")
        G = dict(mat.strength).get("G") if mat.has_strength else None
        if G is None or not G > 0.0:
            raise _error(case, f"a plate window needs a material with a shear modulus G > 0; {r.material!r} has none")
        self.K, self.G = float(K), float(G)
        self.E, self.nu = plate.elastic_constants(self.K, self.G)
        self.length, self.thickness, self.rho0 = r.x1 - r.x0, r.y1 - r.y0, r.rho
        self.omega = plate.omega(self.length, self.thickness, self.rho0, self.E, self.nu)
        self.period = 2.0 * math.pi / self.omega
        self.tip_speed = float(r.vy)
        self.amplitude = self.tip_speed / self.omega
        self.tip = (float(r.x1), 0.5 * (r.y0 + r.y1))
        self.waves: list[dict[str, Any]] = []

    @property
    def domain(self) -> tuple[float, float]:
        return (0.0, max(self.t, self.period))

    def displacement(self, t) -> np.ndarray:
        """The tip's displacement ``A sin(omega t)``."""
        return self.amplitude * np.sin(self.omega * np.asarray(t, dtype=np.float64))

    def series(self, ds) -> tuple[int, np.ndarray, np.ndarray]:
        """``(particle, t, d)``: the tip of a Run dataset of the case and its displacement
        (:func:`pipeline.twod.plate.tip_series`)."""
        from .plate import tip_series

        return tip_series(ds, self.tip)

    def sample(self, t) -> dict[str, np.ndarray]:
        """``tip_displacement`` at times ``t``."""
        return {"tip_displacement": self.displacement(t)}

    def to_dataset(self, n: int = 5601):
        import xarray as xr

        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise exact_1d.ExactError(f"n: got {n!r}; allowed: an integer >= 2")
        t = np.linspace(*self.domain, int(n))
        ds = xr.Dataset({"tip_displacement": ("t", self.displacement(t), {"long_name": "tip displacement y, thin-plate theory"})},
                        coords={"t": ("t", t, {"long_name": "time"})})
        ds.attrs.update({"domain": list(self.domain), "period": self.period, "omega": self.omega,
                         "amplitude": self.amplitude, "E": self.E, "nu": self.nu, "waves": "[]",
                         "materials": json.dumps([m.name for m in self.case.materials]),
                         "description": "Oscillating plate: first mode, thin-plate theory in plane strain "
                                        "(docs/equations.md)"})
        return _finish(ds, self.case, self.t, self.valid_until, "t")


# --------------------------------------------------------------------------------------------
# Entry points
# --------------------------------------------------------------------------------------------


def _overlap(a: Region2D, b: Region2D) -> bool:
    """Whether the bounding boxes of two regions overlap (the bodies of a rings window)."""
    ax0, ax1, ay0, ay1 = a.bounds
    bx0, bx1, by0, by1 = b.bounds
    return ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1


# --------------------------------------------------------------------------------------------
# Entry points
# --------------------------------------------------------------------------------------------

#: the exact solution of each window kind
SOLUTIONS: dict[str, Callable[[Case2D, float], Any]] = {"planar": PlanarExact, "noh": NohExact, "axis": AxisExact,
                                                         "sedov": SedovExact, "gresho": GreshoExact,
                                                         "square": SquareExact, "rings": RingsExact,
                                                         "plate": PlateExact}


def _checked(case: Case2D) -> Case2D:
    if not isinstance(case, Case2D):
        raise exact_1d.ExactError(f"case {getattr(case, 'name', case)!r}: not a 2D case")
    if case.window is None:
        raise _error(case, f"has no window, so no exact solution; allowed windows: {', '.join(SOLUTIONS)}")
    return case


def solve_case(case: Case2D, t: float):
    """The exact solution of a 2D case at ``t`` (module docstring); past ``valid_until`` it is
    the same formula, no longer exact in the window (``valid_until`` says so)."""
    t = float(t)
    if not (math.isfinite(t) and t >= 0.0):
        raise exact_1d.ExactError(f"t: got {t!r}; allowed: a finite time >= 0")
    return SOLUTIONS[_checked(case).window.kind](case, t)


def valid_until(case: Case2D) -> float:
    """The time up to which :func:`solve_case` is exact in the case's window."""
    case = _checked(case)
    if case.window.kind == "noh":
        return noh_valid_until(case)
    if case.window.kind == "axis":
        return min(release(case)["time"], exact_1d.valid_until(counterpart_1d(case)))
    if case.window.kind in ("sedov", "gresho", "square", "rings", "plate"):
        return float(SOLUTIONS[case.window.kind](case, 0.0).valid_until)
    return exact_1d.valid_until(counterpart_1d(case))


def limit(case: Case2D) -> tuple[float, str]:
    """The 2D ``exact_limit`` entry of the registry: ``(valid_until, "")`` (each window's
    solution states its own limit, :func:`valid_until`)."""
    return valid_until(case), ""


def events(case: Case2D) -> list:
    """The 2D ``events`` entry of the registry: the 2D solutions have no wave tracker, so a
    one-line :class:`ConfigError`."""
    raise ConfigError(f"--events: case {case.name!r} is {case.dimension}D, whose exact solutions have no "
                      "wave tracker; allowed: a 1D case")


def reference_run(case: Case2D) -> None:
    """The 2D ``reference_run`` entry of the registry: no 2D case is scored by a reference run
    (each window has its exact solution), so ``None``."""
    return None
