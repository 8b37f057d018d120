"""The solvers of the pipeline, one per dimension, and how a case finds its own.

A case says its dimension (the case-dict key ``dimension``, default 1). Everything that runs a
configuration, solves a case exactly, scores a run file or parses a case goes through
:func:`solver_for` with that dimension, never through an ``if dim == 2`` branch: a new solver is
a sibling package plus one :data:`SOLVERS` entry (``docs/architecture.md``).

Each entry names its functions as ``"module:function"`` strings, imported only when first used
(:func:`load`), so that parsing a study imports no Numba kernels and a 1D sweep never imports
the 2D solver.
"""

from __future__ import annotations

import functools
import importlib
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from .checks import ConfigError


@dataclass(frozen=True)
class Solver:
    """One solver: its dimension and the ``"module:function"`` of each of its entry points.

    - ``run``: ``(config: RunConfig, **kw) -> xr.Dataset`` (the Run dataset)
    - ``exact``: ``(case, t: float) -> exact solution`` (``.sample``, ``.to_dataset``, ...)
    - ``metrics``: ``(ds: xr.Dataset, exact=None) -> dict`` (the scores of one Run dataset)
    - ``warmup``: ``(strength: bool = True) -> None`` (compile every kernel, the strength path
      only with ``strength``; once per process or Dask worker)
    - ``warmup_parts``: ``() -> ((name, () -> None), ...)`` or ``""`` (none): a cold warm-up in
      parts, the first before the others, the others compiling disjoint sets of cached kernels,
      so that the processes of a new cluster take them side by side before ``warmup``
      (:func:`pipeline.cluster.warmup`)
    - ``case_from_dict``: ``(name: str, data: Mapping) -> case``
    - ``valid_until``: ``(case) -> float``, the time up to which what scores the case's runs
      holds (``math.inf``: no limit, e.g. a reference run scores it); raises
      :class:`~pipeline.exact.ExactError` for a case nothing scores (the sweep's note on runs
      past it, :func:`valid_until`)
    - ``reference_run``: ``(case) -> RunConfig | None``, the reference run that scores the case
      in place of an exact solution (docs/exact.md, reference runs), ``None`` when its exact
      solution does
    - ``exact_limit``: ``(case) -> (float, str)``, until when the case's exact solution holds
      and what ends it there (``pipeline exact``)
    - ``events``: ``(case) -> list[dict]``, the wave tracker's events (``pipeline exact
      --events``; a one-line ConfigError for a solver without a tracker)
    - ``particle_count``: ``(config) -> int``, the run's particles, from the case alone (no
      particles built: the sweep's cost model and the memory guard ask it of every run)
    - ``step_count``: ``(config) -> float``, the run's steps: counted for a ``fixed`` step,
      estimated from the case's sound speeds, velocities and spacing for ``cfl``
    - ``memory_bytes``: ``(config) -> float``, the run's peak memory, from the solver's measured
      bytes per particle (the memory guard of ``pipeline run`` and ``pipeline sweep``); a solver
      whose ``execution`` has ``low_memory`` takes ``(config, low_memory=True)`` too
    - ``cost_class``: ``(config) -> str``, the runs sharing one cost per particle-step (solver
      and time-step mode, e.g. ``"2d-cfl"``), calibrated separately by the sweep's cost model
    - ``s_per_particle_step``: ``(config) -> float``, the solver's measured seconds per
      particle-step for the run's cost class, before finished runs calibrate it
    - ``run_figure``: ``(fig, snap, ds, config, exact, out) -> [ax, ax]``, the per-particle
      panels of ``pipeline show`` (:func:`pipeline.figures.run.run_figure`), returning the two
      axes left for the drifts and the step sizes
    - ``sample_rates``: ``(scheme, seed=0, boundary="free", mirrored=False, **options) -> dict``,
      the rates of a small random two-material state in vector form (``m, x, v, rho, e, P,
      drho, dv, de, drho_scheme, de_scheme``; ``x, v, dv`` of shape ``(N, dimension)``):
      what the physics suites test every registered solver on (tests/test_physics_solvers.py)
    - ``run_variables``: the per-particle variables every Run dataset of the solver holds
      (``pipeline show`` checks a file has them)
    - ``figure_size``: ``(width, height)`` in inches of ``pipeline show``'s figure
    - ``scores``: ``"module:NAME"`` of the tuple of score names ``metrics`` returns (the
      summary's float variables: :func:`pipeline.aggregate.extra_float_vars`)
    - ``execution``: the keyword arguments of ``run`` beyond ``progress`` that say how to run,
      never what is computed (so they are not part of the run_id): ``threads`` (a result is
      bit-identical for any thread count), ``checkpoint_dir`` (restart from a checkpoint),
      ``checkpoint`` (``True``: write one at every snapshot; ``None``: when the run is long),
      ``low_memory`` (2D: the neighbour list keeps no kernel values; the same bits, less memory,
      more time)
    """

    dimension: int
    run: str
    exact: str
    metrics: str
    warmup: str
    case_from_dict: str
    valid_until: str
    reference_run: str
    exact_limit: str
    events: str
    particle_count: str
    step_count: str
    memory_bytes: str
    cost_class: str
    s_per_particle_step: str
    run_figure: str
    sample_rates: str
    run_variables: tuple[str, ...]
    figure_size: tuple[float, float]
    scores: str
    execution: tuple[str, ...] = ()
    warmup_parts: str = ""


