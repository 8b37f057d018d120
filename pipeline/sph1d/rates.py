"""One rate evaluation, ``f(state)``, in phases of a page each (docs/equations.md: rates,
dissipation; the schemes' table is in :mod:`.schemes`).

:func:`compute_rates` runs, in order:

1. :func:`prepare`: the state checks, ``h = eta m/rho`` (m, n, v; read for traditional),
   ``1/h``, the scheme's weights ``d_i, s_i``, the self terms of the Omega sums, zeroed sums;
2. :func:`equation_of_state`: ``P`` and ``c`` per material, the check ``c^2 > 0``;
3. :func:`pair_list`: the CSR pair list ``j > i`` (:mod:`.neighbours`), buffers grown to fit;
4. :func:`pair_pass`: one symmetric pass over the pairs: ``W(r, h_i)``, ``W(r, h_j)`` (one
   ``exp`` each), the Omega sums, the scheme's density sums, all the dissipation
   (:mod:`.dissipation`), the signal velocities; the gradients go to the pair buffers;
5. :func:`force_coefficients`: ``Omega_i``, ``drho_i|scheme``, the force coefficient ``p_i``;
6. :func:`force_pass`: the pressure forces from the pair buffers (they need every ``Omega``);
7. :func:`totals`: ``dv = (m dv)/m``, ``de|scheme``, the totals, ``dh`` (traditional), the
   final finiteness check.

Every phase takes the grouped arguments of :mod:`.state` and returns a status code with the
index of the first failing particle (``-1`` when ``OK``). The order of every floating-point sum
is fixed (pairs in CSR order, ``i``'s partners accumulated in a local then added), so a result
does not depend on how the phases are compiled.
"""

import math

import numpy as np
from numba import njit

from ..sph.dimension import h_from_density, h_rate, omega_from_sum
from ..sph.dissipation import limited_jump, pair_dissipation
from ..sph.eos import eval_material
from .kernel import INV_SQRT_PI, NDIM, kernel_wq
from .neighbours import build_pairs
from ..sph.strength import artificial_stress, longitudinal_speed, stress_coefficients, stress_rates
from ..sph.schemes import (GRAD_HBAR, GRAD_OWN, SCHEME_TRADITIONAL, force_coefficient, scheme_density_rate,
                      scheme_energy_rate, scheme_weights)
from .boundaries import (check_period, copy_ghost_coefficients, gather, ghost_counts, ghost_layout,
                         has_ghosts, scatter_real)
from .state import (C2_NONPOSITIVE, EXT_F_ROWS, EXT_I_ROWS, H_NONPOSITIVE, NONFINITE, OK,
                    RHO_NONPOSITIVE, Materials, Pairs, Rates, State, Work, isfinite)


@njit(cache=True)
def gradient_modes(params):
    """``(avg, hbar, own)``: the traditional scheme's averaged gradient (``mean`` or ``hbar``),
    its ``hbar`` form, and the non-conservative ``own`` form (see :mod:`.schemes`)."""
    trad = params.scheme == SCHEME_TRADITIONAL
    own = trad and params.grad_avg == GRAD_OWN
    return trad and not own, trad and params.grad_avg == GRAD_HBAR, own


@njit(cache=True)
def compute_rates(params, state, m, mats, rates, work, pairs, stren, sxx):
    """Rates of change of ``(rho, v, e, h)`` at ``state`` (``x`` strictly increasing); with
    ``stren.on`` also ``stren.dsxx``, at the deviatoric stress ``sxx`` (:mod:`.strength`).

    For m, n, v ``state.h`` is overwritten with ``eta m/rho`` (docs/equations.md); for
    traditional it is read. Fills every field of ``rates``; ``work`` is scratch. Returns
    ``(status, particle, pairs)``: ``OK`` or the first failure found (``NONFINITE``,
    ``RHO_NONPOSITIVE``, ``C2_NONPOSITIVE``, ``H_NONPOSITIVE``, ``PERIOD_SHORT``) with the
    particle's index, and the pair buffers (new arrays when they had to grow). With walls or
    periodic ends the phases run on the particles and their ghosts (:func:`ghost_rates`).
    """
    if has_ghosts(params):
        return ghost_rates(params, state, m, mats, rates, work, pairs, stren, sxx)
    if stren.on:
        return free_rates_strength(params, state, m, mats, rates, work, pairs, stren, sxx)
    return free_rates(params, state, m, mats, rates, work, pairs)


