"""The scores of a run against its exact solution, as every solver defines them
(docs/equations.md, metrics): the score names, the pure array functions that compute them, the
convergence order. Each solver's ``metrics`` entry of the registry scores its own Run datasets
with them: :func:`pipeline.oned.metrics.run_metrics` in 1D, :func:`pipeline.twod.metrics.run_metrics`
in 2D.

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
:data:`pipeline.oned.metrics.STRENGTH_SCORES` (:func:`pipeline.oned.metrics.strength_scores`): ``L1_sigma_plateau``, ``L1_v_plateau`` and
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
from typing import Mapping

import numpy as np

QUANTITIES = ("rho", "v", "P", "e")
#: half-width of the interface neighbourhood of the blip metric (docs/equations.md, metrics)
BLIP_HALF_WIDTH = 0.05
#: every float score of a run, in the order of the summary and CSV
SCORES = (
    tuple(f"L1_{q}" for q in QUANTITIES)
    + tuple(f"L1p_{q}" for q in QUANTITIES)
    + ("blip_P", "momentum_drift", "energy_drift")
)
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


def unscorable(ds, rec: dict) -> bool:
    """Whether the run whose record ``rec`` is being built has nothing to score: it did not
    complete (a status other than ``ok``; an unknown one becomes ``failed`` with a note), or
    its dataset holds no snapshot (noted). Updates ``rec`` in place; shared by the 1D and 2D
    records (:mod:`pipeline.oned.metrics`, :mod:`pipeline.twod.metrics`)."""
    if rec["status"] != "ok":
        if rec["status"] != "failed":
            rec["note"] = f"unknown run status {rec['status']!r}"
            rec["status"] = "failed"
        return True
    if "time" not in ds.dims or ds.sizes["time"] == 0:
        rec["note"] = "run dataset has no snapshot"
        return True
    return False
