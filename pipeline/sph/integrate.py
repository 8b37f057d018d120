"""Time integration (spec §5; paper eqs. 28-31): whole chunks of fixed steps in one call.

Two integrators (codes as ``pipeline.config.INTEGRATORS``' order):

- ``kdk`` (0): kick-drift-kick leapfrog. With ``f^k`` the rates at step ``k``::

      u^{k+1/2} = u^k + dt/2 f^k                      u = (v, rho, e[, h])
      x^{k+1}   = x^k + dt v^{k+1/2}
      f^{k+1}   = f(x^{k+1}, u^{k+1/2} + dt/2 f^k)    (state predicted to k+1)
      u^{k+1}   = u^{k+1/2} + dt/2 f^{k+1}

  ``f^{k+1}`` is reused for the next step's first kick: one rate evaluation per step.
  Second order (time-reversible for velocity-independent forces).
- ``paper`` (1): eqs. (28)-(31) as printed: both half kicks use ``f^k``, i.e.
  ``u^{k+1} = u^k + dt f^k`` and ``x^{k+1} = x^k + dt (v^k + dt/2 dv^k)``. First order in the
  rates of ``rho`` and ``e``.

``scheme`` and ``grad_avg`` are passed through to :func:`.schemes.compute_rates` (for the
traditional scheme ``grad_avg`` is ``GRAD_MEAN``, ``GRAD_HBAR`` or the non-conservative
``GRAD_OWN``). Numba compiles ``compute_rates`` into ``advance`` and keys this file's cache on
its *content* (a hash, not its time stamp): after an edit of ``schemes.py`` alone, ``advance``
would keep the old ``compute_rates`` from the cache; clear the cache (``make clean``) then.

For m, n, v ``h`` is not a state variable: it is ``eta m / rho`` of the state (spec §1); for
traditional it is kicked with ``dh/dt``. After every drift the particle order is checked; after
every step the state is checked for non-finite values and ``rho <= 0``; each rate evaluation
checks ``c^2 > 0``. A failure stops the chunk and is returned as a status code, the step and
up to two particle indices; the arrays then hold the state at failure.

Diagnostics (``J, sum m|v|, K, U, sum m(v^2/2+|e|)``) are written at every global step that is
a multiple of ``diag_every`` and, when asked, at the chunk's last step.
"""

import numpy as np
from numba import njit

from .neighbours import check_order
from .schemes import (NONFINITE, OK, ORDER_SWAP, RHO_NONPOSITIVE, SCHEME_TRADITIONAL,
                      compute_rates, _isfinite)

KDK = 0
PAPER = 1


@njit(cache=True)
def diagnostics(m, v, e, out, row):
    """``out[row] = (J, sum m|v|, K, U, sum m (v^2/2 + |e|))``."""
    jm = 0.0
    ja = 0.0
    ke = 0.0
    ie = 0.0
    ea = 0.0
    for i in range(m.shape[0]):
        mv = m[i] * v[i]
        k = 0.5 * mv * v[i]
        u = m[i] * e[i]
        jm += mv
        ja += abs(mv)
        ke += k
        ie += u
        ea += k + abs(u)
    out[row, 0] = jm
    out[row, 1] = ja
    out[row, 2] = ke
    out[row, 3] = ie
    out[row, 4] = ea


