"""The 2D benchmark problems: prepared particle states that any revision of the solver can run.

Each problem is a :class:`~pipeline.twod.particles.Particles2D` (the state the timed steps
start from), the :class:`~pipeline.config.Numerics` of the timed steps and their number:

- ``lattice-1e4``, ``lattice-1e5``, ``lattice-1e6``: the periodic square lattice of
  :func:`lattice` (ideal gas 5/3, rho 1, P 1, a shear-and-compression velocity field of
  amplitude 0.1 c) from its initial state, fixed step ``0.2 h / c``;
- ``noh-2d``: the built-in Noh implosion at spacing 0.02 (about 7,850 particles; PySPH's own 2D
  Noh spacing), run with the CFL step to ``t = 0.3`` (the shock at ``r = 0.1``): the state;
- ``blast-2d``: an ideal gas 5/3 at rest (rho 1, P 1e-4) on a 100 x 100 lattice in the walled
  box ``[-0.5, 0.5]^2``, energy 1 (per unit depth) in the particles within ``r <= 0.03``, run
  with the CFL step until the largest ``h`` is at least ten times the median (the hot centre has
  emptied): the state, whose ``h`` spans a tenfold range;
- ``impact-2d``: the built-in impact at spacing 1/80 (about 17,000 particles), CFL step to
  ``t = 0.1`` (the shocks in the plate, the first ejecta): the state.

All run the m-scheme with all dissipation on (``alpha_p 0.3, alpha_v 1, beta_v 2, alpha_e
0.5``), kdk. The timed steps use a fixed step (so that both sides of an A/B comparison take
the same number of steps): the lattice's, or half the smallest CFL step of the prepared state.
Prepared states are computed once and kept in ``.bench_cache/`` of the working directory
(``numpy.savez``, written atomically); they do not depend on the solver revision that made them.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

DISSIPATION = dict(scheme="m", alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.5, integrator="kdk")
CACHE_DIR = ".bench_cache"
#: the blast is prepared until max h >= H_RANGE x median h
H_RANGE = 10.0


@dataclass
class Problem:
    name: str
    particles: object  # Particles2D
    numerics: dict  # Numerics fields of the timed steps (fixed dt)
    steps: int

    @property
    def n(self) -> int:
        return self.particles.n


def lattice(n_side: int):
    """The benchmark's periodic lattice of ``n_side**2`` particles (module docstring)."""
    from ..config import EOS_CODE, EOS_TABLE_WIDTH
    from ..twod.particles import Box, Particles2D
    d = 1.0 / n_side
    xs, ys = np.meshgrid((np.arange(n_side) + 0.5) * d, (np.arange(n_side) + 0.5) * d)
    x, y = xs.ravel(), ys.ravel()
    n = x.size
    gamma = 5.0 / 3.0
    par = np.zeros((1, EOS_TABLE_WIDTH))
    par[0, 0] = gamma
    amp = 0.1 * math.sqrt(gamma)
    rho = np.ones(n)
    m = rho * d * d
    return Particles2D(x=x, y=y, vx=amp * np.sin(2 * np.pi * y) + amp * np.sin(2 * np.pi * x),
                       vy=amp * np.cos(2 * np.pi * x), rho=rho, e=np.full(n, 1.0 / (gamma - 1.0)),
                       h=1.2 * np.sqrt(m / rho), m=m, material=np.zeros(n, dtype=np.int64),
                       mat_kind=np.array([EOS_CODE["ideal"]], dtype=np.int64), mat_par=par,
                       box=Box(0.0, 1.0, 0.0, 1.0, "periodic", "periodic", "periodic", "periodic"),
                       material_names=("gas",))


def lattice_problem(n: int, steps: int) -> Problem:
    n_side = int(round(math.sqrt(n)))
    dt = 0.2 * 1.2 / n_side / math.sqrt(5.0 / 3.0)
    return Problem(f"lattice-{n:.0e}".replace("+0", ""), lattice(n_side),
                   dict(DISSIPATION, timestep="fixed", dt0=dt, snapshots=2), steps)


def blast_particles(n_side: int = 100, r_hot: float = 0.03, energy: float = 1.0, p0: float = 1e-4):
    """The blast's initial state (module docstring)."""
    from ..config import EOS_CODE, EOS_TABLE_WIDTH
    from ..twod.particles import Box, Particles2D
    d = 1.0 / n_side
    xs, ys = np.meshgrid((np.arange(n_side) + 0.5) * d - 0.5, (np.arange(n_side) + 0.5) * d - 0.5)
    x, y = xs.ravel(), ys.ravel()
    n = x.size
    gamma = 5.0 / 3.0
    par = np.zeros((1, EOS_TABLE_WIDTH))
    par[0, 0] = gamma
    rho = np.ones(n)
    m = rho * d * d
    e = np.full(n, p0 / ((gamma - 1.0) * 1.0))
    hot = np.hypot(x, y) <= r_hot
    e[hot] = energy / m[hot].sum()
    return Particles2D(x=x, y=y, vx=np.zeros(n), vy=np.zeros(n), rho=rho, e=e,
                       h=1.2 * np.sqrt(m / rho), m=m, material=np.zeros(n, dtype=np.int64),
                       mat_kind=np.array([EOS_CODE["ideal"]], dtype=np.int64), mat_par=par,
                       box=Box(-0.5, 0.5, -0.5, 0.5, "wall", "wall", "wall", "wall"),
                       material_names=("gas",))


