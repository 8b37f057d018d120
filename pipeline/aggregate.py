"""A study's runs -> per-run scores (cached) -> summary.nc, summary.csv, report.md, figures.

``aggregate(DIR)`` reads every Run dataset of a study directory (``DIR/runs/<run_id>.nc``),
scores it against the exact solution with :mod:`pipeline.metrics` (in parallel on a Dask
cluster when a client is given), caches each run's scores in ``DIR/metrics/<run_id>.json``
(keyed on the run file's size and modification time, so re-aggregating after a few new runs
rescores only those), and writes, atomically through :mod:`pipeline.io`:

- ``DIR/summary.nc``: the Summary dataset (``../shared/spec/datasets.md``) over the study's axes
  (``pipeline.study.Study.axes``: ``case`` first, then every swept axis). A cell the study did
  not run is a missing value (NaN; status ``missing``), never a zero.
- ``DIR/summary.csv``: one row per run of the study (missing ones too, with their status).
- ``DIR/report.md``: best settings, tables against the dissipation axes, conservation drift per
  scheme and integrator, convergence orders, every failure with its reason.
- ``DIR/figures/``: :func:`pipeline.figures.draw_study_figures`.

Aggregate scalars, not particle arrays (style habit 8): layouts and refinements change the
particle count, per-run scores indexed by the swept axes stay rectangular.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io as _io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import xarray as xr

from . import __version__
from . import io as pio
from . import metrics
from .config import ConfigError, RunConfig

#: float variables of the summary, in order
FLOAT_VARS = metrics.SCORES + ("wall_time_s", "n_particles")
#: string variables of the summary
STRING_VARS = ("status", "run_id", "failure", "note")
#: fewer stale runs than this are scored in-process: starting a cluster would cost more
SERIAL_BELOW = 8
#: axes the report tabulates the scores against (when the study sweeps them)
TABLE_AXES = ("alpha_p", "alpha_e", "mach_ratio")

_EXTRA_META = {
    "n_particles": ("1", "number of particles of the run"),
    "failure": ("1", "why and when a failed run failed (empty otherwise)"),
    "note": ("1", "why a score is missing for a completed run (e.g. no exact solution), or empty"),
    **{f"order_L1_{q}": ("1", f"convergence order p of L1_{q} ~ N^-p: minus the least-squares slope of log L1_{q} on log n_particles over refine")
       for q in metrics.QUANTITIES},
}


# --------------------------------------------------------------------------------------------
# Scoring one run, with a cache
# --------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def scoring_code_hash() -> str:
    """Hash of the source of everything a score depends on besides the run file: the metrics,
    the exact solutions and the EOS they call. Any edit there invalidates the cached scores, so
    nobody has to remember to bump ``METRICS_VERSION``."""
    root = Path(__file__).resolve().parent
    files = [root / "metrics.py", root / "sph" / "eos.py", *sorted((root / "exact").glob("*.py"))]
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.name.encode())
        digest.update(f.read_bytes())
    return digest.hexdigest()[:16]


def cache_key(path: str | os.PathLike) -> dict[str, Any]:
    """What a cached score depends on: the run file's size and mtime, and the scoring code."""
    st = os.stat(path)
    return {"size": st.st_size, "mtime_ns": st.st_mtime_ns,
            "metrics_version": metrics.METRICS_VERSION, "version": __version__,
            "code": scoring_code_hash()}


def score_run(path: str | os.PathLike) -> dict[str, Any]:
    """Scores of one run file (never raises: an unreadable file gives status ``missing``).

    This is the task a Dask worker executes: one file read, one (per-process cached) exact
    solve, and sampling at the particle positions.
    """
    path = Path(path)
    try:
        ds = metrics.load_for_metrics(path)
        rec = metrics.run_metrics(ds)
    except Exception as err:  # a damaged file or an unexpected error: reported, not fatal
        rec = {"run_id": path.stem, "status": "missing", "failure": "", "config": None,
               "note": f"could not score {path.name}: {type(err).__name__}: {err}",
               **metrics.nan_scores()}
        rec["_error"] = True
    return rec


def _to_json(rec: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in rec.items()}