#: the registered solvers by dimension
SOLVERS: dict[int, Solver] = {
    1: Solver(
        dimension=1,
        run="pipeline.oned.solver:run_case",
        exact="pipeline.oned.reference:solve_case",  # the exact solution, or a reference run
        metrics="pipeline.oned.metrics:run_metrics",
        warmup="pipeline.oned.solver:warmup",
        case_from_dict="pipeline.config:case_from_dict",
        valid_until="pipeline.oned.reference:valid_until",
        reference_run="pipeline.oned.reference:reference_run",
        exact_limit="pipeline.exact:limit",
        events="pipeline.exact:events",
        particle_count="pipeline.oned.cost:particle_count",
        step_count="pipeline.oned.cost:step_count",
        memory_bytes="pipeline.oned.cost:memory_bytes",
        cost_class="pipeline.oned.cost:cost_class",
        s_per_particle_step="pipeline.oned.cost:s_per_particle_step",
        run_figure="pipeline.figures.run:draw_1d",
        sample_rates="pipeline.oned.solver:sample_rates",
        run_variables=("x", "v", "rho", "P", "e"),
        figure_size=(11.0, 10.0),
        scores="pipeline.oned.metrics:ALL_SCORES",
    ),
    2: Solver(
        dimension=2,
        run="pipeline.twod.solver:run_case",
        exact="pipeline.twod.exact:solve_case",
        metrics="pipeline.twod.metrics:run_metrics",
        warmup="pipeline.twod.solver:warmup",
        case_from_dict="pipeline.twod.config:case_from_dict",
        valid_until="pipeline.twod.exact:valid_until",
        reference_run="pipeline.twod.exact:reference_run",
        exact_limit="pipeline.twod.exact:limit",
        events="pipeline.twod.exact:events",
        particle_count="pipeline.twod.cost:particle_count",
        step_count="pipeline.twod.cost:step_count",
        memory_bytes="pipeline.twod.cost:memory_bytes",
        cost_class="pipeline.twod.cost:cost_class",
        s_per_particle_step="pipeline.twod.cost:s_per_particle_step",
        execution=("threads", "checkpoint_dir", "checkpoint", "low_memory"),
        warmup_parts="pipeline.twod.solver:warmup_parts",
        run_figure="pipeline.figures.run:draw_2d",
        sample_rates="pipeline.twod.solver:sample_rates",
        run_variables=("x", "y", "vx", "vy", "rho", "P", "e"),
        figure_size=(13.0, 8.0),
        scores="pipeline.twod.metrics:SCORES",
    ),
}


def solver_for(dimension: Any) -> Solver:
    """The solver of ``dimension``; :class:`ConfigError` naming the allowed dimensions."""
    if isinstance(dimension, bool) or not isinstance(dimension, int) or dimension not in SOLVERS:
        allowed = ", ".join(str(d) for d in sorted(SOLVERS))
        raise ConfigError(f"dimension: got {dimension!r}; allowed: {allowed}")
    return SOLVERS[dimension]


