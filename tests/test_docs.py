"""docs/datasets.md is the NetCDF contract: real files of each kind must match its tables.

One real file of each kind is made in a temporary directory with the commands a user runs: a
``pipeline run`` of 20 steps, a 2D ``pipeline run`` of a user case (500 particles, 40 steps), a
``pipeline exact`` on 50 points, and ``pipeline aggregate`` of a
study of 7 runs of 20-40 steps each (one cell left missing), all in this process (about a
second once Numba is warm). Every row of the page's tables (name, kind, dimensions, type,
units) is checked against the file, and every variable and coordinate of the file must be on
the page, so that the page stays complete as well as true.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "datasets.md"
SECTIONS = ("Run dataset", "2D Run dataset", "Exact dataset", "Summary dataset", "2D Summary dataset")
COLUMNS = ["name", "kind", "dims", "type", "units", "meaning"]

# the study behind the Summary file: it sweeps refine over two values, so that the convergence
# orders (listed "only when the study sweeps refine") are present too
STUDY = """
name: docs-contract
case: test2
t_end: 0.002
fixed:
  layout: equal-spacing
axes:
  scheme: [m, n]
  alpha_p: [0.0, 0.3]
  refine: [1, 2]
"""

# the 2D Run file: a user case of 500 particles (a shock tube across x between walls, periodic
# in y, whose period 0.2 exceeds 2 q_max h = 0.144), run for 40 steps
CASES_2D = """
cases:
  tube-2d:
    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.4}}
    regions:
      - {shape: rect, x0: 0.0, x1: 0.5, material: gas, rho: 1.0, P: 1.0}
      - {shape: rect, x0: 0.5, x1: 1.0, material: gas, rho: 0.125, P: 0.1}
    width: 0.2
    boundaries: {left: wall, right: wall, bottom: periodic, top: periodic}
    t_end: 0.01
    spacing: 0.02
    mass: 4.0e-4
    window: {kind: planar, x: [0.0, 1.0]}
"""


# the 2D Summary: two 2D runs of the tube above (10 steps each), aggregated
STUDY_2D = CASES_2D + """
name: docs-contract-2d
case: tube-2d
t_end: 0.001
fixed:
  layout: equal-spacing
axes:
  scheme: [m, n]
"""

# --------------------------------------------------------------------------------------------
# The page
# --------------------------------------------------------------------------------------------


def _cells(line: str) -> list[str]:
    """Cells of a Markdown table row; ``\\|`` is a literal pipe (inside code spans)."""
    parts = re.split(r"(?<!\\)\|", line.strip())
    return [p.strip().replace("\\|", "|") for p in parts[1:-1]]


def _codes(cell: str) -> list[str]:
    """The code spans of a cell (names, dimensions, units are written as code)."""
    return re.findall(r"`([^`]*)`", cell)


def parse_page(text: str) -> dict[str, list[dict[str, str]]]:
    """``{section: [row, ...]}`` for the first table under each ``## <section>`` heading."""
    tables: dict[str, list[dict[str, str]]] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("## "):
            current = line[3:].strip()
            continue
        if current in SECTIONS and line.startswith("|"):
            rows = tables.setdefault(current, [])
            cells = _cells(line)
            if cells == COLUMNS or set("".join(cells)) <= set("-: "):
                continue  # header and separator
            assert len(cells) == len(COLUMNS), f"{current}: malformed row {line!r}"
            rows.append(dict(zip(COLUMNS, cells)))
        elif current in tables and not line.startswith("|") and tables[current] and line.strip():
            current = None  # the first table of the section has ended
    return tables


@pytest.fixture(scope="module")
def page() -> dict[str, list[dict[str, str]]]:
    tables = parse_page(PAGE.read_text())
    assert set(tables) == set(SECTIONS), f"docs/datasets.md: tables found for {sorted(tables)}"
    return tables


def test_page_parses_into_well_formed_rows(page):
    for section, rows in page.items():
        assert len(rows) >= 5, section
        for row in rows:
            assert row["kind"] in ("coordinate", "variable", "attribute"), row
            assert _codes(row["name"]), f"{section}: name not written as code: {row}"
            if row["kind"] == "attribute":
                assert row["dims"] == "-" and row["units"] == "-", row
                assert row["type"] in ("float", "int", "string", "JSON", "float[2]"), row
            else:
                assert row["type"] in ("float64", "int64", "string", "any"), row
                assert _codes(row["dims"]) and _codes(row["units"]), row


