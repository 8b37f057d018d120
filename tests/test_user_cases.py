"""``pipeline run --cases FILE CASE`` and ``pipeline exact --cases FILE CASE``: a user's own case.

Every call is a real subprocess ``python -m pipeline ...`` (``cli_env`` from conftest). The user
case is Sod's shock tube (ideal gas 1.4, rho 1 / 0.125, P 1 / 0.1, at rest, jump at 0.5), whose
exact star state is known independently of this code (Toro, *Riemann Solvers and Numerical
Methods for Fluid Dynamics*, Table 4.3, test 1: ``P* = 0.30313``, ``u* = 0.92745``,
``rho*L = 0.42632``, ``rho*R = 0.26557``, shock speed ``1.75216``).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from pipeline.config import ConfigError
from pipeline.study import load_study, loads_study

SOD = """\
    materials:
      gas: {eos: ideal, gamma: 1.4}
    regions:
      - {x0: 0.0, x1: 0.5, material: gas, rho: 1.0, P: 1.0}
      - {x0: 0.5, x1: 1.0, material: gas, rho: 0.125, P: 0.1}
    t_end: 0.05
    spacing: 0.01
    mass: 0.01
    window: [0.2, 0.8]
"""
CASES = "cases:\n  sod-user:\n" + SOD
STUDY = ("name: user-study\ncases:\n  sod-user:\n" + SOD
         + "case: sod-user\nfixed: {layout: equal-spacing, snapshots: 2}\nt_end: 0.02\n")
RUN_FLAGS = ["--layout", "equal-spacing", "--t-end", "0.02", "--snapshots", "2"]


def cli(command, args, env, cwd):
    return subprocess.run([sys.executable, "-m", "pipeline", command, *args], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def one_line_error(proc) -> str:
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


def test_run_a_user_case_from_a_cases_file(cli_env, tmp_path):
    cases = tmp_path / "cases.yaml"
    cases.write_text(CASES)
    out = tmp_path / "sod.nc"
    proc = cli("run", ["--cases", str(cases), "sod-user", *RUN_FLAGS, "--out", str(out)], cli_env, tmp_path)
    assert proc.returncode == 0, proc.stderr
    with xr.open_dataset(out) as ds:
        assert ds.attrs["case"] == "sod-user" and ds.attrs["status"] == "ok"
        # equal spacing 0.01 over [0, 1]: round(0.5 / 0.01) = 50 particles per region
        assert ds.sizes["particle"] == 100
        first = ds.isel(time=0)
        # the file's initial states: P 1 left of 0.5, 0.1 right of it (exact at t = 0: the
        # layout sets each particle's rho and e from its region's state)
        np.testing.assert_allclose(first["P"].values[first["x"].values < 0.5], 1.0, rtol=1e-12)
        np.testing.assert_allclose(first["P"].values[first["x"].values > 0.5], 0.1, rtol=1e-12)
        assert float(ds["time"][-1]) == pytest.approx(0.02, rel=1e-12)
        # the pair forces are antisymmetric: momentum is conserved to round-off (200 steps of
        # sums of 100 terms of size <= 1e-2, each rounding at 1e-16 relative: far below 1e-12)
        J, scale = ds["momentum"].values, ds["abs_momentum"].values
        assert np.max(np.abs(J - J[0])) / np.max(scale) < 1e-12
        config = json.loads(ds.attrs["config"])
    assert config["case_def"]["materials"]["gas"] == {"eos": "ideal", "gamma": 1.4}
    assert config["case_def"]["regions"][1]["rho"] == 0.125


def test_a_study_file_works_too_and_gives_the_study_s_run(cli_env, tmp_path):
    """The same case read from a study file is the same run as the study's own (same run_id):
    one case parser for both."""
    study = tmp_path / "study.yaml"
    study.write_text(STUDY)
    out = tmp_path / "sod.nc"
    proc = cli("run", ["--cases", str(study), "sod-user", *RUN_FLAGS, "--out", str(out)], cli_env, tmp_path)
    assert proc.returncode == 0, proc.stderr
    (spec,) = load_study(study).runs()
    with xr.open_dataset(out) as ds:
        assert ds.attrs["run_id"] == spec.run_id


def test_exact_of_a_user_case_is_sods_star_state(cli_env, tmp_path):
    cases = tmp_path / "cases.yaml"
    cases.write_text(CASES)
    out = tmp_path / "sod-exact.nc"
    proc = cli("exact", ["--cases", str(cases), "sod-user", "--t", "0.05", "--out", str(out)], cli_env, tmp_path)
    assert proc.returncode == 0, proc.stderr
    with xr.open_dataset(out) as ex:
        # at t = 0.05: rarefaction tail at 0.5 + (u* - c*L) t = 0.4965, contact at
        # 0.5 + u* t = 0.5464, shock at 0.5 + 1.75216 t = 0.5876; sample inside each star region.
        left, right = ex.sel(x=0.52, method="nearest"), ex.sel(x=0.57, method="nearest")
        # Toro's values have 5 significant digits: 2e-4 relative covers their rounding
        for st in (left, right):
            assert float(st["P"]) == pytest.approx(0.30313, rel=2e-4)
            assert float(st["v"]) == pytest.approx(0.92745, rel=2e-4)
        assert float(left["rho"]) == pytest.approx(0.42632, rel=2e-4)
        assert float(right["rho"]) == pytest.approx(0.26557, rel=2e-4)
        assert ex.attrs["case"] == "sod-user"


def _bad_case_text():
    return CASES.replace("spacing: 0.01", "spacingg: 0.01")


BAD_FILES = {
    "missing": (None, ["no such cases file"]),
    "yaml": ("cases: [unclosed\n", ["not valid YAML"]),
    "empty": ("", ["empty"]),
    "no-cases": ("name: x\ncase: test1\n", ["cases", "missing"]),
    "unknown-top-key": ("cases: {}\nfoo: 1\n", ["foo", "unknown key"]),
    "twice": (CASES + "  sod-user:\n" + SOD, ["sod-user", "given twice"]),
    "builtin-name": (CASES.replace("sod-user", "test1"), ["test1", "built-in"]),
    "builtin-2d-name": (CASES.replace("sod-user", "noh-2d"), ["noh-2d", "built-in"]),
    "bad-case": (_bad_case_text(), ["cases.sod-user", "spacingg"]),
}


# pipeline exact reads the file through the same function as pipeline run
# (pipeline.study.load_cases): two kinds suffice for it, and each call costs a process start
@pytest.mark.parametrize("command, kind", [("run", k) for k in BAD_FILES] + [("exact", "missing"), ("exact", "bad-case")])
def test_bad_cases_file_one_line_exit_2_nothing_written(kind, command, cli_env, tmp_path):
    text, words = BAD_FILES[kind]
    path = tmp_path / "cases.yaml"
    if text is not None:
        path.write_text(text)
    out = tmp_path / "out.nc"
    name = "test1" if kind.startswith("builtin") else "sod-user"
    line = one_line_error(cli(command, ["--cases", str(path), name, "--out", str(out)], cli_env, tmp_path))
    for w in words:
        assert w in line, line
    assert str(path) in line  # names the file
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ([] if text is None else ["cases.yaml"])


def test_a_bad_case_gets_the_study_s_own_error(cli_env, tmp_path):
    """The message for a bad case definition is the one a study with that case gets."""
    path = tmp_path / "cases.yaml"
    path.write_text(_bad_case_text())
    line = one_line_error(cli("run", ["--cases", str(path), "sod-user"], cli_env, tmp_path))
    with pytest.raises(ConfigError) as err:
        loads_study("name: s\n" + _bad_case_text() + "case: sod-user\n", str(path))
    assert line == f"pipeline run: error: {err.value}"


def test_a_case_not_in_the_file_names_the_allowed_ones(cli_env, tmp_path):
    path = tmp_path / "cases.yaml"
    path.write_text(CASES)
    line = one_line_error(cli("run", ["--cases", str(path), "sod-usr"], cli_env, tmp_path))
    assert "'sod-usr'" in line and "sod-user" in line and "test1" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cases.yaml"]
