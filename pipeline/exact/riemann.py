"""Two-material exact Riemann solver for any EOS of the project (docs/equations.md,
equations of state; exact solutions).

Left and right states each carry their own material. The star pressure ``p*`` solves

    F(p) = f_L(p) + f_R(p) + (u_R - u_L) = 0,   u* = u_L - f_L(p*) = u_R + f_R(p*)

(Toro, *Riemann Solvers*, §4.2, written for a general EOS), where the wave curve ``f_K`` of
side ``K`` is

- a **shock** for ``p > p_K``: the full Rankine-Hugoniot relations of the EOS. ``rho*`` solves
  ``P(rho*, e*) = p`` with the energy jump ``e* - e_K = (p + p_K)(1/rho_K - 1/rho*)/2``
  (a bracketed root in ``rho``, any EOS, kept inside the EOS's domain); mass flux ``m = sqrt((p - p_K)/(1/rho_K - 1/rho*))``,
  ``f_K = (p - p_K)/m``, speed ``u_K -/+ m/rho_K``. For barotropic ``P`` does not depend on
  ``e``, so ``rho*`` follows from mass and momentum alone; ``e*`` is still reported from the
  same energy jump, since the SPH scheme with viscous heating conserves total energy.
- a **rarefaction** for ``p < p_K``: the isentrope ``de = P/rho^2 drho`` and the Riemann
  invariant ``du = -/+ c/rho drho``, i.e. ``f_K(p) = int_{p_K}^{p} dp'/(rho c)``. Closed forms
  where they are exact (ideal gas: Toro eqs. 4.7, 4.56, 4.63; barotropic: ``c`` constant, so
  ``f = c ln(rho/rho_K)``); otherwise (polynomial, stiffened, Mie-Gruneisen, Tillotson) the
  ODE ``drho/dp = 1/c^2``,
  ``dw/dp = 1/(rho c)`` with ``e = e(rho, p)`` from the EOS, integrated by DOP853 to
  ``rtol = 1e-13``.

The root is bracketed first (expanding outwards from ``[min p_K, max p_K]``) and then found by
``scipy.optimize.brentq``; a root that cannot be bracketed (vacuum, cavitation, an EOS without
a Hugoniot root) raises :class:`ExactError` naming both states. The solution is computed once;
:meth:`RiemannSolution.sample` then evaluates it vectorised at any ``xi = x/t``, with the
material switching at the contact ``xi = u*`` (not at ``xi = 0``).

Sign convention: ``sign = -1`` for the left wave (it faces left: characteristic ``u - c``),
``+1`` for the right wave (``u + c``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from ..config import Material
from ..sph import eos as _eos
from .material import ExactError, MaterialEOS, UniformState, describe, make_state

#: tolerances of the root finders and the isentrope ODE (see module docstring)
_RTOL_ODE = 1e-13
_EPS = np.finfo(float).eps
#: a wave whose pressure jump is below this fraction of the problem's pressure scale is "none"
NONE_STRENGTH = 1e-11
#: nodes of the table that inverts xi(p) inside a generic (ODE) fan
_FAN_TABLE = 2049

METHODS = ("auto", "generic")
#: EOS kinds whose rarefactions have closed forms here; every other kind (polynomial and the
#: impact EOS: stiffened, mie-gruneisen, tillotson) takes the integrated isentrope
_CLOSED_FORMS = ("barotropic", "ideal")


class _Cavitation(Exception):
    """The isentrope reached c^2 <= 0 or rho <= 0 (or vacuum) before the requested pressure."""


@njit(cache=True)
def _isentrope_rhs(kind, par, p, rho):
    """``(drho/dp, dw/dp, ok)`` on the isentrope: ``drho/dp = 1/c^2``, ``dw/dp = 1/(rho c)``,
    ``e = e(rho, p)`` from the EOS (so the state stays on the EOS surface exactly)."""
    if not rho > 0.0:
        return 0.0, 0.0, False
    e = _eos.energy_from_pressure(kind, par, rho, p)
    c2 = _eos.sound_speed2(kind, par, rho, e)
    if not c2 > 0.0:
        return 0.0, 0.0, False
    return 1.0 / c2, 1.0 / (rho * math.sqrt(c2)), True


# ==========================================================================================
# Rarefaction fans
# ==========================================================================================


class Fan:
    """A centred rarefaction of family ``sign`` from state ``ahead`` (head side) to ``behind``.

    ``sample(xi)`` returns ``(rho, u, p, e)`` arrays for ``xi`` between the head speed
    ``u_a + sign c_a`` and the tail speed ``u_b + sign c_b`` (values outside are clipped to the
    edges). Subclasses implement the closed forms or the ODE table.
    """

    kind = "rarefaction"

    def __init__(self, mat: MaterialEOS, ahead: UniformState, behind: UniformState, sign: int) -> None:
        self.mat = mat
        self.ahead = ahead
        self.behind = behind
        self.sign = int(sign)
        ca = math.sqrt(mat.c2(ahead.rho, ahead.e))
        self.c_ahead = ca
        self.xi_head = ahead.v + sign * ca
        cb = 0.0 if behind.rho == 0.0 else math.sqrt(max(mat.c2(behind.rho, behind.e), 0.0))
        self.c_behind = cb
        self.xi_tail = behind.v + sign * cb

    @property
    def vacuum(self) -> bool:
        return self.behind.rho == 0.0

    def _clip(self, xi) -> np.ndarray:
        lo, hi = sorted((self.xi_head, self.xi_tail))
        return np.clip(np.asarray(xi, dtype=np.float64), lo, hi)

    def sample(self, xi):  # pragma: no cover - abstract
        raise NotImplementedError


class _BarotropicFan(Fan):
    """``c`` constant: ``u = xi - sign c``, ``rho = rho_a exp(sign (u - u_a)/c)`` (invariant
    ``u -/+ c ln rho``), ``e`` by the closed-form isentrope
    ``e = e_a + (p_a - c^2 rho_a)(1/rho_a - 1/rho) + c^2 ln(rho/rho_a)``."""

    def sample(self, xi):
        xi = self._clip(xi)
        a = self.ahead
        c = self.c_ahead
        c2 = c * c
        u = xi - self.sign * c
        rho = a.rho * np.exp(self.sign * (u - a.v) / c)
        p = self.mat.pressure_array(rho, np.zeros_like(rho))
        e = a.e + (a.P - c2 * a.rho) * (1.0 / a.rho - 1.0 / rho) + c2 * np.log(rho / a.rho)
        return rho, u, p, e


class _IdealFan(Fan):
    """Ideal gas (Toro eqs. 4.56 and 4.63, one formula for both families):
    ``B = 2/(g+1) + sign (g-1)/((g+1) c_a) (xi - u_a)``, ``rho = rho_a B^(2/(g-1))``,
    ``u = 2/(g+1) (-sign c_a + (g-1)/2 u_a + xi)``, ``p = p_a B^(2g/(g-1))``."""

    def sample(self, xi):
        xi = self._clip(xi)
        a = self.ahead
        g = float(self.mat.par[0])
        ca = self.c_ahead
        base = 2.0 / (g + 1.0) + self.sign * (g - 1.0) / ((g + 1.0) * ca) * (xi - a.v)
        base = np.maximum(base, 0.0)  # exactly 0 at a vacuum front
        rho = a.rho * base ** (2.0 / (g - 1.0))
        u = 2.0 / (g + 1.0) * (-self.sign * ca + 0.5 * (g - 1.0) * a.v + xi)
        p = a.P * base ** (2.0 * g / (g - 1.0))
        e = np.zeros_like(rho)
        pos = rho > 0.0
        if np.any(pos):
            e[pos] = self.mat.energy_array(rho[pos], p[pos])
        return rho, u, p, e


class _TableFan(Fan):
    """Generic EOS: the isentrope ODE solution ``(rho, w)(p)`` (dense output) and a cubic
    spline of ``p`` against ``xi = u + sign c`` on ``_FAN_TABLE`` nodes, so that sampling is
    vectorised; the state at each ``p`` comes from the ODE, so it lies on the isentrope to the
    ODE tolerance."""

    def __init__(self, mat, ahead, behind, sign, ode) -> None:
        super().__init__(mat, ahead, behind, sign)
        self._ode = ode
        p_nodes = np.linspace(ahead.P, behind.P, _FAN_TABLE)
        rho, w = self._ode(p_nodes)
        rho[0], w[0] = ahead.rho, 0.0
        e = mat.energy_array(rho, p_nodes)
        c = np.sqrt(mat.c2_array(rho, e))
        lam = ahead.v + sign * w + sign * c
        order = np.argsort(lam)
        lam_s = lam[order]
        if not np.all(np.diff(lam_s) > 0.0) or not np.all(np.diff(lam) * np.sign(lam[-1] - lam[0]) > 0.0):
            names = (mat.name,)
            raise ExactError(
                f"rarefaction from {describe(ahead, names)} to P = {behind.P:.6g}: characteristic speed "
                f"is not monotone across the fan (non-convex EOS); no simple-wave solution"
            )
        self._p_of_xi = CubicSpline(lam_s, p_nodes[order])
        # the exact edges, so that clipping and the spline agree with the states beside the fan
        self.xi_head = float(lam[0])
        self.xi_tail = float(lam[-1])

    def sample(self, xi):
        xi = self._clip(xi)
        p = self._p_of_xi(xi)
        lo, hi = sorted((self.ahead.P, self.behind.P))
        p = np.clip(p, lo, hi)
        rho, w = self._ode(p)
        u = self.ahead.v + self.sign * w
        e = self.mat.energy_array(rho, p)
        return rho, u, p, e


# ==========================================================================================
# Wave curves of one side
# ==========================================================================================


class _Isentrope:
    """``rho(p)`` and ``w(p) = int_{p_K}^{p} dp'/(rho c)`` through state ``K`` for ``p <= p_K``,
    integrated lazily (DOP853, dense output) and extended when a lower ``p`` is asked for."""

    def __init__(self, mat: MaterialEOS, st: UniformState) -> None:
        self.mat = mat
        self.st = st
        self._sol = None
        self._reach = st.P
        self._floor = -math.inf  # where an integration broke down (c^2 -> 0 or rho -> 0)
        c = math.sqrt(mat.c2(st.rho, st.e))
        self._atol = np.array([1e-15 * st.rho, 1e-15 * c])

    def _rhs(self, p, y):
        d_rho, d_w, ok = _isentrope_rhs(self.mat.kind, self.mat.par, p, y[0])
        if not ok:
            raise _Cavitation(p)
        return np.array([d_rho, d_w])

    def _solve(self, p_end: float):
        try:
            sol = solve_ivp(self._rhs, (self.st.P, p_end), [self.st.rho, 0.0], method="DOP853",
                            rtol=_RTOL_ODE, atol=self._atol, dense_output=True)
        except _Cavitation as cav:  # raised by the right-hand side at an inadmissible state
            self._floor = max(self._floor, float(cav.args[0]))
            raise
        if sol.status != 0:  # e.g. the step collapses where c^2 -> 0 (a spinodal)
            self._floor = max(self._floor, float(sol.t[-1]))
            raise _Cavitation(float(sol.t[-1]))
        return sol

    def at(self, p: float) -> tuple[float, float]:
        if p >= self.st.P:
            return self.st.rho, 0.0
        if p <= self._floor:
            raise _Cavitation(self._floor)
        if self._sol is None or p < self._reach:
            target = p - 0.25 * (self.st.P - p)
            try:
                sol = self._solve(target)
            except _Cavitation:
                if p <= self._floor:
                    raise
                sol = self._solve(p)
                target = p
            self._sol, self._reach = sol, target
        rho, w = self._sol.sol(p)
        return float(rho), float(w)

    def final(self, p_end: float):
        """A fresh solve ending exactly at ``p_end``: ``(rho, w)`` arrays callable on ``p``."""
        sol = self._solve(p_end)
        dense = sol.sol
        rho_end, w_end = float(sol.y[0, -1]), float(sol.y[1, -1])
        pk = self.st.P

        def evaluate(p):
            p = np.atleast_1d(np.asarray(p, dtype=np.float64))
            y = dense(p)
            rho, w = np.array(y[0], dtype=np.float64), np.array(y[1], dtype=np.float64)
            rho[p == p_end], w[p == p_end] = rho_end, w_end
            rho[p == pk], w[p == pk] = self.st.rho, 0.0
            return rho, w

        evaluate.end = (rho_end, w_end)
        return evaluate


@dataclass
class Wave:
    """One wave of a Riemann solution (``kind``: ``shock``, ``rarefaction`` or ``none``)."""

    kind: str
    sign: int
    ahead: UniformState
    behind: UniformState
    speed: float | None = None  # shocks (and 'none': the sound speed u + sign c)
    fan: Fan | None = None

    @property
    def head_speed(self) -> float:
        return self.fan.xi_head if self.fan is not None else float(self.speed)

    @property
    def tail_speed(self) -> float:
        return self.fan.xi_tail if self.fan is not None else float(self.speed)


class WaveCurve:
    """The wave curve of side ``K`` (``sign`` -1: left side, +1: right side)."""

    def __init__(self, mat: MaterialEOS, st: UniformState, sign: int, method: str = "auto") -> None:
        if method not in METHODS:
            raise ExactError(f"method: got {method!r}; allowed: {', '.join(METHODS)}")
        self.mat = mat
        self.st = st
        self.sign = int(sign)
        c2 = mat.c2(st.rho, st.e)
        if not (math.isfinite(c2) and c2 > 0.0):
            raise ExactError(f"state {describe(st, (mat.name,))}: sound speed squared {c2:.6g} is not positive")
        self.c = math.sqrt(c2)
        if mat.eos not in _CLOSED_FORMS or (method == "generic" and mat.eos != "barotropic"):
            # (barotropic keeps its closed form: e does not enter P, so the ODE's e(rho, p)
            # from the EOS would not follow the isentrope)
            self.rare = "ode"
        else:
            self.rare = mat.eos  # 'barotropic' or 'ideal': closed forms
        self._isentrope = _Isentrope(mat, st) if self.rare == "ode" else None
        #: lowest admissible star pressure of the closed forms (ideal: vacuum at p = 0)
        self.p_floor = 0.0 if self.rare == "ideal" else -math.inf
        if self.rare == "ideal" and not st.P > 0.0:
            self.p_floor = math.inf  # a cold ideal gas cannot expand

    # --- shocks: full Rankine-Hugoniot ----------------------------------------------------
    def shock_rho(self, p: float) -> float:
        """``rho*`` on the Hugoniot: ``P(rho*, e_K + (p + p_K)(1/rho_K - 1/rho*)/2) = p``."""
        st, mat = self.st, self.mat
        half = 0.5 * (p + st.P)

        def g(rho: float) -> float:
            return mat.pressure(rho, st.e + half * (1.0 / st.rho - 1.0 / rho)) - p

        # the bracket stays inside the EOS's domain (Mie-Gruneisen: below eta = 1/S, where the
        # Hugoniot pressure has its pole), approaching its edge by halving the distance
        rho_lim = float(_eos.max_density(mat.kind, mat.par))
        lo, hi, step = st.rho, st.rho, 0.01
        for _ in range(200):
            hi = st.rho * (1.0 + step)
            if hi >= rho_lim:
                hi = lo + 0.5 * (rho_lim - lo)
            if g(hi) > 0.0:
                break
            lo = hi
            step *= 2.0
        else:
            raise ExactError(f"no Hugoniot density for P = {p:.6g} from {describe(st, (mat.name,))}")
        return brentq(g, lo, hi, xtol=1e-15 * st.rho, rtol=4 * _EPS, maxiter=200)

    # --- rarefactions ---------------------------------------------------------------------
    def rarefaction_rho_w(self, p: float) -> tuple[float, float]:
        """``(rho, w)`` at ``p < p_K`` on the isentrope; ``w = int_{p_K}^p dp'/(rho c)``."""
        st = self.st
        if p < self.p_floor:
            raise _Cavitation(p)
        if self.rare == "barotropic":
            rho = st.rho + (p - st.P) / (self.c * self.c)  # P linear in rho with slope c^2
            if not rho > 0.0:
                raise _Cavitation(p)
            return rho, self.c * math.log(rho / st.rho)
        if self.rare == "ideal":
            g = float(self.mat.par[0])
            ratio = p / st.P
            rho = st.rho * ratio ** (1.0 / g)
            return rho, 2.0 * self.c / (g - 1.0) * (ratio ** ((g - 1.0) / (2.0 * g)) - 1.0)
        return self._isentrope.at(p)

    def f(self, p: float) -> float:
        """Velocity function: ``u* = u_K + sign f(p)`` (Toro eq. 4.5 generalised)."""
        st = self.st
        if p > st.P:
            rho = self.shock_rho(p)
            return math.sqrt((p - st.P) * (1.0 / st.rho - 1.0 / rho))
        if p == st.P:
            return 0.0
        return self.rarefaction_rho_w(p)[1]

    def star(self, p: float, v_star: float, pscale: float) -> tuple[UniformState, Wave]:
        """The state behind the wave at ``p`` and the wave itself."""
        st, mat, s = self.st, self.mat, self.sign
        if abs(p - st.P) <= NONE_STRENGTH * pscale:
            return st, Wave("none", s, st, st, speed=st.v + s * self.c)
        if p > st.P:
            rho = self.shock_rho(p)
            tau = 1.0 / st.rho - 1.0 / rho
            m = math.sqrt((p - st.P) / tau)
            e = st.e + 0.5 * (p + st.P) * tau  # energy jump, docs/equations.md, exact solutions
            behind = UniformState(st.material, rho, v_star, p, e)
            return behind, Wave("shock", s, st, behind, speed=st.v + s * m / st.rho)
        # rarefaction
        if self.rare == "ode":
            try:
                ode = self._isentrope.final(p)
            except _Cavitation:
                raise ExactError(f"the isentrope from {describe(st, (mat.name,))} cavitates before P = {p:.6g}") from None
            rho_end, _ = ode.end
            behind = UniformState(st.material, rho_end, v_star, p, mat.energy(rho_end, p))
            return behind, Wave("rarefaction", s, st, behind, fan=_TableFan(mat, st, behind, s, ode))
        if p <= 0.0 and self.rare == "ideal":
            behind = UniformState(st.material, 0.0, v_star, 0.0, 0.0)  # vacuum front
            return behind, Wave("rarefaction", s, st, behind, fan=_IdealFan(mat, st, behind, s))
        rho, _w = self.rarefaction_rho_w(p)
        e = (mat.energy(rho, p) if self.rare == "ideal" else
             st.e + (st.P - self.c ** 2 * st.rho) * (1.0 / st.rho - 1.0 / rho) + self.c ** 2 * math.log(rho / st.rho))
        behind = UniformState(st.material, rho, v_star, p, e)
        cls = _IdealFan if self.rare == "ideal" else _BarotropicFan
        return behind, Wave("rarefaction", s, st, behind, fan=cls(mat, st, behind, s))


