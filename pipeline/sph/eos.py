"""Equations of state (docs/equations.md, equations of state; and equations of state for impacts), one material per particle,
parameters as a float64 table.

A material is an integer EOS kind (``pipeline.config.EOS_CODE``) and a row of
``pipeline.config.EOS_TABLE_WIDTH`` float64 parameters, packed in the order of
``pipeline.config.EOS_PARAMS``:

=====================  ===========================================  ====================================
kind (code)            row                                          pressure
=====================  ===========================================  ====================================
barotropic (0)         rho0, Ma                                     P = (rho - rho0) / Ma^2
ideal (1)              gamma                                        P = (gamma - 1) rho e
polynomial (2)         rho0, K1, K2, K3, B0, B1                     P = K1 mu + K2 mu^2 + K3 mu^3
                                                                      + (B0 + B1 mu) rho0 e,
                                                                    mu = rho/rho0 - 1
stiffened (3)          gamma, P_inf                                 P = (gamma - 1) rho e - gamma P_inf
mie-gruneisen (4)      rho0, C0, S, Gamma0                          P = P_H + Gamma0 rho0 (e - e_H),
                                                                    eta = 1 - rho0/rho,
                                                                    P_H = rho0 C0^2 eta / (1 - S eta)^2,
                                                                    e_H = P_H eta / (2 rho0)
tillotson (5)          rho0, A, B, a, b, alpha, beta, e0, e_iv,     three regimes (:func:`_tillotson`)
                       e_cv
=====================  ===========================================  ====================================

The squared sound speed is ``c^2 = (dP/drho)_e + P/rho^2 (dP/de)_rho`` (the isentropic
derivative, since ``de = P/rho^2 drho`` along an isentrope), with analytic partial derivatives
for every kind. For barotropic it is ``1/Ma^2``. A non-positive ``c^2`` is returned as is; the
caller turns it into a failed run. Outside an EOS's domain (Mie-Gruneisen ``eta >= 1/S``,
Tillotson ``omega <= 0``) :func:`sound_speed2` returns :data:`OUT_OF_DOMAIN` (negative), and
:func:`pressure` a finite value without meaning; :func:`domain_reason` says in words why a
state has ``c^2 <= 0``.
"""

import math

from numba import njit

BAROTROPIC = 0
IDEAL = 1
POLYNOMIAL = 2
STIFFENED = 3
MIE_GRUNEISEN = 4
TILLOTSON = 5

#: what :func:`sound_speed2` returns outside an EOS's domain (any value <= 0 fails the run)
OUT_OF_DOMAIN = -1.0
#: Tillotson's ``omega`` is floored here inside the formulas (only reached outside the domain
#: ``omega > 0``), so that no division by zero can occur in compiled code
_OMEGA_FLOOR = 1e-12
#: iterations of the bracket search and of the safeguarded Newton solve (Tillotson e(rho, P))
_BRACKET_STEPS = 200
_NEWTON_STEPS = 200


@njit(cache=True, error_model="numpy")
def _mg_params(par):
    """Mie-Gruneisen's row as a tuple ``(rho0, C0, S, Gamma0)``. The helpers take parameters
    as tuples of floats, never the row array: passing an array into a nested call costs
    reference counting in the solver's EOS loop, for every kind (measured: 3 -> 36 ns per
    particle for the ideal gas)."""
    return (par[0], par[1], par[2], par[3])


@njit(cache=True, error_model="numpy")
def _till_params(par):
    """Tillotson's row as a tuple ``(rho0, A, B, a, b, alpha, beta, e0, e_iv, e_cv)``."""
    return (par[0], par[1], par[2], par[3], par[4], par[5], par[6], par[7], par[8], par[9])


# --------------------------------------------------------------------------------------------
# Mie-Gruneisen: the Hugoniot reference curve
# --------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _mg_hugoniot(q, rho):
    """``(eta, P_H, dP_H/deta, inside)``: ``eta = 1 - rho0/rho``,
    ``P_H = rho0 C0^2 eta/(1 - S eta)^2``, ``dP_H/deta = rho0 C0^2 (1 + S eta)/(1 - S eta)^3``;
    ``inside`` is ``eta < 1/S`` (then ``1 - S eta > 0``). At the pole ``P_H`` is ``inf``.
    ``q = (rho0, C0, S, Gamma0)``."""
    rho0, c0, s = q[0], q[1], q[2]
    eta = 1.0 - rho0 / rho
    den = 1.0 - s * eta
    k = rho0 * c0 * c0
    if den == 0.0:
        return eta, math.inf, math.inf, False
    ph = k * eta / (den * den)
    dph = k * (1.0 + s * eta) / (den * den * den)
    return eta, ph, dph, den > 0.0


