"""The study report (``DIR/report.md``) from a Summary dataset and its per-run rows.

:func:`report_markdown` joins one section per function: the header; the answer first (per
problem, the best setting by ``L1_P`` and by ``blip_P`` with the problem's heat maps embedded;
where the mass flux wins or loses against ``alpha_p = 0``; the best setting by each standard
problem's own score); the failures in one short table, each with its ``pipeline show`` command;
then the long tables
(best settings per scheme and layout, the tables against the dissipation axes, the conservation
drifts, the convergence orders), the missing runs and the list of figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import xarray as xr

from . import __version__
from .metrics import QUANTITIES
from .study import heatmap_stem, same_value

#: axes the report tabulates the scores against (when the study sweeps them)
TABLE_AXES = ("alpha_p", "alpha_e", "mach_ratio")


def _fmt(v: Any) -> str:
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    f = float(v)
    if math.isnan(f):
        return "—"
    if f.is_integer() and abs(f) < 1e7:
        return str(int(f))
    return f"{f:.3g}"


def _isnan(v: Any) -> bool:
    return isinstance(v, float) and math.isnan(v)


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(v) for v in r) + " |")
    return "\n".join(lines)


def _settings(row: Mapping[str, Any], names: Sequence[str]) -> str:
    return ", ".join(f"{a}={_fmt(row[a])}" for a in names) or "(one run)"


@dataclass
class _Study:
    """What every section reads: the summary, the rows as a DataFrame, and the axes split into
    the problem/resolution ``group`` (never compared across) and the ``varying`` settings."""

    summary: xr.Dataset
    df: Any
    axes: list[str]
    group: list[str]
    varying: list[str]
    ok: Any

    @classmethod
    def of(cls, summary: xr.Dataset, rows: Sequence[Mapping[str, Any]]) -> "_Study":
        import pandas as pd

        df = pd.DataFrame(list(rows))
        axes = [str(a) for a in summary.dims]
        # the problem (a case at its mach_ratio) and the resolution (refine) are not settings to
        # choose: the best settings are looked for within each of them, never across them
        group = [a for a in ("problem", "refine", "scheme", "layout")
                 if a in axes and (a in ("problem", "scheme", "layout") or summary.sizes[a] > 1)]
        varying = [a for a in axes if a not in group and summary.sizes[a] > 1]
        ok = df[df["status"] == "ok"] if len(df) else df
        return cls(summary, df, axes, group, varying, ok)

    def count(self, status: str) -> int:
        return int((self.df["status"] == status).sum()) if len(self.df) else 0


def _header(st: _Study, name: str, description: str, version: str, extra_files: int,
            errors: Sequence[str]) -> list[str]:
    """Title, counts, axes, provenance; files not scored and cell clashes, if any."""
    out: list[str] = [f"# Study report: {name}", ""]
    if description:
        out += [description.strip(), ""]
    n = {s: st.count(s) for s in ("ok", "failed", "missing")}
    out += [f"Runs: {len(st.df)} in the study; {n['ok']} ok, {n['failed']} failed, {n['missing']} missing (not run yet).",
            "Axes: " + ", ".join(f"`{a}` ({st.summary.sizes[a]})" for a in st.axes) + ".",
            f"Scores at each run's final time against the exact solution (docs/aggregate.md); "
            f"pipeline {__version__}" + (f", study written by {version.strip()}" if version else "") + ".", ""]
    if extra_files:
        out += [f"{extra_files} run file(s) in runs/ are not part of this study and were not scored into the summary.", ""]
    if errors:
        out += ["**Run files that could not be scored:**", ""] + [f"- {e}" for e in errors] + [""]
    if st.summary.attrs.get("collisions"):
        out += ["**Runs sharing a summary cell** (an option varies that is not an axis; the first is kept):", ""]
        out += [f"- {c}" for c in str(st.summary.attrs["collisions"]).splitlines()] + [""]
    return out


def _best_row(sub: Any, metric: str) -> Any:
    """The row of ``sub`` with the lowest finite ``metric``, or None."""
    s = sub[np.isfinite(sub[metric].astype(float))]
    return None if len(s) == 0 else s.loc[s[metric].astype(float).idxmin()]


def _answer(st: _Study, figures: Sequence[str]) -> list[str]:
    """The first table: per problem (and resolution), the best setting by L1_P and by blip_P
    over every other axis, scheme and layout included, with the problem's heat maps."""
    keys = [g for g in st.group if g in ("problem", "refine")]
    settings = [a for a in st.axes if a not in keys and st.summary.sizes[a] > 1]
    stems = {Path(f).stem for f in figures}
    out = ["## Best setting per problem", "",
           "Lowest volume-weighted pressure error `L1_P` and lowest interface pressure blip `blip_P` of the "
           "completed runs of each problem (a case at one Mach ratio), over " + (", ".join(f"`{a}`" for a in settings)
                                                                                or "no swept axis") + ".", ""]
    body = []
    for key, sub in (st.ok.groupby(keys, sort=False) if len(st.ok) else []):
        key = key if isinstance(key, tuple) else (key,)
        line: list[Any] = list(key)
        for metric, other in (("L1_P", "blip_P"), ("blip_P", "L1_P")):
            best = _best_row(sub, metric)
            here = [a for a in settings if sub[a].astype(str).nunique() > 1]  # what varies in this problem
            line += ["—", math.nan, math.nan] if best is None else [_settings(best, here), best[metric], best[other]]
        maps = [f"![{m} {key[0]}](figures/{s}.png)" for m in ("L1_P", "blip_P")
                for s in [heatmap_stem(m, str(key[0]), y) for y in (None, "alpha_e")] if s in stems]
        body.append(line + [" ".join(maps) or "—"])
    return out + [_table(keys + ["best by L1_P", "L1_P", "blip_P there", "best by blip_P", "blip_P", "L1_P there",
                                 "heat maps"], body), ""]