def _case_particles(name: str, spacing: float):
    """A built-in 2D case at ``spacing`` (equal-spacing layout): ``(particles, t_end)``."""
    import copy

    from ..cases import case_from_dict, make_run
    from ..twod.cases import BUILTIN
    from ..twod.layouts import initial_particles
    d = copy.deepcopy(BUILTIN[name])
    d["mass"] = d["mass"] * (spacing / d["spacing"]) ** 2
    d["spacing"] = spacing
    cfg = make_run(case_from_dict(name, d), layout="equal-spacing", **DISSIPATION)
    return initial_particles(cfg)


def _state_of(ds, p0):
    """The last snapshot of a 2D Run dataset as a Particles2D (the materials of ``p0``)."""
    from dataclasses import replace
    last = {k: ds[k].isel(time=-1).values.copy() for k in ("x", "y", "vx", "vy", "rho", "e", "h")}
    return replace(p0, **last)


def _advance(p, t, threads=None):
    """``p`` advanced by ``t`` with the CFL step (the current solver)."""
    from ..config import Numerics
    from ..twod import solver
    num = Numerics(**DISSIPATION, timestep="cfl", snapshots=2)
    ds = solver.run_particles(p, num, t, threads=threads, progress=False)
    if ds.attrs["status"] != "ok":
        raise RuntimeError(f"benchmark preparation failed: {ds.attrs['failure']}")
    return _state_of(ds, p)


def _prepare_blast(threads=None):
    p = blast_particles()
    t = 0.0
    while True:
        p = _advance(p, 0.002, threads)
        t += 0.002
        if p.h.max() >= H_RANGE * np.median(p.h) or t > 0.2:
            return p


PREPARED = {
    "noh-2d": lambda threads=None: _advance(_case_particles("noh-2d", 0.02), 0.3, threads),
    "blast-2d": _prepare_blast,
    "impact-2d": lambda threads=None: _advance(_case_particles("impact-2d", 1.0 / 80.0), 0.1, threads),
}
STEPS = {"noh-2d": 30, "blast-2d": 20, "impact-2d": 20}


def _save(path: str, p) -> None:
    arrays = {k: getattr(p, k) for k in p.FLOATS + ("material", "mat_kind", "mat_par")}
    b = p.box
    arrays["box"] = np.array([b.xmin, b.xmax, b.ymin, b.ymax])
    arrays["sides"] = np.array([b.left, b.right, b.bottom, b.top])
    arrays["names"] = np.array(p.material_names)
    tmp = path + ".tmp.npz"
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def _load(path: str):
    from ..twod.particles import Box, Particles2D
    with np.load(path) as a:
        box = Box(*(float(v) for v in a["box"]), *(str(s) for s in a["sides"]))
        return Particles2D(**{k: a[k] for k in Particles2D.FLOATS + ("material", "mat_kind", "mat_par")},
                           box=box, material_names=tuple(str(s) for s in a["names"]))


def prepared(name: str, cache_dir: str = CACHE_DIR, threads=None):
    """The prepared state of ``name`` (from the cache, else computed and cached)."""
    path = os.path.join(cache_dir, f"{name}.npz")
    if os.path.exists(path):
        return _load(path)
    p = PREPARED[name](threads)
    os.makedirs(cache_dir, exist_ok=True)
    _save(path, p)
    return p


def cfl_dt(p) -> float:
    """The smallest CFL step of the state ``p`` (the current solver's rates)."""
    from ..config import Numerics
    from ..twod import solver
    r = solver.evaluate_rates(p, Numerics(**DISSIPATION, timestep="cfl"))
    return float(r["dt_cfl"].min())


def problem(name: str, cache_dir: str = CACHE_DIR) -> Problem:
    """The problem ``name`` (module docstring)."""
    if name.startswith("lattice-"):
        n = int(float(name.split("-", 1)[1]))
        return lattice_problem(n, {10_000: 40, 100_000: 12}.get(n, 6))
    p = prepared(name, cache_dir)
    dt = 0.5 * cfl_dt(p)
    return Problem(name, p, dict(DISSIPATION, timestep="fixed", dt0=dt, snapshots=2), STEPS[name])


def problem_size(name: str) -> int:
    """The particle count of a lattice problem from its name (``lattice-1e6``: 10**6); 0 for
    the others (all below 10**5)."""
    return int(float(name.split("-", 1)[1])) if name.startswith("lattice-") else 0


def h_range(p) -> float:
    """max h / min h of a state."""
    return float(p.h.max() / p.h.min())


def state_file(name: str, cache_dir: str = CACHE_DIR):
    """``(path, dt, steps)``: the problem's starting state as a file any revision can read
    (:func:`prepared`'s format; the lattice is written too), its fixed step and step count."""
    prob = problem(name, cache_dir)
    path = os.path.abspath(os.path.join(cache_dir, f"{name}.npz"))
    if not os.path.exists(path):
        os.makedirs(cache_dir, exist_ok=True)
        _save(path, prob.particles)
    return path, float(prob.numerics["dt0"]), int(prob.steps)