@njit(cache=True, error_model="numpy")
def _mie_gruneisen(q, rho, e):
    """``(P, (dP/drho)_e, (dP/de)_rho, inside)`` of the Mie-Gruneisen EOS.

    ``P = P_H (1 - Gamma0 eta/2) + Gamma0 rho0 e`` (docs/equations.md's form with ``e_H`` substituted),
    ``dP/drho = rho0/rho^2 [P_H' (1 - Gamma0 eta/2) - Gamma0 P_H/2]``, ``dP/de = Gamma0 rho0``.
    """
    rho0, g0 = q[0], q[3]
    eta, ph, dph, inside = _mg_hugoniot(q, rho)
    e_h = ph * eta / (2.0 * rho0)
    p = ph + g0 * rho0 * (e - e_h)
    dp_drho = rho0 / (rho * rho) * (dph * (1.0 - 0.5 * g0 * eta) - 0.5 * g0 * ph)
    return p, dp_drho, g0 * rho0, inside


# --------------------------------------------------------------------------------------------
# Tillotson (Melosh 1989): three regimes and the blend between them
# --------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _till_omega(q, rho, e):
    """``omega = e/(e0 eta^2) + 1``, ``eta = rho/rho0``."""
    eta = rho / q[0]
    return e / (q[7] * eta * eta) + 1.0


@njit(cache=True, error_model="numpy")
def _till_compressed(q, rho, e):
    """``P_c = (a + b/omega) rho e + A mu + B mu^2`` and its partial derivatives:
    ``dP_c/drho = (a + b/omega) e + 2 b e (omega - 1)/omega^2 + (A + 2 B mu)/rho0`` (since
    ``d omega/drho = -2 (omega - 1)/rho``) and ``dP_c/de = rho (a + b/omega^2)``."""
    rho0, big_a, big_b, a, b = q[0], q[1], q[2], q[3], q[4]
    mu = rho / rho0 - 1.0
    om = max(_till_omega(q, rho, e), _OMEGA_FLOOR)
    om1 = om - 1.0
    p = (a + b / om) * rho * e + big_a * mu + big_b * mu * mu
    dp_drho = (a + b / om) * e + 2.0 * b * e * om1 / (om * om) + (big_a + 2.0 * big_b * mu) / rho0
    return p, dp_drho, rho * (a + b / (om * om))


@njit(cache=True, error_model="numpy")
def _till_expanded(q, rho, e):
    """``P_e = a rho e + Q exp(-alpha z^2)``, ``Q = b rho e/omega + A mu exp(-beta z)``,
    ``z = rho0/rho - 1`` (``dz/drho = -rho0/rho^2``), and its partial derivatives:
    ``dP_e/drho = a e + [dQ/drho + 2 alpha z rho0/rho^2 Q] exp(-alpha z^2)`` with
    ``dQ/drho = b e/omega + 2 b e (omega - 1)/omega^2 + A exp(-beta z) (1/rho0 + beta mu rho0/rho^2)``,
    and ``dP_e/de = rho (a + b exp(-alpha z^2)/omega^2)``."""
    rho0, big_a, a, b, alpha, beta = q[0], q[1], q[3], q[4], q[5], q[6]
    mu = rho / rho0 - 1.0
    z = rho0 / rho - 1.0
    om = max(_till_omega(q, rho, e), _OMEGA_FLOOR)
    om1 = om - 1.0
    e1 = math.exp(-beta * z)
    e2 = math.exp(-alpha * z * z)
    dz = rho0 / (rho * rho)  # = -dz/drho
    q = b * rho * e / om + big_a * mu * e1
    dq = b * e / om + 2.0 * b * e * om1 / (om * om) + big_a * e1 * (1.0 / rho0 + beta * mu * dz)
    p = a * rho * e + q * e2
    dp_drho = a * e + (dq + 2.0 * alpha * z * dz * q) * e2
    return p, dp_drho, rho * (a + b * e2 / (om * om))


