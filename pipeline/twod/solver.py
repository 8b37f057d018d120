"""The 2D time loop and the 2D Run dataset (docs/datasets.md, two-dimensional runs).

:func:`run_case` (a 2D case configuration) and :func:`run_particles` (a
:class:`~pipeline.twod.particles.Particles2D` and :class:`~pipeline.config.Numerics`) advance the
particles with the kernels of :mod:`pipeline.sph2d` from snapshot to snapshot; the Python loop
is over chunks of steps, never single steps. Choices (scheme, integrator, time step, the sides
of the box) become integer codes here, once. ``threads`` sets Numba's thread count for the run
(``None``: every core); results do not depend on it, nor on ``low_memory`` (the neighbour
list keeps no kernel values and the passes compute them again: 8 bytes per list entry fewer,
docs/solver.md, 2D memory).

A run whose state blows up is a result: ``status = 'failed'`` and a one-line ``failure``
naming the quantity, the particle, the time and the step.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import time as _time
from typing import Any, Callable

import numpy as np
import xarray as xr
from numba import get_num_threads

from ..config import (ConfigError, GRADIENT_AVERAGE_CODE, INTEGRATORS, SCHEME_CODE, TIMESTEPS,
                      Numerics)
from ..runs import SolverFailure, run_attrs, step_plan
from ..sph.dissipation import flux_limit
from ..sph import eos as _eos
from ..sph import failures
from ..sph.dimension import h_from_density_array
from ..sph2d.kernel import NDIM
from ..sph2d import state as S
from ..sph2d import integrate as _integ
from ..sph2d import neighbours as _nbrs
from ..sph2d import rates as _rates
from ..sph2d.integrate import advance, diagnostics, hold
from ..sph2d.neighbours import list_valid, new_nbr, new_work, rebuild, refresh_ghosts
from ..sph2d.rates import evaluate
from ..sph2d.search import min_image
from ..sph2d import strength as _str
from . import checkpoint as ckpt
from .particles import BOUNDARY_KINDS, SIDES, Particles2D

#: neighbour-list skin, relative to ``q_max h`` (pipeline/benchmarks/solver2d.py measured 0,
#: 0.05, 0.1, 0.2; a fixed implementation constant, not a run option: it changes no physics,
#: only which zero-weight pairs a row holds and when the particles are re-sorted)
SKIN = 0.1
#: cost (s per particle-step) of a run given as particles, with no configuration to estimate
#: from (:func:`run_particles`); a case's run is estimated by :func:`pipeline.twod.cost.seconds`
EST_COST = 1.5e-6
#: without ``checkpoint``, a run expected to take longer than this (s) writes checkpoints when
#: given a directory (a sweep's runs); ``checkpoint=True`` (``pipeline run --checkpoint-dir``)
#: writes them whatever the estimate
CHECKPOINT_AFTER_S = 120.0
#: a chunk is cut into slices of about this many particle-steps (progress, buffer growth)
SLICE = 4_000_000

_SIDE_CODE = {k: i for i, k in enumerate(BOUNDARY_KINDS)}
_SNAP_VARS = ("x", "y", "vx", "vy", "rho", "P", "e", "h", "c")
#: the Run dataset's per-particle strength variables (only when a material has strength)
STRENGTH_VARS = ("sxx", "sxy", "syy", "eps_p", "von_mises")


# --------------------------------------------------------------------------------------------
# Codes and the machine state
# --------------------------------------------------------------------------------------------


def _params(num: Numerics) -> tuple[S.Params, S.Step]:
    params = S.Params(int(SCHEME_CODE[num.scheme]), int(GRADIENT_AVERAGE_CODE[num.gradient_average]),
                    float(num.eta), float(num.q_max), float(num.alpha_p), float(num.alpha_v),
                    float(num.beta_v), float(num.alpha_e), flux_limit(num.mass_flux), float(SKIN))
    stp = S.Step(int(INTEGRATORS.index(num.integrator)), int(TIMESTEPS.index(num.timestep)),
                  float(num.dt), float(num.cfl), float(num.cfl_force),
                  float(num.dt_max) if num.dt_max is not None else -1.0, int(num.diag_every))
    return params, stp


def box_codes(p: Particles2D) -> S.Box:
    b = p.box
    return S.Box(float(b.xmin), float(b.xmax), float(b.ymin), float(b.ymax),
                  *(int(_SIDE_CODE[getattr(b, s)]) for s in SIDES))


class Machine:
    """The arrays one run advances (namedtuples of :mod:`pipeline.sph2d.state`), in slot order."""

    def __init__(self, p: Particles2D, num: Numerics, low_memory: bool = False) -> None:
        n = p.n
        self.p = p
        self.params, self.stp = _params(num)
        self.box = box_codes(p)
        h = p.h.copy() if num.scheme == "traditional" else h_from_density_array(NDIM, num.eta, p.m, p.rho)
        self.st = S.State(p.x.copy(), p.y.copy(), p.vx.copy(), p.vy.copy(), p.rho.copy(),
                           p.e.copy(), h)
        self.pred = S.Pred(*(np.zeros(n) for _ in S.Pred._fields))
        self.cst = S.Const(p.m.copy(), p.material.copy(), np.arange(n, dtype=np.int64),
                            p.mat_kind, p.mat_par)
        self.rt = S.Rates(*(np.zeros(n) for _ in S.Rates._fields))
        walls = sum(getattr(p.box, s) == "wall" for s in SIDES)
        gcap = 16 + walls * 8 * int(math.sqrt(n) + 1)
        self.nb = new_nbr(n, 0, gcap)
        self.nb.info[S.INFO_LOW_MEMORY] = bool(low_memory)
        self.wk = new_work(n, gcap)
        self.ctl = S.Ctl(np.zeros(S.FS_LEN), np.zeros(S.IV_LEN, dtype=np.int64), np.zeros(16),
                         np.zeros(16), np.zeros((16, len(S.DIAG_NAMES))))
        self.ctl.iv[S.IV_HELD] = p.n_held
        #: the strength state (:mod:`pipeline.sph2d.strength`), None without strength
        art = (float(num.artificial_stress), float(num.artificial_stress_n), float(num.eta))
        self.ss = (_str.new_stress(p.str_model, p.str_par, p.sxx.copy(), p.sxy.copy(), p.syy.copy(),
                                   p.eps_p.copy(), art) if p.has_strength else None)

    @property
    def snap_vars(self) -> tuple[str, ...]:
        return _SNAP_VARS + (STRENGTH_VARS if self.ss is not None else ())

    @property
    def n(self) -> int:
        return int(self.st.x.shape[0])

    def ensure(self, steps: int) -> None:
        """Room in the step and diagnostics buffers for ``steps`` more steps."""
        c = self.ctl
        need_t = int(c.iv[S.IV_STEP]) + steps + 1
        need_d = int(c.iv[S.IV_DIAG_ROWS]) + steps // self.stp.diag_every + 4
        if c.dts.shape[0] < need_t or c.diag.shape[0] < need_d:
            dts = np.zeros(max(need_t, 2 * c.dts.shape[0]))
            dts[:c.dts.shape[0]] = c.dts
            diag = np.zeros((max(need_d, 2 * c.diag.shape[0]), c.diag.shape[1]))
            diag[:c.diag.shape[0]] = c.diag
            diag_t = np.zeros(diag.shape[0])
            diag_t[:c.diag_t.shape[0]] = c.diag_t
            self.ctl = S.Ctl(c.fs, c.iv, dts, diag_t, diag)

    def record_diag(self, t: float) -> None:
        c = self.ctl
        row = int(c.iv[S.IV_DIAG_ROWS])
        if row > 0 and c.diag_t[row - 1] == t:
            return
        self.ensure(0)
        c = self.ctl
        c.diag_t[row] = t
        diagnostics(self.st, self.cst, c.diag, row)
        c.iv[S.IV_DIAG_ROWS] = row + 1

    def advance(self, max_steps: int) -> None:
        self.ensure(max_steps)
        self.ctl.iv[S.IV_MAX_STEPS] = max_steps
        self.nb.info[S.INFO_THREADS] = get_num_threads()
        if self.ss is not None:
            self.nb, self.wk = _str.advance_strength(self.params, self.stp, self.box, self.st,
                                                     self.pred, self.cst, self.rt, self.nb, self.wk,
                                                     self.ctl, self.ss)
            return
        self.nb, self.wk = advance(self.params, self.stp, self.box, self.st, self.pred, self.cst,
                                   self.rt, self.nb, self.wk, self.ctl)

    def evaluate(self) -> tuple[int, int]:
        """Rates at the current state (a fresh neighbour list); ``(status, slot)``."""
        self.nb.info[S.INFO_THREADS] = get_num_threads()
        if self.ss is not None:
            ss = self.ss
            st, i1, _, self.nb, self.wk = _str.evaluate_strength(
                (self.params, self.stp, self.box), self.st, (ss.sxx, ss.sxy, ss.syy), self.st,
                self.pred, self.cst, self.rt, self.nb, self.wk, True, ss)
        else:
            st, i1, _, self.nb, self.wk = evaluate(self.params, self.stp, self.box, self.st, self.st,
                                                   self.pred, self.cst, self.rt, self.nb, self.wk, True)
        hold(self.rt, self.cst.order, int(self.ctl.iv[S.IV_HELD]))
        return int(st), int(i1)

    def release(self) -> None:
        """Drop what only the time loop reads (the neighbour list and the pair buffer but their
        ``info``, the work arrays, the prediction, the rates): the run's last snapshot and its
        dataset are then written beside the state alone, not beside the list (a run's peak
        memory). The machine advances no further."""
        nb, none = self.nb, np.zeros(0)
        self.nb = nb._replace(start=none, nbr=none, rev=none, w=none, xref=none, yref=none,
                              href=none, lstart=none, pair=none)
        self.wk = self.pred = self.rt = None

    def in_particle_order(self, a: np.ndarray) -> np.ndarray:
        out = np.empty_like(a)
        out[self.cst.order] = a
        return out

    def snapshot_into(self, rows: dict[str, np.ndarray]) -> None:
        """Write the state in particle order into ``rows`` (one ``float64[N]`` per variable of
        the snapshot; periodic coordinates wrapped into the box). Few temporaries: a run's
        peak memory is set here and in the neighbour list."""
        st, b, order = self.st, self.p.box, self.cst.order
        tmp = np.empty(self.n)
        c2 = np.empty(self.n)
        _eos.eval_eos(self.cst.material, self.cst.mat_kind, self.cst.mat_par, st.rho, st.e, tmp, c2)
        rows["P"][order] = tmp
        with np.errstate(invalid="ignore"):
            np.sqrt(c2, out=tmp, where=c2 > 0)
        tmp[~(c2 > 0)] = np.nan
        rows["c"][order] = tmp
        for name, a, periodic, lo, hi in (("x", st.x, b.periodic_x, b.xmin, b.xmax),
                                          ("y", st.y, b.periodic_y, b.ymin, b.ymax)):
            if periodic:
                np.subtract(a, lo, out=tmp)
                np.mod(tmp, hi - lo, out=tmp)
                tmp += lo
                rows[name][order] = tmp
            else:
                rows[name][order] = a
        for name in ("vx", "vy", "rho", "e", "h"):
            rows[name][order] = getattr(st, name)
        if self.ss is not None:
            ss = self.ss
            for name in ("sxx", "sxy", "syy", "eps_p"):
                rows[name][order] = getattr(ss, name)
            szz = -(ss.sxx + ss.syy)
            rows["von_mises"][order] = np.sqrt(1.5 * (ss.sxx ** 2 + ss.syy ** 2 + szz ** 2)
                                               + 3.0 * ss.sxy ** 2)

    # --- checkpoints ------------------------------------------------------------------------

    def arrays(self) -> dict[str, np.ndarray]:
        out = {f"st_{k}": getattr(self.st, k) for k in S.State._fields}
        out.update({f"rt_{k}": getattr(self.rt, k) for k in S.Rates._fields})
        out.update(m=self.cst.m, material=self.cst.material, order=self.cst.order,
                   fs=self.ctl.fs, iv=self.ctl.iv)
        if self.ss is not None:
            out.update({f"ss_{k}": getattr(self.ss, k) for k in _str.Stress2._fields[2:]})
        row, step = int(self.ctl.iv[S.IV_DIAG_ROWS]), int(self.ctl.iv[S.IV_STEP])
        out.update(dts=self.ctl.dts[:step], diag_t=self.ctl.diag_t[:row], diag=self.ctl.diag[:row])
        return out

    def restore(self, a: dict[str, np.ndarray]) -> None:
        for k in S.State._fields:
            getattr(self.st, k)[:] = a[f"st_{k}"]
        for k in S.Rates._fields:
            getattr(self.rt, k)[:] = a[f"rt_{k}"]
        self.cst.m[:] = a["m"]
        self.cst.material[:] = a["material"]
        self.cst.order[:] = a["order"]
        self.ctl.fs[:] = a["fs"]
        self.ctl.iv[:] = a["iv"]
        if self.ss is not None:
            for k in _str.Stress2._fields[2:]:
                getattr(self.ss, k)[:] = a[f"ss_{k}"]
        self.ensure(0)
        step, row = a["dts"].shape[0], a["diag_t"].shape[0]
        self.ctl.dts[:step] = a["dts"]
        self.ctl.diag_t[:row] = a["diag_t"]
        self.ctl.diag[:row] = a["diag"]


# --------------------------------------------------------------------------------------------
# Failure reasons, rates for tests
# --------------------------------------------------------------------------------------------

def _reason(mach: Machine, status: int, slot: int) -> str:
    """One-line description of a kernel failure (without the time)."""
    if status == S.PERIOD_SHORT:
        axis = "xy"[int(mach.nb.info[S.INFO_FAIL_AXIS])]
        b = mach.p.box
        period = b.xmax - b.xmin if axis == "x" else b.ymax - b.ymin
        hmax = float(np.max(mach.nb.href)) if mach.nb.href.size else float("nan")
        return (f"periodic {axis} period {period:.6g} does not exceed 2 q_max h = "
                f"{2 * mach.params.q_max * hmax:.6g} (largest h {hmax:.6g})")
    what = failures.what(status)
    if slot < 0:
        return what
    st, i = mach.st, int(slot)
    pid = int(mach.cst.order[i])
    name = mach.p.material_names[int(mach.cst.material[i])]
    detail = f" (rho={st.rho[i]:.6g})" if status == S.RHO_NONPOSITIVE else ""
    return (f"{what}{detail} at particle {pid} (material {name}, x={st.x[i]:.6g}, "
            f"y={st.y[i]:.6g})")


def evaluate_rates(particles: Particles2D, numerics: Numerics, threads: int | None = None,
                   low_memory: bool = False) -> dict[str, np.ndarray]:
    """The rates at the state ``particles``, in particle order (does not modify it).

    Keys ``drho dvx dvy de dh drho_scheme de_scheme omega P c vsig dt_cfl h``; with strength
    also ``dSxx dSxy dSyy`` (``dS/dt``) and the velocity gradient ``lxx lxy lyx lyy``
    (:mod:`pipeline.sph2d.strength`). For m, n, v
    ``h = eta (m/rho)^(1/2)`` whatever ``particles.h`` holds. Raises :class:`SolverFailure`."""
    with _threads(threads):
        mach = Machine(particles, numerics, low_memory)
        status, slot = mach.evaluate()
    if status != S.OK:
        raise SolverFailure(_reason(mach, status, slot))
    names = {"drho_s": "drho_scheme", "de_s": "de_scheme", "om": "omega", "dtc": "dt_cfl"}
    out = {names.get(k, k): mach.in_particle_order(getattr(mach.rt, k)) for k in S.Rates._fields}
    out["h"] = mach.in_particle_order(mach.wk.Q[:mach.n, S.QH].copy())
    if mach.ss is not None:
        for k in ("dxx", "dxy", "dyy", "lxx", "lxy", "lyx", "lyy"):
            out[k.replace("d", "dS", 1) if k[0] == "d" else k] = mach.in_particle_order(getattr(mach.ss, k))
    return out


class _threads:
    """Context: Numba's thread count set to ``threads`` (``None``: every core), then restored."""

    def __init__(self, threads: int | None) -> None:
        import numba
        self.numba = numba
        self.n = numba.config.NUMBA_NUM_THREADS if threads is None else int(threads)
        if not 1 <= self.n <= numba.config.NUMBA_NUM_THREADS:
            raise ConfigError(f"threads: got {threads!r}; allowed: 1 to {numba.config.NUMBA_NUM_THREADS}")

    def __enter__(self) -> int:
        self.old = self.numba.get_num_threads()
        self.numba.set_num_threads(self.n)
        return self.n

    def __exit__(self, *exc: Any) -> None:
        self.numba.set_num_threads(self.old)


