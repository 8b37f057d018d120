"""The 2D solver's low-memory mode (``low_memory``, ``pipeline run --low-memory``): the neighbour
list keeps no kernel values and the passes compute each ``W`` again where they need it
(pipeline/sph2d/rates.py, ``_entry``, and the strength passes). It must change no bit of any
result: every comparison here is exact (no tolerance), so a recomputed value that differed
from the stored one in its last bit, or a pass that still read the empty array, would fail."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from _cli_helpers import cli
from _sph2d_helpers import lattice, random_set, warm
from pipeline.config import Numerics
from pipeline.twod.particles import Box
from pipeline.twod.solver import Machine, evaluate_rates, run_particles

ALL_ON = dict(alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.5)


@pytest.fixture(scope="module", autouse=True)
def _warm():
    warm()


def _machines(p, num):
    """The default machine and the low-memory one, each after one rate evaluation."""
    out = []
    for low in (False, True):
        mach = Machine(p, num, low_memory=low)
        assert mach.evaluate()[0] == 0
        out.append(mach)
    return out


@pytest.mark.parametrize("scheme,grad", [("m", "mean"), ("n", "mean"), ("v", "mean"),
                                         ("traditional", "mean"), ("traditional", "hbar"),
                                         ("traditional", "own")])
@pytest.mark.parametrize("sides", (("wall",) * 4, ("periodic",) * 4))
@pytest.mark.parametrize("rows", (0, 7))
def test_rates_are_the_same_bits_without_stored_kernel_values(scheme, grad, sides, rows):
    """Every rate of a random two-material set with a range of ``h`` (walls: ghosts, whose
    kernel values are always computed; periodic: images) is the same number in both modes,
    through the one pair buffer (``rows = 0``, runs up to 50,000 particles) and through blocks
    of rows (larger runs), and the low-memory list holds no kernel values at all."""
    from pipeline.sph2d import rates as R
    p = random_set(300, seed=5, box=Box(-0.05, 1.05, -0.05, 1.05, *sides), two_materials=True)
    stored, low = _machines(p, Numerics(scheme=scheme, gradient_average=grad, **ALL_ON))
    assert low.nb.w.shape[0] == 0 and stored.nb.w.shape[0] >= stored.nb.info[1]
    assert stored.nb.info[1] > 0 and (sides[0] != "wall" or stored.nb.info[0] > 0)
    if rows:
        for m in (stored, low):
            R.pass_force(m.params, m.stp, m.box, m.nb, m.wk, m.rt, m.n, rows)
    for name, a, b in zip(stored.rt._fields, stored.rt, low.rt):
        assert np.array_equal(a, b), name


@pytest.mark.parametrize("scheme,grad", [("m", "mean"), ("traditional", "hbar")])
@pytest.mark.parametrize("rows", (0, 7))
def test_rows_longer_than_a_kernel_chunk_give_the_same_bits(scheme, grad, rows):
    """The low-memory force pass computes its kernel values by chunks of
    ``KERNEL_CHUNK`` pairs of a row (pipeline/sph2d/rates.py, ``_kernel_chunk``): with wide
    kernels (``eta`` 2, traditional's own ``h`` as wide, rows of up to ~170 pairs of their own) a row spans three chunks, whose
    kernel values must meet the pairs they belong to, in the one pair buffer and in blocks."""
    from pipeline.sph2d import rates as R
    p = random_set(300, seed=5, box=Box(-0.05, 1.05, -0.05, 1.05, *("wall",) * 4), two_materials=True)
    p.h[:] *= 2.0 / 1.2  # traditional runs on the particles' own h: widened as eta is
    stored, low = _machines(p, Numerics(scheme=scheme, gradient_average=grad, eta=2.0, **ALL_ON))
    n = low.n
    own_pairs = np.diff(low.nb.start[: n + 1]) - np.diff(low.nb.lstart[: n + 1])
    assert own_pairs.max() > 2 * R.KERNEL_CHUNK  # the test's premise: rows of three chunks
    if rows:
        for m in (stored, low):
            R.pass_force(m.params, m.stp, m.box, m.nb, m.wk, m.rt, m.n, rows)
    for name, a, b in zip(stored.rt._fields, stored.rt, low.rt):
        assert np.array_equal(a, b), name


def test_a_run_with_rebuilds_is_the_same_bits():
    """A sheared walled lattice for 40 steps (several neighbour rebuilds, the low-memory list
    rebuilt without kernel values each time): every snapshot of every variable equal."""
    p = lattice(16, 12, box_sides=("wall",) * 4, vx=lambda x, y: 2.0 * (y - 0.4),
                vy=lambda x, y: 0.5 * np.sin(6.0 * x))
    num = Numerics(scheme="m", dt0=1e-3, snapshots=3, **ALL_ON)
    a = run_particles(p, num, 0.04, threads=1, progress=False)
    b = run_particles(p, num, 0.04, threads=1, progress=False, low_memory=True)
    assert a.attrs["status"] == b.attrs["status"] == "ok"
    assert a.attrs["neighbour_rebuilds"] >= 3  # the list was rebuilt during the run
    assert (a.attrs["low_memory"], b.attrs["low_memory"]) == (0, 1)
    for k in ("x", "y", "vx", "vy", "rho", "e", "P", "h"):
        assert np.array_equal(a[k].values, b[k].values), k


@pytest.mark.parametrize("art", (0.0, 0.3))
def test_strength_rates_are_the_same_bits(art):
    """The strength passes (the velocity gradient, the deviatoric force, the artificial stress)
    read the kernel values too: with random stress on both materials, every rate equal."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from test_strength2d import solid_sample  # noqa: E402
    p = solid_sample(seed=3)
    num = Numerics(scheme="m", artificial_stress=art, **ALL_ON)
    a = evaluate_rates(p, num, threads=1)
    b = evaluate_rates(p, num, threads=1, low_memory=True)
    assert set(a) == set(b) and "dSxx" in a
    for k in a:
        assert np.array_equal(a[k], b[k]), k


CASE = """cases:
  noh-low:
    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.6666666666666667}}
    regions:
      - {shape: disc, cx: 0.0, cy: 0.0, r: 0.3, material: gas, rho: 1.0, P: 1.0e-6, v_radial: -1.0}
    t_end: 0.02
    spacing: 0.025
    mass: 0.000625
"""


def test_the_command_line_runs_in_low_memory_to_the_same_file(tmp_path, cli_env):
    """``pipeline run --low-memory`` (2D) writes the same arrays as a run without it and says so
    in ``low_memory``; a 1D case refuses the flag in one line (exit 2, nothing written)."""
    import xarray as xr
    (tmp_path / "c.yaml").write_text(CASE)
    args = ("run", "noh-low", "--cases", tmp_path / "c.yaml", "--layout", "equal-spacing",
            "--snapshots", "2", "--threads", "1")
    for name, extra in (("a.nc", ("--low-memory",)), ("b.nc", ())):
        r = cli(*args, *extra, "--out", tmp_path / name, env=cli_env)
        assert r.returncode == 0, r.stderr
    with xr.open_dataset(tmp_path / "a.nc") as a, xr.open_dataset(tmp_path / "b.nc") as b:
        assert (int(a.attrs["low_memory"]), int(b.attrs["low_memory"])) == (1, 0)
        for k in ("x", "y", "vx", "vy", "rho", "e", "P"):
            assert np.array_equal(a[k].values, b[k].values), k
    r = cli("run", "test1", "--t-end", "0.002", "--low-memory", "--out", tmp_path / "c.nc", env=cli_env)
    assert r.returncode == 2 and not (tmp_path / "c.nc").exists()
    line = r.stderr.strip()
    assert "\n" not in line and "low_memory" in line and "allowed" in line, r.stderr


def test_the_memory_guard_counts_only_what_low_memory_frees():
    """``pipeline run``'s memory guard lowers a 2D run's estimate by ``MEMORY_KERNEL_VALUES`` per
    particle with ``low_memory``, no more than the kernel values a run really keeps (``Nbr.w``
    of a lattice's list: an estimate below the real peak would let a run through that the
    machine cannot hold); a 1D estimate is unchanged (its solver has no such option)."""
    from pipeline import cases, registry
    from pipeline.benchmarks.solver2d import lattice as bench_lattice
    from pipeline.twod import cost
    mach = Machine(bench_lattice(40), Numerics(scheme="m", **ALL_ON))
    assert mach.evaluate()[0] == 0
    assert mach.nb.w.nbytes / mach.n >= cost.MEMORY_KERNEL_VALUES
    two, one = cases.make_run("noh-2d"), cases.make_run("test1")
    n = registry.particle_count(two)
    saved = registry.memory_bytes(two) - registry.memory_bytes(two, low_memory=True)
    assert saved == pytest.approx(n * cost.MEMORY_KERNEL_VALUES, rel=1e-12)
    assert registry.memory_bytes(one, low_memory=True) == registry.memory_bytes(one)


STUDY = "name: lowmem\n" + CASE + """groups:
  - {case: noh-low, t_end: 0.02, fixed: {layout: equal-spacing, snapshots: 2}, axes: {scheme: [m]}}
  - {case: test1, t_end: 0.002, fixed: {layout: equal-spacing}, axes: {scheme: [m]}}
"""


@pytest.mark.slow
def test_a_sweep_runs_its_2d_runs_in_low_memory_and_counts_their_memory_so(tmp_path, cli_env):
    """``pipeline sweep --low-memory`` on a study with a 2D and a 1D run: the 2D run's file says
    ``low_memory`` and holds the arrays of the same configuration run without it; the 1D run
    ignores the flag. The memory check counts the mode: with ``--max-memory`` between the 2D
    run's two estimates, the study is refused without the flag and passes with it."""
    import xarray as xr
    from pipeline import registry
    from pipeline.config import RunConfig
    from pipeline.study import load_study
    from pipeline.twod.solver import run_case
    study = tmp_path / "lowmem.yaml"
    study.write_text(STUDY)
    two = next(s.config for s in load_study(study).runs() if s.config.case.dimension == 2)
    low, high = registry.memory_bytes(two, True), registry.memory_bytes(two)
    assert low < high
    limit = f"{(low + high) / 2:.0f}"  # bytes: the 2D run fits only in the low-memory mode
    refused = cli("sweep", study, "--out", tmp_path / "a", "--dry-run", "--max-memory", limit, env=cli_env)
    assert refused.returncode == 2 and "--low-memory" in refused.stderr, refused.stderr
    assert "\n" not in refused.stderr.strip()
    r = cli("sweep", study, "--out", tmp_path / "a", "--workers", 1, "--max-memory", limit, "--low-memory",
             env=cli_env)
    assert r.returncode == 0 and "2/2 runs ok" in r.stdout, r.stdout + r.stderr
    files = sorted((tmp_path / "a" / "runs").glob("*.nc"))
    assert len(files) == 2
    dims = {}
    for f in files:
        with xr.open_dataset(f) as ds:
            dims["y" in ds] = ds.load()
    assert int(dims[True].attrs["low_memory"]) == 1 and "low_memory" not in dims[False].attrs
    ref = run_case(RunConfig.from_json(dims[True].attrs["config"]), threads=1, progress=False)
    assert int(ref.attrs["low_memory"]) == 0
    for k in ("x", "y", "vx", "vy", "rho", "e", "P"):
        assert np.array_equal(dims[True][k].values, ref[k].values), k