# --------------------------------------------------------------------------------------------
# Real files
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from pipeline import io as pio
    from pipeline.cli import main
    from pipeline.registry import load, solver_for
    from pipeline.oned.solver import run_case
    from pipeline.study import loads_study
    from pipeline.sweep import prepare_directory

    tmp = tmp_path_factory.mktemp("contracts")
    run = tmp / "run.nc"
    assert main(["run", "test1", "--t-end", "0.002", "--snapshots", "2", "--out", str(run)]) == 0
    cases_2d = tmp / "cases2d.yaml"
    cases_2d.write_text(CASES_2D)
    run_2d = tmp / "run2d.nc"
    assert main(["run", "tube-2d", "--cases", str(cases_2d), "--layout", "equal-spacing",
                 "--t-end", "0.004", "--snapshots", "2", "--out", str(run_2d)]) == 0
    exact = tmp / "exact.nc"
    assert main(["exact", "test2", "--points", "50", "--out", str(exact)]) == 0
    study = loads_study(STUDY, "docs-contract.yaml")
    d = tmp / "study"
    prepare_directory(study, d)
    specs = study.runs()
    assert len(specs) == 8
    for spec in specs[:-1]:  # the last cell stays missing
        pio.write_dataset(run_case(spec.config, progress=False), d / "runs" / f"{spec.run_id}.nc")
    assert main(["aggregate", str(d), "--workers", "0", "--no-figures"]) == 0
    study_2d = loads_study(STUDY_2D, "docs-contract-2d.yaml")
    d2 = tmp / "study2d"
    prepare_directory(study_2d, d2)
    for spec in study_2d.runs():
        pio.write_dataset(load(solver_for(2).run)(spec.config, progress=False), d2 / "runs" / f"{spec.run_id}.nc")
    assert main(["aggregate", str(d2), "--workers", "0", "--no-figures"]) == 0
    return {"Run dataset": run, "2D Run dataset": run_2d, "Exact dataset": exact, "Summary dataset": d / "summary.nc",
            "2D Summary dataset": d2 / "summary.nc", "axes_2d": ("problem", "scheme"),
            # the summary's dimensions: case and mach_ratio are one problem dimension
            "axes": ("problem",) + tuple(a for a in study.axes if a not in ("case", "mach_ratio"))}


def _dims(token: str, axes: tuple[str, ...]) -> tuple[str, ...]:
    if token == "axes":
        return axes
    if token.startswith("axes - "):
        drop = token[len("axes - "):]
        return tuple(a for a in axes if a != drop)
    return tuple(d.strip() for d in token.split(","))


def _dtype_ok(dtype: np.dtype, spec: str) -> bool:
    if spec == "float64":
        return dtype == np.float64
    if spec == "int64":
        return dtype == np.int64
    if spec == "string":
        return dtype.kind in "UOS"
    return spec == "any"


def _attr_ok(value, spec: str) -> bool:
    if spec == "string":
        return isinstance(value, str)
    if spec == "JSON":
        if not isinstance(value, str):
            return False
        json.loads(value)  # raises if it is not JSON
        return True
    if spec == "float":
        return isinstance(value, (float, np.floating))
    if spec == "int":
        return isinstance(value, (int, np.integer)) and not isinstance(value, bool)
    if spec == "float[2]":
        arr = np.asarray(value)
        return arr.shape == (2,) and arr.dtype.kind == "f"
    raise AssertionError(f"unknown attribute type {spec!r}")


def _check_array(ds: xr.Dataset, name: str, row: dict, dims: tuple[str, ...], where: str) -> None:
    kind = row["kind"]
    pool = ds.coords if kind == "coordinate" else ds.data_vars
    assert name in pool, f"{where}: {kind} {name!r} listed in docs/datasets.md is not in the file"
    var = ds[name]
    assert var.dims == dims, f"{where}: {name!r} has dims {var.dims}, the page says {dims}"
    assert _dtype_ok(var.dtype, row["type"]), f"{where}: {name!r} is {var.dtype}, the page says {row['type']}"
    units = _codes(row["units"])[0]
    assert var.attrs.get("units") == units, f"{where}: {name!r} units {var.attrs.get('units')!r}, the page says {units!r}"
    assert var.attrs.get("long_name"), f"{where}: {name!r} has no long_name"


@pytest.mark.parametrize("section", SECTIONS)
def test_every_listed_name_is_in_a_real_file_as_listed(page, files, section):
    axes = {"Summary dataset": files["axes"], "2D Summary dataset": files["axes_2d"]}.get(section, ())
    listed: set[str] = set()
    with xr.open_dataset(files[section]) as ds:
        for row in page[section]:
            for name in _codes(row["name"]):
                if name == "<axis>":  # one coordinate per study axis
                    for a in axes:
                        assert a in ds.coords and ds[a].dims == (a,), f"summary: axis {a!r} is not a coordinate"
                        assert ds[a].attrs.get("units") == "1"
                        assert ds[a].attrs.get("long_name") == f"study axis {a}"
                        listed.add(a)
                    continue
                listed.add(name)
                if row["kind"] == "attribute":
                    assert name in ds.attrs, f"{section}: attribute {name!r} listed in docs/datasets.md is not in the file"
                    assert _attr_ok(ds.attrs[name], row["type"]), \
                        f"{section}: attribute {name!r} = {ds.attrs[name]!r} is not of type {row['type']}"
                else:
                    _check_array(ds, name, row, _dims(_codes(row["dims"])[0], axes), section)
        unlisted = sorted(set(ds.variables) - listed)
        assert not unlisted, f"{section}: variables in the file but not in docs/datasets.md: {unlisted}"


