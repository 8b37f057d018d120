"""What a 2D run costs before it runs: its particles, its steps, its memory.

The 2D solver's answers to the sweep's cost questions (:class:`pipeline.registry.Solver`:
``particle_count``, ``step_count``, ``memory_bytes``, ``cost_class``), as
:mod:`pipeline.oned.cost` gives the 1D solver's, computed from the case without building the
particles (a typo of a million-particle disc is answered at once).

- particles: ``area / Delta^2`` per region for the lattice layouts (``Delta = spacing /
  refine``), ``area rho / m`` for equal mass (``m = mass / refine^2``); a later region's area
  is not cut out of earlier ones, so this is an upper bound where regions overlap.
- steps: ``fixed``, ``t_end / dt``; ``cfl``, the estimate of :func:`pipeline.oned.cost.cfl_estimate`
  with ``h = eta Delta`` per region, the compression in 2D (``h ~ rho^-1/2``), the exact
  solution sampled along its coordinate (``x``; ``r`` for Noh), and a disc's inflow speed
  ``-v_radial`` as an approach speed.
- memory: ``MEMORY_BASE + n (MEMORY_PER_PARTICLE + snapshots MEMORY_PER_SNAPSHOT)`` bytes, plus
  ``n columns MEMORY_PAIR_COLUMN`` for a run whose force pass keeps each pair's terms (the
  solver's own rule: :func:`pipeline.sph2d.state.pair_once`, its columns
  :func:`pipeline.sph2d.state.pair_width`), less ``n MEMORY_KERNEL_VALUES`` for a run with
  ``low_memory`` (the list keeps no kernel values).

``STEP_FACTOR`` and the memory constants were measured (docs/sweep.md, "Estimates", "Memory").
"""

from __future__ import annotations

import math

from ..config import RunConfig
import numpy as np

from ..oned.cost import Region, cfl_estimate, cfl_steps

#: measured ratio of the mean cfl step of the runs of studies/planar2d.yaml, noh2d.yaml and
#: impact2d.yaml to the a priori ``cfl h / vsig`` of their initial state (docs/sweep.md)
STEP_FACTOR = 1.2
#: peak RSS of ``pipeline run`` of a 2D case (one thread) at 2,500 to 640,000 particles with 5
#: and 21 snapshots (301 MB to 2.04 GB), fitted and rounded up (docs/sweep.md, "Memory"): the
#: neighbour list and work arrays about 1.3 kB per particle, 9 float64 per snapshot
MEMORY_BASE = 300e6
MEMORY_PER_PARTICLE = 1300.0
MEMORY_PER_SNAPSHOT = 90.0
#: the pair buffer of the pair-once force pass (``Nbr.pair``, 6 float64 per pair for m, n, v,
#: 8 for traditional, and ``lstart``), per column: the solver bench's peak at 1e5 particles
#: with the 6 columns less that without them, 2,658 - 1,570 = 1,088 bytes per particle
#: (docs/solver.md, "2D memory"), over 6, rounded up
MEMORY_PAIR_COLUMN = 190.0
#: what ``low_memory`` saves per particle: the list's kernel values (``Nbr.w``, one float64 per
#: list entry, 362 bytes per particle on the lattice's 44 entries and their rooms), rounded
#: down: the peak of the 1e5 lattice fell by 362 bytes (docs/solver.md, "2D memory")
MEMORY_KERNEL_VALUES = 340.0
#: seconds per particle-step by time-step mode before finished runs calibrate it: the CPU time
#: per particle-step of one run per case and layout of studies/planar2d.yaml, noh2d.yaml and
#: impact2d.yaml (1.6-9.5 us; test2-2d's equal-mass lattice the dearest), weighted by the
#: runs' particle-steps (3.4 us), scaled by the 1D rate's quiet-to-loaded ratio (1/1.26) and
#: rounded (docs/sweep.md, "Estimates"); a fixed step costs the same per step
S_PER_PARTICLE_STEP = {"fixed": 3.0e-6, "cfl": 3.0e-6}


def _spacings(config: RunConfig) -> list[float]:
    """Each region's particle spacing at the run's refine level."""
    case, num = config.case, config.numerics
    if num.layout in ("equal-spacing", "cvt-equal-volume"):
        return [case.spacing / num.refine] * len(case.regions)
    return [math.sqrt(case.mass / r.rho) / num.refine for r in case.regions]


def particle_count(config: RunConfig) -> int:
    """Particles of the run's initial layout (module docstring: an upper bound with overlaps)."""
    return int(sum(r.area / d ** 2 for r, d in zip(config.case.regions, _spacings(config))))


def step_count(config: RunConfig) -> float:
    """Steps of the run: ``t_end / dt`` (``fixed``) or estimated (``cfl``; module docstring)."""
    num, case = config.numerics, config.case
    t_end = float(config.t_end)
    if num.timestep != "cfl":
        return float(max(1, math.ceil(t_end / num.dt * (1 - 1e-12))))
    regions = [Region(r.material, r.rho, (r.vx, r.vy), r.P, r.e, d, num.eta * d)
               for r, d in zip(case.regions, _spacings(config))]
    box = case.box
    if case.window is not None and case.window.kind == "noh":  # the closed form in r
        points = np.linspace(0.0, max(r.r or 0.0 for r in case.regions), 2001)
    else:
        lo, hi = box.xmin, box.xmax
        points = np.linspace(lo - (hi - lo), hi + (hi - lo), 4001)
    inflow = max((-r.v_radial for r in case.regions if r.v_radial < 0), default=0.0)
    dt = cfl_estimate(case, num, t_end, regions, points, 2, converging=inflow)
    return cfl_steps(t_end, dt, num.dt_max, STEP_FACTOR)


def memory_bytes(config: RunConfig, low_memory: bool = False) -> float:
    """Peak memory of the run (bytes; the module's measured constants), with ``low_memory``."""
    n = particle_count(config)
    per = MEMORY_PER_PARTICLE + config.numerics.snapshots * MEMORY_PER_SNAPSHOT
    per -= MEMORY_KERNEL_VALUES if low_memory else 0.0
    num = config.numerics
    # the solver's own rule of the pair buffer (whether it exists at this size, its columns)
    from ..config import GRADIENT_AVERAGE_CODE, SCHEME_CODE
    from ..sph2d.state import pair_once, pair_width  # imports numba, compiles nothing

    scheme, grad = int(SCHEME_CODE[num.scheme]), int(GRADIENT_AVERAGE_CODE[num.gradient_average])
    if pair_once(scheme, grad, n):
        per += MEMORY_PAIR_COLUMN * pair_width(scheme)
    return MEMORY_BASE + n * per


def cost_class(config: RunConfig) -> str:
    """``"2d-fixed"`` or ``"2d-cfl"``: runs of one class share a cost per particle-step."""
    return f"2d-{config.numerics.timestep}"


def s_per_particle_step(config: RunConfig) -> float:
    """The measured seconds per particle-step of the run's time-step mode (uncalibrated)."""
    return S_PER_PARTICLE_STEP[config.numerics.timestep]


def seconds(config: RunConfig) -> float:
    """The run's solver time at the uncalibrated cost (particles x steps x cost per step):
    what decides on checkpoints without an explicit directory and on a progress bar."""
    return s_per_particle_step(config) * particle_count(config) * step_count(config)
