"""The 1D solver's Python layer: particles from a case, the chunked time loop, the Run dataset.

Choices (scheme, integrator, gradient average) are turned into integer codes here, once, in
the :data:`pipeline.sph1d.Params` of a run, before the jitted calls of :mod:`pipeline.sph1d`; the
Python loop is over chunks of steps (up to the next snapshot, or a slice of it for the progress
bar), never over single steps.

Public API: :class:`Particles`, :func:`initial_particles`, :func:`evaluate_rates`,
:func:`run_case`, :func:`step_plan`, :func:`warmup`.
"""

from __future__ import annotations

import math
import sys
import time as _time
from dataclasses import dataclass, field, replace

import numpy as np
import xarray as xr

from .. import sph1d as sph
from ..config import (BOUNDARY_KINDS, ConfigError, GRADIENT_AVERAGE_CODE, INTEGRATORS, SCHEME_CODE,
                     EOS_CODE, TIMESTEPS, RunConfig, material_table, strength_table)
from ..sph import eos as _eos
from ..sph.dissipation import flux_limit
from ..sph.dimension import h_from_density_array
from ..sph1d.kernel import NDIM
from ..runs import SolverFailure, run_attrs, snapshot_times, step_plan  # noqa: F401  (the neutral parts)
from ..sph1d.integrate import diagnostics as _diagnostics
from ..sph.strength import yield_ratio as _yield_ratio
from ..variables import annotate

#: rough cost used only to decide whether a progress bar is worth showing (s per particle-step)
_EST_COST = 3e-7
#: a chunk is cut into slices of about this many particle-steps when a progress bar is shown
_PROGRESS_SLICE = 2_000_000

#: the Run dataset's per-particle strength variables (only when a material has strength)
STRENGTH_FIELDS = ("sxx", "eps_p", "yield_ratio")

_DIAG_NAMES = ("momentum", "abs_momentum", "kinetic_energy", "internal_energy", "abs_energy")


# --------------------------------------------------------------------------------------------
# Particles
# --------------------------------------------------------------------------------------------


