"""What a 1D run costs before it runs: its particles, its steps, its memory.

These are the 1D solver's answers to the questions the sweep asks of every run before running
it (:class:`pipeline.registry.Solver`: ``particle_count``, ``step_count``, ``memory_bytes``,
``cost_class``); :mod:`pipeline.twod.cost` gives the 2D solver's. The sweep's cost model
(:class:`pipeline.sweep.CostModel`, docs/sweep.md, "Estimates") multiplies them by a cost per
particle-step measured per solver and time-step mode, refitted from finished runs.

Steps of a ``cfl`` run are estimated as ``t_end / dt`` with ``dt = STEP_FACTOR min(cfl h /
vsig, cfl_force sqrt(h / a))`` (docs/equations.md, time step), from the case alone
(:func:`cfl_estimate`):

- ``h``: the smallest initial smoothing length (``eta m / rho``, refine included), divided by
  the compression the exact solution shows (per material, its largest density at ``t_end / 2``
  and ``t_end`` over its largest initial one; 2D: the square root): Noh's shock compresses the
  gas 4-fold in 1D, 16-fold in 2D, and its particles' ``h`` with it;
- ``vsig = max(c + dv, c_exact)`` per region: its initial sound speed plus the largest speed
  at which two regions approach (an impact's speed; receding regions, a rarefaction, add
  nothing), or its material's largest sound speed in the exact solution where that is more;
  the step is the smallest of the regions' ``cfl h / vsig``;
- ``a = |dP| / (rho dx)``: the acceleration of the largest initial pressure jump, on the side
  of the lighter region, its particle spacing ``dx`` (the force limit of a shock tube).

A case whose exact solution cannot be had (none, or a reference run not built yet) is estimated
from its initial state alone. ``STEP_FACTOR`` (estimated over taken steps, their median) was
measured on the repository's cfl studies (docs/sweep.md, "Estimates"). A ``fixed`` run's steps
are counted exactly (:func:`pipeline.oned.solver.step_plan`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import RunConfig, material_table

#: measured ratio of the mean cfl step of the 1D runs of studies/standard.yaml to the a priori
#: ``cfl h / vsig`` of their initial state (docs/sweep.md, "Estimates")
STEP_FACTOR = 1.0
#: peak memory of a 1D run: ``MEMORY_BASE + n (MEMORY_PER_PARTICLE + snapshots
#: MEMORY_PER_SNAPSHOT)`` bytes, fitted to the peak RSS of ``pipeline run`` (one process) at
#: 10k, 40k, 160k and 640k particles with 5 and 21 snapshots (295-787 MB; docs/sweep.md,
#: "Memory"): each snapshot is held twice (the run's rows and the dataset's stack)
MEMORY_BASE = 300e6
MEMORY_PER_PARTICLE = 250.0
MEMORY_PER_SNAPSHOT = 115.0
#: seconds per particle-step by time-step mode before finished runs calibrate it: the medians
#: of the runs of studies/sweep.yaml (fixed) and the 1D runs of studies/standard.yaml (cfl) on
#: the 2-core development machine, two workers of one thread (docs/sweep.md, "Estimates")
S_PER_PARTICLE_STEP = {"fixed": 100e-9, "cfl": 110e-9}


def particle_count(config: RunConfig) -> int:
    """Particles of the run's initial layout (:func:`pipeline.oned.solver.region_counts`)."""
    from .solver import region_counts

    return int(sum(region_counts(config)))


def sound_speed(case, material: str, rho: float, P: float | None, e: float | None) -> float:
    """The sound speed of ``material`` of ``case`` at ``rho`` and ``P`` (or ``e``; 0 for
    neither: a barotropic material); 0 where the EOS gives none (a state in tension)."""
    from ..sph import eos as _eos

    kinds, par = material_table(case.materials)
    k = case.material_index(material)
    if e is None:
        e = 0.0 if P is None else float(_eos.energy_from_pressure(kinds[k], par[k], rho, P))
    c2 = float(_eos.sound_speed2(kinds[k], par[k], rho, e))
    return math.sqrt(c2) if c2 > 0.0 and math.isfinite(c2) else 0.0


def cfl_steps(t_end: float, dt: float, dt_max: float | None, factor: float) -> float:
    """``t_end / (factor dt)`` (``dt`` at most ``dt_max``), at least 1."""
    dt = factor * dt
    if dt_max is not None:
        dt = min(dt, dt_max)
    return max(1.0, math.ceil(t_end / dt))


@dataclass(frozen=True)
class Region:
    """What the cfl estimate needs of one region: material, density, velocity, ``P`` or ``e``,
    particle spacing (refine included) and initial ``h``."""

    material: str
    rho: float
    v: tuple[float, ...]
    P: float | None
    e: float | None
    dx: float
    h: float


def _approach(regions: list[Region], converging: float) -> float:
    """The largest speed at which two regions approach each other (1D: the left one faster
    than the right one; 2D: their velocity difference), or ``converging`` (a disc's inflow)."""
    dv = converging
    for i, a in enumerate(regions):
        for b in regions[i + 1:]:
            diff = [x - y for x, y in zip(a.v, b.v)]
            dv = max(dv, diff[0] if len(diff) == 1 else math.hypot(*diff))
    return dv


