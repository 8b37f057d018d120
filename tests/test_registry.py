"""The solver registry (pipeline/registry.py): a case's dimension chooses its solver; running,
exact solutions, scoring and case parsing all go through it; labels and the dimension key never
change a run_id; the run flags and the defaults come from one place (pipeline/config.py)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import pytest

from pipeline import cases, registry
from pipeline.cli import build_parser
from pipeline.cli.run import add_numerics_flags, option_help
from pipeline.config import Case, ConfigError, Numerics, RunConfig


def test_every_registered_entry_point_imports_and_is_callable():
    for dim, solver in registry.SOLVERS.items():
        assert solver.dimension == dim
        for field in ("run", "exact", "metrics", "warmup", "case_from_dict", "valid_until", "reference_run",
                      "particle_count", "step_count", "memory_bytes", "cost_class"):
            assert callable(registry.load(getattr(solver, field))), (dim, field)


@pytest.mark.parametrize("bad", [0, 3, "1", 1.0, True, None])
def test_an_unknown_dimension_is_a_one_line_error_naming_the_allowed_ones(bad):
    with pytest.raises(ConfigError) as err:
        registry.solver_for(bad)
    msg = str(err.value)
    assert "\n" not in msg and repr(bad) in msg
    assert "allowed: " + ", ".join(str(d) for d in sorted(registry.SOLVERS)) in msg


def test_a_case_dictionary_chooses_its_solver_by_its_dimension(monkeypatch):
    """A second solver is one SOLVERS entry: a case saying ``dimension: 7`` is built by the
    entry for 7 (here a stand-in), with no change anywhere else."""
    data = dict(cases.BUILTIN["test2"])
    built = []

    def fake_from_dict(name, d):
        built.append((name, d["dimension"]))
        return "a 7-dimensional case"

    monkeypatch.setitem(registry.SOLVERS, 7, dataclasses.replace(registry.SOLVERS[1], dimension=7,
                                                                 case_from_dict="fake:from_dict"))
    monkeypatch.setattr(registry, "load", lambda ref: fake_from_dict if ref == "fake:from_dict" else None)
    assert registry.case_from_dict("tube7", {**data, "dimension": 7}) == "a 7-dimensional case"
    assert built == [("tube7", 7)]
    # a run file's configuration is parsed the same way (RunConfig.from_dict, e.g. on a worker)
    cfg = {"case": "tube7", "case_def": {**data, "dimension": 7}, "numerics": {}}
    assert RunConfig.from_dict(cfg).case == "a 7-dimensional case"
    assert built == [("tube7", 7), ("tube7", 7)]


def test_dimension_and_units_keys_keep_every_run_id():
    """``dimension: 1`` is omitted from the canonical dictionary, and ``units`` labels the output
    without entering the run_id: saying either explicitly, or labelling a case differently,
    names the same run; a key that changes the computation (``description`` already did in
    version 0.1, ``spacing`` does) changes it."""
    base = cases.make_run("test2")
    explicit = cases.make_run(registry.case_from_dict("test2", {**cases.BUILTIN["test2"], "dimension": 1}))
    assert explicit.run_id == base.run_id and "dimension" not in base.case.to_dict()
    relabelled = dataclasses.replace(base, case=dataclasses.replace(base.case, units="cm-g-us"))
    assert relabelled.run_id == base.run_id and relabelled.to_dict() != base.to_dict()
    assert json.loads(relabelled.to_json())["case_def"]["units"] == "cm-g-us"  # the file still says it
    finer = dataclasses.replace(base, case=dataclasses.replace(base.case, spacing=base.case.spacing / 2))
    assert finer.run_id != base.run_id
    # test3 declares its units; its JSON round trip keeps them (and the id)
    t3 = cases.make_run("test3")
    back = RunConfig.from_json(t3.to_json())
    assert back.case.units == "cm-g-us" and back.run_id == t3.run_id


@pytest.mark.parametrize("bad, words", [({"units": "SI"}, ["units", "'SI'", "cm-g-us"]),
                                        ({"dimension": "one"}, ["dimension", "'one'", "allowed: 1"])])
def test_bad_units_or_dimension_is_a_one_line_error(bad, words):
    with pytest.raises(ConfigError) as err:
        registry.case_from_dict("t", {**cases.BUILTIN["test2"], **bad})
    assert all(w in str(err.value) for w in words) and "\n" not in str(err.value)


def test_running_and_exact_solutions_go_through_the_registry(monkeypatch):
    seen = []
    cfg = cases.make_run("test1", t_end=0.001)
    fake = dataclasses.replace(registry.SOLVERS[1], run="x:run", exact="x:exact")
    monkeypatch.setitem(registry.SOLVERS, 1, fake)
    monkeypatch.setattr(registry, "load", lambda ref: (lambda *a, **k: seen.append((ref, a, k)) or ref))
    assert registry.run(cfg, progress=False) == "x:run"
    assert registry.exact_solution(cfg.case, 0.1) == "x:exact"
    assert seen[0] == ("x:run", (cfg,), {"progress": False}) and seen[1] == ("x:exact", (cfg.case, 0.1), {})


def test_every_numerics_field_is_a_run_flag_whose_help_shows_the_fields_default():
    """`pipeline run` flags are generated: one per field, ``default=None`` (the field's own
    default applies), the help text from the field's metadata with that default."""
    p = argparse.ArgumentParser()
    add_numerics_flags(p)
    flags = {a.dest: a for a in p._actions if a.dest != "help"}
    assert set(flags) == set(Numerics.field_names())
    for f in dataclasses.fields(Numerics):
        action = flags[f.name]
        assert action.option_strings == [f"--{f.name.replace('_', '-')}"] and action.default is None
        assert action.help == option_help(f) and f.metadata["help"] in action.help
        if f.default is not None:
            shown = f"{f.default:g}" if isinstance(f.default, float) else str(f.default)
            assert action.help.endswith(f"(default {shown})"), action.help
    # parsing: values arrive typed, unset ones as None, and make_run fills in the defaults
    args = build_parser().parse_args(["run", "test1", "--alpha-p", "0.1", "--refine", "2", "--scheme", "n"])
    opts = {n: getattr(args, n) for n in Numerics.field_names()}
    assert (opts["alpha_p"], opts["refine"], opts["scheme"], opts["alpha_v"]) == (0.1, 2, "n", None)
    num = cases.make_run("test1", **opts).numerics
    assert (num.alpha_p, num.refine, num.alpha_v, num.beta_v) == (0.1, 2, Numerics().alpha_v, Numerics().beta_v)