# --------------------------------------------------------------------------------------------
# The time loop
# --------------------------------------------------------------------------------------------


def snapshot_targets(num: Numerics, t_end: float) -> tuple[int, float, list[tuple[int, float]]]:
    """``(nsteps, dt_last, [(step, time), ...])``: the snapshot plan, first entry ``(0, 0.0)``.

    ``fixed``: the plan of every solver (:func:`pipeline.runs.step_plan`: snapshots at the steps nearest to
    equally spaced times, the last step shortened to end at ``t_end``); ``cfl``: equally spaced
    times hit exactly (steps unknown: -1)."""
    if num.timestep == "fixed":
        nsteps, dt_last, steps, times = step_plan(t_end, num.dt, num.snapshots)
        return nsteps, dt_last, list(zip(steps, times))
    k = num.snapshots - 1
    times = [t_end * i / k for i in range(k)] + [t_end]
    return -1, 0.0, [(-1, t) for t in times]


def particles_key(p: Particles2D, num: Numerics, t_end: float) -> str:
    """A stable hash of the initial state, the options and ``t_end`` (the checkpoint's key
    when the run has no run_id)."""
    h = hashlib.sha256(json.dumps([num.to_dict(), repr(float(t_end)), p.box.boundaries(),
                                   [p.box.xmin, p.box.xmax, p.box.ymin, p.box.ymax]],
                                  sort_keys=True).encode())
    extra = Particles2D.STRESS + ("str_model", "str_par") if p.has_strength else ()
    for k in Particles2D.FLOATS + ("material", "mat_kind", "mat_par") + extra:
        h.update(np.ascontiguousarray(getattr(p, k)).tobytes())
    return h.hexdigest()[:16]