def exact_states(case, t_end: float, points, dim: int = 1) -> dict[str, tuple[float, float]]:
    """``{material: (largest density rho_max, sound speed)}`` of the case's exact solution at
    ``t_end / 2`` and ``t_end``, sampled at ``points`` (its coordinate: ``x``, or ``r`` for
    Noh); ``{}`` when there is none to be had. The sound speed is the largest of ``c (rho /
    rho_max)^(1/dim)`` over the samples: a sample's ``h`` grows as ``rho^(-1/dim)``, so with
    ``h`` taken at ``rho_max`` this speed gives each sample its own ``cfl h / c``. (The largest
    ``c`` alone would pair the hottest, thinnest state with the densest one's ``h``: Sedov's
    centre, where ``rho -> 0`` and ``c -> inf`` in the similarity solution, made a 139-step run
    an estimated 400,000 steps.)"""
    from .. import registry
    from ..sph import eos as _eos

    kinds, par = material_table(case.materials)
    names = [m.name for m in case.materials]
    try:
        samples = [registry.exact_solution(case, t).sample(points) for t in (0.5 * t_end, t_end)]
    except Exception:  # no exact solution (or reference run) for this case: the initial state only
        return {}
    if any("rho" not in smp or "e" not in smp for smp in samples):  # not a flow state (the plate's tip)
        return {}
    found: dict[str, list[tuple[float, float]]] = {}  # material -> [(rho, c)]
    for smp in samples:
        mat = smp.get("material")
        for j in range(0, len(points), max(1, len(points) // 400)):
            rho, e = float(smp["rho"][j]), float(smp["e"][j])
            k = int(mat[j]) if mat is not None else case.material_index(case.regions[0].material)
            if not (k >= 0 and math.isfinite(rho) and math.isfinite(e) and rho > 0):
                continue
            c2 = float(_eos.sound_speed2(kinds[k], par[k], rho, e))
            found.setdefault(names[k], []).append((rho, math.sqrt(c2) if math.isfinite(c2) and c2 > 0 else 0.0))
    out: dict[str, tuple[float, float]] = {}
    for name, rc in found.items():
        rho_max = max(rho for rho, _ in rc)
        out[name] = (rho_max, max(c * (rho / rho_max) ** (1.0 / dim) for rho, c in rc))
    return out


def cfl_estimate(case, num, t_end: float, regions: list[Region], points, dim: int,
                 converging: float = 0.0) -> float:
    """The estimated mean cfl step (before ``STEP_FACTOR``; module docstring): the smallest of
    the regions' ``cfl h / vsig``, each with its material's compression and sound speed, and
    the force limit of the largest pressure jump."""
    states = exact_states(case, t_end, points, dim)
    top: dict[str, float] = {}
    for r in regions:
        top[r.material] = max(top.get(r.material, 0.0), r.rho)
    dv = _approach(regions, converging)
    dt = math.inf
    for r in regions:
        rho_k, c_k = states.get(r.material, (0.0, 0.0))
        h = r.h / max(1.0, rho_k / top[r.material]) ** (1.0 / dim)
        vsig = max(sound_speed(case, r.material, r.rho, r.P, r.e) + dv, c_k, 1e-300)
        dt = min(dt, num.cfl * h / vsig)
    pressures = [pressure(case, r) for r in regions]
    if max(pressures) > min(pressures):
        light = min(regions, key=lambda r: r.rho)
        a = (max(pressures) - min(pressures)) / (light.rho * light.dx)
        dt = min(dt, num.cfl_force * math.sqrt(light.h / a))
    return dt


def pressure(case, r: Region) -> float:
    """The initial pressure of a region (from ``e`` through the EOS when ``P`` is not given)."""
    from ..sph import eos as _eos

    kinds, par = material_table(case.materials)
    k = case.material_index(r.material)
    if r.P is not None:
        return float(r.P)
    return float(_eos.pressure(kinds[k], par[k], r.rho, r.e or 0.0))


def step_count(config: RunConfig) -> float:
    """Steps of the run: counted (``fixed``) or estimated (``cfl``; module docstring)."""
    num = config.numerics
    if num.timestep != "cfl":
        from ..runs import step_plan

        return float(step_plan(float(config.t_end), num.dt, 2)[0])
    from .solver import region_counts

    case = config.case
    regions = []
    for r, n in zip(case.regions, region_counts(config)):
        dx = (r.x1 - r.x0) / n
        regions.append(Region(r.material, r.rho, (r.v,), r.P, r.e, dx, num.eta * dx))
    lo, hi = case.domain
    points = np.linspace(lo - (hi - lo), hi + (hi - lo), 4001)
    dt = cfl_estimate(case, num, float(config.t_end), regions, points, 1)
    return cfl_steps(float(config.t_end), dt, num.dt_max, STEP_FACTOR)


def memory_bytes(config: RunConfig) -> float:
    """Peak memory of the run (bytes; the module's measured constants)."""
    n = particle_count(config)
    return MEMORY_BASE + n * (MEMORY_PER_PARTICLE + config.numerics.snapshots * MEMORY_PER_SNAPSHOT)


def cost_class(config: RunConfig) -> str:
    """The cost class of a run: its solver and time-step mode (``"1d-fixed"``, ``"1d-cfl"``);
    runs of one class share a cost per particle-step (:class:`pipeline.sweep.CostModel`)."""
    return f"1d-{config.numerics.timestep}"


def s_per_particle_step(config: RunConfig) -> float:
    """The measured seconds per particle-step of the run's time-step mode (uncalibrated)."""
    return S_PER_PARTICLE_STEP[config.numerics.timestep]


def seconds(config: RunConfig) -> float:
    """The run's solver time at the uncalibrated cost (particles x steps x cost per step)."""
    return s_per_particle_step(config) * particle_count(config) * step_count(config)
