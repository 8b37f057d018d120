"""The physics suites over every registered solver (pipeline.registry.SOLVERS): a solver is
tested here the day it is registered.

Each solver answers ``sample_rates`` (the rates of a small random two-material state in vector
form, :class:`pipeline.registry.Solver`); the checks are the discrete properties of
docs/equations.md that hold in every dimension:

- conservation: ``sum_i m_i dv_i = 0`` (each component) and ``sum_i m_i (v_i . dv_i + de_i) =
  0`` with all dissipation on, free and periodic (walls exchange momentum with the wall); in 2D
  and beyond the angular momentum rate ``sum_i m_i (x_i dvy_i - y_i dvx_i) = 0`` (free sides);
- symmetry: the state mirrored in ``x`` has the mirrored rates;
- dissipation signs: viscosity turns kinetic energy into heat (no net change of energy, heat
  >= 0), conduction conserves energy and decreases ``sum m e^2/2``, the mass flux conserves mass
  and flows down the pressure;
- scheme rates: ``de/dt|scheme = P/rho^2 drho/dt|scheme``.

Tolerances: round-off relative to the scale of the sums (``sum |terms|``): 1e-12 (hundreds of
particles, a few tens of partners each, values of order one).
"""

from __future__ import annotations

import numpy as np
import pytest

from pipeline import registry
from pipeline.config import SCHEMES

DIMS = sorted(registry.SOLVERS)
RTOL = 1e-12


def _rates(dim: int, scheme: str, **kw):
    return registry.load(registry.solver_for(dim).sample_rates)(scheme, **kw)


def _small(total, scale) -> bool:
    return bool(np.all(np.abs(total) <= RTOL * scale))


@pytest.mark.parametrize("boundary", ("free", "periodic"))
@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("dim", DIMS)
def test_momentum_and_energy_are_conserved(dim, scheme, boundary):
    r = _rates(dim, scheme, boundary=boundary)
    m = r["m"][:, None]
    mom = (m * r["dv"]).sum(axis=0)
    assert r["dv"].shape[1] == dim
    assert _small(mom, np.abs(m * r["dv"]).sum(axis=0)), mom
    power = r["m"] * ((r["v"] * r["dv"]).sum(axis=1) + r["de"])
    assert _small(power.sum(), np.abs(r["m"] * (r["v"] * r["dv"]).sum(axis=1)).sum() + np.abs(r["m"] * r["de"]).sum())


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("dim", [d for d in DIMS if d >= 2])
def test_angular_momentum_is_conserved(dim, scheme):
    r = _rates(dim, scheme, boundary="free")
    x, f = r["x"], r["m"][:, None] * r["dv"]
    torque = x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0]
    assert _small(torque.sum(), np.abs(torque).sum())


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("dim", DIMS)
def test_mirrored_state_has_mirrored_rates(dim, scheme):
    a = _rates(dim, scheme, boundary="free")
    b = _rates(dim, scheme, boundary="free", mirrored=True)
    flip = np.ones(dim)
    flip[0] = -1.0
    for k in ("drho", "de"):
        assert np.allclose(b[k], a[k], rtol=0, atol=RTOL * np.abs(a[k]).max()), k
    assert np.allclose(b["dv"], a["dv"] * flip, rtol=0, atol=RTOL * np.abs(a["dv"]).max())


def _delta(dim, **on):
    """Rates with one dissipation term on minus the rates with every term off (m scheme)."""
    off = dict(alpha_p=0.0, alpha_v=0.0, alpha_e=0.0)
    a = _rates(dim, "m", **{**off, **on})
    b = _rates(dim, "m", **off)
    return a, {k: a[k] - b[k] for k in ("drho", "dv", "de")}


@pytest.mark.parametrize("dim", DIMS)
def test_dissipation_signs(dim):
    # viscosity: kinetic energy into heat, nothing lost
    a, d = _delta(dim, alpha_v=1.0)
    m = a["m"]
    kin = (m * (a["v"] * d["dv"]).sum(axis=1)).sum()
    heat = (m * d["de"]).sum()
    assert kin < 0.0 and heat > 0.0
    assert abs(kin + heat) <= RTOL * (abs(kin) + abs(heat))
    # conduction: energy conserved, sum m e^2 / 2 decreases (heat flows from hot to cold)
    a, d = _delta(dim, alpha_e=1.0)
    assert abs((a["m"] * d["de"]).sum()) <= RTOL * np.abs(a["m"] * d["de"]).sum()
    assert (a["m"] * a["e"] * d["de"]).sum() < 0.0
    # mass flux: mass conserved, flows down the pressure
    a, d = _delta(dim, alpha_p=1.0)
    assert abs((a["m"] * d["drho"]).sum()) <= RTOL * np.abs(a["m"] * d["drho"]).sum()
    assert (a["m"] * a["P"] * d["drho"]).sum() < 0.0


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("dim", DIMS)
def test_scheme_energy_rate_is_p_over_rho_squared_times_the_density_rate(dim, scheme):
    r = _rates(dim, scheme)
    want = r["P"] / r["rho"] ** 2 * r["drho_scheme"]
    assert np.allclose(r["de_scheme"], want, rtol=1e-14, atol=0.0)