class _Run:
    """Snapshots, failure and checkpoints of one run around a :class:`Machine`."""

    def __init__(self, mach: Machine, targets, ck_path, ck_key: str, write_ck: bool) -> None:
        self.mach, self.targets = mach, targets
        self.ck_path, self.ck_key, self.write_ck = ck_path, ck_key, write_ck
        # snapshot rows, written in place; a failure's state takes the row of the snapshot
        # its chunk did not reach
        self.data = {k: np.empty((len(targets), mach.n)) for k in mach.snap_vars}
        self.times: list[float] = []
        self.status, self.failure = "ok", ""
        self.first = 1
        self.resumed = False

    def start(self) -> None:
        loaded = ckpt.load(self.ck_path, self.ck_key) if self.ck_path is not None else None
        if loaded is None:
            self.mach.record_diag(0.0)
            self.take(0.0)
            return
        arrays, meta = loaded
        self.mach.restore(arrays)
        self.times = list(meta["times"])
        for k in self.mach.snap_vars:
            self.data[k][:len(self.times)] = arrays[f"snap_{k}"]
        self.first = int(meta["next"])
        self.resumed = True
        self.resumed_at = self.times[-1]

    def take(self, t: float) -> None:
        row = len(self.times)
        self.mach.snapshot_into({k: self.data[k][row] for k in self.mach.snap_vars})
        self.times.append(float(t))

    def snapshots(self) -> dict[str, np.ndarray]:
        """The snapshots so far, ``[time, particle]`` per variable (views)."""
        return {k: v[:len(self.times)] for k, v in self.data.items()}

    def save(self, nxt: int) -> None:
        arrays = self.mach.arrays()
        for k in self.mach.snap_vars:
            arrays[f"snap_{k}"] = self.snapshots()[k]
        ckpt.save(self.ck_path, arrays, {"key": self.ck_key, "times": self.times, "next": nxt})

    def chunk(self, index: int) -> bool:
        """Advance to snapshot ``index``; ``False`` when the run failed. The last snapshot
        (or the failure's) is taken after :meth:`Machine.release`."""
        mach = self.mach
        step_target, t_target = self.targets[index]
        iv, fs = mach.ctl.iv, mach.ctl.fs
        iv[S.IV_TARGET_STEP] = step_target
        fs[S.FS_T_TARGET] = t_target
        # every chunk starts with a rebuild (so that a resumed run is bit-identical)
        iv[S.IV_REBUILD] = 1
        per_call = max(1, SLICE // mach.n)
        while ((iv[S.IV_STEP] < iv[S.IV_TARGET_STEP]) if step_target >= 0
               else (fs[S.FS_T] < fs[S.FS_T_TARGET])):
            mach.advance(per_call)
            iv, fs = mach.ctl.iv, mach.ctl.fs
            if iv[S.IV_STATUS] != S.OK:
                self.fail()
                return False
        if index == len(self.targets) - 1:
            mach.release()
        mach.record_diag(float(fs[S.FS_T]))
        self.take(float(fs[S.FS_T]))
        return True

    def fail(self) -> None:
        mach = self.mach
        iv, fs = mach.ctl.iv, mach.ctl.fs
        t_fail = float(fs[S.FS_T_FAIL])
        self.status = "failed"
        self.failure = (f"{_reason(mach, int(iv[S.IV_STATUS]), int(iv[S.IV_FAIL_SLOT]))} "
                        f"at t={t_fail:.6g} (step {int(iv[S.IV_FAIL_STEP])})")
        mach.release()
        finite = all(np.all(np.isfinite(getattr(mach.st, k))) for k in S.State._fields)
        if finite and t_fail > self.times[-1]:
            self.take(t_fail)


def _want_checkpoints(checkpoint: bool | None, est_s: float) -> bool:
    if checkpoint is not None:
        return bool(checkpoint)
    return est_s > CHECKPOINT_AFTER_S


def _bar(progress, n_chunks: int, est_s: float, desc: str):
    if callable(progress) or progress is False:
        return None
    if progress is None:
        try:
            tty = sys.stderr.isatty()
        except (AttributeError, ValueError):
            tty = False
        if not (tty and est_s > 5.0):
            return None
    from tqdm import tqdm
    return tqdm(total=n_chunks, unit="snapshot", desc=desc, leave=False)


def run_particles(particles: Particles2D, numerics: Numerics, t_end: float, *,
                  threads: int | None = None, checkpoint_dir=None, checkpoint: bool | None = None,
                  low_memory: bool = False, progress: bool | Callable[[float, float], None] | None = None,
                  key: str | None = None, units: str = "dimensionless", attrs: dict | None = None,
                  estimate_s: float | None = None) -> xr.Dataset:
    """Advance ``particles`` to ``t_end``; return the 2D Run dataset.

    ``checkpoint_dir``: where checkpoints live; a checkpoint of the same run (``key``: the
    run_id, or a hash of the particles, options and ``t_end``) found there is resumed. They are
    written at every snapshot when ``checkpoint`` is true, or (``None``) when the run is
    expected (``estimate_s``; else ``EST_COST`` per particle-step) to last more than
    :data:`CHECKPOINT_AFTER_S`, and removed on completion. ``low_memory``: the neighbour list
    keeps no kernel values (:class:`Machine`; the same result, 8 bytes per list entry fewer).
    ``progress``: a bar (``True``; ``None``: on a terminal for long runs) or a callable
    ``progress(t, t_end)`` called after every snapshot. ``attrs`` are added to the dataset's."""
    wall0 = _time.perf_counter()
    t_end = float(t_end)
    if not t_end > 0.0:
        raise ConfigError(f"t_end: got {t_end!r}; allowed: a number > 0")
    nsteps, dt_last, targets = snapshot_targets(numerics, t_end)
    est = particles.n * (t_end / numerics.dt) * EST_COST if estimate_s is None else float(estimate_s)
    key = key or particles_key(particles, numerics, t_end)
    ck_path = ckpt.checkpoint_path(checkpoint_dir, key) if checkpoint_dir is not None else None
    with _threads(threads) as nthreads:
        mach = Machine(particles, numerics, bool(low_memory))
        mach.ctl.iv[S.IV_NSTEPS] = nsteps
        mach.ctl.fs[S.FS_DT_LAST] = dt_last
        mach.ctl.fs[S.FS_T_END] = t_end
        run = _Run(mach, targets, ck_path, key, ck_path is not None and _want_checkpoints(checkpoint, est))
        run.start()
        bar = _bar(progress, len(targets) - 1, est, f"2D {numerics.scheme}")
        try:
            for index in range(run.first, len(targets)):
                if not run.chunk(index):
                    break
                if run.write_ck and index < len(targets) - 1:
                    run.save(index + 1)
                if bar is not None:
                    bar.update(1)
                if callable(progress):
                    progress(float(mach.ctl.fs[S.FS_T]), t_end)
        finally:
            if bar is not None:
                bar.close()
    if ck_path is not None:
        ckpt.remove(ck_path)
    extra = {"threads": int(nthreads), "low_memory": int(bool(low_memory)),
             "resumed_at": float(run.resumed_at) if run.resumed else math.nan}
    extra.update(attrs or {})
    return build_dataset(mach, run, _time.perf_counter() - wall0, units, extra)


# --------------------------------------------------------------------------------------------
# The dataset
# --------------------------------------------------------------------------------------------

def _annotate(ds: xr.Dataset, units: str) -> xr.Dataset:
    """Units, long names and Conventions from :mod:`pipeline.variables` (declared once there)."""
    from .. import variables

    return variables.annotate(ds, units, dimension=2)


def build_dataset(mach: Machine, run: _Run, wall: float, units: str, extra: dict) -> xr.Dataset:
    dims = ("time", "particle")
    data = {k: (dims, v) for k, v in run.snapshots().items()}
    data["m"] = (("particle",), mach.in_particle_order(mach.cst.m))
    data["material"] = (("particle",), mach.in_particle_order(mach.cst.material))
    c = mach.ctl
    rows, steps = int(c.iv[S.IV_DIAG_ROWS]), int(c.iv[S.IV_STEP])
    diag = c.diag[:rows]
    for k, name in enumerate(S.DIAG_NAMES):
        data[name] = (("diag_time",), diag[:, k].copy())
    data["total_energy"] = (("diag_time",), diag[:, 3] + diag[:, 4])
    dts = c.dts[:steps].copy()
    data["dt_step"] = (("step",), dts)
    coords = {"time": ("time", np.asarray(run.times, dtype=np.float64)),
              "particle": ("particle", np.arange(mach.n, dtype=np.int64)),
              "diag_time": ("diag_time", c.diag_t[:rows].copy()),
              "step": ("step", np.arange(steps, dtype=np.int64))}
    attrs = {"Conventions": "CF-1.10", "dimension": 2,
             "boundaries": json.dumps(mach.p.box.boundaries()),
             "box": json.dumps([mach.p.box.xmin, mach.p.box.xmax, mach.p.box.ymin, mach.p.box.ymax]),
             "n_particles": mach.n, "status": run.status, "failure": run.failure,
             "wall_time_s": float(wall), "n_steps": steps,
             "dt_min_used": float(dts.min()) if steps else float("nan"),
             "dt_max_used": float(dts.max()) if steps else float("nan"),
             "neighbour_rebuilds": int(mach.nb.info[S.INFO_REBUILDS]),
             "neighbour_skin": float(SKIN), "units": units,
             "materials": json.dumps(list(mach.p.material_names))}
    attrs.update(extra)
    return _annotate(xr.Dataset(data, coords=coords, attrs=attrs), units)


# --------------------------------------------------------------------------------------------
# Cases, warm-up
# --------------------------------------------------------------------------------------------


def run_case(config, threads: int | None = None, checkpoint_dir=None, progress=None,
             particles: Particles2D | None = None, checkpoint: bool | None = None,
             low_memory: bool | None = None) -> xr.Dataset:
    """Run a 2D case configuration; the Run dataset with the attributes of
    :func:`pipeline.runs.run_attrs` plus ``dimension``, ``boundaries``, ``threads``,
    ``resumed_at`` (the time of the checkpoint it resumed from; NaN when it started at 0).

    ``checkpoint``: ``True`` checkpoints at every snapshot in ``checkpoint_dir``; ``None``
    when the run is expected (:func:`pipeline.twod.cost.seconds`) to exceed
    :data:`CHECKPOINT_AFTER_S`. ``low_memory``: :func:`run_particles`.

    ``particles`` overrides the initial state (else :func:`pipeline.twod.layouts.initial_particles`).
    The case's unit system is its ``units`` attribute when it has one (``"dimensionless"`` or ``"cm-g-us"``)."""
    estimate = None  # given particles: estimated from their count (EST_COST)
    if particles is None:
        from .cost import seconds
        from .layouts import initial_particles
        estimate = seconds(config)  # before the particles exist: from the case alone
        particles = initial_particles(config)
    num = config.numerics
    ds = run_particles(particles, num, config.t_end, threads=threads, checkpoint_dir=checkpoint_dir,
                       checkpoint=checkpoint, low_memory=bool(low_memory), progress=progress,
                       key=config.run_id,
                       units=getattr(config.case, "units", None) or "dimensionless",
                       estimate_s=estimate)
    attrs = run_attrs(config, particles.n, ds.attrs["status"], ds.attrs["failure"],
                      ds.attrs["wall_time_s"], particles.material_names)
    attrs["timestep"] = num.timestep
    ds.attrs.update({k: v for k, v in attrs.items() if k not in ("dimension",)})
    return ds


def warmup_particles(nx: int = 8, ny: int = 6, boundaries: dict | None = None) -> Particles2D:
    """A small lattice, three EOS kinds in three column bands (periodic in x, walls in y)."""
    from ..config import EOS_CODE, EOS_TABLE_WIDTH
    from .particles import Box
    dx = 1.0 / nx
    xs, ys = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx)
    x, y = xs.ravel(), ys.ravel()
    n = x.size
    kinds = np.array([EOS_CODE["barotropic"], EOS_CODE["ideal"], EOS_CODE["polynomial"]], dtype=np.int64)
    par = np.zeros((3, EOS_TABLE_WIDTH))
    par[0, :2] = (1.0, 1.0)
    par[1, 0] = 5.0 / 3.0
    par[2, :6] = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    mat = np.minimum((x * 3).astype(np.int64), 2)
    b = boundaries or {"left": "periodic", "right": "periodic", "bottom": "wall", "top": "wall"}
    rho = np.ones(n)
    m = rho * dx * dx
    return Particles2D(x=x, y=y, vx=0.1 * np.sin(2 * np.pi * y), vy=np.zeros(n), rho=rho,
                       e=np.ones(n), h=1.2 * np.sqrt(m / rho), m=m, material=mat, mat_kind=kinds,
                       mat_par=par, box=Box(0.0, 1.0, 0.0, ny * dx, **b),
                       material_names=("baro", "ideal", "poly"))