#: the scores of the standard problems the report names a best setting for (smallest |value|)
PROBLEM_SCORES = ("sedov_shock_offset_h", "L1_vphi", "gresho_angular_momentum_drift", "square_shape_error",
                  "noh_central_density_error", "plate_period_error")
#: a ratio of L1_P (mass flux on over off) below 1 - TIE is a win, above 1 + TIE a loss
TIE = 0.05


def flux_outcomes(st: _Study) -> list[list[Any]]:
    """Per problem, ``alpha_p > 0`` value and (when swept) limiter setting: how the runs with the
    mass flux compare with the same setting at ``alpha_p = 0``: pairs, wins / ties / losses by
    ``L1_P`` (:data:`TIE`), ``breaks`` (fails where ``alpha_p = 0`` completed), ``rescues`` (the
    reverse), the median ``L1_P`` and ``blip_P`` ratios of the completed pairs."""
    df = st.df
    if not len(df) or "alpha_p" not in df.columns or not any(same_value(v, 0.0) for v in df["alpha_p"]):
        return []
    split = [a for a in st.axes if "limit" in a and st.summary.sizes[a] > 1]
    match = [a for a in st.axes if a not in ("alpha_p", *split)]
    zero = df[[same_value(v, 0.0) for v in df["alpha_p"]]]
    base = {tuple(str(r[a]) for a in match): r for _, r in zero.iterrows()}
    rows = []
    on = df[[not same_value(v, 0.0) for v in df["alpha_p"]]]
    for key, sub in on.groupby(["problem", "alpha_p", *split], sort=True):
        count = {"pairs": 0, "wins": 0, "ties": 0, "losses": 0, "breaks": 0, "rescues": 0}
        ratios: dict[str, list[float]] = {"L1_P": [], "blip_P": []}
        for _, r in sub.iterrows():
            b = base.get(tuple(str(r[a]) for a in match))
            if b is None or "missing" in (r["status"], b["status"]):
                continue
            count["pairs"] += 1
            if r["status"] != "ok" or b["status"] != "ok":
                count["breaks" if b["status"] == "ok" else "rescues"] += r["status"] != b["status"]
                continue
            for m in ratios:
                x, y = float(r[m]), float(b[m])
                if math.isfinite(x) and math.isfinite(y) and y > 0:
                    ratios[m].append(x / y)
            q = float(r["L1_P"]) / float(b["L1_P"]) if float(b["L1_P"]) > 0 else math.nan
            count["wins" if q < 1 - TIE else "losses" if q > 1 + TIE else "ties"] += math.isfinite(q)
        med = [float(np.median(v)) if v else math.nan for v in ratios.values()]
        rows.append(list(key) + list(count.values()) + med)
    return rows


