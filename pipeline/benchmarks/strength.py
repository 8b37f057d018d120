"""Cost of strength: ns per particle-step with and without the strength terms.

Setup: ``ep-piston`` at refine 4 (2400 particles), 300 fixed steps of ``dt0 = 5e-4`` (the
longitudinal CFL step is ~1.4e-3), kdk, alpha_p 0.3, for each scheme; the same case with the
material's ``strength`` removed (a fluid: the solver then skips every strength phase) as the
reference. Timed interleaved (strength, fluid, strength, fluid, ...) in one session so that the
ratio is comparable on a noisy machine; medians over ``repeats`` of the wall time of
:func:`pipeline.oned.solver.run_case` divided by particles x steps, after one warm-up run each.
The strength terms' cost per particle-step is the difference.
"""

from __future__ import annotations

import copy
import statistics
import time

from ..config import SCHEMES

REFINE, STEPS, DT0 = 4, 300, 5e-4


def _configs(scheme: str):
    from ..cases import builtin, make_run

    solid = copy.deepcopy(builtin()["ep-piston"])
    fluid = copy.deepcopy(solid)
    for mat in fluid["materials"].values():
        mat.pop("strength", None)
    opts = dict(scheme=scheme, refine=REFINE, dt0=DT0, t_end=STEPS * DT0 / REFINE, snapshots=2)
    return (make_run("s", extra={"s": solid}, **opts), make_run("f", extra={"f": fluid}, **opts))


def bench_strength(repeats: int = 5, schemes=SCHEMES, out=print) -> list[dict]:
    """Time each scheme with and without strength; print a table; return the rows."""
    from ..oned.solver import run_case, warmup

    warmup()
    rows = []
    out(f"{'scheme':12s} {'strength ns':>12s} {'fluid ns':>10s} {'ratio':>7s} {'strength terms ns':>18s}  (per particle-step)")
    for scheme in schemes:
        cfgs = _configs(scheme)
        times: dict[int, list[float]] = {0: [], 1: []}
        n = steps = 0
        for k, cfg in enumerate(cfgs):
            ds = run_case(cfg, progress=False)  # warm-up of this configuration
            n, steps = int(ds.attrs["n_particles"]), int(ds.attrs["n_steps"])
        for _ in range(max(1, int(repeats))):
            for k, cfg in enumerate(cfgs):
                t0 = time.perf_counter()
                run_case(cfg, progress=False)
                times[k].append(time.perf_counter() - t0)
        s, f = (statistics.median(times[k]) / (n * steps) * 1e9 for k in (0, 1))
        rows.append({"scheme": scheme, "n_particles": n, "steps": steps, "strength_ns": s,
                     "fluid_ns": f, "ratio": s / f, "strength_terms_ns": s - f})
        out(f"{scheme:12s} {s:12.0f} {f:10.0f} {s / f:7.3f} {s - f:18.0f}")
    return rows
