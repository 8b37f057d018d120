"""A cold warm-up in parts (:func:`pipeline.cluster._compile_parts`, ``Solver.warmup_parts``):
the processes of a new cluster compile the parts side by side, and no two of them ever compile
one cached kernel at once (the race of :func:`pipeline.cluster.cache_lock`)."""

import json
import multiprocessing
import os
import subprocess
import sys
import time

import pytest

from pipeline import cluster, registry

# the kernels a part compiles, recorded in a fresh cache after the first part (``common``): what
# it would compile side by side with the other parts on a cold cache
_RECORD = """
import json, sys
from numba.core import event
from pipeline import registry
parts = dict(registry.load(registry.solver_for(2).warmup_parts)())
parts["common"]()
seen = set()
class Listen(event.Listener):
    def on_start(self, ev):
        d = ev.data["dispatcher"]
        if type(d._cache).__name__ != "NullCache":  # a kernel with cache=True: written to disk
            seen.add(d.py_func.__module__ + "." + d.py_func.__qualname__)
    def on_end(self, ev):
        pass
event.register("numba:compile", Listen())
parts[sys.argv[1]]()
print(json.dumps(sorted(seen)))
"""


@pytest.mark.slow
def test_the_parts_of_a_cold_2d_warm_up_compile_disjoint_kernels(tmp_path):
    """After ``common``, the 2D parts ``passes`` and ``search`` each compile their own cached
    kernels, none of them both: run side by side into one cache they never write one kernel's
    entries at once. Each part runs in a cache of its own (what it compiles there is what it
    would compile next to the other on a cold shared cache), both at once (about 40 s)."""
    solver = registry.solver_for(2)
    names = [name for name, _ in registry.load(solver.warmup_parts)()]
    assert names == ["common", "passes", "search"]
    procs = {}
    for part in ("passes", "search"):
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / part))
        env.pop("PIPELINE_NUMBA_CACHE_KEYED", None)  # a fresh root, keyed by the child itself
        (tmp_path / part).mkdir()
        procs[part] = subprocess.Popen([sys.executable, "-c", _RECORD, part], env=env,
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = {}
    for part, proc in procs.items():
        out, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, err[-2000:]
        seen[part] = set(json.loads(out.strip().splitlines()[-1]))
    # each part compiles what it is for (not vacuous: an empty part would pass the disjointness)
    assert "pipeline.sph2d.rates.pass_force" in seen["passes"]
    assert "pipeline.sph2d.neighbours.list_valid" in seen["passes"]
    assert "pipeline.sph2d.neighbours.rebuild" in seen["search"]
    assert "pipeline.sph2d.search.gather_chunks" in seen["search"]
    assert seen["passes"].isdisjoint(seen["search"]), sorted(seen["passes"] & seen["search"])


# exit 0 when another process can take the cache lock at once (``sh``: shared), 3 when not
_PROBE = ("import fcntl, sys\nf = open(sys.argv[1], 'a')\n"
          "mode = fcntl.LOCK_SH if sys.argv[2] == 'sh' else fcntl.LOCK_EX\n"
          "try:\n    fcntl.flock(f, mode | fcntl.LOCK_NB)\nexcept BlockingIOError:\n    sys.exit(3)\n")


def _probe(mode):
    lock = os.path.join(os.environ["NUMBA_CACHE_DIR"], cluster.LOCK_NAME)
    return subprocess.run([sys.executable, "-c", _PROBE, lock, mode], timeout=60).returncode


def _part(log, name, fail_once=None, seconds=1.5):
    """A stand-in part: logs ``name pid start end`` after ``seconds`` (the first part and
    ``passes`` also whether another process could take the cache lock meanwhile, exclusive and
    shared: ``name:ex:sh`` with 0 for yes and 3 for no); with ``fail_once`` (a path) the first
    call anywhere raises (a process dying mid-part)."""
    def call():
        start = time.monotonic()
        if name in ("common", "passes"):
            name_ = f"{name}:{_probe('ex')}:{_probe('sh')}"
        else:
            name_ = name
        if fail_once is not None and not os.path.exists(fail_once):
            open(fail_once, "w").close()
            with open(log, "a") as f:
                f.write(f"{name}-failed {os.getpid()} {start} {time.monotonic()}\n")
            raise RuntimeError("part died")
        time.sleep(seconds)
        with open(log, "a") as f:
            f.write(f"{name_} {os.getpid()} {start} {time.monotonic()}\n")
    return call


def _child(key, parts):
    try:
        cluster._compile_parts(key, parts)
    except RuntimeError:
        os._exit(3)
    os._exit(0)


def _take_parts(tmp_path, monkeypatch, parts, key=(7, False)):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_child, args=(key, parts)) for _ in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
    rows = [line.split() for line in (tmp_path / "log").read_text().splitlines()]
    return [p.exitcode for p in procs], [(r[0], int(r[1]), float(r[2]), float(r[3])) for r in rows]


def test_two_processes_take_the_parts_of_a_cold_warm_up_side_by_side(tmp_path, monkeypatch):
    """The first part runs once, before the others; then each process takes a part of its own
    (one ``passes``, the other ``search``, at the same time); every part is marked, and a later
    warm-up of the same files runs none."""
    log = tmp_path / "log"
    parts = tuple((name, _part(log, name)) for name in ("common", "passes", "search"))
    codes, rows = _take_parts(tmp_path, monkeypatch, parts)
    assert codes == [0, 0]
    # each exactly once; every part holds the cache lock shared (a warm-up of another solver,
    # which takes it exclusively, waits; the other parts run beside it)
    assert sorted(r[0] for r in rows) == ["common:3:0", "passes:3:0", "search"]
    by = {r[0].split(":")[0]: r for r in rows}
    assert by["common"][3] <= min(by["passes"][2], by["search"][2])
    assert by["passes"][1] != by["search"][1]  # in two processes
    # side by side: each started before the other ended (the parts take 1.5 s; the second
    # process waits on the first part's lock and takes the free part within milliseconds)
    assert by["passes"][2] < by["search"][3] and by["search"][2] < by["passes"][3]
    for name in ("common", "passes", "search"):
        assert cluster._warm((7, False), name)
    log.write_text("")
    cluster._compile_parts((7, False), parts)
    assert log.read_text() == ""


def test_a_part_whose_process_dies_is_compiled_by_another(tmp_path, monkeypatch):
    """A part left unmarked by a process that died in it is taken by a process waiting for it
    (the lock is released with the process): the warm-up ends with every part compiled."""
    log = tmp_path / "log"
    flag = tmp_path / "failed-once"
    parts = (("common", _part(log, "common", seconds=0.2)),
             ("passes", _part(log, "passes", seconds=0.5)),
             ("search", _part(log, "search", fail_once=str(flag), seconds=0.5)))
    codes, rows = _take_parts(tmp_path, monkeypatch, parts)
    assert sorted(codes) == [0, 3]  # one process died in the part
    names = [r[0].split(":")[0] for r in rows]
    assert sorted(names) == ["common", "passes", "search", "search-failed"]
    by = {r[0].split(":")[0]: r for r in rows}
    assert by["search"][1] != by["search-failed"][1]  # the other process compiled it
    assert all(cluster._warm((7, False), name) for name in ("common", "passes", "search"))