def _mass_flux(st: _Study) -> list[str]:
    """Where the mass flux wins or loses against none (:func:`flux_outcomes`)."""
    rows = flux_outcomes(st)
    if not rows:
        return []
    split = [a for a in st.axes if "limit" in a and st.summary.sizes[a] > 1]
    out = ["## The mass flux against none", "",
           f"Each run with `alpha_p > 0` against the run of the same setting at `alpha_p = 0`: a win when its "
           f"`L1_P` is below {1 - TIE:g} of it, a loss above {1 + TIE:g}; a break: it failed where `alpha_p = 0` "
           "completed (a rescue: the reverse); median ratios over the pairs that both completed.", ""]
    return out + [_table(["problem", "alpha_p", *split, "pairs", "wins", "ties", "losses", "breaks", "rescues",
                          "median L1_P ratio", "median blip_P ratio"], rows), ""]


def _problem_scores(st: _Study) -> list[str]:
    """The best setting of each standard problem by its own scores (:data:`PROBLEM_SCORES`)."""
    ok = st.ok
    scores = [m for m in PROBLEM_SCORES if len(ok) and m in ok.columns]
    keys = [g for g in st.group if g in ("problem", "refine")]
    settings = [a for a in st.axes if a not in keys and st.summary.sizes[a] > 1]
    body = []
    for key, sub in (ok.groupby(keys, sort=False) if scores else []):
        key = key if isinstance(key, tuple) else (key,)
        for m in scores:
            v = sub[m].astype(float).abs()
            v = v[np.isfinite(v)]
            if not len(v):
                continue
            best = sub.loc[v.idxmin()]
            here = [a for a in settings if sub[a].astype(str).nunique() > 1]
            body.append(list(key) + [f"`{m}`", _settings(best, here), float(best[m]), float(v.median())])
    if not body:
        return []
    return ["## Best setting by each problem's own score", "",
            "Smallest `|score|` of the completed runs (docs/datasets.md: the 2D scores).", "",
            _table(keys + ["score", "best setting", "value", "median |value|"], body), ""]


#: the colliding rings' scores the report tabulates (docs/equations.md, the colliding rings)
RINGS_COLUMNS = ("rings_restitution", "rings_fragments", "rings_fragments_max", "rings_largest_fragment")


def _rings(st: _Study) -> list[str]:
    """Every completed run of the colliding rings: its setting, bounce and fragments."""
    ok = st.ok
    if not len(ok) or "rings_restitution" not in ok.columns:
        return []
    rings = ok[np.isfinite(ok["rings_restitution"].astype(float))]
    if not len(rings):
        return []
    shown = [a for a in st.axes if a == "problem" or st.summary.sizes[a] > 1]
    body = [[r[a] for a in shown] + [float(r[c]) for c in RINGS_COLUMNS] for _, r in rings.iterrows()]
    return ["## The colliding rings", "",
            "Each completed rings run: the coefficient of restitution (1 elastic, 0 no bounce, negative "
            "still closing), the fragments at the end and the most of any snapshot (two whole rings "
            "apart: 2), the largest fragment's share of the mass (docs/equations.md, the colliding rings).", "",
            _table(shown + ["restitution", "fragments", "fragments max", "largest fragment"], body), ""]


