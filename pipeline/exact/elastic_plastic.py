"""The exact 1D elastic-plastic piston and the symmetric flyer-plate impact (docs/exact.md,
elastic-plastic; docs/equations.md, strength).

A piston moves at constant speed ``u_p`` into a solid at rest (density ``rho0``, energy
``e0``, pressure ``P0 = P(rho0, e0)``, no deviatoric stress) in uniaxial strain. The solid has
an EOS ``P(rho, e)`` of the project, shear modulus ``G`` and an elastic-perfectly plastic von
Mises yield stress ``Y``. With ``Sigma = P - S`` (``S = S_xx``, the compressive normal stress
``-sigma_xx``), every discontinuity moving at ``D`` into a state 1 obeys (Rankine-Hugoniot)

- mass      ``rho1 (D - u1) = rho2 (D - u2)``
- momentum  ``Sigma2 - Sigma1 = rho1 (D - u1)(u2 - u1)``
- energy    ``e2 - e1 = (Sigma1 + Sigma2)/2 (1/rho1 - 1/rho2)``.

The deviatoric stress follows the elastic law along the compression up to yield,
``|S| = 2Y/3`` (von Mises in uniaxial strain), at the yield density

- ``hypo`` (Hooke in rate form, the SPH solver's law): ``dS = -(4/3) G drho/rho``, so
  ``S = -(4/3) G ln(rho/rho0)`` and ``rho_y = rho0 exp(Y/(2G))``;
- ``linear`` (infinitesimal strain ``1 - rho0/rho``): ``S = -(4/3) G (1 - rho0/rho)``,
  ``rho_y = rho0/(1 - Y/(2G))``.

A piston below the yield velocity ``u_y`` drives one elastic wave to ``u_p`` (state with
``S(rho)`` of the law); above it, the elastic precursor to the yield state ``(rho_y, u_y)``
travels at ``D_e`` (the mass and momentum jumps with ``rho_y`` known, the energy jump closing
``P``), followed by the plastic shock at ``D_p < D_e`` to ``u_p``, behind which ``S = -2Y/3``
(perfect plasticity) and the equivalent plastic strain is ``(2/3) ln(rho2/rho_y)`` (the
deviatoric part of the compression beyond yield, hypo). In the weak limit ``D_e`` is the
longitudinal sound speed ``sqrt(c0^2 + 4G/(3 rho0))``.

The symmetric impact of two plates of the same solid at closing speed ``V`` is, in each
plate's rest frame, this piston with ``u_p = V/2`` (the contact plane stays at rest in the
centre-of-mass frame), until the elastic precursor reaches a plate's free end
(``valid_until``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..config import Material
from .material import ExactError, MaterialEOS

ELASTIC_LAWS = ("hypo", "linear")


@dataclass(frozen=True)
class SolidState:
    """A uniform state of the solid: ``rho, u, P, e``, the deviatoric stress ``S = S_xx`` and
    the equivalent plastic strain ``eps_p``; ``sigma = -P + S`` is the normal stress."""

    rho: float
    u: float
    P: float
    e: float
    S: float
    eps_p: float = 0.0

    @property
    def sigma(self) -> float:
        return -self.P + self.S


def deviator(law: str, G: float, rho0: float, rho: float) -> float:
    """``S_xx`` of the elastic law at density ``rho`` (uniaxial strain, from ``S = 0`` at ``rho0``)."""
    if law == "hypo":
        return -4.0 / 3.0 * G * math.log(rho / rho0)
    return -4.0 / 3.0 * G * (1.0 - rho0 / rho)


def yield_density(law: str, G: float, Y: float, rho0: float) -> float:
    """The density at which ``|S| = 2Y/3`` in uniaxial compression."""
    if law == "hypo":
        return rho0 * math.exp(Y / (2.0 * G))
    if not Y < 2.0 * G:
        raise ExactError(f"linear elastic law: the yield strain Y/(2G) = {Y / (2 * G):g} must be below 1")
    return rho0 / (1.0 - Y / (2.0 * G))


def _rho_max(eos: MaterialEOS, rho1: float) -> float:
    """An upper density for the root brackets. Mie-Gruneisen: below the limit ``eta < 1/S``
    and where ``dP/drho`` along ``e = e_H`` keeps its sign (``Gamma0 eta/2 < 1``:
    ``eta < 1/Gamma0`` leaves half of ``P_H``), so the EOS pressure grows to the bound; an EOS
    object other than :class:`MaterialEOS` may say its own ``rho_max``."""
    if hasattr(eos, "rho_max"):
        return eos.rho_max
    if eos.eos == "mie-gruneisen":
        s, r0, g0 = (eos.material.param(k) for k in ("S", "rho0", "Gamma0"))
        eta = 0.999 * min(1.0 / s, 1.0 / g0, 0.999)
        return r0 / (1.0 - eta)
    return 20.0 * rho1


def shock_to_velocity(eos: MaterialEOS, s1: SolidState, u2: float, S_of_rho) -> SolidState:
    """The state behind a right-moving compressive jump from ``s1`` to velocity ``u2 > s1.u``;
    ``S_of_rho(rho2)`` the deviatoric stress behind it. Unknown ``rho2``: the mass and momentum
    jumps give ``Sigma2`` on the Rayleigh line, the energy jump ``e2``, and the EOS closes."""
    du = u2 - s1.u
    sig1 = s1.P - s1.S

    def behind(rho2):
        dvol = 1.0 / s1.rho - 1.0 / rho2
        j = du / dvol
        sig2 = sig1 + j * du
        e2 = s1.e + 0.5 * (sig1 + sig2) * dvol
        return sig2, e2

    def residual(rho2):
        sig2, e2 = behind(rho2)
        return sig2 + S_of_rho(rho2) - eos.pressure(rho2, e2)

    # the Rayleigh line is steep near rho1 (residual > 0), the EOS steep near its limit (< 0)
    lo, hi = s1.rho * (1.0 + 1e-12), _rho_max(eos, s1.rho)
    try:
        rho2 = brentq(residual, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=500)
    except ValueError as err:
        raise ExactError(f"elastic-plastic jump to u = {u2:g} not bracketed in rho ({lo:g}, {hi:g})") from err
    sig2, e2 = behind(rho2)
    S2 = S_of_rho(rho2)
    return SolidState(rho2, u2, sig2 + S2, e2, S2)


def shock_speed(s1: SolidState, s2: SolidState) -> float:
    """``D`` from the mass jump: ``rho1 (D - u1) = rho2 (D - u2)``."""
    return (s2.rho * s2.u - s1.rho * s1.u) / (s2.rho - s1.rho)


def shock_to_density(eos: MaterialEOS, s1: SolidState, rho2: float, S2: float) -> SolidState:
    """The state behind a jump from ``s1`` (at rest relative to nothing in particular) to the
    density ``rho2`` with deviatoric stress ``S2``: unknown the mass flux ``j``."""
    sig1 = s1.P - s1.S
    dvol = 1.0 / s1.rho - 1.0 / rho2

    def residual(j2):
        sig2 = sig1 + j2 * dvol
        e2 = s1.e + 0.5 * (sig1 + sig2) * dvol
        return sig2 + S2 - eos.pressure(rho2, e2)

    hi = 1.0
    while residual(hi) <= 0.0:
        hi *= 4.0
        if hi > 1e30:
            raise ExactError(f"elastic jump to the yield density {rho2:g} not bracketed")
    j2 = brentq(residual, 0.0, hi, xtol=1e-300, rtol=1e-15, maxiter=500)
    sig2 = sig1 + j2 * dvol
    e2 = s1.e + 0.5 * (sig1 + sig2) * dvol
    u2 = s1.u + math.sqrt(j2) * dvol
    return SolidState(rho2, u2, sig2 + S2, e2, S2)


class ElasticPlasticPiston:
    """The piston problem's two (or one) waves: ``yield_state``, ``plateau`` (behind the last
    wave, at ``u_p``), ``D_e`` (elastic precursor), ``D_p`` (plastic shock, ``None`` when the
    piston is below the yield velocity); positions in the frame of the solid at rest, the
    piston face starting at ``x = 0`` and the solid filling ``x > 0``."""

    def __init__(self, material, G: float, Y: float, u_p: float, law: str = "hypo",
                 rho0: float | None = None, e0: float = 0.0) -> None:
        """``material``: a :class:`~pipeline.config.Material`, or any object with
        ``pressure(rho, e)`` (and ``rho_max``) standing for its EOS, with ``rho0`` given."""
        if law not in ELASTIC_LAWS:
            raise ExactError(f"elastic law: got {law!r}; allowed: {', '.join(ELASTIC_LAWS)}")
        if not (G > 0.0 and Y > 0.0 and u_p > 0.0):
            raise ExactError(f"elastic-plastic piston needs G, Y, u_p > 0; got {G:g}, {Y:g}, {u_p:g}")
        self.eos = MaterialEOS(material) if isinstance(material, Material) else material
        if rho0 is None:
            rho0 = material.param("rho0")
        self.G, self.Y, self.u_p, self.law = float(G), float(Y), float(u_p), law
        self.initial = SolidState(float(rho0), 0.0, self.eos.pressure(rho0, e0), float(e0), 0.0)
        r0 = self.initial.rho
        self.rho_y = yield_density(law, G, Y, r0)
        self.yield_state = shock_to_density(self.eos, self.initial, self.rho_y, -2.0 * Y / 3.0)
        s_el = lambda rho: deviator(law, self.G, r0, rho)  # noqa: E731
        if u_p <= self.yield_state.u:
            self.plateau = shock_to_velocity(self.eos, self.initial, u_p, s_el)
            self.D_e = shock_speed(self.initial, self.plateau)
            self.D_p = None
            self.states = (self.plateau, self.initial)
        else:
            self.D_e = shock_speed(self.initial, self.yield_state)
            plastic = shock_to_velocity(self.eos, self.yield_state, u_p, lambda rho: -2.0 * Y / 3.0)
            eps_p = 2.0 / 3.0 * math.log(plastic.rho / self.rho_y)
            self.plateau = SolidState(plastic.rho, plastic.u, plastic.P, plastic.e, plastic.S, eps_p)
            self.D_p = shock_speed(self.yield_state, self.plateau)
            if not self.D_p < self.D_e:
                raise ExactError(f"plastic shock ({self.D_p:g}) overtakes the elastic precursor "
                                 f"({self.D_e:g}): an overdriven single shock, not solved here")
            self.states = (self.plateau, self.yield_state, self.initial)

    @property
    def fronts(self) -> tuple[float, ...]:
        """Wave speeds from the piston outwards (``D_p`` first when there is one)."""
        return (self.D_e,) if self.D_p is None else (self.D_p, self.D_e)

    def sample(self, xi) -> dict[str, np.ndarray]:
        """The fields at ``xi = x/t`` (material frame; ``xi < u_p`` is the piston, given the
        plateau state): ``rho, v, P, e, sxx, sigma_xx, eps_p``."""
        xi = np.asarray(xi, dtype=np.float64)
        zone = np.searchsorted(np.asarray(self.fronts), xi, side="right")
        out = {}
        for key, attr in (("rho", "rho"), ("v", "u"), ("P", "P"), ("e", "e"), ("sxx", "S"),
                          ("eps_p", "eps_p")):
            out[key] = np.array([getattr(s, attr) for s in self.states])[zone]
        out["sigma_xx"] = out["sxx"] - out["P"]
        return out


class SymmetricImpact:
    """Two plates of one solid closing at ``V`` (left plate ``[x0, xc]`` at ``v_c + V/2``,
    right ``[xc, x1]`` at ``v_c - V/2``): the piston solution with ``u_p = V/2`` mirrored about
    the contact plane, which moves at ``v_c``; valid until the precursor reaches a free end."""

    def __init__(self, material, G: float, Y: float, V: float, x0: float, xc: float,
                 x1: float, law: str = "hypo", rho0: float | None = None, e0: float = 0.0,
                 v_c: float = 0.0) -> None:
        self.piston = ElasticPlasticPiston(material, G, Y, 0.5 * V, law, rho0, e0)
        self.V, self.x0, self.xc, self.x1, self.v_c = float(V), float(x0), float(xc), float(x1), float(v_c)
        # the precursor's speed relative to the contact is D_e - V/2 (the solid ahead moves at
        # -V/2 relative to it)
        c_rel = self.piston.D_e - 0.5 * self.V
        self.valid_until = min(xc - x0, x1 - xc) / c_rel

    def contact(self, t: float) -> float:
        return self.xc + self.v_c * t

    def wave_positions(self, t: float) -> tuple[float, ...]:
        """Right plate's fronts in the lab at ``t`` (plastic first); the left plate's mirror
        them about :meth:`contact`."""
        return tuple(self.contact(t) + (d - 0.5 * self.V) * t for d in self.piston.fronts)

    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """The lab-frame fields at ``x`` and ``0 < t <= valid_until`` (inside the plates)."""
        x = np.asarray(x, dtype=np.float64)
        half = 0.5 * self.V
        dist = np.abs(x - self.contact(t))
        # in the right plate's rest frame the contact moves at +V/2: x' = dist + V/2 t
        out = self.piston.sample(dist / t + half)
        side = np.where(x >= self.contact(t), 1.0, -1.0)
        # right plate: v_lab = v_c + u - V/2; left plate mirrored
        out["v"] = self.v_c + side * (out["v"] - half)
        return out


# ==========================================================================================
# A case's exact solution (the interface of pipeline.exact.ExactSolution)
# ==========================================================================================


def has_strength(case) -> bool:
    return any(getattr(m, "has_strength", False) for m in case.materials)


def impact_of(case) -> SymmetricImpact:
    """The :class:`SymmetricImpact` a case describes: two regions of one von Mises material at
    the same density and energy, the left one faster; else :class:`ExactError` saying what
    the exact solver covers."""
    what = ("the elastic-plastic exact solution covers two plates of one von-mises material at "
            "one density and energy closing on each other")
    regs = case.regions
    if len(regs) != 2 or regs[0].material != regs[1].material:
        raise ExactError(f"case {case.name!r}: {what}; this case has {len(regs)} regions of "
                         f"{', '.join(sorted({r.material for r in regs}))}")
    mat = case.material(regs[0].material)
    if mat.strength_model != "von-mises":
        raise ExactError(f"case {case.name!r}: {what}; material {mat.name!r} is {mat.strength_model}")
    eos = MaterialEOS(mat)
    e = []
    for r in regs:
        e.append(float(r.e) if r.e is not None else (eos.energy(r.rho, r.P) if r.P is not None else 0.0))
    if not (math.isclose(regs[0].rho, regs[1].rho, rel_tol=1e-12)
            and math.isclose(e[0], e[1], rel_tol=1e-12, abs_tol=1e-300)):
        raise ExactError(f"case {case.name!r}: {what}; the regions' densities or energies differ")
    V = regs[0].v - regs[1].v
    if not V > 0.0:
        raise ExactError(f"case {case.name!r}: {what}; the plates do not close (v_left - v_right = {V:g})")
    return SymmetricImpact(mat, mat.strength_param("G"), mat.strength_param("Y0"), V, regs[0].x0,
                           regs[0].x1, regs[1].x1, "hypo", regs[0].rho, e[0],
                           0.5 * (regs[0].v + regs[1].v))


class StrengthSolution:
    """The exact solution of a strength case at ``t`` (:func:`impact_of`), with the interface
    of :class:`pipeline.exact.ExactSolution`: ``sample`` also gives ``sxx, sigma_xx, eps_p,
    yield_ratio``; ``plateaus`` the intervals of uniform state the strength scores use."""

    def __init__(self, case, t: float) -> None:
        self.case, self.t = case, float(t)
        self.impact = impact_of(case)
        if self.t > self.impact.valid_until * (1.0 + 1e-12):
            raise ExactError(f"t = {t:g} is beyond valid_until = {self.impact.valid_until:.9g} of case "
                             f"{case.name!r}: the elastic precursor has reached a free end")
        self.names = tuple(m.name for m in case.materials)
        self.material_index = case.material_index(case.regions[0].material)

    @property
    def valid_until(self) -> float:
        return self.impact.valid_until

    @property
    def events(self) -> list:
        return []

    @property
    def domain(self) -> tuple[float, float]:
        r = self.case.regions
        return (r[0].x0 + r[0].v * self.t, r[-1].x1 + r[-1].v * self.t)

    def interface_position(self, x0: float) -> float:
        """The contact plane (for ``x0`` the initial contact), else the material line by the
        plate's uniform motion ahead of the precursor (not tracked through the waves)."""
        if math.isclose(x0, self.impact.xc, rel_tol=0.0, abs_tol=1e-12):
            return self.impact.contact(self.t)
        raise ExactError("only the contact plane is tracked by the elastic-plastic solution")

    def fronts(self) -> dict[str, tuple[float, float]]:
        """Lab positions of the fronts at ``t``: ``plastic`` and ``elastic`` as (left, right)."""
        t, c = self.t, self.impact.contact(self.t)
        pos = self.impact.wave_positions(t)
        names = ("elastic",) if len(pos) == 1 else ("plastic", "elastic")
        return {n: (2.0 * c - p, p) for n, p in zip(names, pos)}

    def plateaus(self) -> dict[str, list[tuple[float, float]]]:
        """The intervals of each uniform state at ``t``: ``plastic`` (behind the plastic shocks,
        around the contact; absent when the impact stays elastic) and ``yield`` (between the
        plastic and elastic fronts, on both sides)."""
        f = self.fronts()
        c = self.impact.contact(self.t)
        if "plastic" not in f:
            return {"elastic": [(f["elastic"][0], f["elastic"][1])]}
        (pl, pr), (el, er) = f["plastic"], f["elastic"]
        return {"plastic": [(pl, pr)], "yield": [(el, pl), (pr, er)]}

    def sample(self, x) -> dict[str, np.ndarray]:
        x = np.asarray(x, dtype=np.float64)
        out = self.impact.sample(x, max(self.t, 1e-300))
        a, b = self.domain
        inside = (x >= a) & (x <= b)
        for k in out:
            out[k] = np.where(inside, out[k], np.nan)
        Y = self.impact.piston.Y
        out["yield_ratio"] = 1.5 * np.abs(out["sxx"]) / Y
        out["material"] = np.where(inside, self.material_index, -1).astype(np.int64)
        return out

    @property
    def waves(self) -> list[dict]:
        out = []
        for name, (l, r) in self.fronts().items():
            for side, pos in (("left", l), ("right", r)):
                out.append({"kind": f"{name} shock", "family": side, "position": float(pos)})
        out.append({"kind": "contact", "position": float(self.impact.contact(self.t))})
        return sorted(out, key=lambda w: w["position"])

    def to_dataset(self, points: int = 5601):
        """The Exact dataset with the strength fields (docs/datasets.md)."""
        import json

        import xarray as xr

        from ..variables import annotate

        if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
            raise ExactError(f"points: got {points!r}; allowed: an integer >= 2")
        x = np.linspace(*self.domain, int(points))
        q = self.sample(x)
        keys = ("rho", "v", "P", "e", "sxx", "sigma_xx", "eps_p", "yield_ratio", "material")
        ds = xr.Dataset({k: ("x", q[k]) for k in keys}, coords={"x": ("x", x)})
        ds.attrs.update({
            "case": self.case.name, "t": self.t, "waves": json.dumps(self.waves), "events": "[]",
            "valid_until": self.valid_until, "domain": list(self.domain),
            "materials": json.dumps(list(self.names)),
            "case_def": json.dumps(self.case.to_dict(), sort_keys=True),
            "description": "exact solution: elastic-plastic symmetric impact (docs/exact.md)",
            "title": f"Exact dataset: the exact solution of case {self.case.name} at t = {self.t:g}",
            "units": self.case.units,
        })
        return annotate(ds, self.case.units)
