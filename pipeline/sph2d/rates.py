"""The four schemes in 2D (docs/equations.md, two dimensions): one rate evaluation.

Weights as in the 1D layer (``pipeline.sph.schemes``): ``d_i, s_i`` = ``(1, m_i)`` for m and
traditional, ``(m_i, 1)`` for n, ``(rho_i, V_i)`` for v, and the force coefficient ``p_i`` =
``P_i/(Omega_i rho_i^2)`` (m), ``P_i V_i^2/Omega_i`` (n), ``P_i/Omega_i`` (v), ``P_i/rho_i^2``
(traditional). With ``G_ij(h) = -2 a_ij(h) (r_i - r_j)``, ``a_ij(h) = W_ij(h)/h^2``:

- ``Omega_i = 1 + h_i/(2 rho_i) d_i sum_j s_j dW_ij(h_i)/dh`` (self term included; 1 for
  traditional);
- ``drho_i/dt|scheme = (d_i/Omega_i) sum_j s_j v_ij . G_ij(h_i)``; traditional:
  ``sum_j m_j v_ij . Gbar_ij``;
- ``m_i dv_i/dt = -sum_j s_i s_j [p_i G_ij(h_i) + p_j G_ij(h_j)]``; traditional
  ``-sum_j m_i m_j (p_i + p_j) Gbar_ij`` (``Gbar`` mean, ``hbar`` or the non-conservative
  ``own``: ``G_ij(h_i)``);
- ``de_i/dt|scheme = P_i/rho_i^2 drho_i/dt|scheme``;
- dissipation with ``rhat_ij``, ``w_ij = v_ij . rhat_ij``, ``F_ij = rhat_ij . (G_ij(h_i) +
  G_ij(h_j))/2 = -(a_ij(h_i) + a_ij(h_j)) r_ij <= 0``, the pair terms of
  :func:`pipeline.sph.dissipation.pair_dissipation` (:func:`pair_terms`); the viscous acceleration is
  ``sum_j m_j q_v w_ij rhat_ij`` (in 1D, ``w_ij rhat_ij = v_ij``).

Every pair force is ``K_ij (r_i - r_j)`` with ``K_ij`` written so that ``K_ji`` is the same
floating-point number (the same products of the same factors, only commuted): the pair's
contributions to ``i`` and ``j`` are exact negatives, so both momentum components and the
angular momentum are conserved to round-off.

Passes: :func:`prepare` (h, EOS, weights, checks), :func:`pass_density` (the kernel values
``W_ij(h_i)`` of every row stored in ``Nbr.w``; Omega, the scheme's density rate, ``p_i``),
:func:`pass_force` (forces, dissipation, signal velocity and the CFL step; ``W_ij(h_j)`` is
read from ``j``'s row through ``rev``: one ``exp`` per ordered pair in all). The force pass
computes each pair once (:func:`_pair_row`, into ``Nbr.pair``; beyond
:data:`.state.PAIR_ONCE_MAX` particles, within blocks of rows and a small buffer per thread)
and then sums every row from those terms (:func:`_sum_row`), bit for bit the whole-row loop
(:func:`_force_row`) that the traditional scheme with the ``own`` gradient keeps. Each is a ``prange`` over particles,
each particle summing over its row in the row's fixed order, so the result does not depend on
the number of threads.
"""

import math

import numpy as np
from numba import njit, prange

# the pair physics of every dimension (pipeline.sph: dimension, schemes, dissipation, timestep)
from pipeline.sph.dimension import h_rate, omega_from_sum, smoothing_length
from pipeline.sph.dissipation import limited_jump, pair_dissipation
from pipeline.sph.eos import pressure, sound_speed2
from pipeline.sph.schemes import (force_coefficient, scheme_density_rate, scheme_energy_rate,
                                  scheme_weights)
from pipeline.sph.timestep import particle_step

from .kernel import INV_PI, NDIM, exp_neg, exp_neg_call, kernel_wq2
from .neighbours import list_valid, min_image, rebuild, refresh_ghosts
from .state import (pair_once, pair_symmetric, pair_width, BLOCK_ROWS, INFO_THREADS, PAIR_WIDTH, PCOND, PG, PVDX, PHEAT, PRHO, PVS, PX, PY, QC, QE, QH, QIH, QM, QP, QPC, QRHO, QSW, QVX, QVY, QX, QY, C2_NONPOSITIVE, CFL, GRAD_HBAR, GRAD_OWN, H_NONPOSITIVE, NONFINITE, OK,
                    PERIODIC, RHO_NONPOSITIVE, SCHEME_M, SCHEME_N, SCHEME_TRADITIONAL, SCHEME_V,
                    WALL, WALL_CROSSED)


