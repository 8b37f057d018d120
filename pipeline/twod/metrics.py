"""Per-run scores of a 2D run against the exact solution (docs/equations.md, metrics).

The 2D entry of the solver registry (``metrics``). The record has the keys of the 1D record
(:func:`pipeline.oned.metrics.run_metrics`) with the same meaning, plus the 2D ones of
:data:`EXTRA_SCORES`. What is scored follows from the case's window
(:class:`pipeline.twod.config.Window2D`):

``planar``
    Every particle (or those with ``x`` in the window's ``x``), against the 1D solution of the
    cross-section at the particle's ``x``; ``v`` is ``vx``. Scored at the final snapshot.
``axis`` (the impact)
    The particles of the band ``|y| <= band``, against the 1D solution along ``y = 0``, at the
    last snapshot whose time is not after the exact solution's ``valid_until`` (the release
    time; ``t`` and ``snapshot`` of the record say which); ``v`` is ``vx``.
``noh``
    The particles with ``r <= r_max`` from the disc's centre, against Noh's closed form at their
    radius; ``v`` is the radial velocity ``(x vx + y vy) / r`` (0 at the centre). Also
    ``noh_central_density``: the lowest density among the particles with ``r < t/6`` (the
    closed form has 16 for ``gamma = 5/3`` there; wall heating lowers it), and
    ``noh_central_density_error = 1 - rho_min / rho_post``.
``rings`` (the colliding rings)
    No L1 errors: each body's (region's) centre-of-mass velocity at the final snapshot against
    its initial one (``rings_restitution``, ``rings_velocity_ratio``) and the fragments of the
    final snapshot (``rings_fragments``, ``rings_largest_fragment``), :func:`rings_scores`, and
    the most fragments of any snapshot (``rings_fragments_max``: pieces that touch again at
    the end still count).

The errors: ``L1_q = sum V_i |q_i - q_exact| / sum V_i`` with ``V_i = m_i / rho_i`` over the
scored particles, ``L1p_q`` the particle average (:func:`pipeline.metrics.l1_errors`); the blip
``max |P_i - P_exact| / |P_exact(x_I)|`` over the scored particles within 0.05 in ``x`` of the
exact position ``x_I`` of the interface that starts at ``case.blip_interface`` (on the band for
the impact). The drifts, from the run's conservation series (``max_t |s(t) - s(0)| / max_t
scale(t)``, :func:`pipeline.metrics.relative_drift`): ``momentum_drift`` (``momentum_x``),
``momentum_y_drift`` (both against ``abs_momentum = sum m |v|``), ``angular_momentum_drift``
(against ``abs_angular_momentum``) and ``energy_drift``. Angular momentum about the origin is
not a conserved quantity of a box periodic in either axis (a particle wrapping round changes
``x vy - y vx`` by a period times its velocity; the periodic images exert torques), so for such a
case ``angular_momentum_drift`` is NaN.

``plate`` (the oscillating plate)
    The tip: the particle nearest the plate region's free end ``(x1, (y0 + y1)/2)`` at
    ``t = 0``; its displacement ``d(t) = y_tip(t) - y_tip(0)`` over every snapshot.
    ``plate_period``: twice the mean spacing of the zero crossings of ``d`` (linearly
    interpolated between snapshots, ``t = 0`` the first; :func:`pipeline.twod.plate.measured_period`;
    NaN before half a period); ``plate_period_theory``: thin-plate theory's ``T``;
    ``plate_period_error = plate_period / plate_period_theory - 1`` (signed);
    ``plate_amplitude``: ``max |d|``, against ``plate_amplitude_theory = v_tip / omega``;
    ``plate_held_motion``: the largest distance a held particle moved from its start (0: the
    clamp holds). The L1 errors and the blip are NaN (no field is scored).

A case with held particles (``held: true``, docs/equations.md) has an external force, the
clamp's: its momentum and angular momentum are not conserved, so ``momentum_drift``,
``momentum_y_drift`` and ``angular_momentum_drift`` are NaN and the record's ``note`` says why.
(The clamp does no work, its particles being at rest, so ``energy_drift`` still measures
conservation.)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import xarray as xr

from .. import metrics as m1
from ..config import RunConfig

#: the scores of a rings window (:func:`rings_scores`)
RINGS_SCORES = ("rings_restitution", "rings_velocity_ratio", "rings_fragments", "rings_largest_fragment",
                "rings_fragments_max")
#: the 2D scores beyond the 1D ones (:data:`pipeline.metrics.SCORES`)
EXTRA_SCORES = ("momentum_y_drift", "angular_momentum_drift", "noh_central_density",
                "noh_central_density_error", "sedov_shock_radius", "sedov_shock_radius_error",
                "sedov_shock_offset_h", "L1_vphi", "gresho_angular_momentum_drift", "square_shape_error",
                *RINGS_SCORES,
                "plate_period", "plate_period_theory", "plate_period_error", "plate_amplitude",
                "plate_amplitude_theory", "plate_held_motion")
#: every float score of a 2D run
SCORES = m1.SCORES + EXTRA_SCORES
#: the record's note of a run with held particles (module docstring)
HELD_NOTE = ("held particles: an external force (the clamp), so the momentum and angular momentum "
             "drifts are NaN")
#: relative slack of "a snapshot time not after valid_until" (times are sums of steps)
_TIME_TOL = 1e-9


def nan_scores() -> dict[str, float]:
    return {k: math.nan for k in SCORES}


def scored_snapshot(times: np.ndarray, valid_until: float | None) -> int:
    """Index of the last snapshot with ``time <= valid_until`` (the last one for ``None``);
    the first snapshot when none is."""
    times = np.asarray(times, dtype=float)
    if valid_until is None or not math.isfinite(valid_until):
        return times.size - 1
    ok = np.flatnonzero(times <= valid_until * (1.0 + _TIME_TOL))
    return int(ok[-1]) if ok.size else 0


def radial(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray,
           centre: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """``(r, v_r)`` about ``centre``; ``v_r = 0`` at ``r = 0``."""
    dx, dy = x - centre[0], y - centre[1]
    r = np.hypot(dx, dy)
    safe = np.where(r > 0.0, r, 1.0)
    return r, np.where(r > 0.0, (dx * vx + dy * vy) / safe, 0.0)


def drifts(ds: xr.Dataset, periodic: bool) -> dict[str, float]:
    """The four drifts of a 2D Run dataset's conservation series (module docstring)."""
    def get(series: str, scale: str) -> float:
        if series in ds and scale in ds:
            return m1.relative_drift(ds[series].values, ds[scale].values)
        return math.nan

    out = {"momentum_drift": get("momentum_x", "abs_momentum"),
           "momentum_y_drift": get("momentum_y", "abs_momentum"),
           "angular_momentum_drift": get("angular_momentum", "abs_angular_momentum"),
           "energy_drift": get("total_energy", "abs_energy")}
    if periodic:
        out["angular_momentum_drift"] = math.nan
    return out


