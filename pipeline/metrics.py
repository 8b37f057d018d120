"""Per-run scores against the exact solution (docs/equations.md, metrics).

All scores of a run are taken at its final snapshot time ``t`` against the exact solution of
the run's own (resolved) case at that ``t``:

- ``L1_q = sum_i V_i |q_i - q_exact(x_i)| / sum_i V_i`` with ``V_i = m_i / rho_i``, for
  ``q`` in ``rho, v, P, e``, over the particles inside the case's measurement window
  (``case.window``; ``None``: all particles). Volume weighting makes the score a discrete
  ``(1/|Omega|) int |q - q_exact| dx`` whatever the particle layout, so equal-mass and
  equal-spacing runs are comparable.
- ``L1p_q = (1/N_w) sum_i |q_i - q_exact(x_i)|``: the particle average, a second view that
  weighs every particle alike (for an equal-mass layout it over-weights the dense regions).
- ``blip_P = max_i |P_i - P_exact(x_i)| / |P_exact(x_I)|`` over the particles with
  ``|x_i - x_I| <= 0.05``, ``x_I`` the exact position at ``t`` of the interface that starts at
  ``case.blip_interface`` (the one the shock crosses; the contact of a shock tube). It measures
  the spurious spikes that the mass flux (paper eq. 25) exists to remove.
- ``momentum_drift = max_t |J(t) - J(0)| / max_t sum_i m_i |v_i|`` and
  ``energy_drift = max_t |E(t) - E(0)| / max_t sum_i m_i (v_i^2/2 + |e_i|)`` from the run's
  conservation series (``momentum``, ``abs_momentum``, ``total_energy``, ``abs_energy`` on
  ``diag_time``). The scales are sums of absolute values, so a drift is relative to the size of
  the quantities being exchanged, not to a total that may be near zero.
- convergence order: :func:`convergence_order`, ``p`` in ``L1 ~ N^-p`` (minus the slope of
  ``log L1`` against ``log N`` over refine levels).

A case with strength scored by the elastic-plastic solution (docs/exact.md) also gets
:data:`STRENGTH_SCORES` (:func:`strength_scores`): ``L1_sigma_plateau``, ``L1_v_plateau`` and
``L1_sigma_yield`` (volume-weighted L1 over the central half of each plateau of the exact
solution, relative to ``|sigma_xx|`` of the plastic plateau, to the piston speed ``V/2`` and to
the Hugoniot elastic limit), and ``plastic_front_error``, ``elastic_front_error`` (the largest
distance over both plates between a front's equal-area position and the exact one, in units
of the initial smoothing length).

Particles where the exact solution has no material (a particle that left the exact material
extent, e.g. beyond a free surface) are left out of the sums and counted in ``n_outside``.

A failed run keeps its status and failure reason; all of its scores are NaN. A run whose exact
solution cannot be computed at ``t`` (an interaction without a closed form, docs/exact.md) keeps its
drifts, has NaN errors, and says why in ``note``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
import xarray as xr

from .config import RunConfig

QUANTITIES = ("rho", "v", "P", "e")
#: half-width of the interface neighbourhood of the blip metric (docs/equations.md, metrics)
BLIP_HALF_WIDTH = 0.05
#: every float score of a run, in the order of the summary and CSV
SCORES = (
    tuple(f"L1_{q}" for q in QUANTITIES)
    + tuple(f"L1p_{q}" for q in QUANTITIES)
    + ("blip_P", "momentum_drift", "energy_drift")
)
#: the scores of a strength case (pipeline.exact.elastic_plastic), after SCORES
STRENGTH_SCORES = ("L1_sigma_plateau", "L1_v_plateau", "L1_sigma_yield", "plastic_front_error",
                   "elastic_front_error")
#: every score a 1D run may give (the registry's 1D ``scores``: the strength scores reach the
#: summary when some run of the study has them)
ALL_SCORES = SCORES + STRENGTH_SCORES
#: bump when a score's definition changes: cached per-run metrics are then recomputed
METRICS_VERSION = 1



# --------------------------------------------------------------------------------------------
# Pure array functions
# --------------------------------------------------------------------------------------------


def window_mask(x: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    """Particles inside the measurement window ``a <= x <= b`` (all for ``None``)."""
    x = np.asarray(x, dtype=float)
    if window is None:
        return np.ones(x.shape, dtype=bool)
    a, b = window
    return (x >= a) & (x <= b)


def l1_errors(m: np.ndarray, rho: np.ndarray, values: Mapping[str, np.ndarray],
              exact: Mapping[str, np.ndarray], mask: np.ndarray | None = None) -> dict[str, float]:
    """Volume-weighted and particle-averaged L1 errors of each quantity in ``values``.

    ``values[q]`` and ``exact[q]`` are per-particle arrays; ``mask`` selects the particles
    scored (the window). Particles whose exact value is NaN (outside the exact material) are
    left out. Returns ``{'L1_q': ..., 'L1p_q': ...}``; NaN when no particle is scored. A NaN in a
    particle value propagates into the score (a non-finite run is never scored as good).
    """
    m = np.asarray(m, dtype=float)
    rho = np.asarray(rho, dtype=float)
    sel = np.ones(m.shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    out: dict[str, float] = {}
    for q, qv in values.items():
        qe = np.asarray(exact[q], dtype=float)
        use = sel & np.isfinite(qe)
        if not use.any():
            out[f"L1_{q}"] = out[f"L1p_{q}"] = math.nan
            continue
        err = np.abs(np.asarray(qv, dtype=float)[use] - qe[use])
        vol = m[use] / rho[use]  # V_i = m_i / rho_i (docs/equations.md, metrics)
        out[f"L1_{q}"] = float(np.sum(vol * err) / np.sum(vol))
        out[f"L1p_{q}"] = float(np.mean(err))
    return out


def interface_blip(x: np.ndarray, P: np.ndarray, P_exact: np.ndarray, x_interface: float,
                   P_interface: float, half_width: float = BLIP_HALF_WIDTH) -> float:
    """``max |P_i - P_exact(x_i)| / |P_interface|`` over ``|x_i - x_interface| <= half_width``.

    NaN when no particle is that close or the interface pressure is zero (no scale).
    """
    x = np.asarray(x, dtype=float)
    near = np.abs(x - x_interface) <= half_width
    near &= np.isfinite(np.asarray(P_exact, dtype=float))
    if not near.any() or not np.isfinite(P_interface) or P_interface == 0.0:
        return math.nan
    dev = np.abs(np.asarray(P, dtype=float)[near] - np.asarray(P_exact, dtype=float)[near])
    return float(np.max(dev) / abs(P_interface))


def relative_drift(series: np.ndarray, scale: np.ndarray) -> float:
    """``max_t |s(t) - s(0)| / max_t scale(t)`` (docs/equations.md, metrics); NaN for an empty or zero scale."""
    s = np.asarray(series, dtype=float)
    sc = np.asarray(scale, dtype=float)
    if s.size == 0 or sc.size == 0:
        return math.nan
    top = float(np.max(np.abs(sc)))
    if top == 0.0 or not math.isfinite(top):
        return math.nan
    return float(np.max(np.abs(s - s[0])) / top)


def drift_series(series: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``(s(t) - s(0)) / max_t scale(t)``: the signed drift against time (for figures)."""
    s = np.asarray(series, dtype=float)
    top = float(np.max(np.abs(np.asarray(scale, dtype=float))))
    if not top > 0.0:  # nothing moves and nothing is stored: no scale to measure a drift against
        return np.full_like(s, math.nan)
    return (s - s[0]) / top


