"""Equations of state (spec §4), one material per particle, parameters as a float64 table.

A material is an integer EOS kind (``pipeline.config.EOS_CODE``) and a row of
``pipeline.config.EOS_TABLE_WIDTH`` float64 parameters, packed in the order of
``pipeline.config.EOS_PARAMS``:

====================  =================================  ===================================
kind (code)           row                                 pressure
====================  =================================  ===================================
barotropic (0)        rho0, Ma                            P = (rho - rho0) / Ma^2
ideal (1)             gamma                               P = (gamma - 1) rho e
polynomial (2)        rho0, K1, K2, K3, B0, B1            P = K1 mu + K2 mu^2 + K3 mu^3
                                                            + (B0 + B1 mu) rho0 e,
                                                          mu = rho/rho0 - 1
====================  =================================  ===================================

The squared sound speed is ``c^2 = (dP/drho)_e + P/rho^2 (dP/de)_rho`` (the isentropic
derivative, since ``de = P/rho^2 drho`` along an isentrope). For barotropic it is ``1/Ma^2``.
A non-positive ``c^2`` is returned as is; the caller turns it into a failed run.
"""

from numba import njit

BAROTROPIC = 0
IDEAL = 1
POLYNOMIAL = 2


@njit(cache=True)
def pressure(kind, par, rho, e):
    """Pressure ``P(rho, e)`` of one material (formulas in the module docstring)."""
    if kind == BAROTROPIC:
        return (rho - par[0]) / (par[1] * par[1])
    elif kind == IDEAL:
        return (par[0] - 1.0) * rho * e
    else:
        mu = rho / par[0] - 1.0
        return par[1] * mu + par[2] * mu * mu + par[3] * mu * mu * mu + (par[4] + par[5] * mu) * par[0] * e


@njit(cache=True)
def sound_speed2(kind, par, rho, e):
    """Squared isentropic sound speed ``(dP/drho)_e + P/rho^2 (dP/de)_rho``."""
    if kind == BAROTROPIC:
        return 1.0 / (par[1] * par[1])
    elif kind == IDEAL:
        return par[0] * (par[0] - 1.0) * e
    else:
        rho0 = par[0]
        mu = rho / rho0 - 1.0
        dpdrho = (par[1] + 2.0 * par[2] * mu + 3.0 * par[3] * mu * mu) / rho0 + par[5] * e
        dpde = (par[4] + par[5] * mu) * rho0
        return dpdrho + pressure(kind, par, rho, e) / (rho * rho) * dpde


@njit(cache=True)
def energy_from_pressure(kind, par, rho, p):
    """Specific internal energy with ``P(rho, e) = p`` (barotropic: ``e`` is free, returns 0)."""
    if kind == BAROTROPIC:
        return 0.0
    elif kind == IDEAL:
        return p / ((par[0] - 1.0) * rho)
    else:
        rho0 = par[0]
        mu = rho / rho0 - 1.0
        cold = par[1] * mu + par[2] * mu * mu + par[3] * mu * mu * mu
        return (p - cold) / ((par[4] + par[5] * mu) * rho0)


@njit(cache=True)
def eval_eos(material, mat_kind, mat_par, rho, e, p_out, c2_out):
    """Fill ``p_out`` and ``c2_out`` for every particle from its material's EOS."""
    for i in range(rho.shape[0]):
        k = material[i]
        p_out[i] = pressure(mat_kind[k], mat_par[k], rho[i], e[i])
        c2_out[i] = sound_speed2(mat_kind[k], mat_par[k], rho[i], e[i])