def _warm_machine() -> Machine:
    """The warm-up lattice's machine (compiles what building one needs: ``h`` from the density,
    the empty list and work arrays)."""
    return Machine(warmup_particles(), Numerics(scheme="m", dt0=1e-3, snapshots=2, alpha_e=0.5))


def _warm_common() -> None:
    """The part of a cold warm-up that both of :func:`warmup_parts` call into: the machine, the
    rebuild's ``h`` (``smoothing_length``, also the validity test's and the EOS pass's), the
    minimum image (the search's and the passes'), the finite check (the EOS pass's and the
    force pass's), the ghosts' refresh (its mirror is also the rebuild's)."""
    m = _warm_machine()
    _nbrs._wrap_and_h(m.params, m.box, m.st, m.cst, m.nb.href)
    min_image(0.5, 1.0, True)
    _rates._finite(1.0)
    refresh_ghosts(m.box, m.nb, m.wk, m.n)


def _warm_passes() -> None:
    """Every kernel of a rate evaluation and a step but the list's rebuild, called directly on
    the warm-up machine and its empty list (the arguments of the calls in
    :func:`pipeline.sph2d.rates.evaluate` and :func:`pipeline.sph2d.integrate.advance`, so the
    same signatures)."""
    m = _warm_machine()
    n = m.n
    _rates.first_failure(m.wk.stat, n)
    list_valid(m.params, m.box, m.st, m.cst, m.nb)
    _rates.pass_density(m.params, m.box, m.nb, m.wk, m.rt, n)
    _rates.copy_ghost_pc(m.nb, m.wk, n)
    _rates.pass_force(m.params, m.stp, m.box, m.nb, m.wk, m.rt, n)
    trad = m.params.scheme == S.SCHEME_TRADITIONAL
    _integ._kick_drift(m.st, m.pred, m.rt, 0.0, 0.0, trad, True, m.wk.stat)
    _integ._kick(m.st, m.cst.m, m.rt, 0.0, trad, m.params.eta, m.wk.stat)


