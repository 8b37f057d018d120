"""Study files: strict validation, pure expansion, stable run ids, t_end auto, planning (fast).

Nothing here starts a Dask cluster; the sweep itself is tested in test_sweep.py (slow).
"""

from __future__ import annotations

import io
import itertools
import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline import cases, cli, registry
from pipeline.config import ConfigError, RunConfig
from pipeline.exact import valid_until
from pipeline.io import write_dataset
from pipeline.study import Study, coords_of, load_study, loads_study
from pipeline.sweep import (TEMPORARY_AGE_S, CostModel, Progress, Sample, failed_dataset, particle_count, plan,
                            remove_temporaries, run_state, step_count)

ROOT = Path(__file__).resolve().parents[1]
SCHEMES = ["m", "n", "v", "traditional"]
LAYOUTS = ["equal-mass", "equal-spacing"]


def ids(study: Study) -> set[str]:
    return {s.run_id for s in study.runs()}


def same(a, b) -> bool:
    """Equality with NaN equal to NaN (coordinates of cases without a Mach number)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


# --------------------------------------------------------------------------------------------
# The default study (issue item 8)
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def default_study():
    return load_study(ROOT / "studies" / "sweep.yaml")


def test_default_study_expands_to_the_issue_grid(default_study):
    runs = default_study.runs()
    by_case = {c: [s for s in runs if s.coords["case"] == c] for c in ("test1", "test2", "test3")}
    # test1: 4 schemes x 2 layouts x 5 alpha_p x 4 mach_ratio; test2: 4 x 2 x 3 alpha_p x 5
    # alpha_e; test3: 4 x 2 x 2 alpha_p x 3 alpha_e
    assert {c: len(v) for c, v in by_case.items()} == {"test1": 160, "test2": 120, "test3": 48}
    assert len(runs) == 328 and len(ids(default_study)) == 328

    grid1 = {(s.coords["scheme"], s.coords["layout"], s.coords["alpha_p"], s.coords["mach_ratio"]) for s in by_case["test1"]}
    assert grid1 == set(itertools.product(SCHEMES, LAYOUTS, [0.0, 0.1, 0.3, 0.6, 1.0], [0.5, 1.0, 2.0, 4.0]))
    grid2 = {(s.coords["scheme"], s.coords["layout"], s.coords["alpha_p"], s.coords["alpha_e"]) for s in by_case["test2"]}
    assert grid2 == set(itertools.product(SCHEMES, LAYOUTS, [0.0, 0.3, 1.0], [0.0, 0.5, 1.0, 2.0, 4.0]))
    grid3 = {(s.coords["scheme"], s.coords["layout"], s.coords["alpha_p"], s.coords["alpha_e"]) for s in by_case["test3"]}
    assert grid3 == set(itertools.product(SCHEMES, LAYOUTS, [0.0, 0.3], [0.0, 1.0, 4.0]))
    # the run options not swept keep the paper's defaults
    for s in runs:
        n = s.config.numerics
        assert (n.alpha_v, n.beta_v, n.refine, n.integrator) == (1.0, 2.0, 1, "kdk")


def test_default_study_axes_and_coordinates(default_study):
    axes = default_study.axes
    assert list(axes) == ["case", "scheme", "layout", "alpha_p", "alpha_e", "mach_ratio"]
    assert axes["case"] == ["test1", "test2", "test3"]
    assert axes["scheme"] == SCHEMES
    assert axes["alpha_p"] == [0.0, 0.1, 0.3, 0.6, 1.0]
    assert axes["alpha_e"] == [0.0, 0.5, 1.0, 2.0, 4.0]
    assert axes["mach_ratio"][:4] == [0.5, 1.0, 2.0, 4.0] and math.isnan(axes["mach_ratio"][4])
    for s in default_study.runs():
        # a run's coordinates are its actual values: test1 runs have the default alpha_e 0,
        # cases without a Mach material have mach_ratio NaN
        if s.coords["case"] == "test1":
            assert s.coords["alpha_e"] == 0.0
            assert s.config.case.material("middle").param("Ma") == s.coords["mach_ratio"]
        else:
            assert math.isnan(s.coords["mach_ratio"])
        # aggregation rebuilds the same coordinates from the file's config attribute alone
        again = coords_of(RunConfig.from_json(s.config.to_json()), list(axes))
        assert all(same(again[k], s.coords[k]) for k in axes), (again, s.coords)


def test_default_study_t_end_auto(default_study):
    for s in default_study.runs():
        case, mr = s.config.case, s.coords["mach_ratio"]
        vu = valid_until(case)
        assert s.config.t_end <= vu  # never beyond the exact solution
        if s.coords["case"] == "test1":
            # the paper ran ratio 2 to 0.4 and ratio 0.5 to 0.3 (its Fig. 3); 1 and 4 it did not
            paper = {2.0: 0.4, 0.5: 0.3}.get(mr, 0.4)  # 0.4 = t_end_cap of sweep.yaml
            assert s.config.t_end == min(paper, vu)
        else:
            assert s.config.t_end == min({"test2": 0.2, "test3": 0.3}[s.coords["case"]], vu)


def test_t_end_cap_applies_only_where_the_paper_did_not_run():
    study = loads_study("""
