"""``pipeline show RUN.nc [--time T] [--out FILE.png]``: one run as a figure.

Draws the run's profiles at the snapshot nearest ``T`` (default the last) against the exact
solution of its case at that time (none, with a note, where there is none), with its
conservation drifts and its time-step series (:func:`pipeline.figures.run.run_figure`; a 2D run:
pressure and density maps and the profile its metrics use). A failed run shows its last
snapshot and its failure reason in the title. The figure is written atomically to ``--out``
(default ``RUN.png`` beside the run file; ``.png``, ``.pdf`` or ``.svg``).

A missing file, a file that is not a Run dataset (or a failed run with no snapshot), or a
``--time`` outside ``[0, t_end]`` is one line on stderr and exit code 2; nothing is written.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import xarray as xr

from .. import registry
from ..config import ConfigError

#: the attributes every Run dataset has (docs/datasets.md); its variables are its solver's
#: (``run_variables`` of pipeline.registry)
RUN_ATTRS = ("run_id", "config", "status", "t_end")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", metavar="RUN.nc", help="a Run dataset (pipeline run --out, or DIR/runs/<run_id>.nc of a sweep)")
    parser.add_argument("--time", type=float, default=None, metavar="T",
                        help="draw the snapshot nearest T (default: the last); T in [0, t_end]")
    parser.add_argument("--out", default=None, metavar="FILE.png",
                        help="output figure (.png, .pdf or .svg; default RUN.png beside the run file)")


def read_run(path: Path) -> xr.Dataset:
    """The Run dataset at ``path``, loaded; a one-line :class:`ConfigError` when it is missing,
    unreadable, not a Run dataset, or a failed run without any snapshot."""
    if not path.exists():
        raise ConfigError(f"{path}: no such file")
    if not path.is_file():
        raise ConfigError(f"{path}: not a file; allowed: a Run dataset (.nc)")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except Exception as err:  # not NetCDF, truncated, ...: the reader's own reason, on one line
        why = " ".join(str(err).split())[:120] or type(err).__name__
        raise ConfigError(f"{path}: not a readable NetCDF file ({why}); allowed: a Run dataset") from None
    missing = [a for a in RUN_ATTRS if a not in ds.attrs]
    if missing:
        raise ConfigError(f"{path}: not a Run dataset (no attribute {', '.join(missing)}); "
                          "allowed: a file written by pipeline run or pipeline sweep")
    if "time" not in ds.dims or ds.sizes["time"] == 0:
        why = f" (failed: {ds.attrs.get('failure', '')})" if ds.attrs.get("status") == "failed" else ""
        raise ConfigError(f"{path}: the run has no snapshot to draw{why}")
    try:
        needed = registry.solver_for(int(ds.attrs.get("dimension", 1))).run_variables
    except (ConfigError, TypeError, ValueError):
        raise ConfigError(f"{path}: not a Run dataset (dimension {ds.attrs.get('dimension')!r}); "
                          "allowed: a file written by pipeline run or pipeline sweep") from None
    absent = [v for v in needed if v not in ds.variables]
    if absent:
        raise ConfigError(f"{path}: not a Run dataset (no variable {', '.join(absent)}); "
                          "allowed: a file written by pipeline run or pipeline sweep")
    return ds


def check_time(time: float | None, t_end: float) -> float | None:
    """``--time`` inside ``[0, t_end]`` (to 1e-12 relative), or None."""
    if time is None:
        return None
    if not (math.isfinite(time) and 0.0 <= time <= t_end * (1.0 + 1e-12)):
        raise ConfigError(f"--time: got {time!r}; allowed: a time in [0, {t_end:g}] (the run's t_end)")
    return time


def main(args: argparse.Namespace) -> int:
    from .. import io as pio

    path = Path(args.run)
    ds = read_run(path)
    time = check_time(args.time, float(ds.attrs["t_end"]))
    out = Path(args.out) if args.out else path.with_suffix(".png")
    from ..figures.run import FORMATS, run_figure, save_run_figure

    if out.suffix.lstrip(".").lower() not in FORMATS:
        raise ConfigError(f"--out: got {str(out)!r}; allowed: a file ending in {', '.join('.' + f for f in FORMATS)}")
    pio.check_writable(out)
    drawn = run_figure(ds, time)
    try:
        save_run_figure(drawn, out)
    except OSError as err:
        raise ConfigError(f"cannot write {str(out)!r}: {err.strerror or err}") from None
    print(f"{out}: {drawn.title.splitlines()[0]}; t = {drawn.t:.6g}, status {ds.attrs['status']}")
    for note in drawn.notes:
        print(f"note: {note}")
    return 0
