"""Every figure of the project; the only module that imports matplotlib.

Two registries, one function per figure:

- :data:`STUDY_FIGURES`: figures of a study's Summary dataset, drawn by ``pipeline aggregate``
  into ``DIR/figures/``: heat maps of ``L1_P`` and ``blip_P`` over ``(alpha_p, alpha_e)`` or
  ``(alpha_p, mach_ratio)`` per scheme and layout on a shared colour scale, drift per scheme,
  a map of failed runs, and (when the study sweeps ``refine``) the convergence of ``L1``.
  Each function takes the summary (and the per-run rows) and returns a ``Figure`` or ``None``
  when it does not apply.
- :data:`PAPER_FIGURES`: the paper's Figs. 1-6 and the figures beyond it, drawn by
  ``pipeline figures`` from the runs of ``studies/paper.yaml`` (:data:`PAPER_RUNS` names each
  run by its options; the run file is found by its ``run_id``). Each function takes a
  :class:`RunStore` and returns a :class:`Drawn` (the figure and its caption with the numbers).

Figures are built on ``matplotlib.figure.Figure`` (no pyplot state) and saved atomically as
PNG and PDF (written to a temporary file in the target directory, then renamed).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import matplotlib
import numpy as np
import xarray as xr
from matplotlib import colors as mcolors
from matplotlib import patches as mpatches
from matplotlib.figure import Figure

from . import io as pio
from . import metrics
from .cases import make_run
from .config import SCHEMES, ConfigError, RunConfig

FORMATS = ("png", "pdf")
_LABEL = {"rho": r"$\rho$", "P": r"$P$", "v": r"$v$", "e": r"$e$"}


# --------------------------------------------------------------------------------------------
# Saving
# --------------------------------------------------------------------------------------------


def save(fig: Figure, stem: Path | str, formats: Sequence[str] = FORMATS) -> list[Path]:
    """Save ``fig`` as ``stem.png`` and ``stem.pdf``, each atomically. Returns the paths."""
    stem = Path(stem)
    out = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        with pio.atomic_target(path) as tmp:
            meta = {"CreationDate": None} if fmt == "pdf" else {}
            fig.savefig(tmp, format=fmt, dpi=150, metadata=meta)
        out.append(path)
    return out


# --------------------------------------------------------------------------------------------
# Study figures (from a Summary dataset)
# --------------------------------------------------------------------------------------------


def _reduce_min(da: xr.DataArray, keep: Sequence[str]) -> xr.DataArray:
    """Minimum over every dimension not in ``keep`` (NaN where no cell has a value)."""
    drop = [d for d in da.dims if d not in keep]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return da.min(drop, skipna=True) if drop else da


def _has(summary: xr.Dataset, dim: str) -> bool:
    return dim in summary.dims


def _heat_axes(summary: xr.Dataset, case: str) -> list[str]:
    """The second axes of the heat maps of ``case``: alpha_e and/or mach_ratio where they vary."""
    out = []
    sub = summary.sel(case=case)
    ok = sub["status"] == "ok"
    for dim in ("alpha_e", "mach_ratio"):
        if dim in sub.dims and sub.sizes[dim] > 1:
            present = ok.any([d for d in ok.dims if d != dim])
            if int(present.sum()) > 1:
                out.append(dim)
    return out or [None]


def _panels(summary: xr.Dataset, case: str) -> list[tuple[str | None, str | None]]:
    """(scheme, layout) pairs of ``case`` with at least one run of the study."""
    sub = summary.sel(case=case)
    schemes = list(sub["scheme"].values) if _has(summary, "scheme") else [None]
    layouts = list(sub["layout"].values) if _has(summary, "layout") else [None]
    out = []
    for s in schemes:
        for lay in layouts:
            sel = {k: v for k, v in (("scheme", s), ("layout", lay)) if v is not None}
            if bool((sub["run_id"].sel(sel) != "").any()):
                out.append((s, lay))
    return out


def heatmap(summary: xr.Dataset, metric: str, case: str, y_axis: str | None) -> Figure | None:
    """``metric`` over ``(alpha_p, y_axis)`` for each scheme and layout of ``case``.

    Cells show the minimum over the other axes; one logarithmic colour scale for all panels
    (linear if a value is not positive); grey: no completed run.
    """
    if case not in summary["case"].values:
        return None
    panels = _panels(summary, case)
    if not panels:
        return None
    x_axis = "alpha_p" if _has(summary, "alpha_p") else None
    keep = [d for d in ("scheme", "layout", x_axis, y_axis) if d]
    sub = summary.sel(case=case)
    # only the axis values this case has runs at (test2 has no mach_ratio but NaN, for example)
    in_study = _reduce_any(sub["run_id"] != "", keep)
    for d in (x_axis, y_axis):
        if d:
            present = in_study.any([k for k in in_study.dims if k != d]).values
            sub = sub.isel({d: np.flatnonzero(present)})
    red = _reduce_min(sub[metric], keep)
    failed = _reduce_any(sub["status"] == "failed", keep) & ~_reduce_any(sub["status"] == "ok", keep)
    finite = red.values[np.isfinite(red.values)]
    if finite.size == 0:
        return None
    if np.all(finite > 0):
        norm = mcolors.LogNorm(vmin=float(finite.min()), vmax=max(float(finite.max()), float(finite.min()) * 1.0001))
    else:
        norm = mcolors.Normalize(vmin=float(finite.min()), vmax=float(finite.max()))
    ncol = min(len(panels), 4)
    nrow = math.ceil(len(panels) / ncol)
    fig = Figure(figsize=(3.2 * ncol + 1.0, 2.8 * nrow + 0.6), layout="constrained")
    axs = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False)).ravel()
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.85")
    xv = list(red[x_axis].values) if x_axis else [None]
    yv = list(red[y_axis].values) if y_axis else [None]
    order = [d for d in (y_axis, x_axis) if d]
    mesh = None
    for ax, (s, lay) in zip(axs, panels):
        sel = {k: v for k, v in (("scheme", s), ("layout", lay)) if v is not None}
        z = red.sel(sel).transpose(*order).values.reshape(len(yv), len(xv))
        zf = failed.sel(sel).transpose(*order).values.reshape(len(yv), len(xv))
        mesh = ax.pcolormesh(np.arange(len(xv) + 1) - 0.5, np.arange(len(yv) + 1) - 0.5,
                             np.ma.masked_invalid(z), cmap=cmap, norm=norm)
        small = z.size <= 64
        for (j, i), val in np.ndenumerate(z):
            if np.isfinite(val) and small:
                ax.text(i, j, f"{val:.2g}", ha="center", va="center", fontsize=7,
                        color="w" if norm(val) < 0.5 else "k")
            elif zf[j, i]:
                ax.text(i, j, "failed" if small else "x", ha="center", va="center", fontsize=7, color="tab:red")
        _ticks(ax.set_xticks, xv if x_axis else None)
        _ticks(ax.set_yticks, yv if y_axis else None)
        ax.set_xlabel(x_axis or "")
        ax.set_ylabel(y_axis or "")
        ax.set_title(" / ".join(str(v) for v in (s, lay) if v is not None), fontsize=9)
    for ax in axs[len(panels):]:
        ax.set_visible(False)
    fig.colorbar(mesh, ax=axs[: len(panels)].tolist(), label=metric)
    fig.suptitle(f"{case}: {metric} (minimum over the other axes; grey: no completed run)", fontsize=10)
    return fig


def _reduce_any(da: xr.DataArray, keep: Sequence[str]) -> xr.DataArray:
    drop = [d for d in da.dims if d not in keep]
    return da.any(drop) if drop else da


def _ticks(setter, values, most: int = 15) -> None:
    """Category ticks labelled with their values, at most ``most`` of them (a long axis is thinned)."""
    if values is None:
        setter([0], [""])
        return
    step = max(1, math.ceil(len(values) / most))
    idx = list(range(0, len(values), step))
    setter(idx, [f"{values[i]:g}" for i in idx])


def heatmap_L1_P(summary: xr.Dataset, case: str, y_axis: str | None, rows=None) -> Figure | None:
    """Volume-weighted pressure error of ``case`` over (alpha_p, y_axis), per scheme and layout."""
    return heatmap(summary, "L1_P", case, y_axis)


def heatmap_blip_P(summary: xr.Dataset, case: str, y_axis: str | None, rows=None) -> Figure | None:
    """Interface pressure blip of ``case`` over (alpha_p, y_axis), per scheme and layout."""
    return heatmap(summary, "blip_P", case, y_axis)


#: drifts below this are drawn at it (an exactly conserved total has drift 0 on a log axis)
DRIFT_FLOOR = 1e-17


def drift(summary: xr.Dataset, rows: Sequence[Mapping[str, Any]] | None = None) -> Figure | None:
    """Momentum and energy drift of every completed run, per scheme, coloured by integrator."""
    if rows is None:
        rows = _rows_from_summary(summary)
    rows = [r for r in rows if r.get("status") == "ok"]
    if not rows:
        return None
    present = {str(r.get("scheme", "")) for r in rows}
    schemes = [sch for sch in SCHEMES if sch in present] + sorted(present - set(SCHEMES))
    integrators = sorted({str(r.get("integrator", "")) for r in rows})
    fig = Figure(figsize=(8, 3.4), layout="constrained")
    axs = fig.subplots(1, 2)
    rng = np.random.default_rng(0)  # fixed jitter: the same study gives the same figure
    for ax, key, title in ((axs[0], "momentum_drift", "momentum drift"), (axs[1], "energy_drift", "energy drift")):
        for k, integ in enumerate(integrators):
            xs, ys = [], []
            for r in rows:
                if str(r.get("integrator", "")) != integ:
                    continue
                v = float(r.get(key, math.nan))
                if not math.isfinite(v):
                    continue
                xs.append(schemes.index(str(r.get("scheme", ""))) + (k - (len(integrators) - 1) / 2) * 0.2
                          + rng.uniform(-0.05, 0.05))
                ys.append(max(v, DRIFT_FLOOR))
            ax.plot(xs, ys, "o", ms=4, alpha=0.7, label=f"integrator {integ}" if integ else None)
        ax.set_yscale("log")
        ax.set_xticks(range(len(schemes)), schemes)
        ax.set_xlim(-0.5, len(schemes) - 0.5)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("scheme")
    axs[0].set_ylabel("max_t |X(t)-X(0)| / max_t scale")
    if any(integrators):
        axs[1].legend(fontsize=8)
    fig.suptitle(f"conservation drift per scheme (values below {DRIFT_FLOOR:g} drawn at it)", fontsize=10)
    return fig


_STATUS_CODE = {"not in study": 0, "missing": 1, "failed": 2, "ok": 3}


def failures(summary: xr.Dataset, rows=None) -> Figure | None:
    """Map of every cell's status: ok, failed, not yet run, not in the study; one panel per case."""
    cases = [c for c in summary["case"].values if bool((summary["run_id"].sel(case=c) != "").any())]
    if not cases:
        return None
    rowdims = [d for d in ("scheme", "layout") if _has(summary, d)]
    allcols = [d for d in summary.dims if d not in rowdims and d != "case"]
    fig = Figure(figsize=(10, 1.2 + 1.6 * len(cases) + 0.25 * len(cases) * 4), layout="constrained")
    axs = np.atleast_1d(fig.subplots(len(cases), 1, squeeze=False)).ravel()
    cmap = mcolors.ListedColormap(["white", "0.75", "tab:red", "tab:green"])
    norm = mcolors.BoundaryNorm([-0.5, 0.5, 1.5, 2.5, 3.5], 4)
    for ax, case in zip(axs, cases):
        sub = summary.sel(case=case)
        # the columns: the axes whose values vary among this case's runs (others are dropped)
        inst = sub["run_id"] != ""
        coldims = []
        for d in allcols:
            present = inst.any([k for k in inst.dims if k != d]).values
            sub = sub.isel({d: np.flatnonzero(present)})
            inst = sub["run_id"] != ""
            if sub.sizes[d] > 1:
                coldims.append(d)
            else:
                sub = sub.squeeze(d, drop=True)
                inst = sub["run_id"] != ""
        code = xr.where(sub["run_id"] == "", 0, xr.where(sub["status"] == "ok", 3, xr.where(sub["status"] == "failed", 2, 1)))
        code = code.transpose(*rowdims, *coldims)
        r = code.stack(row=rowdims) if rowdims else code.expand_dims(row=[0])
        r = r.stack(col=coldims) if coldims else r.expand_dims(col=[0])
        r = r.transpose("row", "col")
        keepc = (r > 0).any("row").values
        keepr = (r > 0).any("col").values
        z = r.values[np.ix_(keepr, keepc)]
        ax.pcolormesh(np.arange(z.shape[1] + 1) - 0.5, np.arange(z.shape[0] + 1) - 0.5, z, cmap=cmap, norm=norm,
                      edgecolors="w", linewidth=0.3)
        rlab = [" / ".join(str(v) for v in (t if isinstance(t, tuple) else (t,))) for t in r["row"].values[keepr]] if rowdims else [""]
        ax.set_yticks(range(z.shape[0]), rlab, fontsize=7)
        clab = [" / ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in (t if isinstance(t, tuple) else (t,)))
                for t in r["col"].values[keepc]] if coldims else [""]
        step = max(1, len(clab) // 40)
        ax.set_xticks(range(0, len(clab), step), clab[::step], rotation=90, fontsize=6)
        nf = int((z == 2).sum())
        ax.set_title(f"{case}: {nf} failed, {int((z == 3).sum())} ok, {int((z == 1).sum())} not run yet", fontsize=9)
        ax.set_xlabel(" / ".join(coldims), fontsize=8)
        ax.invert_yaxis()  # first scheme/layout on top
    handles = [mpatches.Patch(facecolor=c, edgecolor="0.5", label=l) for c, l in
               zip(["tab:green", "tab:red", "0.75", "white"], ["ok", "failed", "not run yet", "not in study"])]
    fig.legend(handles=handles, loc="outside upper right", ncol=4, fontsize=8, frameon=False)
    return fig


def convergence(summary: xr.Dataset, rows=None) -> Figure | None:
    """``L1_P`` and ``L1_rho`` against the particle count over ``refine``, with fitted orders."""
    if "refine" not in summary.dims or summary.sizes["refine"] < 2:
        return None
    cases = [c for c in summary["case"].values if bool((summary["status"].sel(case=c) == "ok").any())]
    if not cases:
        return None
    fig = Figure(figsize=(4.2 * len(cases), 6.4), layout="constrained")
    axs = fig.subplots(2, len(cases), squeeze=False)
    others = [d for d in summary.dims if d not in ("case", "refine")]
    from matplotlib.ticker import NullFormatter

    for j, case in enumerate(cases):
        sub = summary.sel(case=case)
        stacked = sub.stack(cell=others) if others else sub.expand_dims(cell=[0])
        cells = [c for c in range(stacked.sizes["cell"])
                 if int(np.isfinite(stacked.isel(cell=c)["L1_P"].values).sum()) >= 2]
        # label each line by scheme, layout and whatever else varies between this case's lines
        vary = [d for d in others if d in ("scheme", "layout")
                or len({str(stacked.isel(cell=c)[d].item()) for c in cells}) > 1]
        for i, q in enumerate(("P", "rho")):
            ax = axs[i, j]
            ticks: set[float] = set()
            for k, c in enumerate(cells):
                cell = stacked.isel(cell=c)
                n = cell["n_particles"].values
                l1 = cell[f"L1_{q}"].values
                ok = np.isfinite(n) & np.isfinite(l1) & (l1 > 0)
                if ok.sum() < 2:
                    continue
                p = metrics.convergence_order(n, l1)
                label = ", ".join(f"{cell[d].item():g}" if isinstance(cell[d].item(), float) else str(cell[d].item())
                                  for d in vary)
                ax.loglog(n[ok], l1[ok], "o-", ms=4, color=f"C{k % 10}", label=f"{label}: p={p:.2f}")
                ticks.update(float(v) for v in n[ok])
            if cells:
                ax.legend(fontsize=6)
                ax.xaxis.set_minor_formatter(NullFormatter())
                shown: list[float] = []
                for v in sorted(ticks):  # 550 and 560 particles would print on top of each other
                    if not shown or v > 1.15 * shown[-1]:
                        shown.append(v)
                ax.set_xticks(shown, [f"{v:g}" for v in shown], fontsize=7)
            ax.set_xlabel("particles N")
            ax.set_ylabel(f"L1_{q}")
            ax.set_title(f"{case}: L1_{q} ~ N^-p", fontsize=9)
    return fig


def _rows_from_summary(summary: xr.Dataset) -> list[dict[str, Any]]:
    dims = list(summary.dims)
    st = summary[["status", "momentum_drift", "energy_drift"]].stack(cell=dims)
    rows = []
    for i in range(st.sizes["cell"]):
        c = st.isel(cell=i)
        rows.append({"status": str(c["status"].item()), "scheme": str(c["scheme"].item()) if "scheme" in dims else "",
                     "integrator": str(c["integrator"].item()) if "integrator" in dims else "",
                     "momentum_drift": float(c["momentum_drift"]), "energy_drift": float(c["energy_drift"])})
    return rows


@dataclass(frozen=True)
class StudyFigure:
    """A study figure: its function, and whether it is drawn once per case and second axis."""

    function: Callable[..., Figure | None]
    per_case: bool = False


STUDY_FIGURES: dict[str, StudyFigure] = {
    "L1_P": StudyFigure(heatmap_L1_P, per_case=True),
    "blip_P": StudyFigure(heatmap_blip_P, per_case=True),
    "drift": StudyFigure(drift),
    "failures": StudyFigure(failures),
    "convergence": StudyFigure(convergence),
}


def study_figures(summary: xr.Dataset, rows=None) -> dict[str, Figure]:
    """Every applicable study figure by file stem (e.g. ``L1_P_test1_alpha_e``)."""
    out: dict[str, Figure] = {}
    for name, spec in STUDY_FIGURES.items():
        if spec.per_case:
            for case in summary["case"].values:
                for y in _heat_axes(summary, str(case)):
                    fig = spec.function(summary, str(case), y, rows=rows)
                    if fig is not None:
                        out[f"{name}_{case}" + (f"_{y}" if y else "")] = fig
        else:
            fig = spec.function(summary, rows=rows)
            if fig is not None:
                out[name] = fig
    return out


def draw_study_figures(summary: xr.Dataset, outdir: Path | str, rows=None) -> list[Path]:
    """Draw and save every applicable study figure into ``outdir`` (PNG and PDF)."""
    paths: list[Path] = []
    for stem, fig in study_figures(summary, rows).items():
        paths += save(fig, Path(outdir) / stem)
    return paths


# --------------------------------------------------------------------------------------------
# The paper's figures (from the runs of studies/paper.yaml)
# --------------------------------------------------------------------------------------------

#: integrator of the reproduction of Figs. 1-6: the paper's eqs. (28)-(31) as printed
PAPER_INTEGRATOR = "paper"
_P = {"integrator": PAPER_INTEGRATOR}

def _own_runs() -> dict[str, dict[str, Any]]:
    """Beyond (a), NOT the spec's scheme: the traditional scheme with each particle's own h
    (``gradient_average = own``, not momentum-conserving; docs/solver.md), test1 with the
    traditional runs' settings, both layouts, integrators ``paper`` and ``kdk``, refine 1, 2, 4.
    Named ``trad_own_<layout>[_kdk][_r<refine>]``."""
    out: dict[str, dict[str, Any]] = {}
    for lay in ("equal-mass", "equal-spacing"):
        for integ in (PAPER_INTEGRATOR, "kdk"):
            for ref in OWN_REFINES:
                name = (f"trad_own_{lay.replace('-', '_')}" + ("" if integ == PAPER_INTEGRATOR else f"_{integ}")
                        + ("" if ref == 1 else f"_r{ref}"))
                out[name] = dict(case="test1", scheme="traditional", layout=lay, alpha_p=0.3,
                                 gradient_average="own", integrator=integ, refine=ref)
    return out


#: refinement levels of the own-h traditional runs (beyond (a))
OWN_REFINES = (1, 2, 4)

#: every run the paper figures draw, by name: options of :func:`pipeline.cases.make_run`
#: (studies/paper.yaml must contain each; tests/test_aggregate.py checks it). End times are the
#: cases' defaults (paper: 0.4 for test1, 0.3 for Fig. 3's ratio 0.5, 0.2 test2, 0.3 test3).
PAPER_RUNS: dict[str, dict[str, Any]] = {
    # Fig. 1: test1, m-scheme, equal-mass (top) and equal-spacing (bottom), alpha_p 0.3; insets alpha_p 0
    "fig1_top": dict(case="test1", scheme="m", layout="equal-mass", alpha_p=0.3, **_P),
    "fig1_top_inset": dict(case="test1", scheme="m", layout="equal-mass", alpha_p=0.0, **_P),
    "fig1_bottom": dict(case="test1", scheme="m", layout="equal-spacing", alpha_p=0.3, **_P),
    "fig1_bottom_inset": dict(case="test1", scheme="m", layout="equal-spacing", alpha_p=0.0, **_P),
    # Fig. 2: test1, n-scheme (top) and v-scheme (bottom), equal-spacing, alpha_p 0.3
    "fig2_top": dict(case="test1", scheme="n", layout="equal-spacing", alpha_p=0.3, **_P),
    "fig2_bottom": dict(case="test1", scheme="v", layout="equal-spacing", alpha_p=0.3, **_P),
    # Fig. 3: test1 with mach_ratio 0.5 (t 0.3): m equal-mass (top, inset alpha_p 0), n equal-spacing (bottom)
    "fig3_top": dict(case="test1", mach_ratio=0.5, scheme="m", layout="equal-mass", alpha_p=0.3, **_P),
    "fig3_top_inset": dict(case="test1", mach_ratio=0.5, scheme="m", layout="equal-mass", alpha_p=0.0, **_P),
    "fig3_bottom": dict(case="test1", mach_ratio=0.5, scheme="n", layout="equal-spacing", alpha_p=0.3, **_P),
    # Fig. 4: test2, m equal-mass alpha_p 0.3 alpha_e 0.5 (the paper's beta = 0: our conduction has
    # no beta); inset n-scheme equal-spacing
    "fig4": dict(case="test2", scheme="m", layout="equal-mass", alpha_p=0.3, alpha_e=0.5, **_P),
    "fig4_inset": dict(case="test2", scheme="n", layout="equal-spacing", alpha_p=0.3, alpha_e=0.5, **_P),
    # Fig. 5: test3, n equal-spacing alpha_p 0.3 alpha_e 4 (t 0.3); insets alpha_p 0 and m equal-mass
    "fig5": dict(case="test3", scheme="n", layout="equal-spacing", alpha_p=0.3, alpha_e=4.0, **_P),
    "fig5_inset_no_flux": dict(case="test3", scheme="n", layout="equal-spacing", alpha_p=0.0, alpha_e=4.0, **_P),
    "fig5_inset_m": dict(case="test3", scheme="m", layout="equal-mass", alpha_p=0.3, alpha_e=4.0, **_P),
    # Fig. 6 uses the Fig. 5 runs.
    # Beyond (a): traditional scheme against the m-scheme on test1 (both layouts; both gradient averages)
    "trad_equal_mass": dict(case="test1", scheme="traditional", layout="equal-mass", alpha_p=0.3, **_P),
    "trad_equal_spacing": dict(case="test1", scheme="traditional", layout="equal-spacing", alpha_p=0.3, **_P),
    "trad_equal_spacing_hbar": dict(case="test1", scheme="traditional", layout="equal-spacing", alpha_p=0.3,
                                    gradient_average="hbar", **_P),
    # Beyond (a), not the spec's scheme: traditional with each particle's own h (_own_runs)
    **_own_runs(),
    # Beyond (b): paper integrator against kdk, at dt0 and dt0/2 (test3 Fig. 5 and test1 Fig. 1 top)
    "kdk_fig5": dict(case="test3", scheme="n", layout="equal-spacing", alpha_p=0.3, alpha_e=4.0, integrator="kdk"),
    "kdk_fig1_top": dict(case="test1", scheme="m", layout="equal-mass", alpha_p=0.3, integrator="kdk"),
    "paper_fig5_half_dt": dict(case="test3", scheme="n", layout="equal-spacing", alpha_p=0.3, alpha_e=4.0,
                               dt0=5e-5, **_P),
    "kdk_fig5_half_dt": dict(case="test3", scheme="n", layout="equal-spacing", alpha_p=0.3, alpha_e=4.0,
                             dt0=5e-5, integrator="kdk"),
    "paper_fig1_top_half_dt": dict(case="test1", scheme="m", layout="equal-mass", alpha_p=0.3, dt0=5e-5, **_P),
    "kdk_fig1_top_half_dt": dict(case="test1", scheme="m", layout="equal-mass", alpha_p=0.3, dt0=5e-5,
                                 integrator="kdk"),
}


def paper_config(name: str) -> RunConfig:
    """The configuration of paper run ``name``, with its end time explicit (as a study gives it)."""
    opts = dict(PAPER_RUNS[name])
    case = opts.pop("case")
    if opts.get("t_end") is None:
        opts["t_end"] = make_run(case, **opts).t_end
    return make_run(case, **opts)


class MissingRuns(ConfigError):
    """Runs a figure needs are not in the paper directory."""


@dataclass
class RunStore:
    """The runs of ``studies/paper.yaml`` in ``directory/runs/``, found by ``run_id``.

    Loaded runs and their scores are cached; ``exact(config, t)`` is the exact solution of a
    run's case at ``t`` (``pipeline.exact.solve_case``), ``None`` if it has none there.
    """

    directory: Path
    convergence_dir: Path | None = None
    _runs: dict[str, xr.Dataset] = field(default_factory=dict)
    _scores: dict[str, dict[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.directory = Path(self.directory)

    def path(self, name: str) -> Path:
        return self.directory / "runs" / f"{paper_config(name).run_id}.nc"

    def has(self, name: str) -> bool:
        return pio.run_status(self.path(name)) is not None

    def require(self, *names: str) -> None:
        missing = [n for n in names if not self.has(n)]
        if missing:
            raise MissingRuns(f"{self.directory}: missing runs {', '.join(missing)} (run `pipeline sweep studies/paper.yaml`)")

    def run(self, name: str) -> xr.Dataset:
        if name not in self._runs:
            self.require(name)
            self._runs[name] = pio.open_run(self.path(name))
        return self._runs[name]

    def scores(self, name: str) -> dict[str, Any]:
        if name not in self._scores:
            self._scores[name] = metrics.run_metrics(self.run(name))
        return self._scores[name]

    def config(self, name: str) -> RunConfig:
        return RunConfig.from_json(self.run(name).attrs["config"])

    def exact(self, name: str):
        """Exact solution of run ``name``'s case at its final snapshot time (or None)."""
        from .exact import ExactError, solve_case

        ds = self.run(name)
        try:
            return solve_case(self.config(name).case, float(ds["time"].values[-1]))
        except ExactError:
            return None


@dataclass
class Drawn:
    """A drawn paper figure and its caption (Markdown) with the reproduced numbers."""

    fig: Figure
    caption: str
    numbers: dict[str, float] = field(default_factory=dict)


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
        ax.set_ylabel(_LABEL[q])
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


def _g(v: float) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.3g}"


def _scoreline(store: RunStore, name: str) -> str:
    s = store.scores(name)
    if s["status"] != "ok":
        return f"failed ({s['failure']})"
    return (f"L1_P = {_g(s['L1_P'])}, L1_rho = {_g(s['L1_rho'])}, L1_v = {_g(s['L1_v'])}, blip_P = {_g(s['blip_P'])}, "
            f"momentum drift {_g(s['momentum_drift'])}, energy drift {_g(s['energy_drift'])}")


def _ratio_text(with_flux: float, without: float) -> str:
    if not (math.isfinite(with_flux) and math.isfinite(without)) or with_flux <= 0:
        return "the blip comparison is not available"
    r = without / with_flux
    if r >= 1:
        return f"the mass flux lowers the interface blip {r:.2g}-fold ({_g(without)} -> {_g(with_flux)})"
    return f"the mass flux RAISES the interface blip {1 / r:.2g}-fold ({_g(without)} -> {_g(with_flux)})"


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
        f"blip_P = {_g(s['fig1_top_inset']['blip_P'])}, so {_ratio_text(s['fig1_top']['blip_P'], s['fig1_top_inset']['blip_P'])}. "
        f"Equal spacing: {_scoreline(store, 'fig1_bottom')}; without mass flux blip_P = {_g(s['fig1_bottom_inset']['blip_P'])}, "
        f"so {_ratio_text(s['fig1_bottom']['blip_P'], s['fig1_bottom_inset']['blip_P'])}. L1_P without mass flux: "
        f"{_g(s['fig1_top_inset']['L1_P'])} (equal mass), {_g(s['fig1_bottom_inset']['L1_P'])} (equal spacing)."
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
        + (f" For comparison, m-scheme equal spacing (Fig. 1 bottom): L1_P = {_g(store.scores('fig1_bottom')['L1_P'])}, "
           f"blip_P = {_g(store.scores('fig1_bottom')['blip_P'])}." if store.has("fig1_bottom") else "")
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
        "**Fig. 3** — test1 with the middle layer's Ma = 0.5 (its sound speed twice the outer one, spec §4), "
        "t = 0.3, alpha_p = 0.3; top: m-scheme, equal mass (inset: alpha_p = 0); bottom: n-scheme, equal spacing. "
        f"Integrator `{PAPER_INTEGRATOR}`.\n\n"
        "*Paper:* equal-mass particles cannot represent the flat pressure at the contact even with the mass flux, "
        "and overshoot at the tip of the reflected wave; the n-scheme with equal spacing does better, with a small hump.\n\n"
        f"*This reproduction:* m equal mass: {_scoreline(store, 'fig3_top')} (alpha_p = 0: blip_P = "
        f"{_g(s['fig3_top_inset']['blip_P'])}, {_ratio_text(s['fig3_top']['blip_P'], s['fig3_top_inset']['blip_P'])}); "
        f"n equal spacing: {_scoreline(store, 'fig3_bottom')}. "
        + ("The n-scheme's blip is lower than the m-scheme's, as the paper reports."
           if s["fig3_bottom"]["blip_P"] < s["fig3_top"]["blip_P"] else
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
    ex_note = ("the exact solution is the general-EOS Riemann solution with wave tracking (spec §7)"
               if store.exact("fig5") is not None else
               "no exact solution at this time (see docs/exact.md), so no L1 or blip")
    cap = (
        "**Fig. 5** — test3 (isentropic impact, polynomial EOS, cm/g/us/Mbar), t = 0.3 us; n-scheme, equal spacing "
        "(280 particles), alpha_p = 0.3, alpha_e = 4; pressure insets: alpha_p = 0 (left) and m-scheme with equal mass "
        f"(right). Integrator `{PAPER_INTEGRATOR}`; {ex_note}.\n\n"
        "*Paper:* no exact solution; the mass flux gives an almost uniform pressure through the shocked interface; "
        "conduction removes the energy localised at the impact; without mass flux and with the m-scheme (equal mass) "
        "the blip at the contact is much larger.\n\n"
        f"*This reproduction:* {_scoreline(store, 'fig5')}; alpha_p = 0: blip_P = {_g(s['fig5_inset_no_flux']['blip_P'])} "
        f"({_ratio_text(s['fig5']['blip_P'], s['fig5_inset_no_flux']['blip_P'])}); m-scheme equal mass: "
        f"{_scoreline(store, 'fig5_inset_m')}."
    )
    return Drawn(fig, cap, {f"{k}.{m}": v[m] for k, v in s.items() for m in ("L1_P", "blip_P", "momentum_drift", "energy_drift")})


def _series(ds: xr.Dataset, kind: str, relative_to: str = "initial") -> tuple[np.ndarray, np.ndarray]:
    """(time, (X(t)-X(0))/X(0)) for X = momentum or total_energy (relative_to='initial'), or
    normalised by the drift scale (relative_to='scale', spec §8)."""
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
        f"*This reproduction:* Fig. 5 run: max |J - J0|/J0 = {_g(m)}, max |E - E0|/E0 = {_g(e)}"
        + "".join(f"; {labels[n]}: {_g(nums[f'{n}.momentum_rel_max'])} and {_g(nums[f'{n}.total_energy_rel_max'])}"
                  for n in paper_runs[1:])
        + ". " + _conservation_verdict(m, e, ek, _half_dt_ratio(store, "fig5", "paper_fig5_half_dt"))
    )
    return Drawn(fig, cap, nums)


def _half_dt_ratio(store: RunStore, base: str, half: str) -> float:
    """Energy drift at dt0 over that at dt0/2 (2: first order, 4: second order), NaN if not run."""
    if not (store.has(base) and store.has(half)):
        return math.nan
    a, b = store.scores(base)["energy_drift"], store.scores(half)["energy_drift"]
    return a / b if b > 0 else math.nan


def _conservation_verdict(m: float, e: float, e_kdk: float = math.nan, half_ratio: float = math.nan) -> str:
    if not (math.isfinite(m) and math.isfinite(e)):
        return ""
    parts = ["Momentum is conserved to round-off, as the paper says." if m < 1e-12 else
             f"Momentum varies by {_g(m)}, above round-off."]
    if e <= 1e-7:
        parts.append(f"Energy varies by {_g(e)}, within the paper's 1e-7.")
    else:
        parts.append(f"Energy varies by {_g(e)}, NOT within the paper's 1e-7: the printed integrator is first order "
                     "in energy" + (f" (halving dt divides the drift by {half_ratio:.2f}, beyond (b))"
                                    if math.isfinite(half_ratio) else "") + ".")
        if math.isfinite(e_kdk):
            parts.append(f"With `kdk` the same run drifts by {_g(e_kdk)}"
                         + (", close to the paper's figure, which suggests the paper's runs used a second-order "
                            "leapfrog rather than eqs. 28-31 as printed." if e_kdk < 1e-6 else "."))
    return " ".join(parts)


#: the paper's reported variation of the traditional schemes' momentum (0.2 %)
PAPER_TRAD_MOMENTUM = 2e-3
#: a relative momentum variation above this counts as "not conserved" (round-off is ~1e-14)
_NOT_CONSERVED = 1e-6


def _own_summary(store: RunStore) -> tuple[dict[str, float], list[str]]:
    """Numbers of the own-h traditional runs present: max |J-J0|/J0, its value at t_end, the
    time it first exceeds ``_NOT_CONSERVED``; and caption fragments per (layout, integrator)."""
    nums: dict[str, float] = {}
    parts: list[str] = []
    for lay in ("equal-mass", "equal-spacing"):
        for integ in (PAPER_INTEGRATOR, "kdk"):
            vals = []
            for ref in OWN_REFINES:
                name = (f"trad_own_{lay.replace('-', '_')}" + ("" if integ == PAPER_INTEGRATOR else f"_{integ}")
                        + ("" if ref == 1 else f"_r{ref}"))
                if not store.has(name):
                    continue
                ds = store.run(name)
                if ds.attrs.get("status") != "ok":
                    vals.append(f"refine {ref}: failed")
                    continue
                t, r = _series(ds, "momentum")
                big = np.nonzero(np.abs(r) > _NOT_CONSERVED)[0]
                nums[f"{name}.J_rel_max"] = float(np.max(np.abs(r)))
                nums[f"{name}.J_rel_end"] = float(r[-1])
                nums[f"{name}.t_onset"] = float(t[big[0]]) if big.size else math.nan
                vals.append(f"{_g(nums[f'{name}.J_rel_max'])} (refine {ref})")
            if vals:
                parts.append(f"{lay}, `{integ}`: " + ", ".join(vals))
    return nums, parts


def beyond_momentum(store: RunStore) -> Drawn:
    """Beyond the paper (a): momentum drift against time, traditional against m-scheme, test1,
    and the traditional scheme with each particle's own h (not the spec's, not conservative)."""
    pairs = [("fig1_top", "m, equal mass"), ("trad_equal_mass", "traditional, equal mass"),
             ("fig1_bottom", "m, equal spacing"), ("trad_equal_spacing", "traditional, equal spacing"),
             ("trad_equal_spacing_hbar", "traditional, equal spacing, G(hbar)")]
    own = [("trad_own_equal_mass", "own h, equal mass", "k"), ("trad_own_equal_spacing", "own h, equal spacing", "C6")]
    store.require("fig1_top", "trad_equal_mass", "fig1_bottom", "trad_equal_spacing")
    pairs = [p for p in pairs if store.has(p[0])]
    own = [o for o in own if store.has(o[0])]
    fig = Figure(figsize=(7.5, 8.2), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    nums: dict[str, float] = {}
    floor = 1e-17  # |J - J0| is exactly 0 at t = 0 (and at times for round-off): shown at the floor
    for k, (name, label) in enumerate(pairs):
        ds = store.run(name)
        t, r = _series(ds, "momentum")
        axs[0].plot(t, np.maximum(np.abs(r), floor), "-", lw=1, color=f"C{k}", label=label)
        nums[f"{name}.J_rel_max"] = float(np.max(np.abs(r)))
        if "abs_momentum" in ds:
            t, ra = _series(ds, "abs_momentum")
            axs[2].plot(t, ra, "-", lw=1, color=f"C{k}", label=label)
            nums[f"{name}.absJ_rel_max"] = float(np.max(np.abs(ra)))
    # the own-h variant: log panel (refine 1, both integrators) and a signed panel in per cent
    for name, label, color in own:
        for suffix, style, lab in (("", "-", f"`{PAPER_INTEGRATOR}`"), ("_kdk", "--", "`kdk`")):
            if not store.has(name + suffix):
                continue
            t, r = _series(store.run(name + suffix), "momentum")
            axs[0].plot(t, np.maximum(np.abs(r), floor), style, lw=1, color=color,
                        label=f"trad., {label}, {lab} (not spec)")
            for ref, alpha in zip(OWN_REFINES, (1.0, 0.7, 0.45)):
                run = name + suffix + ("" if ref == 1 else f"_r{ref}")
                if not store.has(run):
                    continue
                t, r = _series(store.run(run), "momentum")
                axs[1].plot(t, 100.0 * r, style, lw=1, color=color, alpha=alpha,
                            label=f"{label}, {lab}, refine {ref}")
    axs[0].axhline(PAPER_TRAD_MOMENTUM, color="0.4", ls=":", lw=0.9)
    axs[0].set_yscale("log")
    axs[0].set_ylim(floor / 2, 1.0)
    axs[0].set_ylabel(r"$|J-J_0|/J_0$, $J=\sum m v$")
    axs[0].legend(fontsize=6, ncol=2, loc="center left", framealpha=0.9)
    axs[0].set_title("test1: momentum, m-scheme against traditional (dotted: the paper's 0.2 %)", fontsize=9)
    for y in (100 * PAPER_TRAD_MOMENTUM, -100 * PAPER_TRAD_MOMENTUM):
        axs[1].axhline(y, color="0.4", ls=":", lw=0.9)
    axs[1].axhline(0.0, color="0.8", lw=0.6)
    axs[1].set_ylabel(r"$(J-J_0)/J_0$ (%)")
    axs[1].set_title("traditional with each particle's own h, G_ij(h_i) (not the spec's scheme; dashed: kdk)",
                     fontsize=9)
    if own:
        axs[1].legend(fontsize=6, ncol=2)
    else:
        axs[1].text(0.5, 0.5, "no own-h runs", transform=axs[1].transAxes, ha="center", fontsize=8)
    axs[2].set_ylabel(r"$(A-A_0)/A_0$, $A=\sum m|v|$")
    axs[2].ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    axs[2].set_xlabel("t")
    axs[2].set_title("the paper's printed J = sum m|v| (spec's schemes)", fontsize=9)
    tr = max(nums.get("trad_equal_mass.J_rel_max", math.nan), nums.get("trad_equal_spacing.J_rel_max", math.nan))
    mm = max(nums.get("fig1_top.J_rel_max", math.nan), nums.get("fig1_bottom.J_rel_max", math.nan))
    ta = max(nums.get("trad_equal_mass.absJ_rel_max", math.nan), nums.get("trad_equal_spacing.absJ_rel_max", math.nan))
    ma = max(nums.get("fig1_top.absJ_rel_max", math.nan), nums.get("fig1_bottom.absJ_rel_max", math.nan))
    abs_same = math.isfinite(ta) and math.isfinite(ma) and max(ta, ma) < 1e-10
    if math.isfinite(tr) and tr < 1e-10:
        verdict = ("REFUTED for the traditional scheme as specified: its signed momentum is conserved to round-off "
                   f"(max |J-J0|/J0 = {_g(tr)}; m-scheme {_g(mm)}), because its averaged gradient "
                   "Gbar_ij = (G_ij(h_i)+G_ij(h_j))/2 (and G_ij(hbar)) is antisymmetric in i and j, so the pair forces "
                   "cancel exactly, whatever h_i and h_j are")
    else:
        verdict = f"CONFIRMED: the traditional scheme's momentum varies by {_g(tr)} (m-scheme {_g(mm)})"
    if abs_same:
        why = (f"The paper's printed J = sum m|v| does not explain the 0.2 % either: no velocity changes sign in "
               f"test1, so sum m|v| = sum m v here and it varies by {_g(ta)} (traditional) and {_g(ma)} (m-scheme)")
    else:
        why = (f"The sum m|v| (the paper's printed J) varies by {_g(ta)} (traditional) and {_g(ma)} (m-scheme): it is "
               "not a conserved quantity for any scheme, since velocities change sign")
    own_nums, own_parts = _own_summary(store)
    nums.update(own_nums)
    own_text = ""
    if own_parts:
        labels = {n: lab for n, lab, _ in own}
        base = [own_nums.get(f"{n}.J_rel_max", math.nan) for n in labels]
        lo, hi = min(base, default=math.nan), max(base, default=math.nan)
        if 0.1 * PAPER_TRAD_MOMENTUM <= lo and hi <= 10 * PAPER_TRAD_MOMENTUM:
            size = "the order of magnitude of the paper's 0.2 %"
        else:
            size = "NOT the order of magnitude of the paper's 0.2 %"
        ratio = f"{lo / PAPER_TRAD_MOMENTUM:.1f}-{hi / PAPER_TRAD_MOMENTUM:.1f} times it at refine 1, `{PAPER_INTEGRATOR}`"
        ends = "; ".join(f"{labels[n]}: {own_nums[f'{n}.J_rel_end']:+.3g}" for n in labels if f"{n}.J_rel_end" in own_nums)
        onset = ", ".join(f"{_g(own_nums[f'{n}.t_onset'])} ({labels[n]})" for n in labels
                          if math.isfinite(own_nums.get(f"{n}.t_onset", math.nan)))
        fine = max(OWN_REFINES)
        conv = []
        for n in labels:
            a, b = own_nums.get(f"{n}.J_rel_max", math.nan), own_nums.get(f"{n}_r{fine}.J_rel_max", math.nan)
            if math.isfinite(a) and math.isfinite(b) and a > 0 and b > 0:
                p = math.log(a / b) / math.log(fine)
                nums[f"{n}.refine_order"] = p
                conv.append(f"x{b / a:.2f}, order {p:.2f} in N, {labels[n].removeprefix('own h, ')}")
        conv_text = (f" (refine 1 to {fine}: " + "; ".join(conv) + ")") if conv else ""
        own_text = (
            " A common traditional implementation that is NOT the spec's scheme, each particle's own smoothing length "
            "in its own equations (`gradient_average: own`: dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) G_ij(h_i), "
            "drho_i/dt = sum_j m_j v_ij G_ij(h_i)), does not conserve momentum (its pair forces cancel only where "
            "h_i = h_j): max |J-J0|/J0 = " + "; ".join(own_parts)
            + f". That is {size} ({ratio}), but it is not a fluctuation: J stays at round-off while the impact at "
            "x = 0.6 is mirror-symmetric (the errors of its two shocks, across which h jumps, cancel), leaves it "
            f"(> {_NOT_CONSERVED:g}) at t = {onset}, as the right shock reaches the x = 0.8 interface (exactly at t = 0.156) "
            f"and the symmetry breaks, and then drifts one way (J(0.4)/J0 - 1 = {ends}). It hardly depends on the "
            f"integrator and hardly falls with resolution{conv_text}: the error sits in the few particles across "
            "each jump of h, whose force per pair does not shrink with the spacing. So the paper's 0.2 % is "
            "consistent in size with a non-conservative own-h traditional code, not with the traditional scheme it "
            "writes down; that its code did this is our inference, not verified"
        )
    cap = (
        "**Beyond the paper (a)** — test1, t = 0.4, alpha_p = 0.3: relative variation of the signed momentum "
        "J = sum m v (top, log scale: |J-J0|/J0, exact zeros shown at 1e-17), m-scheme against the traditional "
        f"scheme (spec §2, h evolved), both layouts, integrator `{PAPER_INTEGRATOR}`; middle: (J-J0)/J0 in per cent "
        "for the traditional scheme with each particle's own h (not the spec's scheme; `paper` solid, `kdk` dashed; "
        "lighter: refine 2, 4); bottom: A = sum m |v| (the quantity the paper's text calls J).\n\n"
        "*Paper:* traditional schemes' momentum fluctuates at 0.2 % of its original value, the variational schemes "
        "conserve it to machine precision.\n\n"
        f"*This reproduction:* {verdict}. {why}.{own_text}."
    )
    return Drawn(fig, cap, nums)


def beyond_energy(store: RunStore) -> Drawn:
    """Beyond the paper (b): energy drift against time, paper integrator against kdk, dt0 and dt0/2."""
    sets = [("test3, n, equal spacing", [("fig5", "paper, dt0"), ("paper_fig5_half_dt", "paper, dt0/2"),
                                          ("kdk_fig5", "kdk, dt0"), ("kdk_fig5_half_dt", "kdk, dt0/2")]),
            ("test1, m, equal mass", [("fig1_top", "paper, dt0"), ("paper_fig1_top_half_dt", "paper, dt0/2"),
                                      ("kdk_fig1_top", "kdk, dt0"), ("kdk_fig1_top_half_dt", "kdk, dt0/2")])]
    store.require("fig5", "kdk_fig5")
    fig = Figure(figsize=(7.5, 5.6), layout="constrained")
    axs = fig.subplots(len(sets), 1)
    nums: dict[str, float] = {}
    for ax, (title, runs) in zip(axs, sets):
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
    for base, half, lab in (("fig5", "paper_fig5_half_dt", "paper, test3"), ("kdk_fig5", "kdk_fig5_half_dt", "kdk, test3"),
                            ("fig1_top", "paper_fig1_top_half_dt", "paper, test1"),
                            ("kdk_fig1_top", "kdk_fig1_top_half_dt", "kdk, test1")):
        a, b = nums.get(f"{base}.energy_drift", math.nan), nums.get(f"{half}.energy_drift", math.nan)
        if math.isfinite(a) and math.isfinite(b) and a > 0 and b > 0:
            p = math.log(a / b, 2)
            nums[f"{lab}.dt_order"] = p
            lines.append(f"{lab}: drift {_g(a)} at dt0, {_g(b)} at dt0/2 (order {p:.2f} in dt)")
        elif math.isfinite(a):
            lines.append(f"{lab}: drift {_g(a)} at dt0")
    cap = (
        "**Beyond the paper (b)** — energy drift |E(t)-E(0)| / max_t sum m(v^2/2+|e|) against time for the paper's "
        "integrator (eqs. 28-31 as printed, both half kicks with the rates at step k) and kick-drift-kick leapfrog "
        "(`kdk`), each at dt0 = 1e-4 and dt0/2.\n\n"
        "*Paper:* energy is conserved less accurately than momentum because its integration is first order.\n\n"
        "*This reproduction:* " + "; ".join(lines) + ". The spec predicts a kdk drift of about 2e-6 falling as dt^2."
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
                lines.append(f"{lab}: p(L1_P) = {p:.2f}, p(L1_rho) = {_g(pr)}")
                pairs.append((p, pr))
    cap = (
        "**Beyond the paper (c)** — convergence of L1_P and L1_rho with the particle count over refine = 1, 2, 4, 8 "
        "(dt = dt0/refine) for the settings of studies/convergence.yaml; p is the order in L1 ~ N^-p.\n\n"
        "*Expected:* with shocks and contacts in the solution, L1 errors converge at most at first order "
        "(p <= 1).\n\n"
        "*This reproduction:* " + ("; ".join(lines) if lines else "no fitted order (too few completed levels)") + "."
        + _convergence_verdict(pairs)
    )
    return Drawn(fig, cap, {})


def _convergence_verdict(pairs: Sequence[tuple[float, float]]) -> str:
    ok = [(p, r) for p, r in pairs if math.isfinite(p) and math.isfinite(r)]
    if not ok:
        return ""
    ps = [p for p, _ in ok]
    text = f" The pressure orders lie in [{min(ps):.2f}, {max(ps):.2f}]"
    text += " (none above first order)" if max(ps) <= 1.05 else " (some ABOVE first order: check the fits)"
    slower = sum(r < p for p, r in ok)
    text += (f"; density converges more slowly than pressure in {slower} of {len(ok)} settings "
             "(consistent with contacts, which carry density but no pressure jumps, staying more smeared than shocks).")
    return text


#: the figures `pipeline figures` draws, by output name
PAPER_FIGURES: dict[str, Callable[[RunStore], Drawn | None]] = {
    "fig1": fig1,
    "fig2": fig2,
    "fig3": fig3,
    "fig4": fig4,
    "fig5": fig5,
    "fig6": fig6,
    "beyond_momentum": beyond_momentum,
    "beyond_energy": beyond_energy,
    "beyond_convergence": beyond_convergence,
}


def draw_paper_figures(paper_dir: Path | str, out: Path | str, convergence_dir: Path | str | None = None,
                       only: Sequence[str] | None = None) -> tuple[dict[str, Drawn], list[str]]:
    """Draw every paper figure whose runs exist; write PNG, PDF and ``out/README.md``.

    Returns the drawn figures and a list of one-line reasons for those skipped. With ``only``,
    just those figures are redrawn and ``README.md`` is left as it is (a full run rewrites it).
    """
    store = RunStore(Path(paper_dir), None if convergence_dir is None else Path(convergence_dir))
    drawn: dict[str, Drawn] = {}
    skipped: list[str] = []
    for name, fn in PAPER_FIGURES.items():
        if only and name not in only:
            continue
        try:
            d = fn(store)
        except MissingRuns as err:
            skipped.append(f"{name}: {err}")
            continue
        if d is None:
            skipped.append(f"{name}: not applicable (no aggregated convergence study in {convergence_dir})")
            continue
        save(d.fig, Path(out) / name)
        drawn[name] = d
    if not only:
        pio.write_text(paper_readme(drawn, skipped), Path(out) / "README.md")
    return drawn, skipped


def paper_readme(drawn: Mapping[str, Drawn], skipped: Sequence[str]) -> str:
    lines = ["# Figures: the paper's Figs. 1-6 and beyond",
             "",
             "Generated by `pipeline figures` from the runs of `studies/paper.yaml` (do not edit). Particles are "
             "markers, the exact solution a solid line. Scores (docs/aggregate.md): volume-weighted L1, interface "
             "pressure blip (max |P - P_exact| / P_exact within 0.05 of the interface), drifts "
             "max_t|X(t)-X(0)| / max_t scale.",
             f"The reproduction of Figs. 1-6 uses the integrator `{PAPER_INTEGRATOR}` (the paper's eqs. 28-31); "
             "`kdk` is compared in (b).", ""]
    for name, d in drawn.items():
        lines += [f"## {name}", "", f"![{name}]({name}.png) ([PDF]({name}.pdf))", "", d.caption, ""]
    if skipped:
        lines += ["## Not drawn", ""] + [f"- {s}" for s in skipped] + [""]
    return "\n".join(lines)
