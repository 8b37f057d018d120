"""Time integration, whole chunks of steps in one call (docs/equations.md, time step and
integrators; paper eqs. 28-31). The step is fixed, or chosen every step (``cfl``,
:mod:`.timestep`).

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

One step is three phases around the rate evaluation :func:`.rates.compute_rates`:
:func:`kick_drift` (first half kick, drift, kdk prediction), the order check, :func:`kick`
(second half kick and state check); :func:`advance` runs whole chunks of steps. Numba compiles
the callees into ``advance`` and keys this file's cache on this file only: after an edit of
another file of ``pipeline/sph`` the cache must be cleared (``make`` and the tests' conftest do
it when any file there is newer than the cache).

For m, n, v ``h`` is not a state variable: it is ``eta m / rho`` of the state; for
traditional it is kicked with ``dh/dt``. After every drift the particle order is checked; after
every step the state is checked for non-finite values and ``rho <= 0``; each rate evaluation
checks ``c^2 > 0``. A failure stops the chunk and is returned as a status code, the step and
up to two particle indices; the arrays then hold the state at failure.

Diagnostics (``J, sum m|v|, K, U, sum m(v^2/2+|e|)``) are written at every global step that is
a multiple of ``diag_every`` and, when asked, at the chunk's last step.
"""

import numpy as np
from numba import njit

from ..sph.dimension import h_from_density
from .kernel import NDIM
from .neighbours import check_order
from .rates import compute_rates
from ..sph.strength import kick_stress
from ..sph.schemes import SCHEME_TRADITIONAL
from .boundaries import check_ends, has_ghosts
from .state import (DT_COLLAPSED, NONFINITE, OK, ORDER_SWAP, RHO_NONPOSITIVE, TIMESTEP_CFL, State,
                    isfinite, new_work)
from ..sph.timestep import DT_FLOOR, cfl_step, step_to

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
def kick_drift(params, state, rates, pred, dt):
    """First half kick (eq. 29) and drift (eq. 30); for kdk also the state ``pred`` predicted
    to the step's end with the same rates. One fused pass; returns the first particle whose
    new position is not finite, else -1."""
    x, v, rho, e, h = state.x, state.v, state.rho, state.e, state.h
    dv, drho, de, dh = rates.dv, rates.drho, rates.de, rates.dh
    vp, rp, ep, hp = pred.v, pred.rho, pred.e, pred.h
    trad = params.scheme == SCHEME_TRADITIONAL
    kdk = params.integrator == KDK
    half = 0.5 * dt
    bad_x = -1
    for i in range(x.shape[0]):
        vi = v[i] + half * dv[i]
        v[i] = vi
        rho[i] += half * drho[i]
        e[i] += half * de[i]
        if trad:
            h[i] += half * dh[i]
        xi = x[i] + dt * vi
        x[i] = xi
        if bad_x < 0 and not isfinite(xi):
            bad_x = i
        if kdk:
            vp[i] = vi + half * dv[i]
            rp[i] = rho[i] + half * drho[i]
            ep[i] = e[i] + half * de[i]
            hp[i] = h[i] + half * dh[i] if trad else h[i]
    return bad_x


@njit(cache=True)
def kick(params, state, m, rates, dt):
    """Second half kick (eq. 31; kdk: with the new rates), ``h = eta m/rho`` (m, n, v), and the
    state check; returns ``(status, particle)`` of the first non-finite value or ``rho <= 0``."""
    v, rho, e, h = state.v, state.rho, state.e, state.h
    dv, drho, de, dh = rates.dv, rates.drho, rates.de, rates.dh
    trad = params.scheme == SCHEME_TRADITIONAL
    eta = params.eta
    half = 0.5 * dt
    bad_s = OK
    bad_i = -1
    for i in range(v.shape[0]):
        v[i] += half * dv[i]
        rho[i] += half * drho[i]
        e[i] += half * de[i]
        if trad:
            h[i] += half * dh[i]
        elif rho[i] > 0.0:
            h[i] = h_from_density(NDIM, eta, m[i], rho[i])
        if bad_s == OK:
            if not (isfinite(v[i]) and isfinite(rho[i]) and isfinite(e[i]) and isfinite(h[i])):
                bad_s = NONFINITE
                bad_i = i
            elif not rho[i] > 0.0:
                bad_s = RHO_NONPOSITIVE
                bad_i = i
    return bad_s, bad_i


@njit(cache=True)
def failed(st, step, at, i1, i2, ndiag, pairs, t, state):
    """The return tuple of :func:`advance` for a failure found in ``state``."""
    rho_f = state.rho[i1] if i1 >= 0 else np.nan
    e_f = state.e[i1] if i1 >= 0 else np.nan
    return st, step, at, i1, i2, ndiag, pairs, t, rho_f, e_f


