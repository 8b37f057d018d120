"""The 2D benchmark's command line and its A/B mode (``pipeline bench``): bad options are a
one-line error (exit 2), and the base revision is imported as its own renamed package."""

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
    (("--ab", "no-such-revision"), "--ab: got 'no-such-revision'"),
    (("--only", "solver2d", "--problems", "lattice-7"), "--problems: got 'lattice-7'"),
])
def test_bad_bench_options_are_one_line_errors(args, what):
    proc = _bench(*args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and what in lines[0], proc.stderr


def test_base_revision_is_a_renamed_package(tmp_path):
    """``HEAD``'s pipeline extracted under a new name imports on its own: none of its files
    imports the working tree's ``pipeline``, and its solver module lives in the scratch tree."""
    import importlib

    from pipeline.benchmarks import ab
    commit = ab.resolve("HEAD", repo=str(ROOT))
    pkg = ab.base_package(commit, repo=str(ROOT), cache_dir=str(tmp_path))
    try:
        solver = importlib.import_module(f"{pkg}.twod.solver")
        assert Path(solver.__file__).is_relative_to(tmp_path)
        for path in (tmp_path / "ab" / commit / pkg).rglob("*.py"):
            assert not ab._IMPORT.search(path.read_text()), path
    finally:
        sys.path.remove(str(tmp_path / "ab" / commit))
        for name in [m for m in sys.modules if m == pkg or m.startswith(pkg + ".")]:
            del sys.modules[name]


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
