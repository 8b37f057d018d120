"""Elastic-plastic strength in 1D uniaxial strain (docs/equations.md, strength).

Each particle carries the deviatoric stress ``S = S_xx`` (``S_yy = S_zz = -S/2``) and its
equivalent plastic strain ``eps_p``. With strength on, a rate evaluation (:mod:`.rates`) adds
two phases, and nothing else changes:

- :func:`longitudinal_speed` (after the EOS): ``c_i`` becomes the longitudinal speed
  ``sqrt(c^2 + 4G/(3 rho))`` for every signal-velocity use (dissipation, the cfl step);
- :func:`stress_coefficients` (after the force coefficients): ``p_i`` is the scheme's force
  coefficient of ``P_i - S_i`` in place of ``P_i`` (``sigma = -P + S``; in 1D the momentum
  equation of every scheme is its pressure form with ``P -> P - S``);
- :func:`stress_rates` (after the totals): the stress work ``-S_i/rho_i^2 drho_i|scheme``
  added to ``de_i`` (so ``de|scheme = (P - S)/rho^2 drho|scheme`` pairs with the force
  exactly as ``P`` does), and Hooke's law ``dS_i/dt = (4/3) G_i dv/dx|_i`` with the scheme's
  own velocity gradient ``dv/dx|_i = -drho_i|scheme / rho_i``.

- :func:`artificial_stress` (with the run option ``artificial_stress`` = ``epsilon > 0``, after
  the force pass): Monaghan's artificial stress (Monaghan 2000; Gray, Monaghan & Swift 2001)
  against the tensile instability, ``R_i = epsilon sigma_i/rho_i^2`` where the normal stress
  ``sigma_i = S_i - P_i`` is tensile (``> 0``), else 0, added to the pair force as
  ``m_i dv_i -= sum_j m_i m_j f_ij^n (R_i + R_j) Gbar_ij`` (``Gbar`` the mean of the two
  gradients, ``f_ij = W(r_ij)/W(dx) = exp(1/eta^2 - (r_ij/hbar)^2)`` with ``hbar`` the mean
  ``h``: the Gaussian at the mean spacing ``dx = h/eta``), in the same form for every scheme,
  with the matching work ``de_i += (1/2) sum_j m_j f_ij^n (R_i + R_j) v_ij Gbar_ij`` so that
  momentum and energy stay conserved.

The integrator (:mod:`.integrate`) kicks ``S`` with the other state and applies the von Mises
radial return after each kick: ``|S| <= 2Y/3`` (``sqrt(3 J2) = 3|S|/2 <= Y``); the returned part
``dS`` adds ``|dS|/(2G)`` to ``eps_p``. With strength off the phases are not called: the fluid
path runs the same instructions as before.

Models (``pipeline.config.STRENGTH_MODELS`` codes; parameters in ``STRENGTH_PARAMS`` order):
0 none (``G = 0``, ``S`` stays 0), 1 ``von-mises`` ``(G, Y0)`` (elastic-perfectly plastic),
2 ``steinberg-guinan`` ``(G, Y0, beta, n, Y_max, A)``: ``G = G0 (1 + A P)``,
``Y = min(Y0 (1 + beta eps_p)^n, Y_max) (1 + A P)`` (pressure and work hardening; no thermal
softening, and the compression factor ``eta^(-1/3)`` of Steinberg's form left out), 3
``elastic`` ``(G)``: Hooke's law without yield (``Y = inf``; rubber, the elastic plate and
rings of Gray, Monaghan and Swift 2001).
"""

import math

import numpy as np
from numba import njit

from .schemes import force_coefficient

MODEL_NONE = 0
MODEL_VON_MISES = 1
MODEL_STEINBERG_GUINAN = 2
MODEL_ELASTIC = 3


@njit(cache=True, error_model="numpy")
def shear_modulus(model, par, P):
    """``G`` of one material at pressure ``P`` (``par``: its row of the strength table)."""
    if model == MODEL_NONE:
        return 0.0
    if model == MODEL_STEINBERG_GUINAN:
        return par[0] * max(1.0 + par[5] * P, 0.0)
    return par[0]


@njit(cache=True, error_model="numpy")
def yield_stress(model, par, P, eps_p):
    """``Y`` of one material at pressure ``P`` and plastic strain ``eps_p`` (inf: no strength)."""
    if model == MODEL_NONE or model == MODEL_ELASTIC:
        return math.inf
    if model == MODEL_STEINBERG_GUINAN:
        hard = min(par[1] * (1.0 + par[2] * eps_p) ** par[3], par[4])
        return hard * max(1.0 + par[5] * P, 0.0)
    return par[1]


@njit(cache=True, error_model="numpy")
def von_mises_return(s_eq, y, g):
    """The radial return of every dimension: ``(f, d_eps_p)`` for the equivalent stress
    ``s_eq = sqrt(3 J2)`` of a trial state, yield ``Y`` and shear modulus ``G``: the trial
    deviator is scaled by ``f = Y/s_eq`` when ``s_eq > Y`` (else ``f = 1``), and the
    equivalent plastic strain grows by ``(s_eq - Y)/(3G)`` (in uniaxial strain ``|dS|/(2G)``)."""
    if s_eq > y:
        return y / s_eq, (s_eq - y) / (3.0 * g)
    return 1.0, 0.0