def convergence_order(n: np.ndarray, l1: np.ndarray) -> float:
    """Order ``p`` of ``L1 ~ C N^-p``: minus the least-squares slope of ``log L1`` on ``log N``.

    Points with a non-finite or non-positive L1 are dropped; NaN with fewer than two points
    left (or fewer than two distinct N). A positive order means the error falls with N.
    """
    n = np.asarray(n, dtype=float)
    l1 = np.asarray(l1, dtype=float)
    ok = np.isfinite(n) & np.isfinite(l1) & (l1 > 0) & (n > 0)
    if ok.sum() < 2 or np.unique(n[ok]).size < 2:
        return math.nan
    slope = np.polyfit(np.log(n[ok]), np.log(l1[ok]), 1)[0]
    return float(-slope)


# --------------------------------------------------------------------------------------------
# A Run dataset
# --------------------------------------------------------------------------------------------


def nan_scores() -> dict[str, float]:
    return {k: math.nan for k in SCORES}


def run_metrics(ds: xr.Dataset, exact: Any = None) -> dict[str, Any]:
    """Every score of one Run dataset, as a flat record (JSON-able apart from NaN floats).

    ``exact`` is an object with ``sample(x) -> dict`` and ``interface_position(x0)`` (a
    :class:`pipeline.exact.ExactSolution`); by default the exact solution of the run's case at
    its final snapshot time (:func:`pipeline.registry.exact_solution`, cached per process).

    The record holds ``run_id``, ``status``, ``failure``, ``note``, ``config`` (JSON),
    ``t`` (the time scored), ``n_particles``, ``n_scored``, ``n_outside``, ``wall_time_s`` and
    the :data:`SCORES`.
    """
    attrs = ds.attrs
    config = RunConfig.from_json(attrs["config"])
    rec: dict[str, Any] = {
        "run_id": str(attrs.get("run_id", config.run_id)),
        "status": str(attrs.get("status", "failed")),
        "failure": str(attrs.get("failure", "") or ""),
        "note": "",
        "config": attrs["config"],
        "t": math.nan,
        "n_particles": int(attrs.get("n_particles", ds.sizes.get("particle", 0))),
        "n_scored": 0,
        "n_outside": 0,
        "wall_time_s": float(attrs.get("wall_time_s", math.nan)),
        **nan_scores(),
    }
    if rec["status"] != "ok":
        if rec["status"] != "failed":
            rec["note"] = f"unknown run status {rec['status']!r}"
            rec["status"] = "failed"
        return rec
    if "time" not in ds.dims or ds.sizes["time"] == 0:
        rec["note"] = "run dataset has no snapshot"
        return rec

    final = ds.isel(time=-1)
    t = float(final["time"])
    rec["t"] = t

    # conservation (independent of the exact solution)
    rec.update(_drifts(ds))

    # errors against the exact solution at t
    case = config.case
    if exact is None:
        from .exact import ExactError
        from .registry import exact_solution

        try:
            exact = exact_solution(case, t)
        except ExactError as err:
            rec["note"] = f"no exact solution at t={t:g}: {err}"
            return rec
    x = np.asarray(final["x"], dtype=float)
    m = np.asarray(ds["m"], dtype=float)
    rho = np.asarray(final["rho"], dtype=float)
    values = {q: np.asarray(final[q], dtype=float) for q in QUANTITIES}
    ex = exact.sample(x)
    mask = window_mask(x, case.window)
    inside = np.isfinite(np.asarray(ex["P"], dtype=float))
    rec["n_scored"] = int(np.sum(mask & inside))
    rec["n_outside"] = int(np.sum(mask & ~inside))
    rec.update(l1_errors(m, rho, values, ex, mask))
    if case.blip_interface is not None:
        x_i = float(exact.interface_position(case.blip_interface))
        p_i = float(np.asarray(exact.sample(np.array([x_i]))["P"], dtype=float)[0])
        rec["blip_P"] = interface_blip(x, values["P"], ex["P"], x_i, p_i)
        rec["x_interface"] = x_i
    if hasattr(exact, "plateaus") and "sxx" in final:
        h0 = float(np.median(np.asarray(ds["h"].isel(time=0), dtype=float)))
        sigma = np.asarray(final["sxx"], dtype=float) - values["P"]
        rec.update(strength_scores(x, m / rho, sigma, values["v"], exact, h0))
    return rec


