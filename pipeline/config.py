"""Configuration: frozen dataclasses, strict loading, canonical JSON and ``run_id``.

Every default of the project lives here and nowhere else. A run is fully described by a
:class:`RunConfig` (a resolved :class:`Case` plus :class:`Numerics`); its canonical JSON is
stored in each Run dataset's ``config`` attribute and is enough to re-run it from the file alone.

Loading is strict: unknown keys, wrong types and out-of-range values raise :class:`ConfigError`
with a one-line message naming the key, what was given and what is allowed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Mapping

# the strict-loading helpers and the EOS tables live below this module (it imports them, they
# import nothing of it), re-exported here where every caller finds them
from .checks import ConfigError, _where, as_choice, as_float, as_int, as_str, check_keys  # noqa: F401
from .materials import (EOS_CODE, EOS_KINDS, EOS_PARAMS, EOS_TABLE_WIDTH, STRENGTH_CODE,  # noqa: F401
                        STRENGTH_MODELS, STRENGTH_PARAMS, STRENGTH_TABLE_WIDTH)

# --------------------------------------------------------------------------------------------
# Allowed choices (names used in files and on the command line). The integer codes are the
# values passed into the Numba layers (pipeline.sph, pipeline.sph1d, pipeline.sph2d); they are defined here once.
# --------------------------------------------------------------------------------------------

SCHEMES = ("m", "n", "v", "traditional")
SCHEME_CODE = {name: i for i, name in enumerate(SCHEMES)}

LAYOUTS = ("equal-mass", "equal-spacing", "cvt-equal-volume", "cvt-equal-mass")
#: the layouts of 1D cases; the ``cvt-*`` layouts (centroidal Voronoi, for curved shapes) are
#: 2D only (docs/equations.md, 2D layouts). A case class may list its own in ``LAYOUTS``.
LAYOUTS_1D = ("equal-mass", "equal-spacing")
INTEGRATORS = ("kdk", "paper")
#: how the time step is chosen (docs/equations.md, time step): ``fixed`` is the paper's
#: ``dt0 / refine``; ``cfl`` is chosen every step from the signal velocity and the acceleration
TIMESTEPS = ("fixed", "cfl")
#: how the traditional scheme evaluates the kernel gradient of a pair (docs/equations.md,
#: rates); ignored by the m, n and v schemes. ``mean`` (code 0, the default):
#: ``Gbar_ij = (G_ij(h_i) + G_ij(h_j))/2``; ``hbar`` (1): ``G_ij((h_i + h_j)/2)``; both
#: antisymmetric, so momentum is conserved to round-off. ``own`` (2) is NOT the scheme of
#: docs/equations.md: each particle uses its own smoothing length in its own equations,
#: ``dv_i/dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) G_ij(h_i)`` and
#: ``drho_i/dt = sum_j m_j v_ij G_ij(h_i)`` (the common "gather" form), whose pair forces do not
#: cancel where ``h_i != h_j``. It does not conserve momentum (nor energy) and is kept only to
#: test the paper's claim that traditional schemes' momentum fluctuates at 0.2 %
#: (docs/aggregate.md, beyond (a)).
GRADIENT_AVERAGES = ("mean", "hbar", "own")
#: the dissipative mass flux (paper eq. 25; docs/equations.md, artificial dissipation):
#: ``limited`` (the default) bounds the pair's pressure jump by a share of the smaller bulk
#: modulus, so that the flux cannot drain a particle at a strong jump; ``paper`` is the
#: unlimited flux of the paper (the runs of version 0.1, before the option existed)
MASS_FLUXES = ("limited", "paper")
#: what an end of a 1D domain can be (docs/equations.md, boundaries): ``free`` (a free surface
#: at zero pressure), ``wall`` (reflecting) or ``periodic`` (both ends, period = the domain)
BOUNDARY_KINDS = ("free", "wall", "periodic")
GRADIENT_AVERAGE_CODE = {name: i for i, name in enumerate(GRADIENT_AVERAGES)}
#: grid points of an Exact dataset (``pipeline exact --points``, ``ExactSolution.to_dataset``)
EXACT_POINTS = 5601
#: where the reference runs of cases without an exact solution live (``pipeline reference``,
#: relative to the working directory; docs/exact.md, reference runs)
REFERENCE_DIR = "results/reference"
#: refine levels of a reference's convergence check: the reference's own, halved, quartered
REFERENCE_LEVELS = 3
#: worker processes of a local Dask cluster (``pipeline sweep`` and ``pipeline aggregate``)
WORKERS = 2
#: cap of a study's ``t_end: auto`` for a mach_ratio the paper did not run (``t_end_cap``)
T_END_CAP = 0.4
#: unit systems a case may declare (its ``units`` key; pipeline.variables gives each output
#: variable's units in each): ``dimensionless`` (test1, test2) and ``cm-g-us`` (cm, g, us, Mbar;
#: test3)
UNIT_SYSTEMS = ("dimensionless", "cm-g-us")


# --------------------------------------------------------------------------------------------
# Materials, regions, cases
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """One material: an EOS kind and its parameters (docs/equations.md, equations of
    state, and its equations of state for impacts), and optionally its strength.

    ``params`` holds exactly the names of ``EOS_PARAMS[eos]``, each within its range
    (:data:`_EOS_BOUNDS`); ``table_row()`` packs them into the fixed-width float64 row the
    Numba EOS functions read. :meth:`from_dict` also accepts ``{preset: NAME, <overrides>}``
    (:mod:`pipeline.materials`), resolved to the plain form. ``strength_model`` is one of
    :data:`STRENGTH_MODELS` (``none``: a fluid) with ``strength`` its parameters
    (``STRENGTH_PARAMS`` order; docs/equations.md, strength), from the material's
    ``strength:`` entry (a mapping, or a strength preset's name).
    """

    name: str
    eos: str
    params: tuple[tuple[str, float], ...]
    strength_model: str = "none"
    strength: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        ctx = f"materials.{self.name}"
        as_choice(self.eos, f"{ctx}.eos", EOS_KINDS)
        names = tuple(k for k, _ in self.params)
        if names != EOS_PARAMS[self.eos]:
            raise ConfigError(
                f"{ctx}: EOS {self.eos!r} takes parameters {', '.join(EOS_PARAMS[self.eos])}; got {', '.join(names) or 'none'}"
            )
        p = dict(self.params)
        for k, v in p.items():
            as_float(v, f"{ctx}.{k}")
        _check_eos_params(self.eos, p, ctx)
        as_choice(self.strength_model, f"{ctx}.strength.model", STRENGTH_MODELS)
        if tuple(k for k, _ in self.strength) != STRENGTH_PARAMS[self.strength_model]:
            raise ConfigError(f"{ctx}.strength: model {self.strength_model!r} takes "
                              f"{', '.join(STRENGTH_PARAMS[self.strength_model]) or 'no parameters'}")
        for k, v in self.strength:
            # G, Y0, Y_max > 0; the hardening beta, n and the pressure coefficient A >= 0
            as_float(v, f"{ctx}.strength.{k}", minimum=0.0, exclusive=k in ("G", "Y0", "Y_max"))

    @property
    def has_strength(self) -> bool:
        return self.strength_model != "none"

    def param(self, key: str) -> float:
        return dict(self.params)[key]

    def strength_param(self, key: str) -> float:
        return dict(self.strength)[key]

    def table_row(self) -> list[float]:
        row = [float(v) for _, v in self.params]
        return row + [0.0] * (EOS_TABLE_WIDTH - len(row))

    def strength_row(self) -> list[float]:
        row = [float(v) for _, v in self.strength]
        return row + [0.0] * (STRENGTH_TABLE_WIDTH - len(row))

    def with_param(self, key: str, value: float) -> "Material":
        return Material(self.name, self.eos, tuple((k, value if k == key else v) for k, v in self.params),
                        self.strength_model, self.strength)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"eos": self.eos, **{k: v for k, v in self.params}}
        if self.has_strength:  # a later key: written only when set (run_ids unchanged)
            d["strength"] = {"model": self.strength_model, **dict(self.strength)}
        return d

    @classmethod
    def from_dict(cls, name: str, data: Mapping[str, Any]) -> "Material":
        """A material from ``{eos: KIND, <its parameters>[, strength: ...]}``, or from
        ``{preset: NAME, ...}``: a named material of :mod:`pipeline.materials` with single
        parameters overridden (resolved here, so the canonical case dict holds the resolved
        parameters). ``strength`` is ``{model: M, <its parameters>}`` (``model`` defaults to
        ``von-mises``), or ``{preset: NAME, <overrides>}``, or a strength preset's name."""
        ctx = f"materials.{name}"
        from .materials import resolve, resolve_strength

        if isinstance(data, Mapping) and "preset" in data:
            data = resolve(data, ctx)
        if not isinstance(data, Mapping) or "eos" not in data:
            raise ConfigError(f"{ctx}: expected a mapping with key 'eos' (one of {', '.join(EOS_KINDS)}) or 'preset'")
        eos = as_choice(data["eos"], f"{ctx}.eos", EOS_KINDS)
        check_keys(data, ("eos", "strength") + EOS_PARAMS[eos], ctx)
        missing = [k for k in EOS_PARAMS[eos] if k not in data]
        if missing:
            raise ConfigError(f"{ctx}: EOS {eos!r} needs parameters {', '.join(EOS_PARAMS[eos])}; missing {', '.join(missing)}")
        model, strength = "none", ()
        if data.get("strength") is not None:
            model, strength = resolve_strength(data["strength"], f"{ctx}.strength")
        return cls(name, eos, tuple((k, as_float(data[k], f"{ctx}.{k}")) for k in EOS_PARAMS[eos]),
                   model, strength)


#: the admissible range of each EOS parameter (docs/equations.md): name -> (bound, exclusive);
#: parameters not listed take any finite value. Why: a density, sound speed, Hugoniot slope or
#: Gruneisen coefficient must be positive for P(rho, e) to be defined and invertible in e
#: (Gamma0 = 0 would leave e undetermined by P), Tillotson's ``a > 0`` makes P grow without
#: bound in e (so e(rho, P) is bracketed) and ``A > 0`` gives c^2 = A/rho0 > 0 at the
#: reference state; P_inf >= 0 and gamma > 1 for the stiffened gas as for the ideal gas.
_EOS_BOUNDS: dict[str, dict[str, tuple[float, bool]]] = {
    "barotropic": {"rho0": (0.0, True), "Ma": (0.0, True)},
    "ideal": {"gamma": (1.0, True)},
    "polynomial": {"rho0": (0.0, True)},
    "stiffened": {"gamma": (1.0, True), "P_inf": (0.0, False)},
    "mie-gruneisen": {"rho0": (0.0, True), "C0": (0.0, True), "S": (0.0, True), "Gamma0": (0.0, True)},
    "tillotson": {"rho0": (0.0, True), "A": (0.0, True), "a": (0.0, True), "b": (0.0, False),
                  "alpha": (0.0, False), "beta": (0.0, False), "e0": (0.0, True), "e_iv": (0.0, False)},
}


def _check_eos_params(eos: str, p: Mapping[str, float], ctx: str) -> None:
    """One-line :class:`ConfigError` for a parameter outside its range (:data:`_EOS_BOUNDS`)."""
    for key, (bound, exclusive) in _EOS_BOUNDS[eos].items():
        as_float(p[key], f"{ctx}.{key}", minimum=bound, exclusive=exclusive)
    if eos == "tillotson" and not p["e_cv"] > p["e_iv"]:
        raise ConfigError(f"{ctx}.e_cv: got {p['e_cv']!r}; allowed: a number > e_iv = {p['e_iv']:g} "
                          "(complete vaporisation above incipient vaporisation)")


@dataclass(frozen=True)
class Region:
    """A slab ``[x0, x1)`` of one material in a uniform state.

    The thermodynamic state is ``rho`` plus either ``P`` or ``e`` (not both); ``v`` defaults to 0.
    For a barotropic material ``P`` follows from ``rho``; ``e`` defaults to 0.
    """

    x0: float
    x1: float
    material: str
    rho: float
    v: float = 0.0
    P: float | None = None
    e: float | None = None

    KEYS = ("x0", "x1", "material", "rho", "v", "P", "e")

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"x0": self.x0, "x1": self.x1, "material": self.material, "rho": self.rho, "v": self.v}
        if self.P is not None:
            d["P"] = self.P
        if self.e is not None:
            d["e"] = self.e
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], ctx: str) -> "Region":
        check_keys(data, cls.KEYS, ctx)
        for k in ("x0", "x1", "material", "rho"):
            if k not in data:
                raise ConfigError(f"{_where(ctx, k)}: missing; a region needs x0, x1, material, rho")
        if data.get("P") is not None and data.get("e") is not None:
            raise ConfigError(f"{ctx}: give P or e, not both")
        r = cls(
            x0=as_float(data["x0"], _where(ctx, "x0")),
            x1=as_float(data["x1"], _where(ctx, "x1")),
            material=as_str(data["material"], _where(ctx, "material")),
            rho=as_float(data["rho"], _where(ctx, "rho"), minimum=0.0, exclusive=True),
            v=as_float(data.get("v", 0.0), _where(ctx, "v")),
            P=None if data.get("P") is None else as_float(data["P"], _where(ctx, "P")),
            e=None if data.get("e") is None else as_float(data["e"], _where(ctx, "e")),
        )
        if r.x1 <= r.x0:
            raise ConfigError(f"{ctx}: x1 = {r.x1:g} must exceed x0 = {r.x0:g}")
        return r