def _base_record(ds: xr.Dataset, config: RunConfig) -> dict[str, Any]:
    attrs = ds.attrs
    return {
        "run_id": str(attrs.get("run_id", config.run_id)),
        "status": str(attrs.get("status", "failed")),
        "failure": str(attrs.get("failure", "") or ""),
        "note": "",
        "config": attrs["config"],
        "t": math.nan,
        "snapshot": -1,
        "n_particles": int(attrs.get("n_particles", ds.sizes.get("particle", 0))),
        "n_scored": 0,
        "n_outside": 0,
        "wall_time_s": float(attrs.get("wall_time_s", math.nan)),
        **nan_scores(),
    }


def run_metrics(ds: xr.Dataset, exact: Any = None) -> dict[str, Any]:
    """Every score of one 2D Run dataset, as a flat record (module docstring).

    ``exact``: an exact solution of the run's case (``.sample``, ``.valid_until``,
    ``.interface_position`` for planar and axis windows), by default
    :func:`pipeline.registry.exact_solution` at the scored snapshot's time.
    """
    config = RunConfig.from_json(ds.attrs["config"])
    case = config.case
    rec = _base_record(ds, config)
    if m1.unscorable(ds, rec):
        return rec
    rec.update(drifts(ds, "periodic" in tuple(case.boundaries)))
    if getattr(case, "has_held", False):
        rec.update(momentum_drift=math.nan, momentum_y_drift=math.nan, angular_momentum_drift=math.nan)
        rec["note"] = HELD_NOTE
    if case.window is None:
        rec["note"] = "the case has no window, so no exact solution"
        return rec
    from ..exact import ExactError
    from .exact import valid_until

    try:
        limit = valid_until(case) if case.window.kind == "axis" else None
        k = scored_snapshot(ds["time"].values, limit)
        t = float(ds["time"].values[k])
        if exact is None:
            from ..registry import exact_solution
            exact = exact_solution(case, t)
    except ExactError as err:
        rec["note"] = f"no exact solution: {err}"
        return rec
    rec["t"], rec["snapshot"] = t, k
    m = np.asarray(ds["m"], dtype=float)
    snap = ds.isel(time=k)
    if case.window.kind in STANDARD_SCORERS:
        rec.update(STANDARD_SCORERS[case.window.kind](snap, m, config, exact, ds))
    else:
        rec.update(_errors(snap, m, case, exact, t))
    return rec


