"""The paper's Figs. 1-6, drawn from the runs of ``studies/paper.yaml`` (:class:`RunStore`).

Each function takes the store and returns a :class:`Drawn`: the figure (particles as markers,
the exact solution as a line, insets near the interface) and its caption with the reproduced
numbers; the judgements the captions state come from :mod:`.captions`.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import metrics
from .captions import conservation_text, first_is_lower, flux_effect_text, g
from .common import LABEL, Drawn
from .store import PAPER_INTEGRATOR, RunStore


def _final(ds: xr.Dataset) -> xr.Dataset:
    return ds.isel(time=-1)


def _exact_line(ax, exact, q: str, xlim: tuple[float, float] | None = None, n: int = 4001) -> None:
    if exact is None:
        return
    a, b = exact.domain
    if xlim is not None:
        a, b = max(a, xlim[0]), min(b, xlim[1])
    xs = np.linspace(a, b, n)
    ax.plot(xs, np.asarray(exact.sample(xs)[q], dtype=float), "k-", lw=0.9, label="exact", zorder=3)


def _particles(ax, ds: xr.Dataset, q: str, xlim=None, **kw) -> None:
    f = _final(ds)
    x = np.asarray(f["x"], dtype=float)
    y = np.asarray(f[q], dtype=float)
    if xlim is not None:
        sel = (x >= xlim[0]) & (x <= xlim[1])
        x, y = x[sel], y[sel]
    style = dict(marker="o", ms=2.2, ls="none", mfc="none", mew=0.6, color="C0")
    style.update(kw)
    ax.plot(x, y, zorder=2, **style)


def _profile_row(axs, store: RunStore, name: str, quantities: Sequence[str], title: str) -> None:
    ds = store.run(name)
    ex = store.exact(name)
    case = store.config(name).case
    xlim = case.window
    for ax, q in zip(axs, quantities):
        _particles(ax, ds, q, xlim=xlim, label="SPH")
        _exact_line(ax, ex, q, xlim=xlim)
        ax.set_ylabel(LABEL[q])
        ax.set_xlabel("x")
        if xlim is not None:
            ax.set_xlim(*xlim)
    t = float(ds["time"].values[-1])
    status = "" if ds.attrs.get("status") == "ok" else " (FAILED)"
    axs[0].set_title(f"{title}, t = {t:.2f}{status}", fontsize=9, loc="left")


#: inset positions (axes fractions) in the headroom :func:`_headroom` makes above the data
INSET_ONE = (0.36, 0.6, 0.61, 0.37)
INSET_LEFT = (0.06, 0.6, 0.42, 0.37)
INSET_RIGHT = (0.56, 0.6, 0.42, 0.37)


def _headroom(ax, frac: float = 1.0) -> None:
    """Extend the y range upwards so that insets sit above the data, never over it."""
    if getattr(ax, "_pipeline_headroom", False):
        return
    y0, y1 = ax.get_ylim()
    ticks = [t for t in ax.get_yticks() if y0 <= t <= y1]  # no tick labels beside the insets
    ax.set_ylim(y0, y1 + frac * (y1 - y0))
    ax.set_yticks(ticks)
    ax._pipeline_headroom = True


def _inset(ax, store: RunStore, name: str, q: str, centre: float, half: float, where=INSET_ONE,
           label: str = "", color: str = "C3"):
    ds = store.run(name)
    ex = store.exact(name)
    _headroom(ax)
    ins = ax.inset_axes(list(where))
    lim = (centre - half, centre + half)
    _particles(ins, ds, q, xlim=lim, color=color, ms=2.0)
    _exact_line(ins, ex, q, xlim=lim)
    ins.set_xlim(*lim)
    ins.tick_params(labelsize=6)
    if label:
        ins.text(0.03, 0.95, label, transform=ins.transAxes, fontsize=6, va="top", ha="left",
                 bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0))
    return ins


def _interface_at(store: RunStore, name: str) -> float:
    ex = store.exact(name)
    case = store.config(name).case
    if ex is None or case.blip_interface is None:
        return case.blip_interface if case.blip_interface is not None else 0.5 * sum(case.domain)
    return float(ex.interface_position(case.blip_interface))


def _scoreline(store: RunStore, name: str) -> str:
    s = store.scores(name)
    if s["status"] != "ok":
        return f"failed ({s['failure']})"
    return (f"L1_P = {g(s['L1_P'])}, L1_rho = {g(s['L1_rho'])}, L1_v = {g(s['L1_v'])}, blip_P = {g(s['blip_P'])}, "
            f"momentum drift {g(s['momentum_drift'])}, energy drift {g(s['energy_drift'])}")


def _profile_fig(store: RunStore, rows: Sequence[tuple[str, str]], quantities: Sequence[str],
                 insets: Mapping[str, Sequence[tuple[str, str, tuple]]] = ()) -> Figure:
    fig = Figure(figsize=(3.3 * len(quantities), 2.7 * len(rows) + 0.3), layout="constrained")
    axs = fig.subplots(len(rows), len(quantities), squeeze=False)
    for i, (name, title) in enumerate(rows):
        _profile_row(axs[i], store, name, quantities, title)
        for inset_name, label, where in (insets.get(name, ()) if insets else ()):
            xc = _interface_at(store, inset_name)
            _inset(axs[i][list(quantities).index("P")], store, inset_name, "P", xc, 0.1, where=where, label=label)
    return fig


def fig1(store: RunStore) -> Drawn:
    """Test 1 at t = 0.4, m-scheme, equal mass (top) / equal spacing (bottom); insets alpha_p = 0."""
    store.require("fig1_top", "fig1_top_inset", "fig1_bottom", "fig1_bottom_inset")
    fig = _profile_fig(store, [("fig1_top", "m-scheme, equal mass, alpha_p 0.3"),
                               ("fig1_bottom", "m-scheme, equal spacing, alpha_p 0.3")], ("rho", "P", "v"),
                       {"fig1_top": [("fig1_top_inset", "alpha_p = 0, near the interface", INSET_ONE)],
                        "fig1_bottom": [("fig1_bottom_inset", "alpha_p = 0, near the interface", INSET_ONE)]})
    s = {k: store.scores(k) for k in ("fig1_top", "fig1_top_inset", "fig1_bottom", "fig1_bottom_inset")}
    cap = (
        "**Fig. 1** — test1 (isothermal impact into three layers), t = 0.4, m-scheme, alpha_p = 0.3; "
        "top: equal-mass particles, bottom: equal spacing; insets: pressure near the interface with alpha_p = 0. "
        f"Integrator `{PAPER_INTEGRATOR}`.\n\n"
        "*Paper:* both layouts capture the impact and star states; the mass flux suppresses the spurious pressure "
        "spikes at the contact; the equal-mass pressure is flat there, the equal-spacing one has a small hump.\n\n"
        f"*This reproduction:* equal mass: {_scoreline(store, 'fig1_top')}; without mass flux "
        f"blip_P = {g(s['fig1_top_inset']['blip_P'])}, so {flux_effect_text(s['fig1_top']['blip_P'], s['fig1_top_inset']['blip_P'])}. "
        f"Equal spacing: {_scoreline(store, 'fig1_bottom')}; without mass flux blip_P = {g(s['fig1_bottom_inset']['blip_P'])}, "
        f"so {flux_effect_text(s['fig1_bottom']['blip_P'], s['fig1_bottom_inset']['blip_P'])}. L1_P without mass flux: "
        f"{g(s['fig1_top_inset']['L1_P'])} (equal mass), {g(s['fig1_bottom_inset']['L1_P'])} (equal spacing)."
    )
    nums = {f"{k}.{m}": v[m] for k, v in s.items() for m in ("L1_P", "blip_P", "momentum_drift", "energy_drift")}
    return Drawn(fig, cap, nums)


def fig2(store: RunStore) -> Drawn:
    """Test 1 at t = 0.4, equal spacing: n-scheme (top), v-scheme (bottom), alpha_p = 0.3."""
    store.require("fig2_top", "fig2_bottom")
    fig = _profile_fig(store, [("fig2_top", "n-scheme, equal spacing, alpha_p 0.3"),
                               ("fig2_bottom", "v-scheme, equal spacing, alpha_p 0.3")], ("rho", "P", "v"))
    cap = (
        "**Fig. 2** — test1, t = 0.4, equal spacing, alpha_p = 0.3; top: n-scheme, bottom: v-scheme "
        f"(the order of the paper's caption; its text says the reverse). Integrator `{PAPER_INTEGRATOR}`.\n\n"
        "*Paper:* results similar to the m-scheme with the same layout.\n\n"
        f"*This reproduction:* n-scheme: {_scoreline(store, 'fig2_top')}. v-scheme: {_scoreline(store, 'fig2_bottom')}."
        + (f" For comparison, m-scheme equal spacing (Fig. 1 bottom): L1_P = {g(store.scores('fig1_bottom')['L1_P'])}, "
           f"blip_P = {g(store.scores('fig1_bottom')['blip_P'])}." if store.has("fig1_bottom") else "")
    )
    nums = {f"{k}.{m}": store.scores(k)[m] for k in ("fig2_top", "fig2_bottom") for m in ("L1_P", "blip_P")}
    return Drawn(fig, cap, nums)


def fig3(store: RunStore) -> Drawn:
    """Test 1 with mach_ratio 0.5 at t = 0.3: m equal mass (top, inset alpha_p 0), n equal spacing (bottom)."""
    store.require("fig3_top", "fig3_top_inset", "fig3_bottom")
    fig = _profile_fig(store, [("fig3_top", "m-scheme, equal mass, Ma_middle 0.5"),
                               ("fig3_bottom", "n-scheme, equal spacing, Ma_middle 0.5")], ("rho", "P", "v"),
                       {"fig3_top": [("fig3_top_inset", "alpha_p = 0, near the interface", INSET_ONE)]})
    s = {k: store.scores(k) for k in ("fig3_top", "fig3_top_inset", "fig3_bottom")}
    cap = (
        "**Fig. 3** — test1 with the middle layer's Ma = 0.5 (its sound speed twice the outer one, docs/equations.md), "
        "t = 0.3, alpha_p = 0.3; top: m-scheme, equal mass (inset: alpha_p = 0); bottom: n-scheme, equal spacing. "
        f"Integrator `{PAPER_INTEGRATOR}`.\n\n"
        "*Paper:* equal-mass particles cannot represent the flat pressure at the contact even with the mass flux, "
        "and overshoot at the tip of the reflected wave; the n-scheme with equal spacing does better, with a small hump.\n\n"
        f"*This reproduction:* m equal mass: {_scoreline(store, 'fig3_top')} (alpha_p = 0: blip_P = "
        f"{g(s['fig3_top_inset']['blip_P'])}, {flux_effect_text(s['fig3_top']['blip_P'], s['fig3_top_inset']['blip_P'])}); "
        f"n equal spacing: {_scoreline(store, 'fig3_bottom')}. "
        + ("The n-scheme's blip is lower than the m-scheme's, as the paper reports."
           if first_is_lower(s["fig3_bottom"]["blip_P"], s["fig3_top"]["blip_P"]) else
           "The n-scheme's blip is NOT lower than the m-scheme's here, contrary to the paper.")
    )
    nums = {f"{k}.{m}": v[m] for k, v in s.items() for m in ("L1_P", "blip_P")}
    return Drawn(fig, cap, nums)


def _contact_inset(axs, store: RunStore, name: str, quantities, half: float = 0.12, label: str = "") -> None:
    xc = _interface_at(store, name)
    for ax, q in zip(axs, quantities):
        _inset(ax, store, name, q, xc, half, where=INSET_ONE, label=label)


def fig4(store: RunStore) -> Drawn:
    """Test 2 (shock tube) at t = 0.2: m equal mass alpha_p 0.3 alpha_e 0.5; insets n equal spacing."""
    store.require("fig4", "fig4_inset")
    q = ("rho", "P", "v", "e")
    fig = Figure(figsize=(9, 6.2), layout="constrained")
    axs = fig.subplots(2, 2).ravel()
    _profile_row(axs, store, "fig4", q, "m-scheme, equal mass, alpha_p 0.3, alpha_e 0.5")
    _contact_inset(axs, store, "fig4_inset", q, label="n-scheme, equal spacing")
    s = {k: store.scores(k) for k in ("fig4", "fig4_inset")}
    cap = (
        "**Fig. 4** — test2 (shock tube, gamma 5/3, densities 1/0.1), t = 0.2; m-scheme, equal-mass particles, "
        "alpha_p = 0.3, alpha_e = 0.5 (the paper's beta = 0 has no counterpart: our conduction has no beta); "
        f"insets: n-scheme, equal spacing, near the contact. Integrator `{PAPER_INTEGRATOR}`. Scores on [0, 1].\n\n"
        "*Paper:* mass flux and conduction damp the spikes Price reported at the contact; a small pressure hump "
        "persists; conduction removes an energy spike near the shock; the n-scheme's shocks are steeper but its "
        "density hump at the interface larger.\n\n"
        f"*This reproduction:* m equal mass: {_scoreline(store, 'fig4')}; n equal spacing: {_scoreline(store, 'fig4_inset')}."
    )
    return Drawn(fig, cap, {f"{k}.{m}": v[m] for k, v in s.items() for m in ("L1_P", "L1_rho", "blip_P")})


def fig5(store: RunStore) -> Drawn:
    """Test 3 at t = 0.3: n equal spacing alpha_p 0.3 alpha_e 4; insets alpha_p 0 and m equal mass."""
    store.require("fig5", "fig5_inset_no_flux", "fig5_inset_m")
    q = ("rho", "P", "v", "e")
    fig = Figure(figsize=(9, 6.2), layout="constrained")
    axs = fig.subplots(2, 2).ravel()
    _profile_row(axs, store, "fig5", q, "n-scheme, equal spacing, alpha_p 0.3, alpha_e 4")
    xc = _interface_at(store, "fig5")
    _inset(axs[1], store, "fig5_inset_no_flux", "P", xc, 0.1, where=INSET_LEFT, label="alpha_p = 0")
    _inset(axs[1], store, "fig5_inset_m", "P", xc, 0.1, where=INSET_RIGHT, label="m-scheme, equal mass",
           color="C2")
    s = {k: store.scores(k) for k in ("fig5", "fig5_inset_no_flux", "fig5_inset_m")}
    ex_note = ("the exact solution is the general-EOS Riemann solution with wave tracking (docs/exact.md)"
               if store.exact("fig5") is not None else
               "no exact solution at this time (see docs/exact.md), so no L1 or blip")
    cap = (
        "**Fig. 5** — test3 (isentropic impact, polynomial EOS, cm/g/us/Mbar), t = 0.3 us; n-scheme, equal spacing "
        "(280 particles), alpha_p = 0.3, alpha_e = 4; pressure insets: alpha_p = 0 (left) and m-scheme with equal mass "
        f"(right). Integrator `{PAPER_INTEGRATOR}`; {ex_note}.\n\n"
        "*Paper:* no exact solution; the mass flux gives an almost uniform pressure through the shocked interface; "
        "conduction removes the energy localised at the impact; without mass flux and with the m-scheme (equal mass) "
        "the blip at the contact is much larger.\n\n"
        f"*This reproduction:* {_scoreline(store, 'fig5')}; alpha_p = 0: blip_P = {g(s['fig5_inset_no_flux']['blip_P'])} "
        f"({flux_effect_text(s['fig5']['blip_P'], s['fig5_inset_no_flux']['blip_P'])}); m-scheme equal mass: "
        f"{_scoreline(store, 'fig5_inset_m')}."
    )
    return Drawn(fig, cap, {f"{k}.{m}": v[m] for k, v in s.items() for m in ("L1_P", "blip_P", "momentum_drift", "energy_drift")})


def _series(ds: xr.Dataset, kind: str, relative_to: str = "initial") -> tuple[np.ndarray, np.ndarray]:
    """(time, (X(t)-X(0))/X(0)) for X = momentum or total_energy (relative_to='initial'), or
    normalised by the drift scale (relative_to='scale', docs/equations.md, metrics)."""
    t = np.asarray(ds["diag_time"], dtype=float)
    x = np.asarray(ds[kind], dtype=float)
    if relative_to == "initial":
        return t, (x - x[0]) / abs(x[0]) if x[0] != 0 else x - x[0]
    scale = {"momentum": "abs_momentum", "total_energy": "abs_energy", "abs_momentum": "abs_momentum"}[kind]
    return t, metrics.drift_series(x, np.asarray(ds[scale], dtype=float))


def fig6(store: RunStore) -> Drawn:
    """Conservation of momentum and energy in test3: relative variation against time."""
    store.require("fig5")
    names = [n for n in ("fig5", "fig5_inset_no_flux", "fig5_inset_m", "kdk_fig5") if store.has(n)]
    labels = {"fig5": "n, equal spacing, alpha_p 0.3", "fig5_inset_no_flux": "n, equal spacing, alpha_p 0",
              "fig5_inset_m": "m, equal mass, alpha_p 0.3",
              "kdk_fig5": "n, equal spacing, alpha_p 0.3, integrator kdk (comparison)"}
    fig = Figure(figsize=(7, 5.4), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    nums: dict[str, float] = {}
    for k, name in enumerate(names):
        ds = store.run(name)
        for ax, kind in ((axs[0], "momentum"), (axs[1], "total_energy")):
            t, r = _series(ds, kind)
            ax.plot(t, r, "--" if name.startswith("kdk") else "-", lw=1, color=f"C{k}", label=labels[name])
            nums[f"{name}.{kind}_rel_max"] = float(np.max(np.abs(r)))
    axs[0].set_ylabel(r"$(J - J_0)/J_0$")
    axs[1].set_ylabel(r"$(E - E_0)/E_0$")
    axs[1].set_xlabel("t (us)")
    axs[1].legend(fontsize=7)
    axs[0].set_title(f"test3, integrator `{PAPER_INTEGRATOR}` (dashed: kdk)", fontsize=9)
    for ax in axs:
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    m, e = nums.get("fig5.momentum_rel_max", math.nan), nums.get("fig5.total_energy_rel_max", math.nan)
    ek = nums.get("kdk_fig5.total_energy_rel_max", math.nan)
    paper_runs = [n for n in names if not n.startswith("kdk")]
    cap = (
        "**Fig. 6** — conservation in test3 (the Fig. 5 runs): relative variation of the total momentum "
        "J = sum m v (top) and total energy E = sum m (v^2/2 + e) (bottom) against time, integrator "
        f"`{PAPER_INTEGRATOR}` (eqs. 28-31 as printed); dashed, for comparison, the Fig. 5 run with `kdk`.\n\n"
        "*Paper:* momentum and energy conserved to 1e-7; energy less accurately because its time integration is "
        "first order.\n\n"
        f"*This reproduction:* Fig. 5 run: max |J - J0|/J0 = {g(m)}, max |E - E0|/E0 = {g(e)}"
        + "".join(f"; {labels[n]}: {g(nums[f'{n}.momentum_rel_max'])} and {g(nums[f'{n}.total_energy_rel_max'])}"
                  for n in paper_runs[1:])
        + ". " + conservation_text(m, e, ek, _half_dt_ratio(store, "fig5", "paper_fig5_half_dt"))
    )
    return Drawn(fig, cap, nums)


def _half_dt_ratio(store: RunStore, base: str, half: str) -> float:
    """Energy drift at dt0 over that at dt0/2 (2: first order, 4: second order), NaN if not run."""
    if not (store.has(base) and store.has(half)):
        return math.nan
    a, b = store.scores(base)["energy_drift"], store.scores(half)["energy_drift"]
    return a / b if b > 0 else math.nan