def _warm_search() -> None:
    """The list's rebuild (:func:`pipeline.sph2d.neighbours.rebuild`: the sort, the ghosts, the
    search) and the EOS pass (:func:`pipeline.sph2d.rates.prepare`: with it the two parts take
    about as long), on the warm-up machine."""
    m = _warm_machine()
    _rates.prepare(m.params, m.box, m.st, m.cst, m.wk)
    rebuild(m.params, m.box, m.st, m.st, m.pred, m.cst, m.nb, m.wk)


def warmup_parts() -> tuple[tuple[str, Callable[[], None]], ...]:
    """A cold :func:`warmup` in parts (:func:`pipeline.cluster.warmup`): ``common`` first, then
    ``passes`` and ``search``, which compile disjoint sets of cached kernels
    (``tests/test_warmup_parts.py`` checks it), so two processes take them side by side;
    :func:`warmup` then compiles what calls them (the rate evaluation, the time loop), loading
    them from the cache. On a cold cache with two workers: 51.5-57.4 s instead of 81.6-90.9
    (docs/sweep.md, "A cold 2D warm-up in parts")."""
    return (("common", _warm_common), ("passes", _warm_passes), ("search", _warm_search))


def warmup(strength: bool = True) -> None:
    """Compile (or load from the cache) every 2D kernel: each scheme, integrator and time-step
    rule on a tiny periodic/walled lattice (the options are integer codes: one compilation),
    and with ``strength`` the strength path (:mod:`pipeline.sph2d.strength`) on two steps of
    ``ep-piston-2d``, so that a sweep's first run with strength does not compile it inside its
    task. A sweep without strength skips it (:func:`pipeline.cluster.warmup`): on a cold
    Numba cache the strength path is about a third of the compilation."""
    from ..cases import make_run
    from ..sph2d import reference
    p = warmup_particles()
    for scheme in SCHEME_CODE:
        reference.omega(SCHEME_CODE[scheme], p.x, p.y, p.m, p.rho, p.h, 3.0)
        reference.density_estimate(SCHEME_CODE[scheme], p.x, p.y, p.m, p.rho, p.h, 3.0)
        for integrator in INTEGRATORS:
            for timestep in TIMESTEPS:
                num = Numerics(scheme=scheme, integrator=integrator, timestep=timestep, dt0=1e-3,
                               snapshots=2, alpha_e=0.5)
                run_particles(p, num, 2e-3, threads=1, progress=False)
        evaluate_rates(p, Numerics(scheme=scheme), threads=1)
    if not strength:
        return
    for integrator in INTEGRATORS:
        for timestep in TIMESTEPS:
            cfg = make_run("ep-piston-2d", integrator=integrator, timestep=timestep, snapshots=2)
            cfg = make_run("ep-piston-2d", integrator=integrator, timestep=timestep, snapshots=2,
                           t_end=2 * cfg.numerics.dt)
            run_case(cfg, threads=1, progress=False)


