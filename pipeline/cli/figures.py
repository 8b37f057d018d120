"""``pipeline figures [--paper-dir results/paper] [--out results/figures] [--convergence-dir DIR]``.

Draws the paper's Figs. 1-6 and the figures beyond the paper (PNG and PDF) from the runs of
``studies/paper.yaml`` (``pipeline sweep studies/paper.yaml`` writes them into
``results/paper``), and ``OUT/README.md`` with each figure's caption: what the paper reported
and what this reproduction shows, with the numbers. A figure whose runs are missing is skipped
with a one-line reason (exit status 1); the others are still drawn.
"""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(parser) -> None:
    parser.add_argument("--paper-dir", default="results/paper", metavar="DIR",
                        help="study directory of studies/paper.yaml (default results/paper)")
    parser.add_argument("--out", default="results/figures", metavar="DIR", help="output directory (default results/figures)")
    parser.add_argument("--convergence-dir", default="results/convergence", metavar="DIR",
                        help="aggregated study of studies/convergence.yaml for the convergence figure "
                             "(default results/convergence; skipped if it has no summary.nc)")
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME",
                        help="redraw only these figures (fig1 ... fig6, beyond_momentum, beyond_energy, "
                             "beyond_convergence); README.md is then left as it is")


def main(args) -> int:
    from .. import io as pio
    from ..config import ConfigError
    from ..figures import PAPER_FIGURES, draw_paper_figures

    paper_dir = Path(args.paper_dir)
    if not (paper_dir / "runs").is_dir():
        raise ConfigError(f"--paper-dir: {str(paper_dir)!r} has no runs/ directory (run `pipeline sweep studies/paper.yaml` first)")
    if args.only:
        bad = [n for n in args.only if n not in PAPER_FIGURES]
        if bad:
            raise ConfigError(f"--only: got {', '.join(bad)}; allowed: {', '.join(PAPER_FIGURES)}")
    out = Path(args.out)
    pio.check_writable(out / "README.md")
    drawn, skipped = draw_paper_figures(paper_dir, out, args.convergence_dir, only=args.only)
    for name in drawn:
        print(out / f"{name}.png")
    for s in skipped:
        print(f"pipeline figures: skipped {s}", file=sys.stderr)
    if not args.only:
        print(out / "README.md")
    missing = [s for s in skipped if not s.startswith("beyond_convergence")]
    return 1 if missing else 0
