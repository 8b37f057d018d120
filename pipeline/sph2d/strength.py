"""Elastic-plastic strength in 2D plane strain (docs/equations.md, strength in two dimensions).

Each particle carries the deviatoric stress ``S_xx, S_xy, S_yy`` (``S_zz = -(S_xx + S_yy)``)
and its equivalent plastic strain ``eps_p``. With strength on, :func:`evaluate_strength`
runs the passes of :func:`pipeline.sph2d.rates.evaluate` unchanged and adds:

- after the EOS (:func:`longitudinal_speed`): ``c_i -> sqrt(c_i^2 + 4 G_i/(3 rho_i))`` for
  every signal-velocity use (dissipation, the cfl step);
- after the density pass (:func:`pass_strain`): with ``a_i = W_ij(h_i)/h_i^2`` (the weights
  of the row, ``G_ij(h_i) = -2 a_i r_ij``) and the scheme's volume weights ``s_j``, the
  matrices ``N_i = 2 sum_j s_j a_i r_ij (x) r_ij`` and ``K_i = 2 sum_j s_j a_i v_ij (x) r_ij``;
  the velocity gradient ``L_i = K_i B_i`` with ``B_i = N_i^{-1}`` (the scheme's own gradient
  estimate ``-(d_i/(rho_i Omega_i)) sum_j s_j v_ij (x) G_ij(h_i)`` normalised so that a
  linear velocity field is differentiated exactly; ``B_i = 0`` where ``N_i`` is singular,
  ``det N_i <= DET_MIN (tr N_i / 2)^2``); the per-slot matrix ``T_i = V_i S_i B_i``
  (``V_i = m_i/rho_i``), copied to the mirror ghosts with the off-diagonal terms reversed
  for an odd number of mirrors;
- after the force pass (:func:`pass_stress`): the deviatoric pair force
  ``m_i dv_i += sum_j [s_j T_i G_ij(h_i) + s_i T_j G_ij(h_j)]``, the stress work
  ``de_i += S_i : L_i / rho_i`` (also in ``de|scheme``), Hooke's law with the Jaumann terms
  ``dS/dt = 2 G (D - tr(D)/3 I) + W S - S W`` (``D, W`` the symmetric and antisymmetric parts
  of ``L_i``), and the cfl step with the total acceleration.

The pair force is the one that makes ``sum_i m_i de_i/dt = -sum_i v_i . m_i dv_i/dt`` for
the stress work above (power balance), so energy is conserved by the semi-discrete
equations; it is pair-antisymmetric (linear momentum), and its torque is
``sum_i eps : (T_i N_i) = sum_i V_i eps : S_i = 0`` (``S`` symmetric): angular momentum is
conserved to round-off too, which the unnormalised gradient would not give.

:func:`advance_strength` is :func:`pipeline.sph2d.integrate.advance` with the stress kicked
beside the other state (held particles as there: :func:`pipeline.sph2d.integrate.hold`;
:func:`kick_stress`: kdk's prediction ``S_p`` returned without
accumulating ``eps_p``) and the von Mises radial return after each kick
(:func:`pipeline.sph.strength.von_mises_return` with ``sqrt(3 J2)``, ``J2 = (S_xx^2 +
S_yy^2 + S_zz^2)/2 + S_xy^2``). Without strength none of this is called.

The neighbour rebuild re-sorts the particles (``Const.order``); the stress arrays follow
through the permutation recovered from the orders before and after (:func:`follow_sort`).
"""

from collections import namedtuple
import math

import numpy as np
from numba import njit, prange

from pipeline.sph.strength import shear_modulus, von_mises_return, yield_stress
from pipeline.sph.timestep import particle_step

