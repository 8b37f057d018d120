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

from .checks import ConfigError, as_choice, as_float, check_keys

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

#: strength models (docs/equations.md, strength): code 0 is "no strength" (a fluid); the
#: parameters of each, in the order packed into the strength table (pipeline.sph.strength)
STRENGTH_MODELS = ("none", "von-mises", "steinberg-guinan", "elastic")
STRENGTH_CODE = {name: i for i, name in enumerate(STRENGTH_MODELS)}
STRENGTH_PARAMS = {
    "none": (),
    "von-mises": ("G", "Y0"),
    "steinberg-guinan": ("G", "Y0", "beta", "n", "Y_max", "A"),
    "elastic": ("G",),
}
STRENGTH_TABLE_WIDTH = 6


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
    check_keys(data, ("preset", "strength") + EOS_PARAMS[preset.eos], ctx)
    out = preset.as_dict()
    out.update({k: v for k, v in data.items() if k != "preset"})
    return out


@dataclass(frozen=True)
class StrengthPreset:
    """A named strength: model, parameters (``STRENGTH_PARAMS[model]`` order), source. Any
    material of any EOS may take it (``strength: NAME`` in its entry)."""

    model: str
    params: tuple[tuple[str, float], ...]
    source: str


def _strength(model: str, source: str, **params: float) -> StrengthPreset:
    return StrengthPreset(model, tuple((k, float(params[k])) for k in STRENGTH_PARAMS[model]), source)


_STEINBERG = "Steinberg (1996), LLNL UCRL-MA-106439, strength table"

#: named strengths (Mbar; ``beta``, ``n`` dimensionless, ``A`` = G'_P/G0 in 1/Mbar). The
#: elastic-perfectly plastic ``von-mises`` sets take Steinberg's shear modulus ``G0`` and
#: initial yield ``Y0``; the ``-sg`` sets add his work hardening ``beta, n``, the cap
#: ``Y_max`` and the pressure hardening ``A`` (thermal softening left out: no temperature)
STRENGTH_PRESETS: dict[str, StrengthPreset] = {
    "al-6061": _strength("von-mises", _STEINBERG + ", aluminium 6061-T6", G=0.276, Y0=0.0029),
    "cu": _strength("von-mises", _STEINBERG + ", copper (OFHC)", G=0.477, Y0=0.0012),
    "steel-4340": _strength("von-mises", _STEINBERG + ", 4340 steel", G=0.818, Y0=0.0079),
    "al-6061-sg": _strength("steinberg-guinan", _STEINBERG + ", aluminium 6061-T6", G=0.276,
                            Y0=0.0029, beta=125.0, n=0.1, Y_max=0.0068, A=6.52),
    "cu-sg": _strength("steinberg-guinan", _STEINBERG + ", copper (OFHC)", G=0.477, Y0=0.0012,
                       beta=36.0, n=0.45, Y_max=0.0064, A=2.83),
}


def resolve_strength(data: Any, ctx: str) -> tuple[str, tuple[tuple[str, float], ...]]:
    """A material's ``strength:`` entry -> ``(model, parameters)``: a preset name, ``{preset:
    NAME, <overrides>}``, or ``{model: M, <parameters>}`` (``model`` defaults to von-mises)."""
    if isinstance(data, str):
        data = {"preset": data}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{ctx}: expected a strength preset ({', '.join(STRENGTH_PRESETS)}) or a "
                          f"mapping {{model, <parameters>}}; got {data!r}")
    if "preset" in data:
        name = data["preset"]
        if not isinstance(name, str) or name not in STRENGTH_PRESETS:
            raise ConfigError(f"{ctx}.preset: got {name!r}; allowed: {', '.join(STRENGTH_PRESETS)}")
        pre = STRENGTH_PRESETS[name]
        check_keys(data, ("preset",) + STRENGTH_PARAMS[pre.model], ctx)
        merged = dict(pre.params)
        merged.update({k: v for k, v in data.items() if k != "preset"})
        model = pre.model
    else:
        model = as_choice(data.get("model", "von-mises"), f"{ctx}.model", STRENGTH_MODELS[1:])
        check_keys(data, ("model",) + STRENGTH_PARAMS[model], ctx)
        missing = [k for k in STRENGTH_PARAMS[model] if k not in data]
        if missing:
            raise ConfigError(f"{ctx}: model {model!r} needs {', '.join(STRENGTH_PARAMS[model])}; "
                              f"missing {', '.join(missing)}")
        merged = dict(data)
    return model, tuple((k, as_float(merged[k], f"{ctx}.{k}")) for k in STRENGTH_PARAMS[model])
