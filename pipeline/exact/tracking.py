"""Wave-interaction tracking for piecewise-constant layered data with free ends and walls
(docs/exact.md).

The exact solution of a :class:`~pipeline.config.Case` is a superposition of Riemann fans
until two waves meet. The tracker keeps the solution as an ordered sequence

    end | zone | front | zone | ... | front | zone | end

where a *region* is a uniform :class:`~.material.UniformState` or part of a centred rarefaction
(:class:`FanRec`), and a *front* is a shock, a contact (material interface, or a jump in ``e``
alone), a passive material line (same material and state on both sides), a fan's head or tail,
or an end (a free end or a wall). Fronts move on straight lines, except a material line inside a fan, which
follows the flow ``dx/dt = u(x/t)`` (:class:`FanPath`).

Events, taken in time order (each is recorded: time, place, incoming fronts, states, result):

- a shock meets a contact, or two shocks meet (head-on or overtaking): a new Riemann problem
  at that point between the two outer states (:func:`~.riemann.solve_states`); the contact it
  leaves keeps the material-line label(s) of the one that was hit;
- a shock or a fan edge meets a passive material line: the wave passes unchanged; the line
  enters / leaves the fan or takes the velocity behind the shock;
- a shock reaches a wall: it reflects; the state beside the wall solves the mirrored Riemann
  problem (the state against its mirror image ``(rho, -v, P, e)``, so ``v = 0`` at the wall);
- a shock reaches a free end: the end emits the wave to ``P = 0`` from the state behind the
  shock (a centred rarefaction; for an ideal gas one into vacuum, whose tail is the end);
- anything else - a rarefaction meeting any wave other than a passive line, a rarefaction
  reaching an end (its reflection is not centred), several waves at once at an end - has no
  closed form here: it is recorded as an ``unsolved`` event and the solution is valid only up
  to its time (:func:`valid_until`); asking for a later time raises
  :class:`~.material.ExactError` naming when, where and which waves.

Ends (``Case.boundaries``): a free end has ``P = 0`` outside. At ``t = 0`` a free end whose
inside pressure is 0 emits no wave (test1, test3: the end just moves with the material);
otherwise it emits the wave to ``P = 0`` (test2: a rarefaction into vacuum, whose tail is the
moving end). A wall stays in place; at ``t = 0`` it emits the wave of the mirrored Riemann
problem (none if the material beside it is at rest). Periodic ends are not tracked: an
``unsolved`` event at ``t = 0`` (the solution holds only at ``t = 0``).
"""

from __future__ import annotations

import functools
import math
import threading
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from ..config import Case
from .material import ExactError, MaterialEOS, UniformState, make_state
from .riemann import P_OUTSIDE, Fan, Wave, _wave_dict, free_end, solve_states

#: events after which the tracker gives up (a safeguard; no paper case comes close)
MAX_EVENTS = 5000
#: two fronts closer than this fraction of the domain length are at the same place
X_TOL = 1e-10


# ==========================================================================================
# Fans placed in space-time, and material lines inside them
# ==========================================================================================


@dataclass(frozen=True, eq=False)
class FanRec:
    """A centred rarefaction :class:`~.riemann.Fan` placed at ``(xc, tc)``."""

    fan: Fan
    xc: float
    tc: float
    ident: int

    def xi(self, x, t):
        return (np.asarray(x, dtype=np.float64) - self.xc) / (t - self.tc)

    def head(self, t: float) -> float:
        return self.xc + self.fan.xi_head * (t - self.tc)

    def tail(self, t: float) -> float:
        return self.xc + self.fan.xi_tail * (t - self.tc)


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


