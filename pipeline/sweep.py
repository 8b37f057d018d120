"""Running a study's runs on a Dask cluster: planning, the worker task, failures, progress, cost.

- :func:`plan` splits the runs of a study by the state of their files (:func:`run_state`):
  results are kept (status ok, and physical blow-ups: ``failure_kind`` blow-up), runs that
  raised (``failure_kind`` exception) and missing or incomplete files are run again;
  ``retry_failed`` reruns the blow-ups too, ``force`` everything. :func:`remove_temporaries`
  clears what a killed writer left behind.
- :func:`execute_run` is the task: it runs on a worker, re-creates the configuration from its
  canonical JSON (nothing is evaluated), runs the solver and writes ``DIR/runs/<run_id>.nc``
  atomically *on the worker* (a filesystem shared by the client and every worker is assumed),
  then scores the file there and caches its record in ``DIR/metrics/`` (:func:`prescore`: the
  aggregation's own cache, so ``pipeline aggregate`` reads the scores back).
- :func:`run_sweep` submits the tasks (longest first), collects them as they finish, keeps
  going past failures and shows progress. A physical blow-up is a result (status failed, written
  by the solver). A Python exception in a task is retried once by Dask (``retries=1``); if the
  retry fails too, the run is recorded as failed: a Run dataset holding only the attributes
  (status failed, the exception as the reason) and the traceback in ``DIR/failures.log``.
  Ctrl-C cancels what is queued; finished runs are kept and a rerun completes the study.
- :class:`CostModel` estimates run times from particles x steps (each run's solver answers
  both, :mod:`pipeline.registry`), at a cost per particle-step per solver and time-step mode,
  calibrated by the ``wall_time_s`` and ``n_steps`` of finished runs when there are any
  (``pipeline sweep --dry-run``).
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import re
import sys
import time
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence, TextIO

import numpy as np
import xarray as xr

from . import registry
from .config import RunConfig
from .io import iter_runs, run_status, write_dataset, write_text
from .provenance import version_line
from .runs import run_attrs, step_plan
from .study import RunSpec, Study

# --------------------------------------------------------------------------------------------
# Cost model: particles x steps
# --------------------------------------------------------------------------------------------


def particle_count(config: RunConfig) -> int:
    """Particles of the run's initial layout, asked of its solver (:func:`pipeline.registry.particle_count`)."""
    return registry.particle_count(config)


def _steps(t_end: float, dt: float) -> int:
    """Steps of ``dt`` up to ``t_end``, counted as every solver does (:func:`pipeline.runs.step_plan`)."""
    return int(step_plan(t_end, dt, 2)[0])


def step_count(config: RunConfig) -> float:
    """Steps of the run, asked of its solver: counted for a ``fixed`` step (``dt = dt0 /
    refine``, docs/equations.md, time step and integrators), estimated for ``cfl``."""
    return registry.step_count(config)


def particle_steps(config: RunConfig) -> float:
    return float(particle_count(config)) * step_count(config)


@dataclass(frozen=True)
class Sample:
    """A finished run, as the cost model sees it: its cost class and case, its particles, the
    steps it took and the steps its solver estimated beforehand, its solver wall time."""

    cost_class: str
    case: str  # the case's name and the layout ("test2-2d|equal-mass"): runs alike in cost
    particles: float
    steps: float
    estimated_steps: float
    wall_s: float

    @property
    def work(self) -> float:
        return self.particles * self.steps


def _fit(pts: list[tuple[float, float]], overhead: float) -> tuple[float, float]:
    """``(overhead_s, s_per_particle_step)`` from ``(particle-steps, wall)`` pairs: least
    squares for both when the costs span a factor of two or more, else the median rate with
    ``overhead`` (at most half the shortest wall time)."""
    cost = np.array([p[0] for p in pts])
    wall = np.array([p[1] for p in pts])
    if len(pts) >= 3 and cost.max() >= 2 * cost.min():
        slope, intercept = np.polyfit(cost, wall, 1)
        if slope > 0 and intercept >= 0:
            return float(intercept), float(slope)
    over = min(overhead, 0.5 * float(wall.min()))
    return over, max(float(np.median((wall - over) / cost)), 1e-12)


