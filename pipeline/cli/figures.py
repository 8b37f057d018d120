"""``pipeline figures [--paper-dir results/paper] [--out results/figures] [--convergence-dir DIR]``.

Draws the paper's Figs. 1-6 and the figures beyond the paper (PNG and PDF) from the runs of
``studies/paper.yaml`` (``pipeline sweep studies/paper.yaml`` writes them into
``results/paper``), and ``OUT/README.md`` with each figure's caption: what the paper reported
and what this reproduction shows, with the numbers. A figure whose runs are missing is skipped
with a one-line reason (exit status 1); the others are still drawn.

``pipeline figures --2d [--planar-dir DIR] [--impact-dir DIR] [--noh-dir DIR] [--match-dir DIR] [--standard-dir DIR]
[--out results/figures/2d]`` draws the 2D figures instead (:mod:`pipeline.figures.draw2d`) from
the 2D studies and the matched 1D study, and ``OUT/README.md``: each finding of the paper and of
the 1D studies judged in 1D and in 2D, with the numbers side by side.
"""

from __future__ import annotations

import sys
from pathlib import Path


def add_arguments(parser) -> None:
    parser.add_argument("--paper-dir", default="results/paper", metavar="DIR",
                        help="study directory of studies/paper.yaml (default results/paper)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output directory (default results/figures; with --2d results/figures/2d)")
    parser.add_argument("--convergence-dir", default="results/convergence", metavar="DIR",
                        help="aggregated study of studies/convergence.yaml for the convergence figure "
                             "(default results/convergence; skipped if it has no summary.nc)")
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME",
                        help="redraw only these figures (fig1 ... fig6, beyond_momentum, beyond_energy, "
                             "beyond_convergence); README.md is then left as it is")
    parser.add_argument("--2d", dest="two_d", action="store_true",
                        help="draw the 2D figures and the 2D answer (results/figures/2d/README.md) instead")
    parser.add_argument("--planar-dir", default="results/figures2d", metavar="DIR",
                        help="with --2d: the study directory of the planar runs (default results/figures2d, "
                             "studies/figures2d.yaml's; the full study: results/planar2d)")
    parser.add_argument("--impact-dir", default="results/figures2d", metavar="DIR",
                        help="with --2d: the study directory of the impact runs (default results/figures2d, "
                             "studies/figures2d.yaml's; the full study: results/impact2d)")
    parser.add_argument("--noh-dir", default="results/figures2d", metavar="DIR",
                        help="with --2d: the study directory of the noh runs (default results/figures2d, "
                             "studies/figures2d.yaml's; the full study: results/noh2d)")
    parser.add_argument("--standard-dir", default="results/standard2d", metavar="DIR",
                        help="with --2d: the study directory of the 2D standard problems (default results/standard2d, "
                             "studies/standard2d.yaml's)")
    parser.add_argument("--match-dir", default="results/match1d", metavar="DIR",
                        help="with --2d: the 1D runs at the 2D spacing (default results/match1d, studies/match1d.yaml's)")


def main_2d(args) -> int:
    from .. import io as pio
    from ..config import ConfigError
    from ..figures.draw2d import Inputs, draw_2d

    inp = Inputs(Path(args.planar_dir), Path(args.impact_dir), Path(args.noh_dir), Path(args.match_dir),
                 Path(args.standard_dir))
    if not any((Path(d) / "runs").is_dir() for d in (inp.planar, inp.impact, inp.noh, inp.standard)):
        raise ConfigError(f"--2d: none of {inp.planar}, {inp.impact}, {inp.noh}, {inp.standard} has a runs/ directory "
                          "(run `make figures2d` first)")
    out = Path(args.out or "results/figures/2d")
    pio.check_writable(out / "README.md", create_parents=True)
    figs, _ = draw_2d(inp, out)
    for name in figs:
        print(out / f"{name}.png")
    print(out / "README.md")
    return 0


def main(args) -> int:
    from .. import io as pio
    from ..config import ConfigError
    from ..figures import PAPER_FIGURES, draw_paper_figures

    if args.two_d:
        return main_2d(args)
    args.out = args.out or "results/figures"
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
