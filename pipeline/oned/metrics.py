"""The scores of one 1D Run dataset (the registry's 1D ``metrics`` and ``scores``): the
record of :func:`run_metrics`, with the measures of :mod:`pipeline.metrics` (every solver's) and,
for a case with strength scored by the elastic-plastic solution, :data:`STRENGTH_SCORES`
(:func:`strength_scores`). The definitions: :mod:`pipeline.metrics`, docs/equations.md (metrics).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import xarray as xr

from ..config import RunConfig
from ..metrics import (QUANTITIES, SCORES, interface_blip, l1_errors, nan_scores, relative_drift, unscorable,
                       window_mask)

#: the scores of a strength case (pipeline.exact.elastic_plastic), after SCORES
STRENGTH_SCORES = ("L1_sigma_plateau", "L1_v_plateau", "L1_sigma_yield", "plastic_front_error",
                   "elastic_front_error")
#: every score a 1D run may give (the registry's 1D ``scores``: the strength scores reach the
#: summary when some run of the study has them)
ALL_SCORES = SCORES + STRENGTH_SCORES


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
    if unscorable(ds, rec):
        return rec

    final = ds.isel(time=-1)
    t = float(final["time"])
    rec["t"] = t

    # conservation (independent of the exact solution)
    rec.update(_drifts(ds))

    # errors against the exact solution at t
    case = config.case
    if exact is None:
        from ..exact import ExactError
        from ..registry import exact_solution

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
