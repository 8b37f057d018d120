"""Neighbour pairs over particles sorted by position (1-D sliding window), and order checks.

Particles stay sorted by ``x`` for the whole run (they may not overtake each other in 1-D
Lagrangian SPH; a swap is a failure of the run, see :func:`check_order`). A pair ``(i, j)``,
``i < j``, interacts when ``r = x_j - x_i <= q_max max(h_i, h_j)``; the test is written as
``r / h <= q_max`` in exactly the floating-point form the kernel uses
(:func:`pipeline.sph1d.kernel.kernel_wq`), so that the window and the kernel's truncation agree.

Layout of the pair list (CSR, i-major): the partners ``j > i`` of particle ``i`` are
``pj[start[i]:start[i+1]]`` in increasing order. Building it costs O(N x neighbours)
comparisons and no transcendental functions:

- ``fwd[i]``: the last ``j`` within ``i``'s own support (``r inv_h_i <= q_max``);
- ``bwd[j]``: the first ``i`` within ``j``'s support; ``reach[i] = max{j : bwd[j] <= i}``
  (a prefix maximum) bounds the partners that see ``i`` only through their larger ``h_j``.

Particles ``i+1..fwd[i]`` are all partners; between ``fwd[i]`` and ``reach[i]`` a particle is a
partner when ``r inv_h_j <= q_max``.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def pair_capacity(x, inv_h, q_max, fwd, reach):
    """Fill ``fwd`` and ``reach`` (see module docstring); return an upper bound of the pair count."""
    n = x.shape[0]
    for i in range(n):
        j = i
        while j + 1 < n and (x[j + 1] - x[i]) * inv_h[i] <= q_max:
            j += 1
        fwd[i] = j
        reach[i] = -1
    for j in range(n):
        i = j
        while i - 1 >= 0 and (x[j] - x[i - 1]) * inv_h[j] <= q_max:
            i -= 1
        if j > reach[i]:
            reach[i] = j
    total = 0
    run = -1
    for i in range(n):
        if reach[i] > run:
            run = reach[i]
        reach[i] = run if run > fwd[i] else fwd[i]
        total += reach[i] - i
    return total


@njit(cache=True)
def fill_pairs(x, inv_h, q_max, fwd, reach, start, pj):
    """Write the CSR pair list into ``start`` (int64[N+1]) and ``pj``; return the pair count.

    ``pj`` must hold at least :func:`pair_capacity` entries.
    """
    n = x.shape[0]
    k = 0
    for i in range(n):
        start[i] = k
        for j in range(i + 1, fwd[i] + 1):
            pj[k] = j
            k += 1
        for j in range(fwd[i] + 1, reach[i] + 1):
            if (x[j] - x[i]) * inv_h[j] <= q_max:
                pj[k] = j
                k += 1
    start[n] = k
    return k


@njit(cache=True)
def build_pairs(x, inv_h, q_max, fwd, reach, start, pj):
    """Pair list for sorted ``x``; returns ``(npairs, pj)`` with ``pj`` grown when too small."""
    cap = pair_capacity(x, inv_h, q_max, fwd, reach)
    if cap > pj.shape[0]:
        pj = np.empty(cap + cap // 4 + 16, dtype=np.int64)
    npairs = fill_pairs(x, inv_h, q_max, fwd, reach, start, pj)
    return npairs, pj


@njit(cache=True)
def check_order(x):
    """First ``i`` with ``x[i+1] <= x[i]`` (a swap or a collision of two particles), else -1."""
    for i in range(x.shape[0] - 1):
        if not x[i + 1] > x[i]:
            return i
    return -1
