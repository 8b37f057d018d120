"""``pipeline run CASE [options]``: one solver run, written as a Run dataset.

Every option is validated before anything runs (unknown case or scheme, negative alpha,
refine 0, an unwritable ``--out``): a bad one is one line on stderr and exit code 2, and no
file is written. Unset flags take the defaults of :class:`pipeline.config.Numerics`.
The dataset is written atomically (:func:`pipeline.io.write_dataset`). A run that blows up is
a result: its dataset is written with ``status = failed``, the reason goes to stderr on one
line, and the exit code is 1.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


from .config import GRADIENT_AVERAGES, INTEGRATORS, LAYOUTS, SCHEMES, ConfigError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", help="case name (test1, test2, test2-price, test3)")
    p.add_argument("--scheme", default=None, help=f"one of {', '.join(SCHEMES)} (default m)")
    p.add_argument("--layout", default=None, help=f"one of {', '.join(LAYOUTS)} (default equal-mass)")
    p.add_argument("--alpha-p", type=float, default=None, help="mass-flux coefficient (default 0.3)")
    p.add_argument("--alpha-e", type=float, default=None, help="conduction coefficient (default 0)")
    p.add_argument("--alpha-v", type=float, default=None, help="viscosity coefficient (default 1)")
    p.add_argument("--beta-v", type=float, default=None, help="viscosity beta (default 2)")
    p.add_argument("--mach-ratio", type=float, default=None,
                   help="Ma of the case's middle material (test1 only; default the case's own)")
    p.add_argument("--refine", type=int, default=None, help="particle-count multiplier >= 1 (default 1)")
    p.add_argument("--integrator", default=None, help=f"one of {', '.join(INTEGRATORS)} (default kdk)")
    p.add_argument("--gradient-average", default=None,
                   help=f"traditional scheme's pair gradient: one of {', '.join(GRADIENT_AVERAGES)} "
                        "(default mean; own is not momentum-conserving, docs/solver.md)")
    p.add_argument("--t-end", type=float, default=None, help="end time (default the case's)")
    p.add_argument("--snapshots", type=int, default=None, help="number of snapshots >= 2 (default 5)")
    p.add_argument("--out", default=None, help="output file (default results/runs/<run_id>.nc)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar (default: when stderr is a terminal and the run is long)")


def main(args: argparse.Namespace) -> int:
    from . import cases
    from .io import check_writable, write_dataset

    config = cases.make_run(
        args.case, scheme=args.scheme, layout=args.layout, alpha_p=args.alpha_p,
        alpha_e=args.alpha_e, alpha_v=args.alpha_v, beta_v=args.beta_v,
        mach_ratio=args.mach_ratio, refine=args.refine, integrator=args.integrator,
        gradient_average=args.gradient_average, t_end=args.t_end, snapshots=args.snapshots)
    out = Path(args.out) if args.out else Path("results", "runs", f"{config.run_id}.nc")
    check_writable(out, create_parents=True)

    from .solver import run_case  # imports numba: only after the input is known good

    ds = run_case(config, progress=args.progress)
    try:
        path = write_dataset(ds, out)
    except OSError as err:  # the probe passed but the write did not (disk full, race)
        raise ConfigError(f"cannot write {str(out)!r}: {err.strerror or err}") from None
    status = ds.attrs["status"]
    print(f"{path}: status {status}, wall time {ds.attrs['wall_time_s']:.2f} s")
    if status != "ok":
        sys.stderr.write(f"pipeline run: run failed: {ds.attrs['failure']}\n")
        return 1
    return 0
