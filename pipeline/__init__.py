"""SPH shock schemes through inhomogeneous media: solver, exact solutions, sweeps, metrics.

Reproduces and extends Zisis, van der Linden, Giannopapa & Koren, *On the derivation of SPH
schemes for shocks through inhomogeneous media*. The equations implemented, and where they
depart from the printed paper, are in ``docs/equations.md``; the layout of the code in
``docs/architecture.md``.
"""

__version__ = "0.1.0"
