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
