"""One material's EOS for the exact solutions: the jitted scalar functions of
:mod:`pipeline.sph.eos` bound to a :func:`pipeline.config.material_table` row.

No EOS formula is written here a second time: scalar values come from ``eos.pressure``,
``eos.sound_speed2`` and ``eos.energy_from_pressure``; the array versions are one plain loop
over those same jitted functions (:func:`_eos_array`, docs/equations.md, equations of state).

:class:`UniformState` is ``(material, rho, v, P, e)``; ``material`` indexes the
materials tuple of whatever owns the state (a :class:`pipeline.config.Case`, or the two
materials of one :func:`pipeline.exact.riemann` call).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..config import ConfigError, Material, material_table
from ..sph import eos as _eos


class ExactError(ConfigError):
    """An exact solution that cannot be built: an unbracketed star pressure, cavitation or
    vacuum, or a wave interaction without a closed form. ``str(err)`` is one line."""

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))


# ----------------------------------------------------------------------------------------
# array loops over the scalar EOS (compiled once, cached on disk)
# ----------------------------------------------------------------------------------------


#: what :func:`_eos_array` evaluates
_PRESSURE, _SOUND_SPEED2, _ENERGY = 0, 1, 2


@njit(cache=True)
def _eos_array(what, kind, par, rho, y):
    """``P(rho, y)``, ``c^2(rho, y)`` (``y = e``) or ``e(rho, y)`` (``y = P``) element-wise."""
    out = np.empty(rho.shape[0])
    for i in range(rho.shape[0]):
        if what == _PRESSURE:
            out[i] = _eos.pressure(kind, par, rho[i], y[i])
        elif what == _SOUND_SPEED2:
            out[i] = _eos.sound_speed2(kind, par, rho[i], y[i])
        else:
            out[i] = _eos.energy_from_pressure(kind, par, rho[i], y[i])
    return out


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).ravel())


class MaterialEOS:
    """A :class:`~pipeline.config.Material` with its EOS as callables (scalars and arrays)."""

    def __init__(self, material: Material) -> None:
        kinds, par = material_table([material])
        self.material = material
        self.name = material.name
        self.eos = material.eos
        self.kind = int(kinds[0])
        self.par = np.ascontiguousarray(par[0])
        #: ``P`` depends on ``e`` (every kind but barotropic) or not (barotropic)
        self.barotropic = material.eos == "barotropic"

    # scalars -----------------------------------------------------------------------------
    def pressure(self, rho: float, e: float) -> float:
        return float(_eos.pressure(self.kind, self.par, float(rho), float(e)))

    def c2(self, rho: float, e: float) -> float:
        return float(_eos.sound_speed2(self.kind, self.par, float(rho), float(e)))

    def energy(self, rho: float, p: float) -> float:
        """``e`` with ``P(rho, e) = p`` (barotropic: 0, since ``e`` does not enter ``P``)."""
        return float(_eos.energy_from_pressure(self.kind, self.par, float(rho), float(p)))

    # arrays ------------------------------------------------------------------------------
    def pressure_array(self, rho, e) -> np.ndarray:
        return _eos_array(_PRESSURE, self.kind, self.par, _f64(rho), _f64(e))

    def c2_array(self, rho, e) -> np.ndarray:
        return _eos_array(_SOUND_SPEED2, self.kind, self.par, _f64(rho), _f64(e))

    def energy_array(self, rho, p) -> np.ndarray:
        return _eos_array(_ENERGY, self.kind, self.par, _f64(rho), _f64(p))

    def __repr__(self) -> str:
        return f"MaterialEOS({self.name!r}, {self.eos})"


@dataclass(frozen=True)
class UniformState:
    """A uniform state: density ``rho``, velocity ``v``, pressure ``P``, specific internal
    energy ``e`` (the names of the datasets). ``material`` indexes the owner's materials tuple."""

    material: int
    rho: float
    v: float
    P: float
    e: float

    def same_as(self, other: "UniformState", rtol: float = 1e-12) -> bool:
        """Same material and the same state to ``rtol`` (a passive material line separates them)."""
        if self.material != other.material:
            return False
        scale_v = max(abs(self.v), abs(other.v), 1e-300)
        return (
            math.isclose(self.rho, other.rho, rel_tol=rtol, abs_tol=0.0)
            and math.isclose(self.e, other.e, rel_tol=rtol, abs_tol=rtol * (abs(self.P) / self.rho + 1e-300))
            and abs(self.v - other.v) <= rtol * scale_v
            and math.isclose(self.P, other.P, rel_tol=rtol, abs_tol=rtol * max(abs(self.P), abs(other.P), 1e-300))
        )

    def as_dict(self, names: "tuple[str, ...] | list[str]") -> dict:
        return {"material": names[self.material], "rho": self.rho, "v": self.v, "P": self.P, "e": self.e}


def make_state(mat: MaterialEOS, index: int, rho: float, v: float, P: float | None = None,
               e: float | None = None, ctx: str = "state") -> UniformState:
    """A consistent :class:`UniformState` from ``rho, v`` and ``P`` and/or ``e``.

    Barotropic: ``P`` follows from ``rho`` (a given ``P`` must agree to 1e-9 relative), ``e``
    defaults to 0. Otherwise: ``e`` from ``P`` when only ``P`` is given, ``P`` from ``e`` when
    only ``e`` is; both given must agree to 1e-9 relative.
    """
    rho = float(rho)
    v = float(v)
    if not (math.isfinite(rho) and rho > 0.0):
        raise ExactError(f"{ctx}: density must be finite and > 0, got {rho!r}")
    if not math.isfinite(v):
        raise ExactError(f"{ctx}: velocity must be finite, got {v!r}")
    if mat.barotropic:
        p_eos = mat.pressure(rho, 0.0)
        if P is not None and not math.isclose(float(P), p_eos, rel_tol=1e-9, abs_tol=1e-12):
            raise ExactError(f"{ctx}: barotropic pressure follows from rho ({p_eos:.12g}); got P = {P!r}")
        e_val = 0.0 if e is None else float(e)
        return UniformState(index, rho, v, p_eos, e_val)
    if P is None and e is None:
        raise ExactError(f"{ctx}: give P or e for a {mat.eos} material")
    if e is None:
        e_val = mat.energy(rho, float(P))
        p_val = float(P)
    else:
        e_val = float(e)
        p_val = mat.pressure(rho, e_val)
        if P is not None and not math.isclose(float(P), p_val, rel_tol=1e-9, abs_tol=1e-12):
            raise ExactError(f"{ctx}: P = {P!r} and e = {e!r} disagree: P(rho, e) = {p_val:.12g}")
    if not (math.isfinite(p_val) and math.isfinite(e_val)):
        raise ExactError(f"{ctx}: non-finite state rho={rho!r} P={p_val!r} e={e_val!r}")
    return UniformState(index, rho, v, p_val, e_val)


def describe(state: UniformState, names) -> str:
    """Short one-line description of a state for error messages."""
    return (f"{names[state.material]}(rho={state.rho:.6g}, v={state.v:.6g}, P={state.P:.6g}, "
            f"e={state.e:.6g})")
