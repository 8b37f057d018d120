"""Sweeps on real Dask clusters with the real solver (slow tier: `pytest -m slow`).

Each study is tiny (test1 at short end times) so that the whole module stays well under three
minutes on two cores; the behaviour under test is the sweep's, not the physics.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr

from pipeline import __version__
from pipeline.config import RunConfig
from pipeline.io import run_status
from pipeline.cluster import warmed, warmup_count
from pipeline.study import load_study, loads_study
from pipeline.sweep import run_sweep

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "studies" / "smoke.yaml"

# 8 runs of about a second each (test1 equal-spacing at refine 2: 1120 particles, 8000 steps
# of dt 5e-5), long enough to be caught in flight by a signal
SLOW_STUDY = """
name: inflight
case: test1
t_end: 0.4
fixed: {layout: equal-spacing, refine: 2}
axes:
  scheme: [m, n, v, traditional]
  alpha_p: [0.0, 0.3]
"""


def sweep(*args: str, env: dict, timeout: float = 150) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline", "sweep", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=timeout, cwd=ROOT)


def start_sweep(*args: str, env: dict, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "pipeline", "sweep", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT, **kw)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def results(out: Path) -> dict[str, str | None]:
    return {p.stem: run_status(p) for p in sorted((out / "runs").glob("*.nc"))}


def mtimes(out: Path) -> dict[str, int]:
    return {p.stem: p.stat().st_mtime_ns for p in (out / "runs").glob("*.nc")}


def wait_until(predicate, timeout: float, what: str, step: float = 0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(step)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


@pytest.fixture(scope="module")
def cluster():
    """One local cluster for the tests that need a client of their own (as `--scheduler`)."""
    from distributed import Client

    from pipeline.cluster import local_cluster

    c = local_cluster(2)
    client = Client(c)
    try:
        yield c, client
    finally:
        client.close()
        c.close()


# --------------------------------------------------------------------------------------------


def test_small_sweep_then_rerun_skips_everything(tmp_path, cli_env):
    out = tmp_path / "smoke"
    first = sweep(SMOKE, "--out", out, env=cli_env)
    assert first.returncode == 0, first.stderr
    assert "dashboard:" in first.stdout and "127.0.0.1" in first.stdout
    study = load_study(SMOKE)
    expected = {s.run_id: s for s in study.runs()}
    assert results(out) == {rid: "ok" for rid in expected}
    for rid, spec in expected.items():
        with xr.open_dataset(out / "runs" / f"{rid}.nc") as ds:
            # the file is this run: its id, its options, and its config re-creates the same run
            assert ds.attrs["run_id"] == rid
            assert ds.attrs["scheme"] == spec.config.numerics.scheme
            assert float(ds.attrs["alpha_p"]) == spec.config.numerics.alpha_p
            assert RunConfig.from_json(ds.attrs["config"]).run_id == rid
            assert float(ds["time"][-1]) == pytest.approx(0.02)
    assert (out / "study.yaml").read_text() == SMOKE.read_text()
    assert __version__ in (out / "VERSION").read_text()
    before = mtimes(out)

    again = sweep(SMOKE, "--out", out, env=cli_env)
    assert again.returncode == 0, again.stderr
    assert "4 runs: 4 ok" in again.stdout and "0 to run" in again.stdout
    assert mtimes(out) == before  # nothing redone

    forced = sweep(SMOKE, "--out", out, "--force", "--workers", "1", env=cli_env)
    assert forced.returncode == 0, forced.stderr
    assert "4 to run (--force: all)" in forced.stdout
    after = mtimes(out)
    assert set(after) == set(before) and all(after[k] > before[k] for k in before)


def test_worker_killed_mid_sweep_loses_only_the_run_in_flight(tmp_path, cluster, cli_env):
    c, client = cluster
    study_file = tmp_path / "inflight.yaml"
    study_file.write_text(SLOW_STUDY)
    out = tmp_path / "inflight"
    proc = start_sweep(study_file, "--scheduler", c.scheduler_address, "--out", out, env=cli_env)
    try:
        def in_flight():
            done = results(out) if (out / "runs").is_dir() else {}
            busy = {w: keys for w, keys in client.processing().items() if keys}
            return (done, busy) if done and busy else None

        done_before, busy = wait_until(in_flight, 60, "a finished run and a run in flight")
        finished = {rid: t for rid, t in mtimes(out).items()}
        pids = client.run(os.getpid)
        victim = sorted(busy)[0]
        lost = [str(k).split("-")[1] for k in busy[victim]]
        os.kill(pids[victim], signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert all(s == "ok" for s in done_before.values())
    # the lost run was rescheduled by Dask: the sweep completes on its own
    assert proc.returncode == 0, stderr
    study = loads_study(SLOW_STUDY, str(study_file))
    assert results(out) == {s.run_id: "ok" for s in study.runs()}
    assert set(lost) <= set(results(out))
    now = mtimes(out)
    assert all(now[rid] == t for rid, t in finished.items())  # finished runs were not redone
    # no temporary file was taken for a result: every .nc is complete
    again = sweep(study_file, "--scheduler", c.scheduler_address, "--out", out, env=cli_env)
    assert again.returncode == 0 and "0 to run" in again.stdout, again.stdout + again.stderr
    assert mtimes(out) == now
    # a restarted worker imports the pipeline and warms its kernels from the Numba cache: seconds
    # on a quiet machine, minutes on one loaded 15-fold; the wait bounds a hang, not a speed
    wait_until(lambda: len(client.scheduler_info()["workers"]) == 2, 300, "the nanny to restart the worker")


@pytest.mark.parametrize("how", ["ctrl-c", "sigkill-driver"])
def test_interrupted_sweep_resumes_without_redoing_finished_runs(tmp_path, cluster, cli_env, how):
    c, client = cluster
    study_file = tmp_path / "inflight.yaml"
    study_file.write_text(SLOW_STUDY)
    out = tmp_path / "inflight"
    if how == "ctrl-c":
        # as a terminal does: SIGINT to the whole process group (driver, its local cluster)
        # with SIGINT's default action, as a shell gives its foreground job, whatever the test
        # process inherited: a test suite started in the background (`make test &`) has SIGINT
        # ignored, its children too, and this sweep would then ignore Ctrl-C (seen in a CI run)
        proc = start_sweep(study_file, "--out", out, env=cli_env, start_new_session=True,
                           preexec_fn=_default_sigint)
    else:
        # the driver dies without any clean-up; the cluster lives on
        proc = start_sweep(study_file, "--scheduler", c.scheduler_address, "--out", out, env=cli_env)
    try:
        wait_until(lambda: (out / "runs").is_dir() and len(results(out)) >= 1, 90, "a first finished run")
        if how == "ctrl-c":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.kill()
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if how == "ctrl-c":
        assert proc.returncode == 130, stderr
        assert "interrupted" in stdout and "run the same command again" in stdout
        assert "Traceback" not in stderr, stderr
    else:
        # the scheduler forgets the dead client's tasks, but a run already executing on a
        # worker finishes and lands as a complete file: wait for the workers' threads to idle
        def idle():
            return not any(client.run(lambda dask_worker: len(dask_worker.state.executing)).values())

        wait_until(idle, 60, "the workers to finish what they were running")
    kept = results(out)
    assert kept and all(s == "ok" for s in kept.values())  # only complete results
    study = loads_study(SLOW_STUDY, str(study_file))
    before = mtimes(out)
    rerun = sweep(study_file, "--out", out, env=cli_env)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{len(kept)} ok" in rerun.stdout and f"{len(study.runs()) - len(kept)} to run" in rerun.stdout
    assert results(out) == {s.run_id: "ok" for s in study.runs()}
    after = mtimes(out)
    assert all(after[rid] == t for rid, t in before.items())


def test_sweep_on_a_separately_started_dask_cluster(tmp_path, cli_env):
    dask = Path(sys.executable).with_name("dask")
    sched_file = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                       "--no-dashboard", "--scheduler-file", str(sched_file)],
                                      env=cli_env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        wait_until(sched_file.is_file, 60, "the scheduler file")
        address = wait_until(lambda: json.loads(sched_file.read_text() or "{}").get("address"), 30, "the address")
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen([str(dask), "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--host", "127.0.0.1", "--no-dashboard"],
                                      env=cli_env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
            out = tmp_path / "smoke"
            res = sweep(SMOKE, "--scheduler", address, "--out", out, env=cli_env)
            assert res.returncode == 0, res.stderr
            assert address in res.stdout
            assert results(out) == {s.run_id: "ok" for s in load_study(SMOKE).runs()}
            # Numba was warmed up once in each worker process, not once per task
            assert sorted(client.run(warmup_count).values()) == [1, 1]
            # ...and without the strength path: no run of the smoke study has strength
            assert [tuple(map(tuple, v)) for v in client.run(warmed).values()] == [((1, False),)] * 2
            assert all(w.startswith("tcp://127.0.0.1:") for w in client.scheduler_info()["workers"])
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_unreachable_scheduler_is_a_one_line_error(tmp_path, cli_env):
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    res = sweep(SMOKE, "--scheduler", f"tcp://127.0.0.1:{port}", "--out", tmp_path / "o", env=cli_env, timeout=60)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "--scheduler" in res.stderr and "Traceback" not in res.stderr


def test_bad_study_from_the_shell_exits_2_with_one_line(tmp_path, cli_env):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ncase: test1\naxes: {scheme: [m, sph]}\n")
    res = sweep(bad, "--out", tmp_path / "o", env=cli_env, timeout=60)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and str(bad) in res.stderr and "axes.scheme[1]" in res.stderr
    assert not (tmp_path / "o").exists()


def test_exception_in_a_task_is_retried_once_then_recorded(tmp_path, cluster):
    c, client = cluster
    study = loads_study(SMOKE.read_text(), str(SMOKE))
    victim = study.runs()[1].run_id
    # a directory where the victim's file goes: the atomic rename fails inside the task
    (tmp_path / "runs" / f"{victim}.nc").mkdir(parents=True)
    res = run_sweep(study, tmp_path, client, progress="none", echo=lambda s: None)
    assert (res.ok, res.errors, res.failed) == (3, 1, 0)
    log = (tmp_path / "failures.log").read_text()
    assert victim in log and "IsADirectoryError" in log and "Traceback" in log
    # the scheduler started the task twice: the first attempt and one retry
    starts = [t for t in c.scheduler.transition_log
              if str(t[0]).startswith(f"run-{victim}-") and t[2] == "processing"]
    assert len(starts) == 2, starts
    # the other runs carried on and are complete
    others = {s.run_id for s in study.runs()} - {victim}
    assert all(run_status(tmp_path / "runs" / f"{r}.nc") == "ok" for r in others)


def test_blow_up_is_a_result_not_a_crash(tmp_path, cluster):
    c, client = cluster
    # without viscosity and mass flux test1's impact shock crosses particles within ~30 steps
    study = loads_study("""