from .integrate import _kick, _kick_drift, choose_dt, diagnostics, _fail, hold
from .neighbours import list_valid, min_image, rebuild, refresh_ghosts
from .kernel import kernel_wq2
from .rates import _finite, box_geometry, copy_ghost_pc, first_failure, pass_density, pass_force, prepare
from .state import (CFL, DT_INVALID, FIXED, FS_T, FS_T_TARGET, IV_DIAG_ROWS, IV_HAVE_RATES,
                    IV_HELD, IV_MAX_STEPS, IV_REBUILD, IV_STATUS, IV_STEP, IV_TARGET_STEP, KDK, NONFINITE,
                    OK, QC, QH, QIH, QM, QP, QRHO, QSW, QVX, QVY, QX, QY, SCHEME_TRADITIONAL,
                    State)

#: the strength state of a 2D run: the strength table ``model par`` (per material), the
#: deviatoric stress ``sxx sxy syy``, ``eps_p``, the kdk prediction ``pxx pxy pyy``, the
#: rates ``dxx dxy dyy``, the velocity gradient ``lxx lxy lyx lyy`` (``l_ab = dv_a/dx_b``) and
#: ``art = (epsilon, n, eta)`` of the artificial stress (``epsilon = 0``: off)
Stress2 = namedtuple("Stress2", "model par sxx sxy syy eps_p pxx pxy pyy dxx dxy dyy "
                     "lxx lxy lyx lyy art")

#: ``N_i`` counts as singular below this ``det N / (tr N / 2)^2`` (1 for an isotropic
#: neighbourhood; a particle whose neighbours lie on a line gives 0)
DET_MIN = 1e-3


def new_stress(model, par, sxx, sxy, syy, eps_p, art=(0.0, 4.0, 1.2)):
    """The :data:`Stress2` of ``n = len(sxx)`` particles (the four state arrays used in place);
    ``art = (epsilon, n, eta)``: the artificial stress (``epsilon = 0``: off)."""
    n = sxx.shape[0]
    z = [np.zeros(n) for _ in range(10)]
    return Stress2(np.ascontiguousarray(model, dtype=np.int64), np.ascontiguousarray(par, dtype=np.float64),
                   sxx, sxy, syy, eps_p, *z, np.array(art, dtype=np.float64))


@njit(cache=True, error_model="numpy")
def j2_plane(sxx, sxy, syy):
    """``J2 = S : S / 2`` of a plane-strain deviator (``S_zz = -(S_xx + S_yy)``)."""
    szz = -(sxx + syy)
    return 0.5 * (sxx * sxx + syy * syy + szz * szz) + sxy * sxy


@njit(parallel=True, cache=True, error_model="numpy")
def longitudinal_speed(ss, cst, wk, n):
    """``Q[i, QC] = sqrt(c_i^2 + 4 G_i/(3 rho_i))`` (after :func:`.rates.prepare`)."""
    Q = wk.Q
    material = cst.material
    model = ss.model
    par = ss.par
    for i in prange(n):
        k = material[i]
        g = shear_modulus(model[k], par[k], Q[i, QP])
        c = Q[i, QC]
        Q[i, QC] = math.sqrt(c * c + 4.0 * g / (3.0 * Q[i, QRHO]))


@njit(cache=True, error_model="numpy")
def _strain_row(i, Q, start, nbr, w, geo, q2max):
    """``(N_xx, N_xy, N_yy, K_xx, K_xy, K_yx, K_yy)`` of particle ``i`` (module docstring)."""
    Lx, Ly, px, py = geo
    xi = Q[i, QX]
    yi = Q[i, QY]
    vxi = Q[i, QVX]
    vyi = Q[i, QVY]
    ihi2 = Q[i, QIH] * Q[i, QIH]
    nxx = nxy = nyy = kxx = kxy = kyx = kyy = 0.0
    stored = w.shape[0] > 0  # else low_memory: computed, the same bits (rates._entry)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        dx = min_image(xi - Q[j, QX], Lx, px)
        dy = min_image(yi - Q[j, QY], Ly, py)
        wi = w[k] if stored else kernel_wq2((dx * dx + dy * dy) * ihi2, ihi2, q2max)
        f = 2.0 * Q[j, QSW] * wi * ihi2
        fx = f * dx
        fy = f * dy
        nxx += fx * dx
        nxy += fx * dy
        nyy += fy * dy
        ux = vxi - Q[j, QVX]
        uy = vyi - Q[j, QVY]
        kxx += ux * fx
        kxy += ux * fy
        kyx += uy * fx
        kyy += uy * fy
    return nxx, nxy, nyy, kxx, kxy, kyx, kyy


