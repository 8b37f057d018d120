"""The 2D particle state handed from the layouts to the solver: arrays plus the box.

This is the contract between :mod:`pipeline.twod.layouts` (which builds it from a case) and the
2D time loop (which advances it); tests may build one directly from a lattice.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

#: what a side of the box can be (docs/equations.md, boundaries)
BOUNDARY_KINDS = ("free", "periodic", "wall")
SIDES = ("left", "right", "bottom", "top")


@dataclass(frozen=True)
class Box:
    """The domain ``[xmin, xmax] x [ymin, ymax]`` and the boundary of each side.

    ``periodic`` comes in pairs (left with right, bottom with top) with the period
    ``xmax - xmin`` (``ymax - ymin``). A ``wall`` side reflects at its coordinate. Along a
    ``free`` side the bound is only informative (particles may cross it).
    """

    xmin: float
    xmax: float
    ymin: float
    ymax: float
    left: str = "free"
    right: str = "free"
    bottom: str = "free"
    top: str = "free"

    def __post_init__(self) -> None:
        for side in SIDES:
            kind = getattr(self, side)
            if kind not in BOUNDARY_KINDS:
                raise ValueError(f"boundaries.{side}: got {kind!r}; allowed: {', '.join(BOUNDARY_KINDS)}")
        for a, b in (("left", "right"), ("bottom", "top")):
            if (getattr(self, a) == "periodic") != (getattr(self, b) == "periodic"):
                raise ValueError(f"boundaries: {a} and {b} must both be periodic or neither")
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise ValueError(f"box: need xmax > xmin and ymax > ymin, got {self}")

    @property
    def periodic_x(self) -> bool:
        return self.left == "periodic"

    @property
    def periodic_y(self) -> bool:
        return self.bottom == "periodic"

    def boundaries(self) -> dict[str, str]:
        return {s: getattr(self, s) for s in SIDES}


@dataclass
class Particles2D:
    """Particle arrays (float64 unless said; contiguous) and the material table.

    ``material[i]`` (int64) indexes the rows of ``mat_kind`` (int64) / ``mat_par`` (float64
    ``[M, width]``, as :func:`pipeline.config.material_table` packs it) and ``material_names``.
    ``h`` is the smoothing length ``eta (m / rho)^(1/2)`` of the initial state.
    ``str_model`` (int64 ``[M]``) / ``str_par`` (``[M, width]``) are the strength table
    (:func:`pipeline.config.strength_table`; default: no material has strength) and ``sxx,
    sxy, syy, eps_p`` the deviatoric stress and equivalent plastic strain (default zero).
    ``n_held``: the first ``n_held`` particles are held (they keep their velocity:
    docs/equations.md, held particles); 0 for none.
    """

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    rho: np.ndarray
    e: np.ndarray
    h: np.ndarray
    m: np.ndarray
    material: np.ndarray
    mat_kind: np.ndarray
    mat_par: np.ndarray
    box: Box
    material_names: tuple[str, ...] = field(default_factory=tuple)
    str_model: np.ndarray | None = None
    str_par: np.ndarray | None = None
    sxx: np.ndarray | None = None
    sxy: np.ndarray | None = None
    syy: np.ndarray | None = None
    eps_p: np.ndarray | None = None
    n_held: int = 0

    FLOATS = ("x", "y", "vx", "vy", "rho", "e", "h", "m")
    STRESS = ("sxx", "sxy", "syy", "eps_p")

    def __post_init__(self) -> None:
        for name in self.FLOATS:
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        self.material = np.ascontiguousarray(self.material, dtype=np.int64)
        self.mat_kind = np.ascontiguousarray(self.mat_kind, dtype=np.int64)
        self.mat_par = np.ascontiguousarray(np.atleast_2d(self.mat_par), dtype=np.float64)
        n = self.x.shape[0]
        for name in self.FLOATS[1:] + ("material",):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"Particles2D.{name}: shape {getattr(self, name).shape}, expected ({n},)")
        if n < 2:
            raise ValueError(f"Particles2D: need at least 2 particles, got {n}")
        if self.material.min() < 0 or self.material.max() >= self.mat_kind.shape[0]:
            raise ValueError("Particles2D.material: index outside the material table")
        if isinstance(self.n_held, bool) or not 0 <= int(self.n_held) <= n:
            raise ValueError(f"Particles2D.n_held: got {self.n_held!r}; allowed: an integer from 0 to {n}")
        self.n_held = int(self.n_held)
        if not self.material_names:
            self.material_names = tuple(f"material{k}" for k in range(self.mat_kind.shape[0]))
        else:
            self.material_names = tuple(self.material_names)
        self._strength_arrays(n)

    def _strength_arrays(self, n: int) -> None:
        m = self.mat_kind.shape[0]
        if self.str_model is None:
            self.str_model = np.zeros(m, dtype=np.int64)
            self.str_par = np.zeros((m, 1))
        self.str_model = np.ascontiguousarray(self.str_model, dtype=np.int64)
        self.str_par = np.ascontiguousarray(np.atleast_2d(self.str_par), dtype=np.float64)
        if self.str_model.shape != (m,) or self.str_par.shape[0] != m:
            raise ValueError("Particles2D: the strength table needs one row per material")
        for name in self.STRESS:
            a = getattr(self, name)
            a = np.zeros(n) if a is None else np.ascontiguousarray(a, dtype=np.float64)
            if a.shape != (n,):
                raise ValueError(f"Particles2D.{name}: shape {a.shape}, expected ({n},)")
            setattr(self, name, a)

    @property
    def has_strength(self) -> bool:
        """Whether any material has strength (the strength passes then run)."""
        return bool(np.any(self.str_model != 0))

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    def copy(self) -> "Particles2D":
        arrays = {k: getattr(self, k).copy() for k in self.FLOATS + self.STRESS
                  + ("material", "mat_kind", "mat_par", "str_model", "str_par")}
        return replace(self, **arrays)
