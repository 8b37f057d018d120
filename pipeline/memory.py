"""The memory guard: a run too large for the machine is refused before anything is allocated.

:func:`check` compares a run's peak memory, as its solver estimates it from the particle count
(:func:`pipeline.registry.memory_bytes`: measured bytes per particle times the count), with a
limit: ``--max-memory`` when given (a bigger machine, or a smaller share of this one), else the
memory available now (``MemAvailable`` of ``/proc/meminfo``, or ``psutil`` elsewhere). Beyond it
the run is a one-line :class:`~pipeline.config.ConfigError` naming the particle count, the
estimate and the limit (exit status 2 from the command line; nothing written).
"""

from __future__ import annotations

import re
from pathlib import Path

from .config import ConfigError

_UNITS = {"": 1, "b": 1, "k": 2 ** 10, "kb": 10 ** 3, "kib": 2 ** 10, "m": 2 ** 20, "mb": 10 ** 6,
          "mib": 2 ** 20, "g": 2 ** 30, "gb": 10 ** 9, "gib": 2 ** 30, "t": 2 ** 40, "tb": 10 ** 12,
          "tib": 2 ** 40}
_SIZE = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*$")


def parse_size(text: str, flag: str = "--max-memory") -> float:
    """Bytes of ``"64GiB"``, ``"500MB"``, ``"2e9"`` (a bare number is bytes; K, M, G, T are
    binary, KB, MB, GB, TB decimal); a one-line :class:`ConfigError` otherwise."""
    m = _SIZE.match(str(text))
    unit = m.group(2).lower() if m else ""
    if not m or unit not in _UNITS or float(m.group(1)) <= 0:
        raise ConfigError(f"{flag}: got {text!r}; allowed: a size > 0 such as 64GiB, 500MB or 2e9 (bytes)")
    return float(m.group(1)) * _UNITS[unit]


def available_bytes() -> float:
    """The memory available to a new process now (``MemAvailable``), in bytes."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except OSError:
        pass
    import psutil  # installed with distributed

    return float(psutil.virtual_memory().available)


def format_bytes(n: float) -> str:
    for unit, size in (("TiB", 2 ** 40), ("GiB", 2 ** 30), ("MiB", 2 ** 20)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 2 ** 10:.3g} KiB"


def limit_bytes(max_memory: str | None) -> tuple[float, str]:
    """``(limit, where it comes from)``: ``--max-memory`` when given, else the available memory."""
    if max_memory is not None:
        return parse_size(max_memory), "--max-memory"
    return available_bytes(), "available memory"


def check(config, max_memory: str | None = None, what: str = "run", low_memory: bool = False) -> float:
    """Refuse ``config`` (:class:`ConfigError`) when its estimated peak memory exceeds the limit
    (:func:`limit_bytes`); its estimate in bytes otherwise (run with ``low_memory``:
    :func:`pipeline.registry.memory_bytes`)."""
    from . import registry

    need = registry.memory_bytes(config, low_memory)
    limit, source = limit_bytes(max_memory)
    if need > limit:
        n = registry.particle_count(config)
        low = not low_memory and registry.memory_bytes(config, True) < need  # a solver with the mode
        raise ConfigError(f"{what} of case {config.case.name!r} too large: {n:,} particles need about "
                          f"{format_bytes(need)}, {source} is {format_bytes(limit)}; allowed: a smaller run "
                          f"(spacing, refine){', --low-memory' if low else ''}, or --max-memory SIZE "
                          f"on a machine with more memory")
    return need