@njit(parallel=True, cache=True, error_model="numpy")
def pass_strain(params, box, nb, wk, ss, TS, n):
    """``L_i`` into ``ss.l*`` and ``T_i = V_i S_i B_i`` into ``TS[i]`` (``xx xy yx yy``) at the
    evaluation stress ``(TS[:, 0], TS[:, 1], TS[:, 3])`` (on entry: ``S_xx, S_xy, S_yy``)."""
    Q = wk.Q
    start = nb.start
    nbr = nb.nbr
    w = nb.w
    lxx = ss.lxx
    lxy = ss.lxy
    lyx = ss.lyx
    lyy = ss.lyy
    geo = box_geometry(box)
    q2max = params.q_max * params.q_max
    for i in prange(n):
        nxx, nxy, nyy, kxx, kxy, kyx, kyy = _strain_row(i, Q, start, nbr, w, geo, q2max)
        det = nxx * nyy - nxy * nxy
        tr = 0.5 * (nxx + nyy)
        bxx = bxy = byy = 0.0
        if det > DET_MIN * tr * tr and det > 0.0:
            bxx = nyy / det
            bxy = -nxy / det
            byy = nxx / det
        lxx[i] = kxx * bxx + kxy * bxy
        lxy[i] = kxx * bxy + kxy * byy
        lyx[i] = kyx * bxx + kyy * bxy
        lyy[i] = kyx * bxy + kyy * byy
        v = Q[i, QM] / Q[i, QRHO]
        sxx = TS[i, 0]
        sxy = TS[i, 1]
        syy = TS[i, 3]
        TS[i, 0] = v * (sxx * bxx + sxy * bxy)
        TS[i, 1] = v * (sxx * bxy + sxy * byy)
        TS[i, 2] = v * (sxy * bxx + syy * bxy)
        TS[i, 3] = v * (sxy * bxy + syy * byy)


@njit(cache=True, error_model="numpy")
def mirror_sign(flip):
    """The sign of a tensor's off-diagonal terms on a ghost: -1 when its mirror flags ``flip``
    (``nb.gflip``: bits 0-1 the x mirrors, 2-3 the y mirrors) hold one axis's mirror and not
    the other's, else 1."""
    return -1.0 if ((flip & 3) != 0) != ((flip & 12) != 0) else 1.0


@njit(cache=True, error_model="numpy")
def ghost_stress(nb, TS, n):
    """The ghosts' ``T`` from their sources: ``R T R`` for the mirror ``R`` (off-diagonal
    terms reversed when the ghost went through one x mirror and no y mirror, or the reverse)."""
    for g in range(nb.info[0]):
        s = nb.gsrc[g]
        sign = mirror_sign(nb.gflip[g])
        TS[n + g, 0] = TS[s, 0]
        TS[n + g, 1] = sign * TS[s, 1]
        TS[n + g, 2] = sign * TS[s, 2]
        TS[n + g, 3] = TS[s, 3]


@njit(cache=True, error_model="numpy")
def artificial_tensor(eps, rho, sxx, sxy, syy):
    """``(R_xx, R_xy, R_yy)``: Gray, Monaghan and Swift's (2001) artificial stress of the stress
    ``sigma = (sxx, sxy, syy)``: in its principal axes ``R'_a = eps sigma'_a/rho^2`` where the
    principal stress ``sigma'_a`` is tensile (``> 0``), else 0, rotated back."""
    half = 0.5 * (sxx - syy)
    rad = math.sqrt(half * half + sxy * sxy)
    mid = 0.5 * (sxx + syy)
    s1 = mid + rad
    s2 = mid - rad
    k = eps / (rho * rho)
    r1 = k * s1 if s1 > 0.0 else 0.0
    r2 = k * s2 if s2 > 0.0 else 0.0
    th = 0.5 * math.atan2(sxy, half)
    c = math.cos(th)
    sn = math.sin(th)
    return r1 * c * c + r2 * sn * sn, (r1 - r2) * sn * c, r1 * sn * sn + r2 * c * c