def _from_json(rec: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(rec)
    for k in metrics.SCORES + ("wall_time_s", "t"):
        if k in out and out[k] is None:
            out[k] = math.nan
    return out


def read_cached(metrics_dir: Path, path: Path) -> dict[str, Any] | None:
    """The cached record of run file ``path`` if its key still matches, else ``None``."""
    cpath = metrics_dir / f"{path.stem}.json"
    try:
        data = json.loads(cpath.read_text())
    except (OSError, ValueError):
        return None
    if data.get("key") != cache_key(path):
        return None
    return _from_json(data["record"])


def write_cached(metrics_dir: Path, path: Path, key: Mapping[str, Any], rec: Mapping[str, Any]) -> None:
    pio.write_text(json.dumps({"key": dict(key), "record": _to_json(rec)}, indent=1, sort_keys=True) + "\n",
                   metrics_dir / f"{path.stem}.json")


@dataclass
class Collected:
    records: list[dict[str, Any]]
    n_cached: int = 0
    n_scored: int = 0
    errors: list[str] = field(default_factory=list)


def collect(directory: str | os.PathLike, client: Any = None, *, workers: int = 2,
            scheduler: str | None = None, connect: bool = False) -> Collected:
    """Score every run file of ``directory`` (cached ones are read back, not recomputed).

    ``client``: a ``distributed.Client`` to score on. With ``connect=True`` and no client, a
    cluster is obtained with :func:`pipeline.study.connect` (``scheduler`` / ``workers``), but
    only when at least :data:`SERIAL_BELOW` runs need scoring (or a scheduler is named);
    otherwise scoring runs in this process.
    """
    directory = Path(directory)
    metrics_dir = directory / "metrics"
    files = list(pio.iter_runs(directory))
    records: dict[Path, dict[str, Any]] = {}
    stale: list[tuple[Path, dict[str, Any]]] = []
    for f in files:
        try:
            key = cache_key(f)
        except FileNotFoundError:  # removed meanwhile
            continue
        rec = read_cached(metrics_dir, f)
        if rec is None:
            stale.append((f, key))
        else:
            records[f] = rec
    out = Collected(records=[], n_cached=len(records), n_scored=len(stale))

    own = None
    if stale and client is None and connect and (scheduler is not None or len(stale) >= SERIAL_BELOW):
        from .study import connect as _connect

        own = _connect(scheduler=scheduler, workers=workers, warmup=False)  # (client, cluster); no solver here
        client = own[0]
    try:
        if stale and client is not None:
            futures = client.map(score_run, [str(f) for f, _ in stale], pure=False)
            results = client.gather(futures)
        else:
            results = [score_run(f) for f, _ in stale]
    finally:
        if own is not None:
            from .study import disconnect

            disconnect(*own)
    for (f, key), rec in zip(stale, results):
        if rec.pop("_error", False):
            out.errors.append(rec["note"])
        else:
            write_cached(metrics_dir, f, key, rec)
        records[f] = rec
    out.records = [records[f] for f in files if f in records]
    return out


# --------------------------------------------------------------------------------------------
# The summary dataset
# --------------------------------------------------------------------------------------------


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    fa, fb = float(a), float(b)
    if math.isnan(fa) or math.isnan(fb):
        return math.isnan(fa) and math.isnan(fb)
    return math.isclose(fa, fb, rel_tol=1e-12, abs_tol=1e-15)


def _position(values: Sequence[Any], v: Any, axis: str) -> int:
    for i, u in enumerate(values):
        if _same(u, v):
            return i
    raise ValueError(f"axis {axis!r}: value {v!r} is not among the study's values {list(values)!r}")


@dataclass
class Expected:
    """One run the study asks for: its id and its coordinates on every axis."""

    run_id: str
    coords: dict[str, Any]
    config: RunConfig | None = None


def build_summary(records: Iterable[Mapping[str, Any]], axes: Mapping[str, Sequence[Any]],
                  expected: Sequence[Expected], attrs: Mapping[str, Any] | None = None) -> xr.Dataset:
    """The Summary dataset over ``axes`` from per-run ``records`` and the study's runs.

    Every run of ``expected`` gets its cell; its record (matched by ``run_id``) fills the cell,
    a run without a record is ``missing``. Cells no run maps to are missing too. Records of runs
    the study does not ask for are ignored. Two runs mapping to one cell is an error in the
    study's axes (a varied option that is not an axis): the first is kept and the clash listed in
    the ``collisions`` attribute.
    """
    names = list(axes)
    shape = tuple(len(axes[a]) for a in names)
    by_id = {str(r["run_id"]): r for r in records}
    data = {k: np.full(shape, np.nan) for k in FLOAT_VARS}
    strings = {k: np.full(shape, "", dtype=object) for k in STRING_VARS}
    strings["status"][...] = "missing"
    taken: dict[tuple[int, ...], str] = {}
    collisions: list[str] = []
    for exp in expected:
        idx = tuple(_position(axes[a], exp.coords[a], a) for a in names)
        if idx in taken:
            collisions.append(f"{exp.run_id} and {taken[idx]} share cell {dict(zip(names, [axes[a][i] for a, i in zip(names, idx)]))}")
            continue
        taken[idx] = exp.run_id
        strings["run_id"][idx] = exp.run_id
        rec = by_id.get(exp.run_id)
        if rec is None:
            continue
        strings["status"][idx] = rec.get("status", "missing")
        strings["failure"][idx] = rec.get("failure", "") or ""
        strings["note"][idx] = rec.get("note", "") or ""
        for k in FLOAT_VARS:
            v = rec.get(k)
            data[k][idx] = math.nan if v is None else float(v)

    coords = {a: _coord_array(axes[a]) for a in names}
    ds = xr.Dataset(coords=coords)
    for k in FLOAT_VARS:
        ds[k] = (names, data[k])
    for k in STRING_VARS:
        ds[k] = (names, strings[k])
    for k in metrics.LONG_NAMES:
        ds[k].attrs.update(units=metrics.UNITS[k], long_name=metrics.LONG_NAMES[k])
    for a in names:
        ds[a].attrs.update(units="1", long_name=f"study axis {a}")
    if "refine" in names and len(axes["refine"]) >= 2:
        for q in metrics.QUANTITIES:
            ds[f"order_L1_{q}"] = _orders(ds[f"L1_{q}"], ds["n_particles"])
    for k, (units, long_name) in _EXTRA_META.items():
        if k in ds:
            ds[k].attrs.update(units=units, long_name=long_name)
    n_status = {s: int(np.sum(strings["status"] == s)) for s in ("ok", "failed", "missing")}
    ds.attrs.update({
        "title": "Summary dataset: per-run scores against the exact solution over the study's axes",
        "n_runs": len(expected), "n_ok": n_status["ok"], "n_failed": n_status["failed"],
        "n_missing_runs": len(expected) - n_status["ok"] - n_status["failed"],
        "n_cells": int(np.prod(shape)) if shape else 1,
        "metrics_version": metrics.METRICS_VERSION, "pipeline_version": __version__,
        "collisions": "\n".join(collisions),
    })
    if attrs:
        ds.attrs.update({k: v for k, v in attrs.items() if v is not None})
    return pio.annotate(ds)


def _coord_array(values: Sequence[Any]) -> np.ndarray:
    if all(isinstance(v, str) for v in values):
        return np.array(list(values), dtype=object)
    if all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in values):
        return np.array(list(values), dtype=np.int64)
    return np.array([float(v) for v in values], dtype=float)