@njit(cache=True, error_model="numpy")
def _tillotson(q, rho, e):
    """``(P, (dP/drho)_e, (dP/de)_rho)`` of the Tillotson EOS.

    Compressed or cold (``rho >= rho0`` or ``e <= e_iv``): ``P_c``; expanded and hot
    (``rho < rho0`` and ``e >= e_cv``): ``P_e``; between: ``P = ((e - e_iv) P_e +
    (e_cv - e) P_c)/(e_cv - e_iv)``, whose derivatives are the blend of the derivatives plus,
    in ``e``, the blend's own slope ``(P_e - P_c)/(e_cv - e_iv)``.
    """
    rho0, e_iv, e_cv = q[0], q[8], q[9]
    if rho >= rho0 or e <= e_iv:
        return _till_compressed(q, rho, e)
    pe, pe_r, pe_e = _till_expanded(q, rho, e)
    if e >= e_cv:
        return pe, pe_r, pe_e
    pc, pc_r, pc_e = _till_compressed(q, rho, e)
    d = e_cv - e_iv
    wi, wc = e - e_iv, e_cv - e
    p = (wi * pe + wc * pc) / d
    return p, (wi * pe_r + wc * pc_r) / d, (wi * pe_e + wc * pc_e + pe - pc) / d


@njit(cache=True, error_model="numpy")
def _till_bracket(q, rho, p):
    """``(lo, hi)`` with ``P(rho, lo) <= p <= P(rho, hi)``, searched outwards from ``e = 0``.

    Upwards the ``a rho e`` term (``a > 0``) makes ``P -> inf``; downwards ``P -> -inf`` as
    ``omega -> 0+`` when ``b > 0`` (the steps then halve the distance to ``omega = 0`` and never
    cross it), and by the ``a rho e`` term when ``b = 0``. Returns ``(nan, nan)`` if none is found.
    """
    eta = rho / q[0]
    e_min = -q[7] * eta * eta  # omega = 0
    f0 = _tillotson(q, rho, 0.0)[0] - p
    if f0 == 0.0:
        return 0.0, 0.0
    step = max(abs(f0) / (q[3] * rho), q[7])
    edge = 0.0  # the side of the bracket found so far
    for _ in range(_BRACKET_STEPS):
        if f0 < 0.0:
            trial = edge + step
            if _tillotson(q, rho, trial)[0] - p >= 0.0:
                return edge, trial
        else:
            trial = edge - step
            if q[4] > 0.0:
                trial = max(trial, 0.5 * (edge + e_min))
            if _tillotson(q, rho, trial)[0] - p <= 0.0:
                return trial, edge
        edge = trial
        step *= 2.0
    return math.nan, math.nan


@njit(cache=True, error_model="numpy")
def _tillotson_energy(q, rho, p):
    """``e`` with ``P_Tillotson(rho, e) = p``: a bracket (:func:`_till_bracket`), then Newton
    steps on ``dP/de`` kept inside the bracket (a bisection wherever Newton leaves it), to full
    precision. Where the blend makes ``P`` non-monotone in ``e`` (not for the shipped
    aluminium) this is one of the roots in the bracket."""
    lo, hi = _till_bracket(q, rho, p)
    if not (lo <= hi):
        return math.nan
    if lo == hi:
        return lo
    x = 0.5 * (lo + hi)
    for _ in range(_NEWTON_STEPS):
        f, _r, dfde = _tillotson(q, rho, x)
        f -= p
        if f == 0.0:
            return x
        if f < 0.0:
            lo = x
        else:
            hi = x
        nxt = x - f / dfde if dfde > 0.0 else 0.5 * (lo + hi)
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        if nxt == x or hi - lo <= 4.0 * 2.220446049250313e-16 * max(abs(lo), abs(hi)):
            return nxt
        x = nxt
    return x


# --------------------------------------------------------------------------------------------
# The three functions every kind implements
# --------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def pressure(kind, par, rho, e):
    """Pressure ``P(rho, e)`` of one material (formulas in the module docstring)."""
    if kind == BAROTROPIC:
        return (rho - par[0]) / (par[1] * par[1])
    elif kind == IDEAL:
        return (par[0] - 1.0) * rho * e
    elif kind == POLYNOMIAL:
        mu = rho / par[0] - 1.0
        return par[1] * mu + par[2] * mu * mu + par[3] * mu * mu * mu + (par[4] + par[5] * mu) * par[0] * e
    elif kind == STIFFENED:
        return (par[0] - 1.0) * rho * e - par[0] * par[1]
    elif kind == MIE_GRUNEISEN:
        return _mie_gruneisen(_mg_params(par), rho, e)[0]
    else:
        return _tillotson(_till_params(par), rho, e)[0]


