"""Reference forms of the 1D density estimate and Omega (tests, diagnostics): brute-force sums
over all particle pairs with the scheme weights of :mod:`pipeline.sph.schemes` (docs/equations.md,
density estimates); the 2D ones are :mod:`pipeline.sph2d.reference`.
"""

import numpy as np
from numba import njit

from ..sph.schemes import SCHEME_TRADITIONAL, scheme_weights
from .kernel import kernel_wq


@njit(cache=True)
def _estimate_and_dh(scheme, x, m, rho, h, q_max, est, dsum):
    n = x.shape[0]
    for i in range(n):
        d_i, s_i = scheme_weights(scheme, m[i], rho[i])
        w_sum = 0.0
        dh_sum = 0.0
        inv_h = 1.0 / h[i]
        for j in range(n):
            r = abs(x[i] - x[j])
            d_j, s_j = scheme_weights(scheme, m[j], rho[j])
            w, q2 = kernel_wq(r, inv_h, q_max)
            w_sum += s_j * w
            dh_sum += s_j * w * (2.0 * q2 - 1.0) * inv_h
        est[i] = d_i * w_sum
        dsum[i] = d_i * dh_sum


@njit(cache=True)
def density_estimate(scheme_code, x, m, rho, h, q_max):
    """The scheme's density estimate at the given ``h`` (the table above; self term included).

    m and traditional: ``sum_j m_j W_ij(h_i)``; n: ``m_i sum_j W_ij(h_i)``;
    v: ``rho_i sum_j W_ij(h_i) m_j / rho_j`` (uses the given ``rho``).
    """
    n = x.shape[0]
    est = np.empty(n)
    dsum = np.empty(n)
    _estimate_and_dh(scheme_code, x, m, rho, h, q_max, est, dsum)
    return est


@njit(cache=True)
def omega(scheme_code, x, m, rho, h, q_max):
    """``Omega_i = 1 + h_i/(n rho_i) d_i sum_j s_j dW_ij(h_i)/dh`` (1 for traditional)."""
    n = x.shape[0]
    est = np.empty(n)
    dsum = np.empty(n)
    out = np.ones(n)
    if scheme_code == SCHEME_TRADITIONAL:
        return out
    _estimate_and_dh(scheme_code, x, m, rho, h, q_max, est, dsum)
    for i in range(n):
        out[i] = 1.0 + h[i] / rho[i] * dsum[i]
    return out