@njit(cache=True)
def free_rates(params, state, m, mats, rates, work, pairs):
    """:func:`compute_rates` without ghosts: the seven phases on ``state``."""
    st, i = prepare(params, state, m, rates, work)
    if st != OK:
        return st, i, pairs
    st, i = equation_of_state(state, mats, rates)
    if st != OK:
        return st, i, pairs
    pairs = pair_list(params, state, work, pairs)
    pair_pass(params, state, m, rates, work, pairs)
    force_coefficients(params, state, m, rates, work)
    force_pass(params, rates, work, pairs)
    st, i = totals(params, state, m, rates)
    return st, i, pairs


@njit(cache=True)
def free_rates_strength(params, state, m, mats, rates, work, pairs, stren, sxx):
    """:func:`free_rates` with the strength phases of :mod:`.strength` (a separate function,
    so that the fluid path is exactly the code it was before)."""
    st, i = prepare(params, state, m, rates, work)
    if st != OK:
        return st, i, pairs
    st, i = equation_of_state(state, mats, rates)
    if st != OK:
        return st, i, pairs
    longitudinal_speed(state.rho, mats.material, stren.model, stren.par, rates.P, rates.c, rates.vsig)
    pairs = pair_list(params, state, work, pairs)
    pair_pass(params, state, m, rates, work, pairs)
    force_coefficients(params, state, m, rates, work)
    stress_coefficients(params.scheme, state.rho, m, rates.P, rates.om, sxx, work.pc)
    force_pass(params, rates, work, pairs)
    if params.art_eps > 0.0:
        artificial_stress(params, state, m, rates, work, pairs, sxx)
    st, i = totals(params, state, m, rates)
    stress_rates(state.rho, mats.material, stren.model, stren.par, rates.P, rates.drho_s,
                 rates.de_s, rates.de, sxx, stren.dsxx)
    return st, i, pairs


@njit(cache=True)
def ghost_rates(params, state, m, mats, rates, work, pairs, stren, sxx):
    """:func:`compute_rates` with walls or periodic ends (:mod:`.boundaries`): the checks and
    ``h`` on the real particles, then the phases on the extended array (ghosts around the
    real particles; a ghost's Omega and force coefficient copied from its source), and the
    real particles' rates copied back. A failure names the real particle (a ghost's source).
    The extended arrays are rows of ``work.ext_f, ext_i`` when they fit (allocated once per
    chunk, :func:`.state.new_work`), else new arrays."""
    n = state.x.shape[0]
    st, i = prepare(params, state, m, rates, work)
    if st != OK:
        return st, i, pairs
    st, i = check_period(params, state.h)
    if st != OK:
        return st, i, pairs
    nl, nr = ghost_counts(params, state.x, state.h)
    ne = nl + n + nr
    xf, xi = work.ext_f, work.ext_i
    if ne > xf.shape[1]:
        xf = np.empty((EXT_F_ROWS, ne))
        xi = np.empty((EXT_I_ROWS, ne + 1), dtype=np.int64)
    src = xi[0, :ne]
    ext = State(xf[0, :ne], xf[1, :ne], xf[2, :ne], xf[3, :ne], xf[4, :ne])
    ghost_layout(params, state.x, nl, src, ext.x, xf[5, :ne])
    me = xf[6, :ne]
    mats_e = Materials(xi[1, :ne], mats.kind, mats.par)
    gather(state, m, mats.material, src, xf[5, :ne], ext, me, mats_e.material)
    # every field is written by the phases before it is read (prepare zeroes the sums)
    rates_e = Rates(xf[7, :ne], xf[8, :ne], xf[9, :ne], xf[10, :ne], xf[11, :ne], xf[12, :ne],
                    xf[13, :ne], xf[14, :ne], xf[15, :ne], xf[16, :ne])
    work_e = Work(xf[17, :ne], xf[18, :ne], xf[19, :ne], xf[20, :ne], xi[2, :ne], xi[3, :ne],
                  xi[4, :ne + 1], xf[:0], xi[:0])
    st, i = prepare(params, ext, me, rates_e, work_e)
    if st == OK:
        st, i = equation_of_state(ext, mats_e, rates_e)
    if st != OK:
        return st, src[i], pairs
    sxx_e, dsxx_e = ghost_stress(stren, sxx, src, ne)
    if stren.on:
        longitudinal_speed(ext.rho, mats_e.material, stren.model, stren.par, rates_e.P,
                           rates_e.c, rates_e.vsig)
    pairs = pair_list(params, ext, work_e, pairs)
    pair_pass(params, ext, me, rates_e, work_e, pairs)
    force_coefficients(params, ext, me, rates_e, work_e)
    if stren.on:
        stress_coefficients(params.scheme, ext.rho, me, rates_e.P, rates_e.om, sxx_e, work_e.pc)
    copy_ghost_coefficients(nl, n, src, rates_e.om, work_e.pc)
    force_pass(params, rates_e, work_e, pairs)
    if stren.on and params.art_eps > 0.0:
        artificial_stress(params, ext, me, rates_e, work_e, pairs, sxx_e)
    st, i = totals(params, ext, me, rates_e)
    if stren.on:
        stress_rates(ext.rho, mats_e.material, stren.model, stren.par, rates_e.P, rates_e.drho_s,
                     rates_e.de_s, rates_e.de, sxx_e, dsxx_e)
        stren.dsxx[:] = dsxx_e[nl:nl + n]
    scatter_real(rates_e, nl, rates)
    return st, (src[i] if i >= 0 else -1), pairs