@njit(cache=True, error_model="numpy")
def sound_speed2(kind, par, rho, e):
    """Squared isentropic sound speed ``(dP/drho)_e + P/rho^2 (dP/de)_rho``
    (:data:`OUT_OF_DOMAIN` outside an EOS's domain)."""
    if kind == BAROTROPIC:
        return 1.0 / (par[1] * par[1])
    elif kind == IDEAL:
        return par[0] * (par[0] - 1.0) * e
    elif kind == POLYNOMIAL:
        rho0 = par[0]
        mu = rho / rho0 - 1.0
        dpdrho = (par[1] + 2.0 * par[2] * mu + 3.0 * par[3] * mu * mu) / rho0 + par[5] * e
        dpde = (par[4] + par[5] * mu) * rho0
        return dpdrho + pressure(kind, par, rho, e) / (rho * rho) * dpde
    elif kind == STIFFENED:
        # gamma (P + P_inf)/rho with P + P_inf = (gamma - 1)(rho e - P_inf); for P_inf = 0
        # the same floating-point operations as the ideal gas
        return par[0] * (par[0] - 1.0) * (e - par[1] / rho)
    elif kind == MIE_GRUNEISEN:
        p, dp_drho, dp_de, inside = _mie_gruneisen(_mg_params(par), rho, e)
        if not inside:
            return OUT_OF_DOMAIN
        return dp_drho + p / (rho * rho) * dp_de
    else:
        q = _till_params(par)
        if not _till_omega(q, rho, e) > 0.0:
            return OUT_OF_DOMAIN
        p, dp_drho, dp_de = _tillotson(q, rho, e)
        return dp_drho + p / (rho * rho) * dp_de


@njit(cache=True, error_model="numpy")
def energy_from_pressure(kind, par, rho, p):
    """Specific internal energy with ``P(rho, e) = p`` (barotropic: ``e`` is free, returns 0).

    Closed forms except Tillotson (:func:`_tillotson_energy`, a bracketed Newton solve); NaN if
    no such ``e`` exists."""
    if kind == BAROTROPIC:
        return 0.0
    elif kind == IDEAL:
        return p / ((par[0] - 1.0) * rho)
    elif kind == POLYNOMIAL:
        rho0 = par[0]
        mu = rho / rho0 - 1.0
        cold = par[1] * mu + par[2] * mu * mu + par[3] * mu * mu * mu
        return (p - cold) / ((par[4] + par[5] * mu) * rho0)
    elif kind == STIFFENED:
        return (p + par[0] * par[1]) / ((par[0] - 1.0) * rho)
    elif kind == MIE_GRUNEISEN:
        eta, ph, _dph, _inside = _mg_hugoniot(_mg_params(par), rho)
        return ph * eta / (2.0 * par[0]) + (p - ph) / (par[3] * par[0])
    else:
        return _tillotson_energy(_till_params(par), rho, p)


@njit(cache=True, error_model="numpy")
def max_density(kind, par):
    """The largest density inside the EOS's domain (``inf`` but for Mie-Gruneisen with
    ``S > 1``: ``rho0 S/(S - 1)``, where ``eta = 1/S``)."""
    if kind == MIE_GRUNEISEN and par[2] > 1.0:
        return par[0] * par[2] / (par[2] - 1.0)
    return math.inf


@njit(cache=True, error_model="numpy")
def _fill(kind, row, k, material, rho, e, p_out, c2_out):
    """The particle loop of :func:`eval_material` for one kind (a constant at each call site,
    so that the compiled loop holds that kind's formulas only)."""
    for i in range(rho.shape[0]):
        if material[i] == k:
            p_out[i] = pressure(kind, row, rho[i], e[i])
            c2_out[i] = sound_speed2(kind, row, rho[i], e[i])


