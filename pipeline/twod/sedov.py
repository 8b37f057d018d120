"""The Sedov-Taylor similarity solution from its ODEs (docs/equations.md, the Sedov blast).

A point energy ``E`` released at ``t = 0`` in an ideal gas (``gamma``) at rest with density
``rho0`` and no pressure drives a strong shock at ``R(t) = (E t^2 / (alpha rho0))^(1/(j+2))``
(``j`` = 2 cylindrical, 3 spherical; per unit length for ``j = 2``). Behind it the flow is
self-similar in ``xi = r / R``:

    u = Rdot f(xi),   rho = rho0 g(xi),   P = rho0 Rdot^2 h(xi),   Rdot = delta R / t,

``delta = 2 / (j + 2)``. Put into the Euler equations (mass, momentum and the entropy
equation ``D(P rho^-gamma)/Dt = 0``) with ``lam = (delta - 1) / delta = -j/2`` they become three
ODEs, linear in the derivatives:

    g f' + (f - xi) g'                       = -(j - 1) f g / xi
    (f - xi) f'            + h' / g          = -lam f
    -gamma h (f - xi) g' / g + (f - xi) h'   = -2 lam h

started at the shock (``xi = 1``) from the strong-shock Rankine-Hugoniot states
``f = 2/(gamma+1)``, ``g = (gamma+1)/(gamma-1)``, ``h = 2/(gamma+1)``, and integrated inwards in
``s = ln xi`` (so the centre, where ``f ~ xi / gamma`` and ``g -> 0`` as a power of ``xi``, is
approached in equal steps) with ``ln g`` as the unknown (``g`` falls by many decades) to
``xi_min`` (:data:`XI_MIN`). The energy behind the shock,

    E = alpha rho0 R^(j+2) / t^2,   alpha = delta^2 sigma_j int_0^1 (g f^2 / 2 + h / (gamma-1)) xi^(j-1) dxi

(``sigma_2 = 2 pi``, ``sigma_3 = 4 pi``), is integrated as a fourth ODE alongside; the part
below ``xi_min`` (``h`` is finite there) is below ``1e-16`` of it. The tolerances
(``rtol = 1e-12``) put ``alpha`` and the profiles within ``1e-10`` relative; tests/test_sedov.py
checks ``alpha`` against Kamm and Timmes' published values (LA-UR-07-2849: cylindrical
``gamma = 1.4``: ``0.984041``), their Table 2 of the cylindrical similarity functions, the mass
behind the shock (``rho0 sigma_j R^j / j``) and the energy of the sampled profile to 1e-8.

This is the standard (``omega = 0``, not singular, not vacuum) case of Kamm and Timmes, which
covers every ``gamma > 1`` for ``j = 2, 3`` in a uniform medium.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

#: the inner end of the integration in xi (the profile is continued as its asymptote below it)
XI_MIN = 1e-8
#: ODE tolerances (relative, absolute): alpha and the profiles to ~1e-10 (module docstring)
RTOL, ATOL = 1e-12, 1e-14
#: the surface of the unit sphere in j dimensions (per unit length for j = 2)
SIGMA = {2: 2.0 * math.pi, 3: 4.0 * math.pi}


def _rhs(s: float, y: np.ndarray, gamma: float, j: int) -> np.ndarray:
    """``d(f, ln g, h, I)/ds`` with ``s = ln xi`` (module docstring)."""
    xi = math.exp(s)
    f, lng, h = y[0], y[1], y[2]
    g = math.exp(lng)
    lam = -0.5 * j
    w = f - xi
    # the 3x3 system A (f', g'/g, h') = b in xi, with g' written as g * (ln g)'
    # row1: g f' + w g (lng)'                 = -(j-1) f g / xi   -> divide by g
    # row2: w f' + (1/g) h'                   = -lam f
    # row3: -gamma h w (lng)' + w h'          = -2 lam h
    b1 = -(j - 1) * f / xi
    b2 = -lam * f
    b3 = -2.0 * lam * h
    # from row3: h' = (b3 + gamma h w L) / w, L = (ln g)'; from row1: f' = b1 - w L
    # row2: w (b1 - w L) + (b3 + gamma h w L) / (w g) = b2
    #  -> L (gamma h / g - w^2) = b2 - w b1 - b3 / (w g)
    det = gamma * h / g - w * w
    L = (b2 - w * b1 - b3 / (w * g)) / det
    fp = b1 - w * L
    hp = (b3 + gamma * h * w * L) / w
    dI = (0.5 * g * f * f + h / (gamma - 1.0)) * xi ** (j - 1)
    return np.array([fp * xi, L * xi, hp * xi, dI * xi])


@dataclass(frozen=True)
class SedovProfile:
    """The similarity functions of one ``(gamma, j)``: ``alpha`` and ``f, g, h`` of ``xi``."""

    gamma: float
    j: int
    alpha: float
    xi: np.ndarray        # increasing, XI_MIN .. 1 (the solver's steps)
    _sol: object          # the dense output in s = ln xi

    def functions(self, xi) -> dict[str, np.ndarray]:
        """``f, g, h`` at ``0 <= xi <= 1`` (below :data:`XI_MIN`: ``f`` linear, ``g`` on its
        power law, ``h`` constant, the centre's asymptotes)."""
        xi = np.atleast_1d(np.asarray(xi, dtype=np.float64))
        s = np.log(np.clip(xi, XI_MIN, 1.0))
        y = self._sol(s)
        f, lng, h = y[0], y[1], y[2]
        small = xi < XI_MIN
        if np.any(small):
            y0 = self._sol(math.log(XI_MIN))
            k = _rhs(math.log(XI_MIN), y0, self.gamma, self.j)[1]  # d ln g / d ln xi at xi_min
            ratio = np.where(xi > 0.0, xi / XI_MIN, 0.0)
            f = np.where(small, y0[0] * ratio, f)
            with np.errstate(divide="ignore"):
                lng = np.where(small, y0[1] + k * np.log(np.where(ratio > 0.0, ratio, 1.0)), lng)
            g = np.where(small & (ratio == 0.0), 0.0, np.exp(lng))
            h = np.where(small, y0[2], h)
            return {"f": f, "g": g, "h": h}
        return {"f": f, "g": np.exp(lng), "h": h}


@functools.lru_cache(maxsize=16)
def profile(gamma: float, j: int = 2) -> SedovProfile:
    """The similarity solution of ``(gamma, j)`` (module docstring); ``j`` 2 or 3."""
    if j not in SIGMA:
        raise ValueError(f"j: got {j!r}; allowed: 2 (cylindrical), 3 (spherical)")
    if not (math.isfinite(gamma) and gamma > 1.0):
        raise ValueError(f"gamma: got {gamma!r}; allowed: a number > 1")
    gp, gm = gamma + 1.0, gamma - 1.0
    y0 = np.array([2.0 / gp, math.log(gp / gm), 2.0 / gp, 0.0])
    sol = solve_ivp(_rhs, (0.0, math.log(XI_MIN)), y0, method="DOP853", rtol=RTOL, atol=ATOL,
                    dense_output=True, args=(gamma, j))
    if not sol.success:  # pragma: no cover - the standard case integrates for every gamma > 1
        raise ValueError(f"Sedov ODEs (gamma {gamma:g}, j {j}): {sol.message}")
    delta = 2.0 / (j + 2.0)
    # I integrated from s = 0 downwards is minus the integral over (xi_min, 1)
    integral = -sol.y[3, -1]
    alpha = delta * delta * SIGMA[j] * integral
    return SedovProfile(gamma=float(gamma), j=int(j), alpha=float(alpha), xi=np.exp(sol.t[::-1]),
                        _sol=sol.sol)


@dataclass(frozen=True)
class SedovBlast:
    """The blast of energy ``E`` in gas of density ``rho0`` at time ``t``: physical profiles."""

    gamma: float
    rho0: float
    energy: float
    t: float
    j: int = 2

    @property
    def alpha(self) -> float:
        return profile(self.gamma, self.j).alpha

    @property
    def shock_radius(self) -> float:
        """``R = (E t^2 / (alpha rho0))^(1/(j+2))`` (0 at ``t = 0``)."""
        return (self.energy * self.t ** 2 / (self.alpha * self.rho0)) ** (1.0 / (self.j + 2.0))

    @property
    def shock_speed(self) -> float:
        return 2.0 / (self.j + 2.0) * self.shock_radius / self.t if self.t > 0 else math.inf

    def post_shock(self) -> dict[str, float]:
        """Strong-shock Rankine-Hugoniot states just behind the shock."""
        g, U = self.gamma, self.shock_speed
        return {"rho": self.rho0 * (g + 1.0) / (g - 1.0), "v": 2.0 * U / (g + 1.0),
                "P": 2.0 * self.rho0 * U * U / (g + 1.0)}

    def sample(self, r, p_ambient: float = 0.0) -> dict[str, np.ndarray]:
        """``rho, vr, P, e`` at radii ``r >= 0``; outside the shock the gas at rest at
        ``rho0`` and ``p_ambient`` (the similarity solution has no ambient pressure)."""
        r = np.atleast_1d(np.asarray(r, dtype=np.float64))
        R, U = self.shock_radius, self.shock_speed
        inside = r < R
        fn = profile(self.gamma, self.j).functions(np.where(inside, r / R if R > 0 else 0.0, 1.0))
        rho = np.where(inside, self.rho0 * fn["g"], self.rho0)
        vr = np.where(inside, U * fn["f"], 0.0)
        P = np.where(inside, self.rho0 * U * U * fn["h"], p_ambient)
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.where(rho > 0.0, P / ((self.gamma - 1.0) * rho), np.inf)
        return {"rho": rho, "vr": vr, "P": P, "e": e}
