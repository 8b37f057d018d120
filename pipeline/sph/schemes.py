"""The four SPH schemes (spec §2) as one pair loop with the scheme as an integer switch.

Every scheme is written with two per-particle weights, ``d_i`` and ``s_i``:

=============  =======  =========  ======================  ==================================
scheme (code)  ``d_i``  ``s_j``    density estimate        force coefficient ``p_i``
=============  =======  =========  ======================  ==================================
m (0)          1        ``m_j``    ``sum_j m_j W_ij(h_i)``         ``P_i / (Omega_i rho_i^2)``
n (1)          ``m_i``  1          ``m_i sum_j W_ij(h_i)``         ``P_i V_i^2 / Omega_i``
v (2)          rho_i    ``V_j``    ``rho_i sum_j V_j W_ij(h_i)``   ``P_i / Omega_i``
traditional(3) 1        ``m_j``    as m, ``Omega = 1``             ``P_i / rho_i^2``
=============  =======  =========  ======================  ==================================

so that (spec §2 table and accelerations; ``V = m/rho``, ``G_ij(h) = dW_ij(h)/dx_i``)

- estimate       ``rho_i = d_i sum_j s_j W_ij(h_i)`` (self term included),
- ``Omega_i = 1 + h_i/(n rho_i) d_i sum_j s_j dW_ij(h_i)/dh``  (``n = 1``),
- ``drho_i/dt|scheme = (d_i/Omega_i) sum_j s_j v_ij G_ij(h_i)``,
- ``m_i dv_i/dt = -sum_j s_i s_j [p_i G_ij(h_i) + p_j G_ij(h_j)]``,
- ``de_i/dt|scheme = P_i/rho_i^2 drho_i/dt|scheme``,

which reproduces the spec's equations for m, n and v (check: for v, ``s_i s_j p_i = V_i V_j
P_i/Omega_i`` gives ``dv_i = -(1/rho_i) sum_j V_j [...]``). The traditional scheme uses the
averaged gradient ``Gbar_ij`` (``mean``: ``(G_ij(h_i)+G_ij(h_j))/2``; ``hbar``:
``G_ij((h_i+h_j)/2)``) in both its density and force sums, and evolves ``h``.

Not the spec's scheme: traditional with ``own`` (``GRAD_OWN``) uses each particle's own
smoothing length in its own equations (the "gather" form),
``drho_i/dt|scheme = sum_j m_j v_ij G_ij(h_i)`` and
``dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) G_ij(h_i)``. In the symmetric pair loop the
pair's contribution to ``j`` is then ``-m_i (p_i + p_j) G_ji(h_j) = +m_i (p_i + p_j) G_ij(h_j)``
while ``i`` gets ``-m_j (p_i + p_j) G_ij(h_i)``: the pair forces cancel only where
``h_i = h_j``, so momentum (and energy) are not conserved. It is kept to compare with the
paper's "traditional schemes fluctuate at 0.2 % of momentum" (docs/aggregate.md, beyond (a)).

Departures from the printed paper (all as in the spec): the second gradient of each
acceleration is at ``h_j`` (eqs. 19, 21 print ``h_i``), ``Omega_i`` not ``Omega_j`` in eqs.
(16)-(17), the n-scheme estimate has no ``m_j`` (eq. 2), ``dh/dt = -h/(n rho) drho/dt`` (not
``eta``).

Cost: one ``exp`` per side of a pair (``W(r, h_i)``, ``W(r, h_j)``) in a symmetric pass over
``j > i`` that also accumulates the Omega sums, the scheme's density rate and all the
dissipation; the gradients are kept in a pair buffer for the force pass, which needs the
finished Omegas. (Traditional with ``hbar`` costs one more ``exp`` per pair.)
"""

import math

import numpy as np
from numba import njit

from .dissipation import pair_dissipation
from .eos import pressure, sound_speed2
from .kernel import INV_SQRT_PI, kernel_wq
from .neighbours import build_pairs

# scheme codes: the same as pipeline.config.SCHEME_CODE (a test checks they agree)
SCHEME_M = 0
SCHEME_N = 1
SCHEME_V = 2
SCHEME_TRADITIONAL = 3
# traditional gradient average: pipeline.config.GRADIENT_AVERAGE_CODE
GRAD_MEAN = 0
GRAD_HBAR = 1
GRAD_OWN = 2  # not the spec's: each particle's own h, not momentum-conserving (docstring)

# status codes returned by the kernels; pipeline.solver formats the one-line reason
OK = 0
NONFINITE = 1
RHO_NONPOSITIVE = 2
C2_NONPOSITIVE = 3
ORDER_SWAP = 4
H_NONPOSITIVE = 5


