"""Every output variable of the Run, Exact and Summary datasets, declared once.

Each :class:`Variable` has a name (the contract of ``docs/datasets.md``), the physical quantity
it measures and a long name. Units follow from the quantity and the case's unit system
(``Case.units``, one of :data:`pipeline.config.UNIT_SYSTEMS`):

- ``dimensionless`` (test1, test2): ``units = "1"``; the long name says which of the problem's
  units the value is in (lengths in the problem's unit of length, and so on).
- ``cm-g-us`` (test3): UDUNITS-2 strings ``cm``, ``g cm-3``, ``us``, ``Mbar``, ``cm us-1``,
  ``Mbar cm3 g-1``. The system is coherent: 1 Mbar cm3 g-1 = 1 cm2 us-2, so ``e`` and ``v**2``
  share a unit and no conversion factor appears anywhere in the solver. A 1D run is per unit
  cross-section: masses in ``g cm-2``, momenta ``g cm-1 us-1``, energies ``Mbar cm``.

A summary whose cases use different unit systems gets ``units = "1"`` on its dimensional scores
and a ``unit_system`` coordinate on ``case`` (:func:`summary_unit_system`).

Every dataset carries ``Conventions = CF-1.10`` (:data:`CONVENTIONS`); :func:`annotate` sets it
with the variables' ``units`` and ``long_name``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

#: the CF conventions every dataset of the pipeline follows
CONVENTIONS = "CF-1.10"

#: a unit system name for a summary mixing cases of different unit systems
MIXED = "mixed"

#: UDUNITS-2 units of each quantity in the cm-g-us system: one string, or (1D, 2D) where a
#: quantity is extensive (1D: per unit cross-section; 2D: per unit length of the extrusion)
_CM_G_US: dict[str, str | tuple[str, str]] = {
    "length": "cm",
    "time": "us",
    "density": "g cm-3",
    "velocity": "cm us-1",
    "pressure": "Mbar",
    "specific_energy": "Mbar cm3 g-1",
    "mass": ("g cm-2", "g cm-1"),
    "momentum": ("g cm-1 us-1", "g us-1"),
    "angular_momentum": ("g us-1", "g cm us-1"),
    "energy": ("Mbar cm", "Mbar cm2"),
}
#: how a dimensionless long name names the problem's unit of each quantity
_WORDS = {
    "length": "length", "time": "time", "density": "density", "velocity": "velocity",
    "pressure": "pressure", "specific_energy": "specific energy", "mass": "mass",
    "momentum": "momentum", "angular_momentum": "angular momentum", "energy": "energy",
}
#: quantities that are pure numbers or wall-clock times in every unit system
_FIXED = {"1": "1", "seconds": "s"}


def units(quantity: str, system: str, dimension: int = 1) -> str:
    """The UDUNITS-2 string of ``quantity`` in unit ``system`` for a run of ``dimension``."""
    if quantity in _FIXED:
        return _FIXED[quantity]
    if system in ("dimensionless", MIXED):
        return "1"
    if system != "cm-g-us":
        raise ValueError(f"unit system {system!r}: allowed dimensionless, cm-g-us, {MIXED}")
    u = _CM_G_US[quantity]
    return u if isinstance(u, str) else u[dimension - 1]


@dataclass(frozen=True)
class Variable:
    """One output variable: ``name``, the ``quantity`` its units follow, its ``long_name``."""

    name: str
    quantity: str
    long_name: str

    def attrs(self, system: str = "dimensionless", dimension: int = 1) -> dict[str, str]:
        """``units`` and ``long_name`` of this variable in unit ``system``."""
        long_name = self.long_name
        if self.quantity not in _FIXED:
            if system == "dimensionless":
                long_name += f" (in the problem's unit of {_WORDS[self.quantity]})"
            elif system == MIXED:
                long_name += " (in each case's own units: see the unit_system coordinate)"
        return {"units": units(self.quantity, system, dimension), "long_name": long_name}


def _declare(*rows: tuple[str, str, str]) -> dict[str, Variable]:
    return {name: Variable(name, quantity, long_name) for name, quantity, long_name in rows}


_L1 = "volume-weighted L1 error of {q}: sum V_i |q_i - q_exact(x_i)| / sum V_i over the window"
_L1P = "particle-averaged L1 error of {q}: (1/N_w) sum_i |q_i - q_exact(x_i)| over the window"
_ORDER = ("convergence order p of L1_{q} ~ N^-p: minus the least-squares slope of log L1_{q} "
          "on log n_particles over refine")
_QUANTITY = {"rho": "density", "v": "velocity", "P": "pressure", "e": "specific_energy"}
#: the scores of the strength cases (pipeline.oned.strength_cases): L1 over the plateaus, fronts
_EP_SCORES = (
    ("L1_sigma_plateau", "1", "L1 error of sigma_xx over the plastic plateau, relative to |sigma_xx| there"),
    ("L1_v_plateau", "1", "L1 error of v over the plastic plateau, relative to the piston speed V/2"),
    ("L1_sigma_yield", "1", "L1 error of sigma_xx over the elastic (yield-state) plateau, relative to the HEL"),
    ("elastic_front_error", "1", "|elastic front position - exact| in units of the initial h (largest over both plates, equal-area position)"),
    ("plastic_front_error", "1", "|plastic front position - exact| in units of the initial h (largest over both plates, equal-area position)"),
)

#: every variable of the three dataset kinds, by name
VARIABLES: dict[str, Variable] = _declare(
    # coordinates
    ("time", "time", "model time of the snapshot"),
    ("particle", "1", "particle index, ordered by initial position"),
    ("diag_time", "time", "time of the conservation diagnostics"),
    ("step", "1", "index of a time step"),
    # particle fields (Run dataset) and the exact solution's fields on its grid (Exact dataset)
    ("x", "length", "position"),
    ("v", "velocity", "velocity"),
    ("rho", "density", "density"),
    ("P", "pressure", "pressure"),
    ("e", "specific_energy", "specific internal energy"),
    ("h", "length", "smoothing length"),
    ("c", "velocity", "sound speed"),
    ("m", "mass", "particle mass"),
    ("material", "1", "material index into the `materials` attribute (-1: no material)"),
    # elastic-plastic strength (Run dataset of a run with strength; Exact dataset of ep cases)
    ("sxx", "pressure", "deviatoric stress S_xx (1D uniaxial strain: S_yy = S_zz = -S_xx/2)"),
    ("sxy", "pressure", "deviatoric stress S_xy (2D plane strain)"),
    ("syy", "pressure", "deviatoric stress S_yy (2D plane strain: S_zz = -(S_xx + S_yy))"),
    ("von_mises", "pressure", "von Mises equivalent stress sqrt(3 J2) (2D plane strain, S_zz included)"),
    ("sigma_xx", "pressure", "normal stress sigma_xx = -P + S_xx"),
    ("eps_p", "1", "equivalent plastic strain"),
    ("yield_ratio", "1", "yield state sqrt(3 J2)/Y = 3|S_xx|/(2 Y): 1 on the yield surface"),
    # conservation series (Run dataset)
    ("momentum", "momentum", "total momentum J = sum m_i v_i"),
    ("abs_momentum", "momentum", "sum m_i |v_i| (scale of the momentum drift)"),
    ("kinetic_energy", "energy", "total kinetic energy sum m_i v_i^2 / 2"),
    ("internal_energy", "energy", "total internal energy sum m_i e_i"),
    ("abs_energy", "energy", "sum m_i (v_i^2/2 + |e_i|) (scale of the energy drift)"),
    ("total_energy", "energy", "total energy E = sum m_i (v_i^2/2 + e_i)"),
    # two dimensions (Run dataset of a 2D run): positions, velocities, vector and angular momenta
    ("y", "length", "position y"),
    ("vx", "velocity", "velocity x"),
    ("vy", "velocity", "velocity y"),
    ("momentum_x", "momentum", "total momentum x, sum m_i vx_i"),
    ("momentum_y", "momentum", "total momentum y, sum m_i vy_i"),
    ("angular_momentum", "angular_momentum", "total angular momentum sum m_i (x_i vy_i - y_i vx_i)"),
    ("abs_angular_momentum", "angular_momentum", "sum m_i |x_i vy_i - y_i vx_i| (scale of its drift)"),
    # the time steps taken (Run dataset, when the step is chosen by the CFL condition)
    ("dt_step", "time", "length of each time step"),
    # scores (Summary dataset)
    *((f"L1_{q}", k, _L1.format(q=q)) for q, k in _QUANTITY.items()),
    *((f"L1p_{q}", k, _L1P.format(q=q)) for q, k in _QUANTITY.items()),
    *((f"order_L1_{q}", "1", _ORDER.format(q=q)) for q in _QUANTITY),
    ("blip_P", "1", "interface pressure blip: max |P_i - P_exact(x_i)| / |P_exact at the interface| within 0.05 of it"),
    *_EP_SCORES,
    ("momentum_drift", "1", "max_t |J(t) - J(0)| / max_t sum m_i |v_i|"),
    ("energy_drift", "1", "max_t |E(t) - E(0)| / max_t sum m_i (v_i^2/2 + |e_i|)"),
    # scores of 2D runs only (pipeline.twod.metrics)
    ("momentum_y_drift", "1", "max_t |J_y(t) - J_y(0)| / max_t sum m_i |v_i|"),
    ("angular_momentum_drift", "1", "max_t |L(t) - L(0)| / max_t sum m_i |x_i vy_i - y_i vx_i|"),
    ("noh_central_density", "density", "lowest density within r < t/6 of Noh's centre (exact: 16)"),
    ("noh_central_density_error", "1", "1 - noh_central_density / exact post-shock density"),
    ("sedov_shock_radius", "length", "radius of the azimuthally averaged density's peak (Sedov blast)"),
    ("sedov_shock_radius_error", "1", "(sedov_shock_radius - R(t)) / R(t), R the exact shock radius"),
    ("sedov_shock_offset_h", "1", "(sedov_shock_radius - R(t)) / h, h the median smoothing length at the peak"),
    ("L1_vphi", "velocity", "volume-weighted L1 error of the azimuthal velocity (Gresho vortex)"),
    ("gresho_angular_momentum_drift", "1", "max_t |L(t) - L(0)| / |L(0)|, L about the vortex centre"),
    ("square_shape_error", "1", "area of the particles on the wrong side of the square (by density) / its area"),
    ("rings_restitution", "1", "coefficient of restitution of the rings: -(final relative velocity) / (initial), along the initial"),
    ("rings_velocity_ratio", "1", "largest over the rings of v_end . v_0 / |v_0|^2 (negative: every ring bounced back)"),
    ("rings_fragments", "1", "fragments of the final snapshot (particles linked within window.link initial spacings)"),
    ("rings_largest_fragment", "1", "mass of the largest fragment of the final snapshot / total mass"),
    ("rings_fragments_max", "1", "most fragments of any snapshot (particles linked within window.link initial spacings)"),
    ("plate_period", "time", "oscillating plate: period of the tip's displacement from its zero crossings"),
    ("plate_period_theory", "time", "oscillating plate: thin-plate theory's period of the first mode"),
    ("plate_period_error", "1", "plate_period / plate_period_theory - 1"),
    ("plate_amplitude", "length", "oscillating plate: largest |displacement| of the tip"),
    ("plate_amplitude_theory", "length", "oscillating plate: v_tip / omega of thin-plate theory"),
    ("plate_held_motion", "length", "largest distance a held (clamped) particle moved from its start"),
    ("tip_displacement", "length", "tip displacement y of the oscillating plate"),
    # exact solutions of the 2D standard problems (Exact dataset)
    ("vr", "velocity", "radial velocity"),
    ("vphi", "velocity", "azimuthal velocity"),
    ("wall_time_s", "seconds", "wall-clock time of the run"),
    ("n_particles", "1", "number of particles of the run"),
    ("status", "1", "run status: ok, failed, or missing"),
    ("run_id", "1", "run identifier: file runs/<run_id>.nc"),
    ("failure", "1", "why and when a failed run failed (empty otherwise)"),
    ("note", "1", "why a score is missing for a completed run (e.g. no exact solution), or empty"),
    ("unit_system", "1", "unit system of the case (pipeline.config.UNIT_SYSTEMS)"),
)


def axis_variable(axis: str) -> Variable:
    """The coordinate variable of a study axis (``case`` or a run option), long name ``study
    axis <axis>``: its quantity is the ``quantity`` metadata of the
    :class:`pipeline.config.Numerics` field (``1`` if none, and for ``case``)."""
    from .config import Numerics

    return Variable(axis, Numerics.field_metadata(axis).get("quantity", "1"), f"study axis {axis}")


def annotate(ds, system: str = "dimensionless", dimension: int = 1, extra: Iterable[Variable] = ()):
    """Set ``units`` and ``long_name`` of every variable of ``ds`` declared here (or in
    ``extra``) and ``Conventions``; returns ``ds``.

    A variable declared nowhere must carry both attributes already; otherwise ``ValueError``,
    so the "every variable is described" contract cannot silently break.
    """
    table = dict(VARIABLES)
    table.update({v.name: v for v in extra})
    for name in list(ds.variables):
        var = ds[name]
        if name in table:
            var.attrs.update(table[name].attrs(system, dimension))
        if "units" not in var.attrs or "long_name" not in var.attrs:
            raise ValueError(f"variable {name!r} lacks units or long_name")
    ds.attrs["Conventions"] = CONVENTIONS
    return ds


def summary_unit_system(systems: Iterable[str]) -> str:
    """The unit system of a summary over cases of the given systems: theirs when they share
    one, :data:`MIXED` otherwise (dimensional scores then carry ``units = "1"``)."""
    found = set(systems)
    return found.pop() if len(found) == 1 else MIXED