def _failures_short(st: _Study) -> list[str]:
    """The failed runs in one table, each with the command that shows it."""
    df = st.df
    failed = df[df["status"] == "failed"] if len(df) else df
    out = [f"## Failures ({len(failed)})", ""]
    if len(failed) == 0:
        return out + ["No run failed.", ""]
    settings = [a for a in st.axes if a != "problem" and st.summary.sizes[a] > 1]
    body = [[r["problem"], _settings(r, settings), r["failure"] or "(no reason recorded)",
             f"`pipeline show runs/{r['run_id']}.nc`"] for _, r in failed.iterrows()]
    return out + [_table(["problem", "setting", "reason", "look at it"], body), ""]


def _best_settings(st: _Study) -> list[str]:
    """The settings with the lowest L1_P and the lowest blip_P, within each group."""
    group, varying, ok = st.group, st.varying, st.ok
    out = ["## Best settings per problem, scheme and layout", "",
           "Lowest volume-weighted pressure error `L1_P`, and lowest interface pressure blip `blip_P`, "
           "over the other axes (" + (", ".join(f"`{a}`" for a in varying) or "none swept") + "), "
           "separately for each " + ", ".join(f"`{g}`" for g in group) + ".", ""]
    body = []
    if len(ok) and group:
        for key, sub in ok.groupby(group, sort=True, dropna=False):
            key = key if isinstance(key, tuple) else (key,)
            line: list[Any] = list(key)
            for metric, other in (("L1_P", "blip_P"), ("blip_P", "L1_P")):
                s = sub[np.isfinite(sub[metric].astype(float))]
                if len(s) == 0:
                    line += ["—", math.nan, math.nan]
                    continue
                best = s.loc[s[metric].astype(float).idxmin()]
                here = [a for a in varying if sub[a].astype(str).nunique() > 1]  # axes that vary in this group
                line += [_settings(best, here), best[metric], best[other]]
            body.append(line)
    return out + [_table(group + ["best by L1_P", "L1_P", "blip_P there", "best by blip_P", "blip_P", "L1_P there"], body), ""]


def _axis_tables(st: _Study) -> list[str]:
    """``L1_P`` and ``blip_P`` against each swept axis of :data:`TABLE_AXES` (minima); against
    ``mach_ratio`` the rows are cases (a problem is a case at one Mach ratio)."""
    out: list[str] = []
    summary, ok, df = st.summary, st.ok, st.df
    for axis in TABLE_AXES:
        if axis not in df.columns:
            continue
        values = sorted({float(v) for v in df[axis] if not _isnan(float(v))})
        if len(values) < 2:
            continue
        tgroup = [("case" if g == "problem" else g) for g in st.group] if axis == "mach_ratio" else st.group
        others = [a for a in st.axes if a not in st.group and a != axis and summary.sizes[a] > 1]
        for metric in ("L1_P", "blip_P"):
            out += [f"## `{metric}` against `{axis}`", "",
                    f"Minimum over the other axes ({', '.join(f'`{a}`' for a in others) or 'none'}) of the completed runs; — : no completed run.", ""]
            body = []
            if len(ok) and tgroup:
                for key, sub in ok.groupby(tgroup, sort=True, dropna=False):
                    key = key if isinstance(key, tuple) else (key,)
                    line = list(key)
                    for v in values:
                        s = sub[[same_value(u, v) for u in sub[axis]]][metric].astype(float)
                        s = s[np.isfinite(s)]
                        line.append(s.min() if len(s) else math.nan)
                    body.append(line)
            out += [_table(tgroup + [f"{axis}={_fmt(v)}" for v in values], body), ""]
    return out


def _conservation(st: _Study) -> list[str]:
    """Median and maximum drifts per scheme and integrator."""
    df, ok = st.df, st.ok
    out = ["## Conservation drift per scheme and integrator", "",
           "`momentum_drift = max_t |J(t)-J(0)| / max_t sum m|v|`, "
           "`energy_drift = max_t |E(t)-E(0)| / max_t sum m(v^2/2+|e|)`; completed runs.", ""]
    body = []
    gkeys = [k for k in ("scheme", "integrator") if k in df.columns]
    if len(ok) and gkeys:
        for key, sub in ok.groupby(gkeys, sort=True):
            key = key if isinstance(key, tuple) else (key,)
            md = sub["momentum_drift"].astype(float)
            ed = sub["energy_drift"].astype(float)
            body.append(list(key) + [len(sub), md.median(), md.max(), ed.median(), ed.max()])
    return out + [_table(gkeys + ["runs", "momentum median", "momentum max", "energy median", "energy max"], body), ""]


