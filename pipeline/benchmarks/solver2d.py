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
(the peak is reset after the warm-up, whose compilation on a cold cache has a peak of its own),
in the default mode and with ``low_memory`` (the list keeps no kernel values). The lattice at
1e5 (and 1e6 with ``large``) also runs with ``low_memory``, alternated with the default within
each repeat: its rows (``low-mem``) and the median of the per-step ratios to the default.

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
#: the problems also timed with ``low_memory`` (run_particles)
LOW_MEMORY = ("lattice-1e5", "lattice-1e6")
GOAL_NS = 500.0


def list_entries(solver, p, numerics) -> float:
    """Neighbour-list entries per particle of the state ``p`` (one fresh list)."""
    mach = solver.Machine(p, numerics)
    mach.evaluate()
    return float(mach.nb.info[1]) / p.n


def time_run(solver, Numerics, prob: P2.Problem, threads: int, p=None,
             steps: int | None = None, low_memory: bool = False) -> tuple[float, float]:
    """``(wall, cpu)`` seconds per step of one run of ``prob`` with ``solver`` (a
    :mod:`pipeline.twod.solver` module of any revision; ``p``: its Particles2D of the state)
    over ``steps`` steps (default the problem's), with ``low_memory`` when asked (a revision
    before the option cannot be asked)."""
    num = Numerics(**prob.numerics)
    p = prob.particles if p is None else p
    t_end = (prob.steps if steps is None else steps) * num.dt
    extra = {"low_memory": True} if low_memory else {}
    t0, c0 = time.perf_counter(), time.process_time()
    ds = solver.run_particles(p, num, t_end, threads=threads, progress=False, **extra)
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


def memory_per_particle(n: int, steps: int = 4, low_memory: bool = False) -> float:
    """Peak resident-set growth of a fresh process running the ``n``-particle lattice (bytes
    per particle; module docstring), with ``low_memory`` when asked."""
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
        "ds = solver.run_particles(prob.particles, num, prob.steps * num.dt, threads=1, progress=False"
        f"{', low_memory=True' if low_memory else ''})\n"
        "print(json.dumps({'bytes': (rss() - before) / prob.n}))\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(json.loads(out.stdout.strip().splitlines()[-1])["bytes"])


def bench_solver2d(repeats: int = 3, large: bool = False, problems=None, threads=THREADS,
                   out=print) -> list[dict]:
    """Time each problem with each thread count (and :data:`LOW_MEMORY`'s with ``low_memory``
    too); print a table; return the rows."""
    from ..config import Numerics
    from ..twod import solver
    solver.warmup()
    names = list(problems or (PROBLEMS + (LARGE if large else ())))
    rows = []
    for name in names:
        prob = P2.problem(name)
        entries = list_entries(solver, prob.particles, Numerics(**prob.numerics))
        reps = repeats if prob.n < 10**6 else 1
        modes = (False, True) if name in LOW_MEMORY else (False,)
        runs = [(th, low) for th in threads for low in modes]
        for th, low in runs:
            time_run(solver, Numerics, prob, th, low_memory=low)  # warm-up of this size
        # the thread counts (and modes) alternate within each repeat, so that a ratio is the
        # median of ratios measured side by side, not a ratio of two noisy medians
        wall = {r: [] for r in runs}
        cpu = {r: [] for r in runs}
        one = {r: [] for r in runs}
        for _ in range(reps):
            for r in runs:
                w, c = time_run(solver, Numerics, prob, r[0], low_memory=r[1])
                wall[r].append(w)
                cpu[r].append(c)
                one[r].append(time_run(solver, Numerics, prob, r[0], steps=1, low_memory=r[1])[0])
        per = {r: [split_setup(w / prob.n * 1e9, o / prob.n * 1e9, prob.steps)[1]
                   for w, o in zip(wall[r], one[r])] for r in runs}
        for th, low in runs:
            ns = statistics.median(wall[th, low]) / prob.n * 1e9
            setup, step = split_setup(ns, statistics.median(one[th, low]) / prob.n * 1e9, prob.steps)
            rows.append({"bench": "solver2d", "problem": name, "n_particles": prob.n,
                         "h_range": P2.h_range(prob.particles), "threads": th, "steps": prob.steps,
                         "low_memory": low, "ns_per_particle_step": ns,
                         "cpu_ns_per_particle_step": statistics.median(cpu[th, low]) / prob.n * 1e9,
                         "setup_ns_per_particle": setup, "step_ns_per_particle": step,
                         "entries_per_particle": entries, "ns_per_pair": step / entries,
                         "speedup": statistics.median(a / b for a, b in zip(per[threads[0], low], per[th, low])),
                         "vs_default": statistics.median(a / b for a, b in zip(per[th, low], per[th, False]))})
    n_mem = 1_000_000 if (large or any(P2.problem_size(nm) >= 10**6 for nm in names)) else 100_000
    mem = memory_per_particle(n_mem)
    mem_low = memory_per_particle(n_mem, low_memory=True)
    for r in rows:
        r["peak_bytes_per_particle"] = mem
        r["peak_bytes_per_particle_low_memory"] = mem_low
        r["memory_n"] = n_mem
    out(format_table(rows, (mem, mem_low), n_mem))
    return rows


def format_table(rows: list[dict], mem: tuple[float, float], n_mem: int) -> str:
    """The table of :func:`bench_solver2d`'s rows; ``mem``: the peak bytes per particle of the
    default and the low-memory mode."""
    head = (f"{'problem':>20} {'particles':>9} {'h max/min':>9} {'threads':>7} {'steps':>5} "
            f"{'ns/particle-step':>16} {'(CPU)':>9} {'set-up':>7} {'per step':>8} {'entries':>7} "
            f"{'ns/pair':>7} {'2 thr / 1':>9}")
    lines = ["solver2d: m-scheme, all dissipation on, kdk, fixed step (goal <= "
             f"{GOAL_NS:g} ns on one thread at 1e5, <= 700 on noh-2d, blast within 1.5x of the "
             "lattice, 2 threads >= 1.8x, <= 1 KB/particle)", head, "-" * len(head)]
    for r in rows:
        speed = r["speedup"]
        name = r["problem"] + (" low-mem" if r.get("low_memory") else "")
        lines.append(f"{name:>20} {r['n_particles']:>9} {r['h_range']:>9.1f} {r['threads']:>7} "
                     f"{r['steps']:>5} {r['ns_per_particle_step']:>16.1f} "
                     f"{r['cpu_ns_per_particle_step']:>9.1f} {r['setup_ns_per_particle']:>7.0f} "
                     f"{r['step_ns_per_particle']:>8.1f} {r['entries_per_particle']:>7.1f} "
                     f"{r['ns_per_pair']:>7.1f} {speed:>9.2f}")
    lines.append("ns/particle-step: the whole run (set-up included) over its steps; set-up: ns per "
                 "particle once per run; per step: the cost of one more step (ns/pair is of it); 2 thr / 1: "
                 "the median over the repeats of the per-step ratio, the thread counts alternated "
                 "within each repeat")
    for r in rows:
        if r.get("low_memory"):
            lines.append(f"{r['problem']} low-mem (low_memory: no kernel values in the list) over the default, "
                         f"per step, {r['threads']} thread(s): {r['vs_default']:.3f} (median of the ratios)")
    lines.append(f"peak memory of the {n_mem:.0e}-particle lattice: {mem[0]:.0f} bytes per particle, "
                 f"{mem[1]:.0f} with low_memory")
    return "\n".join(lines)