def _fields(snap: xr.Dataset) -> dict[str, np.ndarray]:
    return {k: np.asarray(snap[k], dtype=float) for k in ("x", "y", "vx", "vy", "rho", "P", "e", "h")}


def _scored(m, g, values, ex, mask) -> dict[str, Any]:
    inside = np.isfinite(np.asarray(ex["P"], dtype=float))
    out: dict[str, Any] = {"n_scored": int(np.sum(mask & inside)), "n_outside": int(np.sum(mask & ~inside))}
    out.update(m1.l1_errors(m, g["rho"], values, ex, mask))
    return out


def shock_radius(r: np.ndarray, rho: np.ndarray, width: float) -> float:
    """The radius of the azimuthally averaged density's peak: the mean density in rings of
    ``width``, the peak ring refined by the parabola through it and its neighbours."""
    if r.size == 0:
        return math.nan
    edges = np.arange(0.0, float(r.max()) + 2.0 * width, width)
    k = np.clip(np.digitize(r, edges) - 1, 0, edges.size - 2)
    count = np.bincount(k, minlength=edges.size - 1)
    total = np.bincount(k, weights=rho, minlength=edges.size - 1)
    mean = np.where(count > 0, total / np.maximum(count, 1), -np.inf)
    i = int(np.argmax(mean))
    centre = 0.5 * (edges[i] + edges[i + 1])
    if 0 < i < mean.size - 1 and np.all(np.isfinite(mean[i - 1:i + 2])):
        a, b, c = mean[i - 1], mean[i], mean[i + 1]
        curv = a - 2.0 * b + c
        if curv < 0.0:
            return float(centre + 0.5 * width * (a - c) / curv)
    return float(centre)


def _sedov(snap, m, config, exact, ds) -> dict[str, Any]:
    """L1 of ``rho``, ``v_r``, ``P``, ``e`` on ``r <= r_factor R(t)`` and the shock radius
    (module docstring)."""
    g = _fields(snap)
    r, vr = radial(g["x"], g["y"], g["vx"], g["vy"], exact.centre)
    R = exact.shock_radius
    mask = r <= config.case.window.r_factor * R
    ex = dict(exact.sample(r))
    ex["v"] = ex.pop("vr")
    # e is not scored: the exact e = P / ((gamma - 1) rho) diverges at the centre (rho -> 0)
    out = _scored(m, g, {"rho": g["rho"], "v": vr, "P": g["P"]}, ex, mask)
    width = config.case.spacing / config.numerics.refine
    # the peak is looked for out to 2 R (not only in the window): a shock running ahead of
    # r_factor R is still found; beyond the shock the gas is at rest at rho0, below the peak
    search = r <= 2.0 * R
    r_sph = shock_radius(r[search], g["rho"][search], width)
    near = search & (np.abs(r - r_sph) <= width)
    h = float(np.median(g["h"][near])) if near.any() else math.nan
    out.update(sedov_shock_radius=r_sph, sedov_shock_radius_error=(r_sph - R) / R if R > 0 else math.nan,
               sedov_shock_offset_h=(r_sph - R) / h)
    return out


