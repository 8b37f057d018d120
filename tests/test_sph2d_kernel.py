"""The 2D Gaussian kernel: normalisation, gradient and dW/dh (docs/equations.md, 2D kernel)."""

import math

import numpy as np
import pytest
from numba import njit

from pipeline.sph2d.kernel import (EXP_NEG_MAX, exp_neg, exp_neg_call, kernel_dwdh, kernel_grad,
                                   kernel_w, kernel_wq2)


def test_normalisation_within_the_cut():
    """int W dA = 1 - exp(-q_max^2) exactly for the cut Gaussian; the polar quadrature
    int_0^{q_max h} W 2 pi r dr on 20001 Simpson nodes is accurate to ~1e-12 (smooth integrand)."""
    from scipy.integrate import simpson
    for h, q_max in ((0.7, 3.0), (2.0, 2.0)):
        r = np.linspace(0.0, q_max * h, 20001)
        w = np.array([kernel_w(ri, h, q_max) for ri in r])
        integral = simpson(w * 2 * np.pi * r, x=r)
        assert integral == pytest.approx(1.0 - math.exp(-q_max ** 2), abs=1e-9)
    # the cut's loss at the default q_max = 3 is 1.2e-4
    assert 1.0 - math.exp(-9.0) == pytest.approx(1 - 1.234e-4, abs=1e-7)
    assert kernel_w(3.0001, 1.0, 3.0) == 0.0


def test_gradient_by_finite_differences():
    """grad_i W(|r_i - r_j|, h) against central differences in x_i, y_i (step 1e-6: error
    ~1e-12 relative to |grad W| ~ 0.1/h^3)."""
    h, q_max, eps = 0.8, 3.0, 1e-6
    for dx, dy in ((0.3, -0.5), (1.1, 0.9), (-0.05, 0.02)):
        gx, gy = kernel_grad(dx, dy, h, q_max)
        fx = (kernel_w(math.hypot(dx + eps, dy), h, q_max) - kernel_w(math.hypot(dx - eps, dy), h, q_max)) / (2 * eps)
        fy = (kernel_w(math.hypot(dx, dy + eps), h, q_max) - kernel_w(math.hypot(dx, dy - eps), h, q_max)) / (2 * eps)
        assert gx == pytest.approx(fx, rel=1e-7, abs=1e-12)
        assert gy == pytest.approx(fy, rel=1e-7, abs=1e-12)


def test_dwdh_by_finite_differences():
    """dW/dh = W (2 q^2 - 2)/h against a central difference in h (step 1e-6 h)."""
    q_max = 3.0
    for r, h in ((0.0, 1.0), (0.5, 0.9), (1.7, 0.8)):
        eps = 1e-6 * h
        fd = (kernel_w(r, h + eps, q_max) - kernel_w(r, h - eps, q_max)) / (2 * eps)
        assert kernel_dwdh(r, h, q_max) == pytest.approx(fd, rel=1e-7, abs=1e-12)
    # at r = 0: W = 1/(pi h^2), dW/dh = -2/(pi h^3)
    assert kernel_dwdh(0.0, 2.0, 3.0) == pytest.approx(-2.0 / (math.pi * 8.0), rel=1e-15)


def test_inline_form_agrees():
    """The pair loops' form W(q^2, 1/h^2) is the same function."""
    for r, h in ((0.2, 0.5), (1.4, 0.5), (1.6, 0.5)):
        assert kernel_wq2((r / h) ** 2, 1 / h ** 2, 9.0) == pytest.approx(kernel_w(r, h, 3.0), rel=1e-14)


@njit(cache=True)
def _exp_neg_both(q, inline, call):
    for i in range(q.shape[0]):
        inline[i] = exp_neg(q[i])  # the density pass's form (inlined, vectorised)
    for i in range(q.shape[0]):
        call[i] = exp_neg_call(q[i])  # the force pass's form (a call)


def test_exp_neg_is_the_exponential_within_one_ulp_and_the_same_bits_in_both_forms():
    """The kernel's ``exp(-x)`` (a polynomial the density loop vectorises) against the C
    library's, which is itself within 0.51 ulp of the exact value: within 1 ulp on the
    kernel's range [0, 9] and beyond, its inlined and called forms the same bits (a value
    recomputed in the force pass equals the one the density pass stored), 0 past
    ``EXP_NEG_MAX`` and for NaN."""
    rng = np.random.default_rng(7)
    q = np.concatenate([rng.uniform(0.0, 9.0, 200_000), rng.uniform(0.0, EXP_NEG_MAX, 50_000),
                        np.linspace(0.0, 1e-6, 1000), [0.0, 9.0, EXP_NEG_MAX]])
    a = np.empty_like(q)
    b = np.empty_like(q)
    _exp_neg_both(q, a, b)
    assert np.array_equal(a, b)
    ref = np.exp(-q)
    # 1 ulp of the C library's value: two doubles of one binade differ by a whole number of
    # ulps, here at most the sum of their errors against the exact value (0.97 + 0.51 ulp
    # measured), so by at most 1
    assert np.max(np.abs(a - ref) / np.spacing(ref)) <= 1.0
    assert exp_neg(0.0) == 1.0 and kernel_wq2(0.0, 1.0, 9.0) == 1.0 / math.pi
    tail = np.array([EXP_NEG_MAX * (1 + 1e-12), 1e6, np.inf, np.nan])
    a = np.empty_like(tail)
    b = np.empty_like(tail)
    _exp_neg_both(tail, a, b)
    assert np.all(a == 0.0) and np.all(b == 0.0)


def test_2d_numba_layer_imports_no_heavy_libraries():
    """pipeline.sph2d is pure Numba (numpy, numba, math and the shared 1D formulas)."""
    import subprocess
    import sys
    code = ("import sys, pipeline.sph2d.integrate, pipeline.sph2d.reference; "
            "bad = [m for m in ('xarray', 'dask', 'distributed', 'matplotlib', 'pandas') if m in sys.modules]; "
            "print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
