"""The ``cfl`` time step (docs/equations.md, time step): one global step from the current state,

``dt = min_i min(C_cfl h_i / vsig_i, C_force sqrt(h_i / |a_i|))``, ``dt <= dt_max``,

with ``vsig_i = max(c_i, max_j vsig_ij)`` (``Rates.vsig``, accumulated in the pair pass of the
last rate evaluation) and ``a_i`` that evaluation's acceleration (``Rates.dv``; a particle with
``a_i = 0`` sets no force limit). With kdk these are the rates at step ``k`` carried over from
the previous step, so choosing the step is one pass over the particles, no extra rate
evaluation.
"""

import math

from numba import njit

#: a cfl step shorter than this fraction of the time left to the next stop is a failure
#: (``DT_COLLAPSED``: the run would not finish), not a run of ever-shorter steps
DT_FLOOR = 1e-12
#: a step that would end within this fraction of a step before the next stop is stretched to
#: it (no step of round-off size is left over)
DT_STRETCH = 1e-9


@njit(cache=True, error_model="numpy")
def cfl_step(params, h, rates):
    """The cfl step of the formula above (``params.dt_max`` is ``inf`` when unset)."""
    vsig, dv = rates.vsig, rates.dv
    c_cfl, c_force = params.cfl, params.cfl_force
    dt = params.dt_max
    for i in range(h.shape[0]):
        dt = min(dt, particle_step(c_cfl, c_force, h[i], vsig[i], abs(dv[i])))
    return dt


@njit(cache=True, error_model="numpy")
def particle_step(c_cfl, c_force, h, vsig, acc):
    """One particle's cfl step ``min(C_cfl h / vsig, C_force sqrt(h / |a|))`` (the second
    only where ``|a| > 0``); ``acc = |a|`` (every dimension: 2D passes the vector's norm)."""
    d = c_cfl * h / vsig
    if acc > 0.0:
        d = min(d, c_force * math.sqrt(h / acc))
    return d


@njit(cache=True, error_model="numpy")
def step_to(dt, t, t_stop):
    """``(dt, last)``: ``dt`` shortened (or stretched by at most ``DT_STRETCH``) so that a step
    from ``t`` ends exactly at ``t_stop`` when it would reach it."""
    left = t_stop - t
    if dt * (1.0 + DT_STRETCH) >= left:
        return left, True
    return dt, False
