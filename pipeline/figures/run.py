"""The figure of one run (``pipeline show``): a snapshot against its exact solution, with the
conservation and time-step series.

:func:`run_figure` takes a Run dataset (``docs/datasets.md``) and returns a :class:`RunFigure`:
the ``Figure`` and the matplotlib artists it drew, by name, so that what is drawn can be read
back (and tested) against the dataset.

- 1D (``dimension`` 1 or absent): ``rho``, ``v``, ``P``, ``e`` of every particle against ``x``
  at the snapshot nearest the time asked for (default the last), each with the exact solution
  of the run's case at that snapshot's time (:func:`pipeline.registry.exact_solution`) as a
  line; none, with a note, where the case has no exact solution at that time.
- 2D (``dimension`` 2): maps of ``P`` and ``rho`` (particles coloured by value) and the profile
  the metrics use against the exact solution: ``P`` against ``x`` for a planar case (every
  particle) and for the impact's axis (the particles of the band ``|y| <= band``), ``rho``
  against the distance ``r`` from the disc's centre for Noh; the oscillating plate's tip
  displacement against time with thin-plate theory and its period.
- Both: the conservation series as signed relative drifts ``(X(t) - X(0)) / max_t scale``
  (:func:`pipeline.metrics.drift_series`: momentum, its components and the angular momentum in
  2D, energy), and the time-step series where the run has one (a CFL-stepped run; a fixed-step
  run has none, and says its step).

A failed run shows its snapshot like any other and its failure reason in the title.
Artist names: ``rho``, ``v``, ``P``, ``e`` (particles) and ``<q>_exact`` (lines) in 1D;
``map_P``, ``map_rho``, ``profile``, ``profile_exact`` in 2D; ``drift_<series>`` and ``dt``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import io as pio
from .. import metrics, registry
from ..config import ConfigError, RunConfig
from .common import LABEL

QUANTITIES = ("rho", "v", "P", "e")
#: the extra profiles of a run with strength (docs/datasets.md)
STRENGTH_PANELS = ("sxx", "eps_p")
#: conservation series and the scale of each drift (docs/datasets.md), drawn where present
DRIFTS = (
    ("momentum", "abs_momentum", "momentum"),
    ("momentum_x", "abs_momentum", "momentum x"),
    ("momentum_y", "abs_momentum", "momentum y"),
    ("angular_momentum", "abs_angular_momentum", "angular momentum"),
    ("total_energy", "abs_energy", "energy"),
)
#: names a time-step series may have (the 2D solver: ``dt_step`` on ``step``)
DT_SERIES = ("dt_step", "dt")
#: points of the exact solution's line
EXACT_POINTS = 2001
#: formats ``pipeline show --out`` can write (by the file's suffix)
FORMATS = ("png", "pdf", "svg")
_PARTICLES = dict(marker="o", ms=2.2, ls="none", mfc="none", mew=0.6, color="C0")


@dataclass
class RunFigure:
    """A drawn run: the figure, the snapshot drawn, the artists by name, and the notes (what
    could not be drawn, and why)."""

    fig: Figure
    t: float
    index: int
    title: str
    artists: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def snapshot_index(times: np.ndarray, time: float | None) -> int:
    """Index of the snapshot nearest ``time`` (the first of two equally near; the last
    snapshot when ``time`` is None)."""
    times = np.asarray(times, dtype=float)
    if time is None:
        return int(times.size - 1)
    return int(np.argmin(np.abs(times - float(time))))


def exact_profile(config: RunConfig, t: float, n: int = EXACT_POINTS) -> tuple[xr.Dataset | None, Any, str]:
    """``(Exact dataset, solution, note)`` of the run's case at ``t`` through the registry;
    ``(None, None, why)`` where the case has no exact solution at ``t``."""
    from ..registry import exact_solution

    try:
        sol = exact_solution(config.case, t)
        vu = float(sol.valid_until)
        if t > vu * (1.0 + 1e-12):
            return None, None, f"no exact solution drawn: t = {t:g} is past its valid_until = {vu:.6g}"
        return sol.to_dataset(n), sol, ""
    except ConfigError as err:  # ExactError: an interaction without a closed form, vacuum, ...
        return None, None, f"no exact solution drawn at t = {t:g}: {err}"
    except Exception as err:  # the exact solver failed on a user case: still draw the run
        return None, None, f"no exact solution drawn at t = {t:g} ({type(err).__name__}: {' '.join(str(err).split())[:160]})"


def _label(ds: xr.Dataset, name: str, symbol: str | None = None) -> str:
    text = symbol or LABEL.get(name, name)
    units = ds[name].attrs.get("units", "1") if name in ds.variables else "1"
    return text if units in ("1", "") else f"{text} [{units}]"


def _title(ds: xr.Dataset, config: RunConfig, t: float, index: int) -> str:
    a, num = ds.attrs, config.numerics
    parts = [f"{config.case.name}: scheme {num.scheme}, {num.layout}, alpha_p {num.alpha_p:g}, "
             f"alpha_e {num.alpha_e:g}, refine {num.refine}",
             f"t = {t:.6g} (snapshot {index + 1} of {ds.sizes['time']}), {a.get('n_particles', ds.sizes.get('particle', 0))} "
             f"particles, run {a.get('run_id', config.run_id)}"]
    if a.get("status") != "ok":
        parts.append(f"FAILED: {a.get('failure', '') or 'no reason recorded'}")
    return "\n".join(parts)


def _draw_drifts(ax, ds: xr.Dataset, out: dict[str, Any], held: bool = False) -> None:
    """The signed relative drift of every conservation series the run has; with ``held``
    particles (a clamp: an external force) the momentum series are not conserved quantities
    and are left out, the energy still is (docs/equations.md, held particles)."""
    if "diag_time" not in ds.coords:
        ax.text(0.5, 0.5, "no conservation series", ha="center", va="center", transform=ax.transAxes)
        return
    t = np.asarray(ds["diag_time"], dtype=float)
    for name, scale, label in DRIFTS:
        if held and "momentum" in name:
            continue
        if name in ds and scale in ds:
            d = metrics.drift_series(ds[name].values, ds[scale].values)
            out[f"drift_{name}"], = ax.plot(t, d, lw=1.0, label=label)
    ax.axhline(0.0, color="0.7", lw=0.6, zorder=0)
    ax.set_xlabel(_label(ds, "diag_time", "t"))
    ax.set_ylabel(r"$(X(t) - X(0)) / \max_t$ scale")
    ax.set_title("conservation (relative drift)" + ("; momentum not conserved: held particles" if held else ""),
                 fontsize=9)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    ax.legend(fontsize=7)


def dt_series(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray] | None:
    """``(t, dt)``: the run's time-step series against the time each step starts (its own
    coordinate where it lies on ``diag_time``); None for a run without one (a fixed step)."""
    for name in DT_SERIES:
        if name in ds.data_vars and ds[name].ndim == 1:
            dt = np.asarray(ds[name], dtype=float)
            dim = ds[name].dims[0]
            if dim == "diag_time":
                return np.asarray(ds["diag_time"], dtype=float), dt
            return np.cumsum(dt) - dt, dt
    return None


def _draw_dt(ax, ds: xr.Dataset, out: dict[str, Any]) -> None:
    series = dt_series(ds)
    if series is None:
        dt = ds.attrs.get("dt")
        text = f"fixed step dt = {dt:g}\n(no dt series)" if isinstance(dt, (int, float, np.floating)) else "no dt series"
        ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)
        ax.set_xticks([])
        ax.set_yticks([])
    else:
        out["dt"], = ax.plot(series[0], series[1], lw=0.9, color="C3")
        ax.set_xlabel(_label(ds, "time", "t"))
        ax.set_ylabel("dt")
        ax.set_yscale("log")
    ax.set_title("time step", fontsize=9)


def draw_1d(fig: Figure, snap: xr.Dataset, ds: xr.Dataset, config: RunConfig, exact: xr.Dataset | None,
            out: dict[str, Any]) -> list:
    """The 1D ``run_figure`` entry of the registry: the four profiles (particles and exact
    line) on the top two rows of a 3 x 2 grid; a run with strength adds ``sxx`` and ``eps_p``
    (a 4 x 2 grid)."""
    quantities = QUANTITIES + (STRENGTH_PANELS if "sxx" in snap.variables else ())
    axs = fig.subplots(len(quantities) // 2 + 1, 2).ravel()
    x = np.asarray(snap["x"], dtype=float)
    if exact is not None:  # the exact line over the particles' extent (not a free end's fan into vacuum)
        finite = x[np.isfinite(x)]
        pad = 0.03 * (finite.max() - finite.min()) if finite.size else 0.0
        xe = np.asarray(exact["x"], dtype=float)
        keep = (xe >= finite.min() - pad) & (xe <= finite.max() + pad) if finite.size else np.ones(xe.size, bool)
    for ax, q in zip(axs[:len(quantities)], quantities):
        out[q], = ax.plot(x, np.asarray(snap[q], dtype=float), label="SPH", **_PARTICLES)
        if exact is not None and q in exact.variables:
            out[f"{q}_exact"], = ax.plot(xe[keep], np.asarray(exact[q], dtype=float)[keep],
                                         "k-", lw=0.9, label="exact", zorder=3)
        ax.set_xlabel(_label(ds, "x"))
        ax.set_ylabel(_label(ds, q))
    axs[0].legend(fontsize=7)
    return list(axs[len(quantities):])


def _profile_2d(snap: xr.Dataset, config: RunConfig) -> tuple[np.ndarray, np.ndarray, str, str]:
    """``(coordinate, values, coordinate name, quantity)`` of the particles the 2D metrics use."""
    case = config.case
    window = getattr(case, "window", None)
    kind = getattr(window, "kind", "planar")
    x = np.asarray(snap["x"], dtype=float)
    y = np.asarray(snap["y"], dtype=float)
    if kind == "noh":
        disc = case.regions[0]
        return np.hypot(x - disc.cx, y - disc.cy), np.asarray(snap["rho"], dtype=float), "r", "rho"
    if kind in ("sedov", "gresho", "square"):
        return _profile_standard(snap, config, x, y)
    P = np.asarray(snap["P"], dtype=float)
    if kind == "axis":
        band = np.abs(y) <= window.band
        return x[band], P[band], "x", "P"
    return x, P, "x", "P"


def _profile_standard(snap: xr.Dataset, config: RunConfig, x: np.ndarray, y: np.ndarray):
    """Sedov: density against radius; Gresho: azimuthal velocity against radius; the square:
    density against ``x`` within its band of the centre line (the exact dataset's line)."""
    from ..registry import exact_solution

    sol = exact_solution(config.case, float(snap["time"]))
    kind = config.case.window.kind
    if kind == "square":
        dx, dy = sol.offsets(x, y)
        near = np.abs(dy) <= config.case.window.band
        return x[near], np.asarray(snap["rho"], dtype=float)[near], "x", "rho"
    dx, dy = x - sol.centre[0], y - sol.centre[1]
    r = np.hypot(dx, dy)
    if kind == "sedov":
        return r, np.asarray(snap["rho"], dtype=float), "r", "rho"
    vx, vy = np.asarray(snap["vx"], dtype=float), np.asarray(snap["vy"], dtype=float)
    vphi = np.where(r > 0.0, (dx * vy - dy * vx) / np.where(r > 0.0, r, 1.0), 0.0)
    return r, vphi, "r", "vphi"


#: the extra maps of a 2D run with strength (docs/datasets.md)
STRENGTH_MAPS_2D = ("von_mises", "eps_p")
_MAP_TITLE = {"P": "pressure", "rho": "density", "von_mises": "von Mises stress",
              "eps_p": "equivalent plastic strain"}


def _map(fig: Figure, ax, snap: xr.Dataset, ds: xr.Dataset, q: str, out: dict[str, Any]) -> None:
    """A scatter map of the particles coloured by ``q``."""
    x = np.asarray(snap["x"], dtype=float)
    y = np.asarray(snap["y"], dtype=float)
    size = max(0.5, min(8.0, 4000.0 / max(x.size, 1)))
    out[f"map_{q}"] = sc = ax.scatter(x, y, c=np.asarray(snap[q], dtype=float), s=size, cmap="viridis",
                                      linewidths=0)
    fig.colorbar(sc, ax=ax, label=_label(ds, q))
    ax.set_title(_MAP_TITLE[q], fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(_label(ds, "x"))
    ax.set_ylabel(_label(ds, "y"))


def draw_2d(fig: Figure, snap: xr.Dataset, ds: xr.Dataset, config: RunConfig, exact: xr.Dataset | None,
            out: dict[str, Any]) -> list:
    """The 2D ``run_figure`` entry of the registry: P and rho maps and the metrics' profile on
    the top row of a 2 x 3 grid; a run with strength adds a row of von Mises stress and
    plastic strain maps (3 x 3)."""
    strength = "von_mises" in snap.variables
    axs = fig.subplots(3 if strength else 2, 3)
    for ax, q in zip(axs[0, :2], ("P", "rho")):
        _map(fig, ax, snap, ds, q, out)
    if strength:
        for ax, q in zip(axs[1, :2], STRENGTH_MAPS_2D):
            _map(fig, ax, snap, ds, q, out)
        axs[1, 2].set_axis_off()
    ax = axs[0, 2]
    if getattr(getattr(config.case, "window", None), "kind", None) == "plate":
        _draw_plate(ax, ds, config, out)
        axs[-1, 2].set_axis_off()
        return [axs[-1, 0], axs[-1, 1]]
    coord, values, cname, q = _profile_2d(snap, config)
    out["profile"], = ax.plot(coord, values, label="SPH", **_PARTICLES)
    if exact is not None and cname in exact.coords and q in exact:
        out["profile_exact"], = ax.plot(np.asarray(exact[cname], dtype=float), np.asarray(exact[q], dtype=float),
                                        "k-", lw=0.9, label="exact", zorder=3)
    window = getattr(config.case, "window", None)
    if getattr(window, "kind", None) in ("noh", "gresho"):
        ax.axvline(window.r_max, color="0.6", ls="--", lw=0.8, label="metrics window")
    ax.set_xlabel(_label(ds, "x", cname) if cname == "r" else _label(ds, "x"))
    ax.set_ylabel(_label(ds, q))
    ax.set_title("on the axis band" if getattr(window, "kind", None) == "axis" else "profile of the metrics", fontsize=9)
    ax.legend(fontsize=7)
    axs[-1, 2].set_axis_off()
    return [axs[-1, 0], axs[-1, 1]]


def _draw_plate(ax, ds: xr.Dataset, config: RunConfig, out: dict[str, Any]) -> None:
    """The oscillating plate: the tip's displacement against time (every snapshot), thin-plate
    theory's ``A sin(omega t)`` and its period marked (dotted lines at ``T/2`` multiples)."""
    from ..registry import exact_solution

    t_end = float(ds["time"].values[-1])
    sol = exact_solution(config.case, t_end)
    _, t, d = sol.series(ds)
    out["profile"], = ax.plot(t, d, label="SPH tip", **_PARTICLES)
    te = np.linspace(0.0, t_end, 801)
    out["profile_exact"], = ax.plot(te, sol.displacement(te), "k-", lw=0.9, label="thin-plate theory")
    k = 1
    while 0.5 * k * sol.period <= t_end:
        ax.axvline(0.5 * k * sol.period, color="0.6", ls=":", lw=0.8)
        k += 1
    ax.set_xlabel(_label(ds, "time", "t"))
    ax.set_ylabel("tip displacement y" + ("" if ds["y"].attrs.get("units", "1") in ("1", "") else
                                          f" [{ds['y'].attrs['units']}]"))
    ax.set_title(f"plate tip; theory T = {sol.period:.4g} (dotted: T/2)", fontsize=9)
    ax.legend(fontsize=7)


def run_figure(ds: xr.Dataset, time: float | None = None) -> RunFigure:
    """The figure of the Run dataset ``ds`` at the snapshot nearest ``time`` (default the last)."""
    config = RunConfig.from_json(ds.attrs["config"])
    index = snapshot_index(ds["time"].values, time)
    snap = ds.isel(time=index)
    t = float(snap["time"])
    exact, _, note = exact_profile(config, t)
    solver = registry.solver_for(config.case.dimension)  # the per-particle panels are the solver's
    fig = Figure(figsize=solver.figure_size, layout="constrained")
    out: dict[str, Any] = {}
    rest = registry.load(solver.run_figure)(fig, snap, ds, config, exact, out)
    _draw_drifts(rest[0], ds, out, held=getattr(config.case, "has_held", False))
    _draw_dt(rest[1], ds, out)
    title = _title(ds, config, t, index)
    notes = [note] if note else []
    fig.suptitle(title + ("\n" + notes[0] if notes else ""), fontsize=9,
                 color="C3" if ds.attrs.get("status") != "ok" else "k")
    return RunFigure(fig=fig, t=t, index=index, title=title, artists=out, notes=notes)


def save_run_figure(drawn: RunFigure, path: Path | str) -> Path:
    """Write the figure atomically (pipeline.io) in the format of ``path``'s suffix."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ConfigError(f"--out: got {str(path)!r}; allowed: a file ending in {', '.join('.' + f for f in FORMATS)}")
    with pio.atomic_target(path) as tmp:
        drawn.fig.savefig(tmp, format=fmt, dpi=150, metadata={"CreationDate": None} if fmt == "pdf" else {})
    return path