name: cap
case: test1
t_end: auto
t_end_cap: 0.05
axes: {mach_ratio: [1.0, 2.0, 0.5, 4.0]}
""", "cap.yaml")
    t = {s.coords["mach_ratio"]: s.config.t_end for s in study.runs()}
    vu = {mr: valid_until(cases.make_run("test1", mach_ratio=mr).case) for mr in t}
    assert t[1.0] == min(0.05, vu[1.0]) and t[4.0] == min(0.05, vu[4.0])
    assert t[2.0] == min(0.4, vu[2.0]) and t[0.5] == min(0.3, vu[0.5])


def test_explicit_t_end_is_used_as_given():
    study = loads_study("name: s\ncase: test3\nt_end: 0.125\naxes: {scheme: [m, n]}\n", "s.yaml")
    assert {s.config.t_end for s in study.runs()} == {0.125}
    assert {s.config.numerics.t_end for s in study.runs()} == {0.125}


# --------------------------------------------------------------------------------------------
# Exclusions, zipped axes, run ids
# --------------------------------------------------------------------------------------------


def test_exclusions_remove_exactly_the_matching_runs():
    text = """
name: ex
case: test2
t_end: 0.01
axes:
  scheme: [m, n, v, traditional]
  layout: [equal-mass, equal-spacing]
  alpha_p: [0.0, 0.3, 1.0]
exclude:
  - {scheme: traditional, layout: equal-spacing}
  - {scheme: [m, n], alpha_p: 1.0}
"""
    runs = loads_study(text, "ex.yaml").runs()
    full = set(itertools.product(SCHEMES, LAYOUTS, [0.0, 0.3, 1.0]))
    gone = {c for c in full if (c[0] == "traditional" and c[1] == "equal-spacing") or (c[0] in ("m", "n") and c[2] == 1.0)}
    assert len(gone) == 3 + 4
    assert {(s.coords["scheme"], s.coords["layout"], s.coords["alpha_p"]) for s in runs} == full - gone
    assert len(runs) == 24 - 7


def test_an_exclusion_rule_can_name_a_default_value():
    # alpha_e is not swept: the rule matches its default value 0 and removes the whole group's m runs
    study = loads_study("name: ex\ncase: test2\nt_end: 0.01\naxes: {scheme: [m, n]}\nexclude: [{alpha_e: 0, scheme: m}]\n", "e.yaml")
    assert [s.coords["scheme"] for s in study.runs()] == ["n"]


def test_zipped_axes_vary_together():
    text = """
name: zipped
case: test1
t_end: 0.01
axes:
  scheme: [m, traditional]
zip:
  alpha_v: [0.5, 1.0, 2.0]
  beta_v: [1.0, 2.0, 4.0]
"""
    study = loads_study(text, "z.yaml")
    runs = study.runs()
    assert len(runs) == 2 * 3  # not 2 x 3 x 3
    pairs = {(s.config.numerics.alpha_v, s.config.numerics.beta_v) for s in runs}
    assert pairs == {(0.5, 1.0), (1.0, 2.0), (2.0, 4.0)}
    assert list(study.axes) == ["case", "scheme", "alpha_v", "beta_v"]


def test_run_ids_do_not_depend_on_how_the_study_is_written():
    # A: one flat group, ints where floats are meant, layout fixed
    a = loads_study("""
name: a
case: [test1, test2]
t_end: 0.05
fixed: {layout: equal-spacing, alpha_e: 0}
axes:
  scheme: [m, n]
  alpha_p: [0, 1]
""", "a.yaml")
    # B: the same runs as two groups (one per case), keys in another order, floats, a
    # one-value axis instead of a fixed option, defaults at the top level, and one run given
    # twice (by a third group): duplicates are dropped
    b = loads_study("""