def _orders(l1: xr.DataArray, n: xr.DataArray) -> xr.DataArray:
    """Convergence order along ``refine`` of every other cell (:func:`metrics.convergence_order`)."""
    return xr.apply_ufunc(metrics.convergence_order, n, l1, input_core_dims=[["refine"], ["refine"]],
                          vectorize=True, output_dtypes=[float])


# --------------------------------------------------------------------------------------------
# Table of runs (CSV) and report
# --------------------------------------------------------------------------------------------

#: numerics options written to the CSV beside the axes (the report groups drift by integrator)
CSV_OPTIONS = ("integrator", "t_end", "dt0")


def run_table(records: Iterable[Mapping[str, Any]], axes: Mapping[str, Sequence[Any]],
              expected: Sequence[Expected]) -> list[dict[str, Any]]:
    """One row per run of the study, in the study's order (missing runs included)."""
    by_id = {str(r["run_id"]): r for r in records}
    rows = []
    for exp in expected:
        rec = by_id.get(exp.run_id, {})
        row: dict[str, Any] = {"run_id": exp.run_id, "status": rec.get("status", "missing")}
        row.update({a: exp.coords[a] for a in axes})
        if exp.config is not None:
            for k in CSV_OPTIONS:
                if k not in row:
                    row[k] = exp.config.t_end if k == "t_end" else getattr(exp.config.numerics, k)
        for k in FLOAT_VARS:
            v = rec.get(k)
            row[k] = math.nan if v is None else float(v)
        row["failure"] = rec.get("failure", "") or ""
        row["note"] = rec.get("note", "") or ""
        rows.append(row)
    return rows


def to_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    if not rows:
        return ""
    buf = _io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else (repr(v) if isinstance(v, float) else v))
                    for k, v in r.items()})
    return buf.getvalue()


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