def test_the_figures_and_the_summary_find_the_metrics_by_the_files_dimension(monkeypatch, tmp_path):
    """aggregate.score_run opens the file and calls the metrics of its ``dimension``."""
    import numpy as np
    import xarray as xr

    from pipeline import aggregate

    path = tmp_path / "r.nc"
    xr.Dataset({"x": ("particle", np.zeros(2), {"units": "1", "long_name": "x"})},
               attrs={"dimension": 7, "run_id": "r"}).to_netcdf(path)
    monkeypatch.setitem(registry.SOLVERS, 7, dataclasses.replace(registry.SOLVERS[1], dimension=7, metrics="m7:score"))
    real_load = registry.load
    monkeypatch.setattr(registry, "load", lambda ref: (lambda ds: {"run_id": ds.attrs["run_id"], "dim": 7})
                        if ref == "m7:score" else real_load(ref))
    assert aggregate.score_run(path) == {"run_id": "r", "dim": 7}
    rec = aggregate.score_run(tmp_path / "missing.nc")  # unreadable: reported, not raised
    assert rec["status"] == "missing" and math.isnan(rec["L1_P"])


def test_execution_options_reach_only_the_solvers_that_take_them(monkeypatch):
    """``--threads`` for a 1D case is a one-line error; a sweep's request for one thread and a
    checkpoint directory reaches the 2D solver and is dropped for the 1D one."""
    seen = {}

    def fake_run(config, progress=None, **kw):
        seen.update(kw)
        return "ran"

    import sys
    import types

    mod = types.ModuleType("fake_exec_solver")
    mod.run = fake_run
    monkeypatch.setitem(sys.modules, "fake_exec_solver", mod)
    registry.load.cache_clear()
    one = dataclasses.replace(registry.SOLVERS[1], run="fake_exec_solver:run")
    two = dataclasses.replace(registry.SOLVERS[2], run="fake_exec_solver:run")
    monkeypatch.setitem(registry.SOLVERS, 1, one)
    monkeypatch.setitem(registry.SOLVERS, 2, two)
    config = cases.make_run("test2")
    with pytest.raises(ConfigError, match=r"^threads: not an option of the 1D solver; allowed: none$"):
        registry.run(config, threads=2)
    assert registry.run(config, strict=False, threads=1, checkpoint_dir="/tmp/x") == "ran"
    assert seen == {}
    assert registry.run(config, threads=None) == "ran"  # unset options are not passed
    config2 = cases.make_run("test3-2d")
    assert registry.run(config2, threads=2, checkpoint_dir="ck") == "ran"
    assert seen == {"threads": 2, "checkpoint_dir": "ck"}
    registry.load.cache_clear()
