"""The exact solution of a case at one time: sampling, geometry, waves, the Exact dataset.

:func:`solve_case` builds an :class:`ExactSolution` from the case's wave tracking
(:mod:`.tracking`), cached per case definition and time.
"""

from __future__ import annotations

import functools
import json
import math
from typing import Any

import numpy as np

from ..config import EXACT_POINTS, Case
from .material import ExactError
from .tracking import Tracker, Zone, _cached_tracker, tracker




class ExactSolution:
    """The exact solution of ``case`` at time ``t`` (see the package docstring)."""

    def __init__(self, case: Case, t: float, tracker: Tracker) -> None:
        self.case = case
        self.t = float(t)
        self._tracker = tracker
        s = tracker.structure_at(self.t)
        self._structure = s
        xs = np.array([f.position(self.t) for f in s.fronts], dtype=np.float64)
        self._x = np.maximum.accumulate(xs)  # guard against round-off reordering at events
        self.names = tracker.names

    # --- geometry -----------------------------------------------------------------------------
    @property
    def domain(self) -> tuple[float, float]:
        return float(self._x[0]), float(self._x[-1])

    @property
    def valid_until(self) -> float:
        return self._tracker.valid_until()

    @property
    def events(self) -> list[dict[str, Any]]:
        """Every event up to ``t`` (and the unsolved one, if it happens at ``t``)."""
        tol = 1e-12 * max(1.0, self.t)
        return [dict(e) for e in self._tracker.events if e["time"] <= self.t + tol]

    def interface_position(self, x0: float) -> float:
        """Position at ``t`` of the material line that started at ``x0``: tracked for the
        initial interfaces and ends; otherwise by its Lagrangian mass coordinate."""
        for f, x in zip(self._structure.fronts, self._x):
            if any(math.isclose(o, x0, rel_tol=0.0, abs_tol=1e-12 * self._tracker.length) for o in f.origins):
                return float(x)
        return self._mass_line(float(x0))

    def _mass_line(self, x0: float) -> float:
        xl0, xr0 = self.case.domain
        if not xl0 <= x0 <= xr0:
            raise ExactError(f"interface_position: x0 = {x0:g} is outside the initial domain [{xl0:g}, {xr0:g}]")
        target = 0.0
        for r in self.case.regions:
            a, b = r.x0, min(r.x1, x0)
            if b > a:
                target += r.rho * (b - a)
        cum = 0.0
        for i, reg in enumerate(self._structure.regions):
            a, b = self._x[i], self._x[i + 1]
            m = self._region_mass(reg, a, b)
            if cum + m >= target and m > 0.0:
                from scipy.optimize import brentq

                return float(brentq(lambda y: cum + self._region_mass(reg, a, y) - target, a, b,
                                    xtol=1e-14 * self._tracker.length))
            cum += m
        return self.domain[1]

    def _region_mass(self, reg: Zone, a: float, b: float) -> float:
        if b <= a:
            return 0.0
        if reg.fan is None:
            return reg.state.rho * (b - a)
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        xg = np.polynomial.legendre.leggauss(64)
        pts = mid + half * xg[0]
        rho = reg.fan.fan.sample(reg.fan.xi(pts, self.t))[0]
        return float(np.sum(rho * xg[1]) * half)

    # --- sampling -----------------------------------------------------------------------------
    def sample(self, x) -> dict[str, np.ndarray]:
        """``rho, v, P, e`` (float64, NaN outside the material) and ``material`` (int64, -1
        outside) at positions ``x``."""
        x = np.asarray(x, dtype=np.float64)
        shape = x.shape
        xf = x.ravel()
        out = {k: np.full(xf.shape, np.nan) for k in ("rho", "v", "P", "e")}
        mat = np.full(xf.shape, -1, dtype=np.int64)
        xs = self._x
        regions = self._structure.regions
        inside = (xf >= xs[0]) & (xf <= xs[-1])
        idx = np.searchsorted(xs, xf, side="right") - 1
        # at the right end, the last region of positive width (not a zero-width fan at t = tc)
        at_end = xf == xs[-1]
        idx[at_end] = np.searchsorted(xs, xf[at_end], side="left") - 1
        idx = np.clip(idx, 0, len(regions) - 1)
        for i in np.unique(idx[inside]):
            m = inside & (idx == i)
            reg = regions[i]
            if reg.fan is None:
                st = reg.state
                out["rho"][m], out["v"][m], out["P"][m], out["e"][m] = st.rho, st.v, st.P, st.e
            else:
                rho, u, p, e = reg.fan.fan.sample(reg.fan.xi(xf[m], self.t))
                out["rho"][m], out["v"][m], out["P"][m], out["e"][m] = rho, u, p, e
            mat[m] = reg.material
        res = {k: v.reshape(shape) for k, v in out.items()}
        res["material"] = mat.reshape(shape)
        return res

    # --- waves --------------------------------------------------------------------------------
    @property
    def waves(self) -> list[dict[str, Any]]:
        """Waves at ``t``, left to right: kind ``shock`` / ``rarefaction`` / ``contact``,
        ``position`` (``[head, tail]`` for fans), ``speed`` (``[head, tail]``), states
        ``left`` / ``right`` (``None`` for vacuum). Material lines are contacts with
        ``passive = True``; ``origin`` lists the initial interfaces a contact carries."""
        s, t = self._structure, self.t
        out: list[dict[str, Any]] = []
        seen: set[int] = set()
        nm = self.names

        def st(reg: Zone | None):
            """A uniform zone's state (``None`` for vacuum or inside a fan)."""
            if reg is None or reg.fan is not None:
                return None
            return reg.state.as_dict(nm)

        for i, f in enumerate(s.fronts):
            lreg = s.regions[i - 1] if i > 0 else None
            rreg = s.regions[i] if i < len(s.regions) else None
            if f.kind == "shock":
                out.append({"kind": "shock", "family": "left" if f.sign < 0 else "right",
                            "position": float(self._x[i]), "speed": f.speed,
                            "left": st(lreg), "right": st(rreg)})
            elif f.kind in ("contact", "line"):
                speed = f.speed if f.path is None else float(self.sample(np.array([self._x[i]]))["v"][0])
                d = {"kind": "contact", "passive": f.kind == "line", "position": float(self._x[i]),
                     "speed": speed, "left": st(lreg), "right": st(rreg)}
                if f.origins:
                    d["origin"] = list(f.origins)
                out.append(d)
            elif f.fan is not None and f.fan.ident not in seen:
                rec = f.fan
                seen.add(rec.ident)
                fan = rec.fan
                ahead, behind = fan.ahead.as_dict(nm), (None if fan.vacuum else fan.behind.as_dict(nm))
                left, right = (ahead, behind) if fan.sign < 0 else (behind, ahead)
                out.append({"kind": "rarefaction", "family": "left" if fan.sign < 0 else "right",
                            "position": [rec.head(t), rec.tail(t)], "speed": [fan.xi_head, fan.xi_tail],
                            "head": rec.head(t), "tail": rec.tail(t), "centre": [rec.xc, rec.tc],
                            "vacuum": fan.vacuum,
                            "left": left, "right": right})
        return out

    # --- the Exact dataset --------------------------------------------------------------------
    def to_dataset(self, points: int = EXACT_POINTS):
        """The Exact dataset (``docs/datasets.md``) on a uniform grid over the material domain
        at ``t``; units those of the case's unit system (:mod:`pipeline.variables`)."""
        import xarray as xr

        from ..variables import annotate

        if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
            raise ExactError(f"points: got {points!r}; allowed: an integer >= 2")
        xl, xr_ = self.domain
        x = np.linspace(xl, xr_, int(points))
        q = self.sample(x)
        ds = xr.Dataset({"rho": ("x", q["rho"]), "v": ("x", q["v"]), "P": ("x", q["P"]), "e": ("x", q["e"]),
                         "material": ("x", q["material"].astype(np.int64))}, coords={"x": ("x", x)})
        vu = self.valid_until
        ds.attrs.update({
            "case": self.case.name,
            "t": self.t,
            "waves": json.dumps(self.waves, allow_nan=False),
            "events": json.dumps(self.events, allow_nan=False),
            "valid_until": vu,
            "domain": list(self.domain),
            "materials": json.dumps(list(self.names)),
            "case_def": json.dumps(self.case.to_dict(), sort_keys=True),
            "description": "exact solution: Riemann fans and wave-interaction tracking (docs/exact.md)",
            "title": f"Exact dataset: the exact solution of case {self.case.name} at t = {self.t:g}",
            "units": self.case.units,
        })
        return annotate(ds, self.case.units)


# ==========================================================================================
# The entry point (cached)
# ==========================================================================================


@functools.lru_cache(maxsize=256)
def _cached_solution(case: Case, t: float) -> ExactSolution:
    return ExactSolution(case, t, tracker(case))


def solve_case(case: Case, t: float, cached: bool = True) -> ExactSolution:
    """The exact solution of ``case`` at ``t`` (cached per case definition and ``t``)."""
    t = float(t)
    if not (math.isfinite(t) and t >= 0.0):
        raise ExactError(f"t: got {t!r}; allowed: a finite time >= 0")
    from .elastic_plastic import StrengthSolution, has_strength

    if has_strength(case):  # a solid with strength: the elastic-plastic solution
        return StrengthSolution(case, t)
    if not cached:
        return ExactSolution(case, t, Tracker(case))
    return _cached_solution(case, t)


def clear_caches() -> None:
    """Forget every cached tracker and solution."""
    _cached_tracker.cache_clear()
    _cached_solution.cache_clear()