@njit(cache=True)
def scheme_weights(scheme, m_i, rho_i):
    """``(d_i, s_i)`` of the module docstring's table."""
    if scheme == SCHEME_N:
        return m_i, 1.0
    elif scheme == SCHEME_V:
        return rho_i, m_i / rho_i
    return 1.0, m_i


@njit(cache=True)
def _isfinite(a):
    return a - a == 0.0


# --------------------------------------------------------------------------------------------
# Reference forms (tests, diagnostics): brute-force sums over sorted particles
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def _estimate_and_dh(scheme, x, m, rho, h, q_max, est, dsum):
    n = x.shape[0]
    for i in range(n):
        d_i, s_i = scheme_weights(scheme, m[i], rho[i])
        w_sum = 0.0
        dh_sum = 0.0
        inv_h = 1.0 / h[i]
        for j in range(n):
            r = abs(x[i] - x[j])
            d_j, s_j = scheme_weights(scheme, m[j], rho[j])
            w, q2 = kernel_wq(r, inv_h, q_max)
            w_sum += s_j * w
            dh_sum += s_j * w * (2.0 * q2 - 1.0) * inv_h
        est[i] = d_i * w_sum
        dsum[i] = d_i * dh_sum


@njit(cache=True)
def density_estimate(scheme_code, x, m, rho, h, q_max):
    """The scheme's density estimate at the given ``h`` (spec §2 table; self term included).

    m and traditional: ``sum_j m_j W_ij(h_i)``; n: ``m_i sum_j W_ij(h_i)``;
    v: ``rho_i sum_j W_ij(h_i) m_j / rho_j`` (uses the given ``rho``).
    """
    n = x.shape[0]
    est = np.empty(n)
    dsum = np.empty(n)
    _estimate_and_dh(scheme_code, x, m, rho, h, q_max, est, dsum)
    return est


@njit(cache=True)
def omega(scheme_code, x, m, rho, h, q_max):
    """``Omega_i = 1 + h_i/(n rho_i) d_i sum_j s_j dW_ij(h_i)/dh`` (spec §2; 1 for traditional)."""
    n = x.shape[0]
    est = np.empty(n)
    dsum = np.empty(n)
    out = np.ones(n)
    if scheme_code == SCHEME_TRADITIONAL:
        return out
    _estimate_and_dh(scheme_code, x, m, rho, h, q_max, est, dsum)
    for i in range(n):
        out[i] = 1.0 + h[i] / rho[i] * dsum[i]
    return out


