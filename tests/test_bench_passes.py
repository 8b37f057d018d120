"""The per-pass 2D benchmark (``pipeline bench --only passes``, :mod:`pipeline.benchmarks.passes2d`):
its table through the command line, its pure helpers, and the machine it times left as it was.
No speed is asserted: only what the figures must satisfy whatever the machine's load."""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from pipeline.benchmarks import passes2d as PB

ROOT = Path(__file__).resolve().parents[1]


def _table(stdout: str, problem: str) -> dict[str, list[str]]:
    """``{line: fields}`` of one problem's lines of the printed table."""
    rows = {}
    for line in stdout.splitlines():
        f = line.split()
        if f and f[0] == problem:
            rows[f[4]] = f
    return rows


def test_passes_table_through_the_command_line():
    """lattice-1e4, one repeat (about 5 s warm; a fresh Numba cache compiles first)."""
    proc = subprocess.run([sys.executable, "-m", "pipeline", "bench", "--only", "passes",
                           "--problems", "lattice-1e4", "--repeats", "1"], cwd=ROOT,
                          env=dict(os.environ), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("passes2d: "), proc.stdout
    rows = _table(proc.stdout, "lattice-1e4")
    assert list(rows) == list(PB.LINES), proc.stdout
    head = next(line for line in proc.stdout.splitlines() if line.split()[:1] == ["problem"])
    assert "ns 1 thr" in head and "ns 2 thr" in head and "2 thr / 1" in head
    ns = {k: (float(f[5]), float(f[6])) for k, f in rows.items()}
    for line, (t1, t2) in ns.items():
        assert math.isfinite(t1) and math.isfinite(t2), (line, proc.stdout)
        if line != "rest":  # the rest is a difference: negative when a pass costs more alone
            assert t1 > 0 and t2 > 0, (line, proc.stdout)
    # No relation between the times is asserted (the sum of the passes against the whole step):
    # beside another test process on two cores, a single repeat's sum was 1.5x its step.
    for line in ("pass_density", "pass_force"):
        assert float(rows[line][7]) > 0, proc.stdout  # ns per entry
    # List entries per particle on the lattice (spacing d, h = eta d = 1.2 d): every pair
    # within the kernel's support q_max h = 3.6 d must be listed, the 36 other sites of the
    # square lattice within 3.6 d; the list holds the pairs within q_max (1 + skin) h = 3.96 d,
    # 44 other sites on the undeformed lattice, and a smoothly compressed lattice keeps about
    # the disc's pi 3.96^2 = 49.3 (h follows rho^-1/2): 10 % above that is the most.
    entries = float(rows["prepare"][2])
    assert 36.0 <= entries <= 1.1 * math.pi * 3.96 ** 2, proc.stdout
    rb = float(rows["rebuild"][3])
    assert 0.0 < rb <= 1.0, proc.stdout  # rebuilds per step: some in 20 steps, at most one each


def test_median_of_ratios_pairs_the_repeats():
    # per-repeat ratios 2, 1, 4: median 2, where the ratio of the medians is 3 / 1 = 3
    assert PB.median_of_ratios([2.0, 3.0, 4.0], [1.0, 3.0, 1.0]) == 2.0


def test_a_line_that_takes_no_time_has_no_speed_up():
    """The rebuild's share is 0 when the timed steps rebuild nothing (the 1e5 lattice at rest):
    its speed-up is NaN, printed as '-', not a ZeroDivisionError that lost the whole table; a
    repeat that took no time is left out of the others' median."""
    assert math.isnan(PB.median_of_ratios([0.0, 0.0], [0.0, 0.0]))
    assert PB.median_of_ratios([2.0, 3.0, 4.0], [1.0, 0.0, 1.0]) == 3.0  # ratios 2 and 4
    assert "-" in PB._cell(PB.median_of_ratios([0.0], [0.0]), 6)


def test_steps_per_repeat_reach_the_rebuild_count_and_the_work():
    assert PB.steps_per_repeat(100_000, 5, 2) == 2
    assert PB.steps_per_repeat(100_000, 1, 2) == 10  # at least MIN_STEPS in all
    assert PB.steps_per_repeat(10_000, 5, 2) == 20  # STEP_WORK particle-steps per call
    assert PB.steps_per_repeat(10**6, 5, 2) == 2


def test_step_ns_replaces_the_steps_own_rebuilds_by_their_share():
    n, steps = 1000, 4
    t = {p: 1e-6 for p in PB.PASSES}  # 1 ns per particle each
    t["rebuild"] = 100e-6  # 100 ns per particle per call
    t["advance"], t["rebuilds"] = 4 * 50e-6 + 100e-6, 1  # four steps of 50 ns, one rebuild
    ns = PB.step_ns(t, n, steps, per_step=0.5)
    assert math.isclose(ns["rebuild"], 50.0)
    assert math.isclose(ns["advance"], 50.0 + 50.0)  # the steps without it plus its share
    assert math.isclose(ns["sum"], 5.0 + 50.0)
    assert math.isclose(ns["rest"], ns["advance"] - ns["sum"])


def _rows(threads=(1, 2)):
    ns = {th: {line: [10.0 * th, 12.0 * th, 11.0 * th] for line in PB.LINES} for th in threads}
    ns[threads[0]]["pass_force"] = [100.0, 120.0, 110.0]
    if len(threads) > 1:
        ns[threads[1]]["pass_force"] = [50.0, 80.0, 44.0]  # ratios 2, 1.5, 2.5
    return PB.summary_rows("lattice-1e4", 10_000, 44.0, 0.25, ns, threads)


def test_summary_rows_and_table():
    rows = _rows()
    assert len(rows) == 2 * len(PB.LINES)
    force = {r["threads"]: r for r in rows if r["pass"] == "pass_force"}
    assert force[1]["ns_per_particle_step"] == 110.0 and force[1]["ns_per_entry"] == 2.5
    assert force[2]["speedup"] == 2.0 and force[1]["speedup"] == 1.0
    assert all(r["ns_per_entry"] is None for r in rows if r["pass"] not in PB.PER_ENTRY)
    text = PB.format_table(rows, repeats=3)
    lines = text.splitlines()
    assert lines[0].startswith("passes2d: ") and "median of 3 repeats" in lines[0]
    table = _table(text, "lattice-1e4")
    assert list(table) == list(PB.LINES)
    assert table["pass_force"][5:] == ["110.0", "50.0", "2.50", "2.00"]
    assert table["rest"][-1] == "-" and table["prepare"][-2] == "-"
    one = _table(PB.format_table(_rows((1,)), repeats=3), "lattice-1e4")
    assert one["pass_force"][5:] == ["110.0", "2.50", "1.00"]


def test_passes_alone_leave_the_machine_as_it_was():
    """The passes timed alone recompute the rates the machine carries, bit for bit, and the run
    goes on exactly as one never interrupted (a 20 x 20 lattice)."""
    from pipeline.benchmarks import problems2d as P2
    prob = P2.lattice_problem(400, 10)
    m, twin = PB.new_machine(prob), PB.new_machine(prob)
    rates = {k: v.copy() for k, v in m.rt._asdict().items()}
    PB.time_passes(m, 1, calls=2)
    for k, v in m.rt._asdict().items():
        assert np.array_equal(v, rates[k], equal_nan=True), k
    PB.advance(m, 3)
    PB.advance(twin, 3)
    for k in m.st._fields:
        assert np.array_equal(getattr(m.st, k), getattr(twin.st, k)), k


def test_the_rebuild_alone_leaves_its_machine_with_the_rates_of_its_state():
    """A rebuild re-sorts the state, not the rates: after the rebuilds timed alone the spare
    machine's rates are those of a fresh machine of its state, particle by particle."""
    from dataclasses import replace

    from pipeline.benchmarks import problems2d as P2
    from pipeline.config import Numerics
    from pipeline.twod.solver import Machine
    prob = P2.lattice_problem(400, 10)
    mr = PB.new_machine(prob)
    order = mr.cst.order.copy()
    PB.time_rebuild(mr, calls=2)
    assert (mr.cst.order != order).any()  # two steps on, the sort moves particles
    p = replace(prob.particles, **{k: mr.in_particle_order(getattr(mr.st, k)) for k in mr.st._fields})
    fresh = Machine(p, Numerics(**prob.numerics))
    fresh.evaluate()
    for k in ("drho", "dvx", "dvy", "de", "om"):
        a, b = mr.in_particle_order(getattr(mr.rt, k)), fresh.in_particle_order(getattr(fresh.rt, k))
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max()), k
