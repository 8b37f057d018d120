"""2D solver pass by pass: ns per particle-step of each pass of a step, timed alone.

The whole-run figures of :mod:`.solver2d` are too coarse to see a change of a few per cent in
one pass. Here each pass of :mod:`pipeline.sph2d` runs alone, called from Python on the state
of a run, many times over:

- ``prepare`` (h, EOS, weights, checks), ``pass_density`` and ``pass_force``
  (:mod:`pipeline.sph2d.rates`), ``refresh_ghosts`` and ``list_valid``
  (:mod:`pipeline.sph2d.neighbours`): the passes of every rate evaluation, one per kdk step, so
  the time of one call is the pass's share of a step. They are called with the evaluation state
  of the step just taken (kdk: the positions and the predicted velocity, density, energy and
  ``h``), so that they recompute the rates the machine carries over, bit for bit (the passes'
  results do not depend on the thread count), and leave the run as it was;
- ``rebuild`` (wrap, re-sort, ghosts, list): its share of a step, the ns of one call times the
  rebuilds per step of the timed steps below. A rebuild re-sorts the state (not the carried
  rates), so it runs on a second machine of the same state, re-evaluated after each repeat's
  calls: the timed run keeps its list's age, and so its natural rebuild rate;
- ``advance``: whole steps (``Machine.advance``: the passes, a rebuild now and then, the kicks,
  the time-step choice, the diagnostics), a few in one call per repeat (at least
  :data:`MIN_STEPS` in all, over which the rebuilds per step are counted). So few steps hold one
  rebuild or none (a rebuild costs about half a step): each call's own rebuilds, at the
  repeat's rebuild time, are replaced by its steps' share at the rebuilds per step;
- ``sum``: the passes' sum (rebuild by its share) and ``rest``: ``advance`` less that sum (the
  kicks, the second ``prepare`` after each rebuild, ``copy_ghost_pc``, ``first_failure``, the
  time step, the diagnostics, the calls from Python; negative when a pass costs more alone).

Each problem (:mod:`.problems2d`; default :data:`DEFAULT_PROBLEMS`) is set up as
:class:`pipeline.twod.solver.Machine`, evaluated and advanced :data:`WARM_STEPS` steps. A
repeat times, for each thread count in turn (``numba.set_num_threads`` and the machine's
``Nbr.info[INFO_THREADS]``, the force pass's share of blocks per thread), each pass as the
median of :data:`CALLS` calls (:data:`REBUILD_CALLS` for the rebuild), then the steps. Reported:
the median over ``repeats`` (ns per particle-step: the time over the particles), ns per list
entry of the two rate passes (``Nbr.info[1] / n`` entries per particle: each entry one ordered
pair) and the 2-thread speed-up of each line, the median of each repeat's ratio (the thread
counts alternate within a repeat, as in :mod:`.solver2d`).

Not in ``pipeline bench``'s default set (``pipeline bench --only passes``): 57-63 s on the
default problems with 5 repeats on two cores, one of them busy with another process
(docs/solver.md, 2D speed). On a loaded machine absolute times are inflated, and the 2-thread
ones are mostly waits for a time slice (a parallel pass of a few ms waits for its slowest
thread); a speed claim is the ratio of an A/B run (:mod:`.ab`).
"""

from __future__ import annotations

import math
import statistics
import time
from typing import Callable

from . import problems2d as P2

THREADS = (1, 2)
DEFAULT_PROBLEMS = ("lattice-1e5", "noh-2d", "blast-2d")
PASSES = ("prepare", "refresh_ghosts", "pass_density", "pass_force", "list_valid", "rebuild")
#: the lines of each problem: the passes, their sum, the whole step and what is left of it
LINES = PASSES + ("sum", "advance", "rest")
#: the passes reported per list entry too
PER_ENTRY = ("pass_density", "pass_force")
#: calls per pass and repeat (their median is the repeat's time)
CALLS = 7
REBUILD_CALLS = 5
#: steps advanced before timing, and the fewest timed steps in all (the rebuilds per step)
WARM_STEPS = 2
MIN_STEPS = 20
#: about this many particle-steps per repeat and thread count in the timed steps
STEP_WORK = 200_000


def median_of_ratios(a: list[float], b: list[float]) -> float:
    """The median of ``a[k] / b[k]`` (the speed-up of ``b`` over ``a``, repeat by repeat); NaN
    where a line takes no time (the rebuild's share when the timed steps rebuild nothing)."""
    ratios = [x / y for x, y in zip(a, b) if y > 0.0]
    return statistics.median(ratios) if ratios else math.nan


def median_call(f: Callable[[], object], calls: int) -> float:
    """Median wall time (s) of ``calls`` calls of ``f``."""
    ts = []
    for _ in range(calls):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def steps_per_repeat(n: int, repeats: int, nthreads: int) -> int:
    """Timed steps per repeat and thread count: about :data:`STEP_WORK` particle-steps, and
    at least :data:`MIN_STEPS` in all."""
    return max(2, math.ceil(STEP_WORK / n), math.ceil(MIN_STEPS / (repeats * nthreads)))


