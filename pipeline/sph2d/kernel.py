"""Truncated Gaussian kernel in two dimensions (docs/equations.md, 2D kernel).

``W(r, h) = exp(-q^2) / (pi h^2)``, ``q = r/h``, for ``q <= q_max`` (default 3), else 0.
Its integral over the plane is ``1 - exp(-q_max^2)`` (``1 - 1.2e-4`` at ``q_max = 3``).

- gradient ``grad_i W_ij(h) = -2 (r_i - r_j) / h^2 W``;
- ``dW/dh = W (2 q^2 - n) / h`` with ``n = 2``.

The pair loops (:mod:`.rates`) test the truncation as ``q^2 <= q_max^2`` (no square root) and
evaluate one ``exp(-q^2)`` per particle side of a pair with :func:`exp_neg`, a polynomial that
LLVM vectorises (the C library's ``exp`` is a call, which keeps a loop scalar); the scalar
functions :func:`kernel_w`, :func:`kernel_grad` and :func:`kernel_dwdh` are the reference
forms (the C library's ``exp``) the tests check by quadrature and finite differences.
"""

import math

import llvmlite.ir as llvm_ir
from numba import njit, types
from numba.extending import intrinsic

#: 1 / pi, the 2-D Gaussian normalisation
INV_PI = 1.0 / math.pi
#: number of dimensions, ``n`` in ``dW/dh``, ``Omega`` and ``dh/drho = -h/(n rho)``
NDIM = 2


@intrinsic
def _bits(typingctx, x):
    """The IEEE bits of a float64 as an int64 (an LLVM ``bitcast``: no instruction, and one
    that vectorises)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], llvm_ir.IntType(64))
    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, x):
    """The float64 whose IEEE bits are the int64 ``x``."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], llvm_ir.DoubleType())
    return types.float64(types.int64), codegen


# exp_neg's constants: ln 2 split so that k ln2_hi is exact for |k| < 2^20 (Cody and Waite),
# 1/ln 2, the round-to-integer shift 1.5 2^52 and its bits, the Taylor coefficients 1/n!
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.0 / math.log(2.0)
_SHIFT = 6755399441055744.0
_SHIFT_BITS = 0x4338000000000000
_C2, _C3, _C4, _C5, _C6, _C7, _C8, _C9, _C10, _C11, _C12, _C13 = (
    1.0 / math.factorial(k) for k in range(2, 14))
#: beyond this ``exp_neg`` returns 0 (``exp(-708)`` is the smallest normal power it builds;
#: the true value there is below 3.3e-308)
EXP_NEG_MAX = 708.0


@njit(cache=True, error_model="numpy", inline="always")
def exp_neg(x):
    """``exp(-x)`` for ``x >= 0`` within 1 ulp (measured: at most 0.97 ulp from the exact value
    on 2.2 million points of [0, 700], the C library's 0.51; 90 % of the values its bits),
    0 beyond :data:`EXP_NEG_MAX` and for a NaN. Scalar arithmetic and bit casts only, no call:
    the density pass's loop over a block's entries vectorises (AVX2: four values per
    instruction), 2.6x faster than the C library's ``exp`` in a loop of its own (6.6 against
    17 ns per value here). ``x = k ln 2 - r``, ``|r| <= ln 2 / 2`` (Cody-Waite reduction, ``k``
    rounded by the shift ``1.5 2^52``), ``exp(-x) = 2^-k (1 + r + r^2 P(r))`` with the Taylor
    polynomial of degree 13 (truncation below 5e-18) by Estrin's scheme (short dependency
    chains), and ``2^-k`` built from its exponent bits. The same operations in the same order,
    scalar or vector, give the same bits: a value computed again (a ghost's, ``low_memory``)
    equals the one stored."""
    y = -min(x, EXP_NEG_MAX)
    t = y * _INV_LN2 + _SHIFT
    k = t - _SHIFT
    r = (y - k * _LN2_HI) - k * _LN2_LO
    r2 = r * r
    r4 = r2 * r2
    b0 = (_C2 + _C3 * r) + (_C4 + _C5 * r) * r2
    b1 = (_C6 + _C7 * r) + (_C8 + _C9 * r) * r2
    b2 = (_C10 + _C11 * r) + (_C12 + _C13 * r) * r2
    p = 1.0 + (r + r2 * (b0 + (b1 + b2 * r4) * r4))
    v = p * _from_bits((_bits(t) - _SHIFT_BITS + 1023) << 52)
    return v if x <= EXP_NEG_MAX else 0.0


def _noinline_codegen(py_func):
    """An intrinsic's code generator: ``py_func`` compiled alone (``compile_subroutine``) and
    called through a ``noinline`` call site, so that LLVM never inlines it."""
    def codegen(context, builder, signature, args):
        cres = context.compile_subroutine(builder, py_func, signature)
        fn = context.declare_function(builder.module, cres.fndesc)
        _, res = context.call_conv.call_function(builder, fn, signature.return_type,
                                                 signature.args, args, attrs=("noinline",))
        return res
    return codegen


@intrinsic
def exp_neg_call(typingctx, x):
    """:func:`exp_neg` as a call that LLVM never inlines (a ``noinline`` call site): for the
    loops that evaluate the kernel now and then (a ghost's side of a pair, the entries of a
    ``low_memory`` list, the traditional scheme's ``hbar`` gradient), where forty inlined
    instructions kept the force pass's entry function from being inlined into its row loops
    (1.1-1.6x the force pass, measured). The same Python function compiled alone: the same
    operations, the same bits."""
    return types.float64(types.float64), _noinline_codegen(exp_neg.py_func)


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
    the same bits (``exp`` by :func:`exp_neg_call`, the density pass's :func:`exp_neg`)."""
    return exp_neg_call(q2) * INV_PI * inv_h2 if q2 <= q2_max else 0.0