groups:
  - axes:
      alpha_p: [1.0, 0.0]
      layout: [equal-spacing]
      scheme: [n, m]
    case: test2
  - case: [test1]
    axes: {alpha_p: [0.0, 1.0], scheme: [m, n], layout: [equal-spacing]}
  - case: test1
    fixed: {scheme: n, alpha_p: 1.0, layout: equal-spacing, alpha_e: 0.0}
t_end: 0.050
name: b
""", "b.yaml")
    assert len(a.runs()) == 8 and len(b.runs()) == 8
    assert ids(a) == ids(b)
    # and they are the run ids of the same configurations made directly, outside any study
    direct = {cases.make_run(c, scheme=s, alpha_p=p, layout="equal-spacing", t_end=0.05).run_id
              for c in ("test1", "test2") for s in ("m", "n") for p in (0.0, 1.0)}
    assert ids(a) == direct
    # a study reloaded from its own normal form gives the same runs
    assert ids(Study.from_dict(b.to_dict(), "b-again")) == ids(b)


def test_run_ids_change_with_the_study_values():
    a = loads_study("name: a\ncase: test2\nt_end: 0.05\naxes: {alpha_p: [0.3]}\n", "a.yaml")
    for change in ("t_end: 0.06\naxes: {alpha_p: [0.3]}", "t_end: 0.05\naxes: {alpha_p: [0.31]}",
                   "t_end: 0.05\naxes: {alpha_p: [0.3]}\nfixed: {refine: 2}"):
        b = loads_study(f"name: b\ncase: test2\n{change}\n", "b.yaml")
        assert ids(a).isdisjoint(ids(b)), change


def test_study_defined_layered_case():
    text = """
name: layered
cases:
  sandwich:
    description: gas, a dense slab, gas (a new case, no Python)
    materials:
      gas: {eos: ideal, gamma: 1.4}
      slab: {eos: ideal, gamma: 3.0}
    regions:
      - {x0: 0.0, x1: 0.5, material: gas, rho: 1.0, P: 1.0, v: 0.5}
      - {x0: 0.5, x1: 0.7, material: slab, rho: 4.0, P: 1.0}
      - {x0: 0.7, x1: 1.5, material: gas, rho: 1.0, P: 1.0}
    t_end: 0.1
    spacing: 0.005
    mass: 0.005