class FanPath:
    """Trajectory of a material line inside a fan: ``dx/dt = u(xi)``, ``xi = (x - xc)/s``,
    ``s = t - tc``. Then ``ds/s = dxi/(u(xi) - xi)`` (``u - xi = -sign c``), so
    ``ln(s/s_in) = G(xi) = int_{xi_in}^{xi} dxi'/(u(xi') - xi')`` (8-point Gauss-Legendre on
    512 panels), inverted by a cubic spline; the line leaves through the tail at
    ``s_exit = s_in exp(G(xi_tail))``."""

    PANELS = 512

    def __init__(self, rec: FanRec, t_in: float, x_in: float) -> None:
        self.rec = rec
        self.s_in = t_in - rec.tc
        xi_in = (x_in - rec.xc) / self.s_in
        fan = rec.fan
        lo, hi = sorted((fan.xi_head, fan.xi_tail))
        xi_in = min(max(xi_in, lo), hi)
        self.xi_in = xi_in
        nodes = np.linspace(xi_in, fan.xi_tail, self.PANELS + 1)
        a, b = nodes[:-1], nodes[1:]
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        pts = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
        _rho, u, _p, _e = fan.sample(pts)
        integrand = 1.0 / (u - pts)
        panel = (integrand.reshape(-1, _GL_X.size) * _GL_W[None, :]).sum(axis=1) * half
        g = np.concatenate(([0.0], np.cumsum(panel)))
        if not np.all(np.diff(g) > 0.0):
            raise ExactError("material line inside a rarefaction: the path integral is not monotone")
        self._xi_of_g = CubicSpline(g, nodes)
        self.g_exit = float(g[-1])
        self.t_exit = rec.tc + self.s_in * math.exp(self.g_exit)

    def position(self, t: float) -> float:
        s = t - self.rec.tc
        g = math.log(s / self.s_in)
        if g >= self.g_exit:
            return self.rec.xc + self.rec.fan.xi_tail * s
        xi = float(self._xi_of_g(max(g, 0.0)))
        return self.rec.xc + xi * s


# ==========================================================================================
# Fronts and regions
# ==========================================================================================

KINDS = ("shock", "contact", "line", "head", "tail", "end", "wall")
#: the kinds of front that bound the material
END_KINDS = ("end", "wall")


@dataclass(frozen=True, eq=False)
class Front:
    """A moving boundary between two regions (immutable; a change makes a new front)."""

    kind: str
    x0: float
    t0: float
    speed: float = 0.0
    sign: int = 0  # shocks and fan edges: -1 left-facing, +1 right-facing
    fan: FanRec | None = None  # head / tail (and an end that is a vacuum front)
    origins: tuple[float, ...] = ()  # initial positions of the material lines it carries
    path: FanPath | None = None  # a material line inside a fan
    side: str = ""  # ends and walls: 'left' / 'right'

    def position(self, t: float) -> float:
        if self.path is not None:
            return self.path.position(t)
        return self.x0 + self.speed * (t - self.t0)

    @property
    def straight(self) -> bool:
        return self.path is None

    def label(self) -> str:
        fam = {-1: "left-facing ", 1: "right-facing ", 0: ""}[self.sign]
        if self.kind == "shock":
            return f"{fam}shock"
        if self.kind in ("head", "tail"):
            return f"{fam}rarefaction {self.kind}"
        if self.kind == "contact":
            return "contact" + (f" (material line from x = {self.origins[0]:g})" if self.origins else "")
        if self.kind == "line":
            return "material line" + (f" from x = {self.origins[0]:g}" if self.origins else "")
        if self.kind == "end":
            return f"{self.side} free end"
        if self.kind == "wall":
            return f"{self.side} wall"
        return self.kind

    def describe(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind, "label": self.label()}
        if self.sign:
            d["family"] = "left" if self.sign < 0 else "right"
        if self.origins:
            d["origin"] = list(self.origins)
        return d


@dataclass(frozen=True, eq=False)
class Zone:
    """What lies between two fronts: a uniform state, or (``fan`` not None) part of a centred
    rarefaction. (Not a case's region: :class:`pipeline.config.Region` is initial data.)"""

    state: UniformState | None = None
    fan: FanRec | None = None

    @property
    def material(self) -> int:
        return self.state.material if self.fan is None else self.fan.fan.ahead.material


@dataclass
class Structure:
    """The fronts and regions valid from ``t_start`` until the next event."""

    t_start: float
    fronts: tuple[Front, ...]
    regions: tuple[Zone, ...]


# ==========================================================================================
# The tracker
# ==========================================================================================


