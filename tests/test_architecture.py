"""The architecture docs/architecture.md describes: the dimension known only to the registry,
one catalogue of built-in cases, and a "where to make a change" table that is true.

- no module outside the solver packages imports a solver's internals (the import graph of
  tests/test_import_cycles.py, imports inside functions included), branches on a dimension
  number or tests a case's class;
- every registry entry of every solver resolves, and the page lists every entry;
- the built-in cases have one catalogue (:mod:`pipeline.cases`), their names unique;
- every file the change table names exists, and every kind of change has its row.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from pipeline import cases, registry
from pipeline.oned import paper_cases, standard_cases, strength_cases
from pipeline.twod import cases as cases_2d
from test_import_cycles import import_graph

ROOT = Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "architecture.md").read_text()

#: the solvers' own packages, one pair per dimension: the Python layer (solver, layouts, cases,
#: exact solutions, metrics, cost answers) and its Numba loops, siblings over the shared core
SOLVER_PACKAGES = ("pipeline.oned", "pipeline.sph1d", "pipeline.twod", "pipeline.sph2d")
#: the 1D loops (pipeline/sph itself is the pair physics and EOS every dimension shares)
SPH_1D = ("pipeline.sph1d",)
#: importers allowed to reach into a solver: its benchmarks, the registry's lookups, the
#: catalogue reading the cases' data, and `pipeline reference` building the 1D reference runs
#: (``Case.reference``, a 1D case key)
ALLOWED = {"pipeline.benchmarks": None,
           "pipeline.cases": {"pipeline.twod.cases", "pipeline.oned.paper_cases",
                              "pipeline.oned.standard_cases", "pipeline.oned.strength_cases"},
           "pipeline.cli.reference": {"pipeline.oned.reference"}}
KINDS = ("a scheme", "an EOS", "a dissipation term", "a boundary", "a run option", "a metric",
         "a figure", "a case", "a command", "a dimension")


def _inside(mod: str, packages) -> bool:
    return any(mod == p or mod.startswith(p + ".") for p in packages)


def test_no_module_outside_the_solvers_imports_their_internals():
    bad = []
    for mod, deps in import_graph().items():
        if _inside(mod, SOLVER_PACKAGES + ("pipeline.sph", "pipeline.registry")):
            continue
        allowed = next((v for k, v in ALLOWED.items() if _inside(mod, (k,))), set())
        if allowed is None:
            continue
        for d in sorted(deps):
            if _inside(d, SOLVER_PACKAGES + SPH_1D) and d not in allowed:
                bad.append(f"{mod} imports {d}")
    assert not bad, bad


_BRANCH = re.compile(r"\b(?:dim|dimension)\b\)?\s*(?:==|!=|>=|<=|<|>)\s*\d|isinstance\([^)]*\bCase\w*\)")


def test_nothing_outside_the_solvers_branches_on_the_dimension():
    """No ``dimension == 2`` (or ``dim != 1``) and no ``isinstance(case, Case2D)`` outside the
    solver packages; :mod:`pipeline.config` may check the value a 1D case dict declares."""
    bad = []
    for path in sorted((ROOT / "pipeline").rglob("*.py")):
        rel = path.relative_to(ROOT)
        mod = ".".join(rel.with_suffix("").parts)
        if _inside(mod, SOLVER_PACKAGES + ("pipeline.sph", "pipeline.registry", "pipeline.config")):
            continue
        for k, line in enumerate(path.read_text().splitlines(), 1):
            if _BRANCH.search(line.split("#")[0]):
                bad.append(f"{rel}:{k}: {line.strip()}")
    assert not bad, bad
    assert _BRANCH.search("if dim == 2:") and _BRANCH.search("isinstance(case, Case2D)")


@pytest.mark.parametrize("dim", sorted(registry.SOLVERS))
def test_every_registry_entry_resolves_and_is_documented(dim):
    solver = registry.SOLVERS[dim]
    for f in dataclasses.fields(solver):
        value = getattr(solver, f.name)
        assert f"`{f.name}`" in PAGE, f"docs/architecture.md does not name the registry entry {f.name}"
        if isinstance(value, str) and (value or f.name != "warmup_parts"):  # optional entry
            assert registry.load(value) is not None, value


def test_one_catalogue_of_built_in_cases():
    parts = (paper_cases.BUILTIN, standard_cases.BUILTIN, strength_cases.BUILTIN, cases_2d.BUILTIN)
    names = [n for p in parts for n in p]
    assert len(names) == len(set(names)), "a built-in case name is defined twice"
    assert set(cases.names()) == set(names)
    for n in names:
        assert cases.get(n).name == n


def test_the_change_table_names_existing_files_and_every_kind():
    section = PAGE.split("## Where to make a change", 1)[1].split("\n## ", 1)[0]
    rows = {line.split("|")[1].strip(): line for line in section.splitlines() if line.startswith("| ")}
    missing = [k for k in KINDS if k not in rows]
    assert not missing, f"no row for {missing}"
    paths = set(re.findall(r"`((?:pipeline|studies|tests)/[\w./]+|Makefile)`", section))
    assert len(paths) > 30
    absent = sorted(p for p in paths if not (ROOT / p).exists())
    assert not absent, f"docs/architecture.md names files that do not exist: {absent}"
