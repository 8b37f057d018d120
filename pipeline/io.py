"""Files: atomic writes and reading of the NetCDF datasets (contracts: ``docs/datasets.md``).

The variables' metadata is declared in :mod:`pipeline.variables`. Every file the pipeline
writes goes through :func:`write_dataset` (NetCDF) or :func:`write_text` (CSV, Markdown, logs):
written to a temporary file in the target directory, flushed, then renamed into place, so a
reader never sees a half-written file and an interrupted write leaves nothing under the final
name.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterable, Iterator

import xarray as xr

from .config import ConfigError
from .variables import CONVENTIONS

#: lossless zlib at level 1: the values are the same at any level; level 4 took twice the time
#: of level 1 to write a 2 MB run of the impact (0.18 s against 0.08 s) for 1.3 % smaller files
ENCODING_FLOAT = {"zlib": True, "complevel": 1}


def _umask_mode() -> int:
    """The mode a plain ``open()`` would give a new file (0o666 less the umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _umask_mode()


def check_described(ds: xr.Dataset) -> xr.Dataset:
    """Raise ``ValueError`` unless every variable has ``units`` and ``long_name`` (what
    :func:`pipeline.variables.annotate` sets); the dataset gets ``Conventions`` if it lacks it."""
    for name, var in ds.variables.items():
        if "units" not in var.attrs or "long_name" not in var.attrs:
            raise ValueError(f"variable {name!r} lacks units or long_name")
    ds.attrs.setdefault("Conventions", CONVENTIONS)
    return ds


def _encoding(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    enc: dict[str, dict[str, Any]] = {}
    for name, var in ds.variables.items():
        if var.dtype.kind in "fiu" and var.ndim > 0:
            enc[name] = dict(ENCODING_FLOAT)
    return enc


@contextmanager
def atomic_target(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it is fsynced and renamed to ``path``.

    The one place the pipeline's atomic-write rule lives: a reader never sees a half-written
    file, and an interrupted or failed write leaves nothing under the final name. The final
    file gets the mode a plain ``open()`` would (``mkstemp`` alone makes it 0600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_dataset(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to ``path`` atomically (netCDF4 engine, zlib). Returns the final path.

    ``ds`` must describe itself (:func:`check_described`)."""
    check_described(ds)
    with atomic_target(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=_encoding(ds))
    return Path(path)


def write_text(text: str, path: str | os.PathLike) -> Path:
    """Write a text file atomically."""
    with atomic_target(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def check_writable(path: str | os.PathLike, create_parents: bool = False) -> Path:
    """Raise :class:`ConfigError` with a one-line reason if ``path`` cannot be written.

    Permission bits are not enough (root passes ``os.access`` everywhere, and ``/proc`` refuses
    new files whatever the bits say): a temporary file is created and removed in the nearest
    existing ancestor directory, so nothing is left behind. With ``create_parents`` the missing
    directories are created first and the probe goes in the file's own directory (catching a
    read-only mount or a name clash below a writable ancestor before a long run, not after).
    """
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"cannot write {str(path)!r}: it is a directory")
    probe = path.parent if str(path.parent) else Path(".")
    if create_parents:
        try:
            probe.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ConfigError(f"cannot write {str(path)!r}: cannot create {str(probe)!r} ({err.strerror or err})") from None
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(f"cannot write {str(path)!r}: {str(probe)!r} is not a directory")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".write-probe.", dir=probe)
        os.close(fd)
        os.unlink(tmp)
    except OSError as err:
        raise ConfigError(f"cannot write {str(path)!r}: directory {str(probe)!r} is not writable ({err.strerror})") from None
    return path


def open_run(path: str | os.PathLike) -> xr.Dataset:
    """Open a Run dataset fully into memory (the file is closed on return)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def run_status(path: str | os.PathLike) -> str | None:
    """``'ok'``, ``'failed'``, or ``None`` when the file is missing or not a complete Run dataset."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            status = ds.attrs.get("status")
            if status not in ("ok", "failed") or "run_id" not in ds.attrs:
                return None
            return str(status)
    except Exception:  # unreadable or truncated: not a result
        return None


def iter_runs(directory: str | os.PathLike) -> Iterable[Path]:
    """The Run dataset files of a study directory (``DIR/runs/*.nc``), sorted by name."""
    return sorted(Path(directory, "runs").glob("*.nc"))
