"""Module-level namedtuples of arrays and scalars passed into the 2D kernels, and the codes.

Numba compiles a namedtuple to a struct (no boxing cost, cacheable). Inside a ``prange`` loop
the kernels never read a namedtuple field: every field is bound to a local name before the
loop (with Numba 0.61-0.62 a ``prange`` body that indexes ``tup.field[i]`` can lose its writes),
one field per assignment: ``a, b = tup.a, tup.b`` in ``pass_force`` before its loops made every
CFL-step run fail at its first step (its step came out not finite; 2026-12-25).

==========  ==================================================================================
tuple       fields
==========  ==================================================================================
State       ``x y vx vy rho e h`` (float64[N]): the integrated state of the real particles
Pred        ``vx vy rho e h``: the state ``kdk`` predicts to the next step
Const       ``m material order mat_kind mat_par``: masses, material index, original particle
            index of each slot (particles are re-sorted by cell), the material table
Rates       ``drho dvx dvy de dh drho_s de_s om P c vsig dtc``: rates (totals, then the schemes'
            non-dissipative parts), Omega, EOS, signal velocity, CFL step of each particle
Params      ``scheme grad_avg eta q_max alpha_p alpha_v beta_v alpha_e flux_limit skin`` (scalars)
Box         ``xmin xmax ymin ymax left right bottom top`` (side codes ``FREE PERIODIC WALL``)
Step        ``integrator timestep dt cfl cfl_force dt_max diag_every`` (``dt_max <= 0``: none)
Nbr         neighbour list (:mod:`.neighbours`): ``start nbr rev w gsrc gflip xref yref href
            info``, then ``lstart`` (int64[N+1]: the lower entries, reals ``j < i``, of the
            rows before each row) and ``pair`` (float64[upper entries, PAIR_WIDTH]: the force
            pass's terms of each pair, computed once, :func:`.rates.pass_force`; empty for the
            traditional scheme)
Work        per-slot data over real particles then ghosts (``N + ghost capacity`` rows):
            ``Q[slot, column]`` (columns ``QX ...``, one 128-byte row per slot so that a
            partner's data is one or two cache lines), ``DW``, ``stat`` (int64), ``tmp``, ``itmp``
Ctl         step control, kept across calls of :func:`.integrate.advance` (and in a
            checkpoint): ``iv`` (int64) and ``fs`` (float64) indexed by the named slots
            ``IV_*`` and ``FS_*`` below, ``dts`` (dt of every step), ``diag_t``, ``diag``
==========  ==================================================================================

The names are the 1D layer's (:mod:`pipeline.sph1d.state`) wherever the quantity is the same
(``State``, ``Params``, ``Rates`` and their fields, the status codes of
:mod:`pipeline.sph.failures`).
"""

from collections import namedtuple

from numba.extending import register_jitable

State = namedtuple("State", "x y vx vy rho e h")
Pred = namedtuple("Pred", "vx vy rho e h")
Const = namedtuple("Const", "m material order mat_kind mat_par")
Rates = namedtuple("Rates", "drho dvx dvy de dh drho_s de_s om P c vsig dtc")
Params = namedtuple("Params", "scheme grad_avg eta q_max alpha_p alpha_v beta_v alpha_e flux_limit skin")
Box = namedtuple("Box", "xmin xmax ymin ymax left right bottom top")
Step = namedtuple("Step", "integrator timestep dt cfl cfl_force dt_max diag_every")
Nbr = namedtuple("Nbr", "start nbr rev w gsrc gflip xref yref href info lstart pair")
Work = namedtuple("Work", "Q DW stat tmp itmp")
Ctl = namedtuple("Ctl", "fs iv dts diag_t diag")
#: the names pipeline/sph2d/neighbours.py still imports (it is being rewritten elsewhere):
#: the same types
Nbr2 = Nbr
Work2 = Work

#: ``Ctl.iv`` slots (int64)
IV_STEP = 0          # global step count
IV_TARGET_STEP = 1   # the step to stop at (fixed steps)
IV_HAVE_RATES = 2    # 1 when ``Rates`` hold the rates of the current state (kdk)
IV_DIAG_ROWS = 3     # rows of ``Ctl.diag`` written
IV_MAX_STEPS = 4     # steps allowed in this call
IV_REBUILD = 5       # 1: rebuild the neighbour list at the next evaluation
IV_NSTEPS = 6        # steps of the whole run (fixed steps: its last step is ``FS_DT_LAST``)
IV_STATUS = 7        # ``OK`` or the failure code
IV_FAIL_SLOT = 8     # the failing particle's slot (-1: none)
IV_FAIL_STEP = 9     # the step at which it failed
IV_HELD = 10         # held particles: those whose original index (``Const.order``) is below it
IV_LEN = 16
#: ``Ctl.fs`` slots (float64)
FS_T = 0             # time
FS_T_TARGET = 1      # the time to stop at (cfl steps)
FS_DT_LAST = 2       # the run's last (shortened) fixed step
FS_T_FAIL = 3        # the time of the failing state
FS_T_END = 4         # the run's end time
FS_LEN = 8

# columns of Work.Q: position, velocity, s_j, 1/h (the density pass reads 0-5), then density,
# pressure, sound speed, energy, mass, force coefficient p, h
QX, QY, QVX, QVY, QSW, QIH, QRHO, QP, QC, QE, QM, QPC, QH = range(13)
Q_WIDTH = 16

