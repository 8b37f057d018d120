"""Reference runs: a converged high-resolution SPH run that scores a case with no exact solution
(docs/exact.md, reference runs).

A case whose ``reference`` key is set (run options, e.g. ``{scheme: v, refine: 8, timestep:
cfl}``) is scored against the final snapshot of that run, stored as
``<REFERENCE_DIR>/<case>.nc`` by :func:`build` (``pipeline reference CASE``; ``make standard``
builds it when missing). :func:`solve_case` is the 1D solver's ``exact`` entry of
:mod:`pipeline.registry`: it returns the exact solution of a case without ``reference`` and a
:class:`ReferenceSolution` otherwise, with the same ``sample`` / ``interface_position`` /
``domain`` the metrics use.

Convergence is shown, not assumed: :func:`build` also runs the reference configuration at half
and a quarter of its refine level and stores the volume-weighted L1 differences between
consecutive levels (``convergence`` attribute, JSON), which fall roughly by half per level for a
first-order converging scheme.
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..config import REFERENCE_DIR, REFERENCE_LEVELS, Case, RunConfig
from ..exact.material import ExactError

QUANTITIES = ("rho", "v", "P", "e")


def reference_config(case: Case, refine: int | None = None) -> RunConfig:
    """The reference run of ``case`` (at ``refine`` instead of its own level if given)."""
    from ..cases import make_run

    if case.reference is None:
        raise ExactError(f"case {case.name!r} has no reference run (its exact solution scores it)")
    opts: dict[str, Any] = dict(case.reference)
    if refine is not None:
        opts["refine"] = refine
    return make_run(case, **opts)


def reference_path(case: Case, root: str | Path | None = None) -> Path:
    return Path(REFERENCE_DIR if root is None else root) / f"{case.name}.nc"


class ReferenceSolution:
    """The final snapshot of a reference run, sampled like an exact solution: linear
    interpolation between the particles (sorted by position), NaN outside them."""

    def __init__(self, case: Case, t: float, ds) -> None:
        self.case = case
        self.t = float(t)
        final = ds.isel(time=-1)
        t_ref = float(final["time"])
        if not math.isclose(t_ref, self.t, rel_tol=1e-9, abs_tol=1e-12):
            raise ExactError(f"case {case.name!r}: the reference run ends at t = {t_ref:g}, not at t = {self.t:g}")
        x = np.asarray(final["x"], dtype=float)
        order = np.argsort(x, kind="stable")
        self._x = x[order]
        self._q = {q: np.asarray(final[q], dtype=float)[order] for q in QUANTITIES}
        self._mat = np.asarray(ds["material"], dtype=np.int64)[order]
        x0 = np.asarray(ds["x"].isel(time=0), dtype=float)
        self._x0 = x0[order]
        self.config = str(ds.attrs.get("config", ""))
        self.convergence = json.loads(ds.attrs.get("convergence", "[]"))

    @property
    def domain(self) -> tuple[float, float]:
        return float(self._x[0]), float(self._x[-1])

    def sample(self, x) -> dict[str, np.ndarray]:
        x = np.asarray(x, dtype=float)
        inside = (x >= self._x[0]) & (x <= self._x[-1])
        out = {q: np.where(inside, np.interp(x, self._x, v), np.nan) for q, v in self._q.items()}
        near = np.clip(np.searchsorted(self._x, x), 0, self._x.size - 1)
        out["material"] = np.where(inside, self._mat[near], -1)
        return out

    def interface_position(self, x0: float) -> float:
        """Where the particle that started nearest ``x0`` is at ``t``."""
        return float(self._x[int(np.argmin(np.abs(self._x0 - x0)))])


@functools.lru_cache(maxsize=32)
def _load(path: str, mtime: float, case: Case, t: float) -> ReferenceSolution:
    from ..io import open_run

    with open_run(path) as ds:
        return ReferenceSolution(case, t, ds)


def load(case: Case, t: float, root: str | Path | None = None) -> ReferenceSolution:
    """The stored reference of ``case`` at ``t``; :class:`ExactError` if it is missing, failed or
    ends at another time."""
    path = reference_path(case, root)
    if not path.is_file():
        raise ExactError(f"case {case.name!r}: no reference run at {str(path)!r}; build it with "
                         f"`pipeline reference {case.name}`")
    return _load(str(path), path.stat().st_mtime, case, float(t))


def solve_case(case, t: float):
    """The 1D solver's exact entry: the exact solution, or the reference where the case has one."""
    if getattr(case, "reference", None) is not None:
        return load(case, t)
    from ..exact import solve_case as exact_solve

    return exact_solve(case, t)


def reference_run(case) -> RunConfig | None:
    """The 1D ``reference_run`` entry of the registry: the reference run that scores ``case``,
    or ``None`` when its exact solution does."""
    return reference_config(case) if getattr(case, "reference", None) is not None else None


def valid_until(case) -> float:
    """The 1D ``valid_until`` entry of the registry: ``math.inf`` for a case scored by its
    reference run (a converged run holds at any time), else the exact solution's
    (:func:`pipeline.exact.valid_until`)."""
    if getattr(case, "reference", None) is not None:
        return math.inf
    from ..exact import valid_until as exact_valid_until

    return float(exact_valid_until(case))


def level_difference(fine, coarse) -> dict[str, float]:
    """Volume-weighted L1 difference of each quantity between the final snapshots of two runs
    of one case, over the finer run's particles (docs/equations.md, metrics)."""
    from ..metrics import l1_errors

    f = fine.isel(time=-1)
    sampler = ReferenceSolution(_case_of(coarse), float(f["time"]), coarse)
    x = np.asarray(f["x"], dtype=float)
    values = {q: np.asarray(f[q], dtype=float) for q in QUANTITIES}
    res = l1_errors(np.asarray(fine["m"], dtype=float), np.asarray(f["rho"], dtype=float), values, sampler.sample(x))
    return {k: v for k, v in res.items() if k.startswith("L1_")}


def _case_of(ds) -> Case:
    return RunConfig.from_json(ds.attrs["config"]).case


def build(case: Case, levels: int = REFERENCE_LEVELS, progress: bool = False):
    """Run the reference of ``case`` at its refine level and at 1/2, 1/4, ... of it (``levels``
    runs in all); the finest Run dataset with a ``convergence`` attribute: for each coarser
    level, its refine and its L1 difference to the next finer level. :class:`ExactError` if a
    run fails (a reference must not be a blow-up)."""
    from ..registry import run

    top = reference_config(case)
    refines = [top.numerics.refine // 2 ** k for k in range(levels) if top.numerics.refine // 2 ** k >= 1]
    runs = []
    for r in sorted(set(refines)):
        ds = run(reference_config(case, r), progress=progress)
        if ds.attrs.get("status") != "ok":
            raise ExactError(f"reference of {case.name!r} at refine {r} failed: {ds.attrs.get('failure', '')}")
        runs.append((r, ds))
    table = []
    for (r0, coarse), (r1, fine) in zip(runs, runs[1:]):
        table.append({"refine": r0, "against_refine": r1, **level_difference(fine, coarse)})
    finest = runs[-1][1]
    finest.attrs["convergence"] = json.dumps(table, allow_nan=False)
    finest.attrs["title"] = f"Reference run of case {case.name} (refine {runs[-1][0]}): it scores the case"
    return finest, table