@dataclass
class Particles:
    """Particle state, sorted by ``x``, and the material table the Numba EOS reads.

    ``material[i]`` indexes ``mat_kind``/``mat_par`` rows and ``material_names``, and the
    strength table ``str_model``/``str_par`` rows (default: no material has strength); ``sxx``
    and ``eps_p`` are the deviatoric stress and equivalent plastic strain (default zero).
    """

    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    e: np.ndarray
    h: np.ndarray
    m: np.ndarray
    material: np.ndarray
    mat_kind: np.ndarray
    mat_par: np.ndarray
    material_names: tuple[str, ...] = field(default_factory=tuple)
    str_model: np.ndarray | None = None
    str_par: np.ndarray | None = None
    sxx: np.ndarray | None = None
    eps_p: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("x", "v", "rho", "e", "h", "m"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        self.material = np.ascontiguousarray(self.material, dtype=np.int64)
        self.mat_kind = np.ascontiguousarray(self.mat_kind, dtype=np.int64)
        self.mat_par = np.ascontiguousarray(np.atleast_2d(self.mat_par), dtype=np.float64)
        self.material_names = tuple(self.material_names)
        n = self.x.shape[0]
        for name in ("v", "rho", "e", "h", "m", "material"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"Particles.{name}: shape {getattr(self, name).shape}, expected ({n},)")
        if n < 2:
            raise ValueError(f"Particles: need at least 2 particles, got {n}")
        if not np.all(np.diff(self.x) > 0):
            raise ValueError("Particles.x: positions must be strictly increasing")
        if self.mat_kind.shape[0] != self.mat_par.shape[0]:
            raise ValueError("Particles: mat_kind and mat_par have different numbers of materials")
        if self.material.min() < 0 or self.material.max() >= self.mat_kind.shape[0]:
            raise ValueError("Particles.material: index outside the material table")
        if not self.material_names:
            self.material_names = tuple(f"material{k}" for k in range(self.mat_kind.shape[0]))
        nm = self.mat_kind.shape[0]
        if self.str_model is None:
            self.str_model, self.str_par = np.zeros(nm, dtype=np.int64), np.zeros((nm, 1))
        self.str_model = np.ascontiguousarray(self.str_model, dtype=np.int64)
        self.str_par = np.ascontiguousarray(np.atleast_2d(self.str_par), dtype=np.float64)
        if self.str_model.shape[0] != nm or self.str_par.shape[0] != nm:
            raise ValueError("Particles: the strength table needs one row per material")
        for name in ("sxx", "eps_p"):
            a = getattr(self, name)
            setattr(self, name, np.zeros(n) if a is None else np.ascontiguousarray(a, dtype=np.float64))
            if getattr(self, name).shape != (n,):
                raise ValueError(f"Particles.{name}: shape {getattr(self, name).shape}, expected ({n},)")

    @property
    def has_strength(self) -> bool:
        """Whether any material has strength (the strength phases then run)."""
        return bool(np.any(self.str_model != 0))

    def strength(self) -> sph.Strength:
        """The kernels' :data:`pipeline.sph.Strength` (``sxx, eps_p`` advanced in place)."""
        if not self.has_strength:
            return sph.no_strength()
        return sph.new_strength(self.str_model, self.str_par, self.sxx, self.eps_p)

    def yield_ratio(self, P: np.ndarray) -> np.ndarray:
        """``sqrt(3 J2)/Y = 3|S_xx|/(2Y)`` per particle (0 without strength; 1 on yield)."""
        out = np.zeros(self.n)
        _yield_ratio(self.material, self.str_model, self.str_par, P, self.sxx, self.eps_p, out)
        return out

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    def copy(self) -> "Particles":
        return replace(self, **{k: getattr(self, k).copy() for k in
                                ("x", "v", "rho", "e", "h", "m", "material", "mat_kind", "mat_par",
                                 "str_model", "str_par", "sxx", "eps_p")})


def region_counts(config: RunConfig) -> list[int]:
    """Particles per region: ``round(refine * length / spacing)``, at least 1 (docs/equations.md,
    cases).

    ``spacing`` is the case's ``spacing`` (equal-spacing) or ``mass / rho`` (equal-mass).
    """
    case, num = config.case, config.numerics
    counts = []
    for r in case.regions:
        spacing = case.spacing if num.layout == "equal-spacing" else case.mass / r.rho
        counts.append(max(1, int(round(num.refine * (r.x1 - r.x0) / spacing))))
    return counts


def initial_particles(config: RunConfig) -> Particles:
    """Particles at the centres of equal cells of each region (docs/equations.md, cases).

    Each region's density is exact (``m = rho * cell``); ``e`` from the region's ``e``, or from
    its ``P`` through the EOS, or 0 (barotropic); ``h = eta m / rho``.
    """
    case, num = config.case, config.numerics
    kinds, par = material_table(case.materials)
    s_model, s_par = strength_table(case.materials)
    xs, vs, rhos, es, ms, mats = [], [], [], [], [], []
    for r, count in zip(case.regions, region_counts(config)):
        k = case.material_index(r.material)
        cell = (r.x1 - r.x0) / count
        xs.append(r.x0 + (np.arange(count, dtype=np.float64) + 0.5) * cell)
        vs.append(np.full(count, r.v))
        rhos.append(np.full(count, r.rho))
        if r.e is not None:
            e = float(r.e)
        elif r.P is not None:
            e = float(_eos.energy_from_pressure(kinds[k], par[k], r.rho, r.P))
        else:
            e = 0.0
        es.append(np.full(count, e))
        ms.append(np.full(count, r.rho * cell))
        mats.append(np.full(count, k, dtype=np.int64))
    x = np.concatenate(xs)
    m = np.concatenate(ms)
    rho = np.concatenate(rhos)
    return Particles(x=x, v=np.concatenate(vs), rho=rho, e=np.concatenate(es),
                     h=h_from_density_array(NDIM, num.eta, m, rho), m=m, material=np.concatenate(mats),
                     mat_kind=kinds, mat_par=par,
                     material_names=tuple(mm.name for mm in case.materials),
                     str_model=s_model, str_par=s_par)


# --------------------------------------------------------------------------------------------
# Kernel arguments (pipeline.sph1d.state)
# --------------------------------------------------------------------------------------------


def _params(config: RunConfig) -> sph.Params:
    """The run's scalars for the kernels, with fixed types (so that every kernel compiles once)."""
    num, case = config.numerics, config.case
    return sph.Params(
        scheme=int(SCHEME_CODE[num.scheme]), grad_avg=int(GRADIENT_AVERAGE_CODE[num.gradient_average]),
        integrator=int(INTEGRATORS.index(num.integrator)), eta=float(num.eta), q_max=float(num.q_max),
        alpha_p=float(num.alpha_p), alpha_v=float(num.alpha_v), beta_v=float(num.beta_v),
        alpha_e=float(num.alpha_e), flux_limit=flux_limit(num.mass_flux),
        timestep=int(TIMESTEPS.index(num.timestep)), cfl=float(num.cfl),
        cfl_force=float(num.cfl_force), dt_max=math.inf if num.dt_max is None else float(num.dt_max),
        bc_left=int(BOUNDARY_KINDS.index(case.boundaries[0])),
        bc_right=int(BOUNDARY_KINDS.index(case.boundaries[1])),
        x_left=float(case.regions[0].x0), x_right=float(case.regions[-1].x1),
        art_eps=float(num.artificial_stress), art_n=float(num.artificial_stress_n))


def _state(p: Particles) -> sph.State:
    return sph.State(p.x, p.v, p.rho, p.e, p.h)


def _materials(p: Particles) -> sph.Materials:
    return sph.Materials(p.material, p.mat_kind, p.mat_par)


#: keys of :func:`evaluate_rates` and the :data:`pipeline.sph.Rates` fields they are
_RATE_KEYS = (("drho", "drho"), ("dv", "dv"), ("de", "de"), ("dh", "dh"), ("P", "P"), ("c", "c"),
              ("omega", "om"), ("drho_scheme", "drho_s"), ("de_scheme", "de_s"), ("vsig", "vsig"))


def _eos_state(p: Particles, rho: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    P = np.empty_like(rho)
    c2 = np.empty_like(rho)
    _eos.eval_eos(p.material, p.mat_kind, p.mat_par, rho, e, P, c2)
    with np.errstate(invalid="ignore"):
        c = np.where(c2 > 0, np.sqrt(np.where(c2 > 0, c2, 0.0)), np.nan)
    return P, c


def _reason(status: int, i1: int, i2: int, p: Particles, x: np.ndarray, rho: np.ndarray,
            failed_state: tuple[float, float] | None = None) -> str:
    """One-line description of a kernel failure (without the time). ``failed_state``: particle
    ``i1``'s ``(rho, e)`` in the state whose rates failed (for kdk the predicted one), named in
    the reason of a ``c^2 <= 0`` failure; default ``(rho[i1], p.e[i1])``."""
    def who(i: int) -> str:
        name = p.material_names[int(p.material[i])]
        return f"particle {i} (material {name}, x={x[i]:.6g})"

    if status == sph.ORDER_SWAP:
        return (f"particle order violated: particles {i1} and {i2} swapped "
                f"(x[{i1}]={x[i1]:.9g} >= x[{i2}]={x[i2]:.9g})")
    if status == sph.C2_NONPOSITIVE:
        k = int(p.material[i1])
        rho_f, e_f = failed_state if failed_state is not None else (rho[i1], p.e[i1])
        why = _eos.domain_reason(p.mat_kind[k], p.mat_par[k], rho_f, e_f)
        return f"squared sound speed c^2 <= 0 at {who(i1)}" + (f": {why}" if why else "")
    if status == sph.WALL_CROSSED:
        return f"particle {i1} reached a wall (x={x[i1]:.9g})"
    if status == sph.PERIOD_SHORT:
        return (f"periodic period no longer exceeds 2 q_max h: h = {p.h[i1]:.6g} at {who(i1)}")
    if status == sph.DT_COLLAPSED:
        return "cfl time step collapsed (below 1e-12 of the time left to the next snapshot)"
    if status == sph.RHO_NONPOSITIVE:
        if rho[i1] > 0.0:
            # kdk evaluates its second rates at the state predicted to step k+1; that
            # prediction went non-positive while the stored half-step density is still positive
            return (f"density rho <= 0 in the state predicted to the next step "
                    f"(rho at the half step {rho[i1]:.6g}) at {who(i1)}")
        return f"density rho <= 0 (rho={rho[i1]:.6g}) at {who(i1)}"
    if status == sph.H_NONPOSITIVE:
        return f"smoothing length h <= 0 at {who(i1)}"
    if status == sph.NONFINITE:
        return f"non-finite value (NaN or inf) at {who(i1)}"
    return f"kernel status {status} at particle {i1}"


# --------------------------------------------------------------------------------------------
# Rates
# --------------------------------------------------------------------------------------------


def evaluate_rates(config: RunConfig, p: Particles) -> dict[str, np.ndarray]:
    """The rates of change at the state ``p`` (does not modify ``p``).

    Keys ``drho, dv, de, dh`` (totals, dissipation included; ``dh`` is zero except for the
    traditional scheme), ``P, c, omega``, the non-dissipative parts ``drho_scheme``,
    ``de_scheme``, ``vsig`` (each particle's largest signal velocity ``max(c_i, max_j
    vsig_ij)``) and ``h``; with strength also ``dsxx`` (``dS_xx/dt``; ``de`` and
    ``de_scheme`` then hold the stress work, ``c`` the longitudinal speed). For m, n, v the rates use ``h = eta m / rho`` whatever ``p.h``
    holds; the traditional scheme uses ``p.h``. Raises :class:`SolverFailure` on an invalid state.
    """
    n = p.n
    rates = sph.new_rates(n)
    state = sph.State(p.x.copy(), p.v.copy(), p.rho.copy(), p.e.copy(), p.h.copy())
    mats = sph.Materials(p.material.copy(), p.mat_kind, p.mat_par)
    stren = p.copy().strength()
    st, i1, _ = sph.compute_rates(_params(config), state, p.m.copy(), mats, rates,
                                  sph.new_work(n), sph.new_pairs(n), stren, stren.sxx)
    if st != sph.OK:
        raise SolverFailure(_reason(int(st), int(i1), -1, p, p.x, p.rho))
    out = {key: getattr(rates, name) for key, name in _RATE_KEYS}
    out["h"] = state.h
    if stren.on:
        out["dsxx"] = stren.dsxx
    return out


# --------------------------------------------------------------------------------------------
# Time loop
# --------------------------------------------------------------------------------------------


def _want_progress(progress: bool | None, work: float) -> bool:
    if progress is not None:
        return bool(progress)
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    return tty and work * _EST_COST > 5.0


def _check_period(config: RunConfig, p: Particles) -> None:
    """Periodic ends need a period above ``2 q_max h`` for every particle (docs/equations.md,
    boundaries): refused before the run when the initial state breaks it."""
    case, num = config.case, config.numerics
    if case.boundaries != ("periodic", "periodic"):
        return
    period = case.regions[-1].x1 - case.regions[0].x0
    need = 2.0 * num.q_max * float(p.h.max())
    if not period > need:
        raise ConfigError(f"cases.{case.name}.boundaries: periodic needs a period above 2 q_max h_max = "
                          f"{need:.6g}; the domain is {period:.6g} long (more particles or a longer domain)")


@dataclass
class _Loop:
    """One run's time loop: the particles (advanced in place), the grouped kernel arguments
    that persist between chunks (rates, pair buffers, diagnostics and the step log), and the
    snapshots. ``t`` and ``steps``: the time and the number of steps reached."""

    p: Particles
    params: sph.Params
    nsteps: int
    dt: float
    t_end: float
    rates: sph.Rates
    pairs: sph.Pairs
    diag: sph.Diag
    stren: sph.Strength = None
    ndiag: int = 1
    have_rates: bool = False
    snaps: list = field(default_factory=list)
    times: list = field(default_factory=list)
    t: float = 0.0
    steps: int = 0

    @classmethod
    def start(cls, config: RunConfig, p: Particles, nsteps: int) -> "_Loop":
        num = config.numerics
        rows = nsteps // num.diag_every + 3 if num.timestep == "fixed" else 64
        diag = sph.Diag(np.zeros(rows), np.zeros((rows, len(_DIAG_NAMES))), int(num.diag_every),
                        np.zeros(0 if num.timestep == "fixed" else 256))
        _diagnostics(p.m, p.v, p.e, diag.values, 0)
        loop = cls(p, _params(config), nsteps, float(num.dt), float(config.t_end),
                   sph.new_rates(p.n), sph.new_pairs(p.n), diag, p.strength())
        loop.snapshot(0.0)
        return loop

    def snapshot(self, t: float) -> None:
        p = self.p
        P, c = _eos_state(p, p.rho, p.e)
        snap = {"x": p.x.copy(), "v": p.v.copy(), "rho": p.rho.copy(), "P": P,
                "e": p.e.copy(), "h": p.h.copy(), "c": c}
        if self.stren.on:
            snap.update(sxx=p.sxx.copy(), eps_p=p.eps_p.copy(), yield_ratio=p.yield_ratio(P))
        self.snaps.append(snap)
        self.times.append(t)

    def call(self, chunk: sph.Chunk) -> str:
        """One call of :func:`pipeline.sph1d.advance`; returns ``''`` or the failure line (the
        state at failure is then added as a snapshot when it is finite)."""
        st, fail_step, fail_at, i1, i2, ndiag, self.pairs, t, rho_f, e_f = sph.advance(
            self.params, _state(self.p), self.p.m, _materials(self.p), self.rates, self.pairs,
            self.diag, int(self.ndiag), chunk, self.stren)
        self.ndiag = int(ndiag)
        self.have_rates = True
        self.steps = int(fail_at)
        if self.params.timestep == sph.TIMESTEP_FIXED:
            t = self.t_end if fail_at >= self.nsteps else fail_at * self.dt
        self.t = float(t)
        if st == sph.OK:
            return ""
        p = self.p
        failure = (f"{_reason(int(st), int(i1), int(i2), p, p.x, p.rho, (rho_f, e_f))} "
                   f"at t={self.t:.6g} (step {int(fail_step)})")
        finite = all(np.all(np.isfinite(getattr(p, k))) for k in ("x", "v", "rho", "e", "h"))
        if finite and self.t > self.times[-1]:
            self.snapshot(self.t)
        return failure

    def advance(self, a: int, b: int, dt: float) -> str:
        """Fixed global steps ``a`` to ``b`` of ``dt``; returns ``''`` or the failure line."""
        last = b == self.nsteps
        return self.call(sph.Chunk(int(a), int(b - a), float(dt),
                                   float(self.t_end if last else b * self.dt), bool(last),
                                   bool(self.have_rates), 0.0))

    def march(self, plan: tuple, slice_steps: int, bar) -> str:
        """Run ``plan`` (:func:`step_plan`) snapshot by snapshot, in chunks of at most
        ``slice_steps``; returns ``''`` or the failure line."""
        nsteps, dt_last, snap_steps, snap_times = plan
        step = 0
        for target, t_snap in zip(snap_steps[1:], snap_times[1:]):
            while step < target:
                end = min(target, step + slice_steps)
                # the last step may be shorter (step_plan); run it on its own
                pieces = [(step, end, self.dt)]
                if end == nsteps and dt_last != self.dt:
                    pieces = [(step, end - 1, self.dt), (end - 1, end, dt_last)]
                for a, b, h_dt in pieces:
                    failure = self.advance(a, b, h_dt) if b > a else ""
                    if failure:
                        return failure
                if bar is not None:
                    bar.update(end - step)
                step = end
            self.snapshot(t_snap)
        return ""

    def reserve(self, steps: int) -> None:
        """Room in the diagnostics and the step log for ``steps`` more cfl steps."""
        d = self.diag
        rows = self.ndiag + steps // d.every + 2
        if d.t.shape[0] < rows or d.dts.shape[0] < self.steps + steps:
            rows = max(rows, 2 * d.t.shape[0])
            n = max(self.steps + steps, 2 * d.dts.shape[0])
            t, values, dts = np.zeros(rows), np.zeros((rows, d.values.shape[1])), np.zeros(n)
            t[:self.ndiag], values[:self.ndiag], dts[:self.steps] = (
                d.t[:self.ndiag], d.values[:self.ndiag], d.dts[:self.steps])
            self.diag = sph.Diag(t, values, d.every, dts)

    def march_cfl(self, snap_times: list[float], slice_steps: int, bar) -> str:
        """cfl steps snapshot by snapshot (each hit exactly), at most ``slice_steps`` per
        call; returns ``''`` or the failure line."""
        for t_snap in snap_times[1:]:
            while self.t < t_snap:
                self.reserve(slice_steps)
                t0 = self.t
                failure = self.call(sph.Chunk(int(self.steps), int(slice_steps), 0.0, float(t_snap),
                                              bool(t_snap == self.t_end), bool(self.have_rates),
                                              float(self.t)))
                if failure:
                    return failure
                if bar is not None:
                    bar.update(self.t - t0)
            self.snapshot(t_snap)
        return ""

    def dts(self, dt_last: float) -> np.ndarray:
        """The step of every step taken (a fixed run's from its plan, ``dt_last`` the last)."""
        if self.params.timestep == sph.TIMESTEP_CFL:
            return self.diag.dts[:self.steps].copy()
        dts = np.full(self.steps, self.dt)
        if self.steps == self.nsteps and self.steps:
            dts[-1] = dt_last
        return dts


def run_case(config: RunConfig, particles: Particles | None = None,
             progress: bool | None = None) -> xr.Dataset:
    """Run one case and return its Run dataset (docs/datasets.md).

    ``particles`` overrides the initial state (its own material table is used). Never raises
    on a physical blow-up: the dataset then has ``status='failed'``, ``failure`` =
    ``'<reason> at t=<time> (step k)'``, the snapshots reached, and the state at failure as a
    last snapshot when it is finite. Raises :class:`ConfigError` when periodic ends do not fit.
    """
    wall0 = _time.perf_counter()
    num = config.numerics
    p = (initial_particles(config) if particles is None else particles).copy()
    if SCHEME_CODE[num.scheme] != sph.SCHEME_TRADITIONAL:
        p.h[:] = h_from_density_array(NDIM, num.eta, p.m, p.rho)
    _check_period(config, p)
    cfl = num.timestep == "cfl"
    plan = step_plan(float(config.t_end), float(num.dt), num.snapshots)
    nsteps = plan[0]
    loop = _Loop.start(config, p, nsteps)
    show = _want_progress(progress, float(p.n) * nsteps)
    bar = None
    if show:
        from tqdm import tqdm
        bar = tqdm(total=float(config.t_end) if cfl else nsteps, unit="" if cfl else "step",
                   desc=f"{config.case.name} {num.scheme}", leave=False)
    slice_steps = max(1, _PROGRESS_SLICE // p.n)
    try:
        if cfl:
            failure = loop.march_cfl(snapshot_times(float(config.t_end), num.snapshots), slice_steps, bar)
        else:
            failure = loop.march(plan, slice_steps if show else nsteps, bar)
    finally:
        if bar is not None:
            bar.close()
    status = "failed" if failure else "ok"
    wall = _time.perf_counter() - wall0
    nd = loop.ndiag
    return _dataset(config, p, loop.snaps, loop.times, (loop.diag.t[:nd], loop.diag.values[:nd]),
                    loop.dts(plan[1]), status, failure, wall)


def _dataset(config: RunConfig, p: Particles, snaps, times, diags, dts, status, failure,
             wall) -> xr.Dataset:
    """The Run dataset; ``diags = (diag_t, diag)``, ``dts`` the step log (``dt_step`` on
    ``step``, attributes ``n_steps``, ``dt_smallest``, ``dt_largest``: NaN without a step)."""
    diag_t, diag = diags
    dims = ("time", "particle")
    fields = ("x", "v", "rho", "P", "e", "h", "c") + (STRENGTH_FIELDS if "sxx" in snaps[0] else ())
    data_vars = {k: (dims, np.stack([s[k] for s in snaps])) for k in fields}
    data_vars["m"] = (("particle",), p.m.copy())
    data_vars["material"] = (("particle",), p.material.copy())
    for k, name in enumerate(_DIAG_NAMES):
        data_vars[name] = (("diag_time",), diag[:, k].copy())
    data_vars["total_energy"] = (("diag_time",), diag[:, 2] + diag[:, 3])
    data_vars["dt_step"] = (("step",), dts)
    coords = {"time": ("time", np.asarray(times, dtype=np.float64)),
              "step": ("step", np.arange(dts.shape[0], dtype=np.int64)),
              "particle": ("particle", np.arange(p.n, dtype=np.int64)),
              "diag_time": ("diag_time", np.asarray(diag_t, dtype=np.float64))}
    attrs = run_attrs(config, p.n, status, failure, wall, p.material_names)
    attrs.update(n_steps=int(dts.shape[0]), dt_smallest=float(dts.min()) if dts.size else math.nan,
                 dt_largest=float(dts.max()) if dts.size else math.nan)
    return annotate(xr.Dataset(data_vars, coords=coords, attrs=attrs), config.case.units)


# --------------------------------------------------------------------------------------------
# Warm-up
# --------------------------------------------------------------------------------------------


def _warmup_particles() -> Particles:
    """Ten particles of each EOS kind in a row (exercises every EOS branch)."""
    from ..config import EOS_TABLE_WIDTH
    n_each = 10
    kinds = np.array([EOS_CODE["barotropic"], EOS_CODE["ideal"], EOS_CODE["polynomial"]], dtype=np.int64)
    par = np.zeros((3, EOS_TABLE_WIDTH))
    par[0, :2] = (1.0, 1.0)
    par[1, 0] = 5.0 / 3.0
    par[2, :6] = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    n = 3 * n_each
    x = (np.arange(n) + 0.5) * 0.01
    rho = np.ones(n)
    m = rho * 0.01
    return Particles(x=x, v=np.zeros(n), rho=rho, e=np.ones(n), h=1.2 * m / rho, m=m,
                     material=np.repeat(np.arange(3, dtype=np.int64), n_each), mat_kind=kinds,
                     mat_par=par, material_names=("baro", "ideal", "poly"))


def warmup(strength: bool = True) -> None:
    """Compile (or load from the cache) every kernel on a tiny problem: all schemes, both
    integrators, every traditional gradient average (mean, hbar, own: the same compiled code,
    since the option is an integer argument), all EOS kinds, and the short last step; with
    ``strength`` also the strength path (a sweep without strength skips it,
    :func:`pipeline.cluster.warmup`)."""
    from ..cases import make_run
    p = _warmup_particles()
    x = p.x
    for scheme in SCHEME_CODE:
        sph.density_estimate(SCHEME_CODE[scheme], x, p.m, p.rho, p.h, 3.0)
        sph.omega(SCHEME_CODE[scheme], x, p.m, p.rho, p.h, 3.0)
        for integrator in INTEGRATORS:
            for grad in GRADIENT_AVERAGE_CODE:
                if grad != "mean" and scheme != "traditional":
                    continue
                cfg = make_run("test2", scheme=scheme, integrator=integrator, gradient_average=grad,
                               t_end=2.5e-4, snapshots=2)
                run_case(cfg, particles=p, progress=False)
                evaluate_rates(cfg, p)
    if not strength:
        return
    # the strength path (its own rates function and the stress update), on two steps of
    # ep-piston: a sweep's first run with strength then does not compile it inside its task
    for integrator in INTEGRATORS:
        cfg = make_run("ep-piston", integrator=integrator, snapshots=2)
        run_case(make_run("ep-piston", integrator=integrator, snapshots=2, t_end=2 * cfg.numerics.dt),
                 progress=False)


# --------------------------------------------------------------------------------------------
# A sample state for the physics suites (the registry's ``sample_rates``)
# --------------------------------------------------------------------------------------------

#: the sample state's materials: an ideal gas and test3's aluminium (two EOS kinds, a contact)
SAMPLE_MATERIALS = {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0},
                    "al": {"eos": "polynomial", "rho0": 2.785, "K1": 0.791, "K2": 1.325,
                           "K3": 0.8058, "B0": 2.03, "B1": 2.03}}


def sample_rates(scheme: str, seed: int = 0, boundary: str = "free", mirrored: bool = False,
                 **options) -> dict[str, np.ndarray]:
    """The 1D ``sample_rates`` entry of the registry: the rates of 50 particles on ``[0, 1]``
    (gas then aluminium, jittered by up to 0.2 spacings, random velocities, densities within
    5 % and energies; seed ``seed``), ends ``free``, ``wall`` or ``periodic``, in vector form
    (``x, v, dv`` of shape ``(N, 1)``). ``mirrored``: the same state reflected about
    ``x = 1/2`` (velocities reversed); every array is in the original particle order, the
    state's own ``x, v`` and rates (so a mirror-symmetric solver gives ``dv -> -dv``).
    ``options``: run options (default all dissipation on, ``alpha_e = 0.5``)."""
    from ..cases import make_run
    from ..config import case_from_dict

    bounds = {"free": None, "periodic": "periodic", "wall": {"left": "wall", "right": "wall"}}[boundary]
    case = case_from_dict("sample", {
        "materials": SAMPLE_MATERIALS, "t_end": 1.0, "spacing": 0.02, "mass": 0.02, "boundaries": bounds,
        "regions": [{"x0": 0.0, "x1": 0.5, "material": "gas", "rho": 1.0, "e": 1.0},
                    {"x0": 0.5, "x1": 1.0, "material": "al", "rho": 2.785, "e": 0.5}]})
    cfg = make_run(case, **{"scheme": scheme, "layout": "equal-spacing", "alpha_e": 0.5, **options})
    p = initial_particles(cfg)
    rng = np.random.default_rng(seed)
    n = p.x.size
    p.x[:] += rng.uniform(-0.2, 0.2, n) * 0.02
    p.v[:] = rng.normal(0.0, 0.3, n)
    p.rho[:] *= rng.uniform(0.95, 1.05, n)
    p.e[:] *= rng.uniform(0.5, 1.5, n)
    p.h[:] *= rng.uniform(0.9, 1.1, n)  # read by the traditional scheme only
    order = np.arange(n)
    if mirrored:
        order = order[::-1]
        q = p.copy()
        for k in ("v", "rho", "e", "h", "m", "material"):
            getattr(q, k)[:] = getattr(p, k)[order]
        q.x[:] = 1.0 - p.x[order]
        q.v[:] *= -1.0
        p = q
    r = evaluate_rates(cfg, p)
    back = np.empty(n, dtype=np.int64)
    back[order] = np.arange(n)  # particle k of the original state is row back[k] here
    out = {k: r[k][back] for k in ("drho", "de", "P", "drho_scheme", "de_scheme")}
    out.update(m=p.m[back], x=p.x[back][:, None], v=p.v[back][:, None], rho=p.rho[back],
               e=p.e[back], dv=r["dv"][back][:, None])
    return out