case: [sandwich, test2]
t_end: 0.02
axes: {scheme: [m, v]}
"""
    study = loads_study(text, "layered.yaml")
    runs = [s for s in study.runs() if s.coords["case"] == "sandwich"]
    assert len(runs) == 2 and study.axes["case"] == ["sandwich", "test2"]
    case = runs[0].config.case
    assert [m.name for m in case.materials] == ["gas", "slab"]
    assert [r.material for r in case.regions] == ["gas", "slab", "gas"]
    assert case.regions[0].v == 0.5 and case.regions[1].rho == 4.0
    # docs/equations.md, cases, layouts and particle counts: equal-mass count per region = round(length * rho / mass) = 100 + 160 + 160
    assert particle_count(runs[0].config) == 420
    # the case travels with the run: the config attribute alone re-creates it
    assert RunConfig.from_json(runs[0].config.to_json()).case == case
    assert "sandwich" in study.to_dict()["cases"]


# --------------------------------------------------------------------------------------------
# Validation: every kind of bad study file (issue item 7)
# --------------------------------------------------------------------------------------------

GOOD = "name: bad\ncase: test1\nt_end: 0.01\naxes:\n  scheme: [m, n]\n"

BAD = [
    # (id, study text, key named, what was given, what is allowed)
    ("unknown-top-key", GOOD + "colour: red\n", "colour", "unknown key", "allowed keys"),
    ("unknown-group-key", "name: bad\ngroups:\n  - case: test1\n    axis: {scheme: [m]}\n", "groups[0].axis", "unknown key", "allowed keys"),
    ("unknown-option", GOOD + "fixed: {alpha: 0.3}\n", "fixed.alpha", "'alpha'", "alpha_p"),
    ("unknown-axis", "name: bad\ncase: test1\naxes: {schema: [m]}\n", "axes.schema", "'schema'", "scheme"),
    ("unknown-exclude-key", GOOD + "exclude: [{shceme: m}]\n", "exclude[0].shceme", "'shceme'", "scheme"),
    ("t_end-as-option", GOOD + "fixed: {t_end: 0.2}\n", "fixed.t_end", "group key", "allowed"),
    ("string-number", "name: bad\ncase: test1\naxes: {alpha_p: ['0.3']}\n", "axes.alpha_p[0]", "'0.3'", "YAML reads this as a string"),
    ("yaml-1e-4", GOOD + "fixed: {dt0: 1e-4}\n", "fixed.dt0", "'1e-4'", "decimal point"),
    ("float-refine", GOOD + "fixed: {refine: 1.5}\n", "fixed.refine", "1.5", "integer"),
    ("axis-not-list", "name: bad\ncase: test1\naxes: {alpha_p: 0.3}\n", "axes.alpha_p", "0.3", "non-empty list of numbers"),
    ("empty-axis", "name: bad\ncase: test1\naxes: {alpha_p: []}\n", "axes.alpha_p", "empty axis", "numbers"),
    ("unknown-case", "name: bad\ncase: test9\naxes: {scheme: [m]}\n", "case", "'test9'", "test1, test2, test2-price, test3"),
    ("unknown-case-in-list", "name: bad\ncase: [test1, tset2]\n", "case[1]", "'tset2'", "test3"),
    ("unknown-scheme", "name: bad\ncase: test1\naxes: {scheme: [m, sph]}\n", "axes.scheme[1]", "'sph'", "m, n, v, traditional"),
    ("unknown-layout", GOOD + "fixed: {layout: grid}\n", "fixed.layout", "'grid'", "equal-mass, equal-spacing"),
    ("negative-alpha", "name: bad\ncase: test1\naxes: {alpha_p: [0.3, -0.1]}\n", "axes.alpha_p[1]", "-0.1", ">= 0"),
    ("zero-mach", "name: bad\ncase: test1\naxes: {mach_ratio: [0, 1]}\n", "axes.mach_ratio[0]", "0", "> 0"),
    ("zero-refine", GOOD + "fixed: {refine: 0}\n", "fixed.refine", "0", ">= 1"),
    ("negative-t_end", "name: bad\ncase: test1\nt_end: -1\n", "t_end", "-1", "> 0"),
    ("word-t_end", "name: bad\ncase: test1\nt_end: soon\n", "t_end", "'soon'", "auto or a number"),
    ("zero-cap", "name: bad\ncase: test1\nt_end_cap: 0\n", "t_end_cap", "0", "> 0"),
    ("mach-on-test2", "name: bad\ncase: [test1, test2]\naxes: {mach_ratio: [1.0]}\n", "axes.mach_ratio", "test2", "mach_material"),
    ("zip-lengths", GOOD + "zip: {alpha_v: [1.0, 2.0], beta_v: [2.0]}\n", "zip.beta_v", "1 values", "equal lengths"),
    ("fixed-and-swept", GOOD + "fixed: {scheme: m}\n", "axes.scheme", "also fixed", "either fixed or swept"),
    ("duplicate-value", "name: bad\ncase: test1\naxes: {alpha_p: [0.3, 0.30]}\n", "axes.alpha_p[1]", "twice", "0.3"),
    ("exclude-matches-nothing", GOOD + "exclude: [{scheme: v}]\n", "exclude[0]", "matches no run", "allowed"),
    ("duplicate-key", GOOD + "case: test2\n", "case", "twice", "allowed: each key once"),
    ("bad-name", "name: ../up\ncase: test1\n", "name", "'../up'", "letters, digits"),
    ("no-case", "name: bad\naxes: {scheme: [m]}\n", "case", "missing", "test1"),
    ("not-a-mapping", "- name: bad\n", "top level", "[{", "allowed: a mapping"),
    ("yaml-syntax", "name: bad\ncase: [test1\n", "line", "not valid YAML", "allowed"),
    ("python-tag", "name: !!python/object/apply:os.getcwd []\ncase: test1\n", "line", "not valid YAML", "no tags"),
    ("builtin-redefined", "name: bad\ncases:\n  test1: {t_end: 1}\ncase: test1\n", "cases.test1", "built-in", "a new name"),
    ("bad-user-case", "name: bad\ncases:\n  mine: {materials: {a: {eos: ideal, gamma: 0.5}}, regions: [{x0: 0, x1: 1, material: a, rho: 1, P: 1}], t_end: 0.1, spacing: 0.01, mass: 0.01}\ncase: mine\n",
     "gamma", "0.5", "> 1"),
    ("too-many-runs", "name: bad\ncase: test1\naxes: {alpha_p: " + str([i * 0.01 for i in range(400)]) + ", alpha_v: " + str([i * 0.01 for i in range(400)]) + "}\n",
     "groups", "160000 runs", "at most"),
]


@pytest.mark.parametrize("text, key, given, allowed", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_study_is_one_line_naming_file_key_given_and_allowed(tmp_path, text, key, given, allowed):
    path = tmp_path / "bad_study.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_study(path)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}: "), msg
    assert key in msg and given in msg and allowed in msg, msg


@pytest.mark.parametrize("text, key", [b[1:3] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_study_on_the_command_line_exits_2_and_writes_nothing(tmp_path, capsys, text, key):
    path = tmp_path / "bad_study.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    before = set(tmp_path.iterdir())
    code = cli.main(["sweep", str(path), "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and key in lines[0], captured.err
    assert "Traceback" not in captured.err
    assert set(tmp_path.iterdir()) == before  # nothing written, not even the output directory


def test_nothing_in_a_study_is_evaluated(tmp_path, capsys, monkeypatch):
    marker = tmp_path / "evaluated"
    path = tmp_path / "evil.yaml"
    path.write_text(f"name: !!python/object/apply:os.system ['touch {marker}']\ncase: test1\n")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["sweep", str(path), "--dry-run"]) == 2
    assert not marker.exists()
    assert "no tags" in capsys.readouterr().err


def test_workers_must_be_positive(tmp_path, capsys):
    assert cli.main(["sweep", str(ROOT / "studies" / "smoke.yaml"), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------------------------
# Planning, dry run, cost model, progress
# --------------------------------------------------------------------------------------------


def _fake_run_file(path: Path, spec, status: str, wall: float = 1.0, kind: str | None = None,
                   data: bool = True) -> None:
    """A minimal file with the attributes run_state and the cost model read; ``kind`` the
    ``failure_kind`` attribute (None: absent, as in files written before it existed)."""
    attrs = {"run_id": spec.run_id, "status": status, "n_particles": particle_count(spec.config),
             "t_end": spec.config.t_end, "dt": spec.config.numerics.dt, "wall_time_s": wall}
    if kind is not None:
        attrs["failure_kind"] = kind
    data_vars = {"x": (("particle",), np.zeros(3), {"units": "1", "long_name": "x"})} if data else {}
    write_dataset(xr.Dataset(data_vars, attrs=attrs), path)


def test_plan_keeps_ok_runs_and_blow_ups_and_reruns_raised_missing_and_partial(tmp_path):
    study = load_study(ROOT / "studies" / "smoke.yaml")
    runs = study.runs()
    assert len(runs) == 4
    f = [tmp_path / "runs" / f"{r.run_id}.nc" for r in runs]
    (tmp_path / "runs").mkdir()
    _fake_run_file(f[0], runs[0], "ok")
    _fake_run_file(f[1], runs[1], "failed", kind="blow-up")
    _fake_run_file(f[2], runs[2], "failed", kind="exception", data=False)
    # a file cut short (as by a crash in the middle of a non-atomic write) is never a result
    good = f[0].read_bytes()
    f[3].write_bytes(good[: len(good) // 2])
    assert [run_state(x) for x in f] == ["ok", "blow-up", "exception", None]
    p = plan(study, tmp_path)
    assert [s.run_id for s in p.done] == [runs[0].run_id]
    assert [s.run_id for s in p.blow_ups] == [runs[1].run_id]
    assert [s.run_id for s in p.raised] == [runs[2].run_id]
    assert [s.run_id for s in p.missing] == [runs[3].run_id]
    assert {s.run_id for s in p.todo} == {runs[2].run_id, runs[3].run_id} and p.kept == 2
    assert "4 runs: 1 ok, 1 blow-up (1 kept), 1 raised (run again), 1 missing or incomplete; 2 to run" == p.counts()
    retry = plan(study, tmp_path, retry_failed=True)
    assert {s.run_id for s in retry.todo} == {r.run_id for r in runs[1:]} and retry.kept == 1
    assert len(plan(study, tmp_path, force=True).todo) == 4


def test_failed_files_without_failure_kind_are_told_apart_by_their_data(tmp_path):
    """Files written before ``failure_kind`` existed: the solver's blow-up dataset holds the
    snapshots it reached, the record of a run that raised only attributes."""
    spec = load_study(ROOT / "studies" / "smoke.yaml").runs()[0]
    _fake_run_file(tmp_path / "a.nc", spec, "failed")
    _fake_run_file(tmp_path / "b.nc", spec, "failed", data=False)
    assert run_state(tmp_path / "a.nc") == "blow-up" and run_state(tmp_path / "b.nc") == "exception"
    # the record the sweep writes for a run that raised says so
    write_dataset(failed_dataset(spec.config, "boom"), tmp_path / "c.nc")
    assert run_state(tmp_path / "c.nc") == "exception"


def test_leftover_temporaries_are_removed_only_if_ours_and_old(tmp_path):
    from pipeline.io import atomic_target

    runs = tmp_path / "runs"
    runs.mkdir()
    # a temporary of pipeline.io, as a killed writer leaves it: take the real name pattern
    with pytest.raises(KeyboardInterrupt):
        with atomic_target(runs / "0123456789abcdef.nc") as tmp:
            name = tmp.name
            raise KeyboardInterrupt
    now = time.time()
    old = now - 2 * TEMPORARY_AGE_S
    files = {"old": runs / name, "fresh": runs / (name[:-12] + "abcdefgh.tmp"),
             "top": tmp_path / ".summary.nc.zz_9yx8w.tmp", "probe": tmp_path / ".write-probe.k2j4h6g8",
             "user": runs / "notes.tmp", "user2": runs / ".hidden.nc"}
    for key, path in files.items():
        path.write_text("x")
        os.utime(path, (old, old) if key != "fresh" else (now, now))
    removed = remove_temporaries(tmp_path, now)
    assert {p.name for p in removed} == {files[k].name for k in ("old", "top", "probe")}
    assert all(files[k].exists() for k in ("fresh", "user", "user2"))


def test_dry_run_counts_and_estimates_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["sweep", str(ROOT / "studies" / "smoke.yaml"), "--out", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert "4 runs: 0 ok, 0 blow-up (0 kept), 0 raised (run again), 4 missing or incomplete; 4 to run" in text
    assert "estimated time" in text
    assert not out.exists()
    # with finished runs the estimate is calibrated on them and they are not counted as to run
    study = load_study(ROOT / "studies" / "smoke.yaml")
    for spec in study.runs()[:3]:
        _fake_run_file(out / "runs" / f"{spec.run_id}.nc", spec, "ok", wall=2.0)
    assert cli.main(["sweep", str(ROOT / "studies" / "smoke.yaml"), "--out", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert "4 runs: 3 ok, 0 blow-up (0 kept), 0 raised (run again), 1 missing or incomplete; 1 to run" in text
    assert "calibrated on 3 finished runs" in text
    # the smoke runs all have the same cost, so the calibrated estimate of the last one is its
    # solver time 2 s plus the default 0.05 s around the solver
    assert "estimated time: 0:02" in text


def test_dry_run_counts_each_kind_and_retry_failed_adds_the_blow_ups(tmp_path, capsys):
    out = tmp_path / "out"
    study = load_study(ROOT / "studies" / "smoke.yaml")
    r = study.runs()
    _fake_run_file(out / "runs" / f"{r[0].run_id}.nc", r[0], "ok")
    _fake_run_file(out / "runs" / f"{r[1].run_id}.nc", r[1], "failed", kind="blow-up")
    _fake_run_file(out / "runs" / f"{r[2].run_id}.nc", r[2], "failed", kind="exception", data=False)
    before = sorted(p.name for p in (out / "runs").iterdir())
    args = ["sweep", str(ROOT / "studies" / "smoke.yaml"), "--out", str(out), "--dry-run"]
    assert cli.main(args) == 0
    assert "4 runs: 1 ok, 1 blow-up (1 kept), 1 raised (run again), 1 missing or incomplete; 2 to run" \
        in capsys.readouterr().out
    assert cli.main(args + ["--retry-failed"]) == 0
    assert ("4 runs: 1 ok, 1 blow-up (0 kept), 1 raised (run again), 1 missing or incomplete; 3 to run "
            "(--retry-failed: blow-ups too)") in capsys.readouterr().out
    assert sorted(p.name for p in (out / "runs").iterdir()) == before  # a dry run writes nothing


def test_particle_and_step_counts_follow_spec_section_6():
    # docs/equations.md, cases, layouts and particle counts: test1 equal-spacing has 560 particles (400 per unit length over 1.4), equal-mass
    # m = 0.002 gives 1.0/0.002 + 0.4/(0.002/0.25) = 500 + 50; test3 equal-spacing 280
    assert particle_count(cases.make_run("test1", layout="equal-spacing")) == 560
    assert particle_count(cases.make_run("test1", layout="equal-mass")) == 550
    assert particle_count(cases.make_run("test3", layout="equal-spacing")) == 280
    assert particle_count(cases.make_run("test1", layout="equal-spacing", refine=4)) == 2240
    # docs/equations.md, time step and integrators: fixed dt = 1e-4 / refine
    assert step_count(cases.make_run("test1")) == 4000
    assert step_count(cases.make_run("test1", refine=2, t_end=0.01)) == 200


def _samples(cls_, case, law, costs, est_ratio=1.0):
    """Finished-run samples of one cost class on the wall-time ``law(particle-steps)``."""
    return [Sample(cls_, case, 1000.0, c / 1000.0, c / 1000.0 / est_ratio, law(c)) for c in costs]


def test_cost_model_recovers_a_linear_law_per_class_and_schedules_longest_first():
    costs = [1e6, 3e6, 1e7, 2e7]
    # two cost classes on two different laws: each is refitted from its own runs only
    fit = CostModel.calibrate(_samples("1d-fixed", "test1", lambda c: 0.2 + 1e-7 * c, costs)
                              + _samples("2d-cfl", "noh-2d", lambda c: 0.5 + 2e-6 * c, costs, est_ratio=0.5))
    assert fit.calibrated_on == 8 and fit.calibrated == {"1d-fixed": 4, "2d-cfl": 4}
    assert fit.overheads["1d-fixed"] == pytest.approx(0.2, rel=1e-6)
    assert fit.rates["1d-fixed"] == pytest.approx(1e-7, rel=1e-6)
    assert fit.overheads["2d-cfl"] == pytest.approx(0.5, rel=1e-6)
    assert fit.rates["2d-cfl"] == pytest.approx(2e-6, rel=1e-6)
    # a cfl case whose finished runs took half the estimated steps: its runs are predicted so
    assert fit.step_ratio == {"noh-2d": pytest.approx(0.5)}
    assert fit.case_rates["test1"] == pytest.approx(1e-7, rel=1e-6)
    # makespan: 3 runs of 4, 3, 3 s on 2 workers -> longest first gives 6 s (4 | 3 + 3)
    configs = [cases.make_run("test1", t_end=t) for t in (0.4, 0.3, 0.3)]
    model = CostModel(0.0, io_s=0.0, rates={"1d-fixed": 1.0 / particle_count(configs[0]) / 1000})  # 1 s per 1000 steps
    assert model.makespan(configs, 2) == pytest.approx(6.0)
    assert model.makespan(configs, 1) == pytest.approx(10.0)
    fit1 = CostModel.calibrate(_samples("1d-fixed", "test1|equal-mass", lambda c: 0.2 + 1e-7 * c, costs))
    assert fit1.predict(configs[0]) == pytest.approx(0.2 + 1e-7 * 550 * 4000 + fit.io_s)  # equal-mass: 550 particles
    # calibration refits the solver's terms only; the cost around the solver keeps its default
    assert fit.io_s == CostModel().io_s
    # a class without finished runs takes its solver's measured rate
    assert CostModel().rate(configs[0]) == pytest.approx(registry.s_per_particle_step(configs[0]))


def test_cost_model_steps_of_a_cfl_case_follow_its_finished_runs():
    """A cfl run's steps are its solver's estimate times the ratio of taken to estimated steps
    of the finished runs of the same case."""
    config = cases.make_run("test3-2d", timestep="cfl")
    est = step_count(config)
    model = CostModel.calibrate(_samples("2d-cfl", "test3-2d|equal-mass", lambda c: 1e-6 * c, [1e6, 2e6, 4e6],
                                         est_ratio=2.0))
    assert model.steps(config) == pytest.approx(2.0 * est)
    assert CostModel().steps(config) == est


def test_progress_without_a_terminal_prints_plain_lines_or_nothing():
    stream = io.StringIO()  # not a TTY
    bar = Progress(total=5, initial=2, desc="sweep x", stream=stream, every=0.0)
    assert bar.mode == "lines"
    bar.update(failed=False)
    bar.update(failed=True)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("sweep x: 3/5 runs done, 0 failed")
    assert lines[1].startswith("sweep x: 4/5 runs done, 1 failed") and "left" in lines[1]
    quiet = io.StringIO()
    bar = Progress(total=5, initial=0, desc="q", mode="none", stream=quiet)
    bar.update(failed=False)
    bar.close()
    assert quiet.getvalue() == ""


# --------------------------------------------------------------------------------------------
# t_end auto never goes past the exact solution; canonical JSON is key-order free
# --------------------------------------------------------------------------------------------

SLAB_IMPACT = """
name: beyond
cases:
  slab:
    materials: {b: {eos: barotropic, rho0: 1.0, Ma: 1.0}}
    regions:
      - {x0: 0.0, x1: 0.7, material: b, rho: 1.0, v: 1.0}
      - {x0: 0.7, x1: 1.0, material: b, rho: 1.0}
    t_end: 1.0
    spacing: 0.01
    mass: 0.01
