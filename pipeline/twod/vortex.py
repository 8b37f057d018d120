"""The Gresho-Chan vortex: a steady rotating flow held by its pressure gradient.

With ``r`` the distance from the vortex centre, the azimuthal velocity and the pressure are
(Gresho and Chan 1990; Liska and Wendroff 2003, the usual form with ``P(0) = 5``)

    v_phi = 5 r,       P = P0 + 12.5 r^2                              (r < 0.2)
    v_phi = 2 - 5 r,   P = P0 + 4 + 12.5 r^2 - 20 r + 4 ln(5 r)        (0.2 <= r < 0.4)
    v_phi = 0,         P = P0 - 2 + 4 ln 2                             (r >= 0.4)

with uniform density. ``dP/dr = rho v_phi^2 / r`` holds on every piece (the centrifugal
balance; tests/test_standard2d.py checks it by differentiation), ``P`` and ``v_phi`` are
continuous, and the flow is divergence-free, so the state is an exact steady solution of the
Euler equations for any ``rho`` (here 1) and any ``gamma``.
"""

from __future__ import annotations

import math

import numpy as np

#: the vortex's outer radius (v_phi = 0 and P uniform beyond)
R_OUT = 0.4


def gresho(r) -> tuple[np.ndarray, np.ndarray]:
    """``(v_phi, P - P0)`` at radii ``r >= 0`` (module docstring; ``rho = 1``)."""
    r = np.asarray(r, dtype=np.float64)
    inner, ring = r < 0.2, (r >= 0.2) & (r < R_OUT)
    safe = np.where(ring, r, 0.2)
    vphi = np.where(inner, 5.0 * r, np.where(ring, 2.0 - 5.0 * r, 0.0))
    dp = np.where(inner, 12.5 * r * r,
                  np.where(ring, 4.0 + 12.5 * safe * safe - 20.0 * safe + 4.0 * np.log(5.0 * safe),
                           -2.0 + 4.0 * math.log(2.0)))
    return vphi, dp


def gresho_state(x, y, centre: tuple[float, float], rho: float, p_centre: float):
    """``(vx, vy, P)`` of the vortex at points ``(x, y)``; the pressure gradient is scaled with
    ``rho`` so the balance ``dP/dr = rho v_phi^2 / r`` holds for any uniform density."""
    dx, dy = np.asarray(x, float) - centre[0], np.asarray(y, float) - centre[1]
    r = np.hypot(dx, dy)
    vphi, dp = gresho(r)
    safe = np.where(r > 0.0, r, 1.0)
    vx = np.where(r > 0.0, -vphi * dy / safe, 0.0)
    vy = np.where(r > 0.0, vphi * dx / safe, 0.0)
    return vx, vy, p_centre + rho * dp
