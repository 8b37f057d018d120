"""Standard 1D problems beyond the paper, as built-in cases (docs/exact.md, standard problems).

Each case is plain data in the form of a study's ``cases:`` entry (``pipeline.cases`` merges
:data:`BUILTIN` into its built-ins). Sources:

- ``sod``, ``vacuum``, ``blast``, ``colliding``: E. F. Toro, *Riemann Solvers and Numerical
  Methods for Fluid Dynamics*, 3rd ed. (Springer 2009), Table 4.1, tests 1, 2, 3 and 5 (ideal
  gas, gamma 1.4, discontinuity at x = 0.5, Toro's output times); Sod (1978) for test 1;
- ``water-air``: the water-air shock tube of Saurel & Abgrall (1999, J. Comput. Phys. 150):
  stiffened water (gamma 4.4, P_inf 6e8 Pa) at 1e9 Pa and 1 g/cm^3 against air (ideal, gamma
  1.4) at 1e5 Pa and 0.05 g/cm^3, discontinuity at 0.7; here in cm, g, us, Mbar on a domain
  scaled by 1/100 (1 cm instead of 1 m, 2.4 us instead of 240 us: a Riemann problem is
  self-similar in x/t, so the solution is the same one);
- ``noh-1d``: W. F. Noh (1987, J. Comput. Phys. 72), planar, as two symmetric streams (ideal gas
  5/3, rho 1, v = +1 / -1 meeting at x = 0; a wall at x = 0 is the same problem on one half):
  exact rho 4, P 4/3, e 1/2, shock speed 1/3 in the limit of zero initial pressure (here
  P = 1e-6);
- ``wc-blast``: P. Woodward & P. Colella (1984, J. Comput. Phys. 54), interacting blast waves
  between two walls on [0, 1] (ideal gas 1.4, rho 1, P 1000 / 0.01 / 100), t_end 0.038: no
  exact solution; scored against a converged reference run (``reference``, docs/exact.md);
- ``cu-al-impact``: Mie-Gruneisen copper onto Mie-Gruneisen aluminium 6061 at 0.2 cm/us (2 km/s),
  both at rest density and P = 0 (the presets of :mod:`pipeline.materials`);
- ``al-impact-tillotson``: Tillotson aluminium onto itself at 0.5 cm/us (symmetric: u* = v/2).

The shock tubes are padded with their end states beyond the measurement window [0, 1] (as test2
is), so that the rarefactions the free ends emit stay outside the window and meet no wave of
the tube before ``t_end`` (checked in tests/test_standard_cases.py). The impacts start at
``P = 0``: their free ends emit nothing, and all their particles are scored.
"""

from __future__ import annotations

from typing import Any

_GAS = {"eos": "ideal", "gamma": 1.4}


def _tube(description: str, left: dict, right: dict, x: tuple[float, float, float], t_end: float,
          spacing: float, mass: float, materials: dict | None = None, window=(0.0, 1.0),
          units: str | None = None) -> dict[str, Any]:
    """A padded shock tube: ``left`` on ``[x[0], x[1])``, ``right`` on ``[x[1], x[2])``."""
    mats = materials or {"gas": _GAS}
    lm = left.pop("material", "gas")
    rm = right.pop("material", "gas")
    d = {
        "description": description,
        "materials": mats,
        "regions": [{"x0": x[0], "x1": x[1], "material": lm, **left},
                    {"x0": x[1], "x1": x[2], "material": rm, **right}],
        "t_end": t_end,
        "spacing": spacing,
        "mass": mass,
        "window": list(window),
        "blip_interface": x[1],
    }
    if units:
        d["units"] = units
    return d