def report_markdown(summary: xr.Dataset, rows: Sequence[Mapping[str, Any]], *, name: str = "",
                    description: str = "", version: str = "", figures: Sequence[str] = (),
                    extra_files: int = 0, errors: Sequence[str] = ()) -> str:
    """The study report (Markdown) from the summary and the per-run rows."""
    import pandas as pd

    df = pd.DataFrame(list(rows))
    axes = [str(a) for a in summary.dims]
    # the problem (case, its mach_ratio) and the resolution (refine) are not settings to choose:
    # the best settings are looked for within each of them, never across them
    group = [a for a in ("case", "mach_ratio", "refine", "scheme", "layout")
             if a in axes and (a in ("case", "scheme", "layout") or summary.sizes[a] > 1)]
    varying = [a for a in axes if a not in group and summary.sizes[a] > 1]
    ok = df[df["status"] == "ok"] if len(df) else df
    out: list[str] = [f"# Study report: {name}", ""]
    if description:
        out += [description.strip(), ""]
    n = {s: int((df["status"] == s).sum()) if len(df) else 0 for s in ("ok", "failed", "missing")}
    out += [f"Runs: {len(df)} in the study; {n['ok']} ok, {n['failed']} failed, {n['missing']} missing (not run yet).",
            "Axes: " + ", ".join(f"`{a}` ({summary.sizes[a]})" for a in axes) + ".",
            f"Scores at each run's final time against the exact solution (docs/aggregate.md); "
            f"pipeline {__version__}" + (f", study written by {version.strip()}" if version else "") + ".", ""]
    if extra_files:
        out += [f"{extra_files} run file(s) in runs/ are not part of this study and were not scored into the summary.", ""]
    if errors:
        out += ["**Run files that could not be scored:**", ""] + [f"- {e}" for e in errors] + [""]
    if summary.attrs.get("collisions"):
        out += ["**Runs sharing a summary cell** (an option varies that is not an axis; the first is kept):", ""]
        out += [f"- {c}" for c in str(summary.attrs["collisions"]).splitlines()] + [""]

    # --- best settings ---------------------------------------------------------------------
    out += ["## Best settings per case, scheme and layout", "",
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
    out += [_table(group + ["best by L1_P", "L1_P", "blip_P there", "best by blip_P", "blip_P", "L1_P there"], body), ""]

    # --- tables against the dissipation axes ------------------------------------------------
    for axis in TABLE_AXES:
        if axis not in axes or summary.sizes[axis] < 2:
            continue
        values = [v for v in summary[axis].values.tolist()]
        tgroup = [g for g in group if g != axis]
        others = [a for a in axes if a not in tgroup and a != axis and summary.sizes[a] > 1]
        for metric in ("L1_P", "blip_P"):
            out += [f"## `{metric}` against `{axis}`", "",
                    f"Minimum over the other axes ({', '.join(f'`{a}`' for a in others) or 'none'}) of the completed runs; — : no completed run.", ""]
            body = []
            if len(ok) and tgroup:
                for key, sub in ok.groupby(tgroup, sort=True, dropna=False):
                    key = key if isinstance(key, tuple) else (key,)
                    line = list(key)
                    for v in values:
                        s = sub[[_same(u, v) for u in sub[axis]]][metric].astype(float)
                        s = s[np.isfinite(s)]
                        line.append(s.min() if len(s) else math.nan)
                    body.append(line)
            out += [_table(tgroup + [f"{axis}={_fmt(v) if not _isnan(v) else 'none'}" for v in values], body), ""]

    # --- conservation -----------------------------------------------------------------------
    out += ["## Conservation drift per scheme and integrator", "",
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
    out += [_table(gkeys + ["runs", "momentum median", "momentum max", "energy median", "energy max"], body), ""]

    # --- convergence -------------------------------------------------------------------------
    if "order_L1_P" in summary:
        out += ["## Convergence orders", "",
                "Order `p` of `L1 ~ N^-p` fitted over `refine` = "
                + ", ".join(str(v) for v in summary["refine"].values.tolist())
                + " (least squares on log L1 against log N; NaN with fewer than two completed levels).", ""]
        others = [a for a in axes if a != "refine"]
        shown = [a for a in others if summary.sizes[a] > 1 or a in group]
        part = summary[[f"order_L1_{q}" for q in metrics.QUANTITIES] + ["L1_P", "n_particles"]]
        stacked = part.stack(cell=others) if others else part.expand_dims(cell=[0])
        body = []
        for i in range(stacked.sizes["cell"]):  # by position: a NaN coordinate cannot be selected by label
            cell = stacked.isel(cell=i)
            vals = [float(cell[f"order_L1_{q}"]) for q in metrics.QUANTITIES]
            if all(math.isnan(v) for v in vals):
                continue
            body.append([cell[a].item() for a in shown] + vals
                        + [" ".join(_fmt(v) for v in cell["n_particles"].values.tolist()),
                           " ".join(_fmt(v) for v in cell["L1_P"].values.tolist())])
        out += [_table(shown + [f"p(L1_{q})" for q in metrics.QUANTITIES] + ["N over refine", "L1_P over refine"], body), ""]

    # --- failures -----------------------------------------------------------------------------
    failed = df[df["status"] == "failed"] if len(df) else df
    out += ["## Failures", ""]
    if len(failed) == 0:
        out += ["No run failed.", ""]
    else:
        out += [_table(["run_id"] + axes + ["reason"],
                       [[r["run_id"]] + [r[a] for a in axes] + [r["failure"] or "(no reason recorded)"] for _, r in failed.iterrows()]), ""]
    noted = ok[ok["note"].astype(str) != ""] if len(ok) else ok
    if len(noted):
        out += ["## Completed runs with unscored errors", "",
                _table(["run_id"] + axes + ["note"], [[r["run_id"]] + [r[a] for a in axes] + [r["note"]] for _, r in noted.iterrows()]), ""]
    if n["missing"]:
        miss = df[df["status"] == "missing"]
        out += [f"## Missing runs ({n['missing']})", "", "Not run yet (or unreadable): `pipeline sweep` runs them.", ""]
        shown = miss.head(50)
        out += [_table(["run_id"] + axes, [[r["run_id"]] + [r[a] for a in axes] for _, r in shown.iterrows()])]
        if len(miss) > len(shown):
            out += ["", f"... and {len(miss) - len(shown)} more (see summary.csv)."]
        out += [""]
    if figures:
        stems = sorted({Path(f).stem for f in figures})
        out += ["## Figures", ""] + [f"- [{st}](figures/{st}.png) ([PDF](figures/{st}.pdf))" for st in stems] + [""]
    return "\n".join(out)


# --------------------------------------------------------------------------------------------
# The whole step
# --------------------------------------------------------------------------------------------


@dataclass
class Result:
    summary: xr.Dataset
    rows: list[dict[str, Any]]
    collected: Collected
    paths: dict[str, Path]


def aggregate(directory: str | os.PathLike, client: Any = None, *, workers: int = 2,
              scheduler: str | None = None, connect: bool = False, figures: bool = True,
              log=None) -> Result:
    """Score a study directory and write summary.nc, summary.csv, report.md and figures/."""
    from .study import load_study

    directory = Path(directory)
    spath = directory / "study.yaml"
    if not directory.is_dir():
        raise ConfigError(f"{str(directory)!r}: no such study directory (pipeline sweep writes it)")
    if not spath.is_file():
        raise ConfigError(f"{str(directory)!r}: not a study directory, it has no study.yaml (pipeline sweep writes it)")
    for target in ("summary.nc", "summary.csv", "report.md"):
        pio.check_writable(directory / target)
    study = load_study(spath)
    axes = {k: list(v) for k, v in study.axes.items()}
    expected = [Expected(r.run_id, dict(r.coords), r.config) for r in study.runs()]
    col = collect(directory, client, workers=workers, scheduler=scheduler, connect=connect)
    ids = {e.run_id for e in expected}
    extra = sum(1 for r in col.records if str(r["run_id"]) not in ids)
    version = (directory / "VERSION").read_text().strip() if (directory / "VERSION").is_file() else ""
    summary = build_summary(col.records, axes, expected,
                            attrs={"study": study.name, "description": study.description or "", "study_version": version})
    rows = run_table(col.records, axes, expected)
    paths = {"summary.nc": directory / "summary.nc", "summary.csv": directory / "summary.csv",
             "report.md": directory / "report.md"}
    pio.write_dataset(summary, paths["summary.nc"])
    pio.write_text(to_csv(rows), paths["summary.csv"])
    drawn: list[str] = []
    if figures:
        from .figures import draw_study_figures

        for p in draw_study_figures(summary, directory / "figures", rows=rows):
            drawn.append(p.name)
            paths[f"figures/{p.name}"] = p
    text = report_markdown(summary, rows, name=study.name, description=study.description or "",
                           version=version, figures=drawn, extra_files=extra, errors=col.errors)
    pio.write_text(text + "\n", paths["report.md"])
    if log is not None:
        log(f"aggregate {directory}: {len(expected)} runs ({summary.attrs['n_ok']} ok, {summary.attrs['n_failed']} failed, "
            f"{summary.attrs['n_missing_runs']} missing); scored {col.n_scored}, cached {col.n_cached}")
    return Result(summary=summary, rows=rows, collected=col, paths=paths)