def test_run_file_agrees_with_its_own_contract_values(files):
    """What the page says beyond names: first time 0, last t_end; a Run's run_id is the hash of
    its config; status ok with an empty failure; materials indexes material."""
    from pipeline.config import RunConfig

    with xr.open_dataset(files["Run dataset"]) as ds:
        assert float(ds.time[0]) == 0.0 and math.isclose(float(ds.time[-1]), ds.attrs["t_end"], rel_tol=1e-12)
        assert RunConfig.from_json(ds.attrs["config"]).run_id == ds.attrs["run_id"]
        assert ds.attrs["status"] == "ok" and ds.attrs["failure"] == ""
        names = json.loads(ds.attrs["materials"])
        assert int(ds.material.max()) < len(names)
        assert np.allclose(ds.total_energy, ds.kinetic_energy + ds.internal_energy, rtol=0, atol=0)
    with xr.open_dataset(files["Summary dataset"]) as s:
        # the one run left out is a missing cell, not a zero
        assert int((s.status == "missing").sum()) == 1 and s.attrs["n_missing_runs"] == 1
        assert bool(s.L1_P.where(s.status == "missing").isnull().all())


def test_2d_run_file_agrees_with_its_own_contract_values(files):
    """The 2D Run: dimension 2, the case's boundaries, the steps add up to t_end, the energy
    series is the sum of its parts, and the run_id is the hash of its config."""
    from pipeline.config import RunConfig

    with xr.open_dataset(files["2D Run dataset"]) as ds:
        assert ds.attrs["dimension"] == 2 and ds.attrs["status"] == "ok"
        assert json.loads(ds.attrs["boundaries"]) == {"left": "wall", "right": "wall",
                                                      "bottom": "periodic", "top": "periodic"}
        assert json.loads(ds.attrs["box"]) == [0.0, 1.0, 0.0, 0.2]
        assert RunConfig.from_json(ds.attrs["config"]).run_id == ds.attrs["run_id"]
        assert ds.attrs["n_particles"] == ds.sizes["particle"] == 50 * 10  # 1/0.02 x 0.2/0.02
        assert ds.sizes["step"] == ds.attrs["n_steps"] == 40  # t_end 0.004 / dt0 1e-4
        # 40 additions of 1e-4: a few ulps of 0.004
        assert math.isclose(float(ds.dt_step.sum()), ds.attrs["t_end"], rel_tol=1e-13)
        assert float(ds.time[-1]) == ds.attrs["t_end"]
        assert np.array_equal(ds.total_energy, ds.kinetic_energy + ds.internal_energy)


def test_exact_waves_and_events_have_the_listed_keys(files):
    """test2 at t_end has a rarefaction, a contact and a shock, and free-end and Riemann events."""
    with xr.open_dataset(files["Exact dataset"]) as ds:
        waves = json.loads(ds.attrs["waves"])
        events = json.loads(ds.attrs["events"])
    kinds = {w["kind"] for w in waves}
    assert {"shock", "rarefaction", "contact"} <= kinds
    state_keys = {"material", "rho", "v", "P", "e"}
    for w in waves:
        assert {"kind", "position", "speed", "left", "right"} <= set(w), w
        for side in ("left", "right"):
            assert w[side] is None or set(w[side]) == state_keys, w
        if w["kind"] in ("shock", "rarefaction"):
            assert w["family"] in ("left", "right")
        if w["kind"] == "rarefaction":
            assert {"head", "tail", "centre", "vacuum"} <= set(w) and len(w["speed"]) == 2
        if w["kind"] == "contact":
            assert "passive" in w
    allowed = {"free_end", "riemann", "crossing", "enter_fan", "exit_fan", "unsolved"}
    assert {"free_end", "riemann"} <= {e["kind"] for e in events}
    for e in events:
        assert e["kind"] in allowed
        assert {"time", "x", "kind", "incoming", "left", "right", "description"} <= set(e), e
        if e["kind"] == "riemann":
            assert {"P_star", "v_star", "result"} <= set(e)


def test_parser_rejects_what_the_page_must_not_contain():
    """The parser itself: escaped pipes stay inside a cell, and a row with a missing cell fails."""
    row = "| `abs_momentum` | variable | `diag_time` | float64 | `u` | `sum m_i \\|v_i\\|` |"
    assert _cells(row)[5] == "`sum m_i |v_i|`"
    bad = "## Run dataset\n\n| name | kind | dims | type | units | meaning |\n|---|---|---|---|---|---|\n| `x` | variable | `time` |\n"
    with pytest.raises(AssertionError, match="malformed row"):
        parse_page(bad)
