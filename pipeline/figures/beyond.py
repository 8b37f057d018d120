"""The figures beyond the paper, drawn from the runs of ``studies/paper.yaml``:

- (a) :func:`beyond_momentum`: the traditional scheme's momentum against the m-scheme's, and a
  non-conservative own-h variant of it (the paper's "0.2 %" claim);
- (b) :func:`beyond_energy`: energy drift of the paper's integrator against kdk, dt0 and dt0/2;
- (c) :func:`beyond_convergence`: the convergence study's figure (``studies/convergence.yaml``).

The judgements the captions state come from :mod:`.captions`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from . import captions as cap_
from .captions import PAPER_TRAD_MOMENTUM, g
from .common import Drawn
from .paper import _series
from .store import OWN_GROUP, PAPER_INTEGRATOR, RunStore
from .study import convergence

#: |J - J0| is exactly 0 at t = 0 (and at times for round-off): shown at this floor
_FLOOR = 1e-17
#: the schemes of docs/equations.md of beyond (a): (run, label)
_PAIRS = (("fig1_top", "m, equal mass"), ("trad_equal_mass", "traditional, equal mass"),
          ("fig1_bottom", "m, equal spacing"), ("trad_equal_spacing", "traditional, equal spacing"),
          ("trad_equal_spacing_hbar", "traditional, equal spacing, G(hbar)"))
#: the own-h variant of beyond (a): (layout, label, colour)
_OWN = (("equal-mass", "own h, equal mass", "k"), ("equal-spacing", "own h, equal spacing", "C6"))


def _own_name(layout: str, integrator: str, refine: int) -> str:
    """The key of an own-h run in a figure's numbers: ``trad_own_<layout>[_kdk][_r<refine>]``."""
    return (f"trad_own_{layout.replace('-', '_')}" + ("" if integrator == PAPER_INTEGRATOR else f"_{integrator}")
            + ("" if refine == 1 else f"_r{refine}"))


def _own_summary(store: RunStore) -> tuple[dict[str, float], list[str]]:
    """Numbers of the own-h traditional runs present: max |J-J0|/J0, its value at t_end, the
    time it first exceeds :data:`captions.NOT_CONSERVED`; and caption fragments per (layout,
    integrator)."""
    nums: dict[str, float] = {}
    parts: list[str] = []
    for lay in ("equal-mass", "equal-spacing"):
        for integ in (PAPER_INTEGRATOR, "kdk"):
            vals = []
            for ref in store.group_values(OWN_GROUP, "refine"):
                run, name = store.own(lay, integ, ref), _own_name(lay, integ, ref)
                if not store.has(run):
                    continue
                ds = store.run(run)
                if ds.attrs.get("status") != "ok":
                    vals.append(f"refine {ref}: failed")
                    continue
                t, r = _series(ds, "momentum")
                nums[f"{name}.J_rel_max"] = float(np.max(np.abs(r)))
                nums[f"{name}.J_rel_end"] = float(r[-1])
                nums[f"{name}.t_onset"] = cap_.onset_time(t, r)
                vals.append(f"{g(nums[f'{name}.J_rel_max'])} (refine {ref})")
            if vals:
                parts.append(f"{lay}, `{integ}`: " + ", ".join(vals))
    return nums, parts


def _momentum_panels(store: RunStore, axs, pairs, own) -> dict[str, float]:
    """Draw the three panels of beyond (a); the maxima of the schemes' (docs/equations.md) variations."""
    nums: dict[str, float] = {}
    for k, (name, label) in enumerate(pairs):
        ds = store.run(name)
        t, r = _series(ds, "momentum")
        axs[0].plot(t, np.maximum(np.abs(r), _FLOOR), "-", lw=1, color=f"C{k}", label=label)
        nums[f"{name}.J_rel_max"] = float(np.max(np.abs(r)))
        if "abs_momentum" in ds:
            t, ra = _series(ds, "abs_momentum")
            axs[2].plot(t, ra, "-", lw=1, color=f"C{k}", label=label)
            nums[f"{name}.absJ_rel_max"] = float(np.max(np.abs(ra)))
    # the own-h variant: log panel (refine 1, both integrators) and a signed panel in per cent
    for lay, label, color in own:
        for integ, style, lab in ((PAPER_INTEGRATOR, "-", f"`{PAPER_INTEGRATOR}`"), ("kdk", "--", "`kdk`")):
            if not store.has(store.own(lay, integ, 1)):
                continue
            t, r = _series(store.run(store.own(lay, integ, 1)), "momentum")
            axs[0].plot(t, np.maximum(np.abs(r), _FLOOR), style, lw=1, color=color,
                        label=f"trad., {label}, {lab} (not conservative)")
            for ref, alpha in zip(store.group_values(OWN_GROUP, "refine"), (1.0, 0.7, 0.45)):
                if not store.has(store.own(lay, integ, ref)):
                    continue
                t, r = _series(store.run(store.own(lay, integ, ref)), "momentum")
                axs[1].plot(t, 100.0 * r, style, lw=1, color=color, alpha=alpha,
                            label=f"{label}, {lab}, refine {ref}")
    return nums


