"""Per-run scores of a 2D run against the exact solution (docs/equations.md, metrics).

The 2D entry of the solver registry (``metrics``). The record has the keys of the 1D record
(:func:`pipeline.metrics.run_metrics`) with the same meaning, plus the 2D ones of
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
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import xarray as xr

from .. import metrics as m1
from ..config import RunConfig

#: the 2D scores beyond the 1D ones (:data:`pipeline.metrics.SCORES`)
EXTRA_SCORES = ("momentum_y_drift", "angular_momentum_drift", "noh_central_density",
                "noh_central_density_error")
#: every float score of a 2D run
SCORES = m1.SCORES + EXTRA_SCORES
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
    if rec["status"] != "ok":
        if rec["status"] != "failed":
            rec["note"] = f"unknown run status {rec['status']!r}"
            rec["status"] = "failed"
        return rec
    if "time" not in ds.dims or ds.sizes["time"] == 0:
        rec["note"] = "run dataset has no snapshot"
        return rec
    rec.update(drifts(ds, "periodic" in tuple(case.boundaries)))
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
    rec.update(_errors(ds.isel(time=k), np.asarray(ds["m"], dtype=float), case, exact, t))
    return rec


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
