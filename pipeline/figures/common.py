"""What every figure module shares: saving (PNG and PDF, atomically), labels, the drawn figure
with its caption."""

from __future__ import annotations

import multiprocessing
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from matplotlib.figure import Figure

from .. import io as pio

FORMATS = ("png", "pdf")
#: axis labels of the quantities
LABEL = {"rho": r"$\rho$", "P": r"$P$", "v": r"$v$", "e": r"$e$", "vphi": r"$v_\phi$", "sxx": r"$S_{xx}$",
         "eps_p": r"$\varepsilon_p$"}


def save(fig: Figure, stem: Path | str, formats: Sequence[str] = FORMATS) -> list[Path]:
    """Save ``fig`` as ``stem.png`` and ``stem.pdf``, each atomically. Returns the paths."""
    stem = Path(stem)
    out = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        with pio.atomic_target(path) as tmp:
            meta = {"CreationDate": None} if fmt == "pdf" else {}
            fig.savefig(tmp, format=fmt, dpi=150, metadata=meta)
        out.append(path)
    return out


#: most processes :func:`save_many` forks (each saves whole figures; a figure's PNG and PDF are
#: drawn in full, text layout included, so a study's dozen figures take about 20 s on one core)
SAVE_JOBS = 2
#: the figures :func:`save_many` hands to its forked processes (set only while it runs)
_PENDING: list[tuple[Figure, Path]] = []


def _save_pending(i: int) -> list[Path]:
    fig, stem = _PENDING[i]
    return save(fig, stem)


def save_jobs() -> int:
    """Processes :func:`save_many` uses: :data:`SAVE_JOBS`, at most the usable cores."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(SAVE_JOBS, cores))


def save_many(items: Sequence[tuple[Figure, Path | str]], jobs: int | None = None) -> list[Path]:
    """:func:`save` each ``(figure, stem)`` of ``items``; the paths in the order of ``items``.

    With ``jobs`` > 1 (default :func:`save_jobs`) and the ``fork`` start method, the figures are
    saved by that many forked processes, each drawing whole figures from the same figure objects
    as a serial save would (the files are the same); otherwise one after the other here."""
    items = [(fig, Path(stem)) for fig, stem in items]
    jobs = min(save_jobs() if jobs is None else int(jobs), len(items))
    if jobs <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return [p for fig, stem in items for p in save(fig, stem)]
    global _PENDING
    _PENDING = items
    try:
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            saved = pool.map(_save_pending, range(len(items)), chunksize=1)
    finally:
        _PENDING = []
    return [p for paths in saved for p in paths]


@dataclass
class Drawn:
    """A drawn paper figure and its caption (Markdown) with the reproduced numbers."""

    fig: Figure
    caption: str
    numbers: dict[str, float] = field(default_factory=dict)