def new_machine(prob: P2.Problem):
    """The problem's machine, evaluated and advanced :data:`WARM_STEPS` fixed steps."""
    from ..config import ConfigError, Numerics
    from ..sph2d import state as S
    from ..twod import solver
    num = Numerics(**prob.numerics)
    if num.integrator != "kdk":
        raise ConfigError(f"passes: {prob.name} runs {num.integrator!r}; allowed: kdk (one evaluation per step)")
    m = solver.Machine(prob.particles, num)
    if m.ss is not None:
        raise ConfigError(f"passes: {prob.name} has strength; allowed: problems without strength")
    m.ctl.iv[S.IV_NSTEPS] = m.ctl.iv[S.IV_TARGET_STEP] = 10**9  # no end: the steps are counted here
    _check(m, m.evaluate()[0], "evaluate")
    advance(m, WARM_STEPS)
    return m


def _check(m, status: int, what: str) -> None:
    from ..sph2d import state as S
    if status != S.OK:
        raise RuntimeError(f"passes: {what} failed with status {status} ({m.n} particles)")


def advance(m, steps: int) -> tuple[float, int]:
    """``(seconds, rebuilds)`` of ``steps`` steps of ``m`` in one call."""
    from ..sph2d import state as S
    r0 = int(m.nb.info[S.INFO_REBUILDS])
    t0 = time.perf_counter()
    m.advance(steps)
    wall = time.perf_counter() - t0
    _check(m, int(m.ctl.iv[S.IV_STATUS]), "advance")
    return wall, int(m.nb.info[S.INFO_REBUILDS]) - r0


def eval_state(m):
    """The evaluation state of ``m``'s last kdk step: its positions, the predicted rest."""
    from ..sph2d import state as S
    st, pred = m.st, m.pred
    return S.State(st.x, st.y, pred.vx, pred.vy, pred.rho, pred.e, pred.h)


def time_passes(m, threads: int, calls: int = CALLS) -> dict[str, float]:
    """Seconds per call of each pass but the rebuild on ``m`` (module docstring), which is
    left with the rates it carried."""
    from ..sph2d import integrate as I
    from ..sph2d import neighbours as NB
    from ..sph2d import rates as R
    from ..sph2d import state as S
    m.nb.info[S.INFO_THREADS] = threads  # as Machine.advance sets it: pass_force's blocks
    ev, n = eval_state(m), m.n
    if not NB.list_valid(m.params, m.box, ev, m.cst, m.nb):
        raise RuntimeError("passes: the list is not valid at the evaluation state")
    out = {
        "prepare": median_call(lambda: R.prepare(m.params, m.box, ev, m.cst, m.wk), calls),
        "refresh_ghosts": median_call(lambda: NB.refresh_ghosts(m.box, m.nb, m.wk, n), calls),
        "pass_density": median_call(lambda: R.pass_density(m.params, m.box, m.nb, m.wk, m.rt, n), calls),
        "pass_force": median_call(lambda: R.pass_force(m.params, m.stp, m.box, m.nb, m.wk, m.rt, n), calls),
        "list_valid": median_call(lambda: NB.list_valid(m.params, m.box, ev, m.cst, m.nb), calls),
    }
    I.hold(m.rt, m.cst.order, int(m.ctl.iv[S.IV_HELD]))  # as after every evaluation
    return out


def time_rebuild(mr, calls: int = REBUILD_CALLS) -> float:
    """Seconds per call of the rebuild on the spare machine ``mr``, re-evaluated after (a
    rebuild re-sorts the state, not the rates: the rates then match the new order)."""
    from ..sph2d import neighbours as NB

    def call() -> None:
        status, mr.nb, mr.wk = NB.rebuild(mr.params, mr.box, mr.st, mr.st, mr.pred, mr.cst, mr.nb, mr.wk)
        _check(mr, int(status), "rebuild")

    t = median_call(call, calls)
    _check(mr, mr.evaluate()[0], "evaluate")
    return t


def one_repeat(m, mr, threads, steps: int) -> dict[int, dict[str, float]]:
    """One repeat, the thread counts in turn: ``{threads: {pass: seconds per call}}``, with
    ``advance`` (seconds of the ``steps`` steps) and ``rebuilds`` (theirs)."""
    import numba
    times = {}
    for th in threads:
        numba.set_num_threads(th)
        t = time_passes(m, th)
        t["rebuild"] = time_rebuild(mr)
        t["advance"], t["rebuilds"] = advance(m, steps)
        times[th] = t
    return times