@dataclass
class CostModel:
    """``seconds = overhead + rate(class) particles steps + io_s`` per run.

    ``particles`` and ``steps`` are the solver's answers (:func:`pipeline.registry.particle_count`,
    :func:`~pipeline.registry.step_count`; a ``cfl`` run's steps times the ratio of taken to
    estimated steps of the finished runs of its case, ``step_ratio``). ``rate(class)`` is the
    cost per particle-step of the run's cost class (solver and time-step mode,
    :func:`pipeline.registry.cost_class`): the solver's measured one
    (:func:`pipeline.registry.s_per_particle_step`), refitted per class with its overhead by
    :meth:`calibrate` from finished runs. The first two terms are the solver's own
    time (the ``wall_time_s`` a Run dataset records); ``io_s`` is what a run costs around the
    solver (writing its NetCDF file, scheduling), which ``wall_time_s`` does not see.
    """

    overhead_s: float = 0.05
    io_s: float = 0.05
    rates: dict[str, float] = field(default_factory=dict)  # calibrated classes only
    overheads: dict[str, float] = field(default_factory=dict)
    case_rates: dict[str, float] = field(default_factory=dict)  # by case and layout
    step_ratio: dict[str, float] = field(default_factory=dict)
    calibrated: dict[str, int] = field(default_factory=dict)

    @property
    def calibrated_on(self) -> int:
        return sum(self.calibrated.values())

    def steps(self, config: RunConfig) -> float:
        est = step_count(config)
        if config.numerics.timestep == "cfl":
            est *= self.step_ratio.get(sample_key(config), 1.0)
        return est

    def rate(self, config: RunConfig) -> float:
        """Seconds per particle-step: the calibrated one of finished runs of the same case and
        layout (a case's cost per particle-step varies fourfold between cases), else of the
        run's class, else its solver's measured one."""
        rate = self.case_rates.get(sample_key(config), self.rates.get(registry.cost_class(config)))
        return rate if rate is not None else registry.s_per_particle_step(config)

    def work(self, config: RunConfig) -> float:
        """Particle-steps of the run (the cfl steps corrected by finished runs)."""
        return float(particle_count(config)) * self.steps(config)

    def predict(self, config: RunConfig) -> float:
        over = self.overheads.get(registry.cost_class(config), self.overhead_s)
        return over + self.rate(config) * self.work(config) + self.io_s

    def makespan(self, configs: Sequence[RunConfig], workers: int) -> float:
        """Wall time of the runs on ``workers`` workers, longest first (as submitted)."""
        loads = [0.0] * max(1, workers)
        for t in sorted((self.predict(c) for c in configs), reverse=True):
            i = loads.index(min(loads))
            loads[i] += t
        return max(loads)

    def describe(self, configs: Iterable[RunConfig]) -> str:
        """One phrase per cost class of ``configs``: its rate and where it comes from."""
        first: dict[str, RunConfig] = {}
        for c in configs:
            first.setdefault(registry.cost_class(c), c)
        parts = []
        for cls_, config in sorted(first.items()):
            n = self.calibrated.get(cls_, 0)
            how = f"calibrated on {n} finished runs" if n else "the solver's measured default"
            parts.append(f"{cls_} {self.rate(config) * 1e9:.0f} ns per particle-step ({how})")
        return "; ".join(parts)

    @classmethod
    def calibrate(cls, samples: Iterable[Sample]) -> "CostModel":
        """Refit each cost class's overhead and rate from its finished runs (:func:`_fit`), each
        case's (and layout's) rate with its class's overhead, and each case's ratio of taken to
        estimated cfl steps (their medians)."""
        model = cls()
        by_class: dict[str, list[Sample]] = {}
        ratios: dict[str, list[float]] = {}
        for smp in samples:
            if not (smp.work > 0 and math.isfinite(smp.wall_s) and smp.wall_s > 0):
                continue
            by_class.setdefault(smp.cost_class, []).append(smp)
            if smp.cost_class.endswith("-cfl") and smp.estimated_steps > 0:
                ratios.setdefault(smp.case, []).append(smp.steps / smp.estimated_steps)
        by_case: dict[str, list[Sample]] = {}
        for c, group in by_class.items():
            over, rate = _fit([(smp.work, smp.wall_s) for smp in group], model.overhead_s)
            model.overheads[c], model.rates[c], model.calibrated[c] = over, rate, len(group)
            for smp in group:
                by_case.setdefault(smp.case, []).append(smp)
        for key, group in by_case.items():
            over = model.overheads[group[0].cost_class]
            model.case_rates[key] = max(float(np.median([(smp.wall_s - over) / smp.work for smp in group])), 1e-12)
        model.step_ratio = {case: float(np.median(r)) for case, r in ratios.items()}
        return model


