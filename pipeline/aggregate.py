"""A study's runs -> per-run scores (cached) -> summary.nc, summary.csv, report.md, figures.

``aggregate(DIR)`` reads every Run dataset of a study directory (``DIR/runs/<run_id>.nc``),
scores it against the exact solution with :mod:`pipeline.metrics` (in parallel on a Dask
cluster when a client is given), caches each run's scores in ``DIR/metrics/<run_id>.json``
(keyed on the run file's size and modification time, so re-aggregating after a few new runs
rescores only those), and writes, atomically through :mod:`pipeline.io`:

- ``DIR/summary.nc``: the Summary dataset (``docs/datasets.md``) over the study's axes
  (``pipeline.study.Study.axes``: ``case`` first, then every swept axis). A cell the study did
  not run is a missing value (NaN; status ``missing``), never a zero.
- ``DIR/summary.csv``: one row per run of the study (missing ones too, with their status).
- ``DIR/report.md`` (:mod:`pipeline.report`): best settings, tables against the dissipation
  axes, conservation drift per scheme and integrator, convergence orders, every failure with
  its reason.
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
from . import metrics, registry
from .config import WORKERS, ConfigError, RunConfig
from .provenance import version
from .report import report_markdown
from .study import case_view, problem_label, same_value  # noqa: F401  (case_view: re-exported)
from .variables import MIXED, Variable, annotate, axis_variable, summary_unit_system

#: float variables of the summary, in order
FLOAT_VARS = metrics.SCORES + ("wall_time_s", "n_particles")


def extra_float_vars() -> tuple[str, ...]:
    """Scores only some solvers give (each solver's ``scores`` in :mod:`pipeline.registry`
    beyond the 1D :data:`pipeline.metrics.SCORES`, in registry order): in the summary and CSV
    after :data:`FLOAT_VARS` when any record of the study has them."""
    out: list[str] = []
    for dim in sorted(registry.SOLVERS):
        for k in registry.load(registry.SOLVERS[dim].scores):
            if k not in metrics.SCORES and k not in out:
                out.append(k)
    return tuple(out)


#: string variables of the summary
STRING_VARS = ("status", "run_id", "failure", "note")
#: fewer stale runs than this are scored in-process: starting a cluster would cost more
SERIAL_BELOW = 8


# --------------------------------------------------------------------------------------------
# Scoring one run, with a cache
# --------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def scoring_code_hash() -> str:
    """Hash of the source of everything a score depends on besides the run file: the metrics,
    the exact solutions and the EOS they call. Any edit there invalidates the cached scores, so
    nobody has to remember to bump ``METRICS_VERSION``."""
    root = Path(__file__).resolve().parent
    files = [root / "metrics.py", root / "oned" / "metrics.py", root / "oned" / "reference.py",
             root / "sph" / "eos.py", *sorted((root / "exact").glob("*.py")),
             root / "twod" / "metrics.py", root / "twod" / "exact.py", root / "twod" / "sedov.py",
             root / "twod" / "vortex.py"]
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

    This is the task a Dask worker executes: the file opened lazily (the metrics read what
    they need: the final snapshot and the conservation series), one (per-process cached) exact
    solve, and sampling at the particle positions. The metrics are those of the solver of the
    run's ``dimension`` attribute (default 1; :mod:`pipeline.registry`).
    """
    path = Path(path)
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            solver = registry.solver_for(int(ds.attrs.get("dimension", 1)))
            rec = registry.load(solver.metrics)(ds)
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
    for k in metrics.SCORES + extra_float_vars() + ("wall_time_s", "t"):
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


def collect(directory: str | os.PathLike, client: Any = None, *, workers: int = WORKERS,
            scheduler: str | None = None, connect: bool = False) -> Collected:
    """Score every run file of ``directory`` (cached ones are read back, not recomputed).

    ``client``: a ``distributed.Client`` to score on. With ``connect=True`` and no client, a
    cluster is obtained with :func:`pipeline.cluster.connect` (``scheduler`` / ``workers``), but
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
        from .cluster import connect as _connect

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
            from .cluster import disconnect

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
# Problems: a case and its Mach ratio
# --------------------------------------------------------------------------------------------

#: the study axes a summary's ``problem`` dimension replaces
PROBLEM_AXES = ("case", "mach_ratio")


def problem_axes(axes: Mapping[str, Sequence[Any]], expected: Sequence["Expected"]
                 ) -> tuple[dict[str, list[Any]], list["Expected"], list[tuple[str, float]]]:
    """The study's axes with ``case`` and ``mach_ratio`` replaced by one ``problem`` axis (first),
    the runs with their ``problem`` coordinate, and the ``(case, mach_ratio)`` of each problem:
    the problems the runs have, in the order of the study's cases and Mach ratios."""
    mach = list(axes.get("mach_ratio", [math.nan]))
    pairs = []
    for case in axes["case"]:
        for m in mach:
            if any(e.coords["case"] == case and same_value(e.coords.get("mach_ratio", math.nan), m)
                   for e in expected):
                pairs.append((case, float(m)))
    out = {"problem": [problem_label(c, m) for c, m in pairs]}
    out.update({k: list(v) for k, v in axes.items() if k not in PROBLEM_AXES})
    runs = []
    for e in expected:
        coords = {"problem": problem_label(e.coords["case"], e.coords.get("mach_ratio", math.nan))}
        coords.update({k: v for k, v in e.coords.items() if k not in PROBLEM_AXES})
        runs.append(Expected(e.run_id, coords, e.config))
    return out, runs, pairs


