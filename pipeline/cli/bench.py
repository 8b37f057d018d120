"""``pipeline bench [--only solver,exact,sweep,solver2d,strength] [--repeats N]``: the speed
benchmarks (``strength``: :func:`pipeline.benchmarks.strength.bench_strength`, the cost of the
strength terms per particle-step).

Runs :func:`pipeline.benchmarks.solver.bench_solver`, :func:`pipeline.benchmarks.exact.bench_exact`
and :func:`pipeline.benchmarks.sweep.bench_sweep` (those that take ``repeats`` get it). Timings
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
    "strength": ("pipeline.benchmarks.strength", "bench_strength"),
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", default=",".join(BENCHES),
                   help=f"comma-separated subset of {', '.join(BENCHES)} (default all)")
    p.add_argument("--repeats", type=int, default=5, help="repeats per measurement, median reported (default 5)")


def main(args: argparse.Namespace) -> int:
    names = [s.strip() for s in str(args.only).split(",") if s.strip()]
    if not names:
        raise ConfigError(f"--only: got {args.only!r}; allowed: a comma-separated subset of {', '.join(BENCHES)}")
    for name in names:
        if name not in BENCHES:
            raise ConfigError(f"--only: got {name!r}; allowed: {', '.join(BENCHES)}")
    repeats = as_int(args.repeats, "--repeats", minimum=1)
    for name in names:
        module_name, func_name = BENCHES[name]
        func = getattr(importlib.import_module(module_name), func_name)
        if "repeats" in inspect.signature(func).parameters:
            func(repeats=repeats)
        else:
            func()
    return 0
