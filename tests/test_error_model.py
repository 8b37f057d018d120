"""A division by zero in the 2D kernels and in the physics every dimension shares follows IEEE
rules (an infinity or a NaN, which the state checks then report), and never raises.

Why each function declares it (docs/solver.md, "Division by zero"): Numba compiles a jitted
function once per signature, with the flags of its first caller, and every later caller reuses
that compilation. A shared function such as ``schemes.force_coefficient`` first compiled from
Python or from a 1D kernel (the default ``error_model="python"``: it raises
``ZeroDivisionError``) raised inside the 2D passes too, which expect ``"numpy"``, so the
behaviour of a cached kernel depended on the order in which a process had compiled things.
A 2D run reaching a zero density then ended in a traceback instead of a recorded failure.
"""

import dataclasses
import importlib
import math
import pkgutil

import numpy as np
import pytest
from numba.core.dispatcher import Dispatcher

import pipeline.sph
import pipeline.sph2d
from pipeline.config import Numerics
from pipeline.sph import schemes


def _dispatchers():
    for package in (pipeline.sph, pipeline.sph2d):
        for info in pkgutil.iter_modules(package.__path__, package.__name__ + "."):
            module = importlib.import_module(info.name)
            for name, obj in vars(module).items():
                if isinstance(obj, Dispatcher) and obj.py_func.__module__ == module.__name__:
                    yield f"{module.__name__}.{name}", obj


def test_every_kernel_of_the_2d_and_shared_layers_declares_the_numpy_error_model():
    found = dict(_dispatchers())
    assert len(found) > 100, f"only {len(found)} dispatchers found: the scan is broken"
    python = sorted(k for k, f in found.items() if f.targetoptions.get("error_model") != "numpy")
    assert not python, python


def test_a_shared_function_divides_by_zero_to_infinity_when_called_from_python_first():
    # called from Python, these compile outside any kernel: under the "python" error model they
    # raised, and a 2D kernel compiled later in the same process inherited that
    assert schemes.force_coefficient(schemes.SCHEME_M, 1.0, 1.0, 0.0, 1.0) == math.inf
    assert schemes.scheme_weights(schemes.SCHEME_V, 1.0, 0.0) == (0.0, math.inf)


@pytest.mark.parametrize("scheme", ["m", "v"])
def test_a_2d_run_with_a_zero_density_records_its_failure(scheme):
    from pipeline.twod import solver

    p = solver.warmup_particles()
    rho = p.rho.copy()
    rho[5] = 0.0  # v: V_i = m_i / rho_i divides by it in the first pass
    p = dataclasses.replace(p, rho=rho)
    with np.errstate(divide="ignore"):  # the initial h = eta sqrt(m / rho) is infinite there
        ds = solver.run_particles(p, Numerics(scheme=scheme, dt0=1e-4), 1e-3, threads=1,
                                  progress=False)
    assert ds.attrs["status"] == "failed"
    # the cause, not its effect (an infinite h): the density check comes first
    assert ds.attrs["failure"].startswith("density rho <= 0 (rho=0) at particle 5 "), ds.attrs["failure"]
