"""The built-in 2D cases as data (docs/equations.md, 2D cases), in the study-file format.

- ``test1-2d``, ``test2-2d``, ``test3-2d``: the 1D cases of :mod:`pipeline.cases` extruded in
  ``y``: each 1D region becomes a rectangle over the whole ``y``-period ``[0, width]``
  (``width`` 0.05: 20 rows at the paper's 1D spacing), periodic in ``y``, free in ``x``, the
  same materials, states, end times, blip interface and ``x``-window (test2's ``[0, 1]``, which
  keeps the padded ends' rarefactions out of the scores as in 1D). ``test1-2d`` takes
  ``mach_ratio`` as test1 does.
- ``noh-2d``: ideal gas 5/3, ``rho 1``, ``P 1e-6``, ``v = -rhat`` on the disc ``r <= 1``,
  spacing 0.01 (about 31,400 particles), free outside, ``t_end 0.6``; scored on ``r <= 0.35``.
- ``impact-2d``: test3's structure in 2D: an aluminium projectile ``[0, 0.6) x [-0.6, 0.6]`` at
  ``vx = 0.5328`` into a plate ``[0.6, 1.4) x [-1.2, 1.2]`` of aluminium ``[0.6, 0.8)``, the
  light layer ``[0.8, 1.2)`` and aluminium ``[1.2, 1.4)``, free everywhere, spacing 1/200,
  ``t_end 0.3``; scored on the axis band ``|y| <= 0.05`` up to the release time.

Particle masses (``equal-mass``), which the paper does not give in 2D: the first region of each
extruded case keeps its 1D equal-mass spacing ``m_1D / rho_1``, on a square lattice, so
``m_2D = rho_1 (m_1D / rho_1)^2`` (test1: 4e-6, test2: 1e-6, test3 and the impact:
``2.785 / 400^2``); the other regions' spacings follow as ``sqrt(m / rho)``. Noh's mass
``rho Delta^2`` makes its two lattice layouts the same.
"""

from __future__ import annotations

import copy
from typing import Any

from .. import paper_cases as cases_1d

#: the y-period of the extruded cases (docs/equations.md: 20 rows at the paper's 1D spacing 1/400)
WIDTH = 0.05

_RECT_STATE = ("material", "rho", "P", "e")


def extrude(name_1d: str, width: float = WIDTH) -> dict[str, Any]:
    """The 1D built-in ``name_1d`` extruded in ``y`` over the period ``[0, width]``."""
    src = copy.deepcopy(cases_1d.BUILTIN[name_1d])
    first = src["regions"][0]
    mass_2d = first["rho"] * (src["mass"] / first["rho"]) ** 2
    regions = []
    for r in src["regions"]:
        reg = {"shape": "rect", "x0": r["x0"], "x1": r["x1"], "y0": 0.0, "y1": width}
        reg.update({k: r[k] for k in _RECT_STATE if k in r})
        reg.update({"vx": r.get("v", 0.0), "vy": 0.0})
        regions.append(reg)
    window = src.get("window")
    out = {
        "dimension": 2,
        "description": f"{name_1d} extruded in y (periodic, width {width:g}): {src.get('description', '')}",
        "materials": src["materials"],
        "regions": regions,
        "t_end": src["t_end"],
        "spacing": src["spacing"],
        "mass": mass_2d,
        "width": width,
        "boundaries": {"left": "free", "right": "free", "bottom": "periodic", "top": "periodic"},
        "window": {"kind": "planar", "x": window},
        "blip_interface": src.get("blip_interface"),
    }
    for k in ("mach_material", "t_end_by_mach", "units"):
        if k in src:
            out[k] = src[k]
    return out


def _impact() -> dict[str, Any]:
    """test3's projectile, plate layers and materials in 2D (module docstring)."""
    t3 = cases_1d.BUILTIN["test3"]
    al, light = t3["materials"]["aluminium"], t3["materials"]["light"]
    rho_al, rho_light = al["rho0"], light["rho0"]

    def rect(x0, x1, half, material, rho, vx=0.0):
        return {"shape": "rect", "x0": x0, "x1": x1, "y0": -half, "y1": half, "material": material,
                "rho": rho, "vx": vx, "vy": 0.0, "P": 0.0}

    return {
        "dimension": 2,
        "description": "Aluminium projectile into a layered plate, polynomial EOS (test3 in 2D); cm, g, us, Mbar",
        "materials": {"aluminium": dict(al), "light": dict(light)},
        "regions": [
            rect(0.0, 0.6, 0.6, "aluminium", rho_al, vx=t3["regions"][0]["v"]),
            rect(0.6, 0.8, 1.2, "aluminium", rho_al),
            rect(0.8, 1.2, 1.2, "light", rho_light),
            rect(1.2, 1.4, 1.2, "aluminium", rho_al),
        ],
        "t_end": 0.3,
        "spacing": 1.0 / 200.0,
        "mass": rho_al * (t3["mass"] / rho_al) ** 2,
        "boundaries": {"left": "free", "right": "free", "bottom": "free", "top": "free"},
        "window": {"kind": "axis", "band": 0.05},
        "blip_interface": 0.8,
        "units": "cm-g-us",
    }


def _noh() -> dict[str, Any]:
    return {
        "dimension": 2,
        "description": "Noh's implosion: ideal gas 5/3 on the disc r <= 1 moving inwards at speed 1",
        "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [{"shape": "disc", "cx": 0.0, "cy": 0.0, "r": 1.0, "material": "gas", "rho": 1.0,
                     "P": 1e-6, "v_radial": -1.0}],
        "t_end": 0.6,
        "spacing": 0.01,
        "mass": 1.0 * 0.01 ** 2,
        "boundaries": {"left": "free", "right": "free", "bottom": "free", "top": "free"},
        "window": {"kind": "noh", "r_max": 0.35},
    }


BUILTIN: dict[str, dict[str, Any]] = {
    "test1-2d": extrude("test1"),
    "test2-2d": extrude("test2"),
    "test3-2d": extrude("test3"),
    "noh-2d": _noh(),
    "impact-2d": _impact(),
}
# test3's unit system: the 1D dict has no units key yet, so the extruded test3 sets it here
BUILTIN["test3-2d"].setdefault("units", "cm-g-us")


def names() -> tuple[str, ...]:
    return tuple(BUILTIN)
