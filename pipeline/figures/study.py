"""Figures of a study's Summary dataset, drawn by ``pipeline aggregate`` into ``DIR/figures/``.

:data:`STUDY_FIGURES`, one function per figure: heat maps of ``L1_P`` and ``blip_P`` over
``(alpha_p, alpha_e)`` or ``(alpha_p, mach_ratio)`` per scheme and layout on a shared colour
scale, drift per scheme, a map of failed runs, (when the study sweeps ``refine``) the
convergence of ``L1``, and (when it has the colliding rings) their bounce and fragments and,
from the run files, their maps at four times (:func:`rings_maps`). Each function takes the summary (and the per-run rows) and returns a
``Figure`` or ``None`` when it does not apply.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import matplotlib
import numpy as np
import xarray as xr
from matplotlib import colors as mcolors
from matplotlib import patches as mpatches
from matplotlib.figure import Figure

from .. import metrics
from ..config import SCHEMES
from ..study import case_view, heatmap_stem
from .common import save, save_many


def _reduce_min(da: xr.DataArray, keep: Sequence[str]) -> xr.DataArray:
    """Minimum over every dimension not in ``keep`` (NaN where no cell has a value)."""
    drop = [d for d in da.dims if d not in keep]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return da.min(drop, skipna=True) if drop else da


def _has(summary: xr.Dataset, dim: str) -> bool:
    return dim in summary.dims


def _varies(sub: xr.Dataset, dim: str) -> bool:
    """Whether completed runs of ``sub`` sit at two or more values of ``dim``."""
    if dim not in sub.dims or sub.sizes[dim] < 2:
        return False
    ok = sub["status"] == "ok"
    return int(ok.any([d for d in ok.dims if d != dim]).sum()) > 1


def _heat_axes(summary: xr.Dataset, problem: str) -> list[str | None]:
    """The second axis of the heat maps of ``problem``: alpha_e where it varies, else none."""
    return ["alpha_e"] if _varies(summary.sel(problem=problem), "alpha_e") else [None]


def mach_cases(summary: xr.Dataset) -> list[str]:
    """The cases whose completed runs span two or more Mach ratios (a heat map over mach_ratio)."""
    if "mach_ratio" not in summary.coords:
        return []
    cases = dict.fromkeys(str(c) for c in summary["case"].values)
    return [c for c in cases if "mach_ratio" in case_view(summary, c).dims and _varies(case_view(summary, c), "mach_ratio")]


def _view(summary: xr.Dataset, key: str, y_axis: str | None) -> xr.Dataset | None:
    """The part of the summary a heat map draws: one problem, or a case over its Mach ratios."""
    if y_axis == "mach_ratio":
        return case_view(summary, key) if key in set(summary["case"].values.tolist()) else None
    return summary.sel(problem=key) if key in summary["problem"].values else None


def _panels(sub: xr.Dataset) -> list[tuple[str | None, str | None]]:
    """(scheme, layout) pairs of ``sub`` with at least one run of the study."""
    schemes = list(sub["scheme"].values) if _has(sub, "scheme") else [None]
    layouts = list(sub["layout"].values) if _has(sub, "layout") else [None]
    out = []
    for s in schemes:
        for lay in layouts:
            sel = {k: v for k, v in (("scheme", s), ("layout", lay)) if v is not None}
            if bool((sub["run_id"].sel(sel) != "").any()):
                out.append((s, lay))
    return out


def heatmap(summary: xr.Dataset, metric: str, key: str, y_axis: str | None) -> Figure | None:
    """``metric`` over ``(alpha_p, y_axis)`` for each scheme and layout of problem ``key``
    (of case ``key`` over its Mach ratios when ``y_axis`` is ``mach_ratio``).

    Cells show the minimum over the other axes; one logarithmic colour scale for all panels
    (linear if a value is not positive); grey: no completed run.
    """
    sub = _view(summary, key, y_axis)
    if sub is None:
        return None
    panels = _panels(sub)
    if not panels:
        return None
    x_axis = "alpha_p" if _has(sub, "alpha_p") else None
    keep = [d for d in ("scheme", "layout", x_axis, y_axis) if d]
    # only the axis values this problem has runs at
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
    fig.suptitle(f"{key}: {metric} (minimum over the other axes; grey: no completed run)", fontsize=10)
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


def heatmap_L1_P(summary: xr.Dataset, key: str, y_axis: str | None, rows=None) -> Figure | None:
    """Volume-weighted pressure error of ``key`` over (alpha_p, y_axis), per scheme and layout."""
    return heatmap(summary, "L1_P", key, y_axis)


def heatmap_blip_P(summary: xr.Dataset, key: str, y_axis: str | None, rows=None) -> Figure | None:
    """Interface pressure blip of ``key`` over (alpha_p, y_axis), per scheme and layout."""
    return heatmap(summary, "blip_P", key, y_axis)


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


def failures(summary: xr.Dataset, rows=None) -> Figure | None:
    """Map of every cell's status: ok, failed, not yet run, not in the study; one panel per problem."""
    cases = [c for c in summary["problem"].values if bool((summary["run_id"].sel(problem=c) != "").any())]
    if not cases:
        return None
    rowdims = [d for d in ("scheme", "layout") if _has(summary, d)]
    allcols = [d for d in summary.dims if d not in rowdims and d != "problem"]
    fig = Figure(figsize=(10, 1.2 + 1.6 * len(cases) + 0.25 * len(cases) * 4), layout="constrained")
    axs = np.atleast_1d(fig.subplots(len(cases), 1, squeeze=False)).ravel()
    cmap = mcolors.ListedColormap(["white", "0.75", "tab:red", "tab:green"])
    norm = mcolors.BoundaryNorm([-0.5, 0.5, 1.5, 2.5, 3.5], 4)
    for ax, case in zip(axs, cases):
        sub = summary.sel(problem=case)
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
    # the cases with a line to draw: some cell scored at two refinements or more
    cases = [c for c in summary["problem"].values
             if int(np.isfinite(summary["L1_P"].sel(problem=c)).sum("refine").max()) >= 2]
    if not cases:
        return None
    others = [d for d in summary.dims if d not in ("problem", "refine")]
    # one legend per case, under its L1_rho panel (the two panels draw the same lines), two
    # columns; the figure grows with the longest legend so that no axes collapse (the strength
    # study has 48 lines per case)
    lines = max(summary.sel(problem=c).stack(cell=others).sizes["cell"] if others else 1 for c in cases)
    fig = Figure(figsize=(4.2 * len(cases), 6.4 + 0.12 * math.ceil(lines / 2)), layout="constrained")
    axs = fig.subplots(2, len(cases), squeeze=False)
    from matplotlib.ticker import NullFormatter

    for j, case in enumerate(cases):
        sub = summary.sel(problem=case)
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
                if i == 1:
                    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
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


