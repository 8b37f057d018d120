"""End to end through the command line, as a user types it: ``pipeline sweep`` + ``pipeline
aggregate`` + ``pipeline show`` on a 1D study, a planar 2D study, a Noh study, an impact study and
a study mixing 1D and 2D cases, each small enough for CI (tens to a few hundred particles, short
end times, one worker).

Every call is a subprocess ``python -m pipeline ...`` from the repository root, so a question
the sweep asks only of one dimension's case (issue 16: ``Case2D`` has no ``reference``) fails
here, before it reaches a user.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import xarray as xr

from _cli_helpers import cli

pytestmark = pytest.mark.slow

#: a test2-like shock tube extruded in y: 40 x 12 particles at spacing 0.05 (the y-period must
#: exceed 2 q_max h at all times: 7.2 spacings at the start, and h grows where the gas expands)
PLANAR_CASE = """
  test2-tiny:
    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.6666666666666667}}
    regions:
      - {shape: rect, x0: -0.5, x1: 0.5, material: gas, rho: 1.0, P: 1.0}
      - {shape: rect, x0: 0.5, x1: 1.5, material: gas, rho: 0.1, P: 0.1}
    width: 0.6
    boundaries: {left: free, right: free, bottom: periodic, top: periodic}
    t_end: 0.05
    spacing: 0.05
    mass: 0.00025
    window: {kind: planar, x: [0.0, 1.0]}
    blip_interface: 0.5
"""

STUDIES = {
    "oned": """
name: oned
case: test1
t_end: 0.02
fixed: {layout: equal-spacing}
axes: {scheme: [m, n]}
""",
    "planar": """
name: planar
t_end: auto
fixed: {timestep: cfl, layout: equal-spacing}
cases:""" + PLANAR_CASE + """
case: test2-tiny
axes: {scheme: [m, v]}
""",
    # Noh's implosion on a disc of radius 0.5 at spacing 0.05 (about 300 particles)
    "noh": """
name: noh
t_end: 0.1
fixed: {timestep: cfl, layout: equal-spacing}
cases:
  noh-tiny:
    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.6666666666666667}}
    regions:
      - {shape: disc, cx: 0.0, cy: 0.0, r: 0.5, material: gas, rho: 1.0, P: 1.0e-6, v_radial: -1.0}
    t_end: 0.1
    spacing: 0.05
    mass: 0.0025
    window: {kind: noh, r_max: 0.2}
case: noh-tiny
axes: {scheme: [m, traditional]}
""",
    # impact-2d scaled down: a 0.3 x 0.3 projectile into a three-layer plate (about 130 particles)
    "impact": """
name: impact
t_end: 0.05
fixed: {timestep: cfl, layout: equal-spacing, snapshots: 3}
cases:
  impact-tiny:
    dimension: 2
    materials:
      aluminium: {eos: polynomial, rho0: 2.785, K1: 0.791, K2: 1.325, K3: 0.8058, B0: 2.03, B1: 2.03}
      light: {eos: polynomial, rho0: 0.696, K1: 2.0, K2: 3.0, K3: 1.6, B0: 4.0, B1: 4.0}
    regions:
      - {shape: rect, x0: 0.0, x1: 0.3, y0: -0.15, y1: 0.15, material: aluminium, rho: 2.785, vx: 0.5328, P: 0.0}
      - {shape: rect, x0: 0.3, x1: 0.4, y0: -0.3, y1: 0.3, material: aluminium, rho: 2.785, P: 0.0}
      - {shape: rect, x0: 0.4, x1: 0.6, y0: -0.3, y1: 0.3, material: light, rho: 0.696, P: 0.0}
      - {shape: rect, x0: 0.6, x1: 0.7, y0: -0.3, y1: 0.3, material: aluminium, rho: 2.785, P: 0.0}
    t_end: 0.05
    spacing: 0.05
    mass: 0.0069625
    window: {kind: axis, band: 0.05}
    units: cm-g-us
case: impact-tiny
axes: {scheme: [m, n]}
""",
    "mixed": """
name: mixed
cases:""" + PLANAR_CASE + """
groups:
  - {case: test2, t_end: 0.02, fixed: {layout: equal-spacing}, axes: {scheme: [m, n]}}
  - {case: test2-tiny, t_end: auto, fixed: {timestep: cfl, layout: equal-spacing}, axes: {scheme: [m, n]}}
