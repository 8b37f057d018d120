"""The built-in 2D cases as data (docs/equations.md, 2D cases), in the study-file format.

- ``test1-2d``, ``test2-2d``, ``test3-2d``: the 1D cases of :mod:`pipeline.cases` extruded in
  ``y``: each 1D region becomes a rectangle over the whole ``y``-period ``[0, width]``
  (``width`` 0.05: 20 rows at the paper's 1D spacing), periodic in ``y``, free in ``x``, the
  same materials, states, end times, blip interface and ``x``-window (test2's ``[0, 1]``, which
  keeps the padded ends' rarefactions out of the scores as in 1D). ``test1-2d`` takes
  ``mach_ratio`` as test1 does.
- ``ep-piston-2d``: the elastic-plastic piston of :mod:`pipeline.oned.strength_cases` extruded in
  ``y`` over 8 rows (``width`` 0.08 at its spacing 0.01), plane strain with every deviatoric
  component carried (docs/equations.md, strength in two dimensions); scored against the 1D
  exact solution of its cross-section like the other extruded cases.
- ``noh-2d``: ideal gas 5/3, ``rho 1``, ``P 1e-6``, ``v = -rhat`` on the disc ``r <= 1``,
  spacing 0.01 (about 31,400 particles), free outside, ``t_end 0.6``; scored on ``r <= 0.35``.
- ``impact-2d``: test3's structure in 2D: an aluminium projectile ``[0, 0.6) x [-0.6, 0.6]`` at
  ``vx = 0.5328`` into a plate ``[0.6, 1.4) x [-1.2, 1.2]`` of aluminium ``[0.6, 0.8)``, the
  light layer ``[0.8, 1.2)`` and aluminium ``[1.2, 1.4)``, free everywhere, spacing 1/200,
  ``t_end 0.3``; scored on the axis band ``|y| <= 0.05`` up to the release time.

- ``sedov-2d``: the cylindrical Sedov-Taylor blast: ideal gas 1.4, ``rho 1``, ``P 1e-6`` in the
  periodic box ``[-1, 1]^2``, the energy ``E = 0.311357`` (Kamm and Timmes': ``R(1) = 0.75``)
  added as internal energy to the central square ``|x|, |y| < 0.02`` (2 spacings each side:
  16 particles; a square of lattice cells, so the deposited energy is exactly ``E`` for every
  layout and refinement), spacing 0.01 (40,000 particles), ``t_end 1``; scored on
  ``r <= 1.1 R(t)``.
- ``gresho-2d``: the Gresho-Chan vortex (:mod:`pipeline.twod.vortex`) in the periodic box
  ``[-0.5, 0.5]^2``, ideal gas 5/3, ``rho 1``, central pressure 5, spacing 0.01, ``t_end 1``
  (0.8 turns of the vortex's fastest ring, ``v_phi = 1`` at ``r = 0.2``); scored on ``r <= 0.5``.
- ``square-2d``: Saitoh and Makino's square: ideal gas 5/3, density 4 in ``|x|, |y| < 1/4``
  and 1 around in the periodic box ``[-0.5, 0.5]^2``, pressure 2.5 everywhere, at rest,
  spacing 1/64, ``t_end 2`` (4 sound crossings of the square); its exact solution is the
  initial state (advected with the regions' common velocity when they move).
- ``rings-2d``: the colliding rubber rings of Gray, Monaghan and Swift (2001, CMAME 190:6641;
  PySPH's ``examples/solid_mech/rings.py``), SI units: rubber ``E = 1e7``, ``nu = 0.3975``
  (``G = E/(2(1 + nu))``, ``K = E/(3(1 - 2 nu))``), ``rho0 = 1``, ``P = K (rho/rho0 - 1)``
  (barotropic, ``Ma = 1/c0``, ``c0 = sqrt(K/rho0)``), strength ``elastic``; two annuli
  ``0.03 <= r <= 0.04`` centred at ``x = -/+0.041`` (gap 0.002), each at ``0.059 c0``
  towards the other, free everywhere, spacing 0.0015 (1,960 particles; the paper's 0.0005 has
  17,600), ``t_end 3.5e-4`` (the rebound over and the rings apart, measured; PySPH's 5e-5 ends
  while they still close); scored by the ``rings`` window: each ring's bounce and the
  fragments (docs/equations.md, the colliding rings). Gray et al. have no mass flux: run it
  with ``alpha_p 0`` (the default 0.3 spoils the bounce, measured).
- ``plate-2d``: Gray, Monaghan and Swift's (2001) oscillating elastic plate (PySPH's
  ``solid_mech/oscillating_plate.py``), SI units under the ``dimensionless`` label: a plate
  ``[0, L) x [-H/2, H/2)`` with ``L = 0.2``, ``H = 0.02``, clamped by the held region
  ``[-L/4, 0)`` of the same material at rest, spacing 0.002 (10 rows, 1,250 particles),
  ``rho0 1000``, ``E = 2e6``, ``nu = 0.3975`` (``G = E/(2(1 + nu))``, ``K = E/(3(1 - 2 nu))``),
  the barotropic EOS ``P = K (rho/rho0 - 1)`` (``Ma = 1/c0``, ``c0 = sqrt(K/rho0) = 57.03``),
  strength ``elastic``, free everywhere; the plate starts in its first mode,
  ``vy = V_f c0 f(x)`` (:func:`pipeline.twod.plate.mode_shape`, tip ``V_f c0``) with
  ``V_f = 0.002`` (tip amplitude ``V_f c0 / omega = 0.0046``, a quarter of ``H``, surface
  strain 0.4%: the linear regime thin-plate theory describes, where the SPH period no longer
  depends on the amplitude), ``t_end 0.51`` (two periods of ``T = 0.2541``); scored on the
  tip's period against thin-plate theory (:mod:`pipeline.twod.plate`).
- ``plate-2d-large``: the same plate at ``V_f = 0.01`` (tip amplitude 0.023, about ``H``,
  surface strain 2%; PySPH's 0.05 bends the plate by half its length): the SPH plate softens
  with the amplitude (docs/equations.md, the oscillating plate).
  :func:`plate` takes ``v_f``, the spacing and the end time; another ``V_f`` is a study case
  (``cases:``) with that ``vy``. Its runs need the cfl time step (the default fixed ``dt0``
  is 10 times the stable step).

Particle masses (``equal-mass``), which the paper does not give in 2D: the first region of each
extruded case keeps its 1D equal-mass spacing ``m_1D / rho_1``, on a square lattice, so
``m_2D = rho_1 (m_1D / rho_1)^2`` (test1: 4e-6, test2: 1e-6, test3 and the impact:
``2.785 / 400^2``); the other regions' spacings follow as ``sqrt(m / rho)``. Noh's mass
``rho Delta^2`` makes its two lattice layouts the same.
"""

