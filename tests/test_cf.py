"""CF conventions of the three dataset kinds (docs/datasets.md, Conventions): every dataset says
``Conventions = CF-1.10``; every variable has a ``long_name`` and a ``units`` that UDUNITS-2
parses (cf-units bundles UDUNITS-2); the units of test3 (cm, g, us, Mbar) form a coherent system,
so the solver needs no conversion factor; dimensionless problems say ``1`` and name the
problem's unit in the long name.

Real files: a short run and the exact solution of test1 (dimensionless) and test3 (cm-g-us), and
the summaries of two tiny studies aggregated in-process (one case each, and both cases mixed).
"""

from __future__ import annotations

import cf_units
import pytest
import xarray as xr

from pipeline import aggregate as agg
from pipeline import io as pio
from pipeline.cases import make_run
from pipeline.exact import solve_case
from pipeline.oned.solver import run_case
from pipeline.study import loads_study
from pipeline.sweep import prepare_directory

#: 20 steps of dt0 = 1e-4: enough for a real dataset, a fraction of a second each
T_END = 0.002


def _units(ds: xr.Dataset, name: str) -> cf_units.Unit:
    return cf_units.Unit(ds[name].attrs["units"])


def _check_cf(ds: xr.Dataset) -> None:
    assert ds.attrs["Conventions"] == "CF-1.10"
    for name, var in ds.variables.items():
        assert var.attrs.get("long_name"), name
        cf_units.Unit(var.attrs["units"])  # raises ValueError unless UDUNITS-2 parses it


def _write_and_open(ds: xr.Dataset, path) -> xr.Dataset:
    pio.write_dataset(ds, path)
    with xr.open_dataset(path) as f:
        return f.load()


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    out = {}
    for case in ("test1", "test3"):
        cfg = make_run(case, t_end=T_END, snapshots=2)
        out[f"run_{case}"] = _write_and_open(run_case(cfg, progress=False), d / f"run_{case}.nc")
        out[f"exact_{case}"] = _write_and_open(solve_case(cfg.case, 0.05).to_dataset(101), d / f"exact_{case}.nc")
    for name, cases in (("one", "test3"), ("mixed", "[test1, test3]")):
        study = loads_study(f"name: {name}\ncase: {cases}\nt_end: {T_END}\naxes: {{scheme: [m, n]}}\n", f"{name}.yaml")
        sd = d / name
        prepare_directory(study, sd)
        for r in study.runs():
            pio.write_dataset(run_case(r.config, progress=False), sd / "runs" / f"{r.run_id}.nc")
        agg.aggregate(sd, figures=False)
        with xr.open_dataset(sd / "summary.nc") as f:
            out[f"summary_{name}"] = f.load()
    return out


@pytest.mark.parametrize("kind", ["run_test1", "run_test3", "exact_test1", "exact_test3", "summary_one", "summary_mixed"])
def test_every_variable_has_udunits_units_and_a_long_name(files, kind):
    _check_cf(files[kind])


def test_test3_units_are_the_cm_g_us_system_and_coherent(files):
    """1 Mbar = 1e11 Pa = 1e12 g cm-1 s-2 = 1 g cm-1 us-2, so P = rho v^2 and e = v^2 hold with
    factor 1 in these units (what the solver assumes: it never converts). Tolerance 1e-12: the
    conversion is a power of ten computed in floating point."""
    run, ex = files["run_test3"], files["exact_test3"]
    want = {"x": "cm", "time": "us", "rho": "g cm-3", "v": "cm us-1", "P": "Mbar", "e": "Mbar cm3 g-1"}
    for name, units in want.items():
        assert run[name].attrs["units"] == units, name
        if name != "time":
            assert ex[name].attrs["units"] == units, name
    rho, v, P, e = (_units(run, k) for k in ("rho", "v", "P", "e"))
    assert (rho * v ** 2).convert(1.0, P) == pytest.approx(1.0, rel=1e-12)  # pressure = density x speed^2
    assert (v ** 2).convert(1.0, e) == pytest.approx(1.0, rel=1e-12)        # specific energy = speed^2
    x, t, m = _units(run, "x"), _units(run, "time"), _units(run, "m")
    assert (x / t).convert(1.0, v) == pytest.approx(1.0, rel=1e-12)
    assert (rho * x).convert(1.0, m) == pytest.approx(1.0, rel=1e-12)       # mass per unit cross-section
    assert (m * v).convert(1.0, _units(run, "momentum")) == pytest.approx(1.0, rel=1e-12)
    for name in ("kinetic_energy", "internal_energy", "total_energy"):
        assert (m * e).convert(1.0, _units(run, name)) == pytest.approx(1.0, rel=1e-12), name
    # the time coordinate in us is read back as numbers, not decoded into timedeltas
    assert run["time"].dtype.kind == "f" and run["time"].values[-1] == pytest.approx(T_END, rel=1e-12)


def test_dimensionless_problems_say_1_and_name_the_problems_unit(files):
    for kind in ("run_test1", "exact_test1"):
        ds = files[kind]
        for name in ("x", "v", "rho", "P", "e"):
            assert ds[name].attrs["units"] == "1", (kind, name)
            assert "in the problem's unit of" in ds[name].attrs["long_name"], (kind, name)


def test_summary_units_follow_the_cases_unit_system(files):
    one, mixed = files["summary_one"], files["summary_mixed"]
    assert one["L1_P"].attrs["units"] == "Mbar" and one["L1_rho"].attrs["units"] == "g cm-3"
    assert one["wall_time_s"].attrs["units"] == "s" and one["blip_P"].attrs["units"] == "1"
    assert "unit_system" not in one.coords
    # test1 and test3 in one variable: no single unit; each case's system is a coordinate
    assert mixed["L1_P"].attrs["units"] == "1" and "unit_system" in mixed["L1_P"].attrs["long_name"]
    assert dict(zip(mixed["case"].values, mixed["unit_system"].values)) == {"test1": "dimensionless", "test3": "cm-g-us"}
