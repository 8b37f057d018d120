"""Shared fixtures for the physics tests of the SPH solver (equations: ``docs/equations.md``).

Everything here is built from the specification alone, never from the solver's code:

- small user cases as :class:`pipeline.config.Case` data (``make_case``), their mirror image;
- states derived from a solver-built initial state (``with_arrays``, ``perturbed``,
  ``mirrored_particles``) so that only the public fields of ``Particles`` are relied on;
- conservation sums of the semi-discrete rates (docs/equations.md, rates and
  artificial dissipation);
- an independent numpy implementation of the *density estimates* (not of the schemes) of
  docs/equations.md, density estimates and the Omega terms, solved self-consistently with ``h = eta m / rho`` by Newton's method, and the
  Lagrangian potential ``U(x) = sum_j m_j u_j(rho_j(x))`` whose negative gradient the
  variational schemes must reproduce (paper eqs. 10-17, docs/equations.md, density estimates and the Omega terms);
- the equations of state of docs/equations.md written out again, for the EOS finite-difference tests.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Iterable

import numpy as np

from pipeline import cases
from pipeline.config import SCHEMES, Case, Material, Region, RunConfig

EPS = np.finfo(np.float64).eps

#: all dissipation switched on (docs/equations.md, artificial dissipation), used wherever a test says "dissipation included"
ALL_DISSIPATION = dict(alpha_p=0.3, alpha_v=1.0, beta_v=2.0, alpha_e=0.5)
#: no dissipation at all: the bare variational schemes
NO_DISSIPATION = dict(alpha_p=0.0, alpha_v=0.0, beta_v=0.0, alpha_e=0.0)

PAPER_CASES = ("test1", "test2", "test2-price", "test3")
LAYOUTS = ("equal-mass", "equal-spacing")


# ----------------------------------------------------------------------------------------------
# Cases and configurations
# ----------------------------------------------------------------------------------------------


def material(name: str, eos: str, **params: float) -> Material:
    from pipeline.config import EOS_PARAMS

    return Material(name, eos, tuple((k, float(params[k])) for k in EOS_PARAMS[eos]))


def make_case(name: str, materials: Iterable[Material], regions: Iterable[Region], *,
              spacing: float, mass: float | None = None, t_end: float = 0.01) -> Case:
    """A user case: contiguous regions, free ends (docs/equations.md, cases, layouts and particle counts). ``mass`` defaults to ``spacing``."""
    return Case(name=name, materials=tuple(materials), regions=tuple(regions), t_end=t_end,
                spacing=spacing, mass=spacing if mass is None else mass)


def run_config(case: str | Case, **options: Any) -> RunConfig:
    return cases.make_run(case, **options)


def mirrored_case(case: Case) -> Case:
    """The case reflected in ``x -> a + b - x`` (domain ``[a, b]``): regions reversed, v negated."""
    a, b = case.domain
    s = a + b
    regions = tuple(
        dataclasses.replace(r, x0=s - r.x1, x1=s - r.x0, v=-r.v) for r in reversed(case.regions)
    )
    window = None if case.window is None else (s - case.window[1], s - case.window[0])
    blip = None if case.blip_interface is None else s - case.blip_interface
    return dataclasses.replace(case, name=case.name + "-mirrored", regions=regions, window=window,
                               blip_interface=blip)


def multi_material_case(t_end: float = 0.05) -> Case:
    """Three materials of the three EOS kinds, unequal masses (equal spacing), impacts both ways.

    gas (ideal, gamma 1.4) at P = 1 moving right into a polynomial solid (test3's light material,
    slightly compressed, P = 0.5), which a barotropic fluid hits from the right at v = -0.3.
    """
    mats = (
        material("gas", "ideal", gamma=1.4),
        material("solid", "polynomial", rho0=0.696, K1=2.0, K2=3.0, K3=1.6, B0=4.0, B1=4.0),
        material("fluid", "barotropic", rho0=0.5, Ma=1.0),
    )
    regions = (
        Region(0.0, 0.3, "gas", rho=1.0, v=1.0, P=1.0),
        Region(0.3, 0.5, "solid", rho=0.696 * 1.02, P=0.5),
        Region(0.5, 0.8, "fluid", rho=0.5, v=-0.3),
    )
    return make_case("multi", mats, regions, spacing=0.01, mass=0.005, t_end=t_end)


def uniform_gas_case(*, length: float = 1.0, spacing: float = 0.01, rho: float = 1.0,
                     P: float = 1.0, v: float = 0.0, gamma: float = 5.0 / 3.0,
                     t_end: float = 0.01) -> Case:
    mats = (material("gas", "ideal", gamma=gamma),)
    return make_case("uniform", mats, (Region(0.0, length, "gas", rho=rho, v=v, P=P),),
                     spacing=spacing, mass=rho * spacing, t_end=t_end)


# ----------------------------------------------------------------------------------------------
# Particle states
# ----------------------------------------------------------------------------------------------


def initial(config: RunConfig):
    from pipeline.oned.solver import initial_particles

    return initial_particles(config)


def with_arrays(p, **arrays):
    """A copy of ``p`` with the given per-particle arrays replaced (contiguous float64/int64)."""
    out = {}
    for k, a in arrays.items():
        dtype = np.int64 if k == "material" else np.float64
        out[k] = np.ascontiguousarray(np.asarray(a, dtype=dtype))
    return dataclasses.replace(p, **out)


def copy_particles(p):
    return with_arrays(p, **{k: np.array(getattr(p, k)) for k in ("x", "v", "rho", "e", "h", "m", "material")})


def perturbed(p, eta: float, *, seed: int = 1, dx_frac: float = 0.1, rho_frac: float = 0.01,
              v_amp: float | None = None, e_amp: float | None = None):
    """A generic, non-equilibrium but physical state near ``p`` (deterministic seed).

    Positions jitter by up to ``dx_frac`` of the local spacing (order kept), densities by
    ``rho_frac``, velocities by ``v_amp`` (default 5% of the case's largest speed, or 0.05),
    energies by ``e_amp`` (relative 1% plus an additive positive part, so that e = 0 states
    get a thermal part); ``h = eta m / rho`` is kept consistent (docs/equations.md, kernel and smoothing length).
    """
    rng = np.random.default_rng(seed)
    n = p.x.size
    x = np.array(p.x)
    local = np.gradient(x) if n > 1 else np.ones(1)
    x = x + dx_frac * local * rng.uniform(-1.0, 1.0, n)
    assert np.all(np.diff(x) > 0), "perturbation must keep the particles ordered"
    rho = np.array(p.rho) * (1.0 + rho_frac * rng.uniform(-1.0, 1.0, n))
    vscale = float(np.max(np.abs(p.v))) or 1.0
    v = np.array(p.v) + (0.05 * vscale if v_amp is None else v_amp) * rng.uniform(-1.0, 1.0, n)
    escale = max(float(np.max(np.abs(p.e))), 0.01 * vscale**2)
    e = np.array(p.e) * (1.0 + 0.01 * rng.uniform(-1.0, 1.0, n)) + (
        0.01 * escale if e_amp is None else e_amp) * rng.uniform(0.0, 1.0, n)
    h = eta * np.asarray(p.m) / rho
    return with_arrays(p, x=x, v=v, rho=rho, e=e, h=h)


def mirrored_particles(p, s: float):
    """``x -> s - x`` (order reversed), ``v -> -v``; scalar fields reversed."""
    return with_arrays(
        p, x=s - np.asarray(p.x)[::-1], v=-np.asarray(p.v)[::-1], rho=np.asarray(p.rho)[::-1],
        e=np.asarray(p.e)[::-1], h=np.asarray(p.h)[::-1], m=np.asarray(p.m)[::-1],
        material=np.asarray(p.material)[::-1],
    )


def rates(config: RunConfig, p) -> dict[str, np.ndarray]:
    from pipeline.oned.solver import evaluate_rates

    return evaluate_rates(config, p)


# ----------------------------------------------------------------------------------------------
# Conservation sums (docs/equations.md: rates, artificial dissipation, metrics)
# ----------------------------------------------------------------------------------------------


def momentum_balance(p, r) -> tuple[float, float]:
    """``(|sum_i m_i dv_i/dt|, sum_i m_i |dv_i/dt|)``: zero to round-off for every scheme."""
    m = np.asarray(p.m)
    f = m * r["dv"]
    return abs(math.fsum(f)), math.fsum(np.abs(f))


def energy_balance(p, r) -> tuple[float, float]:
    """``(|sum m (v dv + de)|, sum m (|v dv| + |de|))``: dE/dt of the semi-discrete system."""
    m = np.asarray(p.m)
    kin = m * np.asarray(p.v) * r["dv"]
    th = m * r["de"]
    return abs(math.fsum(kin) + math.fsum(th)), math.fsum(np.abs(kin)) + math.fsum(np.abs(th))


def total_energy(m, v, e) -> float:
    return math.fsum(np.asarray(m) * (0.5 * np.asarray(v) ** 2 + np.asarray(e)))


def snapshot(ds, k: int, name: str) -> np.ndarray:
    return np.asarray(ds[name].isel(time=k).values, dtype=np.float64)


def energy_drift(ds) -> float:
    """docs/equations.md, metrics: ``max_t |E(t) - E(0)| / max_t sum m (v^2/2 + |e|)`` (scale from the snapshots)."""
    E = np.asarray(ds["total_energy"].values)
    m = np.asarray(ds["m"].values)
    scale = max(math.fsum(m * (0.5 * snapshot(ds, k, "v") ** 2 + np.abs(snapshot(ds, k, "e"))))
                for k in range(ds.sizes["time"]))
    if "abs_energy" in ds:
        scale = max(scale, float(np.max(ds["abs_energy"].values)))
    return float(np.max(np.abs(E - E[0]))) / scale


# ----------------------------------------------------------------------------------------------
# Independent density estimates (docs/equations.md: kernel and smoothing length; density estimates
# and the Omega terms) and the Lagrangian potential (paper eqs. 9-12)
# ----------------------------------------------------------------------------------------------


def kernel_w(r, h, q_max):
    """The Gaussian of docs/equations.md (kernel and smoothing length), truncated at ``q_max h``."""
    r = np.abs(r)
    w = np.exp(-((r / h) ** 2)) / (math.sqrt(math.pi) * h)
    return np.where(r <= q_max * h, w, 0.0)


def kernel_dwdh(r, h, q_max):
    q = np.abs(r) / h
    return kernel_w(r, h, q_max) * (2.0 * q * q - 1.0) / h


def summation_density(scheme: str, x, m, h, q_max):
    """The explicit estimates of docs/equations.md, density estimates and the Omega terms at given ``h``: m (and traditional) or n."""
    dx = x[:, None] - x[None, :]
    W = kernel_w(dx, h[:, None], q_max)
    if scheme in ("m", "traditional"):
        return W @ m
    if scheme == "n":
        return m * W.sum(axis=1)
    raise ValueError(scheme)


def self_consistent_density(scheme: str, x, m, eta, q_max, rho_start, iters: int = 60):
    """Solve ``rho_i = estimate_i(h_i)``, ``h_i = eta m_i / rho_i`` particle by particle (Newton).

    ``f(rho) = rho - S(h(rho))``, ``f' = 1 + (h/rho) dS/dh = Omega_i`` (docs/equations.md, density estimates and the Omega terms table): the
    Newton step is ``rho -= f / Omega``. Converges quadratically to full precision.
    """
    rho = np.array(rho_start, dtype=np.float64)
    dx = x[:, None] - x[None, :]
    for _ in range(iters):
        h = eta * m / rho
        W = kernel_w(dx, h[:, None], q_max)
        dWdh = kernel_dwdh(dx, h[:, None], q_max)
        if scheme == "m":
            S, dS = W @ m, dWdh @ m
        else:
            S, dS = m * W.sum(axis=1), m * dWdh.sum(axis=1)
        omega = 1.0 + h / rho * dS
        step = (rho - S) / omega
        rho = rho - step
        if np.max(np.abs(step) / rho) < 1e-16:
            break
    return rho


def ideal_potential(scheme, x, m, K, gamma, eta, q_max, rho_start):
    """``U(x) = sum_j m_j K_j rho_j^(gamma-1)/(gamma-1)``: ideal gas on fixed isentropes."""
    rho = self_consistent_density(scheme, x, m, eta, q_max, rho_start)
    return math.fsum(m * K * rho ** (gamma - 1.0) / (gamma - 1.0)), rho


# ----------------------------------------------------------------------------------------------
# Equations of state written out from docs/equations.md, equations of state (for the finite-difference tests)
# ----------------------------------------------------------------------------------------------


def spec_pressure(eos: str, par: dict, rho: float, e: float) -> float:
    if eos == "barotropic":
        return (rho - par["rho0"]) / par["Ma"] ** 2
    if eos == "ideal":
        return (par["gamma"] - 1.0) * rho * e
    mu = rho / par["rho0"] - 1.0
    return (par["K1"] * mu + par["K2"] * mu**2 + par["K3"] * mu**3
            + (par["B0"] + par["B1"] * mu) * par["rho0"] * e)


def isentrope(eos: str, par: dict, rho: float, e: float, rho_to: float, steps: int = 64) -> float:
    """``e`` at ``rho_to`` along ``de/drho = P(rho, e)/rho^2`` (first law, ds = 0), by RK4."""
    f = lambda r, u: spec_pressure(eos, par, r, u) / (r * r)  # noqa: E731
    hstep = (rho_to - rho) / steps
    r, u = rho, e
    for _ in range(steps):
        k1 = f(r, u)
        k2 = f(r + hstep / 2, u + hstep / 2 * k1)
        k3 = f(r + hstep / 2, u + hstep / 2 * k2)
        k4 = f(r + hstep, u + hstep * k3)
        u += hstep / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        r += hstep
    return u


def scheme_ids(schemes=SCHEMES):
    return list(schemes)
