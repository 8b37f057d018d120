"""Named materials: EOS parameter sets a case can use by name (docs/equations.md, equations of
state for impacts).

A case's ``materials:`` entry may say ``{preset: al-6061-mg}`` and override single parameters,
``{preset: al-6061-mg, Gamma0: 2.0}``. :func:`resolve` turns it into the plain
``{eos: ..., <parameters>}`` form at load time (:meth:`pipeline.config.Material.from_dict`), so a
case's canonical dict, and with it every ``run_id``, holds the resolved parameters and does not
change if a preset's name is reused.

Units: test3's system, cm, g, microsecond, Mbar (1 Mbar = 1e11 Pa; velocities in cm/us =
10 km/s; specific energies in Mbar cm^3/g = 100 MJ/kg). ``rho_ref`` is a reference density
(g/cm^3): the material at rest at ambient conditions, where its ``rho0`` is not a parameter of
its EOS.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from .checks import ConfigError, check_keys

#: EOS kinds (docs/equations.md); the impact EOS were appended after the paper's three, so
#: every earlier code is unchanged
EOS_KINDS = ("barotropic", "ideal", "polynomial", "stiffened", "mie-gruneisen", "tillotson")
EOS_CODE = {name: i for i, name in enumerate(EOS_KINDS)}

#: parameters each EOS kind takes, in the order they are packed into the float64 table
EOS_PARAMS = {
    "barotropic": ("rho0", "Ma"),
    "ideal": ("gamma",),
    "polynomial": ("rho0", "K1", "K2", "K3", "B0", "B1"),
    "stiffened": ("gamma", "P_inf"),
    "mie-gruneisen": ("rho0", "C0", "S", "Gamma0"),
    "tillotson": ("rho0", "A", "B", "a", "b", "alpha", "beta", "e0", "e_iv", "e_cv"),
}
#: width of the per-material float64 parameter table passed to the Numba layer (the longest
#: parameter list: Tillotson's ten)
EOS_TABLE_WIDTH = 10


@dataclass(frozen=True)
class Preset:
    """A named material: EOS kind, parameters (in ``EOS_PARAMS[eos]`` order), a reference
    density and where the values come from."""

    eos: str
    params: tuple[tuple[str, float], ...]
    rho_ref: float
    source: str

    def as_dict(self) -> dict[str, Any]:
        return {"eos": self.eos, **dict(self.params)}


def _preset(eos: str, rho_ref: float, source: str, **params: float) -> Preset:
    return Preset(eos, tuple((k, float(params[k])) for k in EOS_PARAMS[eos]), float(rho_ref), source)


#: every named material (1 Mbar = 1e11 Pa; 1 Mbar cm^3/g = 100 MJ/kg)
PRESETS: dict[str, Preset] = {
    # stiffened-gas water: gamma 4.4, P_inf 6e8 Pa = 6e-3 Mbar, the set Saurel and Abgrall
    # (1999, "A multiphase Godunov method for compressible multifluid and multiphase flows")
    # use for water-air problems; c = sqrt(gamma (P + P_inf)/rho) = 1625 m/s at 1 g/cm^3, 1 bar
    "water": _preset("stiffened", 1.0, "stiffened gas, Saurel & Abgrall (1999), J. Comput. Phys. 150",
                     gamma=4.4, P_inf=6e-3),
    # air: ideal diatomic gas; 1.2e-3 g/cm^3 at 1 bar = 1e-6 Mbar, c = 342 m/s
    "air": _preset("ideal", 1.2e-3, "ideal diatomic gas", gamma=1.4),
    # aluminium 6061-T6 and copper, linear U_s = C0 + S u_p fits (Steinberg 1996, LLNL
    # UCRL-MA-106439, "Equation of state and strength properties of selected materials")
    "al-6061-mg": _preset("mie-gruneisen", 2.703, "Mie-Gruneisen, Steinberg (1996), aluminium 6061-T6",
                          rho0=2.703, C0=0.524, S=1.40, Gamma0=1.97),
    "cu-mg": _preset("mie-gruneisen", 8.93, "Mie-Gruneisen, Steinberg (1996), copper",
                     rho0=8.93, C0=0.394, S=1.489, Gamma0=2.02),
    # aluminium, Tillotson (1962) as tabulated by Melosh (1989), "Impact cratering", Appendix II:
    # A 75.2 GPa, B 65 GPa, E0 5 MJ/kg, E_iv 3 MJ/kg, E_cv 13.9 MJ/kg
    "al-tillotson": _preset("tillotson", 2.7, "Tillotson (1962), Melosh (1989) Appendix II, aluminium",
                            rho0=2.7, A=0.752, B=0.65, a=0.5, b=1.63, alpha=5.0, beta=5.0,
                            e0=0.05, e_iv=0.03, e_cv=0.139),
    # test3's two polynomial materials (Zisis et al., "On the derivation of SPH schemes for
    # shocks through inhomogeneous media", §3.3)
    "al-polynomial": _preset("polynomial", 2.785, "polynomial EOS, Zisis et al. §3.3 (aluminium)",
                             rho0=2.785, K1=0.791, K2=1.325, K3=0.8058, B0=2.03, B1=2.03),
    "light-polynomial": _preset("polynomial", 0.696, "polynomial EOS, Zisis et al. §3.3 (light layer)",
                                rho0=0.696, K1=2.0, K2=3.0, K3=1.6, B0=4.0, B1=4.0),
}


def names() -> tuple[str, ...]:
    return tuple(PRESETS)


def get(name: str, ctx: str = "preset") -> Preset:
    """The preset ``name``; an unknown name is a one-line :class:`ConfigError` listing them."""
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(f"{ctx}: got {name!r}; allowed: {', '.join(PRESETS)}")
    return PRESETS[name]


def resolve(data: Mapping[str, Any], ctx: str) -> dict[str, Any]:
    """``{preset: NAME, <overrides>}`` -> ``{eos: ..., <every parameter>}``.

    Overrides may name only parameters of the preset's EOS (not ``eos``: a preset fixes it);
    their values are checked with the material itself.
    """
    preset = get(data["preset"], f"{ctx}.preset")
    check_keys(data, ("preset",) + EOS_PARAMS[preset.eos], ctx)
    out = preset.as_dict()
    out.update({k: v for k, v in data.items() if k != "preset"})
    return out
