"""``pipeline bench [--only solver,exact,sweep,solver2d,strength,passes] [--repeats N] [--large] [--problems ...]``
(``strength``: :func:`pipeline.benchmarks.strength.bench_strength`, the cost of the strength terms
per particle-step; ``passes``: :func:`pipeline.benchmarks.passes2d.bench_passes2d`, each pass of
the 2D solver's step timed alone, about a minute, so only when asked for: ``--only passes``, not
in the default set :data:`DEFAULT`).

Runs :func:`pipeline.benchmarks.solver.bench_solver`, :func:`pipeline.benchmarks.exact.bench_exact`,
:func:`pipeline.benchmarks.sweep.bench_sweep` and :func:`pipeline.benchmarks.solver2d.bench_solver2d`
(those that take ``repeats`` get it; ``--large`` adds the 1e6-particle lattice to the 2D
problems, ``--problems`` selects among them; ``passes`` has default problems of its own and
takes ``--problems`` but not ``--large``). Timings are noisy on a shared machine.

``pipeline bench --ab REV [--workloads 1d-m,2d-m] [--repeats N]``: instead, the working tree
against the git revision ``REV``, side by side in alternation
(:mod:`pipeline.benchmarks.ab`): the ratio of CPU times, 1D and 2D.
"""

from __future__ import annotations

import argparse
import importlib
import inspect

from ..config import ConfigError, as_int

BENCHES = {
    "solver": ("pipeline.benchmarks.solver", "bench_solver"),
    "exact": ("pipeline.benchmarks.exact", "bench_exact"),
    "sweep": ("pipeline.benchmarks.sweep", "bench_sweep"),
    "solver2d": ("pipeline.benchmarks.solver2d", "bench_solver2d"),
    "strength": ("pipeline.benchmarks.strength", "bench_strength"),
    "passes": ("pipeline.benchmarks.passes2d", "bench_passes2d"),
}
#: what runs without ``--only``: all but ``passes`` (about a minute more; ``--only passes``)
DEFAULT = tuple(b for b in BENCHES if b != "passes")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", default=",".join(DEFAULT),
                   help=f"comma-separated subset of {', '.join(BENCHES)} (default all but passes: "
                        "each 2D pass timed alone, about a minute more)")
    p.add_argument("--repeats", type=int, default=None,
                   help="repeats per measurement, median reported (default 5; 15 with --ab)")
    p.add_argument("--ab", metavar="REV", default=None,
                   help="A/B mode: time the working tree against git revision REV, alternating")
    p.add_argument("--workloads", default=None,
                   help="with --ab: comma-separated subset of the A/B workloads (default all)")
    p.add_argument("--large", action="store_true", help="solver2d: add the 1e6-particle lattice (slow)")
    p.add_argument("--problems", default=None,
                   help="solver2d, passes: comma-separated subset of the 2D problems (default all; "
                        "passes: lattice-1e5, noh-2d, blast-2d)")


def _problems(args: argparse.Namespace):
    """The 2D problems of ``--problems`` / ``--large``."""
    from ..benchmarks.solver2d import LARGE, PROBLEMS
    if args.problems is None:
        return PROBLEMS + (LARGE if args.large else ())
    names = tuple(s.strip() for s in str(args.problems).split(",") if s.strip())
    allowed = PROBLEMS + LARGE
    for name in names or ("",):
        if name not in allowed:
            raise ConfigError(f"--problems: got {name!r}; allowed: {', '.join(allowed)}")
    return names


def main(args: argparse.Namespace) -> int:
    if args.ab is not None:
        from ..benchmarks import ab

        names = tuple(s.strip() for s in (args.workloads or ",".join(ab.ALL_WORKLOADS)).split(",") if s.strip())
        repeats = as_int(args.repeats if args.repeats is not None else 15, "--repeats", minimum=1)
        ab.bench_ab(str(args.ab), repeats=repeats, names=names)
        return 0
    if args.workloads is not None:
        raise ConfigError("--workloads: only with --ab REV")
    names = [s.strip() for s in str(args.only).split(",") if s.strip()]
    if not names:
        raise ConfigError(f"--only: got {args.only!r}; allowed: a comma-separated subset of {', '.join(BENCHES)}")
    for name in names:
        if name not in BENCHES:
            raise ConfigError(f"--only: got {name!r}; allowed: {', '.join(BENCHES)}")
    repeats = as_int(args.repeats if args.repeats is not None else 5, "--repeats", minimum=1)
    problems = _problems(args)
    for name in names:
        module_name, func_name = BENCHES[name]
        func = getattr(importlib.import_module(module_name), func_name)
        params = inspect.signature(func).parameters
        kwargs = {"repeats": repeats} if "repeats" in params else {}
        # a bench without ``large`` (passes) keeps its default problems unless --problems names some
        if "problems" in params and (args.problems is not None or "large" in params):
            kwargs["problems"] = problems
        func(**kwargs)
    return 0
