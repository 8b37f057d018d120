"""``pipeline bench [--only solver,exact,sweep,solver2d] [--repeats N] [--large] [--ab REV]``.

Runs :func:`pipeline.benchmarks.solver.bench_solver`, :func:`pipeline.benchmarks.exact.bench_exact`,
:func:`pipeline.benchmarks.sweep.bench_sweep` and :func:`pipeline.benchmarks.solver2d.bench_solver2d`
(those that take ``repeats`` get it; ``--large`` adds the 1e6-particle lattice to the 2D
benchmark). ``--ab REV``: instead, the 2D problems timed alternately against the git revision
``REV`` in one process (:func:`pipeline.benchmarks.ab.bench_ab`), medians and ratios. Timings
are noisy on a shared machine.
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
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", default=",".join(BENCHES),
                   help=f"comma-separated subset of {', '.join(BENCHES)} (default all)")
    p.add_argument("--repeats", type=int, default=5, help="repeats per measurement, median reported (default 5)")
    p.add_argument("--large", action="store_true", help="solver2d: add the 1e6-particle lattice (slow)")
    p.add_argument("--ab", metavar="REV", default=None,
                   help="time the 2D problems against git revision REV, alternately in one process")
    p.add_argument("--problems", default=None,
                   help="solver2d / --ab: comma-separated subset of the 2D problems")


def _problems(args: argparse.Namespace):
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
    names = [s.strip() for s in str(args.only).split(",") if s.strip()]
    if not names:
        raise ConfigError(f"--only: got {args.only!r}; allowed: a comma-separated subset of {', '.join(BENCHES)}")
    for name in names:
        if name not in BENCHES:
            raise ConfigError(f"--only: got {name!r}; allowed: {', '.join(BENCHES)}")
    repeats = as_int(args.repeats, "--repeats", minimum=1)
    problems = _problems(args)
    if args.ab is not None:
        from ..benchmarks.ab import bench_ab, resolve
        resolve(args.ab)
        bench_ab(args.ab, repeats=repeats, problems=problems)
        return 0
    for name in names:
        module_name, func_name = BENCHES[name]
        func = getattr(importlib.import_module(module_name), func_name)
        params = inspect.signature(func).parameters
        kwargs = {"repeats": repeats} if "repeats" in params else {}
        if "problems" in params:
            kwargs["problems"] = problems
        func(**kwargs)
    return 0