# --------------------------------------------------------------------------------------------
# A sample state for the physics suites (the registry's ``sample_rates``)
# --------------------------------------------------------------------------------------------


def sample_particles(seed: int = 0, boundary: str = "free") -> Particles2D:
    """A jittered 12 x 10 lattice (spacing 0.05) of ideal gas (left half) and test3's aluminium
    (right half) with random velocities, densities within 5 % and energies; sides ``free``,
    ``wall`` or ``periodic``."""
    from ..config import EOS_CODE, EOS_TABLE_WIDTH
    from .particles import Box

    rng = np.random.default_rng(seed)
    nx, ny, d = 12, 10, 0.05
    xs, ys = np.meshgrid((np.arange(nx) + 0.5) * d, (np.arange(ny) + 0.5) * d, indexing="ij")
    n = nx * ny
    x = xs.ravel() + rng.uniform(-0.2, 0.2, n) * d
    y = ys.ravel() + rng.uniform(-0.2, 0.2, n) * d
    mat = (xs.ravel() > 0.5 * nx * d).astype(np.int64)
    rho = np.where(mat == 1, 2.785, 1.0) * rng.uniform(0.95, 1.05, n)
    m = np.where(mat == 1, 2.785, 1.0) * d * d
    par = np.zeros((2, EOS_TABLE_WIDTH))
    par[0, 0] = 5.0 / 3.0
    par[1, :6] = (2.785, 0.791, 1.325, 0.8058, 2.03, 2.03)
    return Particles2D(x=x, y=y, vx=rng.normal(0, 0.3, n), vy=rng.normal(0, 0.3, n), rho=rho,
                       e=rng.uniform(0.5, 1.5, n), h=1.2 * np.sqrt(m / rho) * rng.uniform(0.9, 1.1, n),
                       m=m, material=mat, mat_kind=np.array([EOS_CODE["ideal"], EOS_CODE["polynomial"]]),
                       mat_par=par, box=Box(0.0, nx * d, 0.0, ny * d, *((boundary,) * 4)),
                       material_names=("gas", "al"))


def sample_rates(scheme: str, seed: int = 0, boundary: str = "free", mirrored: bool = False,
                 **options) -> dict[str, np.ndarray]:
    """The 2D ``sample_rates`` entry of the registry: the rates of :func:`sample_particles`
    in vector form (``x, v, dv`` of shape ``(N, 2)``); ``mirrored``: the state reflected about
    the box's vertical centre line (``x -> xmin + xmax - x``, ``vx -> -vx``). ``options``: run
    options (default all dissipation on, ``alpha_e = 0.5``)."""
    p = sample_particles(seed, boundary)
    if mirrored:
        p.x[:] = p.box.xmin + p.box.xmax - p.x
        p.vx[:] *= -1.0
    r = evaluate_rates(p, Numerics(**{"scheme": scheme, "alpha_e": 0.5, **options}), threads=1)
    out = {k: r[k] for k in ("drho", "de", "P", "drho_scheme", "de_scheme")}
    out.update(m=p.m, x=np.stack([p.x, p.y], axis=1), v=np.stack([p.vx, p.vy], axis=1), rho=p.rho,
               e=p.e, dv=np.stack([r["dvx"], r["dvy"]], axis=1))
    return out
