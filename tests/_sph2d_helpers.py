"""Small 2D particle sets for the sph2d tests (built directly, without the layouts)."""

from __future__ import annotations

import numpy as np

from pipeline.config import EOS_CODE, EOS_TABLE_WIDTH
from pipeline.twod.particles import Box, Particles2D

GAMMA = 5.0 / 3.0
_WARM = []


def warm() -> None:
    """Compile the 2D kernels once per test session."""
    if not _WARM:
        from pipeline.twod import solver
        solver.warmup()
        _WARM.append(True)


def materials():
    """(kinds, table, names): an ideal gas 5/3 and a polynomial solid (test3's aluminium)."""
    kinds = np.array([EOS_CODE["ideal"], EOS_CODE["polynomial"]], dtype=np.int64)
    par = np.zeros((2, EOS_TABLE_WIDTH))
    par[0, 0] = GAMMA
    par[1, :6] = (2.785, 0.791, 1.325, 0.8058, 2.03, 2.03)
    return kinds, par, ("gas", "al")


def random_set(n=150, seed=1, box=None, spread=1.0, scheme="m", two_materials=False):
    """Random positions in ``[0, spread]^2``, velocities, densities, energies and masses."""
    rng = np.random.default_rng(seed)
    kinds, par, names = materials()
    x = rng.uniform(0, spread, n)
    y = rng.uniform(0, spread, n)
    rho = rng.uniform(0.8, 1.2, n)
    m = rng.uniform(0.7, 1.3, n) * spread ** 2 / n
    mat = (x > 0.5 * spread).astype(np.int64) if two_materials else np.zeros(n, dtype=np.int64)
    rho = np.where(mat == 1, 2.785 * rng.uniform(0.98, 1.05, n), rho)
    return Particles2D(x=x, y=y, vx=rng.normal(0, 0.3, n), vy=rng.normal(0, 0.3, n), rho=rho,
                       e=rng.uniform(0.5, 1.5, n), h=1.2 * np.sqrt(m / rho) * rng.uniform(0.9, 1.1, n),
                       m=m, material=mat, mat_kind=kinds, mat_par=par,
                       box=box or Box(-1.0, 2.0, -1.0, 2.0), material_names=names)


def lattice(nx, ny, dx=None, box_sides=("periodic",) * 4, vx=None, vy=None, rho=1.0, P=1.0):
    """A square lattice of ideal gas in the box ``[0, nx dx] x [0, ny dx]``."""
    dx = dx or 1.0 / nx
    kinds, par, names = materials()
    xs, ys = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx)
    x, y = xs.ravel(), ys.ravel()
    n = x.size
    m = np.full(n, rho * dx * dx)
    r = np.full(n, rho)
    return Particles2D(x=x, y=y, vx=np.zeros(n) if vx is None else vx(x, y),
                       vy=np.zeros(n) if vy is None else vy(x, y), rho=r,
                       e=np.full(n, P / ((GAMMA - 1) * rho)), h=1.2 * np.sqrt(m / r), m=m,
                       material=np.zeros(n, dtype=np.int64), mat_kind=kinds, mat_par=par,
                       box=Box(0.0, nx * dx, 0.0, ny * dx, *box_sides), material_names=names)