def angular_momentum_series(ds: xr.Dataset, centre: tuple[float, float]) -> np.ndarray:
    """``sum m (dx vy - dy vx)`` about ``centre`` at every snapshot, positions taken as the
    nearest periodic image of the centre (the vortex is isolated: ``v = 0`` at ``r >= 0.4``)."""
    config = RunConfig.from_json(ds.attrs["config"])
    b = config.case.box
    lx, ly = b.xmax - b.xmin, b.ymax - b.ymin
    m = np.asarray(ds["m"], dtype=float)
    out = np.empty(ds.sizes["time"])
    for k in range(ds.sizes["time"]):
        s = ds.isel(time=k)
        dx = np.asarray(s["x"], float) - centre[0]
        dy = np.asarray(s["y"], float) - centre[1]
        dx -= lx * np.round(dx / lx) if b.periodic_x else 0.0
        dy -= ly * np.round(dy / ly) if b.periodic_y else 0.0
        out[k] = float(np.sum(m * (dx * np.asarray(s["vy"], float) - dy * np.asarray(s["vx"], float))))
    return out


def _gresho(snap, m, config, exact, ds) -> dict[str, Any]:
    """L1 of ``rho``, ``v_phi`` (also as ``L1_v``), ``P``, ``e`` on ``r <= r_max`` and the
    drift of the angular momentum about the vortex's centre over the snapshots."""
    g = _fields(snap)
    c = exact.centre
    dx, dy = g["x"] - c[0], g["y"] - c[1]
    r = np.hypot(dx, dy)
    safe = np.where(r > 0.0, r, 1.0)
    vphi = np.where(r > 0.0, (dx * g["vy"] - dy * g["vx"]) / safe, 0.0)
    mask = r <= config.case.window.r_max
    ex = dict(exact.sample(r))
    ex["v"] = ex.pop("vphi")
    out = _scored(m, g, {"rho": g["rho"], "v": vphi, "P": g["P"], "e": g["e"]}, ex, mask)
    out["L1_vphi"] = out["L1_v"]
    L = angular_momentum_series(ds, c)
    out["gresho_angular_momentum_drift"] = float(np.max(np.abs(L - L[0])) / abs(L[0])) if L[0] != 0 else math.nan
    return out


def square_scores(x, y, m, rho, P, exact, band: float) -> dict[str, float]:
    """``blip_P``: ``max |P_i - P0| / P0`` over the particles within ``band`` of the square's
    edges; ``square_shape_error``: the area ``sum V_i`` of the particles on the wrong side
    (density above ``sqrt(rho_in rho_out)`` outside the exact square, or below it inside),
    over the square's area."""
    p0 = exact.pressure
    near = exact.edge_distance(x, y) <= band
    blip = float(np.max(np.abs(P[near] - p0)) / abs(p0)) if near.any() and p0 != 0 else math.nan
    threshold = math.sqrt(exact.square.rho * exact.ambient.rho)
    dense = rho > threshold
    wrong = dense != exact.inside(x, y)
    area = 4.0 * exact.half[0] * exact.half[1]
    return {"blip_P": blip, "square_shape_error": float(np.sum((m / rho)[wrong]) / area)}


def _square(snap, m, config, exact, ds) -> dict[str, Any]:
    """L1 of ``rho``, ``v_x``, ``P``, ``e`` over every particle against the advected initial
    state, the edge blip and the shape error (:func:`square_scores`)."""
    g = _fields(snap)
    mask = np.ones(g["x"].shape, dtype=bool)
    ex = exact.sample_xy(g["x"], g["y"])
    ex["v"] = ex.pop("vx")
    out = _scored(m, g, {"rho": g["rho"], "v": g["vx"], "P": g["P"], "e": g["e"]}, ex, mask)
    out.update(square_scores(g["x"], g["y"], m, g["rho"], g["P"], exact, config.case.window.band))
    return out