class CaseQueries:
    """What every case class (1D :class:`Case`, 2D ``pipeline.twod.config.Case2D``) answers
    about its materials and end time; each needs ``name``, ``materials``, ``mach_material``,
    ``t_end`` and ``t_end_by_mach`` fields."""

    def _number_materials(self) -> None:
        """Canonical material numbering: by name, as the canonical JSON (and so the run_id and
        every worker's copy of the case) orders them; a case written with its materials in
        another order is the same run with the same material indices."""
        object.__setattr__(self, "materials", tuple(sorted(self.materials, key=lambda m: m.name)))

    def material(self, name: str) -> Material:
        for m in self.materials:
            if m.name == name:
                return m
        raise KeyError(name)

    def material_index(self, name: str) -> int:
        return [m.name for m in self.materials].index(name)

    def default_t_end(self, mach_ratio: float | None) -> float:
        if mach_ratio is not None:
            for ratio, t in self.t_end_by_mach:
                if math.isclose(ratio, mach_ratio, rel_tol=1e-12):
                    return t
        return self.t_end

    def with_mach_ratio(self, mach_ratio: float | None):
        """The case with ``mach_material``'s ``Ma`` set to ``mach_ratio`` (no-op for ``None``)."""
        if mach_ratio is None:
            return self
        if self.mach_material is None:
            raise ConfigError(f"mach_ratio: case {self.name!r} has no material with a Mach number; leave mach_ratio unset")
        mats = tuple(m.with_param("Ma", mach_ratio) if m.name == self.mach_material else m for m in self.materials)
        return dataclasses.replace(self, materials=mats)


