"""Module-level namedtuples of arrays and scalars passed into the 2D kernels, and the codes.

Numba compiles a namedtuple to a struct (no boxing cost, cacheable). Inside a ``prange`` loop
the kernels never read a namedtuple field: every field is bound to a local name before the
loop (with Numba 0.61-0.62 a ``prange`` body that indexes ``tup.field[i]`` can lose its writes).

==========  ==================================================================================
tuple       fields
==========  ==================================================================================
State2      ``x y vx vy rho e h`` (float64[N]): the integrated state of the real particles
Pred2       ``vx vy rho e h``: the state ``kdk`` predicts to the next step
Const2      ``m material order mat_kind mat_par``: masses, material index, original particle
            index of each slot (particles are re-sorted by cell), the material table
Rates2      ``drho dvx dvy de dh drho_s de_s om P c vsig dtc``: rates (totals, then the schemes'
            non-dissipative parts), Omega, EOS, signal velocity, CFL step of each particle
Params2     ``scheme grad_avg eta q_max alpha_p alpha_v beta_v alpha_e flux_limit skin`` (scalars)
Box2        ``xmin xmax ymin ymax left right bottom top`` (side codes ``FREE PERIODIC WALL``)
Step2       ``integrator timestep dt cfl cfl_force dt_max diag_every`` (``dt_max <= 0``: none)
Nbr2        neighbour list (:mod:`.neighbours`): ``start nbr rev w gsrc gflip xref yref href
            info``
Work2       per-slot data over real particles then ghosts (``N + ghost capacity`` rows):
            ``Q[slot, column]`` (columns ``QX ...``, one 128-byte row per slot so that a
            partner's data is one or two cache lines), ``DW``, ``stat`` (int64), ``tmp``, ``itmp``
Ctl2        step control: ``fs`` (float64: t, t_target, dt_last), ``iv`` (int64, see
            :mod:`.integrate`), ``dts`` (dt of every step), ``diag_t``, ``diag``
==========  ==================================================================================
"""

from collections import namedtuple

State2 = namedtuple("State2", "x y vx vy rho e h")
Pred2 = namedtuple("Pred2", "vx vy rho e h")
Const2 = namedtuple("Const2", "m material order mat_kind mat_par")
Rates2 = namedtuple("Rates2", "drho dvx dvy de dh drho_s de_s om P c vsig dtc")
Params2 = namedtuple("Params2", "scheme grad_avg eta q_max alpha_p alpha_v beta_v alpha_e flux_limit skin")
Box2 = namedtuple("Box2", "xmin xmax ymin ymax left right bottom top")
Step2 = namedtuple("Step2", "integrator timestep dt cfl cfl_force dt_max diag_every")
Nbr2 = namedtuple("Nbr2", "start nbr rev w gsrc gflip xref yref href info")
Work2 = namedtuple("Work2", "Q DW stat tmp itmp")
Ctl2 = namedtuple("Ctl2", "fs iv dts diag_t diag")

# columns of Work2.Q: position, velocity, s_j, 1/h (the density pass reads 0-5), then density,
# pressure, sound speed, energy, mass, force coefficient p, h
QX, QY, QVX, QVY, QSW, QIH, QRHO, QP, QC, QE, QM, QPC, QH = range(13)
Q_WIDTH = 16

# scheme and gradient-average codes: the 1D layer's (one home: pipeline.sph.schemes, which a test
# checks against pipeline.config's SCHEME_CODE and GRADIENT_AVERAGE_CODE)
from pipeline.sph.schemes import (GRAD_HBAR, GRAD_MEAN, GRAD_OWN, SCHEME_M,  # noqa: E402,F401
                                  SCHEME_N, SCHEME_TRADITIONAL, SCHEME_V)

# side codes of Box2 (pipeline.twod.particles.BOUNDARY_KINDS order)
FREE = 0
PERIODIC = 1
WALL = 2

# integrators (pipeline.config.INTEGRATORS order) and time-step rules (TIMESTEPS order)
KDK = 0
PAPER = 1
FIXED = 0
CFL = 1

# status codes of the kernels; pipeline.twod.solver formats the one-line reason
OK = 0
NONFINITE = 1
RHO_NONPOSITIVE = 2
C2_NONPOSITIVE = 3
H_NONPOSITIVE = 5
PERIOD_TOO_SMALL = 6
WALL_CROSSED = 7
DT_INVALID = 8

#: Nbr2.info slots
INFO_NGHOST = 0
INFO_NPAIRS = 1
INFO_REBUILDS = 2
INFO_FAIL_AXIS = 3
INFO_LEN = 8

#: columns of the diagnostics rows (Ctl2.diag)
DIAG_NAMES = ("momentum_x", "momentum_y", "angular_momentum", "kinetic_energy", "internal_energy",
              "abs_momentum", "abs_angular_momentum", "abs_energy")