def _momentum_axes(axs, has_own: bool) -> None:
    """Scales, reference lines, labels and titles of the three panels of beyond (a)."""
    axs[0].axhline(PAPER_TRAD_MOMENTUM, color="0.4", ls=":", lw=0.9)
    axs[0].set_yscale("log")
    axs[0].set_ylim(_FLOOR / 2, 1.0)
    axs[0].set_ylabel(r"$|J-J_0|/J_0$, $J=\sum m v$")
    axs[0].legend(fontsize=6, ncol=2, loc="center left", framealpha=0.9)
    axs[0].set_title("test1: momentum, m-scheme against traditional (dotted: the paper's 0.2 %)", fontsize=9)
    for y in (100 * PAPER_TRAD_MOMENTUM, -100 * PAPER_TRAD_MOMENTUM):
        axs[1].axhline(y, color="0.4", ls=":", lw=0.9)
    axs[1].axhline(0.0, color="0.8", lw=0.6)
    axs[1].set_ylabel(r"$(J-J_0)/J_0$ (%)")
    axs[1].set_title("traditional with each particle's own h, G_ij(h_i) (not the scheme of docs/equations.md; dashed: kdk)",
                     fontsize=9)
    if has_own:
        axs[1].legend(fontsize=6, ncol=2)
    else:
        axs[1].text(0.5, 0.5, "no own-h runs", transform=axs[1].transAxes, ha="center", fontsize=8)
    axs[2].set_ylabel(r"$(A-A_0)/A_0$, $A=\sum m|v|$")
    axs[2].ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    axs[2].set_xlabel("t")
    axs[2].set_title("the paper's printed J = sum m|v| (the schemes of docs/equations.md)", fontsize=9)


def _momentum_verdict(nums: dict[str, float]) -> str:
    """The part of beyond (a)'s finding on the schemes of docs/equations.md: the verdict on the 0.2 % and why."""
    tr = max(nums.get("trad_equal_mass.J_rel_max", math.nan), nums.get("trad_equal_spacing.J_rel_max", math.nan))
    mm = max(nums.get("fig1_top.J_rel_max", math.nan), nums.get("fig1_bottom.J_rel_max", math.nan))
    ta = max(nums.get("trad_equal_mass.absJ_rel_max", math.nan), nums.get("trad_equal_spacing.absJ_rel_max", math.nan))
    ma = max(nums.get("fig1_top.absJ_rel_max", math.nan), nums.get("fig1_bottom.absJ_rel_max", math.nan))
    if cap_.antisymmetric_conserves(tr):
        verdict = ("REFUTED for the traditional scheme as specified: its signed momentum is conserved to round-off "
                   f"(max |J-J0|/J0 = {g(tr)}; m-scheme {g(mm)}), because its averaged gradient "
                   "Gbar_ij = (G_ij(h_i)+G_ij(h_j))/2 (and G_ij(hbar)) is antisymmetric in i and j, so the pair forces "
                   "cancel exactly, whatever h_i and h_j are")
    else:
        verdict = f"CONFIRMED: the traditional scheme's momentum varies by {g(tr)} (m-scheme {g(mm)})"
    if cap_.signed_equals_absolute(ta, ma):
        why = (f"The paper's printed J = sum m|v| does not explain the 0.2 % either: no velocity changes sign in "
               f"test1, so sum m|v| = sum m v here and it varies by {g(ta)} (traditional) and {g(ma)} (m-scheme)")
    else:
        why = (f"The sum m|v| (the paper's printed J) varies by {g(ta)} (traditional) and {g(ma)} (m-scheme): it is "
               "not a conserved quantity for any scheme, since velocities change sign")
    return f"{verdict}. {why}"