@dataclass(frozen=True)
class Case(CaseQueries):
    """A test problem as data: materials, contiguous regions, end time and how it is scored.

    - ``regions`` tile ``[regions[0].x0, regions[-1].x1]`` without gaps; both ends are free
      surfaces.
    - ``spacing``: initial particle spacing of the ``equal-spacing`` layout at ``refine = 1``.
    - ``mass``: particle mass of the ``equal-mass`` layout at ``refine = 1``.
    - ``window``: the measurement window ``(a, b)`` for the metrics, or ``None`` for all particles.
    - ``blip_interface``: initial position of the material interface whose exact position at
      ``t`` centres the pressure-blip metric (docs/equations.md, metrics).
    - ``mach_material``: the material whose ``Ma`` the run option ``mach_ratio`` sets (test1).
    - ``t_end_by_mach``: end times that depend on ``mach_ratio`` (test1: 0.3 for ratio 0.5).
    - ``units``: the unit system of every number of the case (:data:`UNIT_SYSTEMS`); it labels
      the output variables (pipeline.variables) and changes no computed value.
    - ``dimension`` (class constant 1): the solver a case dictionary is built by
      (pipeline.registry); a case dictionary omits it or says 1.
    """

    #: the dimension of every case of this class (pipeline.registry.SOLVERS)
    dimension: ClassVar[int] = 1
    #: keys of the case dictionary that label the case without changing any computed value:
    #: left out of the run_id (so labelling a case never renames its runs)
    LABEL_KEYS: ClassVar[tuple[str, ...]] = ("units", "reference")

    name: str
    materials: tuple[Material, ...]
    regions: tuple[Region, ...]
    t_end: float
    spacing: float
    mass: float
    window: tuple[float, float] | None = None
    blip_interface: float | None = None
    mach_material: str | None = None
    t_end_by_mach: tuple[tuple[float, float], ...] = ()
    description: str = ""
    #: ``(left, right)``: each ``free`` or ``wall``, or both ``periodic``
    boundaries: tuple[str, str] = ("free", "free")
    units: str = "dimensionless"
    #: run options (``Numerics`` fields, as sorted ``(key, value)`` pairs) of the converged
    #: reference run that scores this case in place of an exact solution (docs/exact.md,
    #: reference runs), or ``None``: the exact solution scores it
    reference: tuple[tuple[str, Any], ...] | None = None

    KEYS = ("materials", "regions", "t_end", "spacing", "mass", "window", "blip_interface",
            "mach_material", "t_end_by_mach", "description", "boundaries", "units", "dimension",
            "reference")

    def __post_init__(self) -> None:
        ctx = f"cases.{self.name}"
        self._number_materials()
        as_choice(self.units, f"{ctx}.units", UNIT_SYSTEMS)
        if not self.regions:
            raise ConfigError(f"{ctx}.regions: a case needs at least one region")
        names = {m.name for m in self.materials}
        for i, r in enumerate(self.regions):
            if r.material not in names:
                raise ConfigError(
                    f"{ctx}.regions[{i}].material: got {r.material!r}; allowed: {', '.join(sorted(names))}"
                )
            if i and not math.isclose(r.x0, self.regions[i - 1].x1, rel_tol=0, abs_tol=1e-12):
                raise ConfigError(f"{ctx}.regions[{i}].x0: {r.x0:g} must equal the previous region's x1 = {self.regions[i - 1].x1:g}")
            mat = self.material(r.material)
            if mat.eos == "barotropic" and r.P is not None:
                p = (r.rho - mat.param("rho0")) / mat.param("Ma") ** 2
                if not math.isclose(p, r.P, rel_tol=1e-12, abs_tol=1e-12):
                    raise ConfigError(f"{ctx}.regions[{i}].P: barotropic pressure follows from rho ({p:g}); got {r.P:g}")
        as_float(self.t_end, f"{ctx}.t_end", minimum=0.0, exclusive=True)
        as_float(self.spacing, f"{ctx}.spacing", minimum=0.0, exclusive=True)
        as_float(self.mass, f"{ctx}.mass", minimum=0.0, exclusive=True)
        if self.window is not None and not self.window[0] < self.window[1]:
            raise ConfigError(f"{ctx}.window: expected [a, b] with a < b, got {list(self.window)}")
        _check_boundaries(self.boundaries, f"{ctx}.boundaries")
        if self.mach_material is not None:
            if self.mach_material not in names:
                raise ConfigError(f"{ctx}.mach_material: got {self.mach_material!r}; allowed: {', '.join(sorted(names))}")
            if self.material(self.mach_material).eos != "barotropic":
                raise ConfigError(f"{ctx}.mach_material: {self.mach_material!r} is not barotropic; only a barotropic material has Ma")

    # --- queries -------------------------------------------------------------------------

    @property
    def domain(self) -> tuple[float, float]:
        return (self.regions[0].x0, self.regions[-1].x1)

    @property
    def interfaces(self) -> tuple[float, ...]:
        """Initial positions of the boundaries between regions."""
        return tuple(r.x0 for r in self.regions[1:])

    # --- (de)serialisation ---------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "materials": {m.name: m.to_dict() for m in self.materials},
            "regions": [r.to_dict() for r in self.regions],
            "t_end": self.t_end,
            "spacing": self.spacing,
            "mass": self.mass,
            "window": None if self.window is None else list(self.window),
            "blip_interface": self.blip_interface,
            "mach_material": self.mach_material,
            "t_end_by_mach": [list(p) for p in self.t_end_by_mach],
        }
        if self.description:
            d["description"] = self.description
        if self.boundaries != ("free", "free"):  # a later key: written only when not the default
            d["boundaries"] = ("periodic" if self.boundaries == ("periodic", "periodic")
                               else {"left": self.boundaries[0], "right": self.boundaries[1]})
        if self.units != "dimensionless":  # a later key: written only when not the default
            d["units"] = self.units
        if self.reference is not None:  # a later key: written only when set
            d["reference"] = dict(self.reference)
        return d

    @classmethod
    def from_dict(cls, name: str, data: Mapping[str, Any]) -> "Case":
        ctx = f"cases.{name}"
        check_keys(data, cls.KEYS, ctx)
        for k in ("materials", "regions", "t_end", "spacing", "mass"):
            if k not in data:
                raise ConfigError(f"{_where(ctx, k)}: missing; a case needs materials, regions, t_end, spacing, mass")
        mats = data["materials"]
        if not isinstance(mats, Mapping) or not mats:
            raise ConfigError(f"{ctx}.materials: expected a non-empty mapping of material name to EOS parameters")
        regions = data["regions"]
        if not isinstance(regions, (list, tuple)) or not regions:
            raise ConfigError(f"{ctx}.regions: expected a non-empty list of regions")
        window = data.get("window")
        if window is not None:
            if not isinstance(window, (list, tuple)) or len(window) != 2:
                raise ConfigError(f"{ctx}.window: expected [a, b] or null, got {window!r}")
            window = (as_float(window[0], f"{ctx}.window[0]"), as_float(window[1], f"{ctx}.window[1]"))
        tbm = data.get("t_end_by_mach") or []
        if not isinstance(tbm, (list, tuple)) or any(not isinstance(p, (list, tuple)) or len(p) != 2 for p in tbm):
            raise ConfigError(f"{ctx}.t_end_by_mach: expected a list of [mach_ratio, t_end] pairs, got {tbm!r}")
        if data.get("dimension", 1) != 1:
            raise ConfigError(f"{ctx}.dimension: got {data['dimension']!r}; allowed for this case class: 1")
        blip = data.get("blip_interface")
        return cls(
            name=name,
            materials=tuple(Material.from_dict(str(k), v) for k, v in mats.items()),
            regions=tuple(Region.from_dict(r, f"{ctx}.regions[{i}]") for i, r in enumerate(regions)),
            t_end=as_float(data["t_end"], f"{ctx}.t_end", minimum=0.0, exclusive=True),
            spacing=as_float(data["spacing"], f"{ctx}.spacing", minimum=0.0, exclusive=True),
            mass=as_float(data["mass"], f"{ctx}.mass", minimum=0.0, exclusive=True),
            window=window,
            blip_interface=None if blip is None else as_float(blip, f"{ctx}.blip_interface"),
            mach_material=None if data.get("mach_material") is None else as_str(data["mach_material"], f"{ctx}.mach_material"),
            t_end_by_mach=tuple((as_float(a, f"{ctx}.t_end_by_mach"), as_float(b, f"{ctx}.t_end_by_mach", minimum=0.0, exclusive=True)) for a, b in tbm),
            description=str(data.get("description", "")),
            boundaries=_parse_boundaries(data.get("boundaries"), f"{ctx}.boundaries"),
            units=as_choice(data.get("units", "dimensionless"), f"{ctx}.units", UNIT_SYSTEMS),
            reference=_parse_reference(data.get("reference"), f"{ctx}.reference"),
        )