@njit(cache=True, error_model="numpy")
def artificial_stresses(ss, es, wk, nb, n):
    """``RS[slot] = (R_xx, R_xy, R_yy)`` of every slot at the evaluation stress (ghosts: the
    mirror rule of :func:`ghost_stress`); an empty array when the artificial stress is off."""
    eps = ss.art[0]
    if not eps > 0.0:
        return np.zeros((0, 3))
    Q = wk.Q
    exx, exy, eyy = es
    RS = np.empty((Q.shape[0], 3))
    for i in range(n):
        p = Q[i, QP]
        RS[i, 0], RS[i, 1], RS[i, 2] = artificial_tensor(eps, Q[i, QRHO], exx[i] - p, exy[i], eyy[i] - p)
    for g in range(nb.info[0]):
        s = nb.gsrc[g]
        sign = mirror_sign(nb.gflip[g])
        RS[n + g, 0] = RS[s, 0]
        RS[n + g, 1] = sign * RS[s, 1]
        RS[n + g, 2] = RS[s, 2]
    return RS


@njit(cache=True, error_model="numpy")
def _artificial_pair(art, RS, i, j, r2, hi, hj, cw):
    """``(k, rxx, rxy, ryy)``: the artificial stress's pair force is ``k (R_i + R_j) r_ij``
    (``k = m_i m_j f_ij^n (a_i + a_j)``, ``cw = (m_i m_j, a_i + a_j)``) and its work on ``i``
    ``-k/(2 m_i) v_ij . (R_i + R_j) r_ij``."""
    hb = 0.5 * (hi + hj)
    f = math.exp(art[1] * (1.0 / (art[2] * art[2]) - r2 / (hb * hb)))
    mm, aa = cw
    return (mm * f * aa, RS[i, 0] + RS[j, 0], RS[i, 1] + RS[j, 1], RS[i, 2] + RS[j, 2])


@njit(cache=True, error_model="numpy")
def _stress_row(i, Q, start, nbr, rev, w, TS, n, q2max, geo, RS, art):
    """``(F_x, F_y, dE)``: the deviatoric force on ``i`` (module docstring), with the artificial
    stress (``RS`` non-empty) its force in ``F`` and its work ``m_i de_i`` in ``dE``."""
    Lx, Ly, px, py = geo
    xi = Q[i, QX]
    yi = Q[i, QY]
    si = Q[i, QSW]
    ihi2 = Q[i, QIH] * Q[i, QIH]
    txx = TS[i, 0]
    txy = TS[i, 1]
    tyx = TS[i, 2]
    tyy = TS[i, 3]
    fx = fy = work = 0.0
    use_art = RS.shape[0] > 0
    stored = w.shape[0] > 0  # else low_memory: computed, the same bits (rates._entry)
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        dx = min_image(xi - Q[j, QX], Lx, px)
        dy = min_image(yi - Q[j, QY], Ly, py)
        ihj2 = Q[j, QIH] * Q[j, QIH]
        r2 = dx * dx + dy * dy
        if stored and j < n:
            wi, wj = w[k], w[rev[k]]
        else:
            wi = w[k] if stored else kernel_wq2(r2 * ihi2, ihi2, q2max)
            wj = kernel_wq2(r2 * ihj2, ihj2, q2max)
        # the two addends in the same form in i's and j's rows: the sums are the same numbers
        ui = Q[j, QSW] * (wi * ihi2)
        uj = si * (wj * ihj2)
        mxx = ui * txx + uj * TS[j, 0]
        mxy = ui * txy + uj * TS[j, 1]
        myx = ui * tyx + uj * TS[j, 2]
        myy = ui * tyy + uj * TS[j, 3]
        fx -= 2.0 * (mxx * dx + mxy * dy)
        fy -= 2.0 * (myx * dx + myy * dy)
        if use_art and (wi != 0.0 or wj != 0.0):
            ka, rxx, rxy, ryy = _artificial_pair(art, RS, i, j, dx * dx + dy * dy, 1.0 / Q[i, QIH],
                                                 1.0 / Q[j, QIH], (Q[i, QM] * Q[j, QM], wi * ihi2 + wj * ihj2))
            tx = rxx * dx + rxy * dy
            ty = rxy * dx + ryy * dy
            fx += ka * tx
            fy += ka * ty
            work -= 0.5 * ka * ((Q[i, QVX] - Q[j, QVX]) * tx + (Q[i, QVY] - Q[j, QVY]) * ty)
    return fx, fy, work


