"""``pipeline figures --2d``: every 2D figure and ``results/figures/2d/README.md``, the answer.

:func:`draw_2d` reads the 2D study directories and the matched 1D one (:class:`Inputs`), draws
the figures of :mod:`.twod` it has data for (PNG and PDF), judges the findings with
:mod:`.answer2d` and writes the README from those verdicts (:func:`readme`): nothing in it is
typed by hand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import xarray as xr

from .. import io as pio
from ..aggregate import open_summary
from . import answer2d as A
from . import twod as T
from .common import save


@dataclass(frozen=True)
class Inputs:
    """The study directories the 2D figures read (by default all three from
    ``studies/figures2d.yaml``'s directory; the full studies: ``results/planar2d``, ...). The
    problems are found by their case names (``test*``, ``impact*``, ``noh*``), so one directory
    may hold all three."""

    planar: Path = Path("results/figures2d")
    impact: Path = Path("results/figures2d")
    noh: Path = Path("results/figures2d")
    match1d: Path = Path("results/match1d")
    standard: Path = Path("results/standard2d")


def _summary(d: Path) -> xr.Dataset | None:
    return open_summary(d) if (Path(d) / "summary.nc").is_file() else None


def _cases(index: T.RunIndex, prefix: str) -> list[str]:
    return sorted({r["case"] for r in index.rows if str(r["case"]).startswith(prefix)})


def _by_scheme(index: T.RunIndex, **sel: Any) -> dict[str, xr.Dataset]:
    out = {}
    for s in T.SCHEMES:
        ds = index.open(scheme=s, **sel)
        if ds is not None:
            out[s] = ds
    return out


def _planar_runs(index: T.RunIndex, layout: str) -> dict[str, dict[str, xr.Dataset]]:
    """Planar runs by problem label and scheme at the figures' setting in ``layout``."""
    out: dict[str, dict[str, xr.Dataset]] = {}
    for case in _cases(index, "test"):
        machs = sorted({float(r["mach_ratio"]) for r in index.rows if r["case"] == case
                        and r.get("mach_ratio") is not None and math.isfinite(float(r["mach_ratio"]))})
        for m in machs or [None]:
            label = case if m is None else f"{case} Ma={m:g}"
            sel = dict(T.SETTING, case=case, layout=layout, **({"mach_ratio": m} if m is not None else {}))
            runs = _by_scheme(index, **sel)
            if runs:
                out[label] = runs
    return out


def transverse_ratios(index: T.RunIndex) -> dict[str, float]:
    """``max|vy| / max|vx|`` at the final snapshot of every completed planar run."""
    out = {}
    for r in index.rows:
        if r["status"] != "ok" or not str(r["case"]).startswith("test"):
            continue
        with xr.open_dataset(r["path"], engine="netcdf4") as ds:
            last = ds.isel(time=-1)
            ratio = A.transverse_ratio(last["vx"].values, last["vy"].values)
        mach = r.get("mach_ratio")
        mach = f" Ma={float(mach):g}" if mach is not None and math.isfinite(float(mach)) else ""
        out[f"{r['case']}{mach} {r['scheme']} {r['layout']} alpha_p {r['alpha_p']:g} alpha_e {r['alpha_e']:g}"] = ratio
    return out


def _run_figures(inp: Inputs) -> dict[str, T.Figure2D]:
    figs: dict[str, T.Figure2D] = {}
    planar = T.RunIndex.scan(inp.planar) if Path(inp.planar, "runs").is_dir() else T.RunIndex([])
    for layout in T.LAYOUTS:
        runs = _planar_runs(planar, layout)
        if runs:
            figs[f"planar_particles_{layout}"] = T.planar_particles(runs)
    impact = T.RunIndex.scan(inp.impact) if Path(inp.impact, "runs").is_dir() else T.RunIndex([])
    for case in _cases(impact, "impact")[:1]:
        runs = _by_scheme(impact, case=case, **T.SETTING)
        if runs:
            figs["impact_maps"], figs["impact_axis"] = T.impact_maps(runs), T.impact_axis(runs)
    noh = T.RunIndex.scan(inp.noh) if Path(inp.noh, "runs").is_dir() else T.RunIndex([])
    for case in _cases(noh, "noh")[:1]:
        top = max(int(r["refine"] or 1) for r in noh.rows if r["case"] == case)
        runs = _by_scheme(noh, case=case, alpha_p=A.FLUX, alpha_e=0.0, refine=top)
        if runs:
            figs["noh_density"] = T.noh_density(runs)
    return figs


def _summary_figures(s1, s2, simp, snoh) -> dict[str, T.Figure2D]:
    figs: dict[str, T.Figure2D] = {}
    pairs = A.pairs(s1, s2) if s1 is not None and s2 is not None else []
    by2 = {p2: s2 for _, p2 in pairs}
    if s1 is not None and simp is not None:
        # the impact's 1D counterpart: test3 at the impact's spacing, when the 1D study has it
        p1, pi = _first(s1, "test3-"), _first(simp, "impact")
        if p1 and pi:
            pairs.append((p1, pi))
            by2[pi] = simp
    for metric in ("L1_P", "blip_P"):
        if pairs:
            figs[f"bars_{metric}"] = T.bars(s1, by2, metric, pairs)
    if _first(snoh, "noh"):
        figs["convergence_2d"] = T.convergence_2d(snoh, "L1_rho", _first(snoh, "noh"))
    return figs


def _first(s: xr.Dataset | None, prefix: str) -> str | None:
    """The first problem of ``s`` whose label starts with ``prefix``."""
    if s is None or "problem" not in s.dims:
        return None
    return next((p for p in s["problem"].values.tolist() if p.startswith(prefix)), None)


def draw_2d(inp: Inputs, out: Path | str) -> tuple[dict[str, T.Figure2D], str]:
    """Draw every 2D figure with data into ``out`` and write ``out/README.md``; returns the
    figures and the README's text."""
    out = Path(out)
    opened: dict[Path, xr.Dataset | None] = {}
    for d in (inp.match1d, inp.planar, inp.impact, inp.noh):
        opened.setdefault(Path(d).resolve(), _summary(d))
    s1, s2, simp, snoh = (opened[Path(d).resolve()] for d in (inp.match1d, inp.planar, inp.impact, inp.noh))
    figs = {**_run_figures(inp), **_summary_figures(s1, s2, simp, snoh)}
    for name, f in figs.items():
        save(f.fig, out / name)
    planar = T.RunIndex.scan(inp.planar) if Path(inp.planar, "runs").is_dir() else T.RunIndex([])
    if s2 is not None and "run_id" in s2:  # only the runs of the study (not files left from an older one)
        ids = set(np.asarray(s2["run_id"].values).astype(str).ravel().tolist())
        planar = T.RunIndex([r for r in planar.rows if Path(r["path"]).stem in ids])
    text = readme(s1, s2, simp, snoh, transverse_ratios(planar), figs, inp, _summary(inp.standard))
    pio.write_text(text, out / "README.md")
    return figs, text


# --------------------------------------------------------------------------------------------
# The README
# --------------------------------------------------------------------------------------------

_FIGURE_OF = {"mass-flux": "bars_blip_P", "mach-0.5": "bars_blip_P", "shock-tube": "planar_particles_equal-spacing",
              "momentum": None, "traditional": "bars_L1_P"}


def _yes(h: bool | None) -> str:
    return "n/a (no data)" if h is None else ("holds" if h else "does not hold")


def _table(one: Mapping[str, float], two: Mapping[str, float]) -> list[str]:
    keys = list(dict.fromkeys([*one, *two]))
    rows = ["| number | 1D | 2D |", "|---|---|---|"]
    rows += [f"| {k} | {A.g(one.get(k))} | {A.g(two.get(k))} |" for k in keys]
    return rows


def why(v: A.Verdict, most: int = 3) -> str:
    """Where 1D and 2D differ most: the numbers with the largest ratio between the two sides."""
    diffs = []
    for k, a in v.one.numbers.items():
        b = v.two.numbers.get(k, math.nan)
        if k.startswith("of") or (_both_pos(a, b) and max(a, b) < 1e3 * A.ROUND_OFF):
            continue  # a count's denominator, or two round-off values: not a reason
        if _both_pos(a, b):
            diffs.append((abs(math.log(b / a)), k, a, b))
    diffs.sort(reverse=True)
    if not diffs:
        return ""
    return "Largest 1D-to-2D changes: " + "; ".join(f"{k}: {A.g(a)} -> {A.g(b)}" for _, k, a, b in diffs[:most]) + "."


def _both_pos(a: float, b: float) -> bool:
    return all(isinstance(x, (int, float)) and math.isfinite(x) and x > 0 for x in (a, b))


def _verdict_lines(i: int, v: A.Verdict, figs: Mapping[str, Any]) -> list[str]:
    co = v.carries_over
    head = {True: "**Holds in 2D.**", False: "**Does NOT hold in 2D.**",
            None: "**Not decided** (it does not hold in 1D at this spacing, or data is missing)."}[co]
    lines = [f"### {i}. {v.claim}", "", f"1D: {_yes(v.one.holds)}; 2D: {_yes(v.two.holds)}. {head}", ""]
    lines += _table(v.one.numbers, v.two.numbers) + [""]
    if v.one.holds is not None and v.two.holds is not None and v.one.holds != v.two.holds:
        lines += [why(v), ""]
    fig = _FIGURE_OF.get(v.key)
    if fig and fig in figs:
        lines += [f"Figure: [{fig}]({fig}.png)", ""]
    return lines


def _effects(s1, s2, snoh, trans: Mapping[str, float], figs) -> list[str]:
    lines = ["## New in 2D", ""]
    items = []
    if s1 is not None and s2 is not None:
        items.append(("Lattice noise at interfaces: the 2D blip over the 1D blip at the same setting "
                      f"(alpha_p {A.FLUX:g}; it is a 2D effect when the median ratio exceeds {A.NOISE_FACTOR:g})",
                      A.lattice_noise(s1, s2, A.pairs(s1, s2)), "bars_blip_P"))
    if s2 is not None:
        p2 = [p for _, p in A.pairs(s1, s2)][:2] if s1 is not None else []
        items.append(("Equal-mass lattices of different spacing meeting at the interface: the best "
                      "equal-mass blip against the best equal-spacing blip (test1-2d)",
                      A.equal_mass_lattices(s2, p2), "planar_particles_equal-mass"))
    items.append((f"Transverse instabilities: max abs(vy) / max abs(vx) of the planar runs at their end (above "
                  f"{A.TRANSVERSE:g} counts)", A.transverse(trans), None))
    for title, side, fig in items:
        lines += [f"### {title}", "", f"Effect present: {_yes(side.holds).replace('holds', 'yes').replace('does not hold', 'no')}.", ""]
        lines += ["| number | value |", "|---|---|"] + [f"| {k} | {A.g(x)} |" for k, x in side.numbers.items()] + [""]
        if fig and fig in figs:
            lines += [f"Figure: [{fig}]({fig}.png)", ""]
    return lines + _noh_lines(snoh, figs)


def _noh_lines(snoh, figs) -> list[str]:
    p = _first(snoh, "noh")
    if p is None:
        return []
    lines = ["### Noh's implosion: wall heating and convergence", "",
             "| scheme | L1_rho refine 1 | L1_rho finest | order (spacing) | central density (exact 16) |", "|---|---|---|---|---|"]
    ref = snoh["refine"].values.tolist() if "refine" in snoh.dims else [None]

    def at(r):  # the summary at one refine (a study without a refine axis: all of it)
        return snoh if r is None else snoh.sel(refine=[r])

    for sc in [x for x in T.SCHEMES if x in snoh["scheme"].values]:
        sel = {"scheme": sc, "alpha_p": A.FLUX, **({"layout": "equal-spacing"} if "layout" in snoh.dims else {})}
        ys = [A.cell(at(r), "L1_rho", p, **sel) for r in ref]
        ns = [A.cell(at(r), "n_particles", p, **sel) for r in ref]
        rho_c = A.cell(at(ref[-1]), "noh_central_density", p, **sel)
        lines.append(f"| {sc} | {A.g(ys[0])} | {A.g(ys[-1])} | {A.g(T.order(ns, ys))} | {A.g(rho_c)} |")
    lines += ["", "Figures: [noh_density](noh_density.png), [convergence_2d](convergence_2d.png)", ""]
    return lines


def _resolution(s1, s2, simp, snoh) -> list[str]:
    lines = ["| study | problems | particles (min-max) |", "|---|---|---|"]
    seen = []
    for name, s in (("1D at matched spacing", s1), ("planar 2D", s2), ("impact 2D", simp), ("Noh 2D", snoh)):
        if s is not None and any(s is x for x in seen):
            continue
        seen.append(s)
        if s is None:
            lines.append(f"| {name} | not aggregated | |")
            continue
        n = s["n_particles"].values if "n_particles" in s else np.array([np.nan])
        name = "2D" if name != "1D at matched spacing" and sum(x is s for x in (s2, simp, snoh)) > 1 else name
        lines.append(f"| {name} | {', '.join(s['problem'].values.tolist())} | {A.g(np.nanmin(n))}-{A.g(np.nanmax(n))} |")
    return lines + [""]


def standard_lines(sstd: xr.Dataset | None, where: Path | str) -> list[str]:
    """The section of the 2D standard problems (:func:`answer2d.standard_answer`)."""
    lines = ["## The standard problems: blasts, the vortex, the square", ""]
    if sstd is None:
        return lines + [f"Not available: {where} is not aggregated (`make standard2d`).", ""]
    lines += [f"From {where} (`make standard2d`; its report.md has every setting). 2D-only findings, "
              f"at alpha_e 0; a blast's shock within {A.SHOCK_H:g} h counts.", ""]
    for i, (key, claim, side) in enumerate(A.standard_answer(sstd), 1):
        lines += [f"### S{i}. {claim}", "", f"**{_yes(side.holds).capitalize()}.**", "",
                  "| number | value |", "|---|---|"] + [f"| {k} | {A.g(x)} |" for k, x in side.numbers.items()] + [""]
    return lines


def readme(s1, s2, simp, snoh, trans, figs, inp: Inputs, sstd: xr.Dataset | None = None) -> str:
    """``results/figures/2d/README.md`` from the summaries and the figures drawn."""
    lines = ["# Do the paper's findings hold in 2D?", "",
             f"Generated by `pipeline figures --2d` (do not edit) from {inp.planar}, {inp.impact}, {inp.noh} and the 1D "
             f"runs at matched spacing in {inp.match1d}. Scores: docs/aggregate.md; the 2D windows and metrics: "
             "docs/equations.md. 2D runs use the CFL step, 1D runs the fixed step dt0. Each verdict is computed "
             "(pipeline/figures/answer2d.py); thresholds: blip removed below "
             f"{A.BLIP_REMOVED:g}x, little L1 cost up to {A.LITTLE_COST:g}x, round-off below {A.ROUND_OFF:g}.", ""]
    lines += _resolution(s1, s2, simp, snoh)
    lines += ["## The answer, point by point", ""]
    if s1 is not None and s2 is not None:
        for i, v in enumerate(A.answer(s1, s2), 1):
            lines += _verdict_lines(i, v, figs)
    else:
        lines += ["Not available: the 1D and planar 2D studies are not both aggregated.", ""]
    lines += _effects(s1, s2, snoh, trans, figs)
    lines += standard_lines(sstd, inp.standard)
    lines += ["## Figures", ""] + [f"- [{n}]({n}.png) ([PDF]({n}.pdf))" + (f": {'; '.join(f.notes)}" if f.notes else "")
                                   for n, f in figs.items()] + [""]
    return "\n".join(lines)
