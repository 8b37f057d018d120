"""Exact-solution speed: time to solve and sample each paper case at 5601 points.

"Cold" means no cached tracker or solution (:func:`pipeline.exact.solve_case` with
``cached=False``: every Riemann problem, isentrope ODE and wave interaction is recomputed);
``valid_until`` (tracking every interaction up to the first without a closed form) is timed
separately, also cold. Numba compilation is excluded (one warm-up solve first, which also loads the on-disk cache),
and reported separately as ``first_call_s`` of the first row. Target: < 0.5 s per case.
Timings are medians over ``repeats`` on one core and are noisy on a shared machine.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from ..config import EXACT_POINTS

#: the paper's cases and the mach ratios it ran (test1: Figs. 1-2 at 2, Fig. 3 at 0.5)
PAPER_CASES: tuple[tuple[str, float | None], ...] = (
    ("test1", None),
    ("test1", 0.5),
    ("test2", None),
    ("test2-price", None),
    ("test3", None),
)
TARGET_S = 0.5


def _solve_and_sample(case, t: float, points: int):
    from ..exact import solve_case

    sol = solve_case(case, t, cached=False)
    xl, xr = sol.domain
    sol.sample(np.linspace(xl, xr, points))
    return sol


def bench_exact(repeats: int = 5, points: int = EXACT_POINTS, verbose: bool = True) -> list[dict[str, Any]]:
    """Median wall time to solve (cold) and sample each paper case at ``points`` points."""
    from ..cases import make_run

    rows: list[dict[str, Any]] = []
    first = None
    for name, ratio in PAPER_CASES:
        run = make_run(name, mach_ratio=ratio)
        t = run.t_end
        if first is None:
            t0 = time.perf_counter()
            _solve_and_sample(run.case, t, points)  # warm-up: Numba loads or compiles here
            first = time.perf_counter() - t0
        times = []
        sol = None
        for _ in range(max(1, int(repeats))):
            t0 = time.perf_counter()
            sol = _solve_and_sample(run.case, t, points)
            times.append(time.perf_counter() - t0)
        med = statistics.median(times)
        # valid_until: tracking every interaction up to the first without a closed form
        from ..exact.tracking import Tracker

        vt = []
        for _ in range(max(1, int(repeats))):
            t0 = time.perf_counter()
            vu = Tracker(run.case).valid_until()
            vt.append(time.perf_counter() - t0)
        rows.append({
            "case": name,
            "mach_ratio": run.numerics.mach_ratio,
            "t": t,
            "points": points,
            "median_s": med,
            "min_s": min(times),
            "max_s": max(times),
            "events": len(sol.events),
            "valid_until": vu,
            "valid_until_median_s": statistics.median(vt),
            "target_s": TARGET_S,
            "ok": med < TARGET_S,
        })
    rows[0]["first_call_s"] = first
    if verbose:
        print(f"exact solutions: solve (cold, no cache) + sample at {points} points, median of {repeats}")
        print(f"{'case':<12} {'Ma':>5} {'t':>6} {'events':>6} {'median s':>10} {'min s':>9} {'max s':>9}  "
              f"{'valid_until':>11} {'(s)':>8}  target < {TARGET_S} s")
        for r in rows:
            ma = "" if r["mach_ratio"] is None else f"{r['mach_ratio']:g}"
            print(f"{r['case']:<12} {ma:>5} {r['t']:>6g} {r['events']:>6d} {r['median_s']:>10.4f} "
                  f"{r['min_s']:>9.4f} {r['max_s']:>9.4f}  {r['valid_until']:>11.6g} {r['valid_until_median_s']:>8.4f}  "
                  f"{'ok' if r['ok'] else 'SLOW'}")
        print(f"(first call in this process, including Numba cache load / compilation: {first:.3f} s)")
    return rows