@njit(cache=True, error_model="numpy")
def _hooke(g, sxx, sxy, syy, lxx, lxy, lyx, lyy):
    """``(dS_xx, dS_xy, dS_yy)``: ``2 G (D - tr D/3) + W S - S W`` (module docstring)."""
    third = (lxx + lyy) / 3.0
    dxy = 0.5 * (lxy + lyx)
    wr = 0.5 * (lxy - lyx)
    return (2.0 * g * (lxx - third) + 2.0 * wr * sxy,
            2.0 * g * dxy + wr * (syy - sxx),
            2.0 * g * (lyy - third) - 2.0 * wr * sxy)


@njit(parallel=True, cache=True, error_model="numpy")
def pass_stress(params, stp, box, nb, wk, rt, cst, ss, ES, n):
    """The deviatoric force, the stress work, Hooke's law and the cfl step (module docstring);
    ``ES = (S_xx, S_xy, S_yy, T, RS)``: the evaluation stress, the per-slot ``T`` and the
    artificial stresses (:func:`artificial_stresses`)."""
    Q = wk.Q
    stat = wk.stat
    start = nb.start
    nbr = nb.nbr
    rev = nb.rev
    w = nb.w
    exx, exy, eyy, TS, RS = ES
    art = ss.art
    dvx = rt.dvx
    dvy = rt.dvy
    de = rt.de
    de_s = rt.de_s
    P = rt.P
    vsig = rt.vsig
    dtc = rt.dtc
    material = cst.material
    model = ss.model
    par = ss.par
    lxx = ss.lxx
    lxy = ss.lxy
    lyx = ss.lyx
    lyy = ss.lyy
    dxx = ss.dxx
    dxy = ss.dxy
    dyy = ss.dyy
    cfl = stp.cfl
    cfl_force = stp.cfl_force
    q2max = params.q_max * params.q_max
    geo = box_geometry(box)
    for i in prange(n):
        fx, fy, art_work = _stress_row(i, Q, start, nbr, rev, w, TS, n, q2max, geo, RS, art)
        mi = Q[i, QM]
        ax = dvx[i] + fx / mi
        ay = dvy[i] + fy / mi
        dvx[i] = ax
        dvy[i] = ay
        a, b, c = exx[i], exy[i], eyy[i]
        work = (a * lxx[i] + b * (lxy[i] + lyx[i]) + c * lyy[i]) / Q[i, QRHO]
        de_s[i] += work
        de[i] += work + art_work / mi
        k = material[i]
        g = shear_modulus(model[k], par[k], P[i])
        dxx[i], dxy[i], dyy[i] = _hooke(g, a, b, c, lxx[i], lxy[i], lyx[i], lyy[i])
        dtc[i] = particle_step(cfl, cfl_force, Q[i, QH], vsig[i], math.sqrt(ax * ax + ay * ay))
        if stat[i] == OK and not (_finite(ax) and _finite(ay) and _finite(de[i])
                                  and _finite(dxx[i]) and _finite(dxy[i]) and _finite(dyy[i])):
            stat[i] = NONFINITE


