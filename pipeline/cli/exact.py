"""``pipeline exact CASE [--cases FILE] [--mach-ratio R] [--t T] [--points N] [--out FILE] [--events]``.

Writes the Exact dataset (``docs/datasets.md``) of a case at time ``t`` (default: the
case's end time, which depends on ``mach_ratio``) on ``N`` uniform points over the material
domain at ``t`` (default 5601), to ``results/exact/<case>[-Ma<R>]-t<T>.nc`` unless ``--out`` is
given. ``--events`` prints the wave-interaction list as a table instead (up to and including
the first interaction without a closed form). A ``t`` past that interaction is a one-line error
naming it and ``valid_until`` (exit 2); nothing is written. ``--cases FILE`` solves a case of
one's own, defined in a YAML file with a ``cases:`` mapping (a study file works too), with the
same one-line errors as a study's cases.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..cases import make_run, names
from ..config import EXACT_POINTS, ConfigError
from .run import add_cases_flag, user_cases


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help=f"case name ({', '.join(names())}, or a case of --cases FILE)")
    add_cases_flag(parser)
    parser.add_argument("--mach-ratio", type=float, default=None, dest="mach_ratio",
                        help="Ma of the case's mach_material (test1's middle layer; default: the case's own)")
    parser.add_argument("--t", type=float, default=None,
                        help="time of the solution (default: the case's t_end for this mach ratio)")
    parser.add_argument("--points", type=int, default=EXACT_POINTS,
                        help=f"grid points over the material domain (default {EXACT_POINTS})")
    parser.add_argument("--out", default=None, help="output NetCDF (default results/exact/<case>[-Ma<R>]-t<T>.nc)")
    parser.add_argument("--events", action="store_true", help="print the wave-interaction events as a table, write nothing")


def default_out(case: str, mach_ratio: float | None, t: float) -> Path:
    ma = "" if mach_ratio is None else f"-Ma{mach_ratio:g}"
    return Path("results", "exact", f"{case}{ma}-t{t:g}.nc")


def _fmt_state(st) -> str:
    if st is None:
        return "vacuum"
    if isinstance(st, str):
        return f"inside the {st}"
    return f"{st['material']} rho={st['rho']:.5g} v={st['v']:.5g} P={st['P']:.5g}"


def format_events(evs: list[dict], valid_until: float, t_end: float) -> str:
    """The events as a fixed-width text table."""
    lines = [f"{'#':>3}  {'time':>11}  {'x':>11}  {'kind':<9}  description / resulting waves"]
    for n, ev in enumerate(evs):
        lines.append(f"{n:>3}  {ev['time']:>11.6g}  {ev['x']:>11.6g}  {ev['kind']:<9}  {ev['description']}")
        if ev.get("result"):
            waves = "; ".join(
                f"{w['family']}-facing {w['kind']} "
                + (f"speed {w['speed']:.6g}" if w["kind"] == "shock" else
                   f"head {w['speed'][0]:.6g} tail {w['speed'][1]:.6g}")
                for w in ev["result"]
            )
            star = f"P* = {ev['P_star']:.6g}, v* = {ev['v_star']:.6g}: " if "P_star" in ev else ""
            lines.append(f"{'':>3}  {'':>11}  {'':>11}  {'':<9}  -> {star}{waves}")
        elif ev["kind"] in ("crossing", "enter_fan", "exit_fan", "unsolved"):
            lines.append(f"{'':>3}  {'':>11}  {'':>11}  {'':<9}  left {_fmt_state(ev.get('left'))} | right {_fmt_state(ev.get('right'))}")
    vu = "inf (no interaction without a closed form)" if math.isinf(valid_until) else f"{valid_until:.9g}"
    lines.append(f"valid_until = {vu}; t_end = {t_end:g}")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    from .. import exact, registry
    from ..io import check_writable, write_dataset

    run = make_run(args.case, user_cases(args.cases), mach_ratio=args.mach_ratio)
    case = run.case
    t = run.t_end if args.t is None else args.t
    if not (math.isfinite(t) and t >= 0.0):
        raise ConfigError(f"--t: got {args.t!r}; allowed: a finite time >= 0")
    if args.points < 2:
        raise ConfigError(f"--points: got {args.points!r}; allowed: an integer >= 2")
    try:
        vu, why = registry.exact_limit(case)
    except ConfigError:
        raise
    except Exception as err:  # the exact solver failed on a user's case: one line, nothing written
        raise ConfigError(f"the exact solution of case {case.name!r} failed ({type(err).__name__}: "
                          f"{' '.join(str(err).split())[:200]})") from None
    if args.events:
        print(format_events(registry.events(case), vu, run.t_end))
        return 0
    if t > vu * (1.0 + 1e-12):
        raise exact.ExactError(f"t = {t:g} is beyond valid_until = {vu:.9g} of case {case.name!r}"
                               + (f": {why}" if why else ""))
    out = Path(args.out) if args.out is not None else default_out(case.name, args.mach_ratio, t)
    check_writable(out)
    sol = registry.exact_solution(case, t)
    ds = sol.to_dataset(args.points)
    try:
        write_dataset(ds, out)
    except OSError as err:
        raise ConfigError(f"cannot write {str(out)!r}: {err.strerror or err}") from None
    xl, xr = sol.domain
    print(f"{out}: exact {case.name} at t = {t:g}, {args.points} points on [{xl:.6g}, {xr:.6g}], "
          f"{len(sol.waves)} waves, valid until {vu:.6g}")
    return 0
