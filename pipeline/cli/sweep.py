"""``pipeline sweep STUDY [STUDY ...] [--workers N] [--scheduler ADDRESS] [--out DIR] [--retry-failed] [--force] [--dry-run] [--max-memory SIZE] [--low-memory]``.

Expands a study file into runs (validating every run first: a bad study exits 2 with one line
and writes nothing), keeps the runs whose file in ``DIR/runs/`` is a result (status ok, or a
physical blow-up; ``--retry-failed`` reruns the blow-ups, ``--force`` everything), and runs the
others (missing, incomplete, or raised) on a Dask cluster: by default a local one of N worker processes (one thread
each, 127.0.0.1 only, Numba compiled once per worker), or the running cluster at ``--scheduler``.

Several study files are swept by one cluster (started and warmed up once): their runs are
submitted together, longest first, each into its own default directory ``results/<study name>``
(``--out`` names one directory, so it takes one study); each study gets its own result line
(``make sweep2d`` sweeps its three studies so).

Before anything runs, the largest run's estimated memory is compared with the memory available
(or ``--max-memory``): a study whose largest run would not fit exits 2 with one line
(:mod:`pipeline.memory`); ``--low-memory`` runs every 2D run in the solver's low-memory mode
(the same result with less memory, docs/solver.md; 1D runs ignore it) and counts its memory
so. ``--dry-run`` prints per case the particle-steps to go, the estimated
time (:class:`pipeline.sweep.CostModel`) and the largest run's memory.

Exit status: 0 when every run has a result (ok, or failed by a physical blow-up, which is a
result); 1 when some runs raised (after one retry; see ``DIR/failures.log``); 2 for a bad study
or option; 130 when interrupted (a rerun completes the study).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from ..cluster import connect, dashboard_line, disconnect
from ..config import WORKERS, ConfigError
from ..io import check_writable
from .. import memory, registry
from ..study import default_out, load_study
from ..sweep import CostModel, SweepJob, finished_samples, format_duration, plan, remove_temporaries, run_sweeps


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study", metavar="STUDY", nargs="+",
                        help="study file (YAML), e.g. studies/sweep.yaml; several: one cluster runs them all "
                             "(each into its own results/<study name>)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help=f"worker processes of the local cluster (one thread each; default {WORKERS})")
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="run on the existing Dask cluster at ADDRESS (e.g. tcp://127.0.0.1:8786, "
                             "or a scheduler JSON file) instead of a local one")
    parser.add_argument("--out", metavar="DIR", default=None, help="study directory (default results/<study name>)")
    parser.add_argument("--retry-failed", action="store_true",
                        help="also rerun the runs that blew up (kept as results otherwise)")
    parser.add_argument("--force", action="store_true", help="rerun every run, also those already done")
    parser.add_argument("--dry-run", action="store_true",
                        help="print the number of runs, how many are done, a time estimate and the largest "
                             "run's memory; run nothing")
    parser.add_argument("--max-memory", default=None, metavar="SIZE",
                        help="refuse the study when its largest run's estimated memory exceeds SIZE "
                             "(e.g. 64GiB; default: the memory available now)")
    parser.add_argument("--low-memory", action="store_true",
                        help="2D runs keep no kernel values in the neighbour list (about 360 bytes per "
                             "particle fewer; the same result, slower: docs/solver.md); 1D runs ignore it")


def _estimate(todo, out: Path, workers: int, model: CostModel) -> str:
    configs = [s.config for s in todo]
    span = model.makespan(configs, workers)
    return (f"estimated time: {format_duration(span)} on {workers} worker{'s' if workers != 1 else ''} "
            f"(plus cluster start-up and Numba warm-up; cost model {model.overhead_s + model.io_s:.2f} s per run + "
            f"{model.describe(configs) or 'no runs'})")


def _largest(runs, max_memory: str | None, low_memory: bool = False) -> tuple[str, object]:
    """``(line, config)``: the largest run's particles and memory against the limit (its runs
    in the low-memory mode with ``low_memory``)."""
    if not runs:
        return "", None
    big = max(runs, key=lambda s: registry.memory_bytes(s.config, low_memory)).config
    limit, source = memory.limit_bytes(max_memory)
    return (f"largest run: {registry.particle_count(big):,} particles ({big.case.name}), about "
            f"{memory.format_bytes(registry.memory_bytes(big, low_memory))} of memory "
            f"({source} {memory.format_bytes(limit)})"), big


def _plan_study(study, out: Path, args: argparse.Namespace, workers: int):
    """``(SweepJob, largest run's config or None)``: the study's plan printed (and with
    ``--dry-run`` its cost per case and estimate)."""
    p = plan(study, out, args.force, args.retry_failed)
    todo = p.todo
    flag = " (--force: all)" if args.force else (" (--retry-failed: blow-ups too)" if args.retry_failed else "")
    print(f"study {study.name} ({study.path}): {p.counts()}{flag}; results in {out}")
    beyond = [s for s in p.runs if s.config.t_end > valid_until_or_inf(s) * (1 + 1e-12)]
    if beyond:
        print(f"note: {len(beyond)} runs end after the time the solution that scores them holds "
              f"(valid_until of the case's solver); their final state is not scored against it")
    line, big = _largest(todo, args.max_memory, args.low_memory)
    model = CostModel.calibrate(finished_samples(out))
    if args.dry_run:
        for case in study.axes["case"]:
            sel = [s for s in p.runs if s.config.case.name == case]
            left = [s for s in todo if s.config.case.name == case]
            steps = sum(model.work(s.config) for s in left)
            print(f"  {case}: {len(sel)} runs, {len(left)} to run, {steps:.3g} particle-steps to go")
        print(_estimate(todo, out, workers, model))
        if line:
            print(line)
    return SweepJob(study, out, p, model), big


def main(args: argparse.Namespace) -> int:
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: got {args.workers}; allowed: an integer >= 1")
    paths = list(args.study) if isinstance(args.study, (list, tuple)) else [args.study]
    if len(paths) > 1 and args.out:
        raise ConfigError("--out: names one study directory; allowed with one STUDY only (several studies "
                          "go to their default directories, results/<study name>)")
    studies = [load_study(path) for path in paths]  # validates every run configuration; nothing written yet
    outs = [Path(args.out) if args.out else default_out(study) for study in studies]
    if len({o.resolve() for o in outs}) < len(outs):
        raise ConfigError("STUDY: two studies of one sweep have the same name (and directory); allowed: "
                          "studies of different names")
    for out in outs:
        if out.exists() and not out.is_dir():
            raise ConfigError(f"--out {out}: exists and is not a directory; allowed: a directory (created if missing)")
        check_writable(out / "runs" / "study.probe")
    workers = args.workers if args.workers is not None else WORKERS
    started = time.time()  # temporaries older than this (by TEMPORARY_AGE_S) are removed

    jobs, bigs = [], []
    for study, out in zip(studies, outs):
        job, big = _plan_study(study, out, args, workers)
        jobs.append(job)
        if big is not None:
            bigs.append(big)
    for big in bigs:  # the largest run must fit, or nothing starts (--dry-run says so too)
        memory.check(big, args.max_memory, what="the largest run", low_memory=args.low_memory)
    if args.dry_run:
        return 0

    if args.scheduler and args.workers is not None:
        print("note: --workers applies to a local cluster; the cluster at --scheduler uses its own workers",
              file=sys.stderr)
    if not any(j.planned.todo for j in jobs):
        for out in outs:
            remove_temporaries(out, started)
        print("nothing to run: every run of the study has a result (--retry-failed reruns the blow-ups, "
              "--force every run)")
        return 0

    for job in jobs:
        if not job.planned.todo:  # another study of this sweep has runs to do; this one none
            remove_temporaries(job.out, started)
            print(f"study {job.study.name}: nothing to run, every run has a result")
    jobs = [j for j in jobs if j.planned.todo]
    todo = [s.config.case for j in jobs for s in j.planned.todo]
    dims = {case.dimension for case in todo}
    strong = {case.dimension for case in todo if any(m.has_strength for m in case.materials)}
    client, cluster = connect(args.scheduler, workers, dimensions=dims, strength=strong)
    try:
        n = len(client.scheduler_info().get("workers", {}))
        where = args.scheduler or client.scheduler.address
        print(f"cluster: {where}, {n} workers; {dashboard_line(client)}", flush=True)
        results = run_sweeps(jobs, client, force=args.force, low_memory=args.low_memory)
    finally:
        disconnect(client, cluster)
    errors = False
    for job, result in zip(jobs, results):
        print(result.line(job.study.name))
        if result.failed or result.errors:
            print(f"failures: {job.out / 'failures.log'}")
        errors = errors or bool(result.errors)
    return 1 if errors else 0


def valid_until_or_inf(spec) -> float:
    """For the note on runs past the validity of what scores them only: never stops a sweep.
    Asked of the case's solver (:func:`pipeline.registry.valid_until`, any dimension): a case
    scored by its reference run (docs/exact.md, reference runs) has no such limit."""
    try:
        return registry.valid_until(spec.config.case)
    except Exception:  # nothing scores the case, or its exact solver cannot handle it: no note
        return math.inf
