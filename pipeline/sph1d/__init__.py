"""The 1D solver's Numba loops (imports only numpy, numba, math and the shared :mod:`pipeline.sph`).

Equations: ``docs/equations.md`` (kernel and smoothing length, density estimates and Omega,
rates, dissipation, equations of state, integrators), which corrects the paper's slips; each
module says where it departs from the printed text. One dimension, ``n = 1``; the pair physics
every dimension shares (schemes, dissipation, the smoothing-length rule, EOS, failure codes,
the cfl step, strength) is in :mod:`pipeline.sph`, the 2D loops in :mod:`pipeline.sph2d`.

Organisation (``docs/solver.md``): the kernels take a few module-level namedtuples defined
once in :mod:`.state` -- ``State(x, v, rho, e, h)``, ``Params`` (scalars and integer codes),
``Materials(material, kind, par)``, ``Rates``, ``Work``, ``Pairs``, ``Diag``, ``Chunk`` --
never long argument lists. One rate evaluation (:func:`.rates.compute_rates`) runs seven
phases: ``prepare`` (checks, ``h``), ``equation_of_state``, ``pair_list``, ``pair_pass``,
``force_coefficients``, ``force_pass``, ``totals``; one call of :func:`.integrate.advance`
runs a chunk of steps (``kick_drift``, order check, rates, ``kick``, diagnostics).

Notation
========

==================  =========================================================================
symbol (code)       meaning
==================  =========================================================================
``x, v``            particle position and velocity; particles sorted by ``x``
``rho, e, P, c``    density, specific internal energy, pressure, sound speed (EOS per material)
``m, V = m/rho``    particle mass, particle volume
``h``               smoothing length ``eta m / rho`` (m, n, v); evolved for traditional
``inv_h``           ``1/h``
``q = r/h``         kernel argument; the kernel is truncated at ``q_max`` (default 3)
``W_ij(h)``         ``W(|x_i - x_j|, h)``, Gaussian ``exp(-q^2)/(sqrt(pi) h)``
``G_ij(h)``         ``dW_ij(h)/dx_i = -2 (x_i - x_j)/h^2 W_ij(h)``; ``gi, gj``: at ``h_i, h_j``
``Gbar_ij``         traditional scheme's averaged gradient (``mean`` or ``hbar``; ``own``:
                    no average, ``G_ij(h_i)`` in i's equations, not momentum-conserving)
``F_ij``            ``xhat_ij (G_ij(h_i) + G_ij(h_j))/2 <= 0``, dissipation's gradient
``v_ij, w_ij``      ``v_i - v_j``, ``v_ij xhat_ij`` (``w < 0``: approaching)
``vsig``            largest signal velocity ``max(c_i, max_j vsig_ij)``,
                    ``vsig_ij = cbar - beta_v min(w_ij, 0)/2`` (for a CFL step)
``Omega`` (``om``)  grad-h term of the variational schemes (1 for traditional)
``d_i, s_i``        per-scheme weights (``dw, sw``): estimate ``rho_i = d_i sum_j s_j W_ij(h_i)``
``p_i`` (``pc``)    per-scheme force coefficient (see :mod:`.schemes`)
``alpha_p``         mass-flux coefficient (eq. 25); not in ``de/dt``
``alpha_v, beta_v`` viscosity coefficients (eq. 26), approaching pairs only
``alpha_e``         conduction coefficient (eq. 27, made diffusive)
``pj, start``       CSR pair list ``j > i`` (:mod:`.neighbours`); ``gi, gj, gb`` pair buffers
``drho_s, de_s``    the scheme's (non-dissipative) parts of ``drho/dt``, ``de/dt``
``status``          kernel return code (``OK``, ``NONFINITE``, ``RHO_NONPOSITIVE``,
                    ``C2_NONPOSITIVE``, ``ORDER_SWAP``, ``H_NONPOSITIVE``)
==================  =========================================================================

Modules: :mod:`.state` (the namedtuples, status codes), :mod:`.kernel` (the 1D Gaussian,
``NDIM = 1``), :mod:`.neighbours`, :mod:`.boundaries` (ghosts of walls and periodic ends),
:mod:`.rates` (the one pair loop for all four schemes), :mod:`.integrate` (whole chunks of steps
per call), :mod:`.reference` (brute-force density estimate and Omega). From
:mod:`pipeline.sph`: :mod:`~pipeline.sph.schemes`, :mod:`~pipeline.sph.dissipation`,
:mod:`~pipeline.sph.dimension`, :mod:`~pipeline.sph.eos`, :mod:`~pipeline.sph.timestep`,
:mod:`~pipeline.sph.strength` (elastic-plastic deviatoric stress, 1D today), :mod:`~pipeline.sph.failures`.
"""

from .kernel import kernel_dwdh, kernel_dwdx, kernel_w
from .state import (BC_FREE, BC_PERIODIC, BC_WALL, C2_NONPOSITIVE, DT_COLLAPSED, H_NONPOSITIVE,
                    NONFINITE, OK, ORDER_SWAP, PERIOD_SHORT, RHO_NONPOSITIVE, TIMESTEP_CFL,
                    TIMESTEP_FIXED, WALL_CROSSED, Chunk, Diag, Materials, Pairs, Params, Rates, State, Strength,
                    Work, new_pairs, new_rates, new_strength, new_work, no_strength)
from ..sph.schemes import (GRAD_HBAR, GRAD_MEAN, GRAD_OWN, SCHEME_M, SCHEME_N, SCHEME_TRADITIONAL,
                           SCHEME_V)
from .reference import density_estimate, omega
from .rates import compute_rates
from .integrate import KDK, PAPER, advance, diagnostics

__all__ = [
    "kernel_w", "kernel_dwdx", "kernel_dwdh", "density_estimate", "omega", "compute_rates",
    "advance", "diagnostics", "State", "Params", "Materials", "Rates", "Work", "Pairs", "Diag",
    "Chunk", "Strength", "new_rates", "new_pairs", "new_work", "new_strength", "no_strength", "SCHEME_M", "SCHEME_N", "SCHEME_V",
    "SCHEME_TRADITIONAL", "GRAD_MEAN", "GRAD_HBAR", "GRAD_OWN", "KDK", "PAPER", "OK", "NONFINITE",
    "RHO_NONPOSITIVE", "C2_NONPOSITIVE", "ORDER_SWAP", "H_NONPOSITIVE", "WALL_CROSSED",
    "PERIOD_SHORT", "DT_COLLAPSED", "TIMESTEP_FIXED", "TIMESTEP_CFL", "BC_FREE", "BC_WALL",
    "BC_PERIODIC",
]