@njit(cache=True, error_model="numpy")
def follow_sort(old_order, new_order, ss):
    """Re-sort the stress state after a rebuild: slot ``i`` now holds the particle
    ``new_order[i]``, which was in the slot ``inv[new_order[i]]`` (``inv`` of ``old_order``)."""
    n = old_order.shape[0]
    inv = np.empty(n, dtype=np.int64)
    for i in range(n):
        inv[old_order[i]] = i
    tmp = np.empty(n)
    for a in (ss.sxx, ss.sxy, ss.syy, ss.eps_p, ss.pxx, ss.pxy, ss.pyy):
        for i in range(n):
            tmp[i] = a[inv[new_order[i]]]
        a[:] = tmp


@njit(cache=True, error_model="numpy")
def evaluate_strength(ctx, ev, es, st, pred, cst, rt, nb, wk, force, ss):
    """:func:`pipeline.sph2d.rates.evaluate` with the strength passes; ``ctx = (params, stp,
    box)``, ``es = (S_xx, S_xy, S_yy)`` the evaluation stress (the state's or kdk's
    prediction: arrays of ``ss``). ``ss.d*`` then hold ``dS/dt``."""
    params, stp, box = ctx
    n = st.x.shape[0]
    prepare(params, box, ev, cst, wk)
    status, i1 = first_failure(wk.stat, n)
    if status != OK:
        return status, i1, False, nb, wk
    rebuilt = force or not list_valid(params, box, ev, cst, nb)
    if rebuilt:
        old = cst.order.copy()
        status, nb, wk = rebuild(params, box, ev, st, pred, cst, nb, wk)
        if status != OK:
            return status, -1, True, nb, wk
        follow_sort(old, cst.order, ss)
        prepare(params, box, ev, cst, wk)
    longitudinal_speed(ss, cst, wk, n)
    refresh_ghosts(box, nb, wk, n)
    pass_density(params, box, nb, wk, rt, n)
    copy_ghost_pc(nb, wk, n)
    TS = np.empty((wk.Q.shape[0], 4))
    exx, exy, eyy = es
    TS[:n, 0] = exx
    TS[:n, 1] = exy
    TS[:n, 3] = eyy
    pass_strain(params, box, nb, wk, ss, TS, n)
    ghost_stress(nb, TS, n)
    pass_force(params, stp, box, nb, wk, rt, n)
    RS = artificial_stresses(ss, es, wk, nb, n)
    pass_stress(params, stp, box, nb, wk, rt, cst, ss, (exx, exy, eyy, TS, RS), n)
    status, i1 = first_failure(wk.stat, n)
    return status, i1, rebuilt, nb, wk


@njit(cache=True, error_model="numpy")
def _return(model, par, P, eps_p, i, a, accumulate):
    """Von Mises return of particle ``i``'s deviator ``a = (sxx, sxy, syy)`` arrays in place."""
    sxx, sxy, syy = a
    s_eq = math.sqrt(3.0 * j2_plane(sxx[i], sxy[i], syy[i]))
    y = yield_stress(model, par, P, eps_p[i])
    if s_eq > y:
        f, dep = von_mises_return(s_eq, y, shear_modulus(model, par, P))
        sxx[i] *= f
        sxy[i] *= f
        syy[i] *= f
        if accumulate:
            eps_p[i] += dep


@njit(parallel=True, cache=True, error_model="numpy")
def kick_stress(ss, material, P, dt, pred):
    """Half kick ``S += dt/2 dS`` and return (accumulating ``eps_p``); with ``pred`` also the
    kdk prediction ``S_p = S + dt/2 dS``, returned without accumulating."""
    half = 0.5 * dt
    model = ss.model
    par = ss.par
    sxx = ss.sxx
    sxy = ss.sxy
    syy = ss.syy
    pxx = ss.pxx
    pxy = ss.pxy
    pyy = ss.pyy
    dxx = ss.dxx
    dxy = ss.dxy
    dyy = ss.dyy
    eps_p = ss.eps_p
    for i in prange(sxx.shape[0]):
        k = material[i]
        sxx[i] += half * dxx[i]
        sxy[i] += half * dxy[i]
        syy[i] += half * dyy[i]
        _return(model[k], par[k], P[i], eps_p, i, (sxx, sxy, syy), True)
        if pred:
            pxx[i] = sxx[i] + half * dxx[i]
            pxy[i] = sxy[i] + half * dxy[i]
            pyy[i] = syy[i] + half * dyy[i]
            _return(model[k], par[k], P[i], eps_p, i, (pxx, pxy, pyy), False)