def _own_text(store: RunStore, own, nums: dict[str, float]) -> str:
    """The own-h part of beyond (a)'s finding (empty without own-h runs); adds the refine orders
    to ``nums``."""
    own_nums, own_parts = _own_summary(store)
    nums.update(own_nums)
    if not own_parts:
        return ""
    labels = {_own_name(lay, PAPER_INTEGRATOR, 1): lab for lay, lab, _ in own}
    base = [own_nums.get(f"{n}.J_rel_max", math.nan) for n in labels]
    lo, hi = min(base, default=math.nan), max(base, default=math.nan)
    size = ("the order of magnitude of the paper's 0.2 %" if cap_.within_order_of_magnitude(lo, hi, PAPER_TRAD_MOMENTUM)
            else "NOT the order of magnitude of the paper's 0.2 %")
    ratio = f"{lo / PAPER_TRAD_MOMENTUM:.1f}-{hi / PAPER_TRAD_MOMENTUM:.1f} times it at refine 1, `{PAPER_INTEGRATOR}`"
    ends = "; ".join(f"{labels[n]}: {own_nums[f'{n}.J_rel_end']:+.3g}" for n in labels if f"{n}.J_rel_end" in own_nums)
    onset = ", ".join(f"{g(own_nums[f'{n}.t_onset'])} ({labels[n]})" for n in labels
                      if math.isfinite(own_nums.get(f"{n}.t_onset", math.nan)))
    fine = max(store.group_values(OWN_GROUP, "refine"))
    conv = []
    for n in labels:
        a, b = own_nums.get(f"{n}.J_rel_max", math.nan), own_nums.get(f"{n}_r{fine}.J_rel_max", math.nan)
        p = cap_.order_from_ratio(a, b, fine)
        if math.isfinite(p):
            nums[f"{n}.refine_order"] = p
            conv.append(f"x{b / a:.2f}, order {p:.2f} in N, {labels[n].removeprefix('own h, ')}")
    conv_text = (f" (refine 1 to {fine}: " + "; ".join(conv) + ")") if conv else ""
    return (
        " A common traditional implementation that is NOT the scheme of docs/equations.md, each particle's own smoothing length "
        "in its own equations (`gradient_average: own`: dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) G_ij(h_i), "
        "drho_i/dt = sum_j m_j v_ij G_ij(h_i)), does not conserve momentum (its pair forces cancel only where "
        "h_i = h_j): max |J-J0|/J0 = " + "; ".join(own_parts)
        + f". That is {size} ({ratio}), but it is not a fluctuation: J stays at round-off while the impact at "
        "x = 0.6 is mirror-symmetric (the errors of its two shocks, across which h jumps, cancel), leaves it "
        f"(> {cap_.NOT_CONSERVED:g}) at t = {onset}, as the right shock reaches the x = 0.8 interface (exactly at t = 0.156) "
        f"and the symmetry breaks, and then drifts one way (J(0.4)/J0 - 1 = {ends}). It hardly depends on the "
        f"integrator and hardly falls with resolution{conv_text}: the error sits in the few particles across "
        "each jump of h, whose force per pair does not shrink with the spacing. So the paper's 0.2 % is "
        "consistent in size with a non-conservative own-h traditional code, not with the traditional scheme it "
        "writes down; that its code did this is our inference, not verified"
    )