# scheme and gradient-average codes: the 1D layer's (one home: pipeline.sph.schemes, which a test
# checks against pipeline.config's SCHEME_CODE and GRADIENT_AVERAGE_CODE)
from pipeline.sph.schemes import (GRAD_HBAR, GRAD_MEAN, GRAD_OWN, SCHEME_M,  # noqa: E402,F401
                                  SCHEME_N, SCHEME_TRADITIONAL, SCHEME_V)

# side codes of Box (pipeline.twod.particles.BOUNDARY_KINDS order)
FREE = 0
PERIODIC = 1
WALL = 2

# integrators (pipeline.config.INTEGRATORS order) and time-step rules (TIMESTEPS order)
KDK = 0
PAPER = 1
FIXED = 0
CFL = 1

# status codes of the kernels: the one table of every dimension (pipeline.sph.failures);
# pipeline.twod.solver formats the one-line reason
from pipeline.sph.failures import (C2_NONPOSITIVE, DT_INVALID, H_NONPOSITIVE,  # noqa: E402,F401
                                   NONFINITE, OK, PERIOD_SHORT, RHO_NONPOSITIVE, WALL_CROSSED)
#: the name pipeline/sph2d/neighbours.py still imports
PERIOD_TOO_SMALL = PERIOD_SHORT

#: columns of Nbr.pair (one row per pair ``(i, j)``, ``j > i`` or a ghost): ``i``'s force
#: ``K_ij (r_i - r_j)`` (x, y), the mass-flux, heating and conduction terms per unit partner
#: mass, the pair's signal velocity
PX, PY, PRHO, PHEAT, PCOND, PVS = range(6)
PAIR_WIDTH = 6
#: and for the traditional scheme two more (symmetric in ``i, j``): its gradient factor ``g``
#: (``Gbar_ij = -g (r_i - r_j)``) and ``v_ij . r_ij``, its density sum's terms
PG, PVDX = 6, 7
PAIR_WIDTH_TRAD = 8
#: the force pass computes each pair once (through Nbr.pair, about 1.1 KB per particle) for every
#: scheme but traditional with the ``own`` gradient (pair_symmetric) up to this many
#: particles, and within blocks of rows beyond (BLOCK_ROWS; the same bits
#: either way): measured side by side against the whole-row loop (docs/solver.md, each pair once),
#: whole runs gained 12-15 % on impact-2d (16,896 particles) and the small 2D workload but
#: nothing at 1e5, where the buffer would only add memory
PAIR_ONCE_MAX = 50_000
#: beyond PAIR_ONCE_MAX, the force pass computes each pair once within blocks of this many
#: consecutive rows (a buffer per thread of one block's entries, 0.54 MB at 44 entries per row,
#: about one core's L2 here; :func:`.rates.pass_force`), chosen by measurement (docs/solver.md,
#: each pair once: 256 rows 0.85-0.88 of 1,024's time at 1e5, one or two threads)
BLOCK_ROWS = 256


# the pair buffer's rule: plain Python (the sweep's memory guard, pipeline/twod/cost.py, calls it
# without compiling anything) that the kernels compile in (numba's register_jitable)
@register_jitable
def pair_symmetric(scheme, grad_avg):
    """Whether a pair's force-pass terms are the same numbers from both sides (odd terms
    exactly negated): every scheme but the traditional one with the non-conservative ``own``
    gradient."""
    return scheme != SCHEME_TRADITIONAL or grad_avg != GRAD_OWN


@register_jitable
def pair_width(scheme):
    """Columns of the pair buffer: :data:`PAIR_WIDTH`, two more for traditional."""
    return PAIR_WIDTH_TRAD if scheme == SCHEME_TRADITIONAL else PAIR_WIDTH


@register_jitable
def pair_once(scheme, grad_avg, n):
    """Whether the force pass computes each pair once through the one pair buffer (symmetric
    pair terms, :func:`pair_symmetric`, up to :data:`PAIR_ONCE_MAX` particles;
    :func:`.rates.pass_force`)."""
    return pair_symmetric(scheme, grad_avg) and n <= PAIR_ONCE_MAX

#: Nbr.info slots
INFO_NGHOST = 0
INFO_NPAIRS = 1
INFO_REBUILDS = 2
INFO_FAIL_AXIS = 3
INFO_CHUNK_CAP = 4  # room per gather chunk at the next rebuild (neighbours._search)
#: the thread count the Python caller runs the kernels with (pipeline.twod.solver.Machine sets
#: it before each call; 0, unset, counts as 1): the force pass's share of blocks per thread
#: (Numba's get_num_threads in a kernel would keep it, and its callers, out of the cache).
#: Results do not depend on it.
INFO_THREADS = 5
#: 1: the list keeps no kernel values (``Nbr.w`` stays empty, 8 bytes per entry fewer) and the
#: passes compute each ``W`` again where they need it, the same bits (``low_memory``,
#: pipeline.twod.solver.Machine; .rates._entry); 0 (the default): the density pass stores them
INFO_LOW_MEMORY = 6
INFO_LEN = 8

#: columns of the diagnostics rows (Ctl.diag)
DIAG_NAMES = ("momentum_x", "momentum_y", "angular_momentum", "kinetic_energy", "internal_energy",
              "abs_momentum", "abs_angular_momentum", "abs_energy")