@njit(cache=True, error_model="numpy")
def eval_material(kind, row, k, material, rho, e, p_out, c2_out):
    """``P`` and ``c^2`` of every particle ``i`` with ``material[i] == k`` (EOS ``kind``,
    parameter row ``row``), into ``p_out``, ``c2_out``.

    The kind is dispatched once, outside the particle loop: each loop is compiled for its own
    kind, so the paper's kinds cost the same per particle however many kinds exist (a loop
    calling :func:`pressure` per particle carries every kind's code: measured 3.3 -> 7.5 ns
    per particle for the ideal gas once the impact EOS were added)."""
    if kind == BAROTROPIC:
        _fill(BAROTROPIC, row, k, material, rho, e, p_out, c2_out)
    elif kind == IDEAL:
        _fill(IDEAL, row, k, material, rho, e, p_out, c2_out)
    elif kind == POLYNOMIAL:
        _fill(POLYNOMIAL, row, k, material, rho, e, p_out, c2_out)
    elif kind == STIFFENED:
        _fill(STIFFENED, row, k, material, rho, e, p_out, c2_out)
    elif kind == MIE_GRUNEISEN:
        _fill(MIE_GRUNEISEN, row, k, material, rho, e, p_out, c2_out)
    else:
        _fill(TILLOTSON, row, k, material, rho, e, p_out, c2_out)


@njit(cache=True, error_model="numpy")
def eval_eos(material, mat_kind, mat_par, rho, e, p_out, c2_out):
    """Fill ``p_out`` and ``c2_out`` for every particle from its material's EOS."""
    for i in range(rho.shape[0]):
        k = material[i]
        p_out[i] = pressure(mat_kind[k], mat_par[k], rho[i], e[i])
        c2_out[i] = sound_speed2(mat_kind[k], mat_par[k], rho[i], e[i])


# --------------------------------------------------------------------------------------------
# Why a state has c^2 <= 0 (plain Python, for failure messages)
# --------------------------------------------------------------------------------------------


def _tillotson_regime(par, rho: float, e: float) -> str:
    rho0, e_iv, e_cv = float(par[0]), float(par[8]), float(par[9])
    if rho >= rho0:
        return f"compressed (rho = {rho:.6g} >= rho0 = {rho0:.6g})"
    if e <= e_iv:
        return f"expanded cold (rho = {rho:.6g} < rho0 = {rho0:.6g}, e = {e:.6g} <= e_iv = {e_iv:.6g})"
    if e >= e_cv:
        return f"expanded hot (rho = {rho:.6g} < rho0 = {rho0:.6g}, e = {e:.6g} >= e_cv = {e_cv:.6g})"
    return f"expanded, between e_iv = {e_iv:.6g} and e_cv = {e_cv:.6g} (rho = {rho:.6g} < rho0 = {rho0:.6g}, e = {e:.6g})"


def domain_reason(kind: int, par, rho: float, e: float) -> str:
    """Why the state ``(rho, e)`` of a material (EOS code ``kind``, parameter row ``par``) has
    no positive squared sound speed, in one line; ``""`` if ``c^2 > 0`` there.

    E.g. ``"Mie-Gruneisen compression eta = 0.73 >= 1/S = 0.714"``.
    """
    kind, rho, e = int(kind), float(rho), float(e)
    c2 = float(sound_speed2(kind, par, rho, e))
    if c2 > 0.0:
        return ""
    if not math.isfinite(c2):
        return f"c^2 = {c2!r} is not finite at rho = {rho:.6g}, e = {e:.6g}"
    eta_mg = 1.0 - float(par[0]) / rho  # Mie-Gruneisen's eta
    om = e / (float(par[7]) * (rho / float(par[0])) ** 2) + 1.0 if kind == TILLOTSON else 1.0
    if kind == MIE_GRUNEISEN and not 1.0 - float(par[2]) * eta_mg > 0.0:
        return f"Mie-Gruneisen compression eta = {eta_mg:.3g} >= 1/S = {1.0 / float(par[2]):.3g}"
    if kind == TILLOTSON and not om > 0.0:
        return f"Tillotson omega = e/(e0 eta^2) + 1 = {om:.3g} <= 0 (e = {e:.6g})"
    if kind == TILLOTSON:
        where = f"Tillotson {_tillotson_regime(par, rho, e)}"
    elif kind == MIE_GRUNEISEN:
        where = f"Mie-Gruneisen eta = {eta_mg:.3g}, e = {e:.6g}"
    elif kind == STIFFENED:
        p = float(pressure(kind, par, rho, e))
        where = f"stiffened gas P = {p:.6g} <= -P_inf = {-float(par[1]):.6g}"
    elif kind == IDEAL:
        where = f"ideal gas e = {e:.6g} <= 0"
    else:
        where = f"rho = {rho:.6g}, e = {e:.6g}"
    return f"c^2 = {c2:.3g} <= 0 ({where})"