@njit(cache=True, error_model="numpy")
def _step_strength(ctx, st, pred, cst, rt, nb, wk, ctl, ss, dt):
    """One step after the rates at the current state are known: ``(status, slot, nb, wk)``."""
    params, stp, box = ctx
    n = st.x.shape[0]
    iv = ctl.iv
    trad = params.scheme == SCHEME_TRADITIONAL
    kdk = stp.integrator == KDK
    half = 0.5 * dt
    _kick_drift(st, pred, rt, half, dt, trad, kdk, wk.stat)
    kick_stress(ss, cst.material, rt.P, dt, kdk)
    status, i1 = first_failure(wk.stat, n)
    if status == OK and kdk:
        ev = State(st.x, st.y, pred.vx, pred.vy, pred.rho, pred.e, pred.h)
        status, i1, rb, nb, wk = evaluate_strength(ctx, ev, (ss.pxx, ss.pxy, ss.pyy), st, pred, cst,
                                                   rt, nb, wk, iv[IV_REBUILD] != 0, ss)
        if rb:
            iv[IV_REBUILD] = 0
        hold(rt, cst.order, iv[IV_HELD])
    if status == OK:
        _kick(st, cst.m, rt, half, trad, params.eta, wk.stat)
        kick_stress(ss, cst.material, rt.P, dt, False)
        status, i1 = first_failure(wk.stat, n)
    return status, i1, nb, wk


@njit(cache=True, error_model="numpy")
def advance_strength(params, stp, box, st, pred, cst, rt, nb, wk, ctl, ss):
    """:func:`pipeline.sph2d.integrate.advance` with the stress kicked beside the state."""
    fs = ctl.fs
    iv = ctl.iv
    ctx = (params, stp, box)
    kdk = stp.integrator == KDK
    iv[IV_STATUS] = OK
    done = 0
    while done < iv[IV_MAX_STEPS]:
        step = iv[IV_STEP]
        t = fs[FS_T]
        if ((stp.timestep == FIXED and step >= iv[IV_TARGET_STEP])
                or (stp.timestep == CFL and not t < fs[FS_T_TARGET])):
            break
        if not kdk or iv[IV_HAVE_RATES] == 0:
            status, i1, rb, nb, wk = evaluate_strength(ctx, st, (ss.sxx, ss.sxy, ss.syy), st, pred,
                                                       cst, rt, nb, wk, iv[IV_REBUILD] != 0, ss)
            if rb:
                iv[IV_REBUILD] = 0
            if status != OK:
                _fail(ctl, status, i1, step, t)
                break
            hold(rt, cst.order, iv[IV_HELD])
            iv[IV_HAVE_RATES] = 1
        dt, t_new = choose_dt(stp, rt, ctl, step, t)
        if not dt > 0.0:
            _fail(ctl, DT_INVALID, -1, step, t)
            break
        status, i1, nb, wk = _step_strength(ctx, st, pred, cst, rt, nb, wk, ctl, ss, dt)
        if status != OK:
            _fail(ctl, status, i1, step, t_new)
            break
        ctl.dts[step] = dt
        iv[IV_STEP] = step + 1
        fs[FS_T] = t_new
        done += 1
        if (step + 1) % stp.diag_every == 0:
            ctl.diag_t[iv[IV_DIAG_ROWS]] = t_new
            diagnostics(st, cst, ctl.diag, iv[IV_DIAG_ROWS])
            iv[IV_DIAG_ROWS] += 1
    return nb, wk
