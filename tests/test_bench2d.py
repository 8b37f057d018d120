"""The 2D benchmark's command line and its problems in the A/B mode (``pipeline bench``): bad
options are a one-line error (exit 2); the A/B workers read the prepared states from files."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _bench(*args):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "pipeline", "bench", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("args, what", [
    (("--only", "solver2d", "--problems", "lattice-7"), "--problems: got 'lattice-7'"),
    (("--only", "passes", "--problems", "lattice-1e5,lattice-7"), "--problems: got 'lattice-7'"),
    (("--only", "passes,nope"), "--only: got 'nope'"),
    (("--ab", "HEAD", "--workloads", "2d-blast,2d-nope"), "workload: got '2d-nope'"),
])
def test_bad_bench_options_are_one_line_errors(args, what):
    proc = _bench(*args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and what in lines[0], proc.stderr


def test_problem_workloads_read_the_prepared_state(tmp_path):
    """The A/B mode's 2D-problem workloads: the worker source names the state file the working
    tree wrote (a lattice here: no preparation run), its fixed step and the thread count."""
    from pipeline.benchmarks import ab
    (src,) = ab.problem_workloads(["2d-lattice-1e4", "1d-m"], str(tmp_path)).values()
    path = tmp_path / "lattice-1e4.npz"
    assert src.startswith(f"run_state({str(path)!r}, ") and src.endswith(", 40, 1)")
    with np.load(path) as a:
        assert a["x"].shape == (10_000,) and list(a["sides"]) == ["periodic"] * 4
    (low,) = ab.problem_workloads(["2d-lattice-1e5-lm"], str(tmp_path)).values()
    assert low.endswith(", 1, True)")  # the low-memory workload asks for the mode


def test_blast_problem_puts_its_energy_in_the_disc():
    """The blast's initial state: a walled unit box, gas at rest, energy 1 in the hot disc and
    the ambient pressure 1e-4 elsewhere (so that the hot centre empties)."""
    from pipeline.benchmarks.problems2d import blast_particles
    p = blast_particles()
    hot = np.hypot(p.x, p.y) <= 0.03
    assert p.n == 10_000 and hot.sum() > 20
    assert p.box.boundaries() == {s: "wall" for s in ("left", "right", "bottom", "top")}
    # within round-off of the sum (e = E / sum m in the disc)
    assert abs(np.sum(p.m[hot] * p.e[hot]) - 1.0) < 1e-12
    assert np.allclose(p.e[~hot] * (5.0 / 3.0 - 1.0) * p.rho[~hot], 1e-4, rtol=1e-12)
    assert not p.vx.any() and not p.vy.any()


def test_the_solver_table_shows_the_low_memory_rows_and_both_peaks():
    """``make bench``'s 2D table: a low-memory row is named as such, its per-step ratio to the
    default is printed per thread count, and the peak memory line gives both modes."""
    from pipeline.benchmarks.solver2d import format_table
    base = {"problem": "lattice-1e5", "n_particles": 100_000, "h_range": 1.0, "steps": 12,
            "ns_per_particle_step": 2000.0, "cpu_ns_per_particle_step": 2000.0,
            "setup_ns_per_particle": 100.0, "step_ns_per_particle": 1500.0,
            "entries_per_particle": 44.0, "ns_per_pair": 34.1, "speedup": 1.0, "vs_default": 1.0}
    rows = [dict(base, threads=1, low_memory=False), dict(base, threads=1, low_memory=True, vs_default=1.123)]
    text = format_table(rows, (1330.0, 967.0), 10**6)
    assert sum("lattice-1e5 low-mem" in line for line in text.splitlines()) == 2  # its row and its ratio
    assert "1 thread(s): 1.123" in text
    assert "1330 bytes per particle, 967 with low_memory" in text