#: rows per block of the density pass's two phases (:func:`pass_density`; measured on the
#: 1e5 lattice and noh-2d: 64, 256 and 1,024 rows within 3 %, 64 the fastest)
DENSITY_ROWS = 64
#: rows per task of the low-memory force pass's pair phase up to PAIR_ONCE_MAX particles
#: (one scratch each, :func:`kernel_scratch`)
FORCE_ROWS = 64


@njit(cache=True, error_model="numpy")
def _finite(a):
    return a - a == 0.0


@njit(cache=True, error_model="numpy")
def box_geometry(box):
    """``geo`` of the row loops: ``(Lx, Ly, periodic in x, periodic in y)``."""
    return box.xmax - box.xmin, box.ymax - box.ymin, box.left == PERIODIC, box.bottom == PERIODIC


@njit(cache=True, error_model="numpy")
def _outside(box, x, y):
    """Whether ``(x, y)`` lies beyond a wall side of the box."""
    return ((box.left == WALL and x < box.xmin) or (box.right == WALL and x > box.xmax)
            or (box.bottom == WALL and y < box.ymin) or (box.top == WALL and y > box.ymax))


@njit(parallel=True, cache=True, error_model="numpy")
def prepare(params, box, ev, cst, wk):
    """Copy the evaluation state into the work arrays; ``h``, ``1/h``, weights, ``P`` and ``c``.

    Per-particle checks go to ``wk.stat`` (``OK`` or the failure code)."""
    x = ev.x
    y = ev.y
    vx = ev.vx
    vy = ev.vy
    rho = ev.rho
    e = ev.e
    hs = ev.h
    m = cst.m
    material = cst.material
    mat_kind = cst.mat_kind
    mat_par = cst.mat_par
    Q = wk.Q
    DW = wk.DW
    stat = wk.stat
    scheme = params.scheme
    eta = params.eta
    n = x.shape[0]
    for i in prange(n):
        s = OK
        if _finite(rho[i]) and not rho[i] > 0.0:
            s = RHO_NONPOSITIVE  # first: a density of 0 makes h infinite, which is its effect
        elif not (_finite(x[i]) and _finite(y[i]) and _finite(vx[i]) and _finite(vy[i])
                  and _finite(rho[i]) and _finite(e[i]) and _finite(hs[i])):
            s = NONFINITE
        elif _outside(box, x[i], y[i]):
            s = WALL_CROSSED
        h = smoothing_length(NDIM, scheme, eta, m[i], rho[i], hs[i]) if s == OK else 1.0
        if s == OK and not h > 0.0:
            s = H_NONPOSITIVE
        stat[i] = s
        Q[i, QX] = x[i]
        Q[i, QY] = y[i]
        Q[i, QVX] = vx[i]
        Q[i, QVY] = vy[i]
        Q[i, QRHO] = rho[i]
        Q[i, QE] = e[i]
        Q[i, QM] = m[i]
        Q[i, QH] = h
        Q[i, QIH] = 1.0 / h
        d_i, s_i = scheme_weights(scheme, m[i], rho[i])
        DW[i] = d_i
        Q[i, QSW] = s_i
    for k in range(mat_kind.shape[0]):
        kind = mat_kind[k]
        row = mat_par[k]
        for i in prange(n):
            if material[i] == k:
                Q[i, QP] = pressure(kind, row, rho[i], e[i])
                c2 = sound_speed2(kind, row, rho[i], e[i])
                if c2 > 0.0:
                    Q[i, QC] = math.sqrt(c2)
                else:
                    Q[i, QC] = 0.0
                    if stat[i] == OK:
                        stat[i] = C2_NONPOSITIVE


@njit(cache=True, error_model="numpy")
def _density_geometry(a, b, Q, start, nbr, geo, S):
    """The rows ``a .. b-1`` of the density pass's first phase: for each entry ``u`` (counted
    from ``start[a]``), ``q^2 = r^2/h_i^2``, ``1/h_i^2``, ``s_j`` and ``v_ij . r_ij`` into the
    columns of ``S`` (float64[4, entries]); the partner's data gathered, nothing else."""
    Lx, Ly, px, py = geo
    k0 = start[a]
    for i in range(a, b):
        xi = Q[i, QX]
        yi = Q[i, QY]
        vxi = Q[i, QVX]
        vyi = Q[i, QVY]
        ihi = Q[i, QIH]
        ihi2 = ihi * ihi
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = min_image(xi - Q[j, QX], Lx, px)
            dy = min_image(yi - Q[j, QY], Ly, py)
            u = k - k0
            S[0, u] = (dx * dx + dy * dy) * ihi2
            S[1, u] = ihi2
            S[2, u] = Q[j, QSW]
            S[3, u] = (vxi - Q[j, QVX]) * dx + (vyi - Q[j, QVY]) * dy