BUILTIN: dict[str, dict[str, Any]] = {
    "sod": _tube("Sod shock tube (Toro 2009, Table 4.1, test 1): ideal gas 1.4",
                 {"rho": 1.0, "P": 1.0}, {"rho": 0.125, "P": 0.1}, (-0.5, 0.5, 1.5), 0.25,
                 1.0 / 200.0, 1.0 / 400.0),
    "vacuum": _tube("Double rarefaction towards near vacuum, the 123 problem (Toro 2009, Table 4.1, test 2)",
                    {"rho": 1.0, "v": -2.0, "P": 0.4}, {"rho": 1.0, "v": 2.0, "P": 0.4}, (-0.5, 0.5, 1.5), 0.15,
                    1.0 / 200.0, 1.0 / 200.0),
    "blast": _tube("Blast wave, pressure ratio 1e5 (Toro 2009, Table 4.1, test 3: left half of Woodward-Colella)",
                   {"rho": 1.0, "P": 1000.0}, {"rho": 1.0, "P": 0.01}, (-0.6, 0.5, 1.1), 0.012,
                   1.0 / 200.0, 1.0 / 200.0),
    "colliding": _tube("Two colliding strong shocks (Toro 2009, Table 4.1, test 5)",
                       {"rho": 5.99924, "v": 19.5975, "P": 460.894}, {"rho": 5.99242, "v": -6.19633, "P": 46.0950},
                       (-1.2, 0.5, 1.5), 0.035, 1.0 / 200.0, 5.99924 / 200.0),
    "water-air": _tube("Water-air shock tube after Saurel & Abgrall (1999): stiffened water at 1e4 bar against air "
                       "at 1 bar, scaled to 1 cm; cm, g, us, Mbar",
                       {"material": "water", "rho": 1.0, "P": 1e-2},
                       {"material": "air", "rho": 0.05, "P": 1e-6}, (-0.8, 0.7, 1.2), 2.4,
                       1.0 / 200.0, 1.0 / 800.0,
                       materials={"water": {"preset": "water"}, "air": {"preset": "air"}}, units="cm-g-us"),
    "noh-1d": {
        "description": "Planar Noh problem (Noh 1987) as two symmetric streams: ideal gas 5/3, rho 1, v = -+1 "
                       "towards x = 0; exact rho 4, P 4/3, shock speed 1/3",
        "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
        "regions": [{"x0": -1.0, "x1": 0.0, "material": "gas", "rho": 1.0, "v": 1.0, "P": 1e-6},
                    {"x0": 0.0, "x1": 1.0, "material": "gas", "rho": 1.0, "v": -1.0, "P": 1e-6}],
        "t_end": 0.6,
        "spacing": 1.0 / 200.0,
        "mass": 1.0 / 200.0,
        "window": [-0.35, 0.35],
        "blip_interface": None,
    },
    "wc-blast": {
        "description": "Woodward & Colella (1984) interacting blast waves between two walls; scored against a "
                       "converged reference run (no exact solution)",
        "materials": {"gas": dict(_GAS)},
        "regions": [{"x0": 0.0, "x1": 0.1, "material": "gas", "rho": 1.0, "P": 1000.0},
                    {"x0": 0.1, "x1": 0.9, "material": "gas", "rho": 1.0, "P": 0.01},
                    {"x0": 0.9, "x1": 1.0, "material": "gas", "rho": 1.0, "P": 100.0}],
        "t_end": 0.038,
        "spacing": 1.0 / 200.0,
        "mass": 1.0 / 200.0,
        "window": None,
        "blip_interface": None,
        "boundaries": {"left": "wall", "right": "wall"},
        "reference": {"scheme": "v", "layout": "equal-spacing", "refine": 4, "timestep": "cfl",
                      "mass_flux": "paper"},  # the reference as first built (the paper's flux)
    },
    "cu-al-impact": {
        "description": "Mie-Gruneisen copper onto Mie-Gruneisen aluminium 6061 at 0.2 cm/us (Steinberg 1996 "
                       "parameters); cm, g, us, Mbar",
        "units": "cm-g-us",
        "materials": {"copper": {"preset": "cu-mg"}, "aluminium": {"preset": "al-6061-mg"}},
        "regions": [{"x0": 0.0, "x1": 0.4, "material": "copper", "rho": 8.93, "v": 0.2, "P": 0.0},
                    {"x0": 0.4, "x1": 1.2, "material": "aluminium", "rho": 2.703, "P": 0.0}],
        "t_end": 0.5,
        "spacing": 1.0 / 200.0,
        "mass": 8.93 / 400.0,
        "window": None,
        "blip_interface": 0.4,
    },
    "al-impact-tillotson": {
        "description": "Tillotson aluminium onto itself at 0.5 cm/us (Melosh 1989 parameters; symmetric: "
                       "u* = v/2); cm, g, us, Mbar",
        "units": "cm-g-us",
        "materials": {"aluminium": {"preset": "al-tillotson"}},
        "regions": [{"x0": 0.0, "x1": 0.5, "material": "aluminium", "rho": 2.7, "v": 0.5, "P": 0.0},
                    {"x0": 0.5, "x1": 1.5, "material": "aluminium", "rho": 2.7, "P": 0.0}],
        "t_end": 0.4,
        "spacing": 1.0 / 200.0,
        "mass": 2.7 / 200.0,
        "window": None,
        "blip_interface": 0.5,
    },
}
