"""Configuration: strict loading, canonical run_id, and the Numba layer's import boundary."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from pipeline import cases
from pipeline.config import Case, ConfigError, Numerics, RunConfig


def test_run_id_ignores_key_order_and_int_float_spelling():
    a = cases.make_run("test2", scheme="n", alpha_p=1, alpha_e=0.5)
    b = cases.make_run("test2", alpha_e=0.5, alpha_p=1.0, scheme="n")
    assert a.run_id == b.run_id
    # a case dict written in another key order is the same case
    d = cases.BUILTIN["test2"]
    shuffled = {k: d[k] for k in reversed(list(d))}
    c = cases.make_run(Case.from_dict("test2", shuffled), scheme="n", alpha_p=1.0, alpha_e=0.5)
    assert c.run_id == a.run_id


def test_run_id_changes_with_any_option():
    base = cases.make_run("test1")
    for opts in ({"scheme": "n"}, {"alpha_p": 0.31}, {"refine": 2}, {"mach_ratio": 0.5}, {"integrator": "paper"}):
        assert cases.make_run("test1", **opts).run_id != base.run_id, opts


def test_config_json_round_trip_is_exact():
    run = cases.make_run("test3", scheme="v", layout="equal-spacing", alpha_e=4.0)
    again = RunConfig.from_json(run.to_json())
    assert again == run
    assert again.run_id == run.run_id


def test_mach_ratio_sets_the_middle_material_and_end_time():
    run = cases.make_run("test1", mach_ratio=0.5)
    assert run.case.material("middle").param("Ma") == 0.5
    assert run.case.material("outer").param("Ma") == 1.0
    assert run.t_end == 0.3  # paper Fig. 3
    assert cases.make_run("test1").t_end == 0.4
    # leaving mach_ratio unset is the paper's ratio 2, the same run
    assert cases.make_run("test1").run_id == cases.make_run("test1", mach_ratio=2.0).run_id


@pytest.mark.parametrize(
    "opts, fragment",
    [
        ({"scheme": "x"}, "allowed: m, n, v, traditional"),
        ({"alpha_p": -0.1}, "alpha_p"),
        ({"refine": 0}, "refine"),
        ({"refine": 1.5}, "integer"),
        ({"layout": "grid"}, "equal-mass, equal-spacing"),
        ({"integrator": "rk4"}, "kdk, paper"),
        ({"bogus": 1}, "unknown key"),
    ],
)
def test_bad_numerics_are_one_line_errors(opts, fragment):
    with pytest.raises(ConfigError) as err:
        cases.make_run("test1", **opts)
    msg = str(err.value)
    assert fragment in msg and "\n" not in msg


def test_mach_ratio_on_a_case_without_mach_material_is_rejected():
    with pytest.raises(ConfigError, match="no material with a Mach number"):
        cases.make_run("test2", mach_ratio=2.0)


def test_unknown_case_names_the_allowed_ones():
    # the message lists every built-in case, sorted: the paper's, the standard problems, the
    # strength cases and the 2D ones (the catalogue's own names; a few named here as a check
    # that each table is in it)
    names = sorted(cases.names())
    assert {"test1", "blast", "ep-piston", "noh-2d", "sedov-2d"} <= set(names)
    with pytest.raises(ConfigError, match="allowed: " + ", ".join(names) + "$"):
        cases.get("test4")


def test_user_case_validation():
    good = {
        "materials": {"a": {"eos": "ideal", "gamma": 1.4}},
        "regions": [{"x0": 0, "x1": 1, "material": "a", "rho": 1, "P": 1}],
        "t_end": 0.1, "spacing": 0.01, "mass": 0.01,
    }
    Case.from_dict("mine", good)
    bad_region = json.loads(json.dumps(good))
    bad_region["regions"][0]["material"] = "b"
    with pytest.raises(ConfigError, match=r"regions\[0\]\.material.*allowed: a"):
        Case.from_dict("mine", bad_region)
    gap = json.loads(json.dumps(good))
    gap["regions"].append({"x0": 1.5, "x1": 2, "material": "a", "rho": 1, "P": 1})
    with pytest.raises(ConfigError, match="must equal the previous region"):
        Case.from_dict("mine", gap)
    missing = json.loads(json.dumps(good))
    del missing["materials"]["a"]["gamma"]
    with pytest.raises(ConfigError, match="gamma"):
        Case.from_dict("mine", missing)


def test_numerics_defaults_are_the_papers():
    n = Numerics()
    assert (n.alpha_p, n.alpha_v, n.beta_v, n.alpha_e) == (0.3, 1.0, 2.0, 0.0)
    assert n.dt0 == 1e-4 and n.eta == 1.2 and n.q_max == 3.0
    assert Numerics(refine=4).dt == pytest.approx(2.5e-5)


def test_numba_layer_imports_no_heavy_libraries():
    code = (
        "import sys, pipeline.sph1d, pipeline.sph2d, pipeline.sph.strength, pipeline.sph.eos; "
        "bad = [m for m in ('xarray', 'dask', 'distributed', 'matplotlib', 'pandas') if m in sys.modules]; "
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
