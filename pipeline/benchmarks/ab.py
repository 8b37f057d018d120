"""A/B speed: the working tree against a base git revision, side by side (``pipeline bench --ab REV``).

A refactor that claims "speed unchanged" is measured here, not by two separate benchmark runs
(a shared machine's load changes between them). The base revision is exported with
``git archive`` into a scratch directory; two worker processes are started with the same
interpreter, one importing ``pipeline`` from the base tree and one from the working tree, each
with its own Numba cache. Each worker compiles and warms the workloads once; then the parent
asks them in alternation (A B B A A B ...: the order flips every repeat, so a drift of the
machine's load cancels) to run one workload, and each returns the CPU time of the run in its own
process (``time.process_time``: every thread of the worker, none of the other processes on the
machine). Reported per workload: the median CPU time of each side, ``ratio = median(B) /
median(A)`` (B the working tree; < 1 is faster) and the median of the per-repeat ratios.

Workloads (public entry points that every revision since the 2D solver has, so that the same
code runs on both sides):

- ``1d-m``, ``1d-traditional``: test1 (equal spacing, refine 2: 1120 particles), all
  dissipation on (``alpha_e 0.5``), kdk, 150 fixed steps (:func:`pipeline.oned.solver.run_case`, ``pipeline.solver`` before the
  1D solver moved to ``pipeline/oned``);
- ``2d-m``, ``2d-traditional``: the 2D benchmark's periodic lattice
  (:func:`pipeline.benchmarks.solver2d.lattice`, 48 x 48 = 2304 particles), all dissipation on,
  kdk, 30 fixed steps, one thread (:func:`pipeline.twod.solver.run_particles`);
- ``2d-lattice-1e4``, ``2d-lattice-1e5``, ``2d-noh``, ``2d-blast``, ``2d-impact`` (one thread) and
  ``2d-lattice-1e5-2t``, ``2d-blast-2t`` (two threads): the problems of
  :mod:`pipeline.benchmarks.problems2d` (m-scheme, all dissipation, fixed step), each from its
  prepared state, which the working tree writes to ``.bench_cache/`` (``numpy.savez``) and
  both workers read (:func:`problem_workloads`). A two-thread workload is timed by its wall time
  (the CPU time of two threads is their sum, not the speed);
- ``2d-lattice-1e5-lm``, ``2d-noh-lm``: the same problems in the low-memory mode
  (``low_memory``: the list keeps no kernel values), one thread.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Callable

from ..config import ConfigError

ROOT = Path(__file__).resolve().parents[2]

#: the workloads: name -> Python source run in a worker (``pipeline`` is the worker's tree)
WORKLOADS = {
    "1d-m": "run1d('m')",
    "1d-traditional": "run1d('traditional')",
    "2d-m": "run2d('m')",
    "2d-traditional": "run2d('traditional')",
}

#: the 2D problems as A/B workloads: workload name -> (problem, threads); a name ending in
#: ``-lm`` runs the problem in the low-memory mode (a base revision before it cannot)
PROBLEM_WORKLOADS = {
    "2d-lattice-1e4": ("lattice-1e4", 1),
    "2d-lattice-1e5": ("lattice-1e5", 1),
    "2d-noh": ("noh-2d", 1),
    "2d-blast": ("blast-2d", 1),
    "2d-impact": ("impact-2d", 1),
    "2d-lattice-1e5-2t": ("lattice-1e5", 2),
    "2d-blast-2t": ("blast-2d", 2),
    "2d-lattice-1e5-lm": ("lattice-1e5", 1),
    "2d-noh-lm": ("noh-2d", 1),
}
ALL_WORKLOADS = tuple(WORKLOADS) + tuple(PROBLEM_WORKLOADS)

#: the worker: reads a workload name per line, answers ``{"cpu": s, "wall": s}`` per line
_WORKER = r'''
import json, sys, time, pathlib
# an editable install's finder would hand a module the tree lacks (pipeline.oned at an older
# revision) from the working tree instead, so that ImportError fallbacks never fire and a
# base run mixes both trees: only sys.path (the tree) may supply pipeline
def _editable(f):
    return "__editable__" in (getattr(f, "__module__", None) or type(f).__module__)
sys.meta_path[:] = [f for f in sys.meta_path if not _editable(f)]
sys.path_hooks[:] = [f for f in sys.path_hooks if not _editable(f)]
sys.path_importer_cache.clear()
import pipeline
assert pathlib.Path(pipeline.__file__).resolve().is_relative_to(pathlib.Path(sys.argv[1]).resolve()), pipeline.__file__

def run1d(scheme):
    from pipeline.cases import make_run
    try:
        from pipeline.oned.solver import run_case
    except ModuleNotFoundError:  # a revision before the 1D solver moved to pipeline/oned
        from pipeline.solver import run_case
    opts = dict(layout="equal-spacing", scheme=scheme, alpha_e=0.5, refine=2, snapshots=2)
    cfg = make_run("test1", **opts)
    cfg = make_run("test1", t_end=150 * cfg.numerics.dt, **opts)
    run_case(cfg, progress=False)

def run2d(scheme):
    import math
    from pipeline.benchmarks.solver2d import lattice
    from pipeline.config import Numerics
    from pipeline.twod.solver import run_particles
    n_side = 48
    dt = 0.2 * 1.2 / n_side / math.sqrt(5.0 / 3.0)
    num = Numerics(scheme=scheme, alpha_e=0.5, dt0=dt, snapshots=2)
    run_particles(lattice(n_side), num, 30 * dt, threads=1, progress=False)

def run_state(path, dt, steps, threads, low_memory=False):
    import numpy as np
    from pipeline.config import Numerics
    from pipeline.twod.particles import Box, Particles2D
    from pipeline.twod.solver import run_particles
    with np.load(path) as a:
        box = Box(*(float(v) for v in a["box"]), *(str(s) for s in a["sides"]))
        p = Particles2D(**{k: a[k] for k in ("x", "y", "vx", "vy", "rho", "e", "h", "m", "material",
                                             "mat_kind", "mat_par")},
                        box=box, material_names=tuple(str(s) for s in a["names"]))
    num = Numerics(scheme="m", alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.5, integrator="kdk",
                   timestep="fixed", dt0=dt, snapshots=2)
    extra = {"low_memory": True} if low_memory else {}
    ds = run_particles(p, num, steps * dt, threads=threads, progress=False, **extra)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]

WORKLOADS = json.loads(sys.argv[2])
print(json.dumps({"ready": pipeline.__file__}), flush=True)
for line in sys.stdin:
    name = line.strip()
    if not name:
        break
    c0, t0 = time.process_time(), time.perf_counter()
    exec(WORKLOADS[name])
    print(json.dumps({"cpu": time.process_time() - c0, "wall": time.perf_counter() - t0}), flush=True)
'''


def export_revision(rev: str, dest: Path, repo: Path = ROOT) -> str:
    """Write the tree of ``rev`` into ``dest`` (``git archive``); its full commit hash.
    :class:`ConfigError` when ``rev`` is not a revision of the repository."""
    res = subprocess.run(["git", "-C", str(repo), "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"],
                         capture_output=True, text=True)
    if res.returncode != 0:
        raise ConfigError(f"--ab: got {rev!r}; allowed: a git revision of {repo.name} (a commit, branch or tag)")
    commit = res.stdout.strip()
    archive = subprocess.run(["git", "-C", str(repo), "archive", "--format=tar", commit],
                             capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive.stdout, check=True)
    return commit


class Worker:
    """A worker process importing ``pipeline`` from ``tree`` with its own Numba cache."""

    def __init__(self, tree: Path, cache: Path, workloads: dict[str, str]) -> None:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(tree), MPLBACKEND="Agg")
        env.pop("PYTHONSTARTUP", None)
        self.proc = subprocess.Popen([sys.executable, "-c", _WORKER, str(tree), json.dumps(workloads)],
                                     cwd=str(tree), env=env, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)
        self._read()

    def _read(self) -> dict:
        line = self.proc.stdout.readline() if self.proc.stdout else ""
        if not line:
            raise RuntimeError(f"A/B worker exited (status {self.proc.poll()})")
        return json.loads(line)

    def run(self, name: str) -> float:
        """CPU seconds of one run of workload ``name`` (wall seconds for a two-thread one)."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(name + "\n")
        self.proc.stdin.flush()
        return float(self._read()["wall" if name.endswith("-2t") else "cpu"])

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait(timeout=60)