@njit(cache=True)
def ghost_stress(stren, sxx, src, ne):
    """``(sxx_e, dsxx_e)``: the deviatoric stress of the extended array (a ghost's copied from
    its source: ``S_xx`` is even under the wall's mirror and unchanged by a period) and room
    for its rate; empty when strength is off."""
    if not stren.on:
        return sxx[:0], sxx[:0]
    sxx_e = np.empty(ne)
    for k in range(ne):
        sxx_e[k] = sxx[src[k]]
    return sxx_e, np.empty(ne)


@njit(cache=True)
def prepare(params, state, m, rates, work):
    """Phase 1: checks, ``h``, ``1/h``, weights, the Omega self terms, zeroed accumulators."""
    x, v, rho, e, h = state.x, state.v, state.rho, state.e, state.h
    om, drho_s, drho, dv, de = rates.om, rates.drho_s, rates.drho, rates.dv, rates.de
    inv_h, sw, dw = work.inv_h, work.sw, work.dw
    scheme = params.scheme
    eta = params.eta
    trad = scheme == SCHEME_TRADITIONAL
    for i in range(x.shape[0]):
        if not (isfinite(x[i]) and isfinite(v[i]) and isfinite(rho[i]) and isfinite(e[i])):
            return NONFINITE, i
        if not rho[i] > 0.0:
            return RHO_NONPOSITIVE, i
        if not trad:
            h[i] = h_from_density(NDIM, eta, m[i], rho[i])
        elif not isfinite(h[i]):
            return NONFINITE, i
        elif not h[i] > 0.0:
            return H_NONPOSITIVE, i
        inv_h[i] = 1.0 / h[i]
        d_i, s_i = scheme_weights(scheme, m[i], rho[i])
        dw[i] = d_i
        sw[i] = s_i
        # self term of sum_j s_j dW_ij(h_i)/dh: W(0, h) (2*0 - 1)/h
        om[i] = -s_i * INV_SQRT_PI * inv_h[i] * inv_h[i]
        drho_s[i] = 0.0
        drho[i] = 0.0
        dv[i] = 0.0
        de[i] = 0.0
    return OK, -1


@njit(cache=True)
def equation_of_state(state, mats, rates):
    """Phase 2: ``P``, ``c`` (and ``vsig = c``, raised by the pair pass); fails on ``c^2 <= 0``.

    One material at a time (:func:`.eos.eval_material`): the parameter row (an array view,
    whose reference counting would cost more than the EOS itself) is taken once per material,
    and the EOS kind is dispatched once per material, outside the particle loop.
    """
    rho, e = state.rho, state.e
    material, kinds, table = mats.material, mats.kind, mats.par
    P, c, vsig = rates.P, rates.c, rates.vsig
    n = rho.shape[0]
    for k in range(kinds.shape[0]):
        eval_material(kinds[k], table[k], k, material, rho, e, P, c)  # c^2 for now
    for i in range(n):
        if not c[i] > 0.0:
            return C2_NONPOSITIVE, i
        c[i] = math.sqrt(c[i])
        vsig[i] = c[i]
    return OK, -1