@njit(cache=True, error_model="numpy")
def longitudinal_speed(rho, material, model, spar, P, c, vsig):
    """``c_i -> sqrt(c_i^2 + 4 G_i/(3 rho_i))`` (and ``vsig = c``), after the EOS phase."""
    for i in range(rho.shape[0]):
        k = material[i]
        g = shear_modulus(model[k], spar[k], P[i])
        c[i] = math.sqrt(c[i] * c[i] + 4.0 * g / (3.0 * rho[i]))
        vsig[i] = c[i]


@njit(cache=True, error_model="numpy")
def stress_coefficients(scheme, rho, m, P, om, sxx, pc):
    """The force coefficient of ``P_i - S_i`` (after :func:`.rates.force_coefficients`)."""
    for i in range(rho.shape[0]):
        pc[i] = force_coefficient(scheme, P[i] - sxx[i], rho[i], om[i], m[i])


@njit(cache=True, error_model="numpy")
def stress_rates(rho, material, model, spar, P, drho_s, de_s, de, sxx, dsxx):
    """Stress work in ``de`` and ``de_s``, and ``dS/dt = -(4/3) G drho|scheme / rho``."""
    for i in range(rho.shape[0]):
        k = material[i]
        r = rho[i]
        work = -sxx[i] / (r * r) * drho_s[i]
        de_s[i] += work
        de[i] += work
        dsxx[i] = -4.0 / 3.0 * shear_modulus(model[k], spar[k], P[i]) * drho_s[i] / r


@njit(cache=True, error_model="numpy")
def radial_return(material, model, spar, P, sxx, eps_p, accumulate):
    """Von Mises return ``|S| <= 2Y/3`` in place; with ``accumulate`` the returned part adds
    ``|dS|/(2G)`` to ``eps_p`` (the equivalent plastic strain of uniaxial strain)."""
    for i in range(sxx.shape[0]):
        k = material[i]
        s_max = 2.0 / 3.0 * yield_stress(model[k], spar[k], P[i], eps_p[i])
        s = sxx[i]
        if abs(s) > s_max:
            s_new = s_max if s > 0.0 else -s_max
            if accumulate:
                eps_p[i] += abs(s - s_new) / (2.0 * shear_modulus(model[k], spar[k], P[i]))
            sxx[i] = s_new


@njit(cache=True, error_model="numpy")
def kick_stress(stren, material, P, dt, pred):
    """Half kick ``S += dt/2 dS`` and return (accumulating ``eps_p``); with ``pred`` also the
    kdk prediction ``S_p = S + dt/2 dS``, returned without accumulating."""
    sxx, dsxx, sp = stren.sxx, stren.dsxx, stren.sxx_p
    half = 0.5 * dt
    for i in range(sxx.shape[0]):
        sxx[i] += half * dsxx[i]
    radial_return(material, stren.model, stren.par, P, sxx, stren.eps_p, True)
    if pred:
        for i in range(sxx.shape[0]):
            sp[i] = sxx[i] + half * dsxx[i]
        radial_return(material, stren.model, stren.par, P, sp, stren.eps_p, False)


@njit(cache=True, error_model="numpy")
def yield_ratio(material, model, spar, P, sxx, eps_p, out):
    """``out_i = sqrt(3 J2)/Y = 3|S_i|/(2 Y_i)`` (0 for a material without strength)."""
    for i in range(sxx.shape[0]):
        k = material[i]
        if model[k] == MODEL_NONE:
            out[i] = 0.0
        else:
            out[i] = 1.5 * abs(sxx[i]) / yield_stress(model[k], spar[k], P[i], eps_p[i])


@njit(cache=True, error_model="numpy")
def artificial_stress(params, state, m, rates, work, pairs, sxx):
    """Monaghan's artificial stress on ``rates.dv`` (``m dv``, before the division by ``m``)
    and ``rates.de``: the module docstring's pair sums over the CSR pair list
    (``work.start``, ``pairs.pj`` and the gradient buffers ``pairs.gi, gj``)."""
    x, v, rho, h = state.x, state.v, state.rho, state.h
    P, dv, de = rates.P, rates.dv, rates.de
    start, pj, gi, gj = work.start, pairs.pj, pairs.gi, pairs.gj
    eps, n_exp, inv_eta2 = params.art_eps, params.art_n, 1.0 / (params.eta * params.eta)
    nn = x.shape[0]
    R = np.empty(nn)
    for i in range(nn):
        sig = sxx[i] - P[i]
        R[i] = eps * sig / (rho[i] * rho[i]) if sig > 0.0 else 0.0
    for i in range(nn):
        acc_v = 0.0
        acc_e = 0.0
        for k in range(start[i], start[i + 1]):
            j = pj[k]
            rr = R[i] + R[j]
            if rr == 0.0:
                continue
            hb = 0.5 * (h[i] + h[j])
            q = (x[j] - x[i]) / hb
            f = math.exp(n_exp * (inv_eta2 - q * q))  # f_ij^n
            g = 0.5 * (gi[k] + gj[k])
            t = m[i] * m[j] * f * rr * g
            acc_v -= t
            dv[j] += t
            w = 0.5 * f * rr * (v[i] - v[j]) * g
            acc_e += m[j] * w
            de[j] += m[i] * w
        dv[i] += acc_v
        de[i] += acc_e