def alternate(run_a: Callable[[str], float], run_b: Callable[[str], float], names, repeats: int,
              warm: int = 1) -> list[dict]:
    """Time every workload ``repeats`` times on each side, alternating (A B, then B A, ...)
    after ``warm`` untimed runs of each; one row per workload (module docstring)."""
    rows = []
    for name in names:
        for _ in range(warm):
            run_a(name)
            run_b(name)
        a, b = [], []
        for k in range(repeats):
            if k % 2 == 0:
                a.append(run_a(name))
                b.append(run_b(name))
            else:
                b.append(run_b(name))
                a.append(run_a(name))
        ma, mb = statistics.median(a), statistics.median(b)
        rows.append({"workload": name, "base_s": ma, "head_s": mb, "ratio": mb / ma,
                     "pair_ratio": statistics.median(y / x for x, y in zip(a, b)), "repeats": repeats})
    return rows


def format_rows(rows: list[dict], base: str) -> str:
    out = [f"A/B against {base[:12]} (CPU s per run, wall s for -2t, medians; ratio = working tree / base)",
           f"{'workload':<16} {'base s':>9} {'tree s':>9} {'ratio':>7} {'median of ratios':>17} {'repeats':>8}"]
    for r in rows:
        out.append(f"{r['workload']:<16} {r['base_s']:9.4f} {r['head_s']:9.4f} {r['ratio']:7.3f} "
                   f"{r['pair_ratio']:17.3f} {r['repeats']:8d}")
    return "\n".join(out)


