"""The grouped arguments of the Numba layer: module-level namedtuples of arrays and scalars.

Numba compiles a namedtuple to a plain struct (no boxing, no reference counting beyond that of
its arrays) and caches functions that take one, unlike jitclass or structref. Each type is
defined once, here; the Python layer (:mod:`pipeline.solver`) builds them, the kernels read
their fields. Arrays are C-contiguous ``float64`` (``int64`` for indices and codes) so that
every kernel compiles once.

==============  =================================================================================
type            fields
==============  =================================================================================
:data:`State`   ``x, v, rho, e, h`` (float64[N]): the evolved state, particles sorted by ``x``;
                the kdk predicted state is a second ``State`` sharing ``x``
:data:`Params`  plain scalars of a run: ``scheme, grad_avg, integrator`` (integer codes),
                ``eta, q_max, alpha_p, alpha_v, beta_v, alpha_e``
:data:`Materials` ``material`` (int64[N], a row of the table), ``kind`` (int64[M]), ``par``
                (float64[M, W]): the EOS table of :mod:`.eos`
:data:`Rates`   outputs of a rate evaluation (float64[N]): totals ``drho, dv, de, dh``, the
                scheme's parts ``drho_s, de_s``, and ``P, c, om`` (Omega), ``vsig`` (the largest
                signal velocity ``max(c_i, max_j vsig_ij)``, for a CFL step)
:data:`Work`    per-particle scratch of a rate evaluation: ``inv_h, sw, dw, pc`` (float64[N]),
                ``fwd, reach`` (int64[N]), ``start`` (int64[N+1], the CSR offsets)
:data:`Pairs`   the pair list ``pj`` (int64) and the pair buffers ``gi, gj, gb`` (float64);
                grown inside the kernels when too small, so kernels return the (new) ``Pairs``
:data:`Diag`    diagnostics: ``t`` (float64[K]), ``values`` (float64[K, 5]), ``every`` (int)
:data:`Chunk`   one call of :func:`.integrate.advance`: ``step0, nsteps`` (int), ``dt, t_stop``
                (float), ``diag_last, have_rates`` (bool)
==============  =================================================================================

Room for later options: a new run-wide scalar (a time-step rule, boundary codes) is a new
:data:`Params` field, a new per-particle output a new :data:`Rates` field; no kernel
signature grows.

Kernel status codes (``OK`` and the failures) live here too: every phase returns one.
"""

from collections import namedtuple

import numpy as np
from numba import njit

State = namedtuple("State", ("x", "v", "rho", "e", "h"))
Params = namedtuple("Params", ("scheme", "grad_avg", "integrator", "eta", "q_max",
                               "alpha_p", "alpha_v", "beta_v", "alpha_e"))
Materials = namedtuple("Materials", ("material", "kind", "par"))
Rates = namedtuple("Rates", ("drho", "dv", "de", "dh", "drho_s", "de_s", "P", "c", "om", "vsig"))
Work = namedtuple("Work", ("inv_h", "sw", "dw", "pc", "fwd", "reach", "start"))
Pairs = namedtuple("Pairs", ("pj", "gi", "gj", "gb"))
Diag = namedtuple("Diag", ("t", "values", "every"))
Chunk = namedtuple("Chunk", ("step0", "nsteps", "dt", "t_stop", "diag_last", "have_rates"))

# status codes returned by the kernels; pipeline.solver formats the one-line reason
OK = 0
NONFINITE = 1
RHO_NONPOSITIVE = 2
C2_NONPOSITIVE = 3
ORDER_SWAP = 4
H_NONPOSITIVE = 5

#: initial pair-buffer entries per particle (a particle has ~3 partners j > i at h = 1.2 dx)
PAIRS_PER_PARTICLE = 16


@njit(cache=True)
def isfinite(a):
    """``a`` is neither NaN nor infinite (one subtraction, no library call)."""
    return a - a == 0.0


@njit(cache=True)
def new_work(n):
    """Scratch arrays of a rate evaluation for ``n`` particles."""
    return Work(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n, dtype=np.int64),
                np.empty(n, dtype=np.int64), np.empty(n + 1, dtype=np.int64))


def new_rates(n: int):
    """Zeroed :data:`Rates` for ``n`` particles."""
    return Rates(*(np.zeros(n) for _ in Rates._fields))


def new_pairs(n: int):
    """Pair list and buffers for ``n`` particles (the kernels grow them when needed)."""
    cap = PAIRS_PER_PARTICLE * n + 64
    return Pairs(np.empty(cap, dtype=np.int64), np.empty(cap), np.empty(cap), np.empty(cap))
