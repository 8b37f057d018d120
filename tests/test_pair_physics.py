"""The pair physics is written once for every dimension (pipeline.sph.dimension, .schemes,
.dissipation, .timestep) and both dimensions' loops use it.

The formulas are checked against docs/equations.md written out here independently; the
"one home" is checked on the source: the 1D and 2D rate loops import the shared functions and
define none of their own.
"""

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

from pipeline.sph.dimension import h_from_density, h_rate, omega_from_sum, smoothing_length
from pipeline.sph.dissipation import pair_dissipation, signal_velocity
from pipeline.sph.schemes import SCHEME_M, SCHEME_TRADITIONAL
from pipeline.sph.timestep import particle_step

ROOT = Path(__file__).resolve().parents[1]

#: the shared functions each dimension's rate loop must call (the one home of each)
SHARED = {"pair_dissipation", "force_coefficient", "scheme_weights", "omega_from_sum", "h_rate",
          "scheme_energy_rate", "scheme_density_rate"}
LOOPS = ("pipeline/sph1d/rates.py", "pipeline/sph2d/rates.py")


def test_dissipation_terms_are_the_documented_ones():
    """Mass flux alpha_p dP/(rhobar cbar) F, viscosity alpha_v vsig/rhobar F (approaching
    pairs only, vsig = cbar - beta_v w/2), heating -q_v w^2/2, conduction alpha_e cbar de/rhobar F;
    1e-14 relative (the function folds the divisions into one)."""
    rng = np.random.default_rng(11)
    ap, av, bv, ae = 0.3, 1.0, 2.0, 0.5
    for _ in range(300):
        F = -rng.uniform(0.01, 3.0)
        rbar, cbar = rng.uniform(0.1, 3.0, 2)
        w, dP, de = rng.normal(size=3)
        t_rho, q_v, t_heat, t_cond, vsig = pair_dissipation(ap, av, bv, ae, F, w, cbar, 1.0 / (rbar * cbar), dP, de)
        vs = cbar - bv * w / 2 if w < 0 else cbar
        q = av * vs / rbar * F if w < 0 else 0.0
        want = (ap * dP / (rbar * cbar) * F, q, -q * w * w / 2, ae * cbar * de / rbar * F, vs)
        for got, exp in zip((t_rho, q_v, t_heat, t_cond, vsig), want):
            assert got == pytest.approx(exp, rel=1e-14, abs=1e-300)
        assert vsig == signal_velocity(cbar, bv, w)
        # signs: heating >= 0 (F <= 0), viscosity opposes approach, conduction flows hot -> cold
        assert t_heat >= 0.0 and q_v <= 0.0 and np.sign(t_cond) == -np.sign(de)


@pytest.mark.parametrize("dim", (1, 2, 3))
def test_smoothing_length_rule_and_its_rate(dim):
    """h = eta (m/rho)^(1/d) keeps h^d rho = eta^d m, and the traditional dh/dt = -h/(d rho)
    drho/dt keeps d(h^d rho)/dt = 0 (to round-off, 1e-14); Omega = 1 + h/(d rho) d_i sum."""
    eta, m, rho = 1.2, 0.37, 2.5
    h = h_from_density(dim, eta, m, rho)
    assert h ** dim * rho == pytest.approx(eta ** dim * m, rel=1e-14)
    assert smoothing_length(dim, SCHEME_M, eta, m, rho, 9.0) == h
    assert smoothing_length(dim, SCHEME_TRADITIONAL, eta, m, rho, 9.0) == 9.0
    drho = 0.8
    dh = h_rate(dim, h, rho, drho)
    assert dim * h ** (dim - 1) * dh * rho + h ** dim * drho == pytest.approx(0.0, abs=1e-14)
    assert omega_from_sum(dim, h, rho, 2.0, 0.25) == pytest.approx(1.0 + h / (dim * rho) * 0.5, rel=1e-15)
    arr = h_from_density(dim, eta, np.full(3, m), np.full(3, rho))
    assert np.array_equal(arr, np.full(3, h))  # the array form is the same operations


def test_particle_step():
    """min(C h/vsig, C_f sqrt(h/|a|)); the force limit only where |a| > 0."""
    assert particle_step(0.3, 0.25, 0.1, 2.0, 0.0) == 0.3 * 0.1 / 2.0
    assert particle_step(0.3, 0.25, 0.1, 2.0, 1e6) == 0.25 * math.sqrt(0.1 / 1e6)


def _calls_and_defs(path: str) -> tuple[set[str], set[str]]:
    tree = ast.parse((ROOT / path).read_text())
    calls = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    defs = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    return calls, defs


@pytest.mark.parametrize("path", LOOPS)
def test_rate_loops_use_the_one_pair_physics(path):
    """Each dimension's rate loop calls every shared pair function and defines none of them
    (nor a dissipation of its own)."""
    calls, defs = _calls_and_defs(path)
    assert SHARED <= calls, sorted(SHARED - calls)
    assert not (defs & (SHARED | {"pair_terms", "smoothing_length", "h_from_density"}))


#: h = eta m / rho, eta sqrt(m / rho), eta (m / rho) ** (1/3) written out (any prefix: p.m, arr["m"])
_H_RULE = re.compile(r"eta\s*\*\s*(?:np\.sqrt|math\.sqrt|np\.cbrt|[^=\n]*?\bm\b[^=\n]*?/[^=\n]*?\brho\b)")


def test_smoothing_length_rule_has_one_home():
    """No module but pipeline/sph/dimension.py writes the rule h = eta (m/rho)^(1/d)."""
    offenders = []
    for path in sorted((ROOT / "pipeline").rglob("*.py")):
        if path.name == "dimension.py":
            continue
        for k, line in enumerate(path.read_text().splitlines(), 1):
            if _H_RULE.search(line.split("#")[0]):
                offenders.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()}")
    assert not offenders, offenders
    assert _H_RULE.search("h[i] = eta * m[i] / rho[i]") and _H_RULE.search("eta * np.sqrt(p.m / p.rho)")