# --------------------------------------------------------------------------------------------
# The rate evaluation used by the integrators
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def compute_rates(scheme, grad_avg, eta, q_max, alpha_p, alpha_v, beta_v, alpha_e,
                  x, v, rho, e, h, m, material, mat_kind, mat_par,
                  P, c, om, drho, dv, de, dh, drho_s, de_s,
                  inv_h, sw, dw, pc, fwd, reach, start, pj, gi, gj, gb):
    """Rates of change of ``(rho, v, e, h)`` at the state ``(x, v, rho, e, h)``.

    ``x`` must be strictly increasing. For m, n, v ``h`` is overwritten with ``eta m/rho``
    (spec §1); for traditional it is read. Outputs: ``P``, ``c``, ``om`` (Omega), ``drho``,
    ``dv``, ``de``, ``dh`` (total rates, dissipation included), ``drho_s``, ``de_s`` (the
    scheme's non-dissipative parts). ``inv_h, sw, dw, pc`` (float64[N]), ``fwd, reach``
    (int64[N]), ``start`` (int64[N+1]) are scratch; ``pj, gi, gj, gb`` the pair buffers.

    Returns ``(status, particle, pj, gi, gj, gb)``: status ``OK`` or the first failure found
    (``NONFINITE``, ``RHO_NONPOSITIVE``, ``C2_NONPOSITIVE``, ``H_NONPOSITIVE``) with the index
    of the particle; the buffers are returned because they may have been grown.
    """
    n = x.shape[0]
    trad = scheme == SCHEME_TRADITIONAL
    # ---- per particle: checks, h, weights, self terms -------------------------------------
    for i in range(n):
        if not (_isfinite(x[i]) and _isfinite(v[i]) and _isfinite(rho[i]) and _isfinite(e[i])):
            return NONFINITE, i, pj, gi, gj, gb
        if not rho[i] > 0.0:
            return RHO_NONPOSITIVE, i, pj, gi, gj, gb
        if not trad:
            h[i] = eta * m[i] / rho[i]
        elif not _isfinite(h[i]):
            return NONFINITE, i, pj, gi, gj, gb
        elif not h[i] > 0.0:
            return H_NONPOSITIVE, i, pj, gi, gj, gb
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

    # ---- EOS, one material at a time: the parameter row (an array view, whose reference
    # counting would cost more than the EOS itself) is taken once per material, not per particle
    for k in range(mat_kind.shape[0]):
        kind = mat_kind[k]
        row = mat_par[k]
        for i in range(n):
            if material[i] == k:
                P[i] = pressure(kind, row, rho[i], e[i])
                c[i] = sound_speed2(kind, row, rho[i], e[i])  # c^2 for now
    for i in range(n):
        if not c[i] > 0.0:
            return C2_NONPOSITIVE, i, pj, gi, gj, gb
        c[i] = math.sqrt(c[i])

    npairs, pj = build_pairs(x, inv_h, q_max, fwd, reach, start, pj)
    # grow the gradient buffers with the pair list (gb is only used by traditional/hbar)
    if gi.shape[0] < pj.shape[0]:
        gi = np.empty(pj.shape[0])
        gj = np.empty(pj.shape[0])
    hbar_mode = trad and grad_avg == GRAD_HBAR
    # own_mode: traditional with each particle's own h (not the spec's; module docstring). Its
    # density sums are those of the m-scheme branch (s = m for traditional); avg_mode marks
    # the spec's averaged-gradient forms and is the same flag as trad for mean and hbar
    own_mode = trad and grad_avg == GRAD_OWN
    avg_mode = trad and not own_mode
    if hbar_mode and gb.shape[0] < pj.shape[0]:
        gb = np.empty(pj.shape[0])

    # ---- pass 1, symmetric over j > i: kernels, Omega sums, drho|scheme, dissipation -----
    # accumulators: om (Omega sums), drho_s (scheme density sums), drho (mass flux),
    # dv (m_i dv_i, viscous part), de (dissipative de)
    for i in range(n):
        xi = x[i]
        vi = v[i]
        ri = rho[i]
        ci = c[i]
        pi = P[i]
        ei = e[i]
        mi = m[i]
        si = sw[i]
        ihi = inv_h[i]
        acc_om = 0.0
        acc_rho = 0.0
        acc_flux = 0.0
        acc_mdv = 0.0
        acc_de = 0.0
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
            # dissipation (spec §3): xhat_ij = -1, F = -(G_i + G_j)/2, w_ij = -v_ij
            F = -0.5 * (g_i + g_j)
            t_rho, q_v, t_heat, t_cond = pair_dissipation(
                alpha_p, alpha_v, beta_v, alpha_e, F, vij, -vij,
                0.5 * (ri + rho[j]), 0.5 * (ci + c[j]), pi - P[j], ei - e[j])
            acc_flux += mj * t_rho
            drho[j] -= mi * t_rho
            fv = mi * mj * q_v * vij
            acc_mdv += fv
            dv[j] -= fv
            acc_de += mj * (t_heat + t_cond)
            de[j] += mi * (t_heat - t_cond)
        om[i] += acc_om
        drho_s[i] += acc_rho
        drho[i] += acc_flux
        dv[i] += acc_mdv
        de[i] += acc_de

    # ---- per particle: Omega, drho|scheme, force coefficient -----------------------------
    for i in range(n):
        if trad:
            om[i] = 1.0
            pc[i] = P[i] / (rho[i] * rho[i])
        else:
            om[i] = 1.0 + h[i] / rho[i] * dw[i] * om[i]
            drho_s[i] = dw[i] / om[i] * drho_s[i]
            if scheme == SCHEME_M:
                pc[i] = P[i] / (om[i] * rho[i] * rho[i])
            elif scheme == SCHEME_N:
                vol = m[i] / rho[i]
                pc[i] = P[i] * vol * vol / om[i]
            else:
                pc[i] = P[i] / om[i]

    # ---- pass 2: pressure forces from the pair buffer ------------------------------------
    for i in range(n):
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

    # ---- totals ------------------------------------------------------------------------
    for i in range(n):
        dv[i] = dv[i] / m[i]
        de_s[i] = P[i] / (rho[i] * rho[i]) * drho_s[i]
        de[i] += de_s[i]
        drho[i] += drho_s[i]
        if trad:
            # dh/dt = -h/(n rho) drho/dt (spec §2), with the total drho so that h rho stays
            # eta m as for the other schemes
            dh[i] = -h[i] / rho[i] * drho[i]
        else:
            dh[i] = 0.0
        if not (_isfinite(dv[i]) and _isfinite(drho[i]) and _isfinite(de[i]) and _isfinite(om[i])):
            return NONFINITE, i, pj, gi, gj, gb
    return OK, -1, pj, gi, gj, gb
