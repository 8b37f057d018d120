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
def ghost_counts(params, x, h):
    """``(nl, nr)``: the ghosts on each side of the extended array (the particles within
    ``q_max h_max`` of the end)."""
    hmax = 0.0
    for i in range(h.shape[0]):
        hmax = max(hmax, h[i])
    reach = params.q_max * hmax
    return _count(params, x, reach, True), _count(params, x, reach, False)


@njit(cache=True)
def ghost_layout(params, x, nl, src, xe, sign):
    """The extended array: ``nl`` left ghosts, then the ``N`` real particles, then the right
    ghosts (``src.shape[0] - nl - N``); writes ``src[k]`` (the real particle copied to ``k``),
    ``xe[k]`` (its position) and ``sign[k]`` (the factor of its velocity: -1 for a wall's
    mirror)."""
    n = x.shape[0]
    nr = src.shape[0] - nl - n
    period = params.x_right - params.x_left
    for k in range(nl):
        if params.bc_left == BC_WALL:
            s = nl - 1 - k
            xe[k] = 2.0 * params.x_left - x[s]
            sign[k] = -1.0
        else:
            s = n - nl + k
            xe[k] = x[s] - period
            sign[k] = 1.0
        src[k] = s
    for i in range(n):
        src[nl + i] = i
        xe[nl + i] = x[i]
        sign[nl + i] = 1.0
    for g in range(nr):
        k = nl + n + g
        if params.bc_right == BC_WALL:
            s = n - 1 - g
            xe[k] = 2.0 * params.x_right - x[s]
            sign[k] = -1.0
        else:
            s = g
            xe[k] = x[s] + period
            sign[k] = 1.0
        src[k] = s


@njit(cache=True)
def gather(state, m, material, src, sign, ext, me, mat_e):
    """Fill the extended copies ``ext`` (``x`` already placed), ``me``, ``mat_e``: particle
    ``k`` is a copy of ``src[k]``, its velocity times ``sign[k]``; one pass."""
    v, rho, e, h = state.v, state.rho, state.e, state.h
    for k in range(src.shape[0]):
        s = src[k]
        ext.v[k] = sign[k] * v[s]
        ext.rho[k] = rho[s]
        ext.e[k] = e[s]
        ext.h[k] = h[s]
        me[k] = m[s]
        mat_e[k] = material[s]


@njit(cache=True)
def scatter_real(ext, nl, out):
    """The real particles' rates back from the extended array: ``out.f[i] = ext.f[nl + i]``
    for every field of :data:`.state.Rates`; one pass."""
    for i in range(out.drho.shape[0]):
        k = nl + i
        out.drho[i] = ext.drho[k]
        out.dv[i] = ext.dv[k]
        out.de[i] = ext.de[k]
        out.dh[i] = ext.dh[k]
        out.drho_s[i] = ext.drho_s[k]
        out.de_s[i] = ext.de_s[k]
        out.P[i] = ext.P[k]
        out.c[i] = ext.c[k]
        out.om[i] = ext.om[k]
        out.vsig[i] = ext.vsig[k]


@njit(cache=True)
def copy_ghost_coefficients(nl, n, src, om, pc):
    """A ghost's ``Omega`` and force coefficient are its source particle's (its own sums see
    only part of a neighbourhood): ``om[k] = om[nl + src[k]]``, same for ``pc``."""
    for k in range(src.shape[0]):
        if k < nl or k >= nl + n:
            om[k] = om[nl + src[k]]
            pc[k] = pc[nl + src[k]]