@njit(cache=True, error_model="numpy")
def _density_terms(S, m, w, k0, q2max):
    """The second phase, a loop over contiguous columns: ``W_ij(h_i)`` into ``w[k0 + u]`` (not
    where the list keeps no kernel values, ``w`` empty: :func:`_entry`), and the entry's
    terms of Omega's sum and of the density rate in place of ``s_j`` and ``v_ij . r_ij``:
    ``s_j W (2 q^2 - 2)`` and ``s_j W v_ij . r_ij``."""
    store = w.shape[0] > 0
    for u in range(m):
        q2 = S[0, u]
        wv = 0.0
        if q2 <= q2max:  # kernel_wq2 written out (q2 = r^2 / h_i^2 is already in S)
            wv = exp_neg(q2) * INV_PI * S[1, u]
        if store:
            w[k0 + u] = wv
        sw = S[2, u] * wv
        S[2, u] = sw * (2.0 * q2 - 2.0)
        S[3, u] = sw * S[3, u]


@njit(parallel=True, cache=True, error_model="numpy")
def pass_density(params, box, nb, wk, rt, n):
    """Store ``W_ij(h_i)`` for every row entry; Omega, ``drho|scheme`` (not traditional), ``p_i``.

    By blocks of :data:`DENSITY_ROWS` rows in two phases, the partners' data gathered first
    (:func:`_density_geometry`), the kernel and the terms then computed in a loop without
    gathers (:func:`_density_terms`); each row's sums are then taken in row order: the numbers
    of one loop doing all three, 0.64-0.79x its time (the ``exp`` calls no longer stall the
    gathers)."""
    Q = wk.Q
    DW = wk.DW
    start = nb.start
    om = rt.om
    drho_s = rt.drho_s
    scheme = params.scheme
    q2max = params.q_max * params.q_max
    geo = box_geometry(box)
    for blk in prange((n + DENSITY_ROWS - 1) // DENSITY_ROWS):
        a = blk * DENSITY_ROWS
        b = min(n, a + DENSITY_ROWS)
        k0 = start[a]
        S = np.empty((4, start[b] - k0))
        _density_geometry(a, b, Q, start, nb.nbr, geo, S)
        _density_terms(S, start[b] - k0, nb.w, k0, q2max)
        for i in range(a, b):
            ihi = Q[i, QIH]
            ihi2 = ihi * ihi
            acc_om = 0.0
            acc_rho = 0.0
            for k in range(start[i] - k0, start[i + 1] - k0):
                acc_om += S[2, k]
                acc_rho += S[3, k]
            r = Q[i, QRHO]
            if scheme == SCHEME_TRADITIONAL:
                o = 1.0
                drho_s[i] = 0.0
            else:
                # sum_j s_j dW_ij(h_i)/dh with the self term s_i W(0, h_i) (0 - 2) / h_i
                dsum = (acc_om - 2.0 * Q[i, QSW] * INV_PI * ihi2) * ihi
                o = omega_from_sum(NDIM, Q[i, QH], r, DW[i], dsum)
                # G_ij(h_i) = -2 W_ij(h_i)/h_i^2 (r_i - r_j): the factor -2/h_i^2 with d_i/Omega_i
                drho_s[i] = scheme_density_rate(DW[i], o, -2.0 * ihi2) * acc_rho
            om[i] = o
            Q[i, QPC] = force_coefficient(scheme, Q[i, QP], r, o, Q[i, QM])


@njit(cache=True, error_model="numpy")
def pair_inverses(r2, rbar, cbar):
    """``(r, 1/r, 1/(rhobar cbar))`` of a pair with one division (``1/r = 0`` at ``r = 0``):
    the geometry the shared pair terms (:func:`pipeline.sph.dissipation.pair_dissipation`)
    take their ``inv_rc`` from."""
    r = math.sqrt(r2)
    rc = rbar * cbar
    inv = 1.0 / (r * rc) if r > 0.0 else 0.0
    return r, inv * rc, inv * r


@njit(cache=True, error_model="numpy")
def _pressure_pair(scheme, grad_avg, ss, pci, pcj, ai, aj, r2, hi, hj, q2max):
    """``(K_p, g)``: the pressure force ``m_i dv_i += K_p (r_i - r_j)`` and, for traditional,
    ``g`` with ``Gbar_ij = -g (r_i - r_j)``. ``ss = s_i s_j``."""
    if scheme != SCHEME_TRADITIONAL:
        return 2.0 * ss * (pci * ai + pcj * aj), 0.0
    if grad_avg == GRAD_HBAR:
        hb = 0.5 * (hi + hj)
        ihb2 = 1.0 / (hb * hb)
        q2 = r2 * ihb2
        g = 0.0
        if q2 <= q2max:
            g = 2.0 * exp_neg_call(q2) * INV_PI * ihb2 * ihb2
    elif grad_avg == GRAD_OWN:
        g = 2.0 * ai  # G_ij(h_i) in i's equations (not momentum-conserving)
    else:
        g = ai + aj
    return ss * (pci + pcj) * g, g


@njit(cache=True, error_model="numpy", inline="always")
def _pair_terms(params, own, oth, d, wij):
    """The force-pass terms of the pair ``(i, j)`` in ``i``'s equations: ``(K, g, vdx, t_rho,
    t_heat, t_cond, vsig_ij)``, ``K`` the pair force ``m_i dv_i += K (r_i - r_j)``, ``g`` the
    traditional gradient factor, ``vdx = v_ij . r_ij``, the dissipation terms per unit partner
    mass (:func:`pipeline.sph.dissipation.pair_dissipation`). ``own = (v_x, v_y, rho, e, P, c,
    m, s, p, h, 1/h^2)`` of ``i`` and ``oth`` the same of ``j`` (:func:`_own`), ``d = (dx, dy,
    r^2)``, ``wij = (W_ij(h_i), W_ij(h_j))``. Scalars only: a function that Numba inlines into
    its caller's IR (``inline="always"``) and that takes an array adds an atomic reference-count
    increment and decrement at every call, here every pair (12 % of the force pass, measured)."""
    vxi, vyi, ri, ei, pi, ci, mi, si, pci, hi, ihi2 = own
    vxj, vyj, rj, ej, pj, cj, mj, sj, pcj, hj, ihj2 = oth
    dx, dy, r2 = d
    wi, wj = wij
    q2max = params.q_max * params.q_max
    ai = wi * ihi2
    aj = wj * ihj2
    kp, g = _pressure_pair(params.scheme, params.grad_avg, si * sj, pci, pcj, ai, aj,
                           r2, hi, hj, q2max)
    vdx = (vxi - vxj) * dx + (vyi - vyj) * dy
    # dissipation: rhat = r_ij / r, F = rhat . (G_ij(h_i) + G_ij(h_j))/2 = -(a_i + a_j) r,
    # w = v_ij . rhat; the viscous force q_v w rhat = (q_v w / r) r_ij
    cbar = 0.5 * (ci + cj)
    r, inv_r, inv_rc = pair_inverses(r2, 0.5 * (ri + rj), cbar)
    w_ij = vdx * inv_r
    t_rho, q_v, t_heat, t_cond, vs_ij = pair_dissipation(
        params.alpha_p, params.alpha_v, params.beta_v, params.alpha_e, -(ai + aj) * r, w_ij, cbar, inv_rc,
        limited_jump(pi - pj, params.flux_limit, ri, ci, rj, cj), ei - ej)
    kt = kp + (mi * mj) * (q_v * min(w_ij, 0.0) * inv_r)
    return kt, g, vdx, t_rho, t_heat, t_cond, vs_ij


@njit(cache=True, error_model="numpy")
def _own(Q, i):
    """Particle ``i``'s scalars of :func:`_pair_terms`. Like :func:`_entry`, a plain call that
    LLVM inlines: no reference counting of ``Q`` in the pair loops (:func:`_pair_terms`)."""
    return (Q[i, QVX], Q[i, QVY], Q[i, QRHO], Q[i, QE], Q[i, QP], Q[i, QC], Q[i, QM], Q[i, QSW],
            Q[i, QPC], Q[i, QH], Q[i, QIH] * Q[i, QIH])


@njit(cache=True, error_model="numpy")
def _entry(Q, own, k, j, geo, lists, n, q2max):
    """The entry ``k = (i, j)``: ``(dx, dy, r^2, W_ij(h_i), W_ij(h_j))`` with ``own = (x_i, y_i,
    1/h_i^2)``. ``W_ij(h_i)`` is the density pass's ``w[k]``, ``W_ij(h_j)`` ``j``'s own row's
    through ``rev``; computed instead for a ghost (which has no row) and, both, where the list
    keeps no kernel values (``w`` empty: ``low_memory``, :class:`pipeline.twod.solver.Machine`).
    The same bits either way: :func:`.kernel.kernel_wq2` is the density pass's expression, and
    ``j``'s row holds the exactly negated separation (:func:`.search.min_image` is odd), whose
    square is the same number. (Written out here, as in the strength passes: a helper taking
    the arrays, called from here, kept LLVM from inlining this function into the pair loops,
    whose calls then counted references: 1.5-1.7x the time of a run.)"""
    Lx, Ly, px, py = geo
    rev = lists[2]
    w = lists[3]
    dx = min_image(own[0] - Q[j, QX], Lx, px)
    dy = min_image(own[1] - Q[j, QY], Ly, py)
    r2 = dx * dx + dy * dy
    stored = w.shape[0] > 0
    if stored and j < n:
        return dx, dy, r2, w[k], w[rev[k]]
    ihi2 = own[2]
    ihj2 = Q[j, QIH] * Q[j, QIH]
    wi = w[k] if stored else kernel_wq2(r2 * ihi2, ihi2, q2max)
    return dx, dy, r2, wi, kernel_wq2(r2 * ihj2, ihj2, q2max)


@njit(cache=True, error_model="numpy")
def _force_row(i, Q, lists, n, params, geo):
    """Particle ``i``'s sums over its whole row (traditional with ``own``, and the reference of
    the tests): ``(m_i a_x, m_i a_y,
    mass flux, dissipative de, traditional density sum, vsig_i)``. ``lists = (start, nbr, rev,
    w, ...)`` (:class:`.state.Nbr`), ``geo = (Lx, Ly, periodic x, periodic y)``."""
    start = lists[0]
    nbr = lists[1]
    q2max = params.q_max * params.q_max
    xy = (Q[i, QX], Q[i, QY], Q[i, QIH] * Q[i, QIH])
    own = _own(Q, i)
    kx = ky = flux = dde = trho = 0.0
    vs = Q[i, QC]
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        dx, dy, r2, wi, wj = _entry(Q, xy, k, j, geo, lists, n, q2max)
        if wi == 0.0 and wj == 0.0:
            continue  # in the skin, outside both supports
        kt, g, vdx, t_rho, t_heat, t_cond, vs_ij = _pair_terms(params, own, _own(Q, j), (dx, dy, r2), (wi, wj))
        mj = Q[j, QM]
        trho += mj * g * vdx
        flux += mj * t_rho
        kx += kt * dx
        ky += kt * dy
        dde += mj * (t_heat + t_cond)
        vs = max(vs, vs_ij)
    return kx, ky, flux, dde, trho, vs


@njit(cache=True, error_model="numpy")
def _store_pair(C, u, dx, dy, terms, trad):
    """The pair's terms (:func:`_pair_terms`) into row ``u`` of the pair buffer ``C``
    (``trad``: its two more columns). A plain call that LLVM inlines, as :func:`_entry`."""
    kt, g, vdx, t_rho, t_heat, t_cond, vs_ij = terms
    C[u, PX] = kt * dx
    C[u, PY] = kt * dy
    C[u, PRHO] = t_rho
    C[u, PHEAT] = t_heat
    C[u, PCOND] = t_cond
    C[u, PVS] = vs_ij
    if trad:
        C[u, PG] = g
        C[u, PVDX] = vdx


@njit(cache=True, error_model="numpy")
def _pair_row(i, a, Q, lists, n, params, geo, C, compact):
    """The pairs of row ``i`` that its own row computes, each into its row of the pair buffer
    ``C`` (:data:`.state.PAIR_WIDTH` columns: ``i``'s force x and y, ``t_rho``, ``t_heat``,
    ``t_cond``, ``vsig_ij``; zeros for a pair in the skin, outside both supports): the upper
    entries (reals ``j > i``, ghosts) and the lower ones before the block, ``j < a`` (the
    first entries of the row: it lists its partners in increasing slot). ``compact``: one block
    of all rows (``a = 0``), the upper entry ``k`` in the buffer's row ``k - lstart[i + 1]``;
    else the block of rows from ``a``, the entry ``k`` in the buffer's row ``k - start[a]``
    (a per-thread buffer, :func:`pass_force`). ``lists = (start, nbr, rev, w, lstart)``."""
    start = lists[0]
    nbr = lists[1]
    lstart = lists[4]
    q2max = params.q_max * params.q_max
    xy = (Q[i, QX], Q[i, QY], Q[i, QIH] * Q[i, QIH])
    own = _own(Q, i)
    base = lstart[i + 1] if compact else start[a]
    k0 = start[i] + (lstart[i + 1] - lstart[i]) if compact else start[i]
    width = C.shape[1]
    trad = width > PAIR_WIDTH
    for k in range(k0, start[i + 1]):
        j = nbr[k]
        if a <= j < i:
            continue  # the lower entries of the block: the partner's row computes them
        u = k - base
        dx, dy, r2, wi, wj = _entry(Q, xy, k, j, geo, lists, n, q2max)
        if wi == 0.0 and wj == 0.0:
            for z in range(width):
                C[u, z] = 0.0
            continue
        _store_pair(C, u, dx, dy, _pair_terms(params, own, _own(Q, j), (dx, dy, r2), (wi, wj)), trad)


#: entries per chunk of the low-memory force pass's kernel values (:func:`_kernel_chunk`): the
#: column length of its scratch, a compile-time constant so that LLVM sees the columns'
#: constant distance and vectorises the loop with no run-time alias checks between them
KERNEL_CHUNK = 64


@njit(cache=True, error_model="numpy")
def _kernel_chunk(i, a, k, end, Q, nbr, geo, q2max, K):
    """The low-memory force pass's kernel values of row ``i``'s next pairs (its own row's,
    :func:`_pair_row_lm`) from entry ``k`` on, up to :data:`KERNEL_CHUNK` of them:
    ``W_ij(h_i)`` into ``K[t]`` and ``W_ij(h_j)`` into ``K[KERNEL_CHUNK + t]``; returns
    ``(count, next k)``. In two phases, as the density pass: ``q^2`` and ``1/h^2`` gathered,
    then one loop of :func:`.kernel.exp_neg` over contiguous columns, which vectorises (the
    one-call-per-value form, :func:`.kernel.kernel_wq2`, cost 13 ns per value). The same
    expression as :func:`_entry`'s, so the same bits."""
    CH = KERNEL_CHUNK
    Lx, Ly, px, py = geo
    xi = Q[i, QX]
    yi = Q[i, QY]
    ihi2 = Q[i, QIH] * Q[i, QIH]
    m = 0
    while k < end and m < CH:
        j = nbr[k]
        k += 1
        if a <= j < i:
            continue
        dx = min_image(xi - Q[j, QX], Lx, px)
        dy = min_image(yi - Q[j, QY], Ly, py)
        r2 = dx * dx + dy * dy
        ihj2 = Q[j, QIH] * Q[j, QIH]
        K[m] = r2 * ihi2
        K[CH + m] = r2 * ihj2
        K[2 * CH + m] = ihj2
        m += 1
    for t in range(m):
        q2 = K[t]
        K[t] = exp_neg(q2) * INV_PI * ihi2 if q2 <= q2max else 0.0
        q2 = K[CH + t]
        K[CH + t] = exp_neg(q2) * INV_PI * K[2 * CH + t] if q2 <= q2max else 0.0
    return m, k


@njit(cache=True, error_model="numpy")
def _pair_row_lm(i, a, Q, lists, n, params, geo, C, compact, K):
    """:func:`_pair_row` for a list that keeps no kernel values (``low_memory``): each pair's
    ``W_ij(h_i)`` and ``W_ij(h_j)`` computed by chunks of pairs (:func:`_kernel_chunk`, the
    scratch ``K`` of :func:`kernel_scratch`) instead of one call per value in :func:`_entry`;
    the same pairs, the same numbers."""
    start = lists[0]
    nbr = lists[1]
    lstart = lists[4]
    q2max = params.q_max * params.q_max
    Lx, Ly, px, py = geo
    xi = Q[i, QX]
    yi = Q[i, QY]
    own = _own(Q, i)
    base = lstart[i + 1] if compact else start[a]
    k0 = start[i] + (lstart[i + 1] - lstart[i]) if compact else start[i]
    end = start[i + 1]
    width = C.shape[1]
    trad = width > PAIR_WIDTH
    have = 0
    used = 0
    kc = k0
    for k in range(k0, end):
        j = nbr[k]
        if a <= j < i:
            continue  # the lower entries of the block: the partner's row computes them
        if used == have:
            have, kc = _kernel_chunk(i, a, kc, end, Q, nbr, geo, q2max, K)
            used = 0
        wi = K[used]
        wj = K[KERNEL_CHUNK + used]
        used += 1
        u = k - base
        if wi == 0.0 and wj == 0.0:
            for z in range(width):
                C[u, z] = 0.0
            continue
        dx = min_image(xi - Q[j, QX], Lx, px)
        dy = min_image(yi - Q[j, QY], Ly, py)
        r2 = dx * dx + dy * dy
        _store_pair(C, u, dx, dy, _pair_terms(params, own, _own(Q, j), (dx, dy, r2), (wi, wj)), trad)


@njit(cache=True, error_model="numpy")
def kernel_scratch():
    """The scratch of :func:`_pair_row_lm` (one per thread): ``q^2`` of both sides and the
    partner's ``1/h^2``, :data:`KERNEL_CHUNK` each."""
    return np.empty(3 * KERNEL_CHUNK)


@njit(cache=True, error_model="numpy")
def _sum_row(i, a, Q, lists, C, compact):
    """Particle ``i``'s sums over its row from the pair buffer of :func:`_pair_row`, in row
    order: ``(m_i a_x, m_i a_y, mass flux, dissipative de, 0, vsig_i)``. A lower entry of the
    block (``a <= j < i``) reads the pair ``(j, i)`` of ``j``'s row: its force, ``t_rho`` and
    ``t_cond`` are odd in ``i, j`` and negated (exactly), the rest is symmetric, so every term
    is the number :func:`_force_row` would compute, summed in the same order."""
    start = lists[0]
    nbr = lists[1]
    rev = lists[2]
    lstart = lists[4]
    kx = ky = flux = dde = 0.0
    vs = Q[i, QC]
    base = lstart[i + 1] if compact else start[a]
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        if a <= j < i:
            u = rev[k] - (lstart[j + 1] if compact else base)
            fx = -C[u, PX]
            fy = -C[u, PY]
            tr = -C[u, PRHO]
            tc = -C[u, PCOND]
        else:
            u = k - base
            fx = C[u, PX]
            fy = C[u, PY]
            tr = C[u, PRHO]
            tc = C[u, PCOND]
        mj = Q[j, QM]
        flux += mj * tr
        kx += fx
        ky += fy
        dde += mj * (C[u, PHEAT] + tc)
        vs = max(vs, C[u, PVS])
    return kx, ky, flux, dde, 0.0, vs


@njit(cache=True, error_model="numpy")
def _trad_density_row(i, a, Q, lists, C, compact):
    """The traditional scheme's density sum ``sum_j m_j g v_ij . r_ij`` of row ``i`` from the
    pair buffer's two extra columns (both factors symmetric in ``i, j``), in row order: the
    number :func:`_force_row` sums (a loop of its own, so that the m, n and v sums carry no
    scheme test per entry)."""
    start = lists[0]
    nbr = lists[1]
    rev = lists[2]
    lstart = lists[4]
    trho = 0.0
    base = lstart[i + 1] if compact else start[a]
    for k in range(start[i], start[i + 1]):
        j = nbr[k]
        u = rev[k] - (lstart[j + 1] if compact else base) if a <= j < i else k - base
        trho += Q[j, QM] * C[u, PG] * C[u, PVDX]
    return trho


@njit(cache=True, error_model="numpy")
def _block_cap(start, n, rows):
    """Entries of the largest block of ``rows`` rows: the rows of a per-thread buffer."""
    cap = 1
    for blk in range((n + rows - 1) // rows):
        cap = max(cap, start[min(n, (blk + 1) * rows)] - start[blk * rows])
    return cap


@njit(parallel=True, cache=True, error_model="numpy")
def _force_blocks(params, Q, lists, n, geo, rows, threads, rt):
    """:func:`pass_force`'s pairs and row sums by blocks of ``rows`` consecutive rows, each of
    ``threads`` shares of the blocks run in order by one thread with its own buffer of one
    block's entries: the sums of each row (``m_i a``, mass flux, dissipative ``de``, the
    traditional density sum, ``vsig``) into ``rt.dvx, dvy, drho, de, dh, vsig``."""
    start = lists[0]
    dvx = rt.dvx
    dvy = rt.dvy
    drho = rt.drho
    de = rt.de
    dh = rt.dh
    vsig = rt.vsig
    trad = params.scheme == SCHEME_TRADITIONAL
    low = lists[3].shape[0] == 0
    nblk = (n + rows - 1) // rows
    cap = _block_cap(start, n, rows)
    nt = max(1, min(threads, nblk))
    Cs = np.empty((nt, cap, pair_width(params.scheme)))
    for t in prange(nt):
        Ct = Cs[t]
        K = kernel_scratch()
        for blk in range(t * nblk // nt, (t + 1) * nblk // nt):
            a = blk * rows
            b = min(n, a + rows)
            for i in range(a, b):
                if low:
                    _pair_row_lm(i, a, Q, lists, n, params, geo, Ct, False, K)
                else:
                    _pair_row(i, a, Q, lists, n, params, geo, Ct, False)
            for i in range(a, b):
                kx, ky, flux, dde, trho, vs = _sum_row(i, a, Q, lists, Ct, False)
                if trad:
                    trho = _trad_density_row(i, a, Q, lists, Ct, False)
                dvx[i] = kx
                dvy[i] = ky
                drho[i] = flux
                de[i] = dde
                dh[i] = trho
                vsig[i] = vs


@njit(parallel=True, cache=True, error_model="numpy")
def pass_force(params, stp, box, nb, wk, rt, n, rows=0):
    """Forces, dissipation, totals, signal velocity and the CFL step of every real particle.

    Every scheme computes each pair once where both its rows are summed from one buffer
    (:func:`_pair_row`, then :func:`_sum_row`, and for traditional its density sum
    :func:`_trad_density_row`; pair symmetry), the results bit for bit those of the whole-row
    loop (:func:`_force_row`), which only the traditional scheme with the ``own`` gradient
    keeps (not symmetric, :func:`.state.pair_symmetric`):

    - up to :data:`.state.PAIR_ONCE_MAX` particles, one buffer of every pair (``Nbr.pair``):
      a ``prange`` over the rows fills it, a second sums every row;
    - beyond, blocks of :data:`.state.BLOCK_ROWS` consecutive rows (a patch of the plane: the
      slots are in cell order), each thread running its share of the blocks in order with its
      own buffer of one block (as many shares as ``Nbr.info[INFO_THREADS]`` says threads
      run): a pair within a block is computed once, a pair across two
      blocks by both (on the lattice 43 % of a row's entries are read, not computed). The
      block sums go through the rate arrays to the loop that finishes every particle.
      ``rows > 0`` asks for blocks of that many rows at any size (tests, benchmarks).

    Each row is summed in a fixed order by one thread: the result depends neither on the
    number of threads nor on the block size."""
    Q = wk.Q
    stat = wk.stat
    start = nb.start
    drho = rt.drho
    dvx = rt.dvx
    dvy = rt.dvy
    de = rt.de
    dh = rt.dh
    drho_s = rt.drho_s
    de_s = rt.de_s
    vsig = rt.vsig
    dtc = rt.dtc
    om = rt.om
    Pout = rt.P
    cout = rt.c
    cfl = stp.cfl
    cfl_force = stp.cfl_force
    trad = params.scheme == SCHEME_TRADITIONAL
    sym = pair_symmetric(params.scheme, params.grad_avg)
    blocks = sym and (rows > 0 or not pair_once(params.scheme, params.grad_avg, n))
    once = sym and not blocks
    if rows <= 0:
        rows = BLOCK_ROWS
    geo = box_geometry(box)
    lists = (start, nb.nbr, nb.rev, nb.w, nb.lstart)
    C = nb.pair
    low = nb.w.shape[0] == 0
    if once and low:
        for grp in prange((n + FORCE_ROWS - 1) // FORCE_ROWS):
            K = kernel_scratch()
            for i in range(grp * FORCE_ROWS, min(n, (grp + 1) * FORCE_ROWS)):
                _pair_row_lm(i, 0, Q, lists, n, params, geo, C, True, K)
    elif once:
        for i in prange(n):
            _pair_row(i, 0, Q, lists, n, params, geo, C, True)
    elif blocks:  # each row's sums into the rate arrays, finished below
        _force_blocks(params, Q, lists, n, geo, rows, nb.info[INFO_THREADS], rt)
    for i in prange(n):
        if blocks:
            kx, ky, flux, dde, trho, vs = dvx[i], dvy[i], drho[i], de[i], dh[i], vsig[i]
        elif once:
            kx, ky, flux, dde, trho, vs = _sum_row(i, 0, Q, lists, C, True)
            if trad:
                trho = _trad_density_row(i, 0, Q, lists, C, True)
        else:
            kx, ky, flux, dde, trho, vs = _force_row(i, Q, lists, n, params, geo)
        ri = Q[i, QRHO]
        hi = Q[i, QH]
        ax = kx / Q[i, QM]
        ay = ky / Q[i, QM]
        dvx[i] = ax
        dvy[i] = ay
        ds = -trho if trad else drho_s[i]
        drho_s[i] = ds
        de_s[i] = scheme_energy_rate(Q[i, QP], ri, ds)
        drho[i] = ds + flux
        de[i] = de_s[i] + dde
        dh[i] = h_rate(NDIM, hi, ri, drho[i]) if trad else 0.0
        vsig[i] = vs
        Pout[i] = Q[i, QP]
        cout[i] = Q[i, QC]
        dtc[i] = particle_step(cfl, cfl_force, hi, vs, math.sqrt(ax * ax + ay * ay))
        if stat[i] == OK and not (_finite(ax) and _finite(ay) and _finite(drho[i])
                                  and _finite(de[i]) and _finite(om[i])):
            stat[i] = NONFINITE


@njit(cache=True, error_model="numpy")
def first_failure(stat, n):
    """``(status, particle)`` of the first failing slot, or ``(OK, -1)``."""
    for i in range(n):
        if stat[i] != OK:
            return stat[i], i
    return OK, -1


@njit(cache=True, error_model="numpy")
def copy_ghost_pc(nb, wk, n):
    """The ghosts' force coefficients (``p``) from their sources, after :func:`pass_density`."""
    Q = wk.Q
    for g in range(nb.info[0]):
        Q[n + g, QPC] = Q[nb.gsrc[g], QPC]


@njit(cache=True, error_model="numpy")
def evaluate(params, stp, box, ev, st, pred, cst, rt, nb, wk, force):
    """Rates at the state ``ev`` (positions of ``st``; the rest ``st`` or ``pred``).

    Rebuilds the neighbour list first when ``force`` or when it is no longer valid (which
    re-sorts ``st``, ``pred`` and ``cst`` in place). Returns ``(status, particle, rebuilt,
    nb, wk)``; ``rt`` then holds the rates, ``wk`` the EOS state (``P``, ``c``, ``h``)."""
    n = st.x.shape[0]
    prepare(params, box, ev, cst, wk)
    status, i1 = first_failure(wk.stat, n)
    if status != OK:
        return status, i1, False, nb, wk
    rebuilt = force or not list_valid(params, box, ev, cst, nb)
    if rebuilt:
        status, nb, wk = rebuild(params, box, ev, st, pred, cst, nb, wk)
        if status != OK:
            return status, -1, True, nb, wk
        prepare(params, box, ev, cst, wk)
    refresh_ghosts(box, nb, wk, n)
    pass_density(params, box, nb, wk, rt, n)
    copy_ghost_pc(nb, wk, n)
    pass_force(params, stp, box, nb, wk, rt, n)
    status, i1 = first_failure(wk.stat, n)
    return status, i1, rebuilt, nb, wk
