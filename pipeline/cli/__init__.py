"""Command line: ``pipeline run | exact | show | sweep | aggregate | figures | bench | reference``.

Each command is a module of this package (``pipeline.cli.<name>``) exposing
``add_arguments(parser)`` and ``main(args) -> int``; this module only dispatches and turns
user errors (:class:`pipeline.config.ConfigError`) into one line on stderr with exit code 2
(no traceback, nothing written). A new command is a module plus one :data:`COMMANDS` entry.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from ..config import ConfigError

#: every command and its one-line help; the module pipeline.cli.<name> implements it
COMMANDS = {
    "run": "run one case with the SPH solver and write a Run dataset",
    "exact": "exact solution of a case at a time (Exact dataset), or its wave-interaction events",
    "show": "draw one run (a Run dataset) against its exact solution, with its conservation and dt series",
    "sweep": "expand a study file into runs and execute them on a Dask cluster",
    "aggregate": "score a study's runs against the exact solutions: summary.nc, summary.csv, report.md, figures",
    "figures": "draw the paper's figures 1-6 and the figures beyond the paper",
    "bench": "speed benchmarks: solver ns per particle-step (1D, 2D), exact-solution time, sweep throughput; --only passes: each 2D pass alone; --ab REV",
    "reference": "build the converged reference run of a case without an exact solution (and its convergence check)",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, no usage dump
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command (each module adds its own arguments)."""
    parser = _Parser(prog="pipeline", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        module = importlib.import_module(f"{__name__}.{name}")
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the command; its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._module.main(args) or 0)
    except ConfigError as err:
        sys.stderr.write(f"pipeline {args.command}: error: {err}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"pipeline {args.command}: interrupted\n")
        return 130
    except BrokenPipeError:  # the output went to a reader that stopped (`| head`): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