from __future__ import annotations

import copy
import math
from typing import Any

from ..oned import paper_cases as cases_1d
from ..oned import strength_cases

#: the y-period of the extruded cases (docs/equations.md: 20 rows at the paper's 1D spacing 1/400)
WIDTH = 0.05

_RECT_STATE = ("material", "rho", "P", "e")
#: the rings' end time (s) and the linking length of their fragment count, in initial spacings
T_END_RINGS = 3.5e-4
RINGS_LINK = 1.5


def extrude(name_1d: str, width: float = WIDTH, builtin: dict | None = None) -> dict[str, Any]:
    """The 1D built-in ``name_1d`` (of ``builtin``, default the paper's cases) extruded in ``y``
    over the period ``[0, width]``."""
    src = copy.deepcopy((cases_1d.BUILTIN if builtin is None else builtin)[name_1d])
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


#: Kamm and Timmes' cylindrical blast energy: R(1) = 0.75 for gamma 1.4, rho0 1 (alpha 0.98407)
SEDOV_ENERGY = 0.311357


def sedov(spacing: float = 0.01, half: float = 1.0, t_end: float = 1.0, energy: float = SEDOV_ENERGY,
          gamma: float = 1.4, hot_cells: int = 2) -> dict[str, Any]:
    """The cylindrical Sedov-Taylor blast (module docstring); ``hot_cells`` spacings each side
    of the centre hold the energy."""
    a = hot_cells * spacing
    e_amb = 1e-6 / ((gamma - 1.0) * 1.0)
    return {
        "dimension": 2,
        "description": f"Sedov-Taylor blast, cylindrical: ideal gas {gamma:g} at rest, energy {energy:g} "
                       f"in the central square |x|, |y| < {a:g}",
        "materials": {"gas": {"eos": "ideal", "gamma": gamma}},
        "regions": [
            {"shape": "rect", "x0": -half, "x1": half, "y0": -half, "y1": half, "material": "gas", "rho": 1.0, "e": e_amb},
            {"shape": "rect", "x0": -a, "x1": a, "y0": -a, "y1": a, "material": "gas", "rho": 1.0,
             "e": e_amb + energy / (1.0 * (2.0 * a) ** 2)},
        ],
        "t_end": t_end,
        "spacing": spacing,
        "mass": 1.0 * spacing ** 2,
        "boundaries": {"left": "periodic", "right": "periodic", "bottom": "periodic", "top": "periodic"},
        "window": {"kind": "sedov", "r_factor": 1.1},
    }


