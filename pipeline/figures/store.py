"""The runs of ``studies/paper.yaml`` the paper figures draw, found by what the study says.

The study file is the only place the paper's configurations are written. A figure names a run
by the study group that holds it and its values on that group's axes (:class:`PaperRun`);
:class:`RunStore` expands the study swept into a directory (its ``study.yaml``, or the
repository's ``studies/paper.yaml``), picks the one run each selection names and opens its file
(``DIR/runs/<run_id>.nc``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import xarray as xr

from .. import io as pio
from .. import registry
from ..config import ConfigError, RunConfig
from ..study import RunSpec, Study, load_study, same_value

#: the paper study of the repository (used when a directory has no study.yaml of its own)
PAPER_STUDY = Path(__file__).resolve().parents[2] / "studies" / "paper.yaml"
#: integrator of the reproduction of Figs. 1-6: the paper's eqs. (28)-(31) as printed
PAPER_INTEGRATOR = "paper"


@dataclass(frozen=True)
class PaperRun:
    """One run of the paper study: the ``group`` (its ``name:`` in the study file) and the
    run's values on that group's axes (what tells it from the group's other runs)."""

    group: str
    values: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def of(cls, group: str, **values: Any) -> "PaperRun":
        return cls(group, tuple(values.items()))

    def label(self) -> str:
        return self.group + ("[" + ", ".join(f"{k}={v}" for k, v in self.values) + "]" if self.values else "")


#: every run the paper figures draw, by name
PAPER_RUNS: dict[str, PaperRun] = {
    # Fig. 1: test1, m-scheme, equal mass (top) and equal spacing (bottom), alpha_p 0.3; insets 0
    "fig1_top": PaperRun.of("fig1", layout="equal-mass", alpha_p=0.3),
    "fig1_top_inset": PaperRun.of("fig1", layout="equal-mass", alpha_p=0.0),
    "fig1_bottom": PaperRun.of("fig1", layout="equal-spacing", alpha_p=0.3),
    "fig1_bottom_inset": PaperRun.of("fig1", layout="equal-spacing", alpha_p=0.0),
    # Fig. 2: test1, n-scheme (top) and v-scheme (bottom), equal spacing
    "fig2_top": PaperRun.of("fig2", scheme="n"),
    "fig2_bottom": PaperRun.of("fig2", scheme="v"),
    # Fig. 3: test1 at mach_ratio 0.5: m equal mass (top, inset alpha_p 0), n equal spacing
    "fig3_top": PaperRun.of("fig3-top", alpha_p=0.3),
    "fig3_top_inset": PaperRun.of("fig3-top", alpha_p=0.0),
    "fig3_bottom": PaperRun.of("fig3-bottom"),
    # Fig. 4: test2, m equal mass; inset n equal spacing
    "fig4": PaperRun.of("fig4", scheme="m"),
    "fig4_inset": PaperRun.of("fig4", scheme="n"),
    # Figs. 5 and 6: test3, n equal spacing with and without mass flux; inset m equal mass
    "fig5": PaperRun.of("fig5", alpha_p=0.3),
    "fig5_inset_no_flux": PaperRun.of("fig5", alpha_p=0.0),
    "fig5_inset_m": PaperRun.of("fig5-inset-m"),
    # Beyond (a): the traditional scheme on test1 (against the Fig. 1 m-scheme runs)
    "trad_equal_mass": PaperRun.of("beyond-a-traditional", layout="equal-mass"),
    "trad_equal_spacing": PaperRun.of("beyond-a-traditional", layout="equal-spacing"),
    "trad_equal_spacing_hbar": PaperRun.of("beyond-a-hbar"),
    # Beyond (b): the paper's integrator against kdk, at dt0 and dt0/2
    "kdk_fig5": PaperRun.of("beyond-b-test3", integrator="kdk", dt0=1e-4),
    "paper_fig5_half_dt": PaperRun.of("beyond-b-test3", integrator="paper", dt0=5e-5),
    "kdk_fig5_half_dt": PaperRun.of("beyond-b-test3", integrator="kdk", dt0=5e-5),
    "kdk_fig1_top": PaperRun.of("beyond-b-test1", integrator="kdk", dt0=1e-4),
    "paper_fig1_top_half_dt": PaperRun.of("beyond-b-test1", integrator="paper", dt0=5e-5),
    "kdk_fig1_top_half_dt": PaperRun.of("beyond-b-test1", integrator="kdk", dt0=5e-5),
}
#: the group of the traditional scheme with each particle's own h (beyond (a)); its runs are
#: selected by layout, integrator and refine (:meth:`RunStore.own`)
OWN_GROUP = "beyond-a-own"


class MissingRuns(ConfigError):
    """Runs a figure needs are not in the paper directory (or not in its study)."""


def _value(config: RunConfig, key: str) -> Any:
    return config.case.name if key == "case" else getattr(config.numerics, key)


def select(runs: list[RunSpec], run: PaperRun) -> RunSpec:
    """The one run of ``runs`` with ``run``'s values; :class:`MissingRuns` if not exactly one."""
    hits = [r for r in runs if all(same_value(_value(r.config, k), v) for k, v in run.values)]
    if len(hits) != 1:
        raise MissingRuns(f"{run.label()}: {len(hits)} runs of the study match; allowed: exactly one")
    return hits[0]


@dataclass
class RunStore:
    """The runs of the paper study in ``directory/runs/``, found by :class:`PaperRun`.

    Keys are names of :data:`PAPER_RUNS` or :class:`PaperRun` selections. Loaded runs and their
    scores are kept per store; ``exact(key)`` is the exact solution of a run's case at its final
    time (``None`` if it has none there), through :mod:`pipeline.registry`.
    """

    directory: Path
    convergence_dir: Path | None = None
    study_path: Path | None = None
    _runs: dict[Any, xr.Dataset] = field(default_factory=dict)
    _scores: dict[Any, dict[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.directory = Path(self.directory)
        if self.study_path is None:
            own = self.directory / "study.yaml"
            self.study_path = own if own.is_file() else PAPER_STUDY

    @cached_property
    def study(self) -> Study:
        return load_study(self.study_path)

    def _group(self, group: str) -> list[RunSpec]:
        try:
            return self.study.group_runs(group)
        except ConfigError as err:
            raise MissingRuns(str(err)) from None

    def spec(self, key: str | PaperRun) -> RunSpec:
        run = PAPER_RUNS[key] if isinstance(key, str) else key
        return select(self._group(run.group), run)

    def own(self, layout: str, integrator: str, refine: int) -> PaperRun:
        """The own-h traditional run of beyond (a) with these values."""
        return PaperRun.of(OWN_GROUP, layout=layout, integrator=integrator, refine=refine)

    def group_values(self, group: str, key: str) -> list[Any]:
        """The distinct values of ``key`` among the runs of ``group``, sorted."""
        return sorted({_value(r.config, key) for r in self._group(group)})

    def path(self, key: str | PaperRun) -> Path:
        return self.directory / "runs" / f"{self.spec(key).run_id}.nc"

    def has(self, key: str | PaperRun) -> bool:
        try:
            return pio.run_status(self.path(key)) is not None
        except MissingRuns:
            return False

    def require(self, *keys: str | PaperRun) -> None:
        missing = [k if isinstance(k, str) else k.label() for k in keys if not self.has(k)]
        if missing:
            raise MissingRuns(f"{self.directory}: missing runs {', '.join(missing)} (run `pipeline sweep studies/paper.yaml`)")

    def run(self, key: str | PaperRun) -> xr.Dataset:
        if key not in self._runs:
            self.require(key)
            self._runs[key] = pio.open_run(self.path(key))
        return self._runs[key]

    def scores(self, key: str | PaperRun) -> dict[str, Any]:
        if key not in self._scores:
            ds = self.run(key)
            solver = registry.solver_for(int(ds.attrs.get("dimension", 1)))
            self._scores[key] = registry.load(solver.metrics)(ds)
        return self._scores[key]

    def config(self, key: str | PaperRun) -> RunConfig:
        return RunConfig.from_json(self.run(key).attrs["config"])

    def exact(self, key: str | PaperRun):
        """Exact solution of run ``key``'s case at its final snapshot time (or None)."""
        from ..exact import ExactError

        ds = self.run(key)
        try:
            return registry.exact_solution(self.config(key).case, float(ds["time"].values[-1]))
        except ExactError:
            return None