def _central(interval: tuple[float, float]) -> tuple[float, float]:
    a, b = interval
    return a + 0.25 * (b - a), b - 0.25 * (b - a)


def _plateau_l1(x, vol, q, q_exact, intervals, scale) -> float:
    """Volume-weighted L1 of ``q`` over the central halves of ``intervals``, over ``scale``."""
    mask = np.zeros(x.shape, dtype=bool)
    for iv in intervals:
        a, b = _central(iv)
        mask |= (x >= a) & (x <= b)
    if not mask.any():
        return math.nan
    return float(np.sum(vol[mask] * np.abs(q[mask] - q_exact[mask])) / np.sum(vol[mask]) / abs(scale))


def equal_area_front(x, q, a: float, b: float, q_behind: float, q_ahead: float) -> float:
    """The position of a front between ``a`` (behind it, level ``q_behind``) and ``b`` (ahead,
    ``q_ahead``), ``a < b``: ``a + int_a^b (q - q_ahead)/(q_behind - q_ahead) dx`` over the
    particles (trapezoids), the step of the same integral."""
    m = (x >= a) & (x <= b)
    order = np.argsort(x[m], kind="stable")
    xs, frac = x[m][order], (q[m][order] - q_ahead) / (q_behind - q_ahead)
    if xs.size < 2:
        return math.nan
    # the ends up to a and b at the nearest particle's level
    return float(xs[0] + np.trapezoid(frac, xs) + (b - xs[-1]) * frac[-1] - (xs[0] - a) * (1.0 - frac[0]))


