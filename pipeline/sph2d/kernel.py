"""Truncated Gaussian kernel in two dimensions (docs/equations.md, 2D kernel).

``W(r, h) = exp(-q^2) / (pi h^2)``, ``q = r/h``, for ``q <= q_max`` (default 3), else 0.
Its integral over the plane is ``1 - exp(-q_max^2)`` (``1 - 1.2e-4`` at ``q_max = 3``).

- gradient ``grad_i W_ij(h) = -2 (r_i - r_j) / h^2 W``;
- ``dW/dh = W (2 q^2 - n) / h`` with ``n = 2``.

The pair loops (:mod:`.rates`) test the truncation as ``q^2 <= q_max^2`` (no square root) and
evaluate one ``exp`` per particle side of a pair; the scalar functions below are the reference
forms the tests check by quadrature and finite differences.
"""

import math

from numba import njit

#: 1 / pi, the 2-D Gaussian normalisation
INV_PI = 1.0 / math.pi
#: number of dimensions, ``n`` in ``dW/dh``, ``Omega`` and ``dh/drho = -h/(n rho)``
NDIM = 2


@njit(cache=True, error_model="numpy")
def kernel_w(r, h, q_max):
    """``W(r, h) = exp(-(r/h)^2) / (pi h^2)`` for ``r <= q_max h``, else 0."""
    q2 = (r / h) * (r / h)
    if q2 > q_max * q_max:
        return 0.0
    return math.exp(-q2) * INV_PI / (h * h)


@njit(cache=True, error_model="numpy")
def kernel_grad(dx, dy, h, q_max):
    """``grad_i W_ij(h) = -2 (r_i - r_j) / h^2 W`` with ``(dx, dy) = r_i - r_j``."""
    w = kernel_w(math.sqrt(dx * dx + dy * dy), h, q_max)
    f = -2.0 * w / (h * h)
    return f * dx, f * dy


@njit(cache=True, error_model="numpy")
def kernel_dwdh(r, h, q_max):
    """``dW/dh = W (2 q^2 - 2) / h`` with ``q = r/h``."""
    q = r / h
    return kernel_w(r, h, q_max) * (2.0 * q * q - NDIM) / h


@njit(cache=True, error_model="numpy")
def kernel_wq2(q2, inv_h2, q2_max):
    """``W`` from ``q^2`` and ``1/h^2``, 0 beyond ``q2_max`` (and for a NaN ``q^2``): the
    expression of every ``W`` the pair loops compute (:func:`.rates._entry`, the density
    pass's phase written out), so that a value read from the list and one computed again are
    the same bits."""
    return math.exp(-q2) * INV_PI * inv_h2 if q2 <= q2_max else 0.0
