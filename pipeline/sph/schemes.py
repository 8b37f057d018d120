"""The four SPH schemes (docs/equations.md, density estimates and rates) as data: integer codes,
the weights ``d_i, s_i`` and the force coefficient ``p_i`` read by the
pair loops of every dimension (:mod:`pipeline.sph1d.rates`, :mod:`pipeline.sph2d.rates`); the
reference forms of the estimate and of Omega are the dimension's (:mod:`pipeline.sph1d.reference`,
:mod:`pipeline.sph2d.reference`).

Every scheme is written with two per-particle weights, ``d_i`` and ``s_i``:

=============  =======  =========  ======================  ==================================
scheme (code)  ``d_i``  ``s_j``    density estimate        force coefficient ``p_i``
=============  =======  =========  ======================  ==================================
m (0)          1        ``m_j``    ``sum_j m_j W_ij(h_i)``         ``P_i / (Omega_i rho_i^2)``
n (1)          ``m_i``  1          ``m_i sum_j W_ij(h_i)``         ``P_i V_i^2 / Omega_i``
v (2)          rho_i    ``V_j``    ``rho_i sum_j V_j W_ij(h_i)``   ``P_i / Omega_i``
traditional(3) 1        ``m_j``    as m, ``Omega = 1``             ``P_i / rho_i^2``
=============  =======  =========  ======================  ==================================

so that (``V = m/rho``, ``G_ij(h) = dW_ij(h)/dx_i``)

- estimate       ``rho_i = d_i sum_j s_j W_ij(h_i)`` (self term included),
- ``Omega_i = 1 + h_i/(n rho_i) d_i sum_j s_j dW_ij(h_i)/dh``  (``n = 1``),
- ``drho_i/dt|scheme = (d_i/Omega_i) sum_j s_j v_ij G_ij(h_i)``,
- ``m_i dv_i/dt = -sum_j s_i s_j [p_i G_ij(h_i) + p_j G_ij(h_j)]``,
- ``de_i/dt|scheme = P_i/rho_i^2 drho_i/dt|scheme``,

which reproduces the equations of docs/equations.md for m, n and v (check: for v,
``s_i s_j p_i = V_i V_j P_i/Omega_i`` gives ``dv_i = -(1/rho_i) sum_j V_j [...]``). The traditional scheme
uses the averaged gradient ``Gbar_ij`` (``mean``: ``(G_ij(h_i)+G_ij(h_j))/2``; ``hbar``:
``G_ij((h_i+h_j)/2)``) in both its density and force sums, and evolves ``h``.

Not the documented scheme: traditional with ``own`` (``GRAD_OWN``) uses each particle's own
smoothing length in its own equations (the "gather" form),
``drho_i/dt|scheme = sum_j m_j v_ij G_ij(h_i)`` and
``dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) G_ij(h_i)``. In the symmetric pair loop the
pair's contribution to ``j`` is then ``-m_i (p_i + p_j) G_ji(h_j) = +m_i (p_i + p_j) G_ij(h_j)``
while ``i`` gets ``-m_j (p_i + p_j) G_ij(h_i)``: the pair forces cancel only where
``h_i = h_j``, so momentum (and energy) are not conserved. It is kept to compare with the
paper's "traditional schemes fluctuate at 0.2 % of momentum" (docs/aggregate.md, beyond (a)).

Departures from the printed paper (all as in docs/equations.md): the second gradient of each
acceleration is at ``h_j`` (eqs. 19, 21 print ``h_i``), ``Omega_i`` not ``Omega_j`` in eqs.
(16)-(17), the n-scheme estimate has no ``m_j`` (eq. 2), ``dh/dt = -h/(n rho) drho/dt`` (not
``eta``).

Cost (:mod:`.rates`): one ``exp`` per side of a pair (``W(r, h_i)``, ``W(r, h_j)``) in a
symmetric pass over ``j > i`` that also accumulates the Omega sums, the scheme's density rate
and all the dissipation; the gradients are kept in a pair buffer for the force pass, which
needs the finished Omegas. (Traditional with ``hbar`` costs one more ``exp`` per pair.)
"""

from numba import njit

# scheme codes: the same as pipeline.config.SCHEME_CODE (a test checks they agree)
SCHEME_M = 0
SCHEME_N = 1
SCHEME_V = 2
SCHEME_TRADITIONAL = 3
# traditional gradient average: pipeline.config.GRADIENT_AVERAGE_CODE
GRAD_MEAN = 0
GRAD_HBAR = 1
GRAD_OWN = 2  # not the documented form: each particle's own h, not momentum-conserving (docstring)


@njit(cache=True, error_model="numpy")
def scheme_weights(scheme, m_i, rho_i):
    """``(d_i, s_i)`` of the module docstring's table."""
    if scheme == SCHEME_N:
        return m_i, 1.0
    elif scheme == SCHEME_V:
        return rho_i, m_i / rho_i
    return 1.0, m_i


@njit(cache=True, error_model="numpy")
def force_coefficient(scheme, P_i, rho_i, om_i, m_i):
    """``p_i`` of the module docstring's table (``om_i``: Omega_i, 1 for traditional)."""
    if scheme == SCHEME_TRADITIONAL:
        return P_i / (rho_i * rho_i)
    elif scheme == SCHEME_M:
        return P_i / (om_i * rho_i * rho_i)
    elif scheme == SCHEME_N:
        vol = m_i / rho_i
        return P_i * vol * vol / om_i
    return P_i / om_i


@njit(cache=True, error_model="numpy")
def scheme_density_rate(d_i, om_i, s):
    """``drho_i/dt|scheme = d_i / Omega_i * s`` with ``s = sum_j s_j v_ij . G_ij(h_i)``; a
    constant factor of the gradient may be passed in ``s`` or multiplied after (2D passes
    ``-2/h_i^2`` here and multiplies by ``sum_j s_j W_ij v_ij . r_ij``)."""
    return d_i / om_i * s


@njit(cache=True, error_model="numpy")
def scheme_energy_rate(P_i, rho_i, drho_s):
    """``de_i/dt|scheme = P_i / rho_i^2 drho_i/dt|scheme``."""
    return P_i / (rho_i * rho_i) * drho_s
