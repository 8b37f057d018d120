"""Sweep throughput: runs per minute of a 40-run study on a local cluster of 1 and 2 workers.

The study (:func:`bench_study`) is test1 at ``refine = 2`` to ``t = 0.4`` (about 1100 particles
and 8000 steps, roughly a second per run on one core), over the four schemes, both layouts and
five ``alpha_p``: long enough per run that Dask's per-task overhead (milliseconds) does not
dominate, so the two-worker throughput measures how well the runs spread over the cores
(target: at least 1.8 times the one-worker throughput on two cores).

Timed from the first submission to the last result; cluster start-up and the per-worker Numba
warm-up are reported separately. Timings are noisy when other work shares the machine.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any, Sequence

from ..cluster import connect, disconnect
from ..io import iter_runs, open_run
from ..study import Study


def bench_study(n_runs: int = 40) -> Study:
    """The benchmark study: ``n_runs`` (a multiple of 8) runs of test1 at refine 2 to t = 0.4."""
    if n_runs % 8:
        raise ValueError("n_runs must be a multiple of 8 (4 schemes x 2 layouts x alpha_p values)")
    k = n_runs // 8
    return Study.from_dict({
        "name": "bench-sweep",
        "description": "sweep throughput benchmark",
        "case": "test1",
        "t_end": 0.4,
        "fixed": {"refine": 2},
        "axes": {
            "scheme": ["m", "n", "v", "traditional"],
            "layout": ["equal-mass", "equal-spacing"],
            "alpha_p": [round(0.25 * i, 6) for i in range(k)],
        },
    }, path="<bench_sweep>")


def bench_sweep(workers: Sequence[int] = (1, 2), n_runs: int = 40, printed: bool = True) -> list[dict[str, Any]]:
    """Throughput (runs per minute) of :func:`bench_study` with each number of workers."""
    from ..sweep import run_sweep

    study = bench_study(n_runs)
    rows: list[dict[str, Any]] = []
    for w in workers:
        with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
            t0 = time.perf_counter()
            client, cluster = connect(None, w)
            startup = time.perf_counter() - t0
            try:
                t1 = time.perf_counter()
                res = run_sweep(study, Path(tmp), client, progress="none", echo=lambda s: None)
                wall = time.perf_counter() - t1
            finally:
                disconnect(client, cluster)
            run_walls = [float(open_run(p).attrs["wall_time_s"]) for p in iter_runs(tmp)]
        rows.append({
            "workers": w, "runs": len(study.runs()), "ok": res.ok, "wall_s": wall,
            "runs_per_min": 60.0 * len(study.runs()) / wall,
            "mean_run_s": sum(run_walls) / len(run_walls) if run_walls else float("nan"),
            "startup_s": startup,
            # fraction of the workers' time spent inside runs: near 1 means the scheduling
            # overhead is negligible, and a speedup below the worker count comes from the runs
            # themselves getting slower (cores shared with other work)
            "busy": sum(run_walls) / (w * wall) if run_walls else float("nan"),
        })
    base = rows[0]["runs_per_min"] if rows else 1.0
    for r in rows:
        r["speedup"] = r["runs_per_min"] / base
    if printed:
        print(f"sweep throughput: {n_runs}-run study (test1, refine 2, t_end 0.4), local cluster")
        print(f"{'workers':>7} {'runs':>5} {'ok':>4} {'wall s':>8} {'runs/min':>9} {'speedup':>8} {'s/run':>7} {'busy':>5} {'start-up s':>11}")
        for r in rows:
            print(f"{r['workers']:>7} {r['runs']:>5} {r['ok']:>4} {r['wall_s']:>8.1f} {r['runs_per_min']:>9.1f} "
                  f"{r['speedup']:>8.2f} {r['mean_run_s']:>7.2f} {r['busy']:>5.2f} {r['startup_s']:>11.1f}")
    return rows


if __name__ == "__main__":  # pragma: no cover
    bench_sweep()