def gresho(spacing: float = 0.01, t_end: float = 1.0) -> dict[str, Any]:
    """The Gresho-Chan vortex in the periodic unit box about the origin (module docstring)."""
    return {
        "dimension": 2,
        "description": "Gresho-Chan vortex: a steady rotation held by its pressure gradient, ideal gas 5/3, periodic box",
        "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [{"shape": "rect", "x0": -0.5, "x1": 0.5, "y0": -0.5, "y1": 0.5, "material": "gas",
                     "rho": 1.0, "P": 5.0, "profile": "gresho"}],
        "t_end": t_end,
        "spacing": spacing,
        "mass": 1.0 * spacing ** 2,
        "boundaries": {"left": "periodic", "right": "periodic", "bottom": "periodic", "top": "periodic"},
        "window": {"kind": "gresho", "r_max": 0.5},
    }


def square(spacing: float = 1.0 / 64.0, t_end: float = 2.0, vx: float = 0.0, vy: float = 0.0) -> dict[str, Any]:
    """Saitoh and Makino's square: density 4 in ``|x|, |y| < 1/4``, 1 around, ``P = 2.5``."""
    def rect(h, rho):
        return {"shape": "rect", "x0": -h, "x1": h, "y0": -h, "y1": h, "material": "gas", "rho": rho,
                "P": 2.5, "vx": vx, "vy": vy}

    return {
        "dimension": 2,
        "description": "Saitoh-Makino square: density 4 in |x|, |y| < 1/4, 1 around, pressure 2.5 everywhere, "
                       "ideal gas 5/3, periodic box",
        "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [rect(0.5, 1.0), rect(0.25, 4.0)],
        "t_end": t_end,
        "spacing": spacing,
        "mass": 1.0 * spacing ** 2,
        "boundaries": {"left": "periodic", "right": "periodic", "bottom": "periodic", "top": "periodic"},
        "window": {"kind": "square", "band": 0.05},
    }


#: Gray, Monaghan and Swift's rubber (2001, section 6.2): Young's modulus, Poisson's ratio, rho0 (SI)
RUBBER_E, RUBBER_NU, RUBBER_RHO0 = 1.0e7, 0.3975, 1.0


def rubber() -> dict[str, Any]:
    """The rings' rubber: ``P = K (rho/rho0 - 1)`` (barotropic, ``Ma = 1/c0``,
    ``c0 = sqrt(K/rho0)``) with ``K = E/(3(1 - 2 nu))`` and the elastic shear modulus
    ``G = E/(2(1 + nu))``."""
    K = RUBBER_E / (3.0 * (1.0 - 2.0 * RUBBER_NU))
    G = RUBBER_E / (2.0 * (1.0 + RUBBER_NU))
    c0 = math.sqrt(K / RUBBER_RHO0)
    return {"eos": "barotropic", "rho0": RUBBER_RHO0, "Ma": 1.0 / c0, "strength": {"model": "elastic", "G": G}}


