"""The oscillating elastic plate of Gray, Monaghan and Swift (2001, CMAME 190:6641, section 6.1):
the clamped-free plate's first mode shape and its thin-plate period (docs/equations.md, the
oscillating plate).

A plate of length ``L`` beyond its clamp (``x`` from 0 at the clamp), thickness ``H``, density
``rho0``, Young's modulus ``E`` and Poisson ratio ``nu`` vibrating in its first mode
(``k L = 1.875``, the first root of ``cos kL cosh kL = -1``, 1.8751) has

- the mode shape ``f(x) = (M (cos kx - cosh kx) - N (sin kx - sinh kx)) / Q`` with
  ``M = sin kL + sinh kL``, ``N = cos kL + cosh kL``, ``Q = 2 (cos kL sinh kL - sin kL cosh kL)``
  (``f(0) = 0``, ``f(L) = 1``: Gray et al.'s eq. 6.2, PySPH's ``oscillating_plate.py``);
- in plane strain, ``omega^2 = E H^2 k^4 / (12 rho0 (1 - nu^2))`` (thin-plate theory: the
  plate's bending stiffness ``E H^3 / (12 (1 - nu^2))`` per unit depth over its mass per unit
  length ``rho0 H``), period ``T = 2 pi / omega``.

A region with ``profile: plate`` starts with ``vy(x) = vy f(x - x0)`` (``x0`` its clamped end,
``L = x1 - x0``), so that its tip moves at ``vy``; the tip's amplitude is then ``vy / omega``.
``E`` and ``nu`` follow from the bulk modulus ``K`` of the EOS at ``rho0`` and the shear modulus
``G``: ``E = 9 K G / (3 K + G)``, ``nu = (3 K - 2 G) / (2 (3 K + G))``.
"""

from __future__ import annotations

import math

import numpy as np

#: ``k L`` of the first mode of a clamped-free beam (the value Gray et al. use)
KL = 1.875


def mode_shape(x, length: float, kl: float = KL) -> np.ndarray:
    """``f(x)`` of the module docstring (``x`` from the clamp; ``f(length) = 1`` to 1e-4)."""
    k = kl / length
    kx = k * np.asarray(x, dtype=np.float64)
    M = math.sin(kl) + math.sinh(kl)
    N = math.cos(kl) + math.cosh(kl)
    Q = 2.0 * (math.cos(kl) * math.sinh(kl) - math.sin(kl) * math.cosh(kl))
    return (M * (np.cos(kx) - np.cosh(kx)) - N * (np.sin(kx) - np.sinh(kx))) / Q


def elastic_constants(K: float, G: float) -> tuple[float, float]:
    """``(E, nu)`` from the bulk and shear moduli."""
    return 9.0 * K * G / (3.0 * K + G), (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G))


def moduli(E: float, nu: float) -> tuple[float, float]:
    """``(K, G)`` from Young's modulus and the Poisson ratio."""
    return E / (3.0 * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))


def omega(length: float, thickness: float, rho0: float, E: float, nu: float, kl: float = KL) -> float:
    """The first mode's angular frequency in plane strain (module docstring)."""
    k = kl / length
    return math.sqrt(E * thickness ** 2 * k ** 4 / (12.0 * rho0 * (1.0 - nu * nu)))


def period(length: float, thickness: float, rho0: float, E: float, nu: float, kl: float = KL) -> float:
    """``T = 2 pi / omega``."""
    return 2.0 * math.pi / omega(length, thickness, rho0, E, nu, kl)


def crossings(t: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Times where ``d(t)`` changes sign, linearly interpolated between samples; ``t[0]`` first
    when ``d[0] == 0`` (the plate starts undeflected). A sample exactly 0 after the first
    counts once."""
    t = np.asarray(t, dtype=float)
    d = np.asarray(d, dtype=float)
    out = [float(t[0])] if d.size and d[0] == 0.0 else []
    for k in range(1, d.size):
        a, b = d[k - 1], d[k]
        if a == 0.0:
            continue
        if b == 0.0:
            out.append(float(t[k]))
        elif (a < 0.0) != (b < 0.0):
            out.append(float(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b)))
    return np.array(out)


def measured_period(t: np.ndarray, d: np.ndarray) -> float:
    """The period of ``d(t)`` from its zero crossings: twice their mean spacing,
    ``2 (t_last - t_first) / (n - 1)``; NaN with fewer than two."""
    z = crossings(t, d)
    if z.size < 2:
        return math.nan
    return float(2.0 * (z[-1] - z[0]) / (z.size - 1))


def tip_series(ds, tip: tuple[float, float]) -> tuple[int, np.ndarray, np.ndarray]:
    """``(particle, t, d)`` of a Run dataset: the particle nearest ``tip`` at the first snapshot
    and its ``y`` displacement ``d = y(t) - y(0)`` at every snapshot."""
    x0 = np.asarray(ds["x"].isel(time=0), dtype=float)
    y0 = np.asarray(ds["y"].isel(time=0), dtype=float)
    k = int(np.argmin((x0 - tip[0]) ** 2 + (y0 - tip[1]) ** 2))
    y = np.asarray(ds["y"].isel(particle=k), dtype=float)
    return k, np.asarray(ds["time"], dtype=float), y - y[0]
