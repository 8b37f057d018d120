"""Solver speed: ns per particle-step for each scheme (the target is <= 150 ns for the m-scheme).

Setup: test1, equal-spacing layout, all dissipation on (``alpha_p = 0.3``, ``alpha_v = 1``,
``beta_v = 2``, ``alpha_e = 0.5``), kdk integrator, two snapshots. Two sizes:

- refine 1: 560 particles, the full run (4000 steps);
- refine 64: 35840 particles, 200 steps.

The time is the wall time of :func:`pipeline.oned.solver.run_case` (particle set-up, the chunked
time loop and the dataset construction included), divided by particles x steps; the median
over ``repeats`` after one warm-up run of the same configuration. One core (no threads). The
process CPU time is reported beside it: on a shared, loaded machine it is the steadier figure.

Variants (m-scheme, same sizes; :func:`bench_variants`), timed interleaved in one session
(A B C D A B C D ...) so that their ratios are comparable on a noisy machine: ``fixed`` (the
above), ``cfl`` (``timestep: cfl``: the step chosen every step; its cost is the difference per
particle-step, the rate evaluation being the same), ``walls`` (walls at both ends: ghosts) and
``periodic`` (periodic ends). The cfl run takes its own number of steps (``n_steps``).
"""

from __future__ import annotations

import statistics
import time

from ..config import SCHEMES
SIZES = ((1, None), (64, 200))  # (refine, steps or None for the full run)
TARGET_NS = 150.0


def _config(scheme: str, refine: int, steps: int | None):
    from ..cases import make_run

    opts = dict(layout="equal-spacing", scheme=scheme, alpha_p=0.3, alpha_v=1.0, beta_v=2.0,
                alpha_e=0.5, refine=refine, snapshots=2, integrator="kdk")
    cfg = make_run("test1", **opts)
    if steps is not None:
        cfg = make_run("test1", t_end=steps * cfg.numerics.dt, **opts)
    return cfg


def bench_solver(repeats: int = 5, schemes=SCHEMES, sizes=SIZES, out=print) -> list[dict]:
    """Time each scheme at each size; print a table; return the rows."""
    from ..oned.solver import run_case, step_plan, warmup

    warmup()
    rows = []
    for refine, steps in sizes:
        for scheme in schemes:
            cfg = _config(scheme, refine, steps)
            nsteps = step_plan(cfg.t_end, cfg.numerics.dt, 2)[0]
            ds = run_case(cfg, progress=False)  # warm-up of this size (allocation, caches)
            n = int(ds.attrs["n_particles"])
            times, cpu = [], []
            for _ in range(max(1, int(repeats))):
                t0, c0 = time.perf_counter(), time.process_time()
                ds = run_case(cfg, progress=False)
                times.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            med = statistics.median(times)
            rows.append({
                "bench": "solver", "case": "test1", "layout": "equal-spacing", "scheme": scheme,
                "refine": refine, "n_particles": n, "steps": nsteps, "repeats": len(times),
                "median_s": med, "min_s": min(times),
                "ns_per_particle_step": med / (n * nsteps) * 1e9,
                "cpu_ns_per_particle_step": statistics.median(cpu) / (n * nsteps) * 1e9,
                "status": ds.attrs["status"],
            })
    out(format_table(rows))
    return rows + bench_variants(repeats, sizes, out=out)


VARIANTS = ("fixed", "cfl", "walls", "periodic")


def _variant(cfg, variant: str):
    import dataclasses

    if variant == "cfl":
        return dataclasses.replace(cfg, numerics=dataclasses.replace(cfg.numerics, timestep="cfl"))
    ends = {"walls": ("wall", "wall"), "periodic": ("periodic", "periodic")}.get(variant)
    if ends is None:
        return cfg
    return dataclasses.replace(cfg, case=dataclasses.replace(cfg.case, boundaries=ends))


def bench_variants(repeats: int = 5, sizes=SIZES, variants=VARIANTS, out=print) -> list[dict]:
    """m-scheme: ``fixed``, ``cfl``, ``walls``, ``periodic`` timed interleaved; print and return
    the rows (``ratio``: the variant's median ns per particle-step over ``fixed``'s)."""
    from ..oned.solver import run_case, warmup

    warmup()
    rows = []
    for refine, steps in sizes:
        cfgs = {v: _variant(_config("m", refine, steps), v) for v in variants}
        for cfg in cfgs.values():
            run_case(cfg, progress=False)  # warm-up
        wall = {v: [] for v in variants}
        cpu = {v: [] for v in variants}
        work = {}
        for _ in range(max(1, int(repeats))):
            for v, cfg in cfgs.items():
                t0, c0 = time.perf_counter(), time.process_time()
                ds = run_case(cfg, progress=False)
                wall[v].append(time.perf_counter() - t0)
                cpu[v].append(time.process_time() - c0)
                work[v] = (int(ds.attrs["n_particles"]), int(ds.attrs["n_steps"]), ds.attrs["status"])
        for v in variants:
            n, nsteps, status = work[v]
            rows.append({"bench": "solver-variant", "variant": v, "scheme": "m", "refine": refine,
                         "n_particles": n, "steps": nsteps, "repeats": len(wall[v]),
                         "median_s": statistics.median(wall[v]),
                         "ns_per_particle_step": statistics.median(wall[v]) / (n * nsteps) * 1e9,
                         "cpu_ns_per_particle_step": statistics.median(cpu[v]) / (n * nsteps) * 1e9,
                         "status": status})
        base = next(r for r in rows if r["variant"] == "fixed" and r["refine"] == refine)
        for r in rows:
            if r["refine"] == refine:
                r["ratio"] = r["cpu_ns_per_particle_step"] / base["cpu_ns_per_particle_step"]
    out(format_variants(rows))
    return rows


def format_variants(rows: list[dict]) -> str:
    head = (f"{'variant':<9} {'refine':>6} {'particles':>9} {'steps':>6} {'median s':>9} "
            f"{'ns/particle-step':>17} {'(CPU time)':>11} {'/ fixed':>8}")
    lines = ["solver variants: test1 equal-spacing, m, all dissipation on, kdk, interleaved",
             head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['variant']:<9} {r['refine']:>6} {r['n_particles']:>9} {r['steps']:>6} "
                     f"{r['median_s']:>9.3f} {r['ns_per_particle_step']:>17.1f} "
                     f"{r['cpu_ns_per_particle_step']:>11.1f} {r['ratio']:>8.3f}")
    return "\n".join(lines)


def format_table(rows: list[dict]) -> str:
    head = (f"{'scheme':<12} {'refine':>6} {'particles':>9} {'steps':>6} {'median s':>9} "
            f"{'ns/particle-step':>17} {'(CPU time)':>11}")
    lines = ["solver: test1 equal-spacing, all dissipation on, kdk, one core "
             f"(target <= {TARGET_NS:g} ns for m)", head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['scheme']:<12} {r['refine']:>6} {r['n_particles']:>9} {r['steps']:>6} "
                     f"{r['median_s']:>9.3f} {r['ns_per_particle_step']:>17.1f} "
                     f"{r['cpu_ns_per_particle_step']:>11.1f}")
    return "\n".join(lines)
