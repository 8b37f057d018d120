"""The paper's test cases as data (the catalogue of every built-in case: :mod:`pipeline.cases`).

The cases, layouts and particle counts are described in docs/equations.md.

Each case is a plain dictionary in the same form a study file uses for a user-defined case
(``cases:`` mapping in YAML), so built-in and user cases go through one loader
(:meth:`pipeline.config.Case.from_dict`). Nothing here is a code path per case.

Units (each case's ``units`` key, pipeline.variables): test1 and test2 are dimensionless
(lengths in the problem's unit, velocities in units of the impact speed for test1); test3 is in
cm, g, microseconds and Mbar (``units: cm-g-us``).

Layout choices the paper does not state (docs/equations.md, departures from the printed paper):

- test3 ``equal-mass``: the paper gives no mass. We use ``m = 2.785 / 400`` (aluminium spacing
  1/400, the low-density layer 1/100), the same ratio to the equal-spacing resolution as test1.
- test1 ``mach_ratio``: the middle layer's ``Ma`` (docs/equations.md, equations of state:
  ``c = 1/Ma``, so ``Ma = 2`` is *half* the sound speed, despite the paper's prose "twice
  higher sound speed").
"""

from __future__ import annotations

from typing import Any

_AL = {"eos": "polynomial", "rho0": 2.785, "K1": 0.791, "K2": 1.325, "K3": 0.8058, "B0": 2.03, "B1": 2.03}


def _shock_tube(rho_right: float, description: str) -> dict[str, Any]:
    """test2 and its Price (2008) variant: left (rho 1, P 1), right (rho_right, P 0.1) at x = 0.5,
    padded with the same states to [-0.5, 1.5] and measured on [0, 1] (docs/equations.md)."""
    return {
        "description": description,
        "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [
            {"x0": -0.5, "x1": 0.5, "material": "gas", "rho": 1.0, "P": 1.0},
            {"x0": 0.5, "x1": 1.5, "material": "gas", "rho": rho_right, "P": 0.1},
        ],
        "t_end": 0.2,
        "spacing": 1.0 / 400.0,
        "mass": 0.001,
        "window": [0.0, 1.0],
        "blip_interface": 0.5,
    }


BUILTIN: dict[str, dict[str, Any]] = {
    "test1": {
        "description": "Isothermal impact into a three-layer structure (paper §3.1, Figs. 1-3)",
        "materials": {
            "outer": {"eos": "barotropic", "rho0": 1.0, "Ma": 1.0},
            "middle": {"eos": "barotropic", "rho0": 0.25, "Ma": 2.0},
        },
        "regions": [
            {"x0": 0.0, "x1": 0.6, "material": "outer", "rho": 1.0, "v": 1.0},
            {"x0": 0.6, "x1": 0.8, "material": "outer", "rho": 1.0},
            {"x0": 0.8, "x1": 1.2, "material": "middle", "rho": 0.25},
            {"x0": 1.2, "x1": 1.4, "material": "outer", "rho": 1.0},
        ],
        "t_end": 0.4,
        "t_end_by_mach": [[0.5, 0.3]],
        "spacing": 1.0 / 400.0,
        "mass": 0.002,
        "window": None,
        "blip_interface": 0.8,
        "mach_material": "middle",
    },
    "test2": _shock_tube(0.1, "Shock tube, ideal gas gamma 5/3, density ratio 10 (paper §3.2, Fig. 4)"),
    "test2-price": _shock_tube(0.125, "Shock tube of Price (2008): as test2 with right density 0.125"),
    "test3": {
        "description": "Isentropic impact, polynomial EOS, aluminium and a light layer (paper §3.3, Figs. 5-6); cm, g, us, Mbar",
        "units": "cm-g-us",
        "materials": {
            "aluminium": dict(_AL),
            "light": {"eos": "polynomial", "rho0": 0.696, "K1": 2.0, "K2": 3.0, "K3": 1.6, "B0": 4.0, "B1": 4.0},
        },
        "regions": [
            {"x0": 0.0, "x1": 0.6, "material": "aluminium", "rho": 2.785, "v": 0.5328, "P": 0.0},
            {"x0": 0.6, "x1": 0.8, "material": "aluminium", "rho": 2.785, "P": 0.0},
            {"x0": 0.8, "x1": 1.2, "material": "light", "rho": 0.696, "P": 0.0},
            {"x0": 1.2, "x1": 1.4, "material": "aluminium", "rho": 2.785, "P": 0.0},
        ],
        "t_end": 0.3,
        "spacing": 1.0 / 200.0,
        "mass": 2.785 / 400.0,
        "window": None,
        "blip_interface": 0.8,
    },
}