def open_summary(path: str | os.PathLike) -> xr.Dataset:
    """``DIR/summary.nc`` (or ``DIR``) read into memory."""
    path = Path(path)
    with xr.open_dataset(path / "summary.nc" if path.is_dir() else path, engine="netcdf4") as ds:
        return ds.load()


# --------------------------------------------------------------------------------------------
# The summary dataset
# --------------------------------------------------------------------------------------------


def _position(values: Sequence[Any], v: Any, axis: str) -> int:
    for i, u in enumerate(values):
        if same_value(u, v):
            return i
    raise ValueError(f"axis {axis!r}: value {v!r} is not among the study's values {list(values)!r}")


@dataclass
class Expected:
    """One run the study asks for: its id and its coordinates on every axis."""

    run_id: str
    coords: dict[str, Any]
    config: RunConfig | None = None


def float_vars(records: Sequence[Mapping[str, Any]]) -> tuple[str, ...]:
    """:data:`FLOAT_VARS` and the :func:`extra_float_vars` some record has."""
    return FLOAT_VARS + tuple(k for k in extra_float_vars() if any(k in r for r in records))


@dataclass
class _Cells:
    """The values of the summary's cells, filled from the runs and their records."""

    names: list[str]
    shape: tuple[int, ...]
    data: dict[str, np.ndarray]
    strings: dict[str, np.ndarray]
    collisions: list[str]

    @classmethod
    def fill(cls, records: Iterable[Mapping[str, Any]], axes: Mapping[str, Sequence[Any]],
             expected: Sequence[Expected]) -> "_Cells":
        names = list(axes)
        shape = tuple(len(axes[a]) for a in names)
        records = list(records)
        by_id = {str(r["run_id"]): r for r in records}
        cells = cls(names, shape, {k: np.full(shape, np.nan) for k in float_vars(records)},
                    {k: np.full(shape, "", dtype=object) for k in STRING_VARS}, [])
        cells.strings["status"][...] = "missing"
        taken: dict[tuple[int, ...], str] = {}
        for exp in expected:
            idx = tuple(_position(axes[a], exp.coords[a], a) for a in names)
            if idx in taken:
                cells.collisions.append(f"{exp.run_id} and {taken[idx]} share cell "
                                        f"{dict(zip(names, [axes[a][i] for a, i in zip(names, idx)]))}")
                continue
            taken[idx] = exp.run_id
            cells.strings["run_id"][idx] = exp.run_id
            rec = by_id.get(exp.run_id)
            if rec is not None:
                cells.put(idx, rec)
        return cells

    def put(self, idx: tuple[int, ...], rec: Mapping[str, Any]) -> None:
        self.strings["status"][idx] = rec.get("status", "missing")
        self.strings["failure"][idx] = rec.get("failure", "") or ""
        self.strings["note"][idx] = rec.get("note", "") or ""
        for k in self.data:
            v = rec.get(k)
            self.data[k][idx] = math.nan if v is None else float(v)


def _unit_system(ds: xr.Dataset, expected: Sequence[Expected]) -> str:
    """The summary's unit system (pipeline.variables); a ``unit_system`` coordinate on
    ``problem`` when its cases use different ones."""
    by_case = {e.config.case.name: e.config.case.units for e in expected if e.config is not None}
    system = summary_unit_system(by_case.values()) if by_case else "dimensionless"
    if system == MIXED and "problem" in ds.dims:
        ds.coords["unit_system"] = ("problem", np.array([by_case.get(c, "") for c in ds["case"].values], dtype=object))
    return system