def beyond_momentum(store: RunStore) -> Drawn:
    """Beyond the paper (a): momentum drift against time, traditional against m-scheme, test1,
    and the traditional scheme with each particle's own h (not the scheme of docs/equations.md, not conservative)."""
    store.require("fig1_top", "trad_equal_mass", "fig1_bottom", "trad_equal_spacing")
    pairs = [p for p in _PAIRS if store.has(p[0])]
    own = [o for o in _OWN if store.has(store.own(o[0], PAPER_INTEGRATOR, 1))]
    fig = Figure(figsize=(7.5, 8.2), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    nums = _momentum_panels(store, axs, pairs, own)
    _momentum_axes(axs, bool(own))
    finding = _momentum_verdict(nums)
    own_text = _own_text(store, own, nums)
    cap = (
        "**Beyond the paper (a)** — test1, t = 0.4, alpha_p = 0.3: relative variation of the signed momentum "
        "J = sum m v (top, log scale: |J-J0|/J0, exact zeros shown at 1e-17), m-scheme against the traditional "
        f"scheme (docs/equations.md, h evolved), both layouts, integrator `{PAPER_INTEGRATOR}`; middle: (J-J0)/J0 "
        "in per cent for the traditional scheme with each particle's own h (not the scheme of docs/equations.md; `paper` solid, "
        "`kdk` dashed; lighter: refine 2, 4); bottom: A = sum m |v| (the quantity the paper's text calls J).\n\n"
        "*Paper:* traditional schemes' momentum fluctuates at 0.2 % of its original value, the variational schemes "
        "conserve it to machine precision.\n\n"
        f"*This reproduction:* {finding}.{own_text}."
    )
    return Drawn(fig, cap, nums)


#: beyond (b): (panel title, [(run, label)]) and the (dt0, dt0/2) pairs whose order is fitted
_ENERGY_SETS = (("test3, n, equal spacing", (("fig5", "paper, dt0"), ("paper_fig5_half_dt", "paper, dt0/2"),
                                             ("kdk_fig5", "kdk, dt0"), ("kdk_fig5_half_dt", "kdk, dt0/2"))),
                ("test1, m, equal mass", (("fig1_top", "paper, dt0"), ("paper_fig1_top_half_dt", "paper, dt0/2"),
                                          ("kdk_fig1_top", "kdk, dt0"), ("kdk_fig1_top_half_dt", "kdk, dt0/2"))))
_DT_PAIRS = (("fig5", "paper_fig5_half_dt", "paper, test3"), ("kdk_fig5", "kdk_fig5_half_dt", "kdk, test3"),
             ("fig1_top", "paper_fig1_top_half_dt", "paper, test1"),
             ("kdk_fig1_top", "kdk_fig1_top_half_dt", "kdk, test1"))


def beyond_energy(store: RunStore) -> Drawn:
    """Beyond the paper (b): energy drift against time, paper integrator against kdk, dt0 and dt0/2."""
    store.require("fig5", "kdk_fig5")
    fig = Figure(figsize=(7.5, 5.6), layout="constrained")
    axs = fig.subplots(len(_ENERGY_SETS), 1)
    nums: dict[str, float] = {}
    for ax, (title, runs) in zip(axs, _ENERGY_SETS):
        for k, (name, label) in enumerate(runs):
            if not store.has(name):
                continue
            ds = store.run(name)
            t, r = _series(ds, "total_energy", relative_to="scale")
            ax.plot(t, np.abs(r), "-" if "paper" in label else "--", lw=1, color=f"C{k // 2}",
                    alpha=1.0 if "dt0/2" not in label else 0.6, label=label)
            nums[f"{name}.energy_drift"] = float(np.max(np.abs(r)))
        ax.set_yscale("log")
        ax.set_ylabel(r"$|E-E_0| / \max\sum m(v^2/2+|e|)$", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, ncol=2)
    axs[-1].set_xlabel("t")
    lines = []
    for base, half, lab in _DT_PAIRS:
        a, b = nums.get(f"{base}.energy_drift", math.nan), nums.get(f"{half}.energy_drift", math.nan)
        p = cap_.order_from_ratio(a, b, 2.0)
        if math.isfinite(p):
            nums[f"{lab}.dt_order"] = p
            lines.append(f"{lab}: drift {g(a)} at dt0, {g(b)} at dt0/2 (order {p:.2f} in dt)")
        elif math.isfinite(a):
            lines.append(f"{lab}: drift {g(a)} at dt0")
    cap = (
        "**Beyond the paper (b)** — energy drift |E(t)-E(0)| / max_t sum m(v^2/2+|e|) against time for the paper's "
        "integrator (eqs. 28-31 as printed, both half kicks with the rates at step k) and kick-drift-kick leapfrog "
        "(`kdk`), each at dt0 = 1e-4 and dt0/2.\n\n"
        "*Paper:* energy is conserved less accurately than momentum because its integration is first order.\n\n"
        "*This reproduction:* " + "; ".join(lines) + ". The equations (docs/equations.md) predict a kdk drift of about 2e-6 falling as dt^2."
    )
    return Drawn(fig, cap, nums)


def beyond_convergence(store: RunStore) -> Drawn | None:
    """Beyond the paper (c): the convergence study's figure (results/convergence), if aggregated."""
    if store.convergence_dir is None or not (Path(store.convergence_dir) / "summary.nc").is_file():
        return None
    with xr.open_dataset(Path(store.convergence_dir) / "summary.nc") as s:
        s = s.load()
    fig = convergence(s)
    if fig is None:
        return None
    lines: list[str] = []
    pairs: list[tuple[float, float]] = []
    if "order_L1_P" in s:
        others = [d for d in s["order_L1_P"].dims]
        st = s[["order_L1_P", "order_L1_rho"]].stack(cell=others)
        for i in range(st.sizes["cell"]):
            c = st.isel(cell=i)
            p, pr = float(c["order_L1_P"]), float(c["order_L1_rho"])
            if math.isfinite(p):
                lab = ", ".join(str(c[d].item()) for d in others if d in ("case", "scheme", "layout"))
                lines.append(f"{lab}: p(L1_P) = {p:.2f}, p(L1_rho) = {g(pr)}")
                pairs.append((p, pr))
    cap = (
        "**Beyond the paper (c)** — convergence of L1_P and L1_rho with the particle count over refine = 1, 2, 4, 8 "
        "(dt = dt0/refine) for the settings of studies/convergence.yaml; p is the order in L1 ~ N^-p.\n\n"
        "*Expected:* with shocks and contacts in the solution, L1 errors converge at most at first order "
        "(p <= 1).\n\n"
        "*This reproduction:* " + ("; ".join(lines) if lines else "no fitted order (too few completed levels)") + "."
        + cap_.convergence_text(pairs)
    )
    return Drawn(fig, cap, {})
