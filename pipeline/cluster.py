"""The Dask cluster the runs and the scoring go to (``pipeline sweep``, ``pipeline aggregate``).

:func:`local_cluster` and :func:`connect` give the cluster: local clusters listen on 127.0.0.1
only and use worker processes of one thread each; every worker compiles the kernels of the
solvers a study needs once, before it accepts tasks (:class:`WarmupPlugin`, through
:mod:`pipeline.registry`), and ignores Ctrl-C, which is the driver's to handle
(:class:`IgnoreInterruptPlugin`).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import signal
import threading
from pathlib import Path
from typing import Any, Iterable

from distributed import Client, LocalCluster, WorkerPlugin

from . import registry
from .config import WORKERS, ConfigError
from .numba_cache import sources_stamp

#: what this process has compiled: ``(dimension, strength)`` per solver warm-up it ran (a
#: worker: those of its studies; ``(d, True)`` includes the kernels of ``(d, False)``)
_WARMED: set[tuple[int, bool]] = set()
_WARMUPS = 0  # how many warm-ups this process ran (tests check: once per worker and solver)


def warmup(dimensions: Iterable[int] = (1,), strength: Iterable[int] = ()) -> None:
    """Compile (or load from the Numba cache) the kernels of the solvers of ``dimensions``,
    the strength path only for the dimensions in ``strength`` (the sweep's runs with a
    material with strength: on a cold cache it is about a third of a solver's compilation),
    each once per process: a second call (a plugin registered again by a second sweep on a
    cluster whose workers already have it) does nothing, and one that adds strength compiles
    only that."""
    global _WARMUPS
    strong = set(strength)
    for dim in sorted(set(dimensions) | strong):
        key = (dim, dim in strong)
        if key in _WARMED or (dim, True) in _WARMED:
            continue
        solver = registry.solver_for(dim)
        run = registry.load(solver.warmup)
        compiled = False
        if not _warm(key) and solver.warmup_parts:
            _compile_parts(key, registry.load(solver.warmup_parts)())
        if not _warm(key):  # the first warm-up of these files here: one process at a time compiles
            with cache_lock():
                if not _warm(key):  # (another process may have finished it meanwhile)
                    run(strength=key[1])
                    _mark(key)
                    compiled = True
        if not compiled:  # the cache holds every kernel of this warm-up: loads only, side by side
            run(strength=key[1])
        _WARMED.add(key)
        _WARMUPS += 1


def _compile_parts(key: tuple[int, bool], parts) -> None:
    """Compile a cold warm-up's parts (``Solver.warmup_parts``: ``(name, call)`` pairs) into the
    cache, the processes of a new cluster side by side.

    The first part (what the others share) is compiled by one process, the others waiting for
    it. Of the others, which compile disjoint sets of cached kernels, each process first takes
    those whose lock is free (``flock`` without waiting), then waits for the rest, compiling any
    part it then finds unmarked (its process died): on two workers, one compiles ``passes`` while
    the other compiles ``search``. Each part holds a lock of its own and :func:`cache_lock` shared,
    so the parts run side by side with each other but never beside a warm-up that holds it
    (another solver's, which may compile the same shared kernels). No two processes compile one
    kernel at once (the race of :func:`cache_lock`). The parts are the hydrodynamics, marked per
    dimension whatever ``key``'s strength. Without a cache directory they are skipped (nothing
    would be kept)."""
    if warm_marker(key) is None or not parts:
        return
    dim = (key[0], False)
    (name0, first), rest = parts[0], parts[1:]
    _compile_part(dim, name0, first)
    for wait in (False, True):
        for name, call in rest:
            if not _warm(dim, name):
                _compile_part(dim, name, call, wait)


def _compile_part(dim: tuple[int, bool], name: str, call, wait: bool = True) -> None:
    """Compile the part ``name`` unless marked, holding its own lock (``wait`` false: only when
    free) and :func:`cache_lock` shared (every part, the first too: a process waiting for the
    exclusive lock would wait while another holds it shared for a later part, and the parts
    would run one after the other)."""
    with cache_lock(shared=True), cache_lock(f"{dim[0]}d-{name}", wait) as held:
        if held and not _warm(dim, name):
            call()
            _mark(dim, name)


def warm_marker(key: tuple[int, bool], part: str = "") -> Path | None:
    """The file that says a warm-up of ``key = (dimension, strength)`` (or its ``part``,
    :func:`_compile_parts`) has completed into the (keyed) Numba cache directory; it holds
    :func:`pipeline.numba_cache.sources_stamp` of the files it compiled, so that later warm-ups
    of the same files only load. ``None`` without a cache directory."""
    directory = os.environ.get("NUMBA_CACHE_DIR")
    if not directory or not os.path.isdir(directory):
        return None
    return Path(directory) / (f".warmed-{key[0]}d{'-strength' if key[1] else ''}"
                              + (f"-part-{part}" if part else ""))


def _mark(key: tuple[int, bool], part: str = "") -> None:
    """Write the mark of a completed warm-up of ``key`` (or of its ``part``), atomically."""
    marker = warm_marker(key, part)
    if marker is not None:
        tmp = marker.with_name(f"{marker.name}.{os.getpid()}.tmp")
        tmp.write_text(sources_stamp())
        os.replace(tmp, marker)


def _warm(key: tuple[int, bool], part: str = "") -> bool:
    """Whether a warm-up of ``key`` (or of its dimension with strength, which includes it), or
    its ``part``, has completed into this cache for the files as they are now."""
    stamp = None
    for k in {key, (key[0], True)}:
        marker = warm_marker(k, part)
        if marker is not None and marker.is_file():
            stamp = stamp or sources_stamp()
            if marker.read_text() == stamp:
                return True
    return False


#: the lock file of the warm-ups, in the (keyed) Numba cache directory
LOCK_NAME = ".warmup.lock"


@contextlib.contextmanager
def cache_lock(part: str = "", wait: bool = True, shared: bool = False):
    """One warm-up at a time per Numba cache directory, across processes (an exclusive
    ``flock`` on :data:`LOCK_NAME` there; nothing where ``fcntl`` or the directory is missing).

    Two processes compiling the same kernels into one cache at once (a new cluster's workers
    on a cold cache) is a race in Numba: each names a function's internal symbols from a
    process-wide counter, so entries written by two processes can disagree and a process that
    loads a mix aborts in LLVM (numba/numba#10128, #4807; here it aborted a process whose
    warm-up ran side by side with another in a different order). With the lock the first
    worker compiles and the others then load its entries: the same wall time, since the
    compilation of each worker was the same work on the other core. Only a cold warm-up takes
    it (:func:`warm_marker`): on a warm cache the workers of a large cluster load side by side
    instead of one after the other.

    ``part``: the lock of that part of a warm-up instead (:func:`_compile_parts`); with ``wait``
    false the lock is only taken when free; ``shared``: taken shared (``LOCK_SH``: beside other
    shared holders, never beside an exclusive one). Yields whether it is held (always true
    where there is no locking)."""
    directory = os.environ.get("NUMBA_CACHE_DIR")
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        fcntl = None
    if fcntl is None or not directory or not os.path.isdir(directory):
        yield True
        return
    name = LOCK_NAME if not part else f".warmup-{part}.lock"
    with open(os.path.join(directory, name), "a") as f:
        try:
            mode = fcntl.LOCK_SH if shared else fcntl.LOCK_EX
            fcntl.flock(f, mode if wait else mode | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def warmup_count() -> int:
    """Number of warm-ups run in this process (a worker's is 1 per solver it runs, 2 when a
    later sweep adds the strength path)."""
    return _WARMUPS


def warmed() -> list[tuple[int, bool]]:
    """What this process has warmed, sorted: ``(dimension, with strength)`` (tests)."""
    return sorted(_WARMED)


class WarmupPlugin(WorkerPlugin):
    """Runs :func:`warmup` for ``dimensions`` (with the strength path for those in
    ``strength``) once per worker process, before the worker accepts tasks.

    ``idempotent``: registering it again on a worker that has it (a second sweep on the same
    cluster) does nothing. The compilation runs in a thread so the worker's event loop keeps
    answering the scheduler's heartbeats meanwhile.
    """

    idempotent = True

    def __init__(self, dimensions: Iterable[int] = (1,), strength: Iterable[int] = ()) -> None:
        self.dimensions = tuple(sorted(set(dimensions)))
        self.strength = tuple(sorted(set(strength)))
        self.name = "pipeline-warmup-" + "-".join(str(d) for d in self.dimensions) + "".join(
            f"-strength{d}" for d in self.strength)

    async def setup(self, worker: Any) -> None:
        await asyncio.to_thread(warmup, self.dimensions, self.strength)


class IgnoreInterruptPlugin(WorkerPlugin):
    """Local workers ignore SIGINT: Ctrl-C in a terminal reaches the whole process group, and
    only the sweep (the driver) should handle it (cancel, report, close the cluster); a worker
    dying of it mid-task would only print a traceback."""

    name = "pipeline-ignore-sigint"
    idempotent = True

    def setup(self, worker: Any) -> None:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def local_cluster(n_workers: int = WORKERS, *, warmup: bool = True, dimensions: Iterable[int] = (1,),
                  strength: Iterable[int] = (), **kwargs: Any) -> LocalCluster:
    """A ``distributed.LocalCluster`` on 127.0.0.1 only (scheduler, workers, nannies and the
    dashboard), ``n_workers`` processes of one thread each, with :class:`WarmupPlugin` for the
    solvers of ``dimensions`` and the strength paths of ``strength`` (``warmup=False`` skips
    it, e.g. for aggregation, which runs no solver) and :class:`IgnoreInterruptPlugin` (Ctrl-C
    is the driver's to handle)."""
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise ConfigError(f"--workers: got {n_workers!r}; allowed: an integer >= 1")
    options: dict[str, Any] = dict(
        n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
        scheduler_port=0, dashboard_address="127.0.0.1:0",
        # task errors reach the client through their futures and a lost worker is a warning
        # of the nanny; what the workers log on their own at ERROR is, in practice, a busy
        # worker's heartbeat failing while the cluster shuts down (after Ctrl-C): noise
        silence_logs=logging.CRITICAL,
    )
    plugins = {IgnoreInterruptPlugin()}
    if warmup:
        plugins.add(WarmupPlugin(dimensions, strength))
    options["plugins"] = plugins
    options.update(kwargs)
    return LocalCluster(**options)


def _client_of(scheduler: str) -> Client:
    try:
        if scheduler.endswith(".json") and Path(scheduler).is_file():
            return Client(scheduler_file=scheduler, timeout="10s")
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as err:
        msg = " ".join(str(err).split()) or err.__class__.__name__
        raise ConfigError(f"--scheduler {scheduler}: cannot connect ({msg[:200]}); allowed: the address of a "
                          "running Dask scheduler, e.g. tcp://127.0.0.1:8786, or its scheduler file") from None


def connect(scheduler: str | None = None, workers: int = WORKERS, *, warmup: bool = True,
            dimensions: Iterable[int] = (1,), strength: Iterable[int] = ()):
    """``(client, cluster)``: a new :func:`local_cluster` of ``workers`` processes (cluster
    returned so the caller closes it), or a client of the running scheduler at ``scheduler``
    (an address such as ``tcp://127.0.0.1:8786``, or a scheduler JSON file; cluster ``None``).
    On an existing cluster the warm-up plugin is registered (once per worker)."""
    if scheduler:
        client = _client_of(scheduler)
        if warmup:
            client.register_plugin(WarmupPlugin(dimensions, strength))
        return client, None
    cluster = local_cluster(workers, warmup=warmup, dimensions=dimensions, strength=strength)
    try:
        client = Client(cluster)
    except BaseException:
        cluster.close()
        raise
    return client, cluster


def disconnect(client: Any, cluster: Any = None) -> None:
    """Close what :func:`connect` returned (the client, then the local cluster if any); errors
    while closing (e.g. after Ctrl-C, or a cluster already gone) are ignored."""
    try:
        client.close(timeout=10)
    except Exception:  # pragma: no cover - closing after an interrupt
        pass
    if cluster is not None:
        try:
            cluster.close(timeout=20)
        except Exception:  # pragma: no cover
            pass


def dashboard_line(client: Any) -> str:
    """One line naming the dashboard address (its pages are served with bokeh, a dependency)."""
    try:
        link = client.dashboard_link
    except Exception:  # pragma: no cover - no HTTP server
        link = None
    return f"dashboard: {link}" if link else "dashboard: none"
