"""The 2D figures (``pipeline figures --2d``): do the paper's 1D findings hold in two dimensions?

Drawn from the 2D studies' directories (``results/planar2d``, ``results/impact2d``,
``results/noh2d``; their runs and, where aggregated, their ``summary.nc``) and a 1D summary at
matched spacing (``results/match1d``), into ``results/figures/2d/`` (PNG and PDF):

- ``impact_maps``: the impact's pressure and density maps at three times for each scheme (the
  2D counterpart of the paper's Fig. 5);
- ``impact_axis``: the impact's axis-band pressure against the 1D exact solution along ``y = 0``
  with an inset at the interface;
- ``planar_particles``: every particle of the planar cases (``x`` against ``P``, all rows) over
  the exact solution, one row per problem, one column per scheme;
- ``bars_L1_P``, ``bars_blip_P``: the scores in 1D against 2D per scheme and layout;
- ``noh_density``: Noh's density against radius per scheme, with the closed form;
- ``convergence_2d``: Noh's ``L1_rho`` against the particle count (refine 1, 2).

Each function returns a :class:`~.common.Drawn` whose ``artists`` hold what was plotted (tests
read the arrays back against the datasets). The verdicts are in :mod:`.answer2d`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import io as pio
from ..config import RunConfig
from . import answer2d as A
from .run import exact_profile

SCHEMES = ("m", "n", "v", "traditional")
LAYOUTS = ("equal-mass", "equal-spacing")
#: the setting the run figures show unless told otherwise (the paper's mass flux, no conduction)
SETTING = {"layout": "equal-spacing", "alpha_p": 0.3, "alpha_e": 0.0}
#: fractions of the end time at which the impact maps are drawn (the nearest snapshots)
MAP_TIMES = (1 / 3, 2 / 3, 1.0)
#: half-width of the interface inset (cm): a few particle spacings either side
INSET_HALF = 0.06
_PTS = dict(marker="o", ms=1.2, ls="none", mfc="none", mew=0.4, alpha=0.6)


@dataclass
class Figure2D:
    """A drawn 2D figure, what it plotted (by name) and the notes on what it could not draw."""

    fig: Figure
    artists: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------------------------
# Finding runs
# --------------------------------------------------------------------------------------------


_KEYS = ("case", "scheme", "layout", "alpha_p", "alpha_e", "mach_ratio", "refine", "status")


@dataclass
class RunIndex:
    """The run files of study directories by their settings (from each file's attributes)."""

    rows: list[dict[str, Any]]

    @classmethod
    def scan(cls, *dirs: Path | str) -> "RunIndex":
        rows = []
        for d in dirs:
            for path in pio.iter_runs(d):
                try:
                    with xr.open_dataset(path, engine="netcdf4") as ds:
                        row = {k: ds.attrs.get(k) for k in _KEYS}
                except Exception:  # a truncated file is not a run
                    continue
                if row["status"] in ("ok", "failed"):
                    rows.append(dict(row, path=path))
        return cls(rows)

    def find(self, **sel: Any) -> Path | None:
        """The first completed run matching ``sel`` (floats compared to 1e-12; ``refine``
        defaults to the lowest present, ``mach_ratio`` must be given for a case that has one)."""
        def match(r):
            for k, v in sel.items():
                have = r.get(k)
                if isinstance(v, float):
                    if have is None or not (math.isclose(float(have), v, rel_tol=1e-12, abs_tol=1e-12)
                                            or (math.isnan(v) and math.isnan(float(have)))):
                        return False
                elif have != v:
                    return False
            return r["status"] == "ok"
        hits = sorted((r for r in self.rows if match(r)), key=lambda r: int(r.get("refine") or 1))
        return hits[0]["path"] if hits else None

    def open(self, **sel: Any) -> xr.Dataset | None:
        path = self.find(**sel)
        return None if path is None else pio.open_run(path)


def _problem_sel(problem: str) -> dict[str, Any]:
    """Run attributes of a 2D problem label: ``'test1-2d Ma=0.5'`` -> case and mach_ratio."""
    case, _, rest = problem.partition(" Ma=")
    return {"case": case, "mach_ratio": float(rest)} if rest else {"case": case}


# --------------------------------------------------------------------------------------------
# Run figures
# --------------------------------------------------------------------------------------------


def _arr(snap: xr.Dataset, q: str) -> np.ndarray:
    return np.asarray(snap[q], dtype=float)


def _exact(ds: xr.Dataset, t: float):
    return exact_profile(RunConfig.from_json(ds.attrs["config"]), t)


def impact_maps(runs: Mapping[str, xr.Dataset], fractions: Sequence[float] = MAP_TIMES) -> Figure2D:
    """Pressure and density maps of each scheme's impact run at the snapshots nearest
    ``fractions`` of its end time: one row per scheme, columns P and rho at each time."""
    out = Figure2D(Figure(figsize=(3.0 * 2 * len(fractions), 2.6 * max(len(runs), 1)), layout="constrained"))
    axs = out.fig.subplots(max(len(runs), 1), 2 * len(fractions), squeeze=False)
    for i, (scheme, ds) in enumerate(runs.items()):
        times = ds["time"].values
        for j, f in enumerate(fractions):
            k = int(np.argmin(np.abs(times - f * times[-1])))
            snap = ds.isel(time=k)
            x, y = _arr(snap, "x"), _arr(snap, "y")
            for c, q in enumerate(("P", "rho")):
                ax = axs[i, 2 * j + c]
                sc = ax.scatter(x, y, c=_arr(snap, q), s=max(0.2, min(4.0, 3000.0 / max(x.size, 1))),
                                cmap="viridis", linewidths=0, rasterized=True)
                out.artists[f"{scheme}_{q}_{j}"] = sc
                out.fig.colorbar(sc, ax=ax, shrink=0.8)
                ax.set_aspect("equal", adjustable="datalim")
                ax.set_title(f"{scheme}: {q} at t = {times[k]:.3g}", fontsize=8)
                ax.tick_params(labelsize=6)
    if not runs:
        out.notes.append("no impact run found")
    return out


def _band(ds: xr.Dataset, snap: xr.Dataset) -> np.ndarray:
    band = RunConfig.from_json(ds.attrs["config"]).case.window.band
    return np.abs(_arr(snap, "y")) <= band


def _valid_index(ds: xr.Dataset) -> tuple[int, Any]:
    """The last snapshot at which the axis solution is exact, and that solution's dataset."""
    times = ds["time"].values
    for k in range(times.size - 1, 0, -1):
        ex, sol, _ = _exact(ds, float(times[k]))
        if ex is not None:
            return k, (ex, sol)
    return times.size - 1, (None, None)


def impact_axis(runs: Mapping[str, xr.Dataset]) -> Figure2D:
    """The axis band's pressure of each scheme against the 1D exact solution at the last
    snapshot before the release wave arrives, with an inset at the interface (x = 0.8 at t 0)."""
    out = Figure2D(Figure(figsize=(12.0, 3.4), layout="constrained"))
    axs = out.fig.subplots(1, max(len(runs), 1), squeeze=False)[0]
    for ax, (scheme, ds) in zip(axs, runs.items()):
        k, (ex, sol) = _valid_index(ds)
        snap = ds.isel(time=k)
        band = _band(ds, snap)
        x, P = _arr(snap, "x")[band], _arr(snap, "P")[band]
        out.artists[f"{scheme}_P"], = ax.plot(x, P, color="C0", **_PTS)
        ax.set_title(f"{scheme}: axis band, t = {float(snap['time']):.3g}", fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("P")
        if ex is None:
            out.notes.append(f"{scheme}: no exact axis solution at any snapshot")
            continue
        out.artists[f"{scheme}_exact"], = ax.plot(ex["x"].values, ex["P"].values, "k-", lw=0.8)
        x0 = RunConfig.from_json(ds.attrs["config"]).case.blip_interface
        if x0 is None:  # a case naming no interface: no inset
            out.notes.append(f"{scheme}: the case has no blip_interface, so no interface inset")
            continue
        xi = sol.interface_position(x0)
        ins = ax.inset_axes([0.6, 0.5, 0.37, 0.42])
        near = np.abs(x - xi) <= INSET_HALF
        ins.plot(x[near], P[near], color="C0", **_PTS)
        ine = np.abs(ex["x"].values - xi) <= INSET_HALF
        ins.plot(ex["x"].values[ine], ex["P"].values[ine], "k-", lw=0.8)
        ins.axvline(xi, color="0.6", lw=0.6, ls="--")
        ins.tick_params(labelsize=5)
    return out


def planar_particles(runs: Mapping[str, Mapping[str, xr.Dataset]]) -> Figure2D:
    """Every particle (all rows) of the planar runs, ``x`` against ``P`` at the final time, over
    the exact solution: one row per problem, one column per scheme."""
    schemes = sorted({s for r in runs.values() for s in r}, key=lambda s: SCHEMES.index(s) if s in SCHEMES else 9)
    out = Figure2D(Figure(figsize=(3.2 * max(len(schemes), 1), 2.6 * max(len(runs), 1)), layout="constrained"))
    axs = out.fig.subplots(max(len(runs), 1), max(len(schemes), 1), squeeze=False)
    for i, (problem, by_scheme) in enumerate(runs.items()):
        for j, scheme in enumerate(schemes):
            ax = axs[i, j]
            ds = by_scheme.get(scheme)
            if ds is None:
                ax.set_axis_off()
                continue
            snap = ds.isel(time=-1)
            t = float(snap["time"])
            out.artists[f"{problem}|{scheme}"], = ax.plot(_arr(snap, "x"), _arr(snap, "P"), color="C0", **_PTS)
            ex, _, note = _exact(ds, t)
            if ex is not None:
                out.artists[f"{problem}|{scheme}|exact"], = ax.plot(ex["x"].values, ex["P"].values, "k-", lw=0.8)
            elif note:
                out.notes.append(f"{problem} {scheme}: {note}")
            ax.set_title(f"{problem}, {scheme} (t = {t:.3g})", fontsize=8)
            ax.set_xlabel("x", fontsize=7)
            ax.set_ylabel("P", fontsize=7)
            ax.tick_params(labelsize=6)
    return out


def noh_density(runs: Mapping[str, xr.Dataset]) -> Figure2D:
    """Noh's density against radius for each scheme at the final time, with the closed form and
    the metrics window."""
    out = Figure2D(Figure(figsize=(3.2 * max(len(runs), 1), 3.0), layout="constrained"))
    axs = out.fig.subplots(1, max(len(runs), 1), squeeze=False)[0]
    for ax, (scheme, ds) in zip(axs, runs.items()):
        snap = ds.isel(time=-1)
        case = RunConfig.from_json(ds.attrs["config"]).case
        disc = case.regions[0]
        r = np.hypot(_arr(snap, "x") - disc.cx, _arr(snap, "y") - disc.cy)
        out.artists[f"{scheme}_rho"], = ax.plot(r, _arr(snap, "rho"), color="C0", **_PTS)
        ex, _, note = _exact(ds, float(snap["time"]))
        if ex is not None:
            out.artists[f"{scheme}_exact"], = ax.plot(ex["r"].values, ex["rho"].values, "k-", lw=0.8)
        else:
            out.notes.append(f"{scheme}: {note}")
        ax.axvline(case.window.r_max, color="0.6", ls="--", lw=0.7)
        ax.set_xlim(0.0, min(1.0, 2.0 * case.window.r_max))
        ax.set_title(f"{scheme} (t = {float(snap['time']):.3g})", fontsize=9)
        ax.set_xlabel("r")
        ax.set_ylabel(r"$\rho$")
    return out


# --------------------------------------------------------------------------------------------
# Summary figures
# --------------------------------------------------------------------------------------------


def bars(s1: xr.Dataset, s2: Mapping[str, xr.Dataset] | xr.Dataset, metric: str,
         problems: Sequence[tuple[str, str]], alpha_p: float = A.FLUX) -> Figure2D:
    """``metric`` in 1D against 2D per scheme and layout at ``alpha_p`` (and ``alpha_e`` 0):
    one panel per ``(1D, 2D)`` problem pair, bar pairs per scheme x layout; ``s2`` is one 2D
    summary or one per 2D problem."""
    out = Figure2D(Figure(figsize=(4.2 * max(len(problems), 1), 3.2), layout="constrained"))
    axs = out.fig.subplots(1, max(len(problems), 1), squeeze=False)[0]
    labels = [f"{s}\n{l.split('-')[1]}" for s in SCHEMES for l in LAYOUTS]
    pos = np.arange(len(labels))
    for ax, (p, p2) in zip(axs, problems):
        sum2 = s2 if isinstance(s2, xr.Dataset) else s2[p2]
        v1 = np.array([A.cell(s1, metric, p, scheme=s, layout=l, alpha_p=alpha_p) for s in SCHEMES for l in LAYOUTS])
        v2 = np.array([A.cell(sum2, metric, p2, scheme=s, layout=l, alpha_p=alpha_p)
                       for s in SCHEMES for l in LAYOUTS])
        out.artists[f"{p}|1D"] = ax.bar(pos - 0.2, np.nan_to_num(v1), 0.4, label="1D", color="C1")
        out.artists[f"{p}|2D"] = ax.bar(pos + 0.2, np.nan_to_num(v2), 0.4, label="2D", color="C0")
        out.artists[f"{p}|values"] = (v1, v2)
        ax.set_xticks(pos, labels, fontsize=6)
        ax.set_title(f"{p} / {p2}: {metric}, alpha_p {alpha_p:g}", fontsize=8)
        if np.any(np.nan_to_num(np.r_[v1, v2]) > 0):
            ax.set_yscale("log")
        ax.legend(fontsize=7)
    return out


def convergence_2d(s: xr.Dataset, metric: str = "L1_rho", problem: str = "noh-2d") -> Figure2D:
    """``metric`` against the particle count over ``refine`` per scheme (``alpha_p`` 0.3 or the
    lowest present, ``alpha_e`` 0, equal spacing where the layout is swept), log-log."""
    out = Figure2D(Figure(figsize=(4.6, 3.4), layout="constrained"))
    ax = out.fig.subplots()
    if "refine" not in s.dims or problem not in s["problem"].values:
        out.notes.append(f"no refine axis or no {problem} in the summary")
        return out
    aps = s["alpha_p"].values.tolist() if "alpha_p" in s.dims else [None]
    ap = A.FLUX if A.FLUX in aps else aps[0]
    for scheme in [x for x in SCHEMES if x in s["scheme"].values]:
        sel = {"scheme": scheme, **({"alpha_p": ap} if ap is not None else {})}
        if "layout" in s.dims:
            sel["layout"] = "equal-spacing" if "equal-spacing" in s["layout"].values else s["layout"].values[0]
        ref = s["refine"].values
        y = np.array([A.cell(s.sel(refine=[r]), metric, problem, **sel) for r in ref])
        n = np.array([A.cell(s.sel(refine=[r]), "n_particles", problem, **sel) for r in ref])
        out.artists[scheme], = ax.loglog(n, y, "o-", label=scheme)
    ax.set_xlabel("particles N")
    ax.set_ylabel(metric)
    ax.set_title(f"{problem}: {metric} against N (alpha_p {ap:g})" if ap is not None else problem, fontsize=9)
    ax.legend(fontsize=7)
    return out


def order(n: Sequence[float], y: Sequence[float]) -> float:
    """``p`` in ``y ~ N^-p/2`` per unit of the 2D spacing: minus twice the slope of ``log y`` on
    ``log N`` (N grows as the spacing squared in 2D), from the first and last finite points."""
    pts = [(a, b) for a, b in zip(n, y) if math.isfinite(a) and math.isfinite(b) and a > 0 and b > 0]
    if len(pts) < 2:
        return math.nan
    (n0, y0), (n1, y1) = pts[0], pts[-1]
    return -2.0 * math.log(y1 / y0) / math.log(n1 / n0)
