"""2D solver speed and memory: ns per particle-step and bytes per particle.

Setup: a periodic square lattice (ideal gas 5/3, rho 1, P 1) with a shear-and-compression
velocity field of amplitude 0.1 c (so that viscosity, heating and the mass flux all act), the
m-scheme with all dissipation on (``alpha_p 0.3, alpha_v 1, beta_v 2, alpha_e 0.5``), kdk, a
fixed step of 0.2 h / c. Sizes 1e4, 1e5 and 1e6 particles, 1 and 2 threads.

The time is the wall time of the time loop (:meth:`pipeline.twod.solver.Machine.advance`:
neighbour rebuilds, rate evaluations, kicks, diagnostics) over ``steps`` steps after one warm-up
step, divided by particles x steps; the median of ``repeats``; the process CPU time beside it
(summed over threads; on a loaded machine the steadier figure for one thread). Memory: the growth of the
process's peak resident set while the largest size is set up and run, divided by its particle
count (the peak before it is below it, since the sizes run in increasing order); it includes
the particle set, every work array, the neighbour list and two snapshots.
"""

from __future__ import annotations

import math
import resource
import statistics
import time

import numpy as np

SIZES = ((10_000, 40), (100_000, 12), (1_000_000, 8))
THREADS = (1, 2)
GOAL_NS = 500.0


def lattice(n_side: int):
    """The benchmark's periodic lattice of ``n_side**2`` particles (module docstring)."""
    from ..config import EOS_CODE, EOS_TABLE_WIDTH
    from ..twod.particles import Box, Particles2D
    d = 1.0 / n_side
    xs, ys = np.meshgrid((np.arange(n_side) + 0.5) * d, (np.arange(n_side) + 0.5) * d)
    x, y = xs.ravel(), ys.ravel()
    n = x.size
    gamma = 5.0 / 3.0
    par = np.zeros((1, EOS_TABLE_WIDTH))
    par[0, 0] = gamma
    c = math.sqrt(gamma)
    amp = 0.1 * c
    rho = np.ones(n)
    m = rho * d * d
    return Particles2D(x=x, y=y, vx=amp * np.sin(2 * np.pi * y) + amp * np.sin(2 * np.pi * x),
                       vy=amp * np.cos(2 * np.pi * x), rho=rho, e=np.full(n, 1.0 / (gamma - 1.0)),
                       h=1.2 * np.sqrt(m / rho), m=m, material=np.zeros(n, dtype=np.int64),
                       mat_kind=np.array([EOS_CODE["ideal"]], dtype=np.int64), mat_par=par,
                       box=Box(0.0, 1.0, 0.0, 1.0, "periodic", "periodic", "periodic", "periodic"),
                       material_names=("gas",))


def _numerics(n_side: int, skin_note: str = ""):
    from ..config import Numerics
    dt = 0.2 * 1.2 / n_side / math.sqrt(5.0 / 3.0)
    return Numerics(scheme="m", alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.5,
                    integrator="kdk", dt0=dt, snapshots=2)


def _peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _current_rss() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize()


def time_steps(n_side: int, steps: int, threads: int, repeats: int) -> tuple[float, dict]:
    """Median seconds per step of the time loop, and the neighbour-list facts."""
    from ..sph2d import state as S
    from ..twod import solver
    p = lattice(n_side)
    num = _numerics(n_side)
    times, cpu = [], []
    with solver._threads(threads):
        for _ in range(repeats):
            mach = solver.Machine(p, num)
            mach.ctl.iv[S.IV_NSTEPS] = 10**9
            mach.ctl.iv[S.IV_TARGET_STEP] = 1
            mach.ctl.iv[S.IV_REBUILD] = 1
            mach.advance(1)  # first evaluation, first rebuild, buffer growth
            mach.ctl.iv[S.IV_TARGET_STEP] = 1 + steps
            t0, c0 = time.perf_counter(), time.process_time()
            mach.advance(steps)
            times.append((time.perf_counter() - t0) / steps)
            cpu.append((time.process_time() - c0) / steps)
            assert mach.ctl.iv[S.IV_STATUS] == S.OK and mach.ctl.iv[S.IV_STEP] == 1 + steps
    info = {"rebuilds": int(mach.nb.info[2]), "pairs_per_particle": mach.nb.info[1] / p.n,
            "ghosts": int(mach.nb.info[0]), "cpu_s_per_step": statistics.median(cpu)}
    return statistics.median(times), info