def sample_key(config: RunConfig) -> str:
    """Runs alike in cost per particle-step and in their cfl steps: same case, same layout."""
    return f"{config.case.name}|{config.numerics.layout}"


def _sample(attrs: dict) -> Sample | None:
    """The :class:`Sample` of a finished ok run file's attributes, or ``None``."""
    if attrs.get("status") != "ok":
        return None
    n, t_end, dt, wall = (float(attrs[k]) for k in ("n_particles", "t_end", "dt", "wall_time_s"))
    steps = float(attrs["n_steps"]) if "n_steps" in attrs else float(_steps(t_end, dt))
    try:
        config = RunConfig.from_json(str(attrs["config"]))
        cls_, est, case = registry.cost_class(config), step_count(config), sample_key(config)
    except Exception:  # written by another version, or without its configuration
        cls_, est, case = f"{int(attrs.get('dimension', 1))}d-{attrs.get('timestep', 'fixed')}", 0.0, str(attrs.get("case", ""))
    return Sample(cls_, case, n, steps, est, wall)


def finished_samples(directory: Path, limit: int = 200) -> list[Sample]:
    """The :class:`Sample` of up to ``limit`` finished ok runs in ``DIR/runs`` (newest first)."""
    out: list[Sample] = []
    files = sorted(iter_runs(directory), key=lambda p: p.stat().st_mtime, reverse=True)
    for path in files[:limit]:
        try:
            with xr.open_dataset(path, engine="netcdf4") as ds:
                smp = _sample(dict(ds.attrs))
        except Exception:  # unreadable or without the attributes: not a sample
            continue
        if smp is not None:
            out.append(smp)
    return out


def format_duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


# --------------------------------------------------------------------------------------------
# Planning
# --------------------------------------------------------------------------------------------


def run_path(out: Path, run_id: str) -> Path:
    return Path(out) / "runs" / f"{run_id}.nc"


#: what a run file in ``DIR/runs/`` holds (:func:`run_state`); ``None``: no complete file
RUN_STATES = ("ok", "blow-up", "exception")


