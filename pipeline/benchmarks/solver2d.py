"""2D solver speed and memory: ns per particle-step, ns per pair interaction, bytes per particle.

Problems (:mod:`.problems2d`): the periodic lattice at 1e4 and 1e5 particles (1e6 with
``large``), ``noh-2d``, ``blast-2d`` (a tenfold range of ``h``) and ``impact-2d``, each from its
prepared state, m-scheme with all dissipation on, kdk, a fixed step; 1 and 2 threads.

The time of one measurement is the wall time of :func:`pipeline.twod.solver.run_particles` over
the problem's timed steps (the set-up of the run, its first neighbour search, the rate
evaluations, kicks, rebuilds, two snapshots and the dataset: what a user's run costs), divided
by particles x steps; the median of ``repeats``; the process CPU time beside it (summed over
threads). The same run of one step splits that into a set-up (ns per particle, once per run:
the one-step run less one step) and the cost of a step (``per step``: the difference of the two
runs over the steps between them), which is what a run of many steps pays per step: with the
few steps of the large problems the whole-run figure is mostly set-up. The thread counts
alternate within each repeat, and the 2-thread speed-up is the median of the per-step ratios of
each repeat (side by side, as the A/B mode measures), not a ratio of two medians taken minutes
apart. ``ns/pair`` divides the
ns per step by the neighbour-list entries per particle (each entry is one ordered pair, met by
both rate passes). Memory: the growth of the
peak resident set of a fresh process that sets up and runs the largest lattice, per particle
(the peak is reset after the warm-up, whose compilation on a cold cache has a peak of its own).

On a loaded machine absolute times are inflated; a speed claim is the ratio of an A/B run
(``pipeline bench --ab REV``, :mod:`.ab`), measured side by side in one process.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time

from . import problems2d as P2
from .problems2d import lattice  # noqa: F401  (the A/B workloads of every revision import it here)

THREADS = (1, 2)
PROBLEMS = ("lattice-1e4", "lattice-1e5", "noh-2d", "blast-2d", "impact-2d")
LARGE = ("lattice-1e6",)
GOAL_NS = 500.0


def list_entries(solver, p, numerics) -> float:
    """Neighbour-list entries per particle of the state ``p`` (one fresh list)."""
    mach = solver.Machine(p, numerics)
    mach.evaluate()
    return float(mach.nb.info[1]) / p.n


def time_run(solver, Numerics, prob: P2.Problem, threads: int, p=None,
             steps: int | None = None) -> tuple[float, float]:
    """``(wall, cpu)`` seconds per step of one run of ``prob`` with ``solver`` (a
    :mod:`pipeline.twod.solver` module of any revision; ``p``: its Particles2D of the state)
    over ``steps`` steps (default the problem's)."""
    num = Numerics(**prob.numerics)
    p = prob.particles if p is None else p
    t_end = (prob.steps if steps is None else steps) * num.dt
    t0, c0 = time.perf_counter(), time.process_time()
    ds = solver.run_particles(p, num, t_end, threads=threads, progress=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    steps = int(ds.attrs["n_steps"])
    if ds.attrs["status"] != "ok":
        raise RuntimeError(f"{prob.name}: {ds.attrs['failure']}")
    return wall / steps, cpu / steps


def split_setup(run_ns: float, one_ns: float, steps: int) -> tuple[float, float]:
    """``(set-up, per step)`` ns per particle from the whole run's ns per particle-step
    (``steps`` steps) and the one-step run's ns per particle: ``T(S) = setup + S step`` and
    ``T(1) = setup + step``."""
    step = (run_ns * steps - one_ns) / (steps - 1)
    return one_ns - step, step


def memory_per_particle(n: int, steps: int = 4) -> float:
    """Peak resident-set growth of a fresh process running the ``n``-particle lattice (bytes
    per particle; module docstring)."""
    code = (
        "import json, resource\n"
        "from pipeline.benchmarks import problems2d as P2\n"
        "from pipeline.config import Numerics\n"
        "from pipeline.twod import solver\n"
        "solver.warmup()\n"
        "try:  # the peak from here on (the warm-up may have compiled, a peak of its own)\n"
        "    open('/proc/self/clear_refs', 'w').write('5')\n"
        "    HWM = True\n"
        "except OSError:\n"
        "    HWM = False\n"
        "def rss():\n"
        "    if HWM:\n"
        "        for line in open('/proc/self/status'):\n"
        "            if line.startswith('VmHWM:'):\n"
        "                return int(line.split()[1]) * 1024\n"
        "    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024\n"
        "def now():\n"
        "    import resource as r\n"
        "    return int(open('/proc/self/statm').read().split()[1]) * r.getpagesize()\n"
        "before = max(now(), 0)\n"
        f"prob = P2.lattice_problem({n}, {steps})\n"
        "num = Numerics(**prob.numerics)\n"
        "ds = solver.run_particles(prob.particles, num, prob.steps * num.dt, threads=1, progress=False)\n"
        "print(json.dumps({'bytes': (rss() - before) / prob.n}))\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(json.loads(out.stdout.strip().splitlines()[-1])["bytes"])


def bench_solver2d(repeats: int = 3, large: bool = False, problems=None, threads=THREADS,
                   out=print) -> list[dict]:
    """Time each problem with each thread count; print a table; return the rows."""
    from ..config import Numerics
    from ..twod import solver
    solver.warmup()
    names = list(problems or (PROBLEMS + (LARGE if large else ())))
    rows = []
    for name in names:
        prob = P2.problem(name)
        entries = list_entries(solver, prob.particles, Numerics(**prob.numerics))
        reps = repeats if prob.n < 10**6 else 1
        for th in threads:
            time_run(solver, Numerics, prob, th)  # warm-up of this size
        # the thread counts alternate within each repeat, so that a 2-thread speed-up is the
        # median of ratios measured side by side, not a ratio of two noisy medians
        wall = {th: [] for th in threads}
        cpu = {th: [] for th in threads}
        one = {th: [] for th in threads}
        for _ in range(reps):
            for th in threads:
                w, c = time_run(solver, Numerics, prob, th)
                wall[th].append(w)
                cpu[th].append(c)
                one[th].append(time_run(solver, Numerics, prob, th, steps=1)[0])
        per = {th: [split_setup(w / prob.n * 1e9, o / prob.n * 1e9, prob.steps)[1]
                    for w, o in zip(wall[th], one[th])] for th in threads}
        for th in threads:
            ns = statistics.median(wall[th]) / prob.n * 1e9
            setup, step = split_setup(ns, statistics.median(one[th]) / prob.n * 1e9, prob.steps)
            rows.append({"bench": "solver2d", "problem": name, "n_particles": prob.n,
                         "h_range": P2.h_range(prob.particles), "threads": th, "steps": prob.steps,
                         "ns_per_particle_step": ns,
                         "cpu_ns_per_particle_step": statistics.median(cpu[th]) / prob.n * 1e9,
                         "setup_ns_per_particle": setup, "step_ns_per_particle": step,
                         "entries_per_particle": entries, "ns_per_pair": step / entries,
                         "speedup": statistics.median(a / b for a, b in zip(per[threads[0]], per[th]))})
    n_mem = 1_000_000 if (large or any(P2.problem_size(nm) >= 10**6 for nm in names)) else 100_000
    mem = memory_per_particle(n_mem)
    for r in rows:
        r["peak_bytes_per_particle"] = mem
        r["memory_n"] = n_mem
    out(format_table(rows, mem, n_mem))
    return rows


def format_table(rows: list[dict], mem: float, n_mem: int) -> str:
    head = (f"{'problem':>12} {'particles':>9} {'h max/min':>9} {'threads':>7} {'steps':>5} "
            f"{'ns/particle-step':>16} {'(CPU)':>9} {'set-up':>7} {'per step':>8} {'entries':>7} "
            f"{'ns/pair':>7} {'2 thr / 1':>9}")
    lines = ["solver2d: m-scheme, all dissipation on, kdk, fixed step (goal <= "
             f"{GOAL_NS:g} ns on one thread at 1e5, <= 700 on noh-2d, blast within 1.5x of the "
             "lattice, 2 threads >= 1.8x, <= 1 KB/particle)", head, "-" * len(head)]
    for r in rows:
        speed = r["speedup"]
        lines.append(f"{r['problem']:>12} {r['n_particles']:>9} {r['h_range']:>9.1f} {r['threads']:>7} "
                     f"{r['steps']:>5} {r['ns_per_particle_step']:>16.1f} "
                     f"{r['cpu_ns_per_particle_step']:>9.1f} {r['setup_ns_per_particle']:>7.0f} "
                     f"{r['step_ns_per_particle']:>8.1f} {r['entries_per_particle']:>7.1f} "
                     f"{r['ns_per_pair']:>7.1f} {speed:>9.2f}")
    lines.append("ns/particle-step: the whole run (set-up included) over its steps; set-up: ns per "
                 "particle once per run; per step: the cost of one more step (ns/pair is of it); 2 thr / 1: "
                 "the median over the repeats of the per-step ratio, the thread counts alternated "
                 "within each repeat")
    lines.append(f"peak memory of the {n_mem:.0e}-particle lattice: {mem:.0f} bytes per particle")
    return "\n".join(lines)
