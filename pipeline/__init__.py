"""SPH shock schemes through inhomogeneous media: solver, exact solutions, sweeps, metrics.

Reproduces and extends Zisis, van der Linden, Giannopapa & Koren, *On the derivation of SPH
schemes for shocks through inhomogeneous media*. The equations implemented are those of
``../shared/spec/physics.md`` (which corrects the printed paper's slips).
"""

__version__ = "0.1.0"
