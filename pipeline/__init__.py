"""SPH shock schemes through inhomogeneous media: solver, exact solutions, sweeps, metrics.

Reproduces and extends Zisis, van der Linden, Giannopapa & Koren, *On the derivation of SPH
schemes for shocks through inhomogeneous media*. The equations implemented, and where they
depart from the printed paper, are in ``docs/equations.md``; the layout of the code in
``docs/architecture.md``.
"""

__version__ = "0.1.0"

# before anything imports numba: its cache keyed on the Numba layer's sources (stale machine code
# of an edited helper in another file otherwise survives; pipeline/numba_cache.py)
from pipeline import numba_cache as _numba_cache  # noqa: E402

_numba_cache.configure()
