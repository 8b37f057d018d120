"""Artificial dissipation of one pair (docs/equations.md, artificial dissipation; paper eqs.
24-27), written once for every dimension: the 1D pair pass (:mod:`.rates`) and the 2D force
pass (:mod:`pipeline.sph2d.rates`) both call :func:`pair_dissipation`.

Pair quantities (for the pair ``(i, j)``, computed by each dimension's loop from its
geometry): ``rhat`` the unit vector from ``j`` to ``i`` (1D: ``xhat = sign(x_i - x_j)``),
``F = rhat . (G_ij(h_i) + G_ij(h_j)) / 2 <= 0``, ``rhobar``, ``cbar`` the arithmetic means,
``w = v_ij . rhat``. The terms, per unit ``m_j`` of the partner:

- mass flux (eq. 25): ``drho_i += m_j alpha_p dP / (rhobar cbar) F``; not in ``de/dt``. ``dP``
  is the pressure jump ``P_i - P_j`` as the paper has it (run option ``mass_flux: paper``) or,
  by default (``limited``), :func:`limited_jump`'s: clipped to a share of the pair's smaller
  bulk modulus, and reduced beyond a smaller share where it would move density from the less
  dense particle to the denser one;
- viscosity (eq. 26), approaching pairs only (``w < 0``), ``vsig = cbar - beta_v w / 2``:
  ``dv_i += m_j alpha_v vsig (w rhat) / rhobar F`` (in 1D ``w rhat = v_ij``);
- heating (eq. 27, first term), approaching pairs only:
  ``de_i += -m_j alpha_v vsig w^2 / (2 rhobar) F``;
- conduction (eq. 27, second term, all pairs): ``de_i += m_j alpha_e cbar (e_i - e_j) / rhobar F``.
  Departure from the printed paper: eq. (27) has an overall minus sign that makes this term
  anti-diffusive; it is made diffusive here (``F <= 0`` so heat flows from hot to cold).

Each term is antisymmetric (mass flux, viscous force, conduction) or symmetric with the
matching kinetic-energy loss (heating), so ``J`` and ``E`` are conserved pairwise; the
limited jump is odd under the exchange of ``i`` and ``j``, so the limited flux is antisymmetric
too.
"""

from numba import njit

#: the limited mass flux's share of the pair's smaller bulk modulus ``rho c^2``: the largest
#: pressure jump the flux acts on (docs/equations.md, the mass-flux limiter; chosen by
#: measurement: at 0.6 the flux drains the last hot particles of the blast, at 0.1 it keeps
#: only a third of test3's blip reduction)
FLUX_LIMIT = 0.3

#: the share of the pair's smaller bulk modulus up to which a sharpening jump (from the less
#: dense particle to the denser) acts in full; only its excess is scaled by
#: ``(rho_min / rho_max)^2`` (docs/equations.md, the mass-flux limiter; chosen by measurement:
#: at 0.03 test3's n-scheme, equal spacing, keeps the paper flux's blip reduction, 3.1x with
#: ``alpha_e`` 4, which the scaling of the whole jump cut to 1.6x, and wc-blast and blast still
#: complete for m, n, v at ``alpha_p`` 0.3 and 1)
SHARP_FREE = 0.03


def flux_limit(mass_flux: str) -> float:
    """The kernels' ``flux_limit`` (``Params``, ``Params2``) of the run option ``mass_flux``:
    :data:`FLUX_LIMIT` for ``limited``, 0 (no limiter) for ``paper``."""
    return float(FLUX_LIMIT) if mass_flux == "limited" else 0.0


@njit(cache=True, error_model="numpy")
def limited_jump(dP, flux_limit, rho_i, c_i, rho_j, c_j):
    """The pressure jump ``dP = P_i - P_j`` the mass flux of the pair acts on.

    ``flux_limit`` 0: ``dP`` itself, bit for bit (the paper's flux). Otherwise ``dP`` is
    clipped to ``+-flux_limit min(rho_i c_i^2, rho_j c_j^2)`` (the flux's speed
    ``alpha_p |dP| / (rhobar cbar)`` stays below ``2 alpha_p flux_limit`` times the smaller sound
    speed), and where the flux would carry density from the less dense particle to the denser
    one (a sharpening, anti-diffusive flux) its part beyond ``+-SHARP_FREE min(rho c^2)`` is
    scaled by ``(rho_min / rho_max)^2`` (a small sharpening jump, the interface blip, acts in
    full; a large one, which drains the light side, hardly at all).
    Odd under the exchange of ``i`` and ``j``, as the flux must be.
    """
    if flux_limit == 0.0:
        return dP
    b_min = min(rho_i * c_i * c_i, rho_j * c_j * c_j)
    bound = flux_limit * b_min
    d = max(-bound, min(bound, dP))
    if d * (rho_i - rho_j) < 0.0:
        q = min(rho_i, rho_j) / max(rho_i, rho_j)
        free = SHARP_FREE * b_min
        d_free = max(-free, min(free, d))
        d = d_free + (d - d_free) * q * q
    return d


@njit(cache=True, error_model="numpy")
def signal_velocity(cbar, beta_v, w):
    """``vsig_ij = cbar - beta_v min(w, 0) / 2`` (``cbar`` for a receding pair)."""
    return cbar - 0.5 * beta_v * min(w, 0.0)


@njit(cache=True, error_model="numpy")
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
