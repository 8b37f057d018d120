"""The conclusions the paper-figure captions state, computed from the reproduced numbers.

Each caption of ``results/figures/README.md`` says what the paper reported and what this
reproduction shows. The judgements in it (is momentum conserved to round-off, does the mass
flux lower the blip, is the energy drift within the paper's 1e-7, at which order does a drift
fall with dt or N, is a loss of the size of the paper's 0.2 %) are made here, by small functions
with their thresholds named, and tested (tests/test_captions.py); the figure modules only
format them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

#: the paper's reported variation of the traditional schemes' momentum (0.2 %)
PAPER_TRAD_MOMENTUM = 2e-3
#: the paper's Fig. 6 claim: momentum and energy conserved to 1e-7
PAPER_CONSERVATION = 1e-7
#: a relative momentum variation above this counts as "not conserved" (round-off is ~1e-14)
NOT_CONSERVED = 1e-6
#: below this a relative momentum variation is round-off (sums of ~1e3 terms of size ~1)
ROUND_OFF = 1e-12
#: an exactly antisymmetric pair force leaves the momentum at round-off: below this, it does
ANTISYMMETRIC = 1e-10
#: a kdk energy drift below this is "close to the paper's figure" (a second-order integrator)
KDK_CLOSE = 1e-6
#: slack on "first order": a fitted order up to this is not above first order
FIRST_ORDER = 1.05


def g(v: float | None) -> str:
    """A number as the captions print it (3 significant digits; ``n/a`` if not finite)."""
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.3g}"


def blip_factor(with_flux: float, without: float) -> float:
    """How many times the mass flux lowers the interface blip: ``without / with_flux``
    (below 1: it raises it); NaN when either is missing or ``with_flux <= 0``."""
    if not (math.isfinite(with_flux) and math.isfinite(without)) or with_flux <= 0:
        return math.nan
    return without / with_flux


def flux_effect_text(with_flux: float, without: float) -> str:
    """The caption's sentence on the mass flux's effect on the blip (:func:`blip_factor`)."""
    r = blip_factor(with_flux, without)
    if math.isnan(r):
        return "the blip comparison is not available"
    if r >= 1:
        return f"the mass flux lowers the interface blip {r:.2g}-fold ({g(without)} -> {g(with_flux)})"
    return f"the mass flux RAISES the interface blip {1 / r:.2g}-fold ({g(without)} -> {g(with_flux)})"


def first_is_lower(a: float, b: float) -> bool:
    """Whether score ``a`` is below score ``b`` (False when either is missing)."""
    return math.isfinite(a) and math.isfinite(b) and a < b


def order_from_ratio(coarse: float, fine: float, factor: float) -> float:
    """The order ``p`` with ``coarse / fine = factor**p`` (a quantity at a step or spacing
    ``factor`` times larger); NaN unless both are finite and positive."""
    if not (math.isfinite(coarse) and math.isfinite(fine)) or coarse <= 0 or fine <= 0:
        return math.nan
    return math.log(coarse / fine) / math.log(factor)


def onset_time(t: np.ndarray, rel: np.ndarray, threshold: float = NOT_CONSERVED) -> float:
    """The first time ``|rel|`` exceeds ``threshold`` (NaN if it never does)."""
    big = np.nonzero(np.abs(np.asarray(rel)) > threshold)[0]
    return float(np.asarray(t)[big[0]]) if big.size else math.nan


def within_order_of_magnitude(lo: float, hi: float, ref: float) -> bool:
    """Whether every value from ``lo`` to ``hi`` lies within a factor of 10 of ``ref``."""
    return 0.1 * ref <= lo and hi <= 10 * ref


@dataclass(frozen=True)
class Conservation:
    """The Fig. 6 judgements: momentum at round-off; energy within the paper's 1e-7; and,
    when a kdk run is given, whether its drift is close to the paper's figure."""

    momentum_round_off: bool
    energy_within_paper: bool
    kdk_close: bool | None


def conservation(m: float, e: float, e_kdk: float = math.nan) -> Conservation | None:
    """Judge the relative momentum ``m`` and energy ``e`` variations (None if not finite)."""
    if not (math.isfinite(m) and math.isfinite(e)):
        return None
    return Conservation(m < ROUND_OFF, e <= PAPER_CONSERVATION,
                        None if not math.isfinite(e_kdk) else e_kdk < KDK_CLOSE)


def conservation_text(m: float, e: float, e_kdk: float = math.nan, half_ratio: float = math.nan) -> str:
    """Fig. 6's verdict sentences (:func:`conservation`); ``half_ratio``: the drift at dt0 over
    the drift at dt0/2."""
    c = conservation(m, e, e_kdk)
    if c is None:
        return ""
    parts = ["Momentum is conserved to round-off, as the paper says." if c.momentum_round_off else
             f"Momentum varies by {g(m)}, above round-off."]
    if c.energy_within_paper:
        parts.append(f"Energy varies by {g(e)}, within the paper's 1e-7.")
    else:
        parts.append(f"Energy varies by {g(e)}, NOT within the paper's 1e-7: the printed integrator is first order "
                     "in energy" + (f" (halving dt divides the drift by {half_ratio:.2f}, beyond (b))"
                                    if math.isfinite(half_ratio) else "") + ".")
        if c.kdk_close is not None:
            parts.append(f"With `kdk` the same run drifts by {g(e_kdk)}"
                         + (", close to the paper's figure, which suggests the paper's runs used a second-order "
                            "leapfrog rather than eqs. 28-31 as printed." if c.kdk_close else "."))
    return " ".join(parts)


def antisymmetric_conserves(trad: float) -> bool:
    """Whether the traditional scheme's momentum variation ``trad`` is round-off: the paper's
    0.2 % is then refuted for the scheme as written (its averaged gradient is antisymmetric)."""
    return math.isfinite(trad) and trad < ANTISYMMETRIC


def signed_equals_absolute(trad_abs: float, m_abs: float) -> bool:
    """Whether ``sum m|v|`` stays at round-off for both schemes (no velocity changes sign, so
    it is the signed momentum and cannot explain the paper's 0.2 % either)."""
    return math.isfinite(trad_abs) and math.isfinite(m_abs) and max(trad_abs, m_abs) < ANTISYMMETRIC


@dataclass(frozen=True)
class Convergence:
    """The convergence figure's judgements over its fitted ``(p(L1_P), p(L1_rho))`` pairs."""

    lowest: float
    highest: float
    above_first_order: bool
    density_slower: int
    settings: int


def convergence(pairs: Sequence[tuple[float, float]]) -> Convergence | None:
    """Judge the fitted orders: range of the pressure orders, whether any is above first
    order (beyond :data:`FIRST_ORDER`), in how many settings density converges more slowly."""
    ok = [(p, r) for p, r in pairs if math.isfinite(p) and math.isfinite(r)]
    if not ok:
        return None
    ps = [p for p, _ in ok]
    return Convergence(min(ps), max(ps), max(ps) > FIRST_ORDER, sum(r < p for p, r in ok), len(ok))


def convergence_text(pairs: Sequence[tuple[float, float]]) -> str:
    """The convergence caption's verdict sentence (:func:`convergence`)."""
    c = convergence(pairs)
    if c is None:
        return ""
    text = f" The pressure orders lie in [{c.lowest:.2f}, {c.highest:.2f}]"
    text += " (some ABOVE first order: check the fits)" if c.above_first_order else " (none above first order)"
    return text + (f"; density converges more slowly than pressure in {c.density_slower} of {c.settings} settings "
                   "(consistent with contacts, which carry density but no pressure jumps, staying more smeared than shocks).")
