"""The dimension-neutral parts of a run, shared by every solver and the sweep.

- :func:`step_plan`: the fixed-step plan (step count, the shortened last step, the snapshot
  steps and times) and :func:`snapshot_times` (the cfl step's equally spaced snapshots);
- :func:`run_attrs`: the attributes of a Run dataset (docs/datasets.md), also those of the
  attributes-only record of a run that raised (:func:`pipeline.sweep.failed_dataset`);
- :class:`SolverFailure`: an invalid state found by a rate evaluation.

Each solver (:mod:`pipeline.oned.solver` in 1D, :mod:`pipeline.twod.solver` in 2D) imports these;
nothing here knows a dimension beyond the case's ``dimension`` attribute it records.
"""

from __future__ import annotations

import json
import math

from .config import RunConfig
from .provenance import version
from .variables import CONVENTIONS


class SolverFailure(ValueError):
    """A rate evaluation found an invalid state (raised by :func:`evaluate_rates` only)."""


def step_plan(t_end: float, dt: float, snapshots: int) -> tuple[int, float, list[int], list[float]]:
    """``(nsteps, dt_last, snapshot_steps, snapshot_times)`` for a run to ``t_end``.

    Steps are ``dt`` except the last, which is shortened to end exactly at ``t_end`` when
    ``t_end`` is not a whole number of steps (to 1e-9 relative). Snapshots sit at the steps
    nearest to ``snapshots`` equally spaced times from 0 to ``t_end`` inclusive (duplicates,
    possible only when there are fewer steps than snapshots, are dropped).
    """
    ratio = t_end / dt
    nsteps = int(round(ratio))
    if nsteps >= 1 and abs(nsteps - ratio) <= 1e-9 * ratio:
        dt_last = dt
    else:
        nsteps = int(math.floor(ratio)) + 1
        dt_last = t_end - (nsteps - 1) * dt
    steps: list[int] = []
    for k in range(snapshots):
        s = nsteps if k == snapshots - 1 else min(nsteps, int(round(k * t_end / (snapshots - 1) / dt)))
        if not steps or s > steps[-1]:
            steps.append(s)
    times = [t_end if s == nsteps else s * dt for s in steps]
    return nsteps, dt_last, steps, times


def snapshot_times(t_end: float, snapshots: int) -> list[float]:
    """``snapshots`` equally spaced times from 0 to ``t_end`` inclusive (the cfl step's)."""
    return [k * t_end / (snapshots - 1) for k in range(snapshots - 1)] + [t_end]


def run_attrs(config: RunConfig, n_particles: int, status: str, failure: str, wall_time_s: float,
              material_names: tuple[str, ...] | None = None) -> dict:
    """The attributes of a Run dataset (``docs/datasets.md``), also those of the
    attributes-only record :func:`pipeline.sweep.failed_dataset` writes for a run that raised.

    ``material_names`` default to the case's materials (the material table's order).
    """
    num = config.numerics
    if material_names is None:
        material_names = tuple(mm.name for mm in config.case.materials)
    return {
        "run_id": config.run_id,
        "config": config.to_json(),
        "case": config.case.name,
        "scheme": num.scheme,
        "layout": num.layout,
        "alpha_p": float(num.alpha_p),
        "alpha_e": float(num.alpha_e),
        "alpha_v": float(num.alpha_v),
        "beta_v": float(num.beta_v),
        "mach_ratio": float("nan") if num.mach_ratio is None else float(num.mach_ratio),
        "refine": int(num.refine),
        "integrator": num.integrator,
        "gradient_average": num.gradient_average,
        "dt": float(num.dt),
        "t_end": float(config.t_end),
        "n_particles": int(n_particles),
        "status": status,
        "failure": failure,
        "failure_kind": "blow-up" if status == "failed" else "",  # pipeline.sweep.run_state
        "wall_time_s": float(wall_time_s),
        "version": version(),
        "materials": json.dumps(list(material_names)),
        "dimension": int(config.case.dimension),
        "units": config.case.units,
        "Conventions": CONVENTIONS,
    }