@njit(cache=True)
def advance(params, state, m, mats, rates, pairs, diag, ndiag, chunk, stren):
    """Advance ``state`` in place by ``chunk.nsteps`` steps of ``chunk.dt`` (``fixed``), or by
    cfl steps (:mod:`.timestep`) until ``chunk.t_stop`` but at most ``chunk.nsteps`` steps.

    ``chunk.step0``: global index of the first step. ``fixed``: the time after global step ``s``
    is ``(s+1) dt`` except after the chunk's last step, where it is ``chunk.t_stop`` (so that a
    shortened last step ends exactly at ``t_end``, and the times do not depend on how a run is
    cut into chunks). ``cfl``: each step is chosen before the first kick from the rates at its
    start, from ``chunk.t0`` on, the last one shortened to end exactly at ``chunk.t_stop``; the
    steps are written to ``diag.dts[step]``. ``chunk.have_rates``: ``rates`` hold ``f`` at the
    current state (kdk carries them over between chunks; on ``False`` they are computed first).
    Diagnostics rows are appended to ``diag`` from row ``ndiag`` at every global step that is a
    multiple of ``diag.every`` and, with ``chunk.diag_last``, at the step ending at ``t_stop``.

    Returns ``(status, fail_step, fail_at, i1, i2, ndiag, pairs, t, rho_f, e_f)``: ``fail_step`` is the
    global index of the step in which the failure happened, ``fail_at`` the global step index
    of the time the failing state belongs to (``fail_step`` for the paper integrator's rates at
    step k, ``fail_step + 1`` after the drift), ``i1, i2`` the particles (``i2`` only for an
    order swap, else -1), ``t`` that state's time, ``rho_f, e_f`` particle ``i1``'s density and
    energy in the state that failed (for kdk's second rates: the predicted state). On success ``fail_step = fail_at`` = the
    global index after the last step taken and ``t`` the time reached.
    """
    n = state.x.shape[0]
    # room for the ghosts of walls and periodic ends, allocated once per chunk
    work = new_work(n, n // 8 + 256 if has_ghosts(params) else 0)
    pred = State(state.x, np.empty(n), np.empty(n), np.empty(n), np.empty(n))
    cfl = params.timestep == TIMESTEP_CFL
    ghosts = has_ghosts(params)
    nsteps, dt, t = chunk.nsteps, chunk.dt, chunk.t0
    done = chunk.step0 + nsteps
    for k in range(nsteps):
        step = chunk.step0 + k
        if params.integrator == PAPER or (k == 0 and not chunk.have_rates):
            # eq. (28): rates at step k (paper: every step; kdk: only when not carried over)
            st, i1, pairs = compute_rates(params, state, m, mats, rates, work, pairs, stren,
                                          stren.sxx)
            if st != OK:
                return failed(st, step, step, i1, -1, ndiag, pairs, t, state)
        last = k == nsteps - 1
        if cfl:
            dt, last = step_to(cfl_step(params, state.h, rates), t, chunk.t_stop)
            if not (last or dt > DT_FLOOR * (chunk.t_stop - t)):
                return failed(DT_COLLAPSED, step, step, -1, -1, ndiag, pairs, t, state)
            diag.dts[step] = dt
            t_new = chunk.t_stop if last else t + dt
        else:
            t_new = chunk.t_stop if last else (step + 1) * dt
        bad_x = kick_drift(params, state, rates, pred, dt)
        if stren.on:
            kick_stress(stren, mats.material, rates.P, dt, params.integrator == KDK)
        if bad_x >= 0:
            return failed(NONFINITE, step, step + 1, bad_x, -1, ndiag, pairs, t_new, state)
        bad = check_order(state.x)
        if bad >= 0:
            return failed(ORDER_SWAP, step, step + 1, bad, bad + 1, ndiag, pairs, t_new, state)
        if ghosts:
            st, i1, i2 = check_ends(params, state.x)
            if st != OK:
                return failed(st, step, step + 1, i1, i2, ndiag, pairs, t_new, state)
        if params.integrator == KDK:
            st, i1, pairs = compute_rates(params, pred, m, mats, rates, work, pairs, stren,
                                          stren.sxx_p)
            if st != OK:
                return failed(st, step, step + 1, i1, -1, ndiag, pairs, t_new, pred)
        st, i1 = kick(params, state, m, rates, dt)
        if stren.on:
            kick_stress(stren, mats.material, rates.P, dt, False)
        if st != OK:
            return failed(st, step, step + 1, i1, -1, ndiag, pairs, t_new, state)
        t = t_new
        if (step + 1) % diag.every == 0 or (chunk.diag_last and last):
            diag.t[ndiag] = t
            diagnostics(m, state.v, state.e, diag.values, ndiag)
            ndiag += 1
        if cfl and last:
            done = step + 1
            break
    return OK, done, done, -1, -1, ndiag, pairs, t, np.nan, np.nan