def _convergence(st: _Study) -> list[str]:
    """The fitted orders along ``refine`` of every other cell (when the summary has them)."""
    summary = st.summary
    if "order_L1_P" not in summary:
        return []
    out = ["## Convergence orders", "",
           "Order `p` of `L1 ~ N^-p` fitted over `refine` = "
           + ", ".join(str(v) for v in summary["refine"].values.tolist())
           + " (least squares on log L1 against log N; NaN with fewer than two completed levels).", ""]
    others = [a for a in st.axes if a != "refine"]
    shown = [a for a in others if summary.sizes[a] > 1 or a in st.group]
    part = summary[[f"order_L1_{q}" for q in QUANTITIES] + ["L1_P", "n_particles"]]
    stacked = part.stack(cell=others) if others else part.expand_dims(cell=[0])
    body = []
    for i in range(stacked.sizes["cell"]):  # by position: a NaN coordinate cannot be selected by label
        cell = stacked.isel(cell=i)
        vals = [float(cell[f"order_L1_{q}"]) for q in QUANTITIES]
        if all(math.isnan(v) for v in vals):
            continue
        body.append([cell[a].item() for a in shown] + vals
                    + [" ".join(_fmt(v) for v in cell["n_particles"].values.tolist()),
                       " ".join(_fmt(v) for v in cell["L1_P"].values.tolist())])
    return out + [_table(shown + [f"p(L1_{q})" for q in QUANTITIES] + ["N over refine", "L1_P over refine"], body), ""]


def _noted(st: _Study) -> list[str]:
    """Completed runs with a note (an error in scoring them)."""
    ok, axes = st.ok, st.axes
    out: list[str] = []
    noted = ok[ok["note"].astype(str) != ""] if len(ok) else ok
    if len(noted):
        out += ["## Completed runs with unscored errors", "",
                _table(["run_id"] + axes + ["note"], [[r["run_id"]] + [r[a] for a in axes] + [r["note"]] for _, r in noted.iterrows()]), ""]
    return out


def _missing(st: _Study) -> list[str]:
    """The runs not done yet (at most 50 listed)."""
    n = st.count("missing")
    if not n:
        return []
    miss = st.df[st.df["status"] == "missing"]
    out = [f"## Missing runs ({n})", "", "Not run yet (or unreadable): `pipeline sweep` runs them.", ""]
    shown = miss.head(50)
    out += [_table(["run_id"] + st.axes, [[r["run_id"]] + [r[a] for a in st.axes] for _, r in shown.iterrows()])]
    if len(miss) > len(shown):
        out += ["", f"... and {len(miss) - len(shown)} more (see summary.csv)."]
    return out + [""]


def _figures(figures: Sequence[str]) -> list[str]:
    if not figures:
        return []
    stems = sorted({Path(f).stem for f in figures})
    return ["## Figures", ""] + [f"- [{st}](figures/{st}.png) ([PDF](figures/{st}.pdf))" for st in stems] + [""]


def report_markdown(summary: xr.Dataset, rows: Sequence[Mapping[str, Any]], *, name: str = "",
                    description: str = "", version: str = "", figures: Sequence[str] = (),
                    extra_files: int = 0, errors: Sequence[str] = ()) -> str:
    """The study report (Markdown) from the summary and the per-run rows."""
    st = _Study.of(summary, rows)
    out = _header(st, name, description, version, extra_files, errors)
    out += _answer(st, figures) + _mass_flux(st) + _problem_scores(st) + _rings(st) + _failures_short(st)
    for section in (_best_settings, _axis_tables, _conservation, _convergence, _noted, _missing):
        out += section(st)
    return "\n".join(out + _figures(figures))
