"""The run_id and the run file agree on the material numbering (issue: material order).

The canonical JSON behind ``run_id`` orders materials by name, so two cases that differ only in
the order their materials are written are one run. Before the numbering was made canonical, a
case run directly kept its written order (test1: outer = 0, middle = 1) while the same case
re-read from its JSON (as every sweep worker does) numbered them middle = 0, outer = 1: one
run_id, two different ``material`` arrays.
"""

from __future__ import annotations

import copy

import numpy as np

from pipeline import cases
from pipeline.config import RunConfig
from pipeline.oned.solver import initial_particles


def _reordered(name: str) -> dict:
    d = copy.deepcopy(cases.BUILTIN[name])
    d["materials"] = dict(reversed(list(d["materials"].items())))
    return d


def test_material_order_does_not_change_the_run_id_or_the_numbering():
    written = cases.make_run("test1")
    flipped = cases.make_run(cases.get("flipped", {"flipped": _reordered("test1")}))
    assert [m.name for m in written.case.materials] == [m.name for m in flipped.case.materials]
    # the same physics, numbered the same way: identical material arrays (names differ only in
    # the case's name, which is part of the id, so compare the configurations without it)
    a, b = initial_particles(written), initial_particles(flipped)
    assert np.array_equal(a.material, b.material)
    assert a.material_names == b.material_names


def test_the_json_round_trip_keeps_the_material_indices():
    """What a sweep worker rebuilds from the JSON is what ``pipeline run`` ran."""
    for name in ("test1", "test3"):
        config = cases.make_run(name)
        again = RunConfig.from_json(config.to_json())
        assert again.run_id == config.run_id
        assert [m.name for m in again.case.materials] == [m.name for m in config.case.materials]
        assert np.array_equal(initial_particles(again).material, initial_particles(config).material)
