"""Artificial dissipation of one pair (docs/equations.md, artificial dissipation; paper eqs.
24-27), written once for every dimension: the 1D pair pass (:mod:`.rates`) and the 2D force
pass (:mod:`pipeline.sph2d.rates`) both call :func:`pair_dissipation`.

Pair quantities (for the pair ``(i, j)``, computed by each dimension's loop from its
geometry): ``rhat`` the unit vector from ``j`` to ``i`` (1D: ``xhat = sign(x_i - x_j)``),
``F = rhat . (G_ij(h_i) + G_ij(h_j)) / 2 <= 0``, ``rhobar``, ``cbar`` the arithmetic means,
``w = v_ij . rhat``. The terms, per unit ``m_j`` of the partner:

- mass flux (eq. 25): ``drho_i += m_j alpha_p (P_i - P_j) / (rhobar cbar) F``; not in ``de/dt``;
- viscosity (eq. 26), approaching pairs only (``w < 0``), ``vsig = cbar - beta_v w / 2``:
  ``dv_i += m_j alpha_v vsig (w rhat) / rhobar F`` (in 1D ``w rhat = v_ij``);
- heating (eq. 27, first term), approaching pairs only:
  ``de_i += -m_j alpha_v vsig w^2 / (2 rhobar) F``;
- conduction (eq. 27, second term, all pairs): ``de_i += m_j alpha_e cbar (e_i - e_j) / rhobar F``.
  Departure from the printed paper: eq. (27) has an overall minus sign that makes this term
  anti-diffusive; it is made diffusive here (``F <= 0`` so heat flows from hot to cold).

Each term is antisymmetric (mass flux, viscous force, conduction) or symmetric with the
matching kinetic-energy loss (heating), so ``J`` and ``E`` are conserved pairwise.
"""

from numba import njit


@njit(cache=True)
def signal_velocity(cbar, beta_v, w):
    """``vsig_ij = cbar - beta_v min(w, 0) / 2`` (``cbar`` for a receding pair)."""
    return cbar - 0.5 * beta_v * min(w, 0.0)


@njit(cache=True)
def pair_dissipation(alpha_p, alpha_v, beta_v, alpha_e, F, w, cbar, inv_rc, dP, de_ij):
    """Per-unit-partner-mass pair terms ``(t_rho, q_v, t_heat, t_cond, vsig_ij)``.

    ``inv_rc = 1 / (rhobar cbar)`` (computed by the caller, which may fold other inverses of
    the pair into the same division), ``dP = P_i - P_j``, ``de_ij = e_i - e_j``. With them, for
    the pair ``(i, j)``: ``drho_i += m_j t_rho``, ``drho_j -= m_i t_rho``;
    ``dv_i += m_j q_v w rhat``, ``dv_j -= m_i q_v w rhat`` (``q_v = 0`` for a receding pair);
    ``de_i += m_j (t_heat + t_cond)``, ``de_j += m_i (t_heat - t_cond)``; the signal velocity
    :func:`signal_velocity`. Branch-free apart from the receding pair's ``q_v``: a term whose
    coefficient is zero is a signed zero, which adds nothing to a sum.
    """
    inv_rbar = inv_rc * cbar  # 1 / rhobar
    wneg = min(w, 0.0)
    vsig = signal_velocity(cbar, beta_v, w)
    t_rho = alpha_p * dP * inv_rc * F
    q_v = alpha_v * vsig * inv_rbar * F if w < 0.0 else 0.0
    t_heat = -0.5 * q_v * wneg * wneg
    t_cond = alpha_e * cbar * de_ij * inv_rbar * F
    return t_rho, q_v, t_heat, t_cond, vsig
