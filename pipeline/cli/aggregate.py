"""``pipeline aggregate DIR [DIR ...] [--workers N] [--scheduler ADDRESS] [--no-figures]``.

Scores every run of the study directory ``DIR`` against the exact solution and writes
``DIR/summary.nc``, ``DIR/summary.csv``, ``DIR/report.md`` and ``DIR/figures/``
(:mod:`pipeline.aggregate`). Scores are cached in ``DIR/metrics/``: re-aggregating after new
runs rescores only those. Runs are scored on a Dask cluster (:func:`pipeline.cluster.connect`)
when there are at least a few to score; ``--workers 0`` scores in this process. A sweep scores
its runs as it writes them (:func:`pipeline.sweep.prescore`), so after a complete sweep every
score is cached and no cluster starts. Several directories are aggregated one after the other
by one process.
"""

from __future__ import annotations

import sys

from ..config import WORKERS


def add_arguments(parser) -> None:
    parser.add_argument("directory", metavar="DIR", nargs="+",
                        help="study directory written by `pipeline sweep` (results/<study name>); several: each in turn")
    parser.add_argument("--workers", type=int, default=WORKERS, metavar="N",
                        help=f"local Dask workers to score on (default {WORKERS}; 0: score in this process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of a running Dask scheduler (tcp://host:port) instead of a local cluster")
    parser.add_argument("--no-figures", action="store_true", help="skip DIR/figures/")


def main(args) -> int:
    from ..aggregate import aggregate
    from ..config import ConfigError

    if args.workers < 0:
        raise ConfigError(f"--workers: got {args.workers}; allowed: an integer >= 0 (0: score in this process)")
    use_cluster = args.scheduler is not None or args.workers > 0
    dirs = list(args.directory) if isinstance(args.directory, (list, tuple)) else [args.directory]
    for directory in dirs:
        res = aggregate(directory, workers=max(args.workers, 1), scheduler=args.scheduler,
                        connect=use_cluster, figures=not args.no_figures,
                        log=lambda msg: print(msg, file=sys.stderr))
        for err in res.collected.errors:
            print(f"pipeline aggregate: warning: {err}", file=sys.stderr)
        print(res.paths["report.md"])
    return 0
