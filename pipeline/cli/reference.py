"""``pipeline reference CASE [--if-missing] [--out FILE]``.

Runs the reference configuration of a case that has one (its ``reference`` key: a case without
an exact solution, such as ``wc-blast``) at its refine level and at 1/2 and 1/4 of it, prints the
L1 differences between consecutive levels (the convergence check) and writes the finest run to
``results/reference/<case>.nc`` (docs/exact.md, reference runs), where the metrics find it.
``--if-missing`` does nothing when that file exists already (``make standard``). A case without
``reference``, or a reference run that fails, is a one-line error (exit 2); nothing is written.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cases import get, names
from ..config import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help=f"case name ({', '.join(names())})")
    parser.add_argument("--if-missing", action="store_true", dest="if_missing",
                        help="do nothing when the reference file exists already")
    parser.add_argument("--out", default=None, help="output NetCDF (default results/reference/<case>.nc)")


def main(args: argparse.Namespace) -> int:
    from ..io import check_writable, write_dataset
    from ..oned.reference import build, reference_config, reference_path

    case = get(args.case)
    config = reference_config(case)  # a case without a reference: one-line error
    out = Path(args.out) if args.out is not None else reference_path(case)
    if args.if_missing and out.is_file():
        print(f"{out}: exists, kept")
        return 0
    check_writable(out)
    ds, table = build(case)
    for row in table:
        cells = ", ".join(f"{k} {row[k]:.4g}" for k in ("L1_rho", "L1_v", "L1_P", "L1_e"))
        print(f"refine {row['refine']} against {row['against_refine']}: {cells}")
    try:
        write_dataset(ds, out)
    except OSError as err:
        raise ConfigError(f"cannot write {str(out)!r}: {err.strerror or err}") from None
    print(f"{out}: reference of {case.name} ({config.numerics.scheme}, {config.numerics.layout}, "
          f"refine {config.numerics.refine}, {ds.attrs.get('n_particles')} particles)")
    return 0