def memory_per_particle(n_side: int, steps: int) -> float:
    """Peak resident-set growth of a whole run (set-up, steps, dataset) per particle (bytes)."""
    from ..config import Numerics
    from ..twod import solver
    before = max(_current_rss(), 0)
    p = lattice(n_side)
    num = _numerics(n_side)
    num = Numerics(**{**num.to_dict(), "t_end": None})
    ds = solver.run_particles(p, num, steps * num.dt, threads=1, progress=False)
    assert ds.attrs["status"] == "ok", ds.attrs["failure"]
    return (_peak_rss() - before) / p.n


def bench_solver2d(repeats: int = 3, sizes=SIZES, threads=THREADS, out=print) -> list[dict]:
    """Time each size with each thread count; print a table; return the rows."""
    from ..twod import solver
    solver.warmup()
    rows = []
    for n, steps in sizes:
        n_side = int(round(math.sqrt(n)))
        for th in threads:
            sec, info = time_steps(n_side, steps, th, repeats if n < 10**6 else 1)
            rows.append({"bench": "solver2d", "n_particles": n_side ** 2, "threads": th,
                         "steps": steps, "s_per_step": sec,
                         "ns_per_particle_step": sec / n_side ** 2 * 1e9,
                         "cpu_ns_per_particle_step": info.pop("cpu_s_per_step") / n_side ** 2 * 1e9,
                         **info})
    n, steps = sizes[-1]
    mem = memory_per_particle(int(round(math.sqrt(n))), steps)
    for r in rows:
        r["peak_bytes_per_particle_largest"] = mem
    out(format_table(rows, mem))
    return rows


def format_table(rows: list[dict], mem: float) -> str:
    head = (f"{'particles':>10} {'threads':>7} {'steps':>5} {'ns/particle-step':>17} {'(CPU time)':>11} "
            f"{'rebuilds':>8} {'pairs/particle':>14}")
    lines = ["solver2d: periodic lattice, m-scheme, all dissipation on, kdk "
             f"(goal <= {GOAL_NS:g} ns on one thread, 2 threads >= 1.8x, <= 1 KB/particle)",
             head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['n_particles']:>10} {r['threads']:>7} {r['steps']:>5} "
                     f"{r['ns_per_particle_step']:>17.1f} {r['cpu_ns_per_particle_step']:>11.1f} "
                     f"{r['rebuilds']:>8} {r['pairs_per_particle']:>14.1f}")
    lines.append(f"peak memory of the largest run: {mem:.0f} bytes per particle")
    return "\n".join(lines)


def bench_skin(skins=(0.0, 0.05, 0.1, 0.2), n: int = 40_000, steps: int = 20, repeats: int = 3,
               out=print) -> list[dict]:
    """The rebuild policy: CPU ns per particle-step (one thread) for each neighbour-list skin
    (0: the list is rebuilt at every evaluation). Interleaved, median of ``repeats`` rounds."""
    from ..twod import solver
    solver.warmup()
    n_side = int(round(math.sqrt(n)))
    saved = solver.SKIN
    cpu = {s: [] for s in skins}
    info = {}
    try:
        for _ in range(repeats):
            for s in skins:
                solver.SKIN = s
                _, inf = time_steps(n_side, steps, 1, 1)
                cpu[s].append(inf.pop("cpu_s_per_step"))
                info[s] = inf
    finally:
        solver.SKIN = saved
    rows = [{"bench": "solver2d-skin", "skin": s, "n_particles": n_side ** 2,
             "cpu_ns_per_particle_step": statistics.median(cpu[s]) / n_side ** 2 * 1e9, **info[s]}
            for s in skins]
    out("\n".join([f"solver2d skin: {n_side ** 2} particles, one thread, {steps} steps",
                   f"{'skin':>6} {'CPU ns/particle-step':>21} {'rebuilds':>8} {'pairs/particle':>14}"] +
                  [f"{r['skin']:>6.2f} {r['cpu_ns_per_particle_step']:>21.1f} {r['rebuilds']:>8} "
                   f"{r['pairs_per_particle']:>14.1f}" for r in rows]))
    return rows