name: blowup
case: test1
t_end: 0.02
fixed: {layout: equal-spacing, alpha_p: 0.0}
axes: {alpha_v: [0.0, 1.0]}
""", "blowup.yaml")
    res = run_sweep(study, tmp_path, client, progress="none", echo=lambda s: None)
    assert (res.ok, res.failed, res.errors) == (1, 1, 0)
    by_alpha = {s.config.numerics.alpha_v: s.run_id for s in study.runs()}
    bad = tmp_path / "runs" / f"{by_alpha[0.0]}.nc"
    assert run_status(bad) == "failed"
    with xr.open_dataset(bad) as ds:
        reason = ds.attrs["failure"]
    assert reason and reason in (tmp_path / "failures.log").read_text()
    assert run_status(tmp_path / "runs" / f"{by_alpha[1.0]}.nc") == "ok"


def test_local_cluster_listens_on_localhost_only_with_one_thread_per_worker(cluster):
    import psutil

    c, client = cluster
    client.wait_for_workers(2, timeout=300)  # a worker an earlier test killed may still be restarting
    info = client.scheduler_info()
    assert c.scheduler_address.startswith("tcp://127.0.0.1:")
    assert len(info["workers"]) == 2
    assert all(w.startswith("tcp://127.0.0.1:") and v["nthreads"] == 1 for w, v in info["workers"].items())
    assert "127.0.0.1" in client.dashboard_link
    # every listening socket of this process (scheduler, dashboard) and of its workers and
    # nannies is bound to the loopback interface
    me = psutil.Process()
    listening = []
    for proc in [me] + me.children(recursive=True):
        try:
            conns = proc.net_connections(kind="inet")
        except psutil.Error:
            continue
        listening += [conn.laddr.ip for conn in conns if conn.status == psutil.CONN_LISTEN]
    assert listening and set(listening) == {"127.0.0.1"}, listening
    # the warm-up ran once per worker process, however many tasks the workers have run
    assert set(client.run(warmup_count).values()) == {1}


def test_resume_keeps_blow_ups_and_reruns_exactly_the_raised_and_the_truncated(tmp_path, cluster):
    """Issue 12: a blow-up is a result (kept), a raised run and a truncated file run again, a
    killed writer's temporary is removed; --retry-failed then runs the blow-up too."""
    from pipeline.sweep import TEMPORARY_AGE_S, failed_dataset, plan, run_state
    from pipeline.io import write_dataset

    c, client = cluster
    # alpha_v 0 without mass flux: test1's impact shock crosses particles within ~30 steps
    study = loads_study("""
name: resume
case: test1
t_end: 0.02
fixed: {layout: equal-spacing, alpha_p: 0.0}
axes: {alpha_v: [0.0, 0.5, 1.0, 2.0]}
""", "resume.yaml")
    by_alpha = {s.config.numerics.alpha_v: s for s in study.runs()}
    path = {a: tmp_path / "runs" / f"{s.run_id}.nc" for a, s in by_alpha.items()}
    first = run_sweep(study, tmp_path, client, progress="none", echo=lambda s: None)
    assert (first.ok, first.failed, first.errors) == (3, 1, 0)
    assert run_state(path[0.0]) == "blow-up"
    with xr.open_dataset(path[0.0]) as ds:
        assert ds.attrs["failure_kind"] == "blow-up"
    # run 0.5 raised (its record as the sweep writes it), run 1.0 was cut short
    write_dataset(failed_dataset(by_alpha[0.5].config, "exception after a retry: boom"), path[0.5])
    good = path[1.0].read_bytes()
    path[1.0].write_bytes(good[: len(good) // 3])
    leftover = tmp_path / "runs" / f".{by_alpha[1.0].run_id}.nc.a1b2c3d4.tmp"
    leftover.write_bytes(good[:100])
    old = time.time() - 2 * TEMPORARY_AGE_S
    os.utime(leftover, (old, old))
    before = mtimes(tmp_path)
    res = run_sweep(study, tmp_path, client, progress="none", echo=lambda s: None)
    assert (res.ran, res.ok, res.failed, res.errors, res.skipped, res.kept_blow_ups) == (2, 2, 0, 0, 2, 1)
    after = mtimes(tmp_path)
    rewritten = {a for a in by_alpha if after[by_alpha[a].run_id] != before[by_alpha[a].run_id]}
    assert rewritten == {0.5, 1.0}
    assert [run_state(path[a]) for a in (0.0, 0.5, 1.0, 2.0)] == ["blow-up", "ok", "ok", "ok"]
    assert not leftover.exists()
    assert "1 blow-up (1 kept)" in plan(study, tmp_path).counts()
    # --retry-failed runs the blow-up again (and it blows up again: it is deterministic)
    again = run_sweep(study, tmp_path, client, retry_failed=True, progress="none", echo=lambda s: None)
    assert (again.ran, again.failed, again.kept_blow_ups) == (1, 1, 0)
    final = mtimes(tmp_path)
    assert {a for a in by_alpha if final[by_alpha[a].run_id] != after[by_alpha[a].run_id]} == {0.0}
    assert run_state(path[0.0]) == "blow-up"


def test_two_studies_on_one_cluster_each_in_its_directory_scored_as_they_finish(tmp_path, cluster):
    """run_sweeps: two studies' runs submitted together (the same run in both: two tasks, two
    files), one result per study; every run file's scores cached by its worker, so the
    aggregation scores nothing and gives the records it would have computed itself."""
    from pipeline import aggregate as agg
    from pipeline.sweep import SweepJob, run_sweeps

    c, client = cluster
    a = loads_study("""
name: first
case: test1
t_end: 0.01
fixed: {layout: equal-spacing}
axes: {scheme: [m, n]}
""", "first.yaml")
    b = loads_study("""
name: second
case: test1
t_end: 0.01
fixed: {layout: equal-spacing, scheme: n}
axes: {alpha_p: [0.3, 0.0]}
""", "second.yaml")
    shared = {s.run_id for s in a.runs()} & {s.run_id for s in b.runs()}
    assert len(shared) == 1  # the n-scheme at the default alpha_p 0.3 is in both
    res = run_sweeps([SweepJob(a, tmp_path / "a"), SweepJob(b, tmp_path / "b")], client,
                     progress="none", echo=lambda s: None)
    assert [(r.total, r.ok, r.failed, r.errors) for r in res] == [(2, 2, 0, 0), (2, 2, 0, 0)]
    for study, out in ((a, tmp_path / "a"), (b, tmp_path / "b")):
        assert results(out) == {s.run_id: "ok" for s in study.runs()}
        assert sorted(p.stem for p in (out / "metrics").glob("*.json")) == sorted(s.run_id for s in study.runs())
        cached = agg.collect(out)
        assert (cached.n_cached, cached.n_scored) == (2, 0)
        for rec, path in zip(cached.records, sorted((out / "runs").glob("*.nc"))):
            fresh = agg.score_run(path)
            assert agg._to_json(rec) == agg._to_json(fresh)


def test_warmup_compiles_the_strength_path_only_for_the_dimensions_that_need_it(monkeypatch):
    """:func:`pipeline.cluster.warmup` asks each solver for its strength path only when the
    sweep has runs with strength in that dimension (on a cold cache that path is about a
    third of a solver's compilation), and a later sweep that needs it adds only that."""
    from pipeline import cluster, registry
    calls = []
    monkeypatch.setattr(cluster, "_WARMED", set())
    monkeypatch.setattr(cluster, "_WARMUPS", 0)
    monkeypatch.setattr(registry, "load", lambda ref: (lambda: ()) if ref.endswith(":warmup_parts")
                        else lambda strength: calls.append((ref, strength)))
    one, two = registry.solver_for(1).warmup, registry.solver_for(2).warmup
    cluster.warmup((2,))
    assert calls == [(two, False)]
    cluster.warmup((2,))  # the same need again: nothing
    assert calls == [(two, False)]
    cluster.warmup((2,), strength=(2,))  # a later sweep with strength in 2D
    assert calls == [(two, False), (two, True)]
    cluster.warmup((2,), strength=(2,))
    cluster.warmup((2,))  # (2, True) includes the hydrodynamics
    assert calls == [(two, False), (two, True)]
    cluster.warmup((1, 2), strength=(1,))
    assert calls == [(two, False), (two, True), (one, True)]
    assert cluster.warmed() == [(1, True), (2, False), (2, True)]
    assert cluster.warmup_count() == 3


def test_a_cold_warm_up_holds_the_lock_of_the_numba_cache_against_other_processes(tmp_path, monkeypatch):
    """A new cluster's workers warm up one at a time on a cold cache
    (:func:`pipeline.cluster.cache_lock`, an exclusive flock in the Numba cache directory):
    Numba's cache is not safe for two processes compiling into it at once. While one process's
    warm-up runs, another cannot take the lock; after it, it can; and once a warm-up of the
    same files has completed, the next ones do not take it."""
    from pipeline import cluster, numba_cache, registry
    lock = tmp_path / cluster.LOCK_NAME
    probe = ("import fcntl, sys\nf = open(sys.argv[1], 'a')\n"
             "try:\n    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)\nexcept BlockingIOError:\n    sys.exit(3)\n")

    def other_process_can_lock() -> bool:
        code = subprocess.run([sys.executable, "-c", probe, str(lock)], timeout=60).returncode
        assert code in (0, 3), code
        return code == 0

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(cluster, "_WARMED", set())
    seen = []
    monkeypatch.setattr(registry, "load", lambda ref: (lambda: ()) if ref.endswith(":warmup_parts")
                        else lambda strength: seen.append(other_process_can_lock()))
    cluster.warmup((1,))
    assert seen == [False]  # locked while the solver's warm-up ran
    assert other_process_can_lock()  # and released after it
    # the warm-up left its mark: a later one of the same files (a worker of a large cluster on
    # a warm cache) only loads, without the lock, side by side with the others
    assert cluster.warm_marker((1, False)).read_text() == numba_cache.sources_stamp()
    monkeypatch.setattr(cluster, "_WARMED", set())
    cluster.warmup((1,))
    assert seen == [False, True]
    # a mark of other files (a checkout that rewrote them: Numba recompiles) counts for nothing
    cluster.warm_marker((1, False)).write_text("0123456789abcdef")
    monkeypatch.setattr(cluster, "_WARMED", set())
    cluster.warmup((1,))
    assert seen == [False, True, False]
