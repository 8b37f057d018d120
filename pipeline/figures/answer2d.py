"""Do the paper's and the 1D studies' findings hold in 2D? The verdicts, computed from summaries.

Each finding is a function of one Summary dataset (docs/aggregate.md: a ``problem`` dimension,
``scheme``, ``layout``, ``alpha_p``, ``alpha_e``, maybe ``refine``) that returns its numbers and
whether it holds there; :func:`answer` applies it to the 1D summary and to the 2D one (whose
problems are the 1D ones with ``-2d`` after the case name: ``test1-2d Ma=0.5``) and returns a
:class:`Verdict` with both sides, side by side. Nothing here is typed by hand: the README of
``results/figures/2d/`` only formats these verdicts. Thresholds are named constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import xarray as xr

#: "removes the blip": the blip with the mass flux is below this fraction of the blip without
BLIP_REMOVED = 0.5
#: "at little L1 cost": L1_P with the mass flux is at most this factor of L1_P without (1D: <15 %)
LITTLE_COST = 1.15
#: momentum drifts below this are round-off (sums of ~1e4 terms of size ~1 at double precision)
ROUND_OFF = 1e-12
#: a 2D blip this many times the 1D one at the same setting is a 2D effect (lattice noise)
NOISE_FACTOR = 1.5
#: transverse velocity of a planar run, max|vy| / max|vx|, above this is a transverse instability
TRANSVERSE = 0.05
#: the mass flux setting the findings compare against alpha_p = 0 (the paper's value)
FLUX = 0.3
#: the schemes the paper derives (conserving momentum by construction)
CONSERVING = ("m", "n", "v")
#: the paper's shock-tube problem and the impact of test1 at the paper's and the stiff Mach ratio
SHOCK_TUBE, TEST1_PAPER, TEST1_STIFF = "test2", "test1 Ma=2", "test1 Ma=0.5"


def problem_2d(problem_1d: str) -> str:
    """The 2D problem label of a 1D one: ``-2d`` after the case's base name (``'test1 Ma=0.5'``
    -> ``'test1-2d Ma=0.5'``; ``'test1-200 Ma=2'`` -> ``'test1-2d-200 Ma=2'``, the matched-spacing
    cases of ``studies/match1d.yaml`` and ``studies/planar2d.yaml``)."""
    case, sep, rest = problem_1d.partition(" ")
    base, dash, tail = case.partition("-")
    return f"{base}-2d{dash}{tail}{sep}{rest}"


def find_problem(s: xr.Dataset, base: str, mach: float | None = None) -> str | None:
    """The first problem of ``s`` whose case is ``base`` or ``base-<suffix>`` (not a 2D or other
    variant's ``-2d``, ``-price``: the suffix starts with a digit) at Mach ratio ``mach``."""
    if "problem" not in s.dims:
        return None
    for p in s["problem"].values.tolist():
        case, _, rest = p.partition(" Ma=")
        head, dash, tail = case.partition("-")
        if head != base or (dash and not tail[:1].isdigit() and not tail.startswith("2d")):
            continue
        if mach is None and not rest or mach is not None and rest and math.isclose(float(rest), mach):
            return p
    return None


def g(v: float | None) -> str:
    """A number as the answer prints it (3 significant digits; ``n/a`` when not finite)."""
    return "n/a" if v is None or not (isinstance(v, (int, float)) and math.isfinite(v)) else f"{v:.3g}"


def cell(s: xr.Dataset, var: str, problem: str, **sel: Any) -> float:
    """One score: ``var`` of ``problem`` at ``sel``; an axis not named is taken at
    ``alpha_e = 0`` and the lowest ``refine`` (the default setting), any other axis must be
    named. NaN when the problem or the value is missing, or the run did not complete."""
    if var not in s or "problem" not in s.dims or problem not in s["problem"].values:
        return math.nan
    da = s[var].sel(problem=problem)
    for dim in list(da.dims):
        if dim in sel:
            if sel[dim] not in da[dim].values:
                return math.nan
            da = da.sel({dim: sel[dim]})
        elif dim == "alpha_e" and 0.0 in da[dim].values:
            da = da.sel(alpha_e=0.0)
        elif dim == "refine":
            da = da.sel(refine=da["refine"].values.min())
        elif da.sizes[dim] == 1:
            da = da.isel({dim: 0})
        else:  # an axis of another group (a combined study): the one value this cell has
            filled = np.isfinite(np.asarray(da.values, dtype=float)).reshape(da.shape)
            along = filled.any(axis=tuple(i for i, d in enumerate(da.dims) if d != dim))
            if along.sum() > 1:
                raise KeyError(f"{var} of {problem}: axis {dim!r} not selected")
            da = da.isel({dim: int(np.argmax(along))})
    v = da.values.item()
    return float(v) if isinstance(v, (int, float, np.floating)) else math.nan


def _values(s: xr.Dataset, dim: str) -> list[Any]:
    return [] if dim not in s.dims else s[dim].values.tolist()


@dataclass(frozen=True)
class Side:
    """A finding on one summary: whether it holds (None: not enough data) and its numbers."""

    holds: bool | None
    numbers: dict[str, float] = field(default_factory=dict)


def _both(a: float, b: float) -> bool:
    return math.isfinite(a) and math.isfinite(b)


def mass_flux_blip(s: xr.Dataset, problem: str = TEST1_PAPER) -> Side:
    """The mass flux removes the interface blip at little L1 cost: for every scheme and layout
    with both runs and a blip at ``alpha_p = 0`` above round-off, ``blip(alpha_p=FLUX) <
    BLIP_REMOVED * blip(0)`` and ``L1_P(FLUX) <= LITTLE_COST * L1_P(0)``; holds when it does
    in most settings."""
    nums: dict[str, float] = {}
    hits = total = 0
    for sc in _values(s, "scheme"):
        for lay in _values(s, "layout"):
            b0, b1 = (cell(s, "blip_P", problem, scheme=sc, layout=lay, alpha_p=a) for a in (0.0, FLUX))
            l0, l1 = (cell(s, "L1_P", problem, scheme=sc, layout=lay, alpha_p=a) for a in (0.0, FLUX))
            if not (_both(b0, b1) and _both(l0, l1)):
                continue
            if b0 < ROUND_OFF:  # no blip to remove (the square in equal spacing with n or v)
                nums["settings without a blip (round-off)"] = nums.get("settings without a blip (round-off)", 0.0) + 1
                continue
            total += 1
            hits += bool(b1 < BLIP_REMOVED * b0 and l1 <= LITTLE_COST * l0)
            nums.update({f"blip0 {sc} {lay}": b0, f"blip {sc} {lay}": b1, f"L1 cost {sc} {lay}": l1 / l0})
    nums.update({"settings": float(total), "settings where it holds": float(hits)})
    return Side(None if total == 0 else hits > total / 2, nums)


def n_equal_spacing_best(s: xr.Dataset, problem: str = TEST1_STIFF) -> Side:
    """At Mach ratio 0.5 the n-scheme with equal spacing and no mass flux has the lowest blip of
    every scheme, layout and alpha_p, and the mass flux raises it."""
    best, arg = math.inf, None
    for sc in _values(s, "scheme"):
        for lay in _values(s, "layout"):
            for ap in _values(s, "alpha_p"):
                b = cell(s, "blip_P", problem, scheme=sc, layout=lay, alpha_p=ap)
                if math.isfinite(b) and b < best:
                    best, arg = b, (sc, lay, ap)
    n0 = cell(s, "blip_P", problem, scheme="n", layout="equal-spacing", alpha_p=0.0)
    n1 = cell(s, "blip_P", problem, scheme="n", layout="equal-spacing", alpha_p=FLUX)
    nums = {"blip n equal-spacing alpha_p 0": n0, f"blip n equal-spacing alpha_p {FLUX:g}": n1, "lowest blip": best}
    if arg is None or not _both(n0, n1):
        return Side(None, nums)
    nums["lowest is n equal-spacing alpha_p 0"] = float(arg == ("n", "equal-spacing", 0.0))
    return Side(arg == ("n", "equal-spacing", 0.0) and n1 > n0, nums)


def _failed(s: xr.Dataset, problem: str, **sel: Any) -> tuple[int, int]:
    """``(failed, ran)``: runs of ``problem`` at ``sel`` (over every other axis) by status."""
    if "status" not in s or problem not in s["problem"].values:
        return 0, 0
    st = s["status"].sel(problem=problem)
    st = st.sel({k: v for k, v in sel.items() if k in st.dims})
    vals = np.asarray(st.values).astype(str).ravel()
    return int(np.sum(vals == "failed")), int(np.sum(np.isin(vals, ("ok", "failed"))))


def shock_tube_needs_flux(s: xr.Dataset, problem: str = SHOCK_TUBE) -> Side:
    """Unequal masses (equal spacing) need the mass flux on the shock tube: some runs fail at
    ``alpha_p = 0`` and fewer with ``alpha_p = FLUX``."""
    f0, n0 = _failed(s, problem, layout="equal-spacing", alpha_p=0.0)
    f1, n1 = _failed(s, problem, layout="equal-spacing", alpha_p=FLUX)
    e0, m0 = _failed(s, problem, layout="equal-mass", alpha_p=0.0)
    nums = {"failed equal-spacing alpha_p 0": f0, "of": n0, f"failed equal-spacing alpha_p {FLUX:g}": f1,
            f"of ({FLUX:g})": n1, "failed equal-mass alpha_p 0": e0, "of (equal-mass)": m0}
    if n0 == 0 or n1 == 0:
        return Side(None, {k: float(v) for k, v in nums.items()})
    return Side(f0 > 0 and f1 < f0, {k: float(v) for k, v in nums.items()})


def momentum_vars(s: xr.Dataset) -> list[str]:
    """The linear-momentum drift scores of a summary: ``momentum_drift`` (1D; 2D: its ``x``
    component) and ``momentum_y_drift`` (2D)."""
    return [v for v in s.data_vars if v.startswith("momentum") and v.endswith("_drift")]


def _max_drift(s: xr.Dataset, schemes) -> float:
    out = math.nan
    for var in momentum_vars(s):
        da = s[var].sel(scheme=[x for x in schemes if x in _values(s, "scheme")])
        m = float(da.max(skipna=True)) if da.size else math.nan
        out = m if not math.isfinite(out) else max(out, m) if math.isfinite(m) else out
    return out


def momentum_round_off(s: xr.Dataset) -> Side:
    """m, n, v conserve momentum to round-off: the largest drift of any of their completed runs
    (every component) is below :data:`ROUND_OFF`."""
    m = _max_drift(s, CONSERVING)
    return Side(None if not math.isfinite(m) else m < ROUND_OFF, {"largest momentum drift (m, n, v)": m})


def traditional(s: xr.Dataset, problem: str = TEST1_PAPER) -> Side:
    """The traditional scheme (1D finding): momentum at round-off too, a larger L1_P than the
    best of m, n, v at the paper's setting (equal spacing, alpha_p FLUX), and failures on the
    shock tube without the mass flux."""
    drift = _max_drift(s, ("traditional",))
    l1t = cell(s, "L1_P", problem, scheme="traditional", layout="equal-spacing", alpha_p=FLUX)
    others = [cell(s, "L1_P", problem, scheme=sc, layout="equal-spacing", alpha_p=FLUX) for sc in CONSERVING]
    others = [o for o in others if math.isfinite(o)]
    best = min(others) if others else math.nan
    f0, n0 = _failed(s, find_problem(s, "test2") or SHOCK_TUBE, scheme="traditional", alpha_p=0.0)
    nums = {"momentum drift": drift, "L1_P traditional": l1t, "L1_P best of m, n, v": best,
            "L1_P traditional / best of m, n, v": l1t / best if _both(l1t, best) and best > 0 else math.nan,
            "test2 failures at alpha_p 0": float(f0), "of": float(n0)}
    if not (math.isfinite(drift) and _both(l1t, best)):
        return Side(None, nums)
    return Side(drift < ROUND_OFF and l1t > best and f0 > 0, nums)


@dataclass(frozen=True)
class Verdict:
    """A finding in 1D and in 2D: the claim, both sides, and whether it carries over."""

    key: str
    claim: str
    one: Side
    two: Side

    @property
    def carries_over(self) -> bool | None:
        """True when it holds in both, False when it holds in 1D but not in 2D, None otherwise."""
        if self.one.holds is None or self.two.holds is None:
            return None
        return bool(self.one.holds and self.two.holds) if self.one.holds else None


#: the findings, by key: (claim, function of a summary and a problem, the problem's base case and
#: Mach ratio; None: every problem)
FINDINGS: dict[str, tuple[str, Callable[..., Side], tuple[str, float | None] | None]] = {
    "mass-flux": ("the mass flux (alpha_p 0.3) removes the interface blip at little L1 cost (test1, Ma 2)",
                  mass_flux_blip, ("test1", 2.0)),
    "mach-0.5": ("at Mach ratio 0.5 the n-scheme with equal spacing is best without the mass flux (test1)",
                 n_equal_spacing_best, ("test1", 0.5)),
    "shock-tube": ("unequal masses (equal spacing) need the mass flux on the shock tube (test2)",
                   shock_tube_needs_flux, ("test2", None)),
    "momentum": ("the m-, n- and v-schemes conserve momentum to round-off", momentum_round_off, None),
    "traditional": ("the traditional scheme: momentum at round-off, a larger L1_P than m, n, v (test1, Ma 2), "
                    "failures on test2 without the mass flux", traditional, ("test1", 2.0)),
}


def answer(s1: xr.Dataset, s2: xr.Dataset) -> list[Verdict]:
    """Every finding of :data:`FINDINGS` on the 1D summary ``s1`` and the 2D summary ``s2`` (the
    problem of each found by its base case and Mach ratio, :func:`find_problem`)."""
    out = []
    for key, (claim, fn, where) in FINDINGS.items():
        if where is None:
            one, two = fn(s1), fn(s2)
        else:
            p1, p2 = find_problem(s1, *where), find_problem(s2, *where)
            one = fn(s1, p1) if p1 else Side(None)
            two = fn(s2, p2) if p2 else Side(None)
        out.append(Verdict(key, claim, one, two))
    return out


def pairs(s1: xr.Dataset, s2: xr.Dataset, where=(("test1", 2.0), ("test1", 0.5), ("test2", None),
                                                  ("test3", None))) -> list[tuple[str, str]]:
    """The ``(1D, 2D)`` problem labels of the same base case and Mach ratio in both summaries."""
    out = []
    for w in where:
        p1, p2 = find_problem(s1, *w), find_problem(s2, *w)
        if p1 and p2:
            out.append((p1, p2))
    return out


def lattice_noise(s1: xr.Dataset, s2: xr.Dataset, problems: Sequence[tuple[str, str]]) -> Side:
    """2D-only: lattice noise at interfaces. Per ``(1D, 2D)`` problem pair, scheme and layout at
    ``alpha_p = FLUX``, the ratio ``blip_2D / blip_1D``; holds (noise is a 2D effect) when the
    median ratio exceeds :data:`NOISE_FACTOR`."""
    ratios, nums = [], {}
    for p, p2 in problems:
        for sc in _values(s2, "scheme"):
            for lay in _values(s2, "layout"):
                b1 = cell(s1, "blip_P", p, scheme=sc, layout=lay, alpha_p=FLUX)
                b2 = cell(s2, "blip_P", p2, scheme=sc, layout=lay, alpha_p=FLUX)
                if _both(b1, b2) and b1 > 0:
                    ratios.append(b2 / b1)
                    nums[f"{p} {sc} {lay}"] = b2 / b1
    if not ratios:
        return Side(None, nums)
    med = float(np.median(ratios))
    nums.update({"median ratio": med, "largest ratio": float(max(ratios)), "settings": float(len(ratios))})
    return Side(med > NOISE_FACTOR, nums)


def equal_mass_lattices(s2: xr.Dataset, problems: Sequence[str]) -> Side:
    """2D-only: two equal-mass lattices of different spacing meet at the interface. Holds (the
    mismatch costs) when the best equal-mass blip exceeds the best equal-spacing blip, over the
    schemes and alpha_p, in every (2D) problem given."""
    nums, verdicts = {}, []
    for p in problems:
        best = {}
        for lay in ("equal-mass", "equal-spacing"):
            vals = [cell(s2, "blip_P", p, scheme=sc, layout=lay, alpha_p=ap)
                    for sc in _values(s2, "scheme") for ap in _values(s2, "alpha_p")]
            vals = [v for v in vals if math.isfinite(v)]
            best[lay] = min(vals) if vals else math.nan
            nums[f"{p} best blip {lay}"] = best[lay]
        if _both(best["equal-mass"], best["equal-spacing"]):
            verdicts.append(best["equal-mass"] > best["equal-spacing"])
    return Side(None if not verdicts else all(verdicts), nums)


def transverse_ratio(vx: np.ndarray, vy: np.ndarray) -> float:
    """``max|vy| / max|vx|`` of a planar run's particles (0 for a flow that stays 1D)."""
    ax = float(np.nanmax(np.abs(vx))) if np.size(vx) else math.nan
    return math.nan if not math.isfinite(ax) or ax == 0 else float(np.nanmax(np.abs(vy))) / ax


def transverse(ratios: Mapping[str, float]) -> Side:
    """2D-only: transverse instabilities of the planar runs (``label -> transverse_ratio`` at the
    final time); holds (instabilities appear) when any ratio exceeds :data:`TRANSVERSE`."""
    ok = {k: v for k, v in ratios.items() if math.isfinite(v)}
    if not ok:
        return Side(None, {})
    worst = max(ok, key=ok.get)
    return Side(ok[worst] > TRANSVERSE, {"largest max abs(vy) / max abs(vx)": ok[worst], "runs": float(len(ok)),
                                          f"runs above {TRANSVERSE:g}": float(sum(v > TRANSVERSE for v in ok.values())),
                                          "worst: " + worst: ok[worst]})


# --------------------------------------------------------------------------------------------
# The 2D standard problems (studies/standard2d.yaml): 2D-only findings on one summary
# --------------------------------------------------------------------------------------------

#: "the shock where it should be": a blast's shock radius within this many smoothing lengths
SHOCK_H = 2.0


def _status(s: xr.Dataset, problem: str, **sel: Any) -> str:
    """``ok``, ``failed`` or ``missing`` of one cell (the axes not named as :func:`cell` takes them)."""
    if "status" not in s or problem not in s["problem"].values:
        return "missing"
    da = s["status"].sel(problem=problem)
    for dim in list(da.dims):
        if dim in sel:
            if sel[dim] not in da[dim].values:
                return "missing"
            da = da.sel({dim: sel[dim]})
        elif dim == "alpha_e" and 0.0 in da[dim].values:
            da = da.sel(alpha_e=0.0)
        else:  # another axis: the value of the cell that ran, if any
            vals = np.asarray(da.values).astype(str)
            ran = np.isin(vals, ("ok", "failed")).any(axis=tuple(i for i, d in enumerate(da.dims) if d != dim))
            da = da.isel({dim: int(np.argmax(ran))})
    return str(da.values.item())


def _layouts(s: xr.Dataset, problem: str | None = None) -> list[str | None]:
    """The layouts of ``s`` (``[None]`` without a layout axis); with ``problem``, those it ran in."""
    lays = _values(s, "layout")
    if not lays:
        return [None]
    if problem is None or "status" not in s or problem not in s["problem"].values:
        return lays
    st = s["status"].sel(problem=problem)
    ran = [lay for lay in lays if np.isin(np.asarray(st.sel(layout=lay).values).astype(str), ("ok", "failed")).any()]
    return ran or lays


def blast_flux_worth(s: xr.Dataset, problem: str) -> Side:
    """The mass flux is safe on a blast (Sedov, Noh): per scheme and layout with a completed run
    at ``alpha_p = 0``, the run at ``FLUX`` completes, its ``L1_P`` is at most
    :data:`LITTLE_COST` times that at 0, and (where scored) its shock lies within :data:`SHOCK_H`
    smoothing lengths of the exact radius; holds when it does in most settings."""
    nums: dict[str, float] = {}
    hits = total = 0
    layouts = _layouts(s, problem)
    for sc in _values(s, "scheme"):
        for lay in layouts:
            at = {"scheme": sc, **({"layout": lay} if lay else {})}
            if _status(s, problem, alpha_p=0.0, **at) != "ok":
                continue
            total += 1
            tag = f"{sc} {lay}" if lay and len(layouts) > 1 else sc
            if _status(s, problem, alpha_p=FLUX, **at) != "ok":
                nums[f"failed at alpha_p {FLUX:g}: {tag}"] = 1.0
                continue
            l0, l1 = (cell(s, "L1_P", problem, alpha_p=a, **at) for a in (0.0, FLUX))
            off = cell(s, "sedov_shock_offset_h", problem, alpha_p=FLUX, **at)
            nums[f"L1_P ratio {tag}"] = l1 / l0 if _both(l0, l1) and l0 > 0 else math.nan
            if math.isfinite(off):
                nums[f"shock offset / h {tag} (alpha_p {FLUX:g})"] = off
                nums[f"shock offset / h {tag} (alpha_p 0)"] = cell(s, "sedov_shock_offset_h", problem, alpha_p=0.0, **at)
            shock_ok = not math.isfinite(off) or abs(off) <= SHOCK_H
            hits += bool(_both(l0, l1) and l1 <= LITTLE_COST * l0 and shock_ok)
    nums.update({"settings": float(total), "settings where it holds": float(hits)})
    return Side(None if total == 0 else hits > total / 2, nums)


def square_n_advantage(s: xr.Dataset, problem: str) -> Side:
    """The n-scheme's interface advantage on the square: its lowest edge blip (over layouts and
    ``alpha_p``, ``alpha_e = 0``) is the lowest of every scheme's, or at round-off (below
    :data:`ROUND_OFF`: a tie with any other scheme there); the numbers add each scheme's best
    blip and its ``square_shape_error`` at that setting."""
    nums: dict[str, float] = {}
    best: dict[str, float] = {}
    for sc in _values(s, "scheme"):
        low, shape = math.inf, math.nan
        for lay in _layouts(s):
            for ap in _values(s, "alpha_p"):
                at = {"scheme": sc, "alpha_p": ap, **({"layout": lay} if lay else {})}
                b = cell(s, "blip_P", problem, **at)
                if math.isfinite(b) and b < low:
                    low, shape = b, cell(s, "square_shape_error", problem, **at)
        if math.isfinite(low):
            best[sc] = low
            nums.update({f"lowest blip {sc}": low, f"shape error there {sc}": shape})
    if "n" not in best or len(best) < 2:
        return Side(None, nums)
    nums["n's lowest blip / the others' lowest"] = best["n"] / min(v for k, v in best.items() if k != "n")
    return Side(best["n"] <= min(best.values()) or best["n"] < ROUND_OFF, nums)


#: the 2D-only findings of the standard problems: (claim, function, the problem's base case)
STANDARD_FINDINGS: dict[str, tuple[str, Callable[..., Side], str]] = {
    "sedov-flux": (f"the mass flux (alpha_p {FLUX:g}) is still worth it in a 2D blast: on the Sedov-Taylor blast "
                   f"every scheme completes with L1_P within {LITTLE_COST:g}x of alpha_p 0 and its shock within "
                   f"{SHOCK_H:g} h", blast_flux_worth, "sedov"),
    "noh-flux": (f"the same on Noh's implosion (completes, L1_P within {LITTLE_COST:g}x of alpha_p 0)",
                 blast_flux_worth, "noh"),
    "square-flux": (f"the mass flux (alpha_p {FLUX:g}) removes the square's edge blip at little L1 cost",
                    mass_flux_blip, "square"),
    "square-n": ("the n-scheme's interface advantage is still there on the square (the lowest edge blip)",
                 square_n_advantage, "square"),
}


def standard_answer(s: xr.Dataset) -> list[tuple[str, str, Side]]:
    """``(key, claim, side)`` of every :data:`STANDARD_FINDINGS` entry on a summary of the
    standard problems (a problem not in it: ``Side(None)``)."""
    out = []
    for key, (claim, fn, base) in STANDARD_FINDINGS.items():
        p = find_problem(s, base)
        out.append((key, claim, fn(s, p) if p else Side(None)))
    return out
