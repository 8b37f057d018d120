"""Artificial dissipation of one pair (docs/equations.md, artificial dissipation; paper eqs.
24-27).

Pair quantities (for the pair ``(i, j)``): ``xhat = sign(x_i - x_j)``,
``F = xhat (G_ij(h_i) + G_ij(h_j)) / 2 <= 0``, ``rhobar``, ``cbar`` the arithmetic means,
``w = v_ij xhat``. The terms, per unit ``m_j`` of the partner:

- mass flux (eq. 25): ``drho_i += m_j alpha_p (P_i - P_j) / (rhobar cbar) F``; not in ``de/dt``;
- viscosity (eq. 26), approaching pairs only (``w < 0``), ``vsig = cbar - beta_v w / 2``:
  ``dv_i += m_j alpha_v vsig v_ij / rhobar F``;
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
def pair_dissipation(alpha_p, alpha_v, beta_v, alpha_e, F, vij, w, rbar, cbar, dP, de_ij):
    """Per-unit-partner-mass pair terms ``(t_rho, q_v, t_heat, t_cond)``.

    With them, for the pair ``(i, j)``:
    ``drho_i += m_j t_rho``, ``drho_j -= m_i t_rho``;
    ``dv_i += m_j q_v v_ij``, ``dv_j -= m_i q_v v_ij``;
    ``de_i += m_j (t_heat + t_cond)``, ``de_j += m_i (t_heat - t_cond)``.
    ``dP = P_i - P_j``, ``de_ij = e_i - e_j``.
    """
    inv_rc = 1.0 / (rbar * cbar)  # the one division of the pair
    inv_r = inv_rc * cbar           # 1 / rbar
    t_rho = 0.0
    if alpha_p != 0.0:
        t_rho = alpha_p * dP * inv_rc * F
    q_v = 0.0
    t_heat = 0.0
    if w < 0.0 and alpha_v != 0.0:
        vsig = cbar - 0.5 * beta_v * w
        q_v = alpha_v * vsig * inv_r * F
        t_heat = -0.5 * q_v * w * w
    t_cond = 0.0
    if alpha_e != 0.0:
        t_cond = alpha_e * cbar * de_ij * inv_r * F
    return t_rho, q_v, t_heat, t_cond