@njit(cache=True)
def pair_list(params, state, work, pairs):
    """Phase 3: the pair list of ``state.x`` into ``work.start`` and ``pairs.pj``; returns the
    :data:`.state.Pairs`, with the gradient buffers grown to the list (``gb``: hbar only)."""
    npairs, pj = build_pairs(state.x, work.inv_h, params.q_max, work.fwd, work.reach,
                             work.start, pairs.pj)
    gi, gj, gb = pairs.gi, pairs.gj, pairs.gb
    if gi.shape[0] < pj.shape[0]:
        gi = np.empty(pj.shape[0])
        gj = np.empty(pj.shape[0])
    if gradient_modes(params)[1] and gb.shape[0] < pj.shape[0]:
        gb = np.empty(pj.shape[0])
    return Pairs(pj, gi, gj, gb)


@njit(cache=True)
def pair_pass(params, state, m, rates, work, pairs):
    """Phase 4, symmetric over ``j > i``: kernels, Omega sums, ``drho|scheme``, dissipation.

    Accumulates ``om`` (Omega sums), ``drho_s`` (the scheme's density sums), ``drho`` (mass
    flux), ``dv`` (``m_i dv_i``, viscous part), ``de`` (dissipative ``de``), and raises ``vsig``
    to ``max_j vsig_ij``, ``vsig_ij = cbar - beta_v min(w_ij, 0)/2``. Writes the gradients
    ``G_ij(h_i), G_ij(h_j)`` (and ``G_ij(hbar)``) to the pair buffers.
    """
    x, v, rho, e, h = state.x, state.v, state.rho, state.e, state.h
    P, c, om, vsig = rates.P, rates.c, rates.om, rates.vsig
    drho_s, drho, dv, de = rates.drho_s, rates.drho, rates.dv, rates.de
    inv_h, sw, start = work.inv_h, work.sw, work.start
    pj, gi, gj, gb = pairs.pj, pairs.gi, pairs.gj, pairs.gb
    q_max, beta_v = params.q_max, params.beta_v
    avg_mode, hbar_mode, _ = gradient_modes(params)
    for i in range(x.shape[0]):
        xi, vi, ri, ci, pi, ei, mi = x[i], v[i], rho[i], c[i], P[i], e[i], m[i]
        si = sw[i]
        ihi = inv_h[i]
        acc_om = 0.0
        acc_rho = 0.0
        acc_flux = 0.0
        acc_mdv = 0.0
        acc_de = 0.0
        acc_vs = 0.0
        for k in range(start[i], start[i + 1]):
            j = pj[k]
            r = x[j] - xi
            ihj = inv_h[j]
            wi, qi2 = kernel_wq(r, ihi, q_max)
            wj, qj2 = kernel_wq(r, ihj, q_max)
            # G_ij(h) = dW_ij(h)/dx_i = -2 (x_i - x_j)/h^2 W = 2 r/h^2 W >= 0 (x_i < x_j)
            g_i = 2.0 * r * ihi * ihi * wi
            g_j = 2.0 * r * ihj * ihj * wj
            gi[k] = g_i
            gj[k] = g_j
            sj = sw[j]
            mj = m[j]
            acc_om += sj * wi * (2.0 * qi2 - 1.0) * ihi
            om[j] += si * wj * (2.0 * qj2 - 1.0) * ihj
            vij = vi - v[j]
            if avg_mode:
                if hbar_mode:
                    hb = 0.5 * (h[i] + h[j])
                    wb, qb2 = kernel_wq(r, 1.0 / hb, q_max)
                    g_b = 2.0 * r / (hb * hb) * wb
                    gb[k] = g_b
                else:
                    g_b = 0.5 * (g_i + g_j)
                acc_rho += mj * vij * g_b
                drho_s[j] += mi * vij * g_b
            else:
                # drho_i: s_j v_ij G_ij(h_i); drho_j: s_i v_ji G_ji(h_j) = s_i v_ij G_ij(h_j)
                # (m, n, v; and traditional with own h, s = m)
                acc_rho += sj * vij * g_i
                drho_s[j] += si * vij * g_j
            # dissipation (docs/equations.md): xhat_ij = -1, F = -(G_i + G_j)/2, w_ij = -v_ij
            # (so w_ij xhat_ij = v_ij)
            F = -0.5 * (g_i + g_j)
            cbar = 0.5 * (ci + c[j])
            inv_rc = 1.0 / (0.5 * (ri + rho[j]) * cbar)
            t_rho, q_v, t_heat, t_cond, vs = pair_dissipation(
                params.alpha_p, params.alpha_v, beta_v, params.alpha_e, F, -vij, cbar, inv_rc,
                limited_jump(pi - P[j], params.flux_limit, ri, ci, rho[j], c[j]), ei - e[j])
            acc_flux += mj * t_rho
            drho[j] -= mi * t_rho
            fv = mi * mj * q_v * vij
            acc_mdv += fv
            dv[j] -= fv
            acc_de += mj * (t_heat + t_cond)
            de[j] += mi * (t_heat - t_cond)
            acc_vs = max(acc_vs, vs)
            vsig[j] = max(vsig[j], vs)
        om[i] += acc_om
        drho_s[i] += acc_rho
        drho[i] += acc_flux
        dv[i] += acc_mdv
        de[i] += acc_de
        vsig[i] = max(vsig[i], acc_vs)


