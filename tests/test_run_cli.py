"""``pipeline run``: bad input, a blown-up run, determinism and the Run dataset contract.

Every CLI call is a real subprocess ``python -m pipeline run ...`` with the repository's Numba
cache (``cli_env`` from conftest). Runs are short (``--t-end`` of a few hundred steps at most).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from pipeline.config import RunConfig
from pipeline.variables import VARIABLES

#: the Run dataset contract (docs/datasets.md)
PARTICLE_VARS = ("x", "v", "rho", "P", "e", "h", "c")
DIAG_VARS = ("momentum", "abs_momentum", "kinetic_energy", "internal_energy", "abs_energy", "total_energy")
ATTRS = ("run_id", "config", "case", "scheme", "layout", "alpha_p", "alpha_e", "alpha_v", "beta_v",
         "mach_ratio", "refine", "integrator", "dt", "t_end", "n_particles", "status", "failure",
         "wall_time_s", "version", "materials")


def run_cli(args, env, cwd):
    return subprocess.run([sys.executable, "-m", "pipeline", "run", *args], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def _one_line_error(proc):
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


@pytest.mark.parametrize("args, words", [
    (["test9"], ["test9", "test1"]),                      # unknown case: names the allowed ones
    (["test1", "--scheme", "q"], ["scheme", "'q'", "traditional"]),
    (["test1", "--alpha-p", "-0.1"], ["alpha_p", "-0.1", ">= 0"]),
    (["test1", "--alpha-v", "-1"], ["alpha_v"]),
    (["test1", "--refine", "0"], ["refine", "0", ">= 1"]),
    (["test1", "--layout", "grid"], ["layout", "equal-mass"]),
    (["test2", "--mach-ratio", "2"], ["mach_ratio", "test2"]),
    (["test1", "--integrator", "rk4"], ["integrator", "kdk"]),
])
def test_bad_input_exit_2_one_line_no_file(args, words, cli_env, tmp_path):
    out = tmp_path / "run.nc"
    proc = run_cli([*args, "--out", str(out)], cli_env, tmp_path)
    assert proc.returncode == 2, proc.stderr
    line = _one_line_error(proc)
    for w in words:
        assert w in line
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # nothing written, not even results/


def test_unwritable_out_exit_2(cli_env, tmp_path):
    # a path under a regular file cannot be created, even by root (CI runs as root, so
    # permission bits would not do)
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    for out in (blocker / "run.nc", tmp_path):  # under a file; an existing directory
        proc = run_cli(["test1", "--t-end", "0.001", "--out", str(out)], cli_env, tmp_path)
        assert proc.returncode == 2, proc.stderr
        assert "cannot write" in _one_line_error(proc)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


def test_blown_up_run_is_written_as_failed(cli_env, tmp_path):
    """test2, equal-spacing, no mass flux and no viscosity: a particle behind the shock overtakes
    its neighbour within ~40 steps (the paper's §3.2 observation for unequal masses without the
    mass flux; here without viscosity too so that it is certain)."""
    out = tmp_path / "fail.nc"
    proc = run_cli(["test2", "--layout", "equal-spacing", "--alpha-p", "0", "--alpha-v", "0",
                    "--t-end", "0.02", "--out", str(out)], cli_env, tmp_path)
    assert proc.returncode == 1, proc.stderr
    line = _one_line_error(proc)
    assert "swapped" in line and "at t=" in line and "(step" in line
    assert out.exists()
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "failed"
        assert ds.attrs["failure"] in line
        t = ds["time"].values
        assert t[0] == 0.0 and t[-1] < 0.02  # stopped before t_end
        # the last snapshot is the state at failure: its two named particles are out of order
        x = ds["x"].isel(time=-1).values
        assert np.any(np.diff(x) <= 0)


def test_deterministic_and_contract(cli_env, tmp_path):
    args = ["test1", "--scheme", "n", "--layout", "equal-spacing", "--alpha-e", "0.5",
            "--t-end", "0.00237", "--snapshots", "3"]
    paths = []
    for k in range(2):
        out = tmp_path / f"r{k}.nc"
        proc = run_cli([*args, "--out", str(out)], cli_env, tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.strip().count("\n") == 0 and str(out) in proc.stdout and "ok" in proc.stdout
        paths.append(out)
    a, b = (xr.open_dataset(p) for p in paths)
    try:
        for name in set(a.variables) | set(b.variables):
            assert np.array_equal(a[name].values, b[name].values), name  # bit-identical
        for k in ATTRS:
            assert k in a.attrs, k
            if k != "wall_time_s":
                assert a.attrs[k] == b.attrs[k] or (k == "mach_ratio" and np.isnan(a.attrs[k]) == np.isnan(b.attrs[k]))
        # every contract variable, with units and long_name
        for name in PARTICLE_VARS:
            assert a[name].dims == ("time", "particle")
        for name in ("m", "material"):
            assert a[name].dims == ("particle",)
        for name in DIAG_VARS:
            assert a[name].dims == ("diag_time",)
        for name in a.variables:
            assert a[name].attrs.get("units") and a[name].attrs.get("long_name"), name
        assert set(PARTICLE_VARS + DIAG_VARS + ("m", "material", "time", "diag_time")) <= set(VARIABLES)
        # times: 0 .. t_end inclusive although t_end is 23.7 steps (the last step is 0.7 dt)
        t = a["time"].values
        assert t[0] == 0.0 and t[-1] == pytest.approx(0.00237, rel=1e-12) and t.size == 3
        assert a["diag_time"].values[-1] == pytest.approx(0.00237, rel=1e-12)
        assert np.all(np.diff(a["diag_time"].values) <= 10 * a.attrs["dt"] * (1 + 1e-9))
        assert a.attrs["status"] == "ok" and a.attrs["failure"] == ""
        # materials are numbered by name (canonical: the same numbering as the run_id's JSON)
        assert json.loads(a.attrs["materials"]) == ["middle", "outer"]
        assert a.attrs["n_particles"] == 560 == a.sizes["particle"]
        # the config attribute is enough to re-run the case: same run_id, same arrays
        cfg = RunConfig.from_json(a.attrs["config"])
        assert cfg.run_id == a.attrs["run_id"]
        from pipeline.oned.solver import run_case
        c = run_case(cfg, progress=False)
        for name in PARTICLE_VARS + DIAG_VARS:
            assert np.array_equal(c[name].values, a[name].values), name
    finally:
        a.close()
        b.close()


def test_default_out_is_results_runs_run_id(cli_env, tmp_path):
    proc = run_cli(["test3", "--layout", "equal-spacing", "--t-end", "0.0005"], cli_env, tmp_path)
    assert proc.returncode == 0, proc.stderr
    files = list((tmp_path / "results" / "runs").glob("*.nc"))
    assert len(files) == 1
    with xr.open_dataset(files[0]) as ds:
        assert files[0].name == f"{ds.attrs['run_id']}.nc"
        assert np.isnan(ds.attrs["mach_ratio"])  # test3 has no Mach number


@pytest.mark.parametrize("t_end, dt, snaps, n_exp, last_exp", [
    (0.4, 1e-4, 5, 4000, 1e-4),          # whole number of steps (4000 up to round-off)
    (0.00237, 1e-4, 3, 24, 0.7e-4),      # 23 full steps and a short one (0.7 dt) to end at t_end
    (3e-5, 1e-4, 5, 1, 3e-5),            # shorter than one step
])
def test_step_plan(t_end, dt, snaps, n_exp, last_exp):
    from pipeline.oned.solver import step_plan

    n, dt_last, steps, times = step_plan(t_end, dt, snaps)
    assert n == n_exp
    assert dt_last == pytest.approx(last_exp, rel=1e-9)
    assert (n - 1) * dt + dt_last == pytest.approx(t_end, rel=1e-12)
    assert steps[0] == 0 and steps[-1] == n and times[0] == 0.0 and times[-1] == t_end
    assert all(b > a for a, b in zip(steps, steps[1:]))  # no duplicate snapshot
    assert len(steps) == min(snaps, n + 1)
    # interior snapshots sit within half a step of the equally spaced target times
    for k, s in enumerate(steps[1:-1], start=1):
        assert abs(s * dt - k * t_end / (snaps - 1)) <= 0.5 * dt * (1 + 1e-9)


def test_chunking_does_not_change_results(monkeypatch):
    """The Python loop cuts a run into chunks (snapshots, progress-bar slices); the kdk rates
    carry over between chunks, so any cut gives bit-identical arrays and times."""
    from pipeline.oned import solver
    from pipeline.cases import make_run

    cfg = make_run("test1", refine=2, t_end=0.00637, alpha_e=0.3, snapshots=3)
    a = solver.run_case(cfg, progress=False)
    monkeypatch.setattr(solver, "_PROGRESS_SLICE", 7 * 1100)  # chunks of 7 steps
    b = solver.run_case(cfg, progress=True)
    for name in a.variables:
        assert np.array_equal(a[name].values, b[name].values), name
