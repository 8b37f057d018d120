"""Brute-force reference forms (tests): the schemes' density estimate and Omega in 2D.

Free boundaries, O(N^2), no neighbour list: an independent check of :mod:`.rates`.
"""

import math

import numpy as np
from numba import njit

from .kernel import INV_PI
from .rates import scheme_weights
from .state import SCHEME_TRADITIONAL


@njit(cache=True, error_model="numpy")
def _sums(scheme, x, y, m, rho, h, q_max, est, dsum):
    n = x.shape[0]
    q2max = q_max * q_max
    for i in range(n):
        d_i, s_i = scheme_weights(scheme, m[i], rho[i])
        ih2 = 1.0 / (h[i] * h[i])
        ws = 0.0
        dh = 0.0
        for j in range(n):
            d_j, s_j = scheme_weights(scheme, m[j], rho[j])
            q2 = ((x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2) * ih2
            if q2 <= q2max:
                wv = math.exp(-q2) * INV_PI * ih2
                ws += s_j * wv
                dh += s_j * wv * (2.0 * q2 - 2.0) / h[i]
        est[i] = d_i * ws
        dsum[i] = d_i * dh


@njit(cache=True, error_model="numpy")
def density_estimate(scheme, x, y, m, rho, h, q_max):
    """``d_i sum_j s_j W_ij(h_i)`` (self term included): m/traditional ``sum_j m_j W``, n
    ``m_i sum_j W``, v ``rho_i sum_j V_j W``."""
    est = np.empty(x.shape[0])
    dsum = np.empty(x.shape[0])
    _sums(scheme, x, y, m, rho, h, q_max, est, dsum)
    return est


@njit(cache=True, error_model="numpy")
def omega(scheme, x, y, m, rho, h, q_max):
    """``Omega_i = 1 + h_i/(2 rho_i) d_i sum_j s_j dW_ij(h_i)/dh`` (1 for traditional)."""
    n = x.shape[0]
    out = np.ones(n)
    if scheme == SCHEME_TRADITIONAL:
        return out
    est = np.empty(n)
    dsum = np.empty(n)
    _sums(scheme, x, y, m, rho, h, q_max, est, dsum)
    for i in range(n):
        out[i] = 1.0 + h[i] / (2.0 * rho[i]) * dsum[i]
    return out
