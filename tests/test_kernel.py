"""The truncated Gaussian kernel (docs/equations.md, kernel and smoothing length): normalisation and derivatives.

Expected values come from the kernel's definition (an integral, the Poisson-summation bound of a
lattice sum, central finite differences), never from the code's own output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from pipeline.sph1d import kernel_dwdh, kernel_dwdx, kernel_w
from pipeline.sph1d.kernel import kernel_wq


@pytest.mark.parametrize("h", [0.01, 0.3, 2.0])
@pytest.mark.parametrize("q_max", [2.0, 3.0])
def test_integral_is_erf_of_truncation(h, q_max):
    # int_{-q h}^{q h} exp(-(x/h)^2)/(sqrt(pi) h) dx = erf(q): exact, quad accurate to ~1e-13
    val, err = integrate.quad(lambda x: kernel_w(x, h, q_max), -q_max * h, q_max * h,
                              epsabs=1e-14, epsrel=1e-13, limit=200)
    assert val == pytest.approx(math.erf(q_max), abs=1e-11)


def test_zero_outside_support_and_symmetric():
    h, q_max = 0.5, 3.0
    assert kernel_w(q_max * h * (1 + 1e-12), h, q_max) == 0.0
    assert kernel_w(-q_max * h * (1 + 1e-12), h, q_max) == 0.0
    assert kernel_w(q_max * h * (1 - 1e-12), h, q_max) > 0.0
    for r in np.linspace(0.0, 1.4, 15):
        assert kernel_w(r, h, q_max) == kernel_w(-r, h, q_max)
        assert kernel_dwdx(r, h, q_max) == -kernel_dwdx(-r, h, q_max)
    assert kernel_w(0.0, h, q_max) == pytest.approx(1.0 / (math.sqrt(math.pi) * h), rel=1e-15)


@pytest.mark.parametrize("h_over_dx", [1.2, 1.5])
def test_lattice_sum_normalisation(h_over_dx):
    """sum_j dx W(x_j - x_i, h) on a uniform lattice.

    Poisson summation of the untruncated Gaussian gives 1 + 2 sum_k exp(-(pi k h/dx)^2):
    1 + 1.3e-6 at h = 1.2 dx and 1 + 4.6e-10 at 1.5 dx. With ``q_max = 8`` the truncated tail
    is below exp(-64) so the sum must equal that to 1e-12; with ``q_max = 3`` the truncation
    removes at most erfc(3) = 2.2e-5 (the tail beyond 3h) plus the aliasing term.
    """
    dx = 0.01
    h = h_over_dx * dx
    x = np.arange(-60, 61) * dx
    alias = 2.0 * sum(math.exp(-(math.pi * k * h_over_dx) ** 2) for k in range(1, 4))
    s8 = sum(kernel_w(xj, h, 8.0) for xj in x) * dx
    assert s8 == pytest.approx(1.0 + alias, abs=1e-12)
    s3 = sum(kernel_w(xj, h, 3.0) for xj in x) * dx
    assert abs(s3 - 1.0) <= math.erfc(3.0) + alias
    assert s3 < s8  # the truncation only removes positive terms


@pytest.mark.parametrize("h", [0.05, 1.0])
def test_dwdx_matches_central_difference(h):
    q_max = 3.0
    # points inside the support, away from 0 (kink-free anyway) and from the truncation edge
    dxs = np.concatenate([np.linspace(-2.9, -0.05, 25), np.linspace(0.05, 2.9, 25)]) * h
    delta = 1e-6 * h
    scale = 2.0 / (math.sqrt(math.pi) * h * h)  # max |dW/dx| is about 0.86 of this
    for d in dxs:
        fd = (kernel_w(d + delta, h, q_max) - kernel_w(d - delta, h, q_max)) / (2 * delta)
        # central FD error ~ delta^2 |W'''|/6 ~ 1e-12 scale; round-off ~ 1e-16 W/delta ~ 1e-10 scale
        assert kernel_dwdx(d, h, q_max) == pytest.approx(fd, abs=1e-8 * scale)
    # sign: W decreases with distance, so dW/dx_i < 0 for x_i > x_j
    assert kernel_dwdx(0.5 * h, h, q_max) < 0.0 < kernel_dwdx(-0.5 * h, h, q_max)


@pytest.mark.parametrize("h", [0.05, 1.0])
def test_dwdh_matches_central_difference(h):
    q_max = 3.0
    rs = np.linspace(0.0, 2.9, 30) * h  # includes r = 0, where dW/dh = -W/h
    delta = 1e-6 * h
    scale = 1.0 / (math.sqrt(math.pi) * h * h)
    for r in rs:
        fd = (kernel_w(r, h + delta, q_max) - kernel_w(r, h - delta, q_max)) / (2 * delta)
        assert kernel_dwdh(r, h, q_max) == pytest.approx(fd, abs=1e-8 * scale)
    assert kernel_dwdh(0.0, h, q_max) == pytest.approx(-kernel_w(0.0, h, q_max) / h, rel=1e-15)


def test_inline_form_agrees_with_reference():
    """The pair loops' inline kernel (W, q^2) gives the same W and derivatives."""
    h, q_max = 0.7, 3.0
    for r in np.linspace(0.0, 3.2, 33) * h:
        w, q2 = kernel_wq(r, 1.0 / h, q_max)
        assert w == pytest.approx(kernel_w(r, h, q_max), rel=1e-14, abs=0)
        # G_ij(h_i) for x_i < x_j: dx = x_i - x_j = -r
        assert 2.0 * r / h**2 * w == pytest.approx(kernel_dwdx(-r, h, q_max), rel=1e-14, abs=1e-300)
        # 2 q^2 - 1 cancels near q^2 = 1/2, so compare on the scale W(0)/h of dW/dh
        scale = kernel_w(0.0, h, q_max) / h
        assert w * (2 * q2 - 1) / h == pytest.approx(kernel_dwdh(r, h, q_max), abs=1e-14 * scale)