def build_summary(records: Iterable[Mapping[str, Any]], axes: Mapping[str, Sequence[Any]],
                  expected: Sequence[Expected], attrs: Mapping[str, Any] | None = None) -> xr.Dataset:
    """The Summary dataset over ``axes`` from per-run ``records`` and the study's runs.

    The study's ``case`` and ``mach_ratio`` axes become one ``problem`` dimension
    (:func:`problem_axes`), with ``case`` and (when swept) ``mach_ratio`` as its coordinates:
    a case without a Mach ratio is its own problem, never a NaN row of a product. Every run of ``expected`` gets its cell; its record (matched by ``run_id``) fills the cell,
    a run without a record is ``missing``. Cells no run maps to are missing too. Records of runs
    the study does not ask for are ignored. Two runs mapping to one cell is an error in the
    study's axes (a varied option that is not an axis): the first is kept and the clash listed in
    the ``collisions`` attribute. Units: those of the cases' unit system (pipeline.variables).
    """
    paxes, pexpected, pairs = problem_axes(axes, expected)
    cells = _Cells.fill(records, paxes, pexpected)
    names, strings = cells.names, cells.strings
    ds = xr.Dataset(coords={a: _coord_array(paxes[a]) for a in names})
    ds.coords["case"] = ("problem", np.array([c for c, _ in pairs], dtype=object))
    if "mach_ratio" in axes:
        ds.coords["mach_ratio"] = ("problem", np.array([m for _, m in pairs], dtype=float))
    for k in cells.data:
        ds[k] = (names, cells.data[k])
    for k in STRING_VARS:
        ds[k] = (names, strings[k])
    if "refine" in names and len(axes["refine"]) >= 2:
        for q in metrics.QUANTITIES:
            ds[f"order_L1_{q}"] = _orders(ds[f"L1_{q}"], ds["n_particles"])
    n_status = {s: int(np.sum(strings["status"] == s)) for s in ("ok", "failed", "missing")}
    ds.attrs.update({
        "title": "Summary dataset: per-run scores against the exact solution over the study's axes",
        "n_runs": len(expected), "n_ok": n_status["ok"], "n_failed": n_status["failed"],
        "n_missing_runs": len(expected) - n_status["ok"] - n_status["failed"],
        "n_cells": int(np.prod(cells.shape)) if cells.shape else 1,
        "metrics_version": metrics.METRICS_VERSION, "pipeline_version": __version__,
        "version": version(), "collisions": "\n".join(cells.collisions),
    })
    if attrs:
        ds.attrs.update({k: v for k, v in attrs.items() if v is not None})
    system = _unit_system(ds, expected)
    extra = [axis_variable(a) for a in names if a != "problem"] + [axis_variable(a) for a in PROBLEM_AXES]
    return annotate(ds, system, extra=extra + [Variable("problem", "1", "study axis problem")])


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
    records = list(records)
    by_id = {str(r["run_id"]): r for r in records}
    floats = float_vars(records)
    rows = []
    for exp in expected:
        rec = by_id.get(exp.run_id, {})
        row: dict[str, Any] = {"run_id": exp.run_id, "status": rec.get("status", "missing"),
                               "problem": problem_label(exp.coords["case"], exp.coords.get("mach_ratio", math.nan))}
        row.update({a: exp.coords[a] for a in axes})
        if exp.config is not None:
            for k in CSV_OPTIONS:
                if k not in row:
                    row[k] = exp.config.t_end if k == "t_end" else getattr(exp.config.numerics, k)
        for k in floats:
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


# --------------------------------------------------------------------------------------------
# The whole step
# --------------------------------------------------------------------------------------------


@dataclass
class Result:
    summary: xr.Dataset
    rows: list[dict[str, Any]]
    collected: Collected
    paths: dict[str, Path]


def aggregate(directory: str | os.PathLike, client: Any = None, *, workers: int = WORKERS,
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
    study_version = (directory / "VERSION").read_text().strip() if (directory / "VERSION").is_file() else ""
    summary = build_summary(col.records, axes, expected,
                            attrs={"study": study.name, "description": study.description or "", "study_version": study_version})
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
                           version=study_version, figures=drawn, extra_files=extra, errors=col.errors)
    pio.write_text(text + "\n", paths["report.md"])
    if log is not None:
        log(f"aggregate {directory}: {len(expected)} runs ({summary.attrs['n_ok']} ok, {summary.attrs['n_failed']} failed, "
            f"{summary.attrs['n_missing_runs']} missing); scored {col.n_scored}, cached {col.n_cached}")
    return Result(summary=summary, rows=rows, collected=col, paths=paths)
