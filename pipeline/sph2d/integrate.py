"""Time integration in 2D (docs/equations.md, time integration and time step).

``kdk`` and ``paper`` exactly as the 1D layer (:mod:`pipeline.sph1d.integrate`) with vectors:

- ``kdk``: ``u^{k+1/2} = u^k + dt/2 f^k``, ``x^{k+1} = x^k + dt v^{k+1/2}``,
  ``f^{k+1} = f(x^{k+1}, u^{k+1/2} + dt/2 f^k)``, ``u^{k+1} = u^{k+1/2} + dt/2 f^{k+1}``; the
  rates are carried over to the next step (one evaluation per step);
- ``paper`` (eqs. 28-31 as printed): both half kicks with ``f^k``.

Held particles (docs/equations.md, held particles): the first ``iv[IV_HELD]`` particles of
the original order (``Const.order[slot] < iv[IV_HELD]``) keep their velocity: after every
rate evaluation :func:`hold` sets their acceleration to zero (only when the run has any, so
that every other run is the same to the bit). They still take part in every sum; their density,
energy (and stress) evolve.

Time step: ``fixed`` (``dt``; the run's last step ``dt_last`` ends exactly at ``t_end``) or
``cfl``: ``dt = min_i min(C_cfl h_i / vsig_i, C_force sqrt(h_i / |a_i|))``, ``dt <= dt_max``,
chosen before the first kick from the rates at the current state, shortened to land on the
target time exactly (and halved when a full step would leave less than itself).

The step control (``Ctl.iv``, ``Ctl.fs``) is indexed by the named slots of :mod:`.state`
(``IV_STEP``, ``IV_STATUS``, ``FS_T``, ...).
"""

import math

from numba import njit, prange

from pipeline.sph.dimension import h_from_density

from .kernel import NDIM
from .rates import _finite, evaluate, first_failure
from .state import (CFL, DT_INVALID, FIXED, FS_DT_LAST, FS_T, FS_T_END, FS_T_FAIL, FS_T_TARGET,
                    IV_DIAG_ROWS, IV_FAIL_SLOT, IV_FAIL_STEP, IV_HAVE_RATES, IV_HELD, IV_MAX_STEPS,
                    IV_NSTEPS, IV_REBUILD, IV_STATUS, IV_STEP, IV_TARGET_STEP, KDK, NONFINITE, OK,
                    RHO_NONPOSITIVE, SCHEME_TRADITIONAL, State)


@njit(cache=True, error_model="numpy")
def diagnostics(st, cst, out, row):
    """``out[row]`` = the columns of :data:`.state.DIAG_NAMES`."""
    px = py = am = ke = ie = pa = aa = ea = 0.0
    for i in range(st.x.shape[0]):
        m = cst.m[i]
        mvx = m * st.vx[i]
        mvy = m * st.vy[i]
        k = 0.5 * (mvx * st.vx[i] + mvy * st.vy[i])
        u = m * st.e[i]
        lz = st.x[i] * mvy - st.y[i] * mvx
        px += mvx
        py += mvy
        am += lz
        ke += k
        ie += u
        pa += math.sqrt(mvx * mvx + mvy * mvy)
        aa += abs(lz)
        ea += k + abs(u)
    out[row, 0] = px
    out[row, 1] = py
    out[row, 2] = am
    out[row, 3] = ke
    out[row, 4] = ie
    out[row, 5] = pa
    out[row, 6] = aa
    out[row, 7] = ea


@njit(cache=True, error_model="numpy")
def hold(rt, order, n_held):
    """Zero the acceleration of the held particles (original index below ``n_held``)."""
    if n_held <= 0:
        return
    for i in range(order.shape[0]):
        if order[i] < n_held:
            rt.dvx[i] = 0.0
            rt.dvy[i] = 0.0


@njit(parallel=True, cache=True, error_model="numpy")
def _kick_drift(st, pred, rt, half, dt, trad, kdk, stat):
    """First half kick, drift, and (kdk) the state predicted to the next step."""
    x = st.x
    y = st.y
    vx = st.vx
    vy = st.vy
    rho = st.rho
    e = st.e
    h = st.h
    pvx = pred.vx
    pvy = pred.vy
    prho = pred.rho
    pe = pred.e
    ph = pred.h
    drho = rt.drho
    dvx = rt.dvx
    dvy = rt.dvy
    de = rt.de
    dh = rt.dh
    for i in prange(x.shape[0]):
        a = vx[i] + half * dvx[i]
        b = vy[i] + half * dvy[i]
        vx[i] = a
        vy[i] = b
        rho[i] += half * drho[i]
        e[i] += half * de[i]
        if trad:
            h[i] += half * dh[i]
        x[i] += dt * a
        y[i] += dt * b
        if kdk:
            pvx[i] = a + half * dvx[i]
            pvy[i] = b + half * dvy[i]
            prho[i] = rho[i] + half * drho[i]
            pe[i] = e[i] + half * de[i]
            ph[i] = h[i] + half * dh[i] if trad else h[i]
        stat[i] = OK if (_finite(x[i]) and _finite(y[i])) else NONFINITE


