"""Walls and periodic ends by ghost particles (docs/equations.md, boundaries).

An end is ``free`` (no ghosts), ``wall`` (mirror ghosts) or, at both ends together,
``periodic``. Ghosts are rebuilt at every rate evaluation from the real particles near an end
and put around the real ones in one sorted extended array, so that every phase of
:mod:`.rates` runs on it unchanged (real particle ``i`` has index ``nl + i`` there):

- a wall at ``x_w``: the ghost of ``i`` sits at ``2 x_w - x_i`` with ``v = -v_i`` and every other
  quantity copied (``m, rho, e, h``, material; after the per-particle pass also ``Omega`` and
  the force coefficient, :func:`copy_ghost_coefficients`);
- periodic ends, period ``L = x_right - x_left``: the ghost of ``i`` near the left end of the
  chain sits at ``x_i + L``, that of ``i`` near its right end at ``x_i - L``, all copied. The
  positions are not wrapped: the chain of particles is a ring, ``x_0 < ... < x_{N-1} < x_0 + L``
  (the order check includes the last inequality), and the pair of real ``i`` with the ghost of
  ``j`` is the pair at the minimum image distance.

Which particles get a ghost: those within ``q_max h_max`` of the end (of the wall, or of the
chain's first/last particle): a ghost is never closer to a real particle than its source is
to the end, so no interacting ghost is missed; ghosts beyond every support add no pair.
Ghosts act on real particles only: the rates computed for ghosts are discarded.
"""

import numpy as np
from numba import njit

from .state import BC_FREE, BC_PERIODIC, BC_WALL, OK, ORDER_SWAP, PERIOD_SHORT, WALL_CROSSED


@njit(cache=True)
def has_ghosts(params):
    """Whether any end is a wall or periodic."""
    return params.bc_left != BC_FREE or params.bc_right != BC_FREE


@njit(cache=True)
def check_ends(params, x):
    """``(status, i1, i2)``: a particle at or beyond a wall (``WALL_CROSSED``), or the periodic
    ring out of order (``ORDER_SWAP`` of the last and the first particle), else ``OK``."""
    n = x.shape[0]
    if params.bc_left == BC_PERIODIC:
        if not x[n - 1] < x[0] + (params.x_right - params.x_left):
            return ORDER_SWAP, n - 1, 0
        return OK, -1, -1
    if params.bc_left == BC_WALL and not x[0] > params.x_left:
        return WALL_CROSSED, 0, -1
    if params.bc_right == BC_WALL and not x[n - 1] < params.x_right:
        return WALL_CROSSED, n - 1, -1
    return OK, -1, -1


@njit(cache=True)
def check_period(params, h):
    """``(status, i)``: ``PERIOD_SHORT`` with the particle of the largest ``h`` when the period
    does not exceed ``2 q_max h_max`` (periodic ends only), else ``(OK, -1)``."""
    if params.bc_left != BC_PERIODIC:
        return OK, -1
    k = 0
    for i in range(h.shape[0]):
        if h[i] > h[k]:
            k = i
    if not params.x_right - params.x_left > 2.0 * params.q_max * h[k]:
        return PERIOD_SHORT, k
    return OK, -1


@njit(cache=True)
def _count(params, x, reach, left):
    """Ghosts on the left (``left``) or right side of the extended array."""
    n = x.shape[0]
    kind = params.bc_left if left else params.bc_right
    k = 0
    if kind == BC_WALL:
        if left:
            while k < n and x[k] - params.x_left <= reach:
                k += 1
        else:
            while k < n and params.x_right - x[n - 1 - k] <= reach:
                k += 1
    elif kind == BC_PERIODIC:
        # the left side holds images of the chain's right end, and vice versa
        if left:
            while k < n and x[n - 1] - x[n - 1 - k] <= reach:
                k += 1
        else:
            while k < n and x[k] - x[0] <= reach:
                k += 1
    return k


@njit(cache=True)
def ghost_layout(params, x, h):
    """``(nl, src, xe, sign)`` of the extended array: ``nl`` left ghosts, then the ``N`` real
    particles, then the right ghosts; ``src[k]`` the real particle copied to ``k``, ``xe[k]``
    its position, ``sign[k]`` the factor of its velocity (-1 for a wall's mirror)."""
    n = x.shape[0]
    hmax = 0.0
    for i in range(n):
        hmax = max(hmax, h[i])
    reach = params.q_max * hmax
    period = params.x_right - params.x_left
    nl = _count(params, x, reach, True)
    nr = _count(params, x, reach, False)
    ne = nl + n + nr
    src = np.empty(ne, dtype=np.int64)
    xe = np.empty(ne)
    sign = np.ones(ne)
    for k in range(nl):
        if params.bc_left == BC_WALL:
            s = nl - 1 - k
            xe[k] = 2.0 * params.x_left - x[s]
            sign[k] = -1.0
        else:
            s = n - nl + k
            xe[k] = x[s] - period
        src[k] = s
    for i in range(n):
        src[nl + i] = i
        xe[nl + i] = x[i]
    for g in range(nr):
        k = nl + n + g
        if params.bc_right == BC_WALL:
            s = n - 1 - g
            xe[k] = 2.0 * params.x_right - x[s]
            sign[k] = -1.0
        else:
            s = g
            xe[k] = x[s] + period
        src[k] = s
    return nl, src, xe, sign


@njit(cache=True)
def gather(a, src):
    """``a[src]`` as a new array (the extended copy of a per-particle array)."""
    out = np.empty(src.shape[0], dtype=a.dtype)
    for k in range(src.shape[0]):
        out[k] = a[src[k]]
    return out


@njit(cache=True)
def scatter_real(ext, nl, out):
    """``out[i] = ext[nl + i]``: a real particle's value back from the extended array."""
    for i in range(out.shape[0]):
        out[i] = ext[nl + i]


@njit(cache=True)
def copy_ghost_coefficients(nl, n, src, om, pc):
    """A ghost's ``Omega`` and force coefficient are its source particle's (its own sums see
    only part of a neighbourhood): ``om[k] = om[nl + src[k]]``, same for ``pc``."""
    for k in range(src.shape[0]):
        if k < nl or k >= nl + n:
            om[k] = om[nl + src[k]]
            pc[k] = pc[nl + src[k]]