def _parse_reference(value: Any, ctx: str) -> tuple[tuple[str, Any], ...] | None:
    """``None``, or a mapping of run options (checked as :class:`Numerics`) for a reference run."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ConfigError(f"{ctx}: got {value!r}; allowed: a mapping of run options (scheme, layout, refine, ...)")
    Numerics.from_dict(value, ctx)  # every key a run option, every value allowed
    return tuple(sorted((str(k), v) for k, v in value.items()))


def case_from_dict(name: str, data: Mapping[str, Any]) -> Case:
    """The 1D case ``name`` from its dictionary (the 1D entry of pipeline.registry)."""
    return Case.from_dict(name, data)


def _parse_boundaries(value: Any, ctx: str) -> tuple[str, str]:
    """``None`` (free ends), ``"periodic"``, or ``{left: free|wall, right: free|wall}``."""
    if value is None:
        return ("free", "free")
    if value == "periodic":
        return ("periodic", "periodic")
    if not isinstance(value, Mapping):
        raise ConfigError(f"{ctx}: got {value!r}; allowed: periodic, or a mapping with keys left, right (free or wall)")
    check_keys(value, ("left", "right"), ctx)
    return tuple(as_choice(value.get(side, "free"), f"{ctx}.{side}", ("free", "wall")) for side in ("left", "right"))  # type: ignore[return-value]


def _check_boundaries(b: tuple[str, str], ctx: str) -> None:
    if len(b) != 2 or any(k not in BOUNDARY_KINDS for k in b) or (("periodic" in b) and b != ("periodic", "periodic")):
        raise ConfigError(f"{ctx}: got {b!r}; allowed: (free|wall, free|wall) or both periodic")


# --------------------------------------------------------------------------------------------
# Numerics: every run option and its default (the paper's, docs/equations.md)
# --------------------------------------------------------------------------------------------


def _option(default: Any, help: str, **meta: Any) -> Any:
    """A :class:`Numerics` field: its default (the only place it is written) and its metadata."""
    return field(default=default, metadata={"help": help, **meta})


@dataclass(frozen=True)
class Numerics:
    """Run options. Defaults are the paper's (alpha_p 0.3, alpha_v 1, beta_v 2, alpha_e 0).

    ``t_end = None`` means the case's end time (which may depend on ``mach_ratio``).
    ``mach_ratio = None`` keeps the case's own Mach numbers (test1's default ratio is 2).
    """

    # Each field's metadata: ``help`` (the ``pipeline run`` flag's help text, which adds the
    # default), ``choices`` (names allowed), ``unset`` (what ``None`` means), ``quantity`` (its
    # units: pipeline.variables; "1" when absent).
    scheme: str = _option("m", "SPH scheme", choices=SCHEMES)
    layout: str = _option("equal-mass", "particle layout", choices=LAYOUTS)
    alpha_p: float = _option(0.3, "mass-flux coefficient (paper eq. 25)")
    alpha_v: float = _option(1.0, "artificial viscosity coefficient")
    beta_v: float = _option(2.0, "artificial viscosity beta (signal velocity)")
    alpha_e: float = _option(0.0, "artificial conduction coefficient")
    mach_ratio: float | None = _option(None, "Ma of the case's mach_material (test1's middle layer)",
                                       unset="the case's own")
    refine: int = _option(1, "particle-count multiplier >= 1 (dt = dt0 / refine)")
    integrator: str = _option("kdk", "time integrator", choices=INTEGRATORS)
    t_end: float | None = _option(None, "end time", unset="the case's, which may depend on mach_ratio",
                                  quantity="time")
    dt0: float = _option(1e-4, "time step at refine 1", quantity="time")
    snapshots: int = _option(5, "number of snapshots >= 2, equally spaced from 0 to t_end")
    diag_every: int = _option(10, "steps between two points of the conservation series")
    eta: float = _option(1.2, "smoothing-length factor: h = eta m / rho")
    q_max: float = _option(3.0, "kernel support in units of h")
    gradient_average: str = _option("mean", "traditional scheme's pair gradient (own is not "
                                    "momentum-conserving, docs/solver.md)", choices=GRADIENT_AVERAGES)
    # --- options added after version 0.1: they enter the canonical JSON (and so the run_id)
    # only when set away from their default, so that every earlier run keeps its id
    timestep: str = _option("fixed", "time step: fixed (dt0 / refine) or cfl (chosen every step)",
                            choices=TIMESTEPS)
    cfl: float = _option(0.3, "Courant number of the cfl time step (0, 1]")
    cfl_force: float = _option(0.25, "force factor of the cfl time step (0, 1]")
    dt_max: float | None = _option(None, "largest cfl time step", unset="no limit", quantity="time")
    artificial_stress: float = _option(0.0, "Monaghan's artificial stress epsilon (Gray et al. 2001; "
                                       "strength only; 0: off, usual 0.3)")
    artificial_stress_n: float = _option(4.0, "exponent n of the artificial stress's f_ij^n")
    # ``legacy``: the value that reproduces the runs made before the option existed; it is the
    # value left out of the canonical JSON (so those runs keep their ids) and the value a
    # stored configuration without the key means (RunConfig.from_dict)
    mass_flux: str = _option("limited", "dissipative mass flux (paper eq. 25): limited at strong "
                             "pressure jumps, or the paper's unlimited flux", choices=MASS_FLUXES,
                             legacy="paper")

    #: fields of version 0.1: always written to the canonical JSON
    V01_FIELDS = ("scheme", "layout", "alpha_p", "alpha_v", "beta_v", "alpha_e", "mach_ratio",
                  "refine", "integrator", "t_end", "dt0", "snapshots", "diag_every", "eta", "q_max",
                  "gradient_average")

    def __post_init__(self) -> None:
        as_choice(self.scheme, "scheme", SCHEMES)
        as_choice(self.timestep, "timestep", TIMESTEPS)
        as_choice(self.layout, "layout", LAYOUTS)
        as_choice(self.integrator, "integrator", INTEGRATORS)
        as_choice(self.gradient_average, "gradient_average", GRADIENT_AVERAGES)
        as_choice(self.mass_flux, "mass_flux", MASS_FLUXES)
        # floats are stored as float so that 1 and 1.0 give the same run_id
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        for k in ("alpha_p", "alpha_v", "beta_v", "alpha_e"):
            put(k, as_float(getattr(self, k), k, minimum=0.0))
        if self.mach_ratio is not None:
            put("mach_ratio", as_float(self.mach_ratio, "mach_ratio", minimum=0.0, exclusive=True))
        as_int(self.refine, "refine", minimum=1)
        if self.t_end is not None:
            put("t_end", as_float(self.t_end, "t_end", minimum=0.0, exclusive=True))
        put("dt0", as_float(self.dt0, "dt0", minimum=0.0, exclusive=True))
        as_int(self.snapshots, "snapshots", minimum=2)
        as_int(self.diag_every, "diag_every", minimum=1)
        put("eta", as_float(self.eta, "eta", minimum=0.0, exclusive=True))
        put("q_max", as_float(self.q_max, "q_max", minimum=0.0, exclusive=True))
        put("cfl", as_float(self.cfl, "cfl", minimum=0.0, exclusive=True, maximum=1.0))
        put("cfl_force", as_float(self.cfl_force, "cfl_force", minimum=0.0, exclusive=True, maximum=1.0))
        if self.dt_max is not None:
            put("dt_max", as_float(self.dt_max, "dt_max", minimum=0.0, exclusive=True))
        put("artificial_stress", as_float(self.artificial_stress, "artificial_stress", minimum=0.0))
        put("artificial_stress_n", as_float(self.artificial_stress_n, "artificial_stress_n", minimum=0.0,
                                            exclusive=True))

    @property
    def dt(self) -> float:
        """Fixed time step ``dt0 / refine`` (docs/equations.md, time step and integrators)."""
        return self.dt0 / self.refine

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def field_metadata(cls, name: str) -> Mapping[str, Any]:
        """The metadata of field ``name`` (``help``, and ``choices``, ``unset``, ``quantity``
        where given); empty for a name that is not a field."""
        for f in dataclasses.fields(cls):
            if f.name == name:
                return f.metadata
        return {}

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Every field's default."""
        return {f.name: f.default for f in dataclasses.fields(cls)}

    @classmethod
    def legacy_values(cls) -> dict[str, Any]:
        """Each later field's value before it existed (its ``legacy`` metadata, else its
        default): what a canonical JSON without the field means."""
        return {f.name: f.metadata.get("legacy", f.default) for f in dataclasses.fields(cls)
                if f.name not in cls.V01_FIELDS}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], ctx: str = "") -> "Numerics":
        check_keys(data, cls.field_names(), ctx)
        kwargs = dict(data)
        try:
            return cls(**kwargs)
        except ConfigError as err:
            raise ConfigError(f"{ctx}.{err}" if ctx else str(err)) from None

    def to_dict(self) -> dict[str, Any]:
        """Every field of version 0.1, and each later field only where it is not its legacy
        value (:meth:`legacy_values`: so that adding an option never changes an earlier run's
        ``run_id``)."""
        d = dataclasses.asdict(self)
        legacy = self.legacy_values()
        return {k: v for k, v in d.items() if k in self.V01_FIELDS or v != legacy[k]}


