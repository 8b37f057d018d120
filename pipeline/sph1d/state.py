"""The grouped arguments of the Numba layer: module-level namedtuples of arrays and scalars.

Numba compiles a namedtuple to a plain struct (no boxing, no reference counting beyond that of
its arrays) and caches functions that take one, unlike jitclass or structref. Each type is
defined once, here; the Python layer (:mod:`pipeline.oned.solver`) builds them, the kernels read
their fields. Arrays are C-contiguous ``float64`` (``int64`` for indices and codes) so that
every kernel compiles once.

==============  =================================================================================
type            fields
==============  =================================================================================
:data:`State`   ``x, v, rho, e, h`` (float64[N]): the evolved state, particles sorted by ``x``;
                the kdk predicted state is a second ``State`` sharing ``x``
:data:`Params`  plain scalars of a run: ``scheme, grad_avg, integrator`` (integer codes),
                ``eta, q_max, alpha_p, alpha_v, beta_v, alpha_e``, ``flux_limit`` (the
                mass-flux limiter's share of the bulk modulus; 0: the paper's flux); the time step
                ``timestep`` (code), ``cfl, cfl_force, dt_max`` (``inf``: no limit); the ends
                ``bc_left, bc_right`` (codes) at ``x_left, x_right`` (walls, the period);
                the artificial stress ``art_eps, art_n`` (strength only, :mod:`.strength`)
:data:`Materials` ``material`` (int64[N], a row of the table), ``kind`` (int64[M]), ``par``
                (float64[M, W]): the EOS table of :mod:`.eos`
:data:`Rates`   outputs of a rate evaluation (float64[N]): totals ``drho, dv, de, dh``, the
                scheme's parts ``drho_s, de_s``, and ``P, c, om`` (Omega), ``vsig`` (the largest
                signal velocity ``max(c_i, max_j vsig_ij)``, for a CFL step)
:data:`Work`    per-particle scratch of a rate evaluation: ``inv_h, sw, dw, pc`` (float64[N]),
                ``fwd, reach`` (int64[N]), ``start`` (int64[N+1], the CSR offsets);
                ``ext_f, ext_i`` (float64[21, C], int64[5, C+1]): the extended arrays of
                walls and periodic ends (``C = 0`` without)
:data:`Pairs`   the pair list ``pj`` (int64) and the pair buffers ``gi, gj, gb`` (float64);
                grown inside the kernels when too small, so kernels return the (new) ``Pairs``
:data:`Diag`    diagnostics: ``t`` (float64[K]), ``values`` (float64[K, 5]), ``every`` (int),
                ``dts`` (float64[S]: the step of each global step, written with ``cfl`` only)
:data:`Strength` elastic-plastic strength: ``on``, the strength table ``model, par``, and
                ``sxx, eps_p, sxx_p, dsxx`` (float64[N]; empty when off), :mod:`.strength`
:data:`Chunk`   one call of :func:`.integrate.advance`: ``step0, nsteps`` (int), ``dt, t_stop``
                (float), ``diag_last, have_rates`` (bool), ``t0`` (float: the time at
                ``step0``, read with ``cfl``)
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
                               "alpha_p", "alpha_v", "beta_v", "alpha_e", "flux_limit",
                               "timestep", "cfl", "cfl_force", "dt_max",
                               "bc_left", "bc_right", "x_left", "x_right", "art_eps", "art_n"))
Materials = namedtuple("Materials", ("material", "kind", "par"))
Rates = namedtuple("Rates", ("drho", "dv", "de", "dh", "drho_s", "de_s", "P", "c", "om", "vsig"))
Work = namedtuple("Work", ("inv_h", "sw", "dw", "pc", "fwd", "reach", "start", "ext_f", "ext_i"))
Pairs = namedtuple("Pairs", ("pj", "gi", "gj", "gb"))
Diag = namedtuple("Diag", ("t", "values", "every", "dts"))
#: elastic-plastic strength (:mod:`.strength`): ``on`` (bool: any material has strength; off,
#: the arrays are empty and never read), the per-material ``model`` (int64[M]) and ``par``
#: (float64[M, W]) table, per particle the deviatoric stress ``sxx``, the equivalent plastic
#: strain ``eps_p``, the kdk prediction ``sxx_p`` and the rate ``dsxx`` (float64[N])
Strength = namedtuple("Strength", ("on", "model", "par", "sxx", "eps_p", "sxx_p", "dsxx"))
Chunk = namedtuple("Chunk", ("step0", "nsteps", "dt", "t_stop", "diag_last", "have_rates", "t0"))

# status codes returned by the kernels (one table for every dimension: .failures);
# pipeline.oned.solver formats the one-line reason
from ..sph.failures import (C2_NONPOSITIVE, DT_COLLAPSED, H_NONPOSITIVE, NONFINITE, OK,  # noqa: E402,F401
                       ORDER_SWAP, PERIOD_SHORT, RHO_NONPOSITIVE, WALL_CROSSED)

#: time-step rules (``Params.timestep``; ``pipeline.config.TIMESTEPS`` order)
TIMESTEP_FIXED = 0
TIMESTEP_CFL = 1
#: kinds of an end (``Params.bc_left``, ``bc_right``; ``pipeline.config.BOUNDARY_KINDS`` order)
BC_FREE = 0
BC_WALL = 1
BC_PERIODIC = 2

#: initial pair-buffer entries per particle (a particle has ~3 partners j > i at h = 1.2 dx)
PAIRS_PER_PARTICLE = 16


@njit(cache=True)
def isfinite(a):
    """``a`` is neither NaN nor infinite (one subtraction, no library call)."""
    return a - a == 0.0


#: rows of ``Work.ext_f`` (float64) and ``Work.ext_i`` (int64): the extended arrays of a rate
#: evaluation with ghosts (``State`` 5, velocity sign, ``m``, ``Rates`` 10, ``Work`` 4; source
#: index, material, ``fwd, reach, start``), see :func:`.rates.ghost_rates`
EXT_F_ROWS = 21
EXT_I_ROWS = 5


@njit(cache=True)
def new_work(n, ghosts=0):
    """Scratch arrays of a rate evaluation for ``n`` particles, with room for ``ghosts``
    ghosts in the extended arrays (none by default: they are then allocated when needed)."""
    cap = n + ghosts if ghosts > 0 else 0
    return Work(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n, dtype=np.int64),
                np.empty(n, dtype=np.int64), np.empty(n + 1, dtype=np.int64),
                np.empty((EXT_F_ROWS, cap)), np.empty((EXT_I_ROWS, cap + 1), dtype=np.int64))


def no_strength():
    """The :data:`Strength` of a run without strength (empty arrays, fixed types)."""
    return Strength(False, np.zeros(1, dtype=np.int64), np.zeros((1, 1)), np.zeros(0), np.zeros(0),
                    np.zeros(0), np.zeros(0))


def new_strength(model, par, sxx, eps_p):
    """The :data:`Strength` of ``n = len(sxx)`` particles (``sxx, eps_p`` used in place)."""
    n = sxx.shape[0]
    return Strength(True, np.ascontiguousarray(model, dtype=np.int64),
                    np.ascontiguousarray(par, dtype=np.float64), sxx, eps_p, np.zeros(n), np.zeros(n))


def new_rates(n: int):
    """Zeroed :data:`Rates` for ``n`` particles."""
    return Rates(*(np.zeros(n) for _ in Rates._fields))


def new_pairs(n: int):
    """Pair list and buffers for ``n`` particles (the kernels grow them when needed)."""
    cap = PAIRS_PER_PARTICLE * n + 64
    return Pairs(np.empty(cap, dtype=np.int64), np.empty(cap), np.empty(cap), np.empty(cap))