def rings(spacing: float = 0.0015, t_end: float = T_END_RINGS, r_in: float = 0.03, r_out: float = 0.04,
          gap: float = 0.002, speed: float = 0.059) -> dict[str, Any]:
    """Gray, Monaghan and Swift's colliding rubber rings (module docstring): two annuli
    ``r_in <= r <= r_out`` whose centres are ``2 r_out + gap`` apart on the ``x`` axis, each
    moving towards the other at ``speed c0``."""
    mat = rubber()
    v = speed / mat["Ma"]
    half = r_out + 0.5 * gap

    def ring(cx, vx):
        return {"shape": "annulus", "cx": cx, "cy": 0.0, "r_in": r_in, "r": r_out, "material": "rubber",
                "rho": RUBBER_RHO0, "vx": vx, "vy": 0.0}

    return {
        "dimension": 2,
        "description": f"Colliding rubber rings (Gray, Monaghan and Swift 2001): annuli {r_in:g} to {r_out:g}, "
                       f"gap {gap:g}, each at {speed:g} c0 towards the other; elastic, SI units",
        "materials": {"rubber": mat},
        "regions": [ring(-half, v), ring(half, -v)],
        "t_end": t_end,
        "spacing": spacing,
        "mass": RUBBER_RHO0 * spacing ** 2,
        "boundaries": {"left": "free", "right": "free", "bottom": "free", "top": "free"},
        "window": {"kind": "rings", "link": RINGS_LINK},
    }


def plate(v_f: float = 0.002, spacing: float = 0.002, t_end: float = 0.51, length: float = 0.2,
          thickness: float = 0.02, E: float = 2.0e6, nu: float = 0.3975, rho0: float = 1000.0) -> dict[str, Any]:
    """Gray, Monaghan and Swift's oscillating plate (module docstring): tip velocity ``v_f c0``."""
    from .plate import moduli

    K, G = moduli(E, nu)
    c0 = math.sqrt(K / rho0)
    half = 0.5 * thickness

    def rect(x0, x1, **kw):
        return {"shape": "rect", "x0": x0, "x1": x1, "y0": -half, "y1": half, "material": "plate",
                "rho": rho0, **kw}

    return {
        "dimension": 2,
        "description": f"Oscillating elastic plate (Gray, Monaghan & Swift 2001): L {length:g}, H {thickness:g}, "
                       f"clamped on [-L/4, 0), E {E:g}, nu {nu:g}, first mode at tip speed {v_f:g} c0; SI units",
        "materials": {"plate": {"eos": "barotropic", "rho0": rho0, "Ma": 1.0 / c0,
                                "strength": {"model": "elastic", "G": G}}},
        "regions": [rect(-0.25 * length, 0.0, held=True), rect(0.0, length, vy=v_f * c0, profile="plate")],
        "t_end": t_end,
        "spacing": spacing,
        "mass": rho0 * spacing ** 2,
        "boundaries": {"left": "free", "right": "free", "bottom": "free", "top": "free"},
        "window": {"kind": "plate"},
    }


BUILTIN: dict[str, dict[str, Any]] = {
    "test1-2d": extrude("test1"),
    "test2-2d": extrude("test2"),
    "test3-2d": extrude("test3"),
    "noh-2d": _noh(),
    "impact-2d": _impact(),
    "sedov-2d": sedov(),
    "gresho-2d": gresho(),
    "square-2d": square(),
    "ep-piston-2d": extrude("ep-piston", 0.08, strength_cases.BUILTIN),
    "rings-2d": rings(),
    "plate-2d": plate(),
    "plate-2d-large": plate(v_f=0.01),
}
# test3's unit system: the 1D dict has no units key yet, so the extruded test3 sets it here
BUILTIN["test3-2d"].setdefault("units", "cm-g-us")


def names() -> tuple[str, ...]:
    return tuple(BUILTIN)