class Tracker:
    """Front tracking for one case. ``advance(t)`` processes every event up to ``t``;
    ``history`` holds the structure after each event; ``failure`` the first unsolved event."""

    def __init__(self, case: Case, method: str = "auto") -> None:
        self.case = case
        self.method = method
        self.mats = tuple(MaterialEOS(m) for m in case.materials)
        self.names = tuple(m.name for m in case.materials)
        xl, xr = case.domain
        self.length = xr - xl
        self.xtol = X_TOL * self.length
        self.events: list[dict[str, Any]] = []
        self.failure: dict[str, Any] | None = None
        self.finished = False  # no further event at any time
        self._fan_id = 0
        self.history: list[Structure] = []
        self._lock = threading.RLock()
        self._setup()

    # --- helpers ----------------------------------------------------------------------------
    def _state_dict(self, st: UniformState | None):
        return None if st is None else st.as_dict(self.names)

    def _region_dict(self, reg: "Zone | None"):
        """A region for an event record: its state, ``"rarefaction"`` inside a fan, ``None``
        outside the material (vacuum)."""
        if reg is None:
            return None
        if reg.fan is not None:
            return "rarefaction"
        return reg.state.as_dict(self.names)

    def _new_fan(self, fan: Fan, x: float, t: float) -> FanRec:
        self._fan_id += 1
        return FanRec(fan, x, t, self._fan_id)

    def _wave_tokens(self, w: Wave, x: float, t: float) -> list:
        """One wave from ``(x, t)`` as a left-to-right list of fronts and (fan) regions."""
        if w.kind == "none":
            return []
        if w.kind == "shock":
            return [Front("shock", x, t, float(w.speed), w.sign)]
        rec = self._new_fan(w.fan, x, t)
        head = Front("head", x, t, w.fan.xi_head, w.sign, rec)
        tail = Front("tail", x, t, w.fan.xi_tail, w.sign, rec)
        return [tail, Zone(fan=rec), head] if w.sign > 0 else [head, Zone(fan=rec), tail]

    def _riemann_fronts(self, left: UniformState, right: UniformState, x: float, t: float,
                        origins: tuple[float, ...]):
        """Solve the Riemann problem at ``(x, t)``: the new fronts (left to right) and the
        regions between them (one fewer). The outer states ``left``/``right`` are not included."""
        sol = solve_states(self.mats, left, right, self.method)
        passive = sol.star_left.same_as(sol.star_right)
        contact = []
        if not passive or origins:
            contact = [Front("line" if passive else "contact", x, t, sol.v_star, 0, None, origins)]
        seq = (self._wave_tokens(sol.left_wave, x, t) + [Zone(sol.star_left)] + contact
               + [Zone(sol.star_right)] + self._wave_tokens(sol.right_wave, x, t))
        # merge neighbouring regions (no front between them: the star states are the same)
        merged: list = []
        for item in seq:
            if isinstance(item, Zone) and merged and isinstance(merged[-1], Zone):
                continue
            merged.append(item)
        # the outer regions continue the given left/right states
        while merged and isinstance(merged[0], Zone):
            merged.pop(0)
        while merged and isinstance(merged[-1], Zone):
            merged.pop()
        fronts = [m for m in merged if isinstance(m, Front)]
        regions = [m for m in merged if isinstance(m, Zone)]
        return sol, fronts, regions

    def _describe_waves(self, sol) -> list[dict[str, Any]]:
        out = []
        for w in (sol.left_wave, sol.right_wave):
            if w.kind != "none":
                out.append(_wave_dict(w, self.names))
        return out

    # --- t = 0 ------------------------------------------------------------------------------
    def _setup(self) -> None:
        case = self.case
        states = []
        for i, r in enumerate(case.regions):
            k = case.material_index(r.material)
            states.append(make_state(self.mats[k], k, r.rho, r.v, r.P, r.e, ctx=f"cases.{case.name}.regions[{i}]"))
        xl, xr = case.domain
        fronts: list[Front] = []
        regions: list[Zone] = []
        kind_l, kind_r = self._end_kinds()
        f_end, r_end, _, _ = self._end_fronts(states[0], xl, 0.0, "left", kind_l, (xl,))
        fronts.extend(f_end)
        regions.extend(r_end)
        regions.append(Zone(states[0]))
        for k in range(1, len(states)):
            x0 = case.regions[k].x0
            a, b = states[k - 1], states[k]
            if a.same_as(b):
                fronts.append(Front("line", x0, 0.0, a.v, 0, None, (x0,)))
                regions.append(Zone(b))
                continue
            sol, nf, nr = self._riemann_fronts(a, b, x0, 0.0, (x0,))
            if sol.left_wave.kind != "none" or sol.right_wave.kind != "none":
                self.events.append(self._event("riemann", 0.0, x0, [], a, b, sol,
                                               f"initial discontinuity at x = {x0:g}"))
            fronts.extend(nf)
            regions.extend(nr)
            regions.append(Zone(b))
        f_end, r_end, _, _ = self._end_fronts(states[-1], xr, 0.0, "right", kind_r, (xr,))
        regions.extend(r_end)
        fronts.extend(f_end)
        self.history.append(Structure(0.0, tuple(fronts), tuple(regions)))
        self._check(self.history[-1])
        if self.case.boundaries[0] == "periodic":
            ev = {"time": 0.0, "x": xl, "kind": "unsolved", "incoming": [], "left": None, "right": None,
                  "reason": "periodic ends are not tracked (no closed form here)",
                  "description": "periodic ends are not tracked: the exact solution holds at t = 0 only"}
            self.events.append(ev)
            self.failure = ev

    def _end_kinds(self) -> tuple[str, str]:
        """The front kind of each end: ``wall``, ``end`` (free) or ``periodic`` (a placeholder
        end that emits nothing: the tracker stops at t = 0 for periodic ends)."""
        return tuple("end" if b == "free" else b for b in self.case.boundaries)  # type: ignore[return-value]

    def _wall_wave(self, st: UniformState, sign: int) -> tuple[UniformState, Wave]:
        """The wave a wall emits into the material beside it (``sign`` +1: a left wall, the wave
        faces right): the mirrored Riemann problem between ``st`` and ``(rho, -v, P, e)``. By
        symmetry the star velocity is 0; it is set to exactly 0."""
        mirror = UniformState(st.material, st.rho, -st.v, st.P, st.e)
        if sign > 0:
            sol = solve_states(self.mats, mirror, st, self.method)
            star, w = sol.star_right, sol.right_wave
        else:
            sol = solve_states(self.mats, st, mirror, self.method)
            star, w = sol.star_left, sol.left_wave
        return UniformState(star.material, star.rho, 0.0, star.P, star.e), w

    def _end_fronts(self, st: UniformState, x: float, t: float, side: str, kind: str,
                    origins: tuple[float, ...]):
        """Fronts (the end first for 'left', last for 'right') and the regions between them that
        an end of kind ``kind`` (``end``: free, ``wall``) beside state ``st`` makes at ``(x, t)``,
        not including the region of ``st`` itself; then the state beside the end and the wave
        (a :class:`~.riemann.Wave`, kind ``none`` if there is none). At ``t = 0`` a wave is
        recorded as an event (later ones by the caller)."""
        sign = +1 if side == "left" else -1
        if kind == "periodic":
            return [Front("end", x, t, 0.0, 0, None, origins, side=side)], [], st, None
        if kind == "wall":
            star, w = self._wall_wave(st, sign)
        else:
            star, w = free_end(self.mats[st.material], st, sign, P_OUTSIDE, self.method)
        speed = 0.0 if kind == "wall" else star.v
        end = Front(kind, x, t, speed, 0, None, origins, side=side)
        if w.kind == "none":
            return [end], [], star, w
        if t == 0.0:
            what = "wall" if kind == "wall" else "free end"
            to = "(the mirrored Riemann problem, v = 0 at the wall)" if kind == "wall" else "to P = 0"
            self.events.append({
                "time": 0.0, "x": x, "kind": "wall" if kind == "wall" else "free_end",
                "incoming": [{"kind": kind, "label": end.label()}],
                "left": None if side == "left" else self._state_dict(st),
                "right": self._state_dict(st) if side == "left" else None,
                "P_star": float(star.P), "v_star": float(star.v),
                "result": [_wave_dict(w, self.names)],
                "description": f"{side} {what} at x = {x:g} emits a {w.kind} {to}",
            })
        if w.kind == "shock":
            sh = Front("shock", x, t, float(w.speed), w.sign)
            return ([end, sh] if side == "left" else [sh, end]), [Zone(star)], star, w
        rec = self._new_fan(w.fan, x, t)
        head = Front("head", x, t, w.fan.xi_head, w.sign, rec)
        if w.fan.vacuum:
            end = Front(kind, x, t, w.fan.xi_tail, w.sign, rec, origins, side=side)
            return ([end, head] if side == "left" else [head, end]), [Zone(fan=rec)], star, w
        tail = Front("tail", x, t, w.fan.xi_tail, w.sign, rec)
        if side == "left":
            return [end, tail, head], [Zone(star), Zone(fan=rec)], star, w
        return [head, tail, end], [Zone(fan=rec), Zone(star)], star, w

    def _check(self, s: Structure) -> None:
        if len(s.regions) != len(s.fronts) - 1:  # an internal bookkeeping error, not user input
            raise RuntimeError(f"tracker: {len(s.fronts)} fronts but {len(s.regions)} regions at t = {s.t_start}")

    def _event(self, kind, t, x, incoming, left, right, sol, description) -> dict[str, Any]:
        ev: dict[str, Any] = {
            "time": float(t), "x": float(x), "kind": kind,
            "incoming": [f.describe() for f in incoming],
            "left": self._state_dict(left), "right": self._state_dict(right),
            "description": description,
        }
        if sol is not None:
            ev["P_star"] = float(sol.P_star)
            ev["v_star"] = float(sol.v_star)
            ev["result"] = self._describe_waves(sol)
        return ev

    # --- event search -----------------------------------------------------------------------
    def _pair_time(self, a: Front, b: Front, region: Zone, t_now: float) -> float:
        """When ``a`` (left) and ``b`` (right) meet, or inf."""
        if region.fan is None:
            if not (a.straight and b.straight):
                return math.inf
            ds = a.speed - b.speed
            gap = b.position(t_now) - a.position(t_now)
            if gap <= self.xtol:
                return t_now if ds > 0.0 or gap < 0.0 else math.inf
            if ds <= 0.0:
                return math.inf
            return t_now + gap / ds
        # inside a fan: only a material line leaving through the tail
        if a.path is not None and b.kind == "tail" and b.fan is a.path.rec:
            return max(a.path.t_exit, t_now)
        if b.path is not None and a.kind == "tail" and a.fan is b.path.rec:
            return max(b.path.t_exit, t_now)
        return math.inf

    def _next_event(self, s: Structure, t_now: float) -> tuple[float, int]:
        best, where = math.inf, -1
        for i, reg in enumerate(s.regions):
            t = self._pair_time(s.fronts[i], s.fronts[i + 1], reg, t_now)
            if t < best:
                best, where = t, i
        return best, where

    # --- advancing --------------------------------------------------------------------------
    def advance(self, t_target: float) -> None:
        """Process every event with time <= ``t_target`` (stops at the first unsolved one)."""
        with self._lock:
            self._advance(t_target)

    def _advance(self, t_target: float) -> None:
        while not self.finished and self.failure is None:
            s = self.history[-1]
            t_ev, i = self._next_event(s, s.t_start)
            if t_ev == math.inf:
                self.finished = True
                return
            if t_ev > t_target:
                return
            if len(self.events) > MAX_EVENTS:
                raise ExactError(f"case {self.case.name!r}: more than {MAX_EVENTS} wave interactions before t = {t_ev:.6g}")
            self._process(s, t_ev, i)

    def _process(self, s: Structure, t: float, i: int) -> None:
        fronts, regions = list(s.fronts), list(s.regions)
        x = 0.5 * (fronts[i].position(t) + fronts[i + 1].position(t))
        lo, hi = i, i + 1
        while lo > 0 and abs(fronts[lo - 1].position(t) - x) <= self.xtol:
            lo -= 1
        while hi < len(fronts) - 1 and abs(fronts[hi + 1].position(t) - x) <= self.xtol:
            hi += 1
        group = fronts[lo:hi + 1]
        kinds = [f.kind for f in group]
        others = [f for f in group if f.kind != "line"]
        left = regions[lo - 1] if lo > 0 else None
        right = regions[hi] if hi < len(regions) else None

        def fail(reason: str) -> None:
            ev = self._event("unsolved", t, x, group, None, None, None,
                             f"{reason} at t = {t:.9g}, x = {x:.9g} ({', '.join(f.label() for f in group)})")
            ev["left"], ev["right"] = self._region_dict(left), self._region_dict(right)
            ev["reason"] = reason
            self.events.append(ev)
            self.failure = ev

        if any(k in END_KINDS for k in kinds):
            self._at_end(fronts, regions, lo, hi, group, t, x, fail)
            return
        if len(others) == 1 and others[0].kind in ("shock", "head", "tail"):
            # a wave crosses passive material line(s): swap them through it
            self._pass_lines(fronts, regions, lo, hi, others[0], t, x)
            return
        if any(k in ("head", "tail") for k in kinds):
            fail("a rarefaction meets another wave (no closed form)")
            return
        if left is None or right is None or left.fan is not None or right.fan is not None:
            fail("a wave interaction next to a rarefaction (no closed form)")
            return
        origins = tuple(o for f in group if f.kind in ("contact", "line") for o in f.origins)
        try:
            sol, nf, nr = self._riemann_fronts(left.state, right.state, x, t, origins)
        except ExactError as err:
            fail(f"no Riemann solution ({err})")
            return
        what = " and ".join(f.label() for f in group)
        self.events.append(self._event("riemann", t, x, group, left.state, right.state, sol,
                                       f"{what} meet"))
        if not nf:
            # no wave and no contact: the outer states are the same; the regions merge
            new_fronts = fronts[:lo] + fronts[hi + 1:]
            new_regions = regions[:lo] + regions[hi + 1:]
        else:
            new_fronts = fronts[:lo] + nf + fronts[hi + 1:]
            new_regions = regions[:lo] + nr + regions[hi:]
        st = Structure(t, tuple(new_fronts), tuple(new_regions))
        self._check(st)
        self.history.append(st)

    def _at_end(self, fronts, regions, lo, hi, group, t: float, x: float, fail) -> None:
        """Fronts ``fronts[lo:hi+1]`` (``group``) meet at an end. One shock alone reflects: from
        a wall as the mirrored Riemann problem of the state behind it, from a free end as the
        wave to ``P = 0``. Anything else is unsolved."""
        end = group[0] if group[0].kind in END_KINDS else group[-1]
        what = "wall" if end.kind == "wall" else "free end"
        waves = [f for f in group if f is not end]
        if any(f.kind in ("head", "tail") for f in waves):
            fail(f"a rarefaction reaches the {end.side} {what} (its reflection is not a centred wave: no closed form)")
            return
        if len(waves) != 1 or waves[0].kind != "shock" or len(fronts) < 3:
            fail(f"several fronts or a contact reach the {end.side} {what} at once (no closed form here)")
            return
        left_side = end.side == "left"
        inside = regions[hi] if left_side else regions[lo - 1]
        if inside.fan is not None:
            fail(f"a shock reaches the {end.side} {what} next to a rarefaction (no closed form)")
            return
        try:
            nf, nr, star, w = self._end_fronts(inside.state, x, t, end.side, end.kind, end.origins)
        except ExactError as err:
            fail(f"no reflection at the {end.side} {what} ({err})")
            return
        if left_side:
            new_fronts, new_regions = nf + fronts[hi + 1:], nr + regions[hi:]
        else:
            new_fronts, new_regions = fronts[:lo] + nf, regions[:lo] + nr
        ev = self._event("reflection", t, x, group, None if left_side else inside.state,
                         inside.state if left_side else None, None,
                         f"{waves[0].label()} reaches the {end.side} {what}: "
                         + ("reflected by the mirrored Riemann problem (v = 0 at the wall)" if end.kind == "wall"
                            else "the end emits the wave to P = 0"))
        # the state the end leaves beside itself (a free end: P = 0, v its new speed)
        ev["P_star"], ev["v_star"] = float(star.P), float(star.v)
        ev["result"] = [] if w.kind == "none" else [_wave_dict(w, self.names)]
        self.events.append(ev)
        st = Structure(t, tuple(new_fronts), tuple(new_regions))
        self._check(st)
        self.history.append(st)

    def _pass_lines(self, fronts, regions, lo, hi, wave: Front, t: float, x: float) -> None:
        """Passive material lines in ``fronts[lo:hi+1]`` cross ``wave``: swap them through."""
        k = fronts.index(wave, lo, hi + 1)
        lines_left = fronts[lo:k]  # lines left of the wave: they end up right of it
        lines_right = fronts[k + 1:hi + 1]
        left = regions[lo - 1]
        right = regions[hi]
        new_f: list[Front] = []
        new_r: list[Zone] = []
        # lines that were right of the wave go to its left, in the region left of the group
        for ln in lines_right:
            new_f.append(self._line_in(ln, left, t, x))
            new_r.append(left)
        new_f.append(wave)
        for ln in lines_left:
            new_r.append(right)
            new_f.append(self._line_in(ln, right, t, x))
        fronts = fronts[:lo] + new_f + fronts[hi + 1:]
        regions = regions[:lo] + new_r + regions[hi:]
        kind = {"shock": "crossing", "head": "enter_fan", "tail": "exit_fan"}[wave.kind]
        if wave.kind == "head" or wave.kind == "tail":
            verb = "enters" if wave.kind == "head" else "leaves"
            fam = "left-facing" if wave.sign < 0 else "right-facing"
            text = f"{', '.join(l.label() for l in lines_left + lines_right)} {verb} the {fam} rarefaction"
        else:
            text = f"{wave.label()} crosses {', '.join(l.label() for l in lines_left + lines_right)}"
        self.events.append({
            "time": float(t), "x": float(x), "kind": kind,
            "incoming": [f.describe() for f in lines_left + [wave] + lines_right],
            "left": self._region_dict(left),
            "right": self._region_dict(right),
            "description": text,
        })
        st = Structure(t, tuple(fronts), tuple(regions))
        self._check(st)
        self.history.append(st)

    def _line_in(self, ln: Front, region: Zone, t: float, x: float) -> Front:
        if region.fan is None:
            return Front("line", x, t, region.state.v, 0, None, ln.origins)
        return Front("line", x, t, 0.0, 0, None, ln.origins, path=FanPath(region.fan, t, x))

    # --- queries ----------------------------------------------------------------------------
    def structure_at(self, t: float) -> Structure:
        """The structure valid at ``t`` (advancing as needed); raises past an unsolved event."""
        tol = 1e-12 * max(1.0, abs(t))
        self.advance(t + tol)
        if self.failure is not None and self.failure["time"] < t - tol:
            raise ExactError(
                f"case {self.case.name!r}: no exact solution at t = {t:.6g}: {self.failure['description']}; "
                f"valid_until = {self.failure['time']:.9g}"
            )
        best = self.history[0]
        for s in self.history:
            if s.t_start <= t:
                best = s
        return best

    def valid_until(self) -> float:
        self.advance(math.inf)
        return math.inf if self.failure is None else float(self.failure["time"])