def _rings_cells(summary: xr.Dataset) -> list[dict[str, Any]]:
    """Every cell of the summary with a rings score: its coordinates and the scores."""
    if "rings_restitution" not in summary:
        return []
    names = ["rings_restitution", "rings_fragments", "rings_fragments_max"]
    st = summary[names].stack(cell=list(summary["rings_restitution"].dims))
    cells = []
    for i in range(st.sizes["cell"]):
        c = st.isel(cell=i)
        if not math.isfinite(float(c["rings_restitution"])):
            continue
        cells.append({**{k: c[k].item() for k in c.coords if k in summary.dims},
                      **{k: float(c[k]) for k in names}})
    return cells


def rings(summary: xr.Dataset, rows=None) -> Figure | None:
    """The colliding rings (docs/equations.md): the coefficient of restitution and the
    fragments (at the end: filled; the most of any snapshot: open) per scheme, one series per
    setting of the other swept options (``alpha_p``, ``artificial_stress``, ...)."""
    cells = _rings_cells(summary)
    if not cells:
        return None
    other = [k for k in cells[0] if k not in ("scheme", "rings_restitution", "rings_fragments", "rings_fragments_max")
             and len({str(c[k]) for c in cells}) > 1]
    schemes = [s for s in SCHEMES if any(c.get("scheme") == s for c in cells)] or [""]
    settings = sorted({tuple(c[k] for k in other) for c in cells})
    fig = Figure(figsize=(9.0, 4.0), layout="constrained")
    ax_r, ax_f = fig.subplots(1, 2)
    width = 0.8 / max(len(settings), 1)
    for j, key in enumerate(settings):
        label = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in zip(other, key)) or "all"
        xs, rest, frag, most = [], [], [], []
        for i, sch in enumerate(schemes):
            for c in cells:
                if c.get("scheme", "") == sch and tuple(c[k] for k in other) == key:
                    xs.append(i - 0.4 + (j + 0.5) * width)
                    rest.append(c["rings_restitution"])
                    frag.append(c["rings_fragments"])
                    most.append(c["rings_fragments_max"])
        bars = ax_r.bar(xs, rest, width=width, label=label)
        colour = bars.patches[0].get_facecolor() if bars.patches else None
        ax_f.plot(xs, frag, "o", color=colour, label=label)
        ax_f.plot(xs, most, "o", mfc="none", color=colour)
    for ax in (ax_r, ax_f):
        ax.set_xticks(range(len(schemes)), schemes)
        ax.set_xlabel("scheme")
    ax_r.axhline(0.0, color="0.5", lw=0.8)
    ax_r.set_ylabel("rings_restitution")
    ax_r.set_title("bounce: 1 elastic, 0 none", fontsize=9)
    ax_f.axhline(2.0, color="0.5", lw=0.8, ls="--")
    ax_f.set_ylabel("fragments (filled: end, open: most)")
    ax_f.set_title("two whole rings: 2", fontsize=9)
    handles, labels = ax_r.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4), fontsize=7)
    return fig