# ==========================================================================================
# The Riemann problem
# ==========================================================================================


def _wave_dict(w: Wave, names) -> dict[str, Any]:
    side = "left" if w.sign < 0 else "right"
    left, right = (w.behind, w.ahead) if w.sign > 0 else (w.ahead, w.behind)
    d: dict[str, Any] = {"kind": w.kind, "family": side,
                         "left": left.as_dict(names), "right": right.as_dict(names)}
    if w.kind == "rarefaction":
        d["speed"] = [w.head_speed, w.tail_speed]
        d["head_speed"], d["tail_speed"] = w.head_speed, w.tail_speed
    else:
        d["speed"] = float(w.speed)
    return d


class RiemannSolution:
    """The solved Riemann problem: star state, the two waves and a vectorised sampler.

    Attributes: ``P_star``, ``v_star``, ``rho_star_left``, ``rho_star_right``,
    ``e_star_left``, ``e_star_right``, ``left_wave``, ``right_wave`` (:class:`Wave`), ``left``,
    ``right``, ``star_left``, ``star_right`` (:class:`UniformState`), ``materials`` (names).
    """

    def __init__(self, mats: Sequence[MaterialEOS], left: UniformState, right: UniformState,
                 star_left: UniformState, star_right: UniformState, lw: Wave, rw: Wave, P_star: float,
                 v_star: float) -> None:
        self.mats = tuple(mats)
        self.materials = tuple(m.name for m in mats)
        self.left, self.right = left, right
        self.star_left, self.star_right = star_left, star_right
        self.left_wave, self.right_wave = lw, rw
        self.P_star, self.v_star = P_star, v_star
        self.rho_star_left, self.rho_star_right = star_left.rho, star_right.rho
        self.e_star_left, self.e_star_right = star_left.e, star_right.e

    @property
    def wave_kinds(self) -> tuple[str, str]:
        return (self.left_wave.kind, self.right_wave.kind)

    @property
    def waves(self) -> list[dict[str, Any]]:
        """Left wave, contact, right wave, as dicts (kind, family, speed(s), left/right states)."""
        contact = {"kind": "contact", "speed": self.v_star,
                   "left": self.star_left.as_dict(self.materials),
                   "right": self.star_right.as_dict(self.materials)}
        return [_wave_dict(self.left_wave, self.materials), contact, _wave_dict(self.right_wave, self.materials)]

    def sample(self, xi) -> dict[str, np.ndarray]:
        """``rho, v, P, e`` (float64) and ``material`` (int64) at ``xi = (x - x0)/t``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=np.float64))
        out = {k: np.empty(xi.shape) for k in ("rho", "v", "P", "e")}
        mat = np.empty(xi.shape, dtype=np.int64)

        def fill(mask, st: UniformState):
            out["rho"][mask], out["v"][mask], out["P"][mask], out["e"][mask] = st.rho, st.v, st.P, st.e
            mat[mask] = st.material

        def fill_fan(mask, w: Wave):
            if np.any(mask):
                r, u, p, e = w.fan.sample(xi[mask])
                out["rho"][mask], out["v"][mask], out["P"][mask], out["e"][mask] = r, u, p, e
                mat[mask] = w.ahead.material

        lw, rw = self.left_wave, self.right_wave
        left_of_contact = xi < self.v_star
        # left side
        a = xi < lw.head_speed
        fill(a & left_of_contact, self.left)
        if lw.fan is not None:
            f = (~a) & (xi < lw.tail_speed) & left_of_contact
            fill_fan(f, lw)
            fill((xi >= lw.tail_speed) & left_of_contact, self.star_left)
        else:
            fill((~a) & left_of_contact, self.star_left)
        # right side
        b = xi > rw.head_speed
        right = ~left_of_contact
        fill(b & right, self.right)
        if rw.fan is not None:
            f = (~b) & (xi > rw.tail_speed) & right
            fill_fan(f, rw)
            fill((xi <= rw.tail_speed) & right, self.star_right)
        else:
            fill((~b) & right, self.star_right)
        out["material"] = mat
        return out


def _state_from(spec, mat: MaterialEOS, index: int, ctx: str) -> UniformState:
    if isinstance(spec, UniformState):
        return UniformState(index, spec.rho, spec.v, spec.P, spec.e)
    if isinstance(spec, dict):
        return make_state(mat, index, spec["rho"], spec.get("v", spec.get("u", 0.0)), spec.get("P"), spec.get("e"), ctx)
    vals = tuple(spec)
    if len(vals) == 3:
        return make_state(mat, index, vals[0], vals[1], P=vals[2], ctx=ctx)
    if len(vals) == 4:
        return make_state(mat, index, vals[0], vals[1], P=vals[2], e=vals[3], ctx=ctx)
    raise ExactError(f"{ctx}: expected (rho, v, P) or (rho, v, P, e), got {spec!r}")


def _bracket(F, pressures, z_du: float, floor: float, pscale: float, where):
    """``(pa, F(pa), pb, F(pb))`` with ``F(pa) <= 0 <= F(pb)``, searched outwards from the two
    states' pressures in steps ``max(|p_L - p_R|, max(Z) |du|)`` doubling; ``floor`` is the
    lowest admissible pressure (0 for an ideal gas: vacuum). One-line :class:`ExactError` if
    none is found (vacuum, cavitation)."""
    pa, pb = min(pressures), max(pressures)
    step = max(pb - pa, z_du, 1e-300)
    try:
        fa = F(pa) if pa >= floor else math.inf
        if fa > 0.0:
            # expand downwards (rarefactions) until F < 0; a trial pressure past cavitation (or
            # vacuum) is bisected back towards the last admissible one
            p_good, p_bad, k = pa, None, 0
            for _ in range(400):
                trial = max(p_good - step * 2.0 ** k, floor) if p_bad is None else 0.5 * (p_good + p_bad)
                try:
                    ft = F(trial)
                except _Cavitation:
                    p_bad = trial
                    if abs(p_good - p_bad) <= 1e-13 * pscale:
                        raise
                    continue
                if ft <= 0.0:
                    pa, fa, pb = trial, ft, p_good
                    break
                if trial == floor:
                    raise _Cavitation(trial)
                p_good, k = trial, k + 1
            else:
                raise _Cavitation(p_good)
        fb = F(pb)
        k = 0
        while fb < 0.0:
            if k > 200:
                raise ExactError(f"no star pressure bracketed below {pb:.6g} (F = {fb:.6g}): {where()}")
            pa, fa = pb, fb
            pb = pb + step * 2.0 ** k
            fb = F(pb)
            k += 1
    except _Cavitation as cav:
        if floor == 0.0:
            raise ExactError(f"no star pressure bracketed: the states separate into vacuum (F(0) > 0): {where()}") from None
        raise ExactError(
            f"no star pressure bracketed: the isentrope cavitates (c^2 <= 0 or rho <= 0) near P = {float(cav.args[0]):.6g}: {where()}"
        ) from None
    return pa, fa, pb, fb


def solve_states(mats: Sequence[MaterialEOS], left: UniformState, right: UniformState, method: str = "auto") -> RiemannSolution:
    """Solve the Riemann problem between two :class:`UniformState` objects whose ``material`` fields
    index ``mats``."""
    mL, mR = mats[left.material], mats[right.material]
    names = tuple(m.name for m in mats)
    wl = WaveCurve(mL, left, -1, method)
    wr = WaveCurve(mR, right, +1, method)
    du = right.v - left.v
    zl, zr = left.rho * wl.c, right.rho * wr.c
    pscale = max(abs(left.P), abs(right.P), zl * abs(du), zr * abs(du), 1e-300)

    def where() -> str:
        return f"left {describe(left, names)}, right {describe(right, names)}"

    if left.P == right.P and left.v == right.v:
        # no pressure or velocity jump: only the contact
        lw = Wave("none", -1, left, left, speed=left.v - wl.c)
        rw = Wave("none", +1, right, right, speed=right.v + wr.c)
        return RiemannSolution(mats, left, right, left, right, lw, rw, left.P, left.v)

    def F(p: float) -> float:
        return wl.f(p) + wr.f(p) + du

    floor = max(wl.p_floor, wr.p_floor)
    pa, fa, pb, fb = _bracket(F, (left.P, right.P), max(zl, zr) * abs(du), floor, pscale, where)
    if fa == 0.0:
        P_star = pa
    elif fb == 0.0:
        P_star = pb
    else:
        try:
            P_star, info = brentq(F, pa, pb, xtol=1e-15 * pscale, rtol=4 * _EPS, maxiter=300, full_output=True)
        except (ValueError, RuntimeError) as err:
            raise ExactError(f"star pressure root failed ({err}): {where()}") from None
        if not info.converged:
            raise ExactError(f"star pressure root did not converge: {where()}")
    if P_star <= 0.0 and floor == 0.0:
        raise ExactError(f"the states separate into vacuum (p* = 0): {where()}")
    v_star = 0.5 * ((left.v - wl.f(P_star)) + (right.v + wr.f(P_star)))
    pscale = max(pscale, abs(P_star))
    star_l, lw = wl.star(P_star, v_star, pscale)
    star_r, rw = wr.star(P_star, v_star, pscale)
    if lw.kind == "none":
        star_l = UniformState(left.material, left.rho, v_star, left.P, left.e)
    if rw.kind == "none":
        star_r = UniformState(right.material, right.rho, v_star, right.P, right.e)
    return RiemannSolution(mats, left, right, star_l, star_r, lw, rw, P_star, v_star)


def riemann(left_state, right_state, left_material: Material, right_material: Material,
            method: str = "auto") -> RiemannSolution:
    """The exact solution of a two-material Riemann problem.

    ``left_state`` / ``right_state``: ``(rho, v, P)``, ``(rho, v, P, e)``, a dict with keys
    ``rho, v`` and ``P`` and/or ``e``, or a :class:`UniformState`. ``left_material`` /
    ``right_material``: :class:`pipeline.config.Material`. ``method='generic'`` forces the ODE
    isentrope for the EOS whose ``P`` depends on ``e`` (to cross-check the ideal-gas closed
    forms; barotropic keeps its exact closed form). Material indices in the result
    are 0 (left) and 1 (right). Raises :class:`ExactError` when no solution is bracketed.
    """
    mats = (MaterialEOS(left_material), MaterialEOS(right_material))
    left = _state_from(left_state, mats[0], 0, "left state")
    right = _state_from(right_state, mats[1], 1, "right state")
    return solve_states(mats, left, right, method)


#: pressure outside a free end (docs/equations.md, exact solutions: free ends)
P_OUTSIDE = 0.0


def free_end(mat: MaterialEOS, st: UniformState, sign: int, p_out: float, method: str = "auto") -> tuple[UniformState, Wave]:
    """The wave a free end emits into the material: ``sign = +1`` for the left end (the wave
    faces right, into the material on the right), ``-1`` for the right end. The state behind
    the wave has ``P = p_out`` (:data:`P_OUTSIDE` for the cases); its velocity is the end's."""
    wc = WaveCurve(mat, st, sign, method)
    pscale = max(abs(st.P), 1e-300)
    if abs(st.P - p_out) <= NONE_STRENGTH * max(pscale, abs(p_out)):
        return st, Wave("none", sign, st, st, speed=st.v + sign * wc.c)
    try:
        f = wc.f(p_out)
    except _Cavitation:
        raise ExactError(f"free end: the isentrope from {describe(st, (mat.name,))} cavitates before P = {p_out:g}") from None
    # the material is the side K of a Riemann problem with the outside: u* = u_K + sign f(p_out)
    v_star = st.v + sign * f
    return wc.star(p_out, v_star, max(pscale, abs(p_out)))