# --------------------------------------------------------------------------------------------
# A run: a resolved case and its numerics
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunConfig:
    """One solver run. ``case`` is resolved: ``mach_ratio`` already applied to its materials."""

    case: Case
    numerics: Numerics = field(default_factory=Numerics)

    def __post_init__(self) -> None:
        allowed = getattr(self.case, "LAYOUTS", LAYOUTS_1D)
        if self.numerics.layout not in allowed:
            raise ConfigError(f"layout: got {self.numerics.layout!r} for case {self.case.name!r}; "
                              f"allowed: {', '.join(allowed)}")

    @property
    def t_end(self) -> float:
        if self.numerics.t_end is not None:
            return self.numerics.t_end
        return self.case.default_t_end(self.numerics.mach_ratio)

    def to_dict(self) -> dict[str, Any]:
        return {"case": self.case.name, "case_def": self.case.to_dict(), "numerics": self.numerics.to_dict()}

    def to_json(self) -> str:
        """Canonical JSON: sorted keys, no whitespace, floats as ``repr``."""
        return canonical_json(self.to_dict())

    @property
    def run_id(self) -> str:
        """Stable 16-hex-digit hash of the canonical configuration (key order does not matter),
        without the case's label keys (``Case.LABEL_KEYS``: they change no computed value)."""
        d = self.to_dict()
        labels = getattr(self.case, "LABEL_KEYS", ())
        d["case_def"] = {k: v for k, v in d["case_def"].items() if k not in labels}
        return hashlib.sha256(canonical_json(d).encode()).hexdigest()[:16]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RunConfig":
        """The configuration from its dictionary; the case is built by the solver of the
        dimension its ``case_def`` declares (pipeline.registry)."""
        from .registry import case_from_dict as _case_from_dict

        check_keys(data, ("case", "case_def", "numerics"), "config")
        case = _case_from_dict(as_str(data["case"], "config.case"), data["case_def"])
        # a later option missing from a stored configuration has its legacy value (the run was
        # made before the option existed, or at that value: Numerics.to_dict leaves it out)
        numerics = {**Numerics.legacy_values(), **data.get("numerics", {})}
        return cls(case=case, numerics=Numerics.from_dict(numerics, "numerics"))

    @classmethod
    def from_json(cls, text: str) -> "RunConfig":
        return cls.from_dict(json.loads(text))


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and no whitespace; ints that equal floats are kept distinct by type."""
    return json.dumps(_normalise(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def _normalise(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _normalise(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_normalise(v) for v in obj]
    if isinstance(obj, float) and obj.is_integer() and abs(obj) < 2**53:
        return float(obj)
    return obj


def material_table(materials: "tuple[Material, ...] | list[Material]"):
    """``(kind int64[M], par float64[M, EOS_TABLE_WIDTH])`` for the Numba EOS (pipeline.sph.eos)."""
    import numpy as np

    kinds = np.array([EOS_CODE[m.eos] for m in materials], dtype=np.int64)
    par = np.zeros((len(materials), EOS_TABLE_WIDTH), dtype=np.float64)
    for i, m in enumerate(materials):
        par[i, :] = m.table_row()
    return kinds, par


def strength_table(materials: "tuple[Material, ...] | list[Material]"):
    """``(model int64[M], par float64[M, STRENGTH_TABLE_WIDTH])`` for the strength kernels
    (pipeline.sph.strength; model 0: no strength)."""
    import numpy as np

    models = np.array([STRENGTH_CODE[m.strength_model] for m in materials], dtype=np.int64)
    par = np.zeros((len(materials), STRENGTH_TABLE_WIDTH), dtype=np.float64)
    for i, m in enumerate(materials):
        par[i, :] = m.strength_row()
    return models, par