case: slab
t_end: auto
axes: {scheme: [m, n]}
"""


def test_t_end_auto_stops_at_valid_until_when_the_case_asks_for_more():
    """The case asks for t_end = 1, but its exact solution holds only until two reflected
    rarefactions meet. By hand (barotropic, c = 1/Ma = 1, docs/equations.md, equations of state): symmetric impact at v = 1,
    u* = 1/2; the shock speed s solves s (s - u*) = c^2 (mass and momentum with
    P = c^2 (rho - rho0)), s = (u* + sqrt(u*^2 + 4 c^2))/2. The right shock reaches the right end
    (at rest, x = 1) at t_R = 0.3/s, the left one the left end (moving at 1: x = t) at
    t_L = 0.7/s; each end reflects a rarefaction whose head runs into the star state at
    u* -/+ c = -1/2 (from the right end) and 3/2 (from the left end). The heads meet when
    1 - (t - t_R)/2 = t_L + 3 (t - t_L)/2, i.e. at t = 1/2 + (t_R + t_L)/4 = 1/2 + 1/(4 s): a
    rarefaction meeting a rarefaction, no closed form."""
    s = 0.5 * (0.5 + math.sqrt(0.25 + 4.0))
    runs = loads_study(SLAB_IMPACT, "beyond.yaml").runs()
    assert len(runs) == 2
    for r in runs:
        # tolerance: round-off of the tracker's meeting time and of the Hugoniot root
        assert r.config.t_end == pytest.approx(0.5 + 0.25 / s, rel=1e-12)
    # an explicit t_end is used as given, even past valid_until (the user's choice)
    explicit = loads_study(SLAB_IMPACT.replace("t_end: auto", "t_end: 0.9"), "b.yaml").runs()
    assert {r.config.t_end for r in explicit} == {0.9}


def test_canonical_json_sorts_keys_at_every_level():
    """run_id hashes the canonical JSON (datasets.md: 'stable hash of the canonical
    configuration'): mappings equal up to key order must give the same text and hash."""
    from pipeline.config import canonical_json

    a = {"numerics": {"scheme": "m", "alpha_p": 0.3}, "case": "x", "case_def": {"b": [{"y": 1, "x": 2}], "a": None}}
    b = {"case_def": {"a": None, "b": [{"x": 2, "y": 1}]}, "case": "x", "numerics": {"alpha_p": 0.3, "scheme": "m"}}
    assert canonical_json(a) == canonical_json(b)
    assert canonical_json(a).index('"case"') < canonical_json(a).index('"case_def"') < canonical_json(a).index('"numerics"')
    cfg = cases.make_run("test2", scheme="n", alpha_p=0.3)
    import hashlib
    import json

    # the id is the hash of the sorted JSON of the configuration's dict, whatever order it is in
    rev = dict(reversed(list(json.loads(cfg.to_json()).items())))
    assert cfg.run_id == hashlib.sha256(canonical_json(rev).encode()).hexdigest()[:16]


def test_axis_values_are_sorted_whatever_order_they_are_written_in():
    """Study.axes: numbers ascending, choices in their allowed order (config.SCHEMES,
    LAYOUTS), whatever order the study file lists them in."""
    study = loads_study("name: o\ncase: test2\nt_end: 0.01\naxes:\n  alpha_p: [1.0, 0.0, 0.3]\n"
                        "  scheme: [traditional, m, v]\n  layout: [equal-spacing, equal-mass]\n", "o.yaml")
    assert study.axes["alpha_p"] == [0.0, 0.3, 1.0]
    assert study.axes["scheme"] == ["m", "v", "traditional"]
    assert study.axes["layout"] == ["equal-mass", "equal-spacing"]


def test_cfl_step_estimate_of_a_blast_is_near_the_steps_taken():
    """The a priori cfl step count of a Sedov blast (`sedov-2d-25` of studies/standard2d.yaml,
    2,500 particles) against the steps the run takes: its similarity solution's sound speed
    diverges at the empty centre, and pairing that speed with the shocked shell's h once
    estimated 139 steps as 400,000. Each exact state's own `cfl h / c` gives 348 (measured);
    within 4x of the taken steps is asked (the estimate serves makespans and checkpoints, and
    the initial hot disc's sound speed still makes it an overestimate)."""
    from pipeline import registry
    from pipeline.cases import make_run

    study_cases = load_study(ROOT / "studies" / "standard2d.yaml").extra_cases
    config = make_run("sedov-2d-25", extra=study_cases, scheme="m", alpha_p=0.3, timestep="cfl")
    ds = registry.run(config)
    assert ds.attrs["status"] == "ok"
    taken, estimated = int(ds.attrs["n_steps"]), registry.step_count(config)
    assert 0.25 <= taken / estimated <= 4.0, (taken, estimated)
