"""Truncated Gaussian kernel in one dimension (docs/equations.md, kernel and smoothing length).

``W(r, h) = exp(-(r/h)^2) / (sqrt(pi) h)`` for ``r <= q_max h``, else 0. Normalised so that
``int W dx = 1`` up to the truncation (``erf(q_max)``, ``1 - 2.2e-5`` at ``q_max = 3``).

The pair loops in :mod:`pipeline.sph.schemes` evaluate the kernel inline through
:func:`kernel_wq` (one ``exp`` per particle-side of a pair) and derive the gradient and the
``h``-derivative from ``W`` without further transcendental calls; the scalar functions below
are the reference forms the tests check by finite differences.
"""

import math

from numba import njit

#: 1 / sqrt(pi), the 1-D Gaussian normalisation
INV_SQRT_PI = 1.0 / math.sqrt(math.pi)
#: number of dimensions, ``n`` in ``dW/dh``, ``Omega``, ``h = eta (m/rho)^(1/n)`` and
#: ``dh/drho = -h/(n rho)`` (:mod:`.dimension`)
NDIM = 1


@njit(cache=True)
def kernel_w(r, h, q_max):
    """``W(r, h) = exp(-(r/h)^2) / (sqrt(pi) h)`` for ``|r| <= q_max h``, else 0."""
    q = abs(r) / h
    if q > q_max:
        return 0.0
    return math.exp(-q * q) * INV_SQRT_PI / h


@njit(cache=True)
def kernel_dwdx(dx, h, q_max):
    """``dW/dx_i`` with ``dx = x_i - x_j``: ``-2 dx / h^2 * W``."""
    return -2.0 * dx / (h * h) * kernel_w(dx, h, q_max)


@njit(cache=True)
def kernel_dwdh(r, h, q_max):
    """``dW/dh = W (2 q^2 - 1) / h`` with ``q = r/h``."""
    q = abs(r) / h
    return kernel_w(r, h, q_max) * (2.0 * q * q - 1.0) / h


@njit(cache=True)
def kernel_wq(r, inv_h, q_max):
    """``(W, q^2)`` for ``r >= 0`` and ``inv_h = 1/h``; ``(0, q^2)`` beyond the support.

    The inline form of the pair loops: ``G = 2 r inv_h^2 W`` is ``dW_ij/dx_i`` for ``x_i < x_j``
    and ``dW/dh = W (2 q^2 - 1) inv_h``.
    """
    q = r * inv_h
    q2 = q * q
    if q > q_max:
        return 0.0, q2
    return math.exp(-q2) * INV_SQRT_PI * inv_h, q2
