"""What every figure module shares: saving (PNG and PDF, atomically), labels, the drawn figure
with its caption."""

from __future__ import annotations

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


@dataclass
class Drawn:
    """A drawn paper figure and its caption (Markdown) with the reproduced numbers."""

    fig: Figure
    caption: str
    numbers: dict[str, float] = field(default_factory=dict)