@njit(cache=True)
def force_coefficients(params, state, m, rates, work):
    """Phase 5: ``Omega_i`` from its sum, ``drho_i|scheme = d_i/Omega_i sum``, and ``p_i``."""
    rho, h = state.rho, state.h
    om, drho_s, P = rates.om, rates.drho_s, rates.P
    dw, pc = work.dw, work.pc
    scheme = params.scheme
    trad = scheme == SCHEME_TRADITIONAL
    for i in range(rho.shape[0]):
        if trad:
            om[i] = 1.0
        else:
            om[i] = omega_from_sum(NDIM, h[i], rho[i], dw[i], om[i])
            drho_s[i] = scheme_density_rate(dw[i], om[i], drho_s[i])
        pc[i] = force_coefficient(scheme, P[i], rho[i], om[i], m[i])


@njit(cache=True)
def force_pass(params, rates, work, pairs):
    """Phase 6: ``m_i dv_i -= sum_j s_i s_j (p_i G_ij(h_i) + p_j G_ij(h_j))`` from the pair
    buffers (the averaged gradient for traditional; ``own``: see :mod:`.schemes`)."""
    dv = rates.dv
    sw, pc, start = work.sw, work.pc, work.start
    pj, gi, gj, gb = pairs.pj, pairs.gi, pairs.gj, pairs.gb
    avg_mode, hbar_mode, own_mode = gradient_modes(params)
    for i in range(dv.shape[0]):
        si = sw[i]
        pci = pc[i]
        acc = 0.0
        if avg_mode:
            for k in range(start[i], start[i + 1]):
                j = pj[k]
                g_b = gb[k] if hbar_mode else 0.5 * (gi[k] + gj[k])
                f = si * sw[j] * (pci + pc[j]) * g_b
                acc -= f
                dv[j] += f
        elif own_mode:
            # m_i dv_i -= m_i m_j (p_i + p_j) G_ij(h_i); m_j dv_j -= m_j m_i (p_i + p_j) G_ji(h_j)
            # with G_ji(h_j) = -G_ij(h_j): not antisymmetric unless h_i = h_j
            for k in range(start[i], start[i + 1]):
                j = pj[k]
                f = si * sw[j] * (pci + pc[j])
                acc -= f * gi[k]
                dv[j] += f * gj[k]
        else:
            for k in range(start[i], start[i + 1]):
                j = pj[k]
                f = si * sw[j] * (pci * gi[k] + pc[j] * gj[k])
                acc -= f
                dv[j] += f
        dv[i] += acc


@njit(cache=True)
def totals(params, state, m, rates):
    """Phase 7: ``dv = (m dv)/m``, ``de|scheme = P/rho^2 drho|scheme``, totals, ``dh``; fails
    on a non-finite rate."""
    rho, h = state.rho, state.h
    drho, dv, de, dh = rates.drho, rates.dv, rates.de, rates.dh
    drho_s, de_s, P, om = rates.drho_s, rates.de_s, rates.P, rates.om
    trad = params.scheme == SCHEME_TRADITIONAL
    for i in range(rho.shape[0]):
        dv[i] = dv[i] / m[i]
        de_s[i] = scheme_energy_rate(P[i], rho[i], drho_s[i])
        de[i] += de_s[i]
        drho[i] += drho_s[i]
        if trad:
            dh[i] = h_rate(NDIM, h[i], rho[i], drho[i])
        else:
            dh[i] = 0.0
        if not (isfinite(dv[i]) and isfinite(drho[i]) and isfinite(de[i]) and isfinite(om[i])):
            return NONFINITE, i
    return OK, -1