def problem_workloads(names, cache_dir: str | None = None) -> dict[str, str]:
    """The worker source of the 2D-problem workloads among ``names`` (module docstring); writes
    their prepared states (the working tree's solver prepares them once)."""
    from . import problems2d as P2
    out = {}
    for name in names:
        if name in PROBLEM_WORKLOADS:
            problem, threads = PROBLEM_WORKLOADS[name]
            path, dt, steps = P2.state_file(problem, cache_dir or P2.CACHE_DIR)
            low = ", True" if name.endswith("-lm") else ""
            out[name] = f"run_state({str(path)!r}, {dt!r}, {steps}, {threads}{low})"
    return out


def bench_ab(rev: str, repeats: int = 15, names=ALL_WORKLOADS, out=print) -> list[dict]:
    """The A/B of the module docstring: the working tree against revision ``rev``."""
    unknown = [n for n in names if n not in ALL_WORKLOADS]
    if unknown:
        raise ConfigError(f"workload: got {unknown[0]!r}; allowed: {', '.join(ALL_WORKLOADS)}")
    with tempfile.TemporaryDirectory(prefix="pipeline-ab-") as tmp:
        base_tree = Path(tmp) / "base"
        base_tree.mkdir()
        commit = export_revision(rev, base_tree)
        sel = {**{n: WORKLOADS[n] for n in names if n in WORKLOADS}, **problem_workloads(names)}
        out(f"A/B: base {commit[:12]} exported; compiling both trees (a few minutes on a cold cache)")
        base = Worker(base_tree, Path(tmp) / "cache-base", sel)
        head = Worker(ROOT, Path(tmp) / "cache-head", sel)
        try:
            rows = alternate(base.run, head.run, list(names), repeats)
        finally:
            base.close()
            head.close()
    out(format_rows(rows, commit))
    return rows
