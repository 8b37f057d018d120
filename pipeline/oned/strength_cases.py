"""Built-in 1D cases with elastic-plastic strength (docs/exact.md, elastic-plastic; scored by
:mod:`pipeline.exact.elastic_plastic`). ``pipeline.cases`` merges :data:`BUILTIN` into its
built-ins.

- ``ep-piston``: the elastic-plastic piston of LANL's ExactPack (``ep_piston``; Lieberman et
  al. 2019 parameters: rho0 2.79, C0 0.533 cm/us, S 1.34, Gamma0 2, G 0.286 Mbar, Y 0.0026
  Mbar, piston speed 0.01 cm/us) as the symmetric impact of two 3 cm plates at +-0.01 cm/us
  (each plate sees a piston at 0.01 cm/us in its own rest frame). The project's Mie-Gruneisen
  keeps ``Gamma rho`` constant where ExactPack keeps ``Gamma`` constant: the states differ from
  ExactPack's by ~1e-5 relative (tests/test_exact_elastic_plastic.py checks the solver on
  ExactPack's own EOS). ``t_end`` 4 us, before the precursor reaches a free end (4.67 us), when
  the yield-state plateau between the two waves is 0.4 cm wide.
- ``flyer-cu``: a 0.5 cm copper flyer at 0.05 cm/us (500 m/s) onto a 1 cm copper target
  (Mie-Gruneisen copper of Steinberg 1996 with his von Mises strength): the symmetric impact
  in the frame of the contact, until the precursor reaches the flyer's free end (1.11 us).
- ``layered-plate``: test3's structure with strength: a 0.6 cm copper flyer at 0.05 cm/us onto
  a copper plate with an aluminium 6061 layer (Cu 0.2 cm, Al 0.4 cm, Cu 0.2 cm; Steinberg's
  Mie-Gruneisen and von Mises for both). The waves cross the Cu -> Al interface at x = 0.8
  (the blip's place) at about 0.45 us; at ``t_end`` 1.0 us the transmitted wave is inside the
  aluminium and the reflected one back in the copper. Two materials of density ratio 3.3, so
  ``equal-mass`` (copper spacing 1/400, aluminium 1/132) and ``equal-spacing`` differ. No exact
  solution follows waves through a second material with strength: scored against its
  reference run (``pipeline reference layered-plate``, v-scheme, equal spacing, refine 4).
"""

from __future__ import annotations

from typing import Any

_EP_MATERIAL = {"eos": "mie-gruneisen", "rho0": 2.79, "C0": 0.533, "S": 1.34, "Gamma0": 2.0,
                "strength": {"model": "von-mises", "G": 0.286, "Y0": 0.0026}}

BUILTIN: dict[str, dict[str, Any]] = {
    "ep-piston": {
        "description": "Elastic-plastic piston (ExactPack ep_piston parameters) as two plates closing at "
                       "0.02 cm/us: elastic precursor to the Hugoniot elastic limit, then the plastic shock; "
                       "cm, g, us, Mbar",
        "units": "cm-g-us",
        "materials": {"solid": _EP_MATERIAL},
        "regions": [{"x0": -3.0, "x1": 0.0, "material": "solid", "rho": 2.79, "v": 0.01, "P": 0.0},
                    {"x0": 0.0, "x1": 3.0, "material": "solid", "rho": 2.79, "v": -0.01, "P": 0.0}],
        "t_end": 4.0,
        "spacing": 1.0 / 100.0,
        "mass": 2.79 / 100.0,
        "window": None,
        "blip_interface": 0.0,
    },
    "flyer-cu": {
        "description": "Copper flyer (0.5 cm) at 0.05 cm/us onto a copper target (1 cm), Mie-Gruneisen and "
                       "von Mises strength of Steinberg (1996); cm, g, us, Mbar",
        "units": "cm-g-us",
        "materials": {"copper": {"preset": "cu-mg", "strength": "cu"}},
        "regions": [{"x0": 0.0, "x1": 0.5, "material": "copper", "rho": 8.93, "v": 0.05, "P": 0.0},
                    {"x0": 0.5, "x1": 1.5, "material": "copper", "rho": 8.93, "P": 0.0}],
        "t_end": 1.0,
        "spacing": 1.0 / 200.0,
        "mass": 8.93 / 200.0,
        "window": None,
        "blip_interface": 0.5,
    },
    "layered-plate": {
        "description": "Copper flyer (0.6 cm) at 0.05 cm/us onto a copper plate with an aluminium 6061 layer "
                       "(test3's structure with strength; Steinberg 1996 MG and von Mises); scored against "
                       "its reference run; cm, g, us, Mbar",
        "units": "cm-g-us",
        "materials": {"copper": {"preset": "cu-mg", "strength": "cu"},
                      "aluminium": {"preset": "al-6061-mg", "strength": "al-6061"}},
        "regions": [{"x0": 0.0, "x1": 0.6, "material": "copper", "rho": 8.93, "v": 0.05, "P": 0.0},
                    {"x0": 0.6, "x1": 0.8, "material": "copper", "rho": 8.93, "P": 0.0},
                    {"x0": 0.8, "x1": 1.2, "material": "aluminium", "rho": 2.703, "P": 0.0},
                    {"x0": 1.2, "x1": 1.4, "material": "copper", "rho": 8.93, "P": 0.0}],
        "t_end": 1.0,
        "spacing": 1.0 / 200.0,
        "mass": 8.93 / 400.0,
        "window": None,
        "blip_interface": 0.8,
        "reference": {"scheme": "v", "layout": "equal-spacing", "refine": 4, "timestep": "cfl"},
    },
}
