"""A/B speed comparison of the 2D solver against a base git revision, in one process.

``pipeline bench --ab REV``: the ``pipeline`` package of ``REV`` is extracted (``git archive``)
into ``.bench_cache/ab/<commit>/`` as the package ``pipeline_ab_<commit[:10]>`` (its absolute
``pipeline`` imports renamed; a scratch tree kept between sessions, so that Numba's cache of its
kernels is reused), imported beside the working tree's ``pipeline``, and both solvers run the
same prepared problems (:mod:`.problems2d`) alternately in the same process: in each round
``A B`` or ``B A`` (alternating), for each problem and thread count, the timing of
:func:`.solver2d.time_run`. Reported: the median ns per particle-step of each side and the
median of the per-round ratios base / new (> 1: the working tree is faster), of the wall times
and of the process CPU times (with one thread the steadier figure on a loaded machine). Both
sides see the same machine load within a round, so the ratio is the figure to quote there.
"""

from __future__ import annotations

import importlib
import io
import os
import re
import statistics
import subprocess
import sys
import tarfile

from ..config import ConfigError
from . import problems2d as P2
from .solver2d import PROBLEMS, THREADS, time_run

_IMPORT = re.compile(r"^(\s*)(from|import)(\s+)pipeline(?=[\s.])", re.M)


def resolve(rev: str, repo: str = ".") -> str:
    """The full commit hash of ``rev`` (a clear error when it is not a revision)."""
    out = subprocess.run(["git", "-C", repo, "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise ConfigError(f"--ab: got {rev!r}; allowed: a git revision of this repository")
    return out.stdout.strip()


def base_package(commit: str, repo: str = ".", cache_dir: str = P2.CACHE_DIR) -> str:
    """Extract ``REV``'s ``pipeline`` as a renamed package on ``sys.path``; its name."""
    name = f"pipeline_ab_{commit[:10]}"
    root = os.path.abspath(os.path.join(cache_dir, "ab", commit))
    target = os.path.join(root, name)
    if not os.path.isdir(target):
        raw = subprocess.run(["git", "-C", repo, "archive", "--format=tar", commit, "pipeline"],
                             check=True, capture_output=True).stdout
        tmp = target + ".tmp"
        with tarfile.open(fileobj=io.BytesIO(raw)) as tar:
            tar.extractall(tmp, filter="data")
        for dirpath, _, files in os.walk(tmp):
            for f in files:
                if f.endswith(".py"):
                    path = os.path.join(dirpath, f)
                    with open(path) as fh:
                        text = fh.read()
                    with open(path, "w") as fh:
                        fh.write(_IMPORT.sub(rf"\1\2\3{name}", text))
        os.replace(os.path.join(tmp, "pipeline"), target)
        os.rmdir(tmp)
    if root not in sys.path:
        sys.path.insert(0, root)
    return name


def _as_base(pkg, p):
    """``p`` as the base revision's Particles2D."""
    part = importlib.import_module(f"{pkg}.twod.particles")
    b = p.box
    box = part.Box(b.xmin, b.xmax, b.ymin, b.ymax, b.left, b.right, b.bottom, b.top)
    return part.Particles2D(**{k: getattr(p, k).copy() for k in p.FLOATS + ("material", "mat_kind", "mat_par")},
                            box=box, material_names=p.material_names)


def bench_ab(rev: str, repeats: int = 5, problems=PROBLEMS, threads=THREADS, out=print) -> list[dict]:
    """Time the base revision and the working tree alternately (module docstring)."""
    from ..config import Numerics
    from ..twod import solver
    commit = resolve(rev)
    pkg = base_package(commit)
    base = importlib.import_module(f"{pkg}.twod.solver")
    BaseNumerics = importlib.import_module(f"{pkg}.config").Numerics
    out(f"A/B: base {rev} ({commit[:10]}) against the working tree; warming both up")
    base.warmup()
    solver.warmup()
    rows = []
    for name in problems:
        prob = P2.problem(name)
        pb = _as_base(pkg, prob.particles)
        for th in threads:
            time_run(base, BaseNumerics, prob, th, pb)
            time_run(solver, Numerics, prob, th)
            a, b = [], []
            for r in range(repeats):
                sides = ((base, BaseNumerics, pb, a), (solver, Numerics, None, b))
                for mod, num, p, acc in (sides if r % 2 == 0 else sides[::-1]):
                    acc.append(time_run(mod, num, prob, th, p))
            ratios = [x[0] / y[0] for x, y in zip(a, b)]
            cpu = [x[1] / y[1] for x, y in zip(a, b)]
            rows.append({"bench": "ab2d", "problem": name, "n_particles": prob.n, "threads": th,
                         "base_ns": statistics.median(x[0] for x in a) / prob.n * 1e9,
                         "new_ns": statistics.median(y[0] for y in b) / prob.n * 1e9,
                         "ratio": statistics.median(ratios), "ratio_min": min(ratios),
                         "ratio_max": max(ratios), "cpu_ratio": statistics.median(cpu)})
            out(_line(rows[-1]))
    return rows


def _line(r: dict) -> str:
    return (f"{r['problem']:>12} {r['n_particles']:>8} threads {r['threads']}: base "
            f"{r['base_ns']:9.1f} ns, new {r['new_ns']:9.1f} ns per particle-step; base/new "
            f"{r['ratio']:.2f} (rounds {r['ratio_min']:.2f}-{r['ratio_max']:.2f}; process CPU time "
            f"{r['cpu_ratio']:.2f})")
