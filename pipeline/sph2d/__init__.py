"""Pure Numba layer of the 2D (planar ``x, y``) SPH solver (imports numpy, numba, math and the
shared formulas of :mod:`pipeline.sph`: the EOS and the dissipation pair terms).

Equations: docs/equations.md (two dimensions): the 1D schemes with vectors and ``n = 2``.

Notation
========

==================  =========================================================================
symbol (code)       meaning
==================  =========================================================================
``x, y, vx, vy``    position and velocity of a real particle (a slot; slots are re-sorted by
                    cell at every neighbour rebuild, ``Const.order`` maps slot -> particle)
``rho, e, P, c``    density, specific internal energy, pressure, sound speed (EOS per material)
``m, V = m/rho``    particle mass (per unit depth), volume
``h``               ``eta (m/rho)^(1/2)`` (m, n, v); evolved for traditional
``W_ij(h)``         ``exp(-q^2)/(pi h^2)``, ``q = |r_i - r_j|/h``, cut at ``q_max``
``a_ij(h)``         ``W_ij(h)/h^2``: ``G_ij(h) = grad_i W_ij(h) = -2 a_ij(h) (r_i - r_j)``
``F_ij``            ``rhat_ij . (G_ij(h_i) + G_ij(h_j))/2 = -(a_ij(h_i) + a_ij(h_j)) r_ij``
``w_ij``            ``v_ij . rhat_ij`` (``< 0``: approaching)
``d_i, s_i, p_i``   scheme weights and force coefficient (:mod:`.rates`)
``Omega`` (``om``)  grad-h term, ``1 + h_i/(2 rho_i) d_i sum_j s_j dW_ij(h_i)/dh``
ghosts              mirror images of real particles near a wall (indices ``N + g``)
``start, nbr``      CSR neighbour list of the real particles (:mod:`.neighbours`); ``rev``:
                    the position of the same pair in the partner's row; ``w``: ``W_ij(h_i)``
==================  =========================================================================

Modules: :mod:`.state` (namedtuples, codes), :mod:`.kernel`, :mod:`.neighbours` (cell lists,
skin, ghosts, periodic images), :mod:`.rates` (the schemes and dissipation: one rate
evaluation), :mod:`.reference` (brute-force density and Omega for tests), :mod:`.integrate`
(kdk, paper, fixed and CFL steps).
"""

from .state import (CFL, FIXED, FREE, KDK, PAPER, PERIODIC, WALL, Box, Const, Ctl, Nbr,
                    Params, Pred, Rates, State, Step, Work)

__all__ = ["Box", "Const", "Ctl", "Nbr", "Params", "Pred", "Rates", "State", "Step",
           "Work", "FREE", "PERIODIC", "WALL", "KDK", "PAPER", "FIXED", "CFL"]