def step_ns(t: dict[str, float], n: int, steps: int, per_step: float) -> dict[str, float]:
    """One repeat's lines (ns per particle-step) from its seconds ``t`` (:func:`one_repeat`):
    the rebuild by its share, the steps' own rebuilds replaced by that share (module
    docstring), the sum and the rest."""
    ns = {p: t[p] / n * 1e9 for p in PASSES}
    rb_call = ns["rebuild"]
    ns["rebuild"] = rb_call * per_step
    ns["advance"] = (t["advance"] / n * 1e9 - t["rebuilds"] * rb_call) / steps + ns["rebuild"]
    ns["sum"] = sum(ns[p] for p in PASSES)
    ns["rest"] = ns["advance"] - ns["sum"]
    return ns


def bench_problem(name: str, repeats: int, threads) -> list[dict]:
    """The rows of one problem (one per line and thread count)."""
    from ..sph2d import state as S
    prob = P2.problem(name)
    m, mr = new_machine(prob), new_machine(prob)
    n = m.n
    steps = steps_per_repeat(n, repeats, len(threads))
    reps, entries = [], []
    for _ in range(repeats):
        entries.append(float(m.nb.info[S.INFO_NPAIRS]) / n)
        reps.append(one_repeat(m, mr, threads, steps))
    per_step = sum(t[th]["rebuilds"] for t in reps for th in threads) / (steps * repeats * len(threads))
    ns = {th: {line: [] for line in LINES} for th in threads}
    for times in reps:
        for th in threads:
            t = step_ns(times[th], n, steps, per_step)
            for line in LINES:
                ns[th][line].append(t[line])
    return summary_rows(name, n, statistics.median(entries), per_step, ns, threads)


def summary_rows(name: str, n: int, entries: float, per_step: float,
                 ns: dict[int, dict[str, list[float]]], threads) -> list[dict]:
    """The medians over the repeats (``ns[threads][line]``: ns per particle-step, one per
    repeat) as rows; the speed-up over ``threads[0]``, the median of the repeats' ratios."""
    rows = []
    for line in LINES:
        for th in threads:
            med = statistics.median(ns[th][line])
            base = ns[threads[0]][line]
            rows.append({"bench": "passes2d", "problem": name, "n_particles": n, "pass": line,
                         "threads": th, "ns_per_particle_step": med,
                         "ns_per_entry": med / entries if line in PER_ENTRY else None,
                         "entries_per_particle": entries, "rebuilds_per_step": per_step,
                         "speedup": (median_of_ratios(base, ns[th][line])
                                     if line != "rest" else math.nan)})
    return rows


def bench_passes2d(repeats: int = 5, problems=None, threads=THREADS, out=print) -> list[dict]:
    """Time each pass of each problem with each thread count; print a table; return the rows."""
    import numba

    from ..twod import solver
    solver.warmup()
    old = numba.get_num_threads()
    rows = []
    try:
        for name in problems or DEFAULT_PROBLEMS:
            rows += bench_problem(name, repeats, tuple(threads))
    finally:
        numba.set_num_threads(old)
    out(format_table(rows, repeats))
    return rows


def _cell(v: float | None, width: int, digits: int = 1) -> str:
    return f"{'-':>{width}}" if v is None or not math.isfinite(v) else f"{v:>{width}.{digits}f}"


def format_table(rows: list[dict], repeats: int) -> str:
    """One line per problem and pass: ns per particle-step for each thread count, ns per list
    entry (the first thread count) and the last thread count's speed-up over the first."""
    threads = list(dict.fromkeys(r["threads"] for r in rows))
    t0, t1 = threads[0], threads[-1]
    head = (f"{'problem':>12} {'particles':>9} {'entries':>7} {'rb/step':>7} {'pass':<14} "
            + " ".join(f"{f'ns {th} thr':>9}" for th in threads)
            + f" {'ns/entry':>8} {f'{t1} thr / {t0}':>9}")
    lines = [f"passes2d: each pass of a 2D step alone (m-scheme, all dissipation on, kdk, fixed step), "
             f"ns per particle-step, median of {repeats} repeats (each the median of {CALLS} calls, "
             f"rebuild {REBUILD_CALLS}; advance: whole steps)", head, "-" * len(head)]
    by = {}
    for r in rows:
        by.setdefault((r["problem"], r["pass"]), {})[r["threads"]] = r
    for (problem, line), per in by.items():
        r0, r1 = per[t0], per[t1]
        lines.append(f"{problem:>12} {r0['n_particles']:>9} {r0['entries_per_particle']:>7.1f} "
                     f"{r0['rebuilds_per_step']:>7.3f} {line:<14} "
                     + " ".join(_cell(per[th]["ns_per_particle_step"], 9) for th in threads)
                     + f" {_cell(r0['ns_per_entry'], 8, 2)} {_cell(r1['speedup'], 9, 2)}")
    lines.append("entries: list entries per particle (ordered pairs); rb/step: rebuilds per step; "
                 "rebuild: ns per call x rb/step; sum: the passes; advance: a whole step; rest: "
                 f"advance - sum; ns/entry: at {t0} thread(s); {t1} thr / {t0}: the median over the "
                 "repeats of each repeat's ratio, the thread counts alternated within each repeat")
    return "\n".join(lines)