# ==========================================================================================
# Cached trackers and the queries that need only the tracking
# ==========================================================================================


@functools.lru_cache(maxsize=256)
def _cached_tracker(case: Case) -> Tracker:
    return Tracker(case)


def tracker(case: Case, cached: bool = True) -> Tracker:
    """The tracker of ``case``, cached per case definition (a :class:`~pipeline.config.Case`
    is frozen and compares by value, material order included: the order fixes the material
    indices the solution reports)."""
    return _cached_tracker(case) if cached else Tracker(case)


def valid_until(case: Case) -> float:
    """The latest time up to which the exact solution of ``case`` holds (``math.inf`` if no
    interaction without a closed form ever happens). A case with strength: the elastic-plastic
    solution's (:mod:`.elastic_plastic`)."""
    from .elastic_plastic import has_strength, impact_of

    if has_strength(case):
        return impact_of(case).valid_until
    return tracker(case).valid_until()


def limit(case: Case) -> tuple[float, str]:
    """``(valid_until, why)``: until when the exact solution of ``case`` holds and what ends it
    there (``""`` when nothing does); the 1D ``exact_limit`` entry of the registry."""
    from .elastic_plastic import has_strength

    vu = valid_until(case)
    if math.isinf(vu):
        return vu, ""
    if has_strength(case):
        return vu, "the first wave reaches an end of the domain"
    tr = tracker(case)
    return vu, tr.failure["description"] if tr.failure else "an interaction without a closed form"


def events(case: Case, t_max: float = math.inf) -> list[dict[str, Any]]:
    """Every event up to ``t_max`` (or up to and including the first unsolved one); none for a
    case with strength (its solution holds until the first wave reaches an end)."""
    from .elastic_plastic import has_strength

    if has_strength(case):
        return []
    tr = tracker(case)
    tr.advance(t_max)
    return [dict(e) for e in tr.events if e["time"] <= t_max]