def fragments(x: np.ndarray, y: np.ndarray, link: float) -> tuple[int, np.ndarray]:
    """``(count, label)``: the connected components of the points, two points joined when they
    lie within ``link`` of each other (a friends-of-friends grouping); ``label[i]`` numbers the
    component of point ``i`` from 0."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = x.size
    if n == 0:
        return 0, np.zeros(0, dtype=np.int64)
    pairs = cKDTree(np.column_stack([x, y])).query_pairs(float(link), output_type="ndarray")
    graph = coo_matrix((np.ones(pairs.shape[0]), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    count, label = connected_components(graph, directed=False)
    return int(count), label.astype(np.int64)


def body_velocities(vx: np.ndarray, vy: np.ndarray, m: np.ndarray, body: np.ndarray, n_bodies: int) -> np.ndarray:
    """``[n_bodies, 2]``: each body's centre-of-mass velocity ``sum m v / sum m`` over its
    particles (``body[i]``, -1: none)."""
    out = np.full((n_bodies, 2), math.nan)
    for k in range(n_bodies):
        sel = body == k
        mk = float(np.sum(m[sel]))
        if mk > 0.0:
            out[k] = (np.sum(m[sel] * vx[sel]) / mk, np.sum(m[sel] * vy[sel]) / mk)
    return out


def rings_scores(v0: np.ndarray, v1: np.ndarray, m: np.ndarray, label: np.ndarray, count: int) -> dict[str, float]:
    """The bounce and the fragments (docs/equations.md, the colliding rings): ``v0``, ``v1`` the bodies'
    centre-of-mass velocities ``[n, 2]`` at the start and the end, ``label``/``count`` the final
    snapshot's fragments (:func:`fragments`).

    - ``rings_restitution``: ``-(v1_a - v1_b) . u / |v0_a - v0_b|`` of the first two bodies,
      ``u`` the unit initial relative velocity (1: an elastic bounce, 0: they move together,
      negative: still closing);
    - ``rings_velocity_ratio``: the largest over the bodies of ``v1 . v0 / |v0|^2`` (each
      body's final velocity along its initial one; negative for every body when all bounced);
    - ``rings_fragments``: the number of fragments; ``rings_largest_fragment``: the largest's
      share of the total mass (two whole rings apart: 2 and 0.5; touching: 1 and 1)."""
    rel0, rel1 = v0[0] - v0[1], v1[0] - v1[1]
    speed0 = float(np.hypot(*rel0))
    restitution = -float(np.dot(rel1, rel0)) / (speed0 * speed0) if speed0 > 0.0 else math.nan
    norm = np.sum(v0 * v0, axis=1)
    ratio = np.where(norm > 0.0, np.sum(v1 * v0, axis=1) / np.where(norm > 0.0, norm, 1.0), math.nan)
    largest = float(np.max(np.bincount(label, weights=m)) / np.sum(m)) if count else math.nan
    return {"rings_restitution": restitution, "rings_velocity_ratio": float(np.max(ratio)),
            "rings_fragments": float(count), "rings_largest_fragment": largest}


def _rings(snap, m, config, exact, ds) -> dict[str, Any]:
    """The bounce and the fragments of the final snapshot (:func:`rings_scores`): each particle
    belongs to the body (region) holding its initial position; the link is ``window.link``
    initial spacings ``spacing / refine``."""
    first = ds.isel(time=0)
    body = exact.body_of(np.asarray(first["x"], float), np.asarray(first["y"], float))
    n = len(exact.bodies)
    g = _fields(snap)
    v0 = body_velocities(np.asarray(first["vx"], float), np.asarray(first["vy"], float), m, body, n)
    v1 = body_velocities(g["vx"], g["vy"], m, body, n)
    link = config.case.window.link * config.case.spacing / config.numerics.refine
    count, label = fragments(g["x"], g["y"], link)
    out: dict[str, Any] = {"n_scored": int(np.sum(body >= 0)), "n_outside": int(np.sum(body < 0))}
    out.update(rings_scores(v0, v1, m, label, count))
    # fragments touch and part again as they tumble: the most of any snapshot as well (the
    # scored one counted above)
    scored = int(np.flatnonzero(np.asarray(ds["time"]) == float(snap["time"]))[0])
    every = [fragments(np.asarray(ds["x"][k], float), np.asarray(ds["y"][k], float), link)[0]
             for k in range(ds.sizes["time"]) if k != scored]
    out["rings_fragments_max"] = float(max(every + [count]))
    return out


def held_motion(ds: xr.Dataset, n_held: int) -> float:
    """The largest distance any of the first ``n_held`` particles moved from its start."""
    if n_held <= 0:
        return math.nan
    x = np.asarray(ds["x"].isel(particle=slice(0, n_held)), dtype=float)
    y = np.asarray(ds["y"].isel(particle=slice(0, n_held)), dtype=float)
    return float(np.max(np.hypot(x - x[0], y - y[0])))


def _plate(snap, m, config, exact, ds) -> dict[str, Any]:
    """The tip's period and amplitude against thin-plate theory, the clamp's motion (module
    docstring)."""
    from .layouts import initial_particles
    from .plate import measured_period

    _, t, d = exact.series(ds)
    T = measured_period(t, d)
    n_held = initial_particles(config).n_held
    return {"n_scored": 1, "plate_period": T, "plate_period_theory": exact.period,
            "plate_period_error": T / exact.period - 1.0, "plate_amplitude": float(np.max(np.abs(d))),
            "plate_amplitude_theory": abs(exact.amplitude), "plate_held_motion": held_motion(ds, n_held)}


#: the scorers of the standard problems' windows (the others: :func:`_errors`)
#: the scorers of the standard problems' windows (the others: :func:`_errors`)
STANDARD_SCORERS = {"sedov": _sedov, "gresho": _gresho, "square": _square, "rings": _rings, "plate": _plate}


def _errors(snap: xr.Dataset, m: np.ndarray, case, exact: Any, t: float) -> dict[str, Any]:
    """L1 errors, blip and (Noh) central density of one snapshot (module docstring)."""
    g = {k: np.asarray(snap[k], dtype=float) for k in ("x", "y", "vx", "vy", "rho", "P", "e")}
    win = case.window
    out: dict[str, Any] = {}
    if win.kind == "noh":
        r, vr = radial(g["x"], g["y"], g["vx"], g["vy"], exact.centre)
        coord, v, mask = r, vr, r <= win.r_max
        ex = dict(exact.sample(r))
        ex["v"] = ex.pop("vr")
        central = r < t / 6.0
        if central.any():
            rho_min = float(np.min(g["rho"][central]))
            rho_post = float(exact.sample(np.array([0.0]))["rho"][0]) if t > 0 else math.nan
            out["noh_central_density"] = rho_min
            out["noh_central_density_error"] = 1.0 - rho_min / rho_post
    else:
        coord, v = g["x"], g["vx"]
        mask = m1.window_mask(coord, win.x) if win.kind == "planar" else np.abs(g["y"]) <= win.band
        ex = exact.sample(coord)
    values = {"rho": g["rho"], "v": v, "P": g["P"], "e": g["e"]}
    inside = np.isfinite(np.asarray(ex["P"], dtype=float))
    out["n_scored"] = int(np.sum(mask & inside))
    out["n_outside"] = int(np.sum(mask & ~inside))
    out.update(m1.l1_errors(m, g["rho"], values, ex, mask))
    if case.blip_interface is not None and win.kind != "noh":
        x_i = float(exact.interface_position(case.blip_interface))
        p_i = float(np.asarray(exact.sample(np.array([x_i]))["P"], dtype=float)[0])
        p_ex = np.where(mask, np.asarray(ex["P"], dtype=float), np.nan)  # off the band: not scored
        out["blip_P"] = m1.interface_blip(coord, g["P"], p_ex, x_i, p_i)
        out["x_interface"] = x_i
    return out