@njit(cache=True)
def advance(integrator, scheme, grad_avg, eta, q_max, alpha_p, alpha_v, beta_v, alpha_e,
            x, v, rho, e, h, m, material, mat_kind, mat_par,
            P, c, om, drho, dv, de, dh, drho_s, de_s, have_rates,
            step0, nsteps, dt, t_stop, diag_every, diag_last, diag_t, diag, ndiag,
            pj, gi, gj, gb):
    """Advance the state ``(x, v, rho, e, h)`` by ``nsteps`` steps of ``dt`` in place.

    ``step0``: global index of the first step; the time after global step ``s`` is ``(s+1) dt``
    except after the chunk's last step, where it is ``t_stop`` (so that a shortened last step
    ends exactly at ``t_end``, and the times do not depend on how a run is cut into chunks).
    ``have_rates``: the rate arrays hold ``f`` at the current state (kdk carries them over
    between chunks; on ``False`` they are computed first). Diagnostics rows are appended to
    ``diag_t``/``diag`` from row ``ndiag``.

    Returns ``(status, fail_step, fail_at, i1, i2, ndiag, pj, gi, gj, gb)``: ``fail_step`` is
    the global index of the step in which the failure happened, ``fail_at`` the global step
    index of the time the failing state belongs to (``fail_step`` for the paper integrator's
    rates at step k, ``fail_step + 1`` after the drift), ``i1, i2`` the particles (``i2`` only
    for an order swap, else -1). On success ``fail_step = fail_at = step0 + nsteps``.
    """
    n = x.shape[0]
    trad = scheme == SCHEME_TRADITIONAL
    inv_h = np.empty(n)
    sw = np.empty(n)
    dw = np.empty(n)
    pc = np.empty(n)
    fwd = np.empty(n, dtype=np.int64)
    reach = np.empty(n, dtype=np.int64)
    start = np.empty(n + 1, dtype=np.int64)
    vp = np.empty(n)
    rp = np.empty(n)
    ep = np.empty(n)
    hp = np.empty(n)
    half = 0.5 * dt

    for k in range(nsteps):
        step = step0 + k
        if integrator == PAPER or (k == 0 and not have_rates):
            # eq. (28): rates at step k (paper: every step; kdk: only when not carried over)
            st, i1, pj, gi, gj, gb = compute_rates(
                scheme, grad_avg, eta, q_max, alpha_p, alpha_v, beta_v, alpha_e,
                x, v, rho, e, h, m, material, mat_kind, mat_par,
                P, c, om, drho, dv, de, dh, drho_s, de_s,
                inv_h, sw, dw, pc, fwd, reach, start, pj, gi, gj, gb)
            if st != OK:
                return st, step, step, i1, -1, ndiag, pj, gi, gj, gb
        # first half kick (eq. 29), drift (eq. 30) and, for kdk, the state predicted to k+1;
        # one fused pass over the particles
        bad_x = -1
        for i in range(n):
            vi = v[i] + half * dv[i]
            v[i] = vi
            rho[i] += half * drho[i]
            e[i] += half * de[i]
            if trad:
                h[i] += half * dh[i]
            xi = x[i] + dt * vi
            x[i] = xi
            if bad_x < 0 and not _isfinite(xi):
                bad_x = i
            if integrator == KDK:
                vp[i] = vi + half * dv[i]
                rp[i] = rho[i] + half * drho[i]
                ep[i] = e[i] + half * de[i]
                hp[i] = h[i] + half * dh[i] if trad else h[i]
        if bad_x >= 0:
            return NONFINITE, step, step + 1, bad_x, -1, ndiag, pj, gi, gj, gb
        bad = check_order(x)
        if bad >= 0:
            return ORDER_SWAP, step, step + 1, bad, bad + 1, ndiag, pj, gi, gj, gb
        if integrator == KDK:
            st, i1, pj, gi, gj, gb = compute_rates(
                scheme, grad_avg, eta, q_max, alpha_p, alpha_v, beta_v, alpha_e,
                x, vp, rp, ep, hp, m, material, mat_kind, mat_par,
                P, c, om, drho, dv, de, dh, drho_s, de_s,
                inv_h, sw, dw, pc, fwd, reach, start, pj, gi, gj, gb)
            if st != OK:
                return st, step, step + 1, i1, -1, ndiag, pj, gi, gj, gb
        # second half kick (eq. 31; kdk: with the new rates), and the state check
        bad_s = OK
        bad_i = -1
        for i in range(n):
            v[i] += half * dv[i]
            rho[i] += half * drho[i]
            e[i] += half * de[i]
            if trad:
                h[i] += half * dh[i]
            elif rho[i] > 0.0:
                h[i] = eta * m[i] / rho[i]
            if bad_s == OK:
                if not (_isfinite(v[i]) and _isfinite(rho[i]) and _isfinite(e[i]) and _isfinite(h[i])):
                    bad_s = NONFINITE
                    bad_i = i
                elif not rho[i] > 0.0:
                    bad_s = RHO_NONPOSITIVE
                    bad_i = i
        if bad_s != OK:
            return bad_s, step, step + 1, bad_i, -1, ndiag, pj, gi, gj, gb
        done = step + 1
        if done % diag_every == 0 or (diag_last and k == nsteps - 1):
            diag_t[ndiag] = t_stop if k == nsteps - 1 else (step + 1) * dt
            diagnostics(m, v, e, diag, ndiag)
            ndiag += 1
    return OK, step0 + nsteps, step0 + nsteps, -1, -1, ndiag, pj, gi, gj, gb