""",
}

#: runs of each study (its axes' product)
RUNS = {"oned": 2, "planar": 2, "noh": 2, "impact": 2, "mixed": 4}


def sweep_study(name: str, tmp: Path, env) -> Path:
    """Write the study, sweep it on one worker; the study directory."""
    study = tmp / f"{name}.yaml"
    study.write_text(STUDIES[name])
    out = tmp / name
    dry = cli("sweep", study, "--out", out, "--dry-run", env=env)
    assert dry.returncode == 0, dry.stderr
    assert not (out / "runs").exists() or not any((out / "runs").iterdir()), "--dry-run wrote run files"
    r = cli("sweep", study, "--out", out, "--workers", 1, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{RUNS[name]}/{RUNS[name]} runs ok" in r.stdout, r.stdout
    return out


@pytest.fixture(scope="module")
def swept(tmp_path_factory, cli_env):
    """Each study swept once (lazily, on first use) and shared by the tests of this module."""
    tmp = tmp_path_factory.mktemp("e2e")
    done: dict[str, Path] = {}

    def get(name: str) -> Path:
        if name not in done:
            done[name] = sweep_study(name, tmp, cli_env)
        return done[name]

    return get


@pytest.mark.parametrize("name", list(STUDIES))
def test_sweep_aggregate_show(name, swept, cli_env):
    """The three commands a user runs on a study, in order, each exiting 0 and writing what it
    says: every run ok, a summary with a finite pressure error for every run, a figure."""
    out = swept(name)
    agg = cli("aggregate", out, "--workers", 0, env=cli_env)
    assert agg.returncode == 0, agg.stdout + agg.stderr
    assert (out / "report.md").is_file() and (out / "summary.csv").is_file()
    with xr.open_dataset(out / "summary.nc") as s:
        # every run is scored: an L1 pressure error per run, finite and (these runs are short,
        # every solution starts at the exact initial state) well below the pressure scale of 1
        # in the cases' own units; loose on purpose, it guards against unscored (NaN) runs
        l1 = s["L1_P"].values.ravel()
        l1 = l1[~(l1 != l1)]
        assert l1.size == RUNS[name], s
        assert all(math.isfinite(v) and 0.0 <= v < 1.0 for v in l1), l1
    run = sorted((out / "runs").glob("*.nc"))[0]
    png = out / "show.png"
    shown = cli("show", run, "--out", png, env=cli_env)
    assert shown.returncode == 0, shown.stderr
    assert png.is_file() and png.stat().st_size > 1000


def test_figures_2d_on_the_small_2d_results(swept, cli_env, tmp_path):
    """``pipeline figures --2d`` pointed at the small planar, impact and Noh studies (and the 1D
    study as the matched 1D runs): exit 0, the run figures of each kind of problem drawn, and
    the README of the 2D answer written (its findings judged on what data there is)."""
    dirs = {k: swept(k) for k in ("planar", "impact", "noh", "oned")}
    for d in dirs.values():
        if not (d / "summary.nc").is_file():
            agg = cli("aggregate", d, "--workers", 0, "--no-figures", env=cli_env)
            assert agg.returncode == 0, agg.stderr
    out = tmp_path / "fig2d"
    r = cli("figures", "--2d", "--planar-dir", dirs["planar"], "--impact-dir", dirs["impact"],
            "--noh-dir", dirs["noh"], "--match-dir", dirs["oned"], "--out", out, env=cli_env)
    assert r.returncode == 0, r.stdout + r.stderr
    pngs = sorted(p.stem for p in out.glob("*.png"))
    printed = [Path(line).stem for line in r.stdout.splitlines() if line.endswith(".png")]
    assert sorted(printed) == pngs and pngs, r.stdout
    for kind in ("planar", "impact", "noh"):
        assert any(kind in name for name in pngs), (kind, pngs)
    text = (out / "README.md").read_text()
    assert text.startswith("#") and "2D" in text


def test_solids_study_plate_and_rings_through_the_command_line(tmp_path, cli_env):
    """Gray, Monaghan and Swift's two elastic problems as a user sweeps them from a study file:
    the oscillating plate (held clamp, 5 rows) and the colliding rings (spacing 0.002), without
    the mass flux, the rings with the artificial stress; sweep + aggregate + show exit 0 and the
    summary carries the problems' own scores. The plate's period is the measured SPH one,
    +22% over thin-plate theory at 5 rows (tests/test_plate2d.py; the bound here only
    says it was measured and is not absurd), the rings bounce (restitution 0.70 measured at
    this spacing, tests/test_rings2d.py) and stay two bodies."""
    import yaml

    from pipeline.twod import cases as cases_2d

    study = {
        "name": "solids",
        "cases": {"plate-tiny": cases_2d.plate(spacing=0.004, t_end=0.2),
                  "rings-tiny": cases_2d.rings(spacing=0.002)},
        "groups": [
            {"case": "plate-tiny", "t_end": 0.2, "fixed": {"timestep": "cfl", "alpha_p": 0.0, "snapshots": 51},
             "axes": {"scheme": ["m"]}},
            {"case": "rings-tiny", "t_end": "auto",
             "fixed": {"timestep": "cfl", "alpha_p": 0.0, "artificial_stress": 0.3, "snapshots": 8},
             "axes": {"scheme": ["m"]}},
        ],
    }
    path = tmp_path / "solids.yaml"
    path.write_text(yaml.safe_dump(study, sort_keys=False))
    out = tmp_path / "solids"
    r = cli("sweep", path, "--out", out, "--workers", 1, env=cli_env, timeout=600)
    assert r.returncode == 0 and "2/2 runs ok" in r.stdout, r.stdout + r.stderr
    agg = cli("aggregate", out, "--workers", 0, env=cli_env)
    assert agg.returncode == 0, agg.stdout + agg.stderr
    with xr.open_dataset(out / "summary.nc") as s:
        plate = s.sel(problem="plate-tiny")
        rings = s.sel(problem="rings-tiny")
        err = float(plate["plate_period_error"].max())
        assert 0.0 < err < 0.5, err
        assert float(plate["plate_held_motion"].max()) == 0.0
        assert float(rings["rings_restitution"].max()) > 0.5
        assert float(rings["rings_fragments"].max()) == 2.0
    for run in sorted((out / "runs").glob("*.nc")):
        png = tmp_path / f"{run.stem}.png"
        shown = cli("show", run, "--out", png, env=cli_env)
        assert shown.returncode == 0, shown.stderr
        assert png.stat().st_size > 1000