def strength_scores(x, vol, sigma, v, exact, h0: float) -> dict[str, float]:
    """:data:`STRENGTH_SCORES` of particles at ``x`` (volumes ``vol``, normal stress ``sigma``,
    velocity ``v``) against a :class:`pipeline.exact.elastic_plastic.StrengthSolution`."""
    out = {k: math.nan for k in STRENGTH_SCORES}
    ex = exact.sample(x)
    pl = exact.plateaus()
    pis = exact.impact.piston
    up = pis.u_p
    c = exact.impact.contact(exact.t)
    fr = exact.fronts()
    states = [pis.plateau, pis.initial] if "plastic" not in fr else [pis.plateau, pis.yield_state, pis.initial]
    if "plastic" in pl:
        out["L1_sigma_plateau"] = _plateau_l1(x, vol, sigma, ex["sigma_xx"], pl["plastic"], pis.plateau.sigma)
        out["L1_v_plateau"] = _plateau_l1(x, vol, v, ex["v"], pl["plastic"], up)
        out["L1_sigma_yield"] = _plateau_l1(x, vol, sigma, ex["sigma_xx"], pl["yield"], pis.yield_state.sigma)
    else:
        out["L1_sigma_plateau"] = _plateau_l1(x, vol, sigma, ex["sigma_xx"], pl["elastic"], pis.plateau.sigma)
        out["L1_v_plateau"] = _plateau_l1(x, vol, v, ex["v"], pl["elastic"], up)
    # fronts, each plate in the contact's frame (the left plate mirrored)
    names = list(fr)
    for sign in (1.0, -1.0):
        d = sign * (x - c)
        ends = [0.0] + [sign * (fr[n][1 if sign > 0 else 0] - c) for n in names]
        limit = float(np.max(d))
        for k, n in enumerate(names):
            a = 0.5 * (ends[k] + ends[k + 1])
            b = 0.5 * (ends[k + 1] + ends[k + 2]) if k + 2 < len(ends) else limit
            pos = equal_area_front(d, sigma, a, b, states[k].sigma, states[k + 1].sigma)
            err = abs(pos - ends[k + 1]) / h0
            key = f"{n}_front_error"
            out[key] = err if not math.isfinite(out[key]) else max(out[key], err)
    return out


def _drifts(ds: xr.Dataset) -> dict[str, float]:
    """Momentum and energy drift from the conservation series (docs/equations.md, metrics)."""
    out = {"momentum_drift": math.nan, "energy_drift": math.nan}
    if "momentum" in ds and "abs_momentum" in ds:
        out["momentum_drift"] = relative_drift(ds["momentum"].values, ds["abs_momentum"].values)
    if "total_energy" in ds and "abs_energy" in ds:
        out["energy_drift"] = relative_drift(ds["total_energy"].values, ds["abs_energy"].values)
    return out
