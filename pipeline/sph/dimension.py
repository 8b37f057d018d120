"""Where the dimension ``d`` enters the pair physics, written once for 1, 2 and 3 dimensions.

Modelled on SWIFT's ``src/dimension.h``: each solver passes its dimension as a module
constant (``pipeline.sph1d.kernel.NDIM = 1``, ``pipeline.sph2d.kernel.NDIM = 2``), so the
branch below is decided when Numba compiles the caller, and the formulas are the same
floating-point operations in every dimension that has them (docs/equations.md):

- the smoothing length of the m, n and v schemes, ``h = eta (m / rho)^(1/d)``
  (:func:`h_from_density`; :func:`smoothing_length` returns the evolved ``h`` of the
  traditional scheme instead);
- ``Omega_i = 1 + h_i / (d rho_i) d_i sum_j s_j dW_ij(h_i)/dh`` (:func:`omega_from_sum`);
- the traditional scheme's ``dh_i/dt = -h_i / (d rho_i) drho_i/dt`` (:func:`h_rate`).

The kernel's normalisation and ``dW/dh = W (2 q^2 - d) / h`` stay in each dimension's kernel
module and pair loops (they are the kernel, not the pair physics).
"""

import numpy as np
from numba import njit

from .schemes import SCHEME_TRADITIONAL


@njit(cache=True, error_model="numpy")
def h_from_density(dim, eta, m, rho):
    """``eta (m / rho)^(1/dim)``; ``m``, ``rho`` scalars or arrays (1D: ``eta m / rho``)."""
    if dim == 1:
        return eta * m / rho
    if dim == 2:
        return eta * np.sqrt(m / rho)
    return eta * np.cbrt(m / rho)


@njit(cache=True, error_model="numpy")
def smoothing_length(dim, scheme, eta, m, rho, h):
    """The smoothing length a rate evaluation uses: :func:`h_from_density` for m, n, v; the
    evolved ``h`` for traditional."""
    if scheme == SCHEME_TRADITIONAL:
        return h
    return h_from_density(dim, eta, m, rho)


@njit(cache=True, error_model="numpy")
def omega_from_sum(dim, h, rho, d_i, dsum):
    """``Omega_i = 1 + h_i / (dim rho_i) d_i dsum`` with ``dsum = sum_j s_j dW_ij(h_i)/dh``
    (self term included)."""
    return 1.0 + h / (dim * rho) * d_i * dsum


@njit(cache=True, error_model="numpy")
def h_rate(dim, h, rho, drho):
    """``dh/dt = -h / (dim rho) drho/dt`` (traditional; ``drho`` the total density rate, so
    that ``h^dim rho`` stays ``eta^dim m`` as for the other schemes)."""
    return -h / (dim * rho) * drho


def h_from_density_array(dim: int, eta: float, m, rho):
    """:func:`h_from_density` for the Python layer (NumPy arrays in, an array out)."""
    return h_from_density(int(dim), float(eta), np.ascontiguousarray(m, dtype=np.float64),
                          np.ascontiguousarray(rho, dtype=np.float64))

