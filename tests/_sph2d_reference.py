"""An independent, dense (O(N^2) numpy) implementation of the 2D rates for the tests.

Written from the equations (docs/equations.md, two dimensions), with no neighbour list, no
ghosts and no shared code with pipeline.sph2d except the EOS: every pair (i, j) of a small
particle set, optional periodic axes by the minimum image. Returns the rates in particle order.
"""

from __future__ import annotations

import numpy as np

from pipeline.sph import eos as _eos
from pipeline.sph.dissipation import FLUX_LIMIT, SHARP_FREE  # the limiter's constants (its formula is below)

SCHEMES = {"m": 0, "n": 1, "v": 2, "traditional": 3}


def _eos_state(p):
    P = np.empty(p.n)
    c2 = np.empty(p.n)
    _eos.eval_eos(p.material, p.mat_kind, p.mat_par, p.rho, p.e, P, c2)
    return P, np.sqrt(c2)


def rates(p, scheme="m", alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.0, eta=1.2, q_max=3.0,
          grad="mean", mass_flux="limited"):
    """``dict(drho, dvx, dvy, de, omega, h)`` at the state of ``p`` (a Particles2D);
    ``mass_flux`` ``limited`` clips each pair's pressure jump to ``FLUX_LIMIT`` times the
    smaller ``rho c^2`` of the pair and, where it carries density from the less dense particle
    to the denser one, scales its part beyond ``SHARP_FREE`` times that ``rho c^2`` by
    ``(rho_min/rho_max)^2`` (docs/equations.md, the mass-flux limiter); ``paper`` uses the jump
    as it is."""
    x, y, vx, vy, rho, e, m = p.x, p.y, p.vx, p.vy, p.rho, p.e, p.m
    trad = scheme == "traditional"
    h = p.h.copy() if trad else eta * np.sqrt(m / rho)
    P, c = _eos_state(p)
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    b = p.box
    if b.periodic_x:
        L = b.xmax - b.xmin
        dx = dx - L * np.round(dx / L)
    if b.periodic_y:
        L = b.ymax - b.ymin
        dy = dy - L * np.round(dy / L)
    r2 = dx * dx + dy * dy
    r = np.sqrt(r2)

    def W(hh):  # W(r_ij, hh) for hh broadcast over the pair matrix
        q2 = r2 / hh ** 2
        return np.where(q2 <= q_max ** 2, np.exp(-q2) / (np.pi * hh ** 2), 0.0)

    Wi = W(h[:, None])          # W_ij(h_i)
    Wj = W(h[None, :])          # W_ij(h_j)
    ai, aj = Wi / h[:, None] ** 2, Wj / h[None, :] ** 2  # grad_i W_ij(h) = -2 a (r_i - r_j)
    dWdh_i = Wi * (2 * r2 / h[:, None] ** 2 - 2) / h[:, None]
    V = m / rho
    d, s = {"m": (np.ones_like(m), m), "n": (m, np.ones_like(m)), "v": (rho, V),
            "traditional": (np.ones_like(m), m)}[scheme]
    vdx = (vx[:, None] - vx[None, :]) * dx + (vy[:, None] - vy[None, :]) * dy  # v_ij . r_ij
    if trad:
        omega = np.ones_like(m)
        if grad == "hbar":
            hb = 0.5 * (h[:, None] + h[None, :])
            g = 2 * W(hb) / hb ** 2
        elif grad == "own":
            g = 2 * ai
        else:
            g = ai + aj
        drho_s = -(m[None, :] * g * vdx).sum(1)
        pc = P / rho ** 2
        K = m[:, None] * m[None, :] * (pc[:, None] + pc[None, :]) * g
    else:
        omega = 1 + h / (2 * rho) * d * (s[None, :] * dWdh_i).sum(1)
        drho_s = d / omega * (s[None, :] * (-2 * ai) * vdx).sum(1)
        pc = {"m": P / (omega * rho ** 2), "n": P * V ** 2 / omega, "v": P / omega}[scheme]
        K = 2 * s[:, None] * s[None, :] * (pc[:, None] * ai + pc[None, :] * aj)
    # dissipation (docs/equations.md, artificial dissipation with vectors): F = -(a_i + a_j) r <= 0, w = v_ij . rhat
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(r > 0, vdx / r, 0.0)
        rhat_over_r = np.where(r > 0, 1.0 / r, 0.0)
    F = -(ai + aj) * r
    rbar = 0.5 * (rho[:, None] + rho[None, :])
    cbar = 0.5 * (c[:, None] + c[None, :])
    vsig = cbar - 0.5 * beta_v * w
    appr = w < 0
    mj = m[None, :]
    dP = P[:, None] - P[None, :]
    if mass_flux == "limited":
        bulk = rho * c ** 2
        b_min = np.minimum(bulk[:, None], bulk[None, :])
        dP = np.clip(dP, -FLUX_LIMIT * b_min, FLUX_LIMIT * b_min)
        ratio = np.minimum(rho[:, None], rho[None, :]) / np.maximum(rho[:, None], rho[None, :])
        sharpening = dP * (rho[:, None] - rho[None, :]) < 0
        kept = np.clip(dP, -SHARP_FREE * b_min, SHARP_FREE * b_min)
        dP = np.where(sharpening, kept + (dP - kept) * ratio ** 2, dP)
    flux = (mj * alpha_p * dP / (rbar * cbar) * F).sum(1)
    qv = np.where(appr, alpha_v * vsig / rbar * F, 0.0)
    Kv = m[:, None] * mj * qv * w * rhat_over_r        # m_i dv_i += Kv (r_i - r_j)
    heat = (mj * (-0.5 * qv * w * w)).sum(1)
    cond = (mj * alpha_e * cbar * (e[:, None] - e[None, :]) / rbar * F).sum(1)
    np.fill_diagonal(K, 0.0)
    np.fill_diagonal(Kv, 0.0)
    Kt = K + Kv
    dvx = (Kt * dx).sum(1) / m
    dvy = (Kt * dy).sum(1) / m
    drho = drho_s + flux
    de = P / rho ** 2 * drho_s + heat + cond
    return {"drho": drho, "dvx": dvx, "dvy": dvy, "de": de, "omega": omega, "h": h,
            "drho_scheme": drho_s}