def run_state(path: str | os.PathLike) -> str | None:
    """``'ok'``, ``'blow-up'`` (a physical blow-up: a result), ``'exception'`` (the record of a
    run that raised or lost its worker), or ``None`` (missing, or not a complete Run dataset).

    A failed file says which by its ``failure_kind`` attribute; one written before that
    attribute existed is a blow-up if it holds data (the solver's dataset), an exception if it
    holds only attributes (the record :func:`failed_dataset` writes).
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            a = ds.attrs
            if a.get("status") not in ("ok", "failed") or "run_id" not in a:
                return None
            if a["status"] == "ok":
                return "ok"
            kind = str(a.get("failure_kind", ""))
            if kind in RUN_STATES:
                return kind
            return "blow-up" if ds.data_vars else "exception"
    except Exception:  # unreadable or truncated: not a result
        return None


@dataclass
class Plan:
    """The runs of a study split by the state of their files, and what a sweep runs.

    Kept (results): ``done`` (ok) and ``blow_ups`` (a physical blow-up is deterministic: running
    it again gives the same failure). Run again: ``raised`` (an exception or a lost worker),
    ``missing`` (no complete file), and ``rerun`` (results run again on request:
    ``retry_failed`` adds the blow-ups, ``force`` every run).
    """

    runs: list[RunSpec]
    done: list[RunSpec] = field(default_factory=list)
    blow_ups: list[RunSpec] = field(default_factory=list)
    raised: list[RunSpec] = field(default_factory=list)
    missing: list[RunSpec] = field(default_factory=list)
    rerun: list[RunSpec] = field(default_factory=list)

    @property
    def todo(self) -> list[RunSpec]:
        return self.raised + self.missing + self.rerun

    @property
    def kept(self) -> int:
        """Runs whose result stays as it is (not run by the sweep)."""
        return len(self.runs) - len(self.todo)

    def counts(self) -> str:
        """One line: how many runs of each kind, and how many the sweep runs."""
        kept_b = len([s for s in self.blow_ups if s not in self.rerun])
        return (f"{len(self.runs)} runs: {len(self.done)} ok, {len(self.blow_ups)} blow-up "
                f"({kept_b} kept), {len(self.raised)} raised (run again), "
                f"{len(self.missing)} missing or incomplete; {len(self.todo)} to run")


def plan(study: Study, out: Path, force: bool = False, retry_failed: bool = False) -> Plan:
    """Which runs keep their result and which the sweep runs (see :class:`Plan`)."""
    p = Plan(runs=study.runs())
    for spec in p.runs:
        state = run_state(run_path(out, spec.run_id))
        {"ok": p.done, "blow-up": p.blow_ups, "exception": p.raised, None: p.missing}[state].append(spec)
        if (state == "ok" and force) or (state == "blow-up" and (force or retry_failed)):
            p.rerun.append(spec)
    return p


#: the temporary files of :func:`pipeline.io.atomic_target` (``.<name>.<8 random>.tmp``) and
#: of :func:`pipeline.io.check_writable` (``.write-probe.<8 random>``)
TEMPORARY = re.compile(r"^\.(.+\.[a-z0-9_]{8}\.tmp|write-probe\.[a-z0-9_]{8})$")
#: a temporary file at least this much older than the sweep's start has no writer left (a file
#: is written in one go, a run's NetCDF in well under a second); a younger one may belong to
#: another sweep of the same directory that is writing it now, and is left alone
TEMPORARY_AGE_S = 60.0


def remove_temporaries(out: Path, before: float) -> list[Path]:
    """Remove the temporary files a killed writer left in the study directory ``out`` (and its
    ``runs/``, ``metrics/`` and ``figures/``): only names of the pipeline's own pattern
    (:data:`TEMPORARY`) last modified before ``before - TEMPORARY_AGE_S`` (a ``time.time()``)."""
    removed = []
    for d in (Path(out), Path(out) / "runs", Path(out) / "metrics", Path(out) / "figures"):
        if not d.is_dir():
            continue
        for f in d.iterdir():
            try:
                if TEMPORARY.match(f.name) and f.is_file() and f.stat().st_mtime < before - TEMPORARY_AGE_S:
                    f.unlink()
                    removed.append(f)
            except FileNotFoundError:  # removed meanwhile (by its writer, or another sweep)
                continue
    return removed


def prepare_directory(study: Study, out: Path) -> None:
    """``DIR/runs/``, ``DIR/study.yaml`` (the study file as given) and ``DIR/VERSION``."""
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    write_text(study.text if study.text is not None else study.to_yaml(), out / "study.yaml")
    write_text(version_line() + "\n", out / "VERSION")


# --------------------------------------------------------------------------------------------
# The task (runs on a worker)
# --------------------------------------------------------------------------------------------


def execute_run(config_json: str, run_id: str, path: str, force: bool = False,
                low_memory: bool = False) -> dict[str, Any]:
    """Run one configuration and write its Run dataset to ``path`` (atomically, on the worker).

    Returns a small summary for the client. A physical blow-up is a result (status failed);
    any exception propagates to Dask, which retries the task once. The solver is the one of the
    case's dimension (:func:`pipeline.registry.run`); ``low_memory`` goes to a solver that takes
    it (2D: the same bits with less memory, docs/solver.md) and is ignored by the others.
    """
    config = RunConfig.from_json(config_json)
    if config.run_id != run_id:  # the JSON round trip must be exact, or the file is misnamed
        raise RuntimeError(f"configuration JSON gives run_id {config.run_id}, expected {run_id}")
    if not force and run_status(path) == "ok":  # finished meanwhile (another sweep of the same DIR)
        return {"run_id": run_id, "status": "ok", "failure": "", "skipped": True, "pid": os.getpid()}
    t0 = time.perf_counter()
    # one thread per worker (the cluster parallelises across runs); a long run checkpoints at its
    # snapshots beside the runs, so a resumed sweep continues it rather than starting again
    ds = registry.run(config, progress=False, strict=False, threads=1,
                      checkpoint_dir=str(Path(path).parent.parent / "checkpoints"),
                      low_memory=True if low_memory else None)
    # Inside a worker, xarray would guard the NetCDF write with a *distributed* lock (a
    # scheduler round trip per file, and a worker-side client that outlives a Ctrl-C); the
    # dataset is in memory and the file is this task's own, so a local lock is enough.
    import dask

    with dask.config.set(scheduler="synchronous"):
        write_dataset(ds, path)
    prescore(path)
    return {
        "run_id": run_id,
        "status": str(ds.attrs.get("status", "")),
        "failure": str(ds.attrs.get("failure", "")),
        "wall_time_s": float(ds.attrs.get("wall_time_s", time.perf_counter() - t0)),
        "skipped": False,
        "pid": os.getpid(),
    }


def prescore(path: str | os.PathLike) -> bool:
    """Score the run file just written at ``path`` and cache its record in ``DIR/metrics/``,
    on the worker that wrote it: what ``pipeline aggregate`` would compute and cache (the same
    :func:`pipeline.aggregate.score_run` of the file, the same key of its size, modification
    time and scoring code), so the aggregation reads it back instead of starting a cluster to
    score every run again. Never raises: a run that cannot be scored here is scored (or
    reported) by the aggregation. ``True`` when the record was cached."""
    from .aggregate import cache_key, score_run, write_cached

    path = Path(path)
    try:
        key = cache_key(path)
        rec = score_run(path)
        if rec.pop("_error", False):
            return False
        write_cached(path.parent.parent / "metrics", path, key, rec)
        return True
    except Exception:  # e.g. an unwritable metrics/: the aggregation scores the run
        return False


def failed_dataset(config: RunConfig, reason: str) -> xr.Dataset:
    """The record of a run that raised instead of returning: attributes only, status failed
    (those of a Run dataset, :func:`pipeline.runs.run_attrs`, plus ``failure_kind``)."""
    attrs = run_attrs(config, particle_count(config), "failed", reason, math.nan)
    attrs["failure_kind"] = "exception"
    return xr.Dataset(attrs=attrs)


# --------------------------------------------------------------------------------------------
# Progress
# --------------------------------------------------------------------------------------------


class Progress:
    """A tqdm bar on a terminal; plain lines every ``every`` seconds otherwise; or nothing.

    ``mode``: ``'bar'``, ``'lines'``, ``'none'``, or ``None`` to choose from the stream
    (a TTY gets the bar, anything else plain lines).
    """

    def __init__(self, total: int, initial: int, desc: str, mode: str | None = None,
                 stream: TextIO | None = None, every: float = 10.0, work: float | None = None):
        self.stream = stream if stream is not None else sys.stderr
        if mode is None:
            mode = "bar" if getattr(self.stream, "isatty", lambda: False)() else "lines"
        self.mode, self.total, self.initial, self.desc, self.every = mode, total, initial, desc, every
        self.n, self.failed = initial, 0
        # the time left of the plain lines is weighted by the predicted cost of the runs (they
        # are submitted longest first, so a count-based estimate would be pessimistic early)
        self.work_total = work if work is not None else float(total - initial)
        self.work_done = 0.0
        self.t0 = self.last = time.monotonic()
        self.bar = None
        if mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=initial, desc=desc, unit="run", file=self.stream,
                            dynamic_ncols=True, smoothing=0.05)
            self.bar.set_postfix(failed=0)

    def update(self, failed: bool, work: float = 1.0) -> None:
        self.n += 1
        self.failed += int(failed)
        self.work_done += work
        if self.bar is not None:
            self.bar.update(1)
            if failed:
                self.bar.set_postfix(failed=self.failed)
        elif self.mode == "lines":
            now = time.monotonic()
            if now - self.last >= self.every:
                self.last = now
                self._line()

    def _line(self) -> None:
        elapsed = time.monotonic() - self.t0
        done = self.work_done
        left = max(0.0, self.work_total - done) * elapsed / done if done > 0 else math.inf
        self.stream.write(f"{self.desc}: {self.n}/{self.total} runs done, {self.failed} failed, "
                          f"{format_duration(elapsed)} elapsed, ~{format_duration(left)} left\n")
        self.stream.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.mode == "lines" and self.n > self.initial:
            self._line()


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------


@dataclass
class SweepResult:
    total: int                 # runs of the study
    skipped: int               # results kept from before this sweep (ok, and blow-ups)
    kept_blow_ups: int = 0     # of which blow-ups (a result: kept unless --retry-failed)
    ok: int = 0                # run now, status ok
    failed: int = 0            # run now, a physical blow-up (status failed: a result)
    errors: int = 0            # run now, an exception (after the retry) or a lost worker
    interrupted: bool = False
    elapsed_s: float = 0.0
    pids: set[int] = field(default_factory=set)  # worker processes that ran the tasks

    @property
    def ran(self) -> int:
        return self.ok + self.failed + self.errors

    def line(self, study: str) -> str:
        kept_ok = self.skipped - self.kept_blow_ups
        return (f"study {study}: {self.ok + kept_ok}/{self.total} runs ok ({kept_ok} kept from before, "
                f"{self.ok} run now), {self.failed + self.kept_blow_ups} failed by a blow-up ({self.kept_blow_ups} "
                f"kept from before, {self.failed} run now), {self.errors} errors, {format_duration(self.elapsed_s)}")


class FailureLog:
    """``DIR/failures.log``: one entry per failed run of each sweep (rewritten atomically)."""

    def __init__(self, path: Path, header: str):
        self.path = Path(path)
        self.header = header
        self.started = False

    def add(self, text: str) -> None:
        old = self.path.read_text() if self.path.is_file() else ""
        if not self.started:
            old += f"=== {self.header} ===\n"
            self.started = True
        write_text(old + text.rstrip("\n") + "\n", self.path)


def _label(spec: RunSpec) -> str:
    return ", ".join(f"{k}={v}" for k, v in spec.coords.items())


class _Collector:
    """Records each finished task of a sweep: counts, ``failures.log``, the progress bar."""

    def __init__(self, result: SweepResult, out: Path, log: FailureLog, bar: Progress,
                 predicted: dict[str, float]) -> None:
        self.result, self.out, self.log, self.bar, self.predicted = result, out, log, bar, predicted

    def finished(self, fut: Any, spec: RunSpec) -> None:
        """A task that returned: its run file must read as the worker said it wrote it."""
        result, path = self.result, run_path(self.out, spec.run_id)
        res = fut.result()
        if "pid" in res:
            result.pids.add(int(res["pid"]))
        seen = run_status(path)
        if seen != res["status"]:
            # the worker wrote it, the client cannot see it: no shared filesystem?
            result.errors += 1
            self.log.add(f"{spec.run_id} error: the worker reported status {res['status']!r} but {path} reads "
                         f"as {seen!r} here (is {self.out} on a filesystem shared with the workers?) [{_label(spec)}]")
        elif res["status"] == "ok":
            result.ok += 1
        else:
            result.failed += 1
            self.log.add(f"{spec.run_id} failed (a result): {res['failure']} [{_label(spec)}]")
        self.bar.update(failed=res["status"] != "ok", work=self.predicted[spec.run_id])

    def error(self, fut: Any, spec: RunSpec) -> None:
        """A task that raised after its retry: the traceback to the log, a failed record."""
        path = run_path(self.out, spec.run_id)
        exc, tb = fut.exception(), fut.traceback()
        tb_text = "".join(traceback.format_exception(type(exc), exc, tb)) if tb is not None else repr(exc)
        reason = f"exception after a retry: {type(exc).__name__}: {' '.join(str(exc).split())[:300]}"
        self.result.errors += 1
        self.log.add(f"{spec.run_id} {reason} [{_label(spec)}]\n" + "".join("    " + ln + "\n" for ln in tb_text.splitlines()))
        try:
            write_dataset(failed_dataset(spec.config, reason + " (traceback in failures.log)"), path)
        except Exception as err:  # e.g. the path is unusable: the log still has it
            self.log.add(f"{spec.run_id} could not record the failure in {path}: {type(err).__name__}: {err}")
        self.bar.update(failed=True, work=self.predicted[spec.run_id])


def _submit(client: Any, order: Sequence[RunSpec], out: Path, force: bool) -> dict[Any, RunSpec]:
    """Submit the runs in ``order`` (highest priority first); futures to their runs."""
    return _submit_many(client, [(spec, out) for spec in order], force)


def _submit_many(client: Any, order: Sequence[tuple[RunSpec, Path]], force: bool,
                 low_memory: bool = False) -> dict[Any, RunSpec]:
    """Submit the runs in ``order`` (highest priority first), each into its study directory;
    futures to their runs (in the order submitted)."""
    token = uuid.uuid4().hex[:8]
    futures = {}
    seen: set[str] = set()
    for rank, (spec, out) in enumerate(order):
        key = f"run-{spec.run_id}-{token}"
        if key in seen:  # the same run in two studies of one sweep: two tasks, two files
            key = f"{key}-{rank}"
        seen.add(key)
        fut = client.submit(execute_run, spec.config.to_json(), spec.run_id, str(run_path(out, spec.run_id)), force,
                            low_memory, key=key, retries=1, pure=False, priority=len(order) - rank)
        futures[fut] = spec
    return futures


def run_sweep(study: Study, out: Path, client: Any, *, force: bool = False, retry_failed: bool = False,
              planned: Plan | None = None, progress: str | None = None, stream: TextIO | None = None,
              echo: Callable[[str], None] | None = None, cost: CostModel | None = None) -> SweepResult:
    """Run the study's runs that have no result on ``client``'s cluster: missing, incomplete, or
    raised (:func:`plan`); with ``retry_failed`` the blow-ups too, with ``force`` all.

    Removes the temporaries a killed writer left (:func:`remove_temporaries`); writes
    ``DIR/study.yaml``, ``DIR/VERSION``, the run files and ``DIR/failures.log``.
    Ctrl-C (KeyboardInterrupt) cancels the queued runs and is re-raised after a summary line.
    """
    return run_sweeps([SweepJob(study, out, planned, cost)], client, force=force, retry_failed=retry_failed,
                      progress=progress, stream=stream, echo=echo)[0]


@dataclass
class SweepJob:
    """One study of :func:`run_sweeps`: the study, its directory, its plan and cost model
    (``None``: made by :func:`run_sweeps`)."""

    study: Study
    out: Path
    planned: Plan | None = None
    cost: CostModel | None = None


def run_sweeps(jobs: Sequence[SweepJob], client: Any, *, force: bool = False, retry_failed: bool = False,
               progress: str | None = None, stream: TextIO | None = None,
               echo: Callable[[str], None] | None = None, low_memory: bool = False) -> list[SweepResult]:
    """:func:`run_sweep` for several studies at once on one cluster: the runs of every study
    are submitted together, longest first by each study's cost model (so no study waits for
    another's last long run, and the workers start and warm up once); one
    :class:`SweepResult` per study, in the order of ``jobs``. Each study's ``elapsed_s`` runs
    from the submission to its own last result. ``low_memory``: every run in the low-memory
    mode of its solver, where it has one (:func:`execute_run`)."""
    from distributed import as_completed

    started = time.time()
    echo = echo or (lambda s: print(s, flush=True))
    jobs = [SweepJob(j.study, Path(j.out).resolve(), j.planned, j.cost) for j in jobs]  # workers may have another cwd
    results: list[SweepResult] = []
    collectors: list[_Collector] = []
    order: list[tuple[RunSpec, int]] = []
    predicted: dict[str, float] = {}
    plans = []
    for i, job in enumerate(jobs):
        p = job.planned if job.planned is not None else plan(job.study, job.out, force, retry_failed)
        plans.append(p)
        results.append(SweepResult(total=len(p.runs), skipped=p.kept,
                                   kept_blow_ups=sum(s not in p.rerun for s in p.blow_ups)))
        remove_temporaries(job.out, started)
        prepare_directory(job.study, job.out)
        cost = job.cost or CostModel()
        for spec in p.todo:
            predicted[f"{i}:{spec.run_id}"] = cost.predict(spec.config)
            order.append((spec, i))
    # longest first: the short runs fill the gaps at the end (the makespan of the cost model)
    order.sort(key=lambda si: predicted[f"{si[1]}:{si[0].run_id}"], reverse=True)
    desc = "sweep " + "+".join(j.study.name for j in jobs)
    bar = Progress(sum(r.total for r in results), sum(r.skipped for r in results), desc, progress, stream,
                   work=sum(predicted.values()))
    stamp = _dt.datetime.now().isoformat(timespec="seconds")
    for i, job in enumerate(jobs):
        log = FailureLog(job.out / "failures.log", f"{stamp} sweep {job.study.name} ({version_line()})")
        own = {spec.run_id: predicted[f"{i}:{spec.run_id}"] for spec in plans[i].todo}
        collectors.append(_Collector(results[i], job.out, log, bar, own))
    t0 = time.monotonic()
    futures = _submit_many(client, [(spec, jobs[i].out) for spec, i in order], force, low_memory)
    study_of = {fut: order[k][1] for k, fut in enumerate(futures)}
    left = [len(p.todo) for p in plans]
    try:
        for fut in as_completed(list(futures)):
            spec = futures.pop(fut)
            i = study_of[fut]
            if fut.status == "finished":
                collectors[i].finished(fut, spec)
            elif fut.status == "error":
                collectors[i].error(fut, spec)
            # cancelled futures (another client cancelled them) are simply missing: rerun
            left[i] -= 1
            if not left[i]:
                results[i].elapsed_s = time.monotonic() - t0
    except KeyboardInterrupt:
        bar.close()
        try:
            client.cancel(list(futures))
        except Exception:  # pragma: no cover - the cluster may already be gone
            pass
        for i, job in enumerate(jobs):
            results[i].interrupted = True
            if left[i]:
                results[i].elapsed_s = time.monotonic() - t0
            # count on disk: a run may have finished after its result was last looked at
            done = plans[i].kept + sum(run_status(run_path(job.out, s.run_id)) == "ok" for s in plans[i].todo)
            which = f"the study {job.study.name}" if len(jobs) > 1 else "the study"
            echo(f"interrupted: {done}/{results[i].total} runs of {which} are done and kept; "
                 f"run the same command again to complete the study")
        raise
    bar.close()
    for i, r in enumerate(results):
        if not plans[i].todo:
            r.elapsed_s = 0.0
    return results