#: fractions of the end time at which the rings' maps are drawn (the nearest snapshots)
RINGS_MAP_TIMES = (0.25, 0.5, 0.75, 1.0)


def rings_maps(runs: Mapping[str, xr.Dataset], fractions: Sequence[float] = RINGS_MAP_TIMES) -> Figure:
    """The colliding rings at the snapshots nearest ``fractions`` of the end time, one row per
    run (``runs``: label -> Run dataset), the particles coloured by the von Mises stress."""
    fig = Figure(figsize=(2.6 * len(fractions), 2.2 * len(runs) + 0.4), layout="constrained")
    axs = np.atleast_2d(fig.subplots(len(runs), len(fractions), squeeze=False))
    for row, (label, ds) in zip(axs, runs.items()):
        times = np.asarray(ds["time"].values, dtype=float)
        for ax, f in zip(row, fractions):
            k = int(np.argmin(np.abs(times - f * times[-1])))
            snap = ds.isel(time=k)
            q = "von_mises" if "von_mises" in snap.variables else "P"
            x, y = np.asarray(snap["x"], dtype=float), np.asarray(snap["y"], dtype=float)
            ax.scatter(x, y, c=np.asarray(snap[q], dtype=float), s=max(0.3, min(4.0, 3000.0 / max(x.size, 1))),
                       cmap="viridis", linewidths=0)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{label}, t = {times[k]:.3g}", fontsize=8)
            ax.tick_params(labelsize=6)
    return fig


def rings_runs(rows: Sequence[Mapping[str, Any]], runs_dir: Path) -> dict[str, xr.Dataset]:
    """The completed rings runs :func:`rings_maps` draws: the first scheme's, at the smallest
    ``alpha_p``, one per ``artificial_stress`` (label ``artificial_stress <value>``)."""
    from .. import io as pio

    ok = [r for r in rows if str(r.get("problem", "")).startswith("rings") and r.get("status") == "ok"
          and (runs_dir / f"{r['run_id']}.nc").is_file()]
    if not ok:
        return {}
    schemes = [s for s in SCHEMES if any(r.get("scheme") == s for r in ok)]
    if schemes:
        ok = [r for r in ok if r.get("scheme") == schemes[0]]
    if any("alpha_p" in r for r in ok):
        low = min(float(r.get("alpha_p", 0.0)) for r in ok)
        ok = [r for r in ok if float(r.get("alpha_p", 0.0)) == low]
    out: dict[str, xr.Dataset] = {}
    for r in sorted(ok, key=lambda r: float(r.get("artificial_stress", 0.0))):
        label = f"{r.get('scheme', '')} artificial_stress {float(r.get('artificial_stress', 0.0)):g}".strip()
        out.setdefault(label, pio.open_run(runs_dir / f"{r['run_id']}.nc"))
    return out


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
    """A study figure: its function, and whether it is drawn once per problem (and once per
    case over its Mach ratios)."""

    function: Callable[..., Figure | None]
    per_case: bool = False


STUDY_FIGURES: dict[str, StudyFigure] = {
    "L1_P": StudyFigure(heatmap_L1_P, per_case=True),
    "blip_P": StudyFigure(heatmap_blip_P, per_case=True),
    "drift": StudyFigure(drift),
    "failures": StudyFigure(failures),
    "convergence": StudyFigure(convergence),
    "rings": StudyFigure(rings),
}


def study_figures(summary: xr.Dataset, rows=None) -> dict[str, Figure]:
    """Every applicable study figure by file stem (:func:`heatmap_stem`, ``drift``, ...)."""
    out: dict[str, Figure] = {}
    for name, spec in STUDY_FIGURES.items():
        if spec.per_case:
            keys = [(str(p), y) for p in summary["problem"].values for y in _heat_axes(summary, str(p))]
            keys += [(c, "mach_ratio") for c in mach_cases(summary)]
            for key, y in keys:
                fig = spec.function(summary, key, y, rows=rows)
                if fig is not None:
                    out[heatmap_stem(name, key, y)] = fig
        else:
            fig = spec.function(summary, rows=rows)
            if fig is not None:
                out[name] = fig
    return out


def draw_study_figures(summary: xr.Dataset, outdir: Path | str, rows=None) -> list[Path]:
    """Draw and save every applicable study figure into ``outdir`` (PNG and PDF; in
    parallel processes, :func:`pipeline.figures.common.save_many`); with the
    colliding rings among the runs of ``rows`` (in ``outdir/../runs``), their maps
    (``rings_maps``)."""
    paths = save_many([(fig, Path(outdir) / stem) for stem, fig in study_figures(summary, rows).items()])
    runs = rings_runs(rows or [], Path(outdir).parent / "runs")
    if runs:
        paths += save(rings_maps(runs), Path(outdir) / "rings_maps")
        for ds in runs.values():
            ds.close()
    return paths