@njit(parallel=True, cache=True, error_model="numpy")
def _kick(st, m, rt, half, trad, eta, stat):
    """Second half kick; ``h = eta (m/rho)^(1/2)`` for m, n, v; the state checks."""
    x = st.x
    y = st.y
    vx = st.vx
    vy = st.vy
    rho = st.rho
    e = st.e
    h = st.h
    drho = rt.drho
    dvx = rt.dvx
    dvy = rt.dvy
    de = rt.de
    dh = rt.dh
    for i in prange(x.shape[0]):
        vx[i] += half * dvx[i]
        vy[i] += half * dvy[i]
        rho[i] += half * drho[i]
        e[i] += half * de[i]
        if trad:
            h[i] += half * dh[i]
        elif rho[i] > 0.0:
            h[i] = h_from_density(NDIM, eta, m[i], rho[i])
        s = OK
        if not (_finite(vx[i]) and _finite(vy[i]) and _finite(rho[i]) and _finite(e[i])
                and _finite(h[i])):
            s = NONFINITE
        elif not rho[i] > 0.0:
            s = RHO_NONPOSITIVE
        stat[i] = s


@njit(cache=True, error_model="numpy")
def choose_dt(stp, rt, ctl, step, t):
    """``(dt, t after the step)`` under the fixed or CFL rule (module docstring)."""
    fs = ctl.fs
    iv = ctl.iv
    if stp.timestep == FIXED:
        if step + 1 == iv[IV_NSTEPS]:
            return fs[FS_DT_LAST], fs[FS_T_END]
        return stp.dt, (step + 1) * stp.dt
    dt = math.inf
    for i in range(rt.dtc.shape[0]):
        dt = min(dt, rt.dtc[i])
    if stp.dt_max > 0.0:
        dt = min(dt, stp.dt_max)
    rem = fs[FS_T_TARGET] - t
    if not (dt > 0.0 and _finite(dt)):
        return -1.0, t
    if dt >= rem:
        return rem, fs[FS_T_TARGET]
    if 2.0 * dt > rem:
        dt = 0.5 * rem
    return dt, t + dt


@njit(cache=True, error_model="numpy")
def _fail(ctl, status, slot, step, t):
    ctl.iv[IV_STATUS] = status
    ctl.iv[IV_FAIL_SLOT] = slot
    ctl.iv[IV_FAIL_STEP] = step
    ctl.fs[FS_T_FAIL] = t


@njit(cache=True, error_model="numpy")
def advance(params, stp, box, st, pred, cst, rt, nb, wk, ctl):
    """Advance until the target (step or time) or ``iv[IV_MAX_STEPS]`` steps; returns
    ``(nb, wk)`` (grown buffers). A failure stops with ``iv[IV_STATUS] != OK``; the arrays then
    hold the state at failure."""
    fs = ctl.fs
    iv = ctl.iv
    n = st.x.shape[0]
    trad = params.scheme == SCHEME_TRADITIONAL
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
            status, i1, rb, nb, wk = evaluate(params, stp, box, st, st, pred, cst, rt, nb, wk, iv[IV_REBUILD] != 0)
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
        half = 0.5 * dt
        _kick_drift(st, pred, rt, half, dt, trad, kdk, wk.stat)
        status, i1 = first_failure(wk.stat, n)
        if status == OK and kdk:
            ev = State(st.x, st.y, pred.vx, pred.vy, pred.rho, pred.e, pred.h)
            status, i1, rb, nb, wk = evaluate(params, stp, box, ev, st, pred, cst, rt, nb, wk, iv[IV_REBUILD] != 0)
            if rb:
                iv[IV_REBUILD] = 0
            hold(rt, cst.order, iv[IV_HELD])
        if status == OK:
            _kick(st, cst.m, rt, half, trad, params.eta, wk.stat)
            status, i1 = first_failure(wk.stat, n)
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