@functools.lru_cache(maxsize=None)
def load(ref: str) -> Callable:
    """The callable named by ``"module:function"`` (an attribute path after the colon, such
    as ``Class.method``, is followed), imported on first use."""
    module_name, _, attr = ref.partition(":")
    if not module_name or not attr:
        raise ValueError(f"registry reference {ref!r}: expected 'module:function'")
    obj: Any = importlib.import_module(module_name)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def dimension_of(data: Mapping[str, Any], ctx: str = "") -> int:
    """The ``dimension`` a case dictionary declares (1 when it says nothing), checked."""
    dim = data.get("dimension", 1) if isinstance(data, Mapping) else 1
    try:
        solver_for(dim)
    except ConfigError as err:
        raise ConfigError(f"{ctx}.{err}" if ctx else str(err)) from None
    return dim


def case_from_dict(name: str, data: Mapping[str, Any]):
    """A case object from its dictionary, built by the solver of the dimension it declares."""
    dim = dimension_of(data, f"cases.{name}")
    return load(solver_for(dim).case_from_dict)(name, data)


def exact_solution(case, t: float):
    """The exact solution of ``case`` at ``t`` from the solver of the case's dimension."""
    return load(solver_for(case.dimension).exact)(case, t)


def valid_until(case) -> float:
    """Until when the solution that scores ``case`` holds (:attr:`Solver.valid_until`)."""
    return float(load(solver_for(case.dimension).valid_until)(case))


def exact_limit(case) -> tuple[float, str]:
    """Until when the case's exact solution holds, and why (:attr:`Solver.exact_limit`)."""
    vu, why = load(solver_for(case.dimension).exact_limit)(case)
    return float(vu), str(why)


def events(case) -> list:
    """The wave tracker's events of ``case`` (:attr:`Solver.events`)."""
    return load(solver_for(case.dimension).events)(case)


def reference_run(case):
    """The reference run that scores ``case``, or ``None`` (:attr:`Solver.reference_run`)."""
    return load(solver_for(case.dimension).reference_run)(case)


def _ask(question: str, config) -> Any:
    return load(getattr(solver_for(config.case.dimension), question))(config)


def particle_count(config) -> int:
    """The run's particles (:attr:`Solver.particle_count`)."""
    return int(_ask("particle_count", config))


def step_count(config) -> float:
    """The run's steps, counted or estimated (:attr:`Solver.step_count`)."""
    return float(_ask("step_count", config))


def memory_bytes(config, low_memory: bool = False) -> float:
    """The run's peak memory in bytes (:attr:`Solver.memory_bytes`), run with ``low_memory``
    where its solver takes that option (:attr:`Solver.execution`; else it is ignored here and
    refused by :func:`run`)."""
    solver = solver_for(config.case.dimension)
    if low_memory and "low_memory" in solver.execution:
        return float(load(solver.memory_bytes)(config, low_memory=True))
    return float(_ask("memory_bytes", config))


def cost_class(config) -> str:
    """The run's cost class (:attr:`Solver.cost_class`)."""
    return str(_ask("cost_class", config))


def s_per_particle_step(config) -> float:
    """The solver's uncalibrated seconds per particle-step (:attr:`Solver.s_per_particle_step`)."""
    return float(_ask("s_per_particle_step", config))


def run(config, progress=None, strict: bool = True, **execution):
    """Run ``config`` with the solver of its case's dimension: the Run dataset.

    ``execution`` options left ``None`` are not passed. An option the solver does not take
    (:attr:`Solver.execution`) is a :class:`ConfigError` when ``strict`` (the command line:
    ``--threads`` for a 1D case), and is dropped otherwise (a sweep asks every run for one
    thread and a checkpoint directory; a solver without them ignores the request)."""
    solver = solver_for(config.case.dimension)
    given = {k: v for k, v in execution.items() if v is not None}
    unknown = [k for k in given if k not in solver.execution]  # in the order given
    if unknown and strict:
        allowed = ", ".join(solver.execution) or "none"
        raise ConfigError(f"{unknown[0]}: not an option of the {solver.dimension}D solver; allowed: {allowed}")
    kwargs = {k: v for k, v in given.items() if k in solver.execution}
    return load(solver.run)(config, progress=progress, **kwargs)
