"""The 2D time loop: threads, checkpoint and restart, the CFL step, snapshot times, the Run
dataset, failures, conservation over a run."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from _sph2d_helpers import GAMMA, lattice, random_set, warm
from pipeline.config import Numerics
from pipeline.twod import checkpoint as ckpt
from pipeline.twod import solver
from pipeline.twod.particles import Box

ARRAYS = ("x", "y", "vx", "vy", "rho", "P", "e", "h", "momentum_x", "momentum_y",
          "angular_momentum", "total_energy", "dt_step", "time", "diag_time")


@pytest.fixture(scope="module", autouse=True)
def _warm():
    warm()


def _wavy():
    """A periodic-in-x, walled-in-y lattice with a compressive velocity field (rebuilds and
    ghosts change along the run)."""
    return lattice(16, 12, box_sides=("periodic", "periodic", "wall", "wall"),
                   vx=lambda x, y: 0.3 * np.sin(2 * np.pi * x), vy=lambda x, y: 0.2 * np.sin(2 * np.pi * y / 0.75))


def _same(a, b):
    for k in ARRAYS:
        assert np.array_equal(a[k].values, b[k].values), k


def test_thread_count_does_not_change_the_result():
    """1 and 2 threads give bit-identical datasets (each particle sums its row in a fixed order)."""
    p = _wavy()
    num = Numerics(scheme="n", timestep="cfl", cfl=0.05, alpha_e=0.5, snapshots=3)
    a = solver.run_particles(p, num, 0.1, threads=1, progress=False)
    b = solver.run_particles(p, num, 0.1, threads=2, progress=False)
    assert a.attrs["status"] == b.attrs["status"] == "ok"
    assert a.attrs["neighbour_rebuilds"] >= 3 and a.attrs["n_steps"] >= 15
    _same(a, b)
    assert (a.attrs["threads"], b.attrs["threads"]) == (1, 2)


class _Interrupt(Exception):
    pass


@pytest.mark.parametrize("integrator", ("kdk", "paper"))
def test_checkpoint_restart_is_bit_identical(tmp_path, integrator):
    """A run interrupted after its second snapshot and started again with the same checkpoint
    directory resumes from the checkpoint; its dataset equals the uninterrupted run's bit for
    bit, and the checkpoint is removed on completion."""
    p = _wavy()
    num = Numerics(scheme="m", integrator=integrator, timestep="cfl", cfl=0.05, alpha_e=0.5, snapshots=5)
    whole = solver.run_particles(p, num, 0.06, threads=1, progress=False)
    calls = []

    def stop(t, t_end):
        calls.append(t)
        if len(calls) == 2:
            raise _Interrupt

    with pytest.raises(_Interrupt):
        solver.run_particles(p, num, 0.06, threads=1, checkpoint_dir=tmp_path, checkpoint=True, progress=stop)
    files = list(tmp_path.glob("*.ckpt.npz"))
    assert len(files) == 1
    key = solver.particles_key(p, num, 0.06)
    arrays, meta = ckpt.load(files[0], key)
    assert meta["next"] == 3 and len(meta["times"]) == 3
    assert 0 < arrays["iv"][0] < whole.attrs["n_steps"]  # stopped part-way
    resumed = solver.run_particles(p, num, 0.06, threads=1, checkpoint_dir=tmp_path, checkpoint=True, progress=False)
    _same(whole, resumed)
    assert not list(tmp_path.glob("*.ckpt.npz"))


def test_cfl_step_is_the_formula():
    """At rest on a uniform periodic lattice (no approaching pairs, no acceleration) the first
    CFL step is C_cfl h / c with h = eta (m/rho)^(1/2), c^2 = gamma (gamma-1) e; with dt_max
    below it, dt_max. On a random set, the step is min_i min(C h_i/vsig_i, C_f sqrt(h_i/|a_i|))
    with vsig_i = max(c_i, max_j (cbar - beta_v min(w_ij, 0)/2)) computed here by brute force."""
    p = lattice(10, 10, rho=2.0, P=3.0)
    num = Numerics(timestep="cfl", cfl=0.3, snapshots=2)
    ds = solver.run_particles(p, num, 1.0, threads=1, progress=False)
    h = 1.2 * math.sqrt((2.0 * 0.01) / 2.0)
    c = math.sqrt(GAMMA * 3.0 / 2.0)
    assert ds.dt_step.values[0] == pytest.approx(0.3 * h / c, rel=1e-14)
    ds = solver.run_particles(p, Numerics(timestep="cfl", dt_max=1e-3, snapshots=2), 0.01,
                              threads=1, progress=False)
    assert ds.dt_step.values[0] == 1e-3

    rng = np.random.default_rng(31)  # a jittered lattice with random velocities, free sides
    q = lattice(11, 11, box_sides=("free",) * 4)
    q.x[:] += rng.uniform(-0.02, 0.02, q.n)
    q.y[:] += rng.uniform(-0.02, 0.02, q.n)
    q.vx[:] = rng.normal(0, 0.3, q.n)
    q.vy[:] = rng.normal(0, 0.3, q.n)
    r = solver.evaluate_rates(q, Numerics(timestep="cfl"))
    hq = r["h"]
    dx = q.x[:, None] - q.x[None, :]
    dy = q.y[:, None] - q.y[None, :]
    rr = np.hypot(dx, dy)
    near = (rr <= 3.0 * np.maximum(hq[:, None], hq[None, :])) & (rr > 0)
    w = np.where(near, ((q.vx[:, None] - q.vx[None, :]) * dx + (q.vy[:, None] - q.vy[None, :]) * dy) / np.where(rr > 0, rr, 1), 0.0)
    cbar = 0.5 * (r["c"][:, None] + r["c"][None, :])
    vsig = np.maximum(r["c"], np.where(near, cbar - 0.5 * 2.0 * np.minimum(w, 0.0), 0.0).max(1))
    acc = np.hypot(r["dvx"], r["dvy"])
    want = np.minimum(0.3 * hq / vsig, 0.25 * np.sqrt(hq / acc)).min()
    assert want < 0.3 * hq.min() / r["c"].max()  # the velocities and accelerations matter here
    # t_end well beyond the first step, so that it is not shortened
    ds = solver.run_particles(q, Numerics(timestep="cfl", snapshots=2), 10 * want, threads=1, progress=False)
    assert ds.dt_step.values[0] == pytest.approx(want, rel=1e-12)


def test_snapshots_land_exactly():
    """CFL steps: the snapshot times are k t_end / (S-1) exactly, the steps add up to t_end, the
    dataset records the step count and the smallest and largest step."""
    p = _wavy()
    ds = solver.run_particles(p, Numerics(timestep="cfl", cfl=0.05, snapshots=4), 0.03, threads=1, progress=False)
    assert ds.time.values.tolist() == [0.0, 0.01, 0.02, 0.03]
    assert ds.dt_step.values.sum() == pytest.approx(0.03, rel=1e-12)
    assert ds.attrs["n_steps"] == ds.sizes["step"] > 3
    assert ds.attrs["dt_min_used"] == ds.dt_step.values.min()
    assert ds.attrs["dt_max_used"] == ds.dt_step.values.max()
    # fixed steps: the 1D plan, the last step shortened to t_end
    ds = solver.run_particles(p, Numerics(dt0=0.004, snapshots=2), 0.01, threads=1, progress=False)
    assert ds.dt_step.values.tolist() == [0.004, 0.004, pytest.approx(0.002, rel=1e-12)]
    assert ds.time.values[-1] == 0.01


def test_run_dataset_contract(tmp_path):
    """Variables, dimensions, units, attributes (docs/datasets.md), written and read back."""
    from pipeline.io import open_run, write_dataset
    p = _wavy()
    ds = solver.run_particles(p, Numerics(scheme="v", snapshots=3, dt0=2e-3), 0.01, threads=1, progress=False)
    for k in ("x", "y", "vx", "vy", "rho", "P", "e", "h"):
        assert ds[k].dims == ("time", "particle")
    for k in ("momentum_x", "momentum_y", "angular_momentum", "kinetic_energy", "internal_energy", "total_energy"):
        assert ds[k].dims == ("diag_time",)
    assert ds.m.dims == ds.material.dims == ("particle",)
    assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["dimension"] == 2
    assert json.loads(ds.attrs["boundaries"]) == {"left": "periodic", "right": "periodic", "bottom": "wall", "top": "wall"}
    assert all(ds[v].attrs["units"] and ds[v].attrs["long_name"] for v in ds.variables)
    assert ds.diag_time.values[0] == 0.0 and ds.diag_time.values[-1] == 0.01
    np.testing.assert_array_equal(ds.x.values[0], p.x)  # particle order = the initial order
    back = open_run(write_dataset(ds, tmp_path / "r.nc"))
    np.testing.assert_array_equal(back.rho.values, ds.rho.values)
    # periodic x stays wrapped in the box
    assert ds.x.values.min() >= 0.0 and ds.x.values.max() < 1.0


def test_conservation_over_a_run():
    """Periodic in x and y (no walls): momentum stays at round-off of its scale over a kdk run
    with all dissipation on; the energy drift is small (second order in dt: below 1e-6 of the
    energy scale over 40 small steps)."""
    p = lattice(14, 14, vx=lambda x, y: 0.3 * np.sin(2 * np.pi * y), vy=lambda x, y: 0.2 * np.sin(2 * np.pi * x))
    ds = solver.run_particles(p, Numerics(scheme="m", alpha_e=0.5, dt0=5e-4, diag_every=5), 0.02, threads=1, progress=False)
    assert ds.attrs["status"] == "ok"
    scale = ds.abs_momentum.max().item()
    assert np.max(np.abs(ds.momentum_x - ds.momentum_x[0])) < 1e-13 * scale
    assert np.max(np.abs(ds.momentum_y - ds.momentum_y[0])) < 1e-13 * scale
    e = ds.total_energy
    assert np.max(np.abs(e - e[0])) < 1e-6 * ds.abs_energy.max().item()


def test_uniform_state_stays_uniform():
    """A uniform periodic lattice at rest does not move (the rates vanish to round-off)."""
    p = lattice(12, 12)
    ds = solver.run_particles(p, Numerics(scheme="m", alpha_e=0.5, dt0=2e-3, snapshots=2), 0.04, threads=1, progress=False)
    assert np.max(np.abs(ds.rho.values[-1] - 1.0)) < 1e-12
    assert np.max(np.hypot(ds.vx.values[-1], ds.vy.values[-1])) < 1e-12


def test_blow_up_is_a_recorded_failure():
    """A step far too large is a failed run with a one-line reason (quantity, particle, time,
    step) and the snapshots it reached, not an exception."""
    p = random_set(150, seed=3, box=Box(0.0, 1.0, 0.0, 1.0, *("periodic",) * 4))
    ds = solver.run_particles(p, Numerics(dt0=0.05, snapshots=3), 0.5, threads=1, progress=False)
    assert ds.attrs["status"] == "failed"
    f = ds.attrs["failure"]
    assert "particle" in f and " at t=" in f and "(step " in f and "\n" not in f
    assert ds.sizes["time"] >= 1


def test_same_configuration_same_bits():
    p = _wavy()
    num = Numerics(scheme="traditional", timestep="cfl", cfl=0.05, snapshots=2)
    _same(solver.run_particles(p, num, 0.02, threads=2, progress=False),
          solver.run_particles(p, num, 0.02, threads=2, progress=False))


def test_run_case_adds_the_run_attributes():
    """run_case with given particles: the Run dataset carries run_attrs (run_id, config, the
    options) plus dimension 2, boundaries and threads; a configuration whose case has no
    `units` is dimensionless ("1")."""
    from pipeline.cases import make_run
    cfg = make_run("test2", scheme="v", t_end=0.004, dt0=1e-3, snapshots=2)
    ds = solver.run_case(cfg, threads=1, particles=_wavy(), progress=False)
    assert ds.attrs["run_id"] == cfg.run_id and ds.attrs["scheme"] == "v"
    assert ds.attrs["dimension"] == 2 and ds.attrs["threads"] == 1 and ds.attrs["status"] == "ok"
    assert ds.attrs["timestep"] == "fixed" and ds.time.values[-1] == 0.004
    assert ds.rho.attrs["units"] == "1"


def test_bad_threads_is_a_config_error():
    from pipeline.config import ConfigError
    with pytest.raises(ConfigError, match="threads: got 0; allowed: 1 to"):
        solver.run_particles(_wavy(), Numerics(snapshots=2), 0.01, threads=0)
