"""The 2D golden fixture: final arrays of short 2D runs and rate evaluations, bit for bit.

``tests/golden/golden_2d.npz`` holds, for every entry of :data:`RUNS`, the last snapshot of the
2D Run dataset (``x, y, vx, vy, rho, P, e, h, c``), its snapshot times, the conservation series
on ``diag_time``, the step sizes ``dt_step``, ``status``, ``failure`` and ``run_id``; for every
entry of :data:`RATES`, the arrays of :func:`pipeline.twod.solver.evaluate_rates` at a fixed
particle set. ``tests/test_golden2d.py`` re-computes them with one and with two threads and
asserts bit-identity, so that a refactor of the 2D kernels or the 2D solver proves it changes
no result and that the result does not depend on the thread count.

The runs are small (a few hundred particles, a few to a few tens of steps) and cover every 2D
code path: the four schemes (and the traditional scheme's three gradient averages), the
lattice layouts and both centroidal Voronoi layouts, each boundary kind (periodic, wall, free),
both integrators, fixed and CFL steps, a checkpoint-restart, and one run per failure kind a
valid state can reach. ``DT_INVALID`` (a CFL step that is not positive and finite) is not among
them: every particle's step is ``C h / vsig`` with ``vsig >= c > 0`` once the state has passed
its checks, so no valid state reaches it.

Regenerating the fixture is deliberate, never a side effect of a test: only when a change of
results is intended (a physics fix, a new default), and say so in the commit message::

    make golden2d                      # or: .venv/bin/python -m tests.golden.make_golden2d

The values are those of this platform's compiled code and math library (x86-64, glibc); on
another platform the test may differ in the last bits and the fixture is regenerated there.
"""

from __future__ import annotations

import copy
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = Path(__file__).resolve().parent / "golden_2d.npz"

#: per-particle arrays of the last snapshot
FIELDS = ("x", "y", "vx", "vy", "rho", "P", "e", "h", "c")
#: series on diag_time and on step
SERIES = ("momentum_x", "momentum_y", "angular_momentum", "kinetic_energy", "internal_energy",
          "abs_momentum", "abs_angular_momentum", "abs_energy", "total_energy", "dt_step")
#: arrays returned by evaluate_rates
RATE_KEYS = ("drho", "dvx", "dvy", "de", "dh", "drho_scheme", "de_scheme", "omega", "P", "c",
             "vsig", "dt_cfl", "h")

SCHEMES = ("m", "n", "v", "traditional")
LAYOUTS = ("equal-mass", "equal-spacing")
INTEGRATORS = ("kdk", "paper")
#: thread counts the test re-computes every entry with (results must not depend on it)
THREADS = (1, 2)

#: coarse spacing of the extruded cases (test1, test2 and test3 span 1.4 or 2 in x)
SPACING = 0.035


# --------------------------------------------------------------------------------------------
# Cases (dictionaries, the study-file format)
# --------------------------------------------------------------------------------------------


def _extruded(name_1d: str, rows: int = 10, spacing: float = SPACING, **over: Any) -> dict[str, Any]:
    """The built-in 1D case extruded in y at a coarse spacing: ``rows`` rows of the first
    region's lattice over the y-period, and the equal-mass mass of that spacing."""
    from pipeline.twod.cases import extrude

    d = extrude(name_1d, width=rows * spacing)
    rho1 = d["regions"][0]["rho"]
    d.update(spacing=spacing, mass=rho1 * spacing ** 2)
    d.update(copy.deepcopy(over))
    return d


def _noh(spacing: float = 0.1) -> dict[str, Any]:
    """Noh's disc (r = 1) at a coarse spacing (about 300 particles), free on every side."""
    from pipeline.twod.cases import BUILTIN

    d = copy.deepcopy(BUILTIN["noh-2d"])
    d.update(spacing=spacing, mass=spacing ** 2)
    return d


def _gas_block(**region: Any) -> dict[str, Any]:
    """A block ``[0, 0.7] x [0, 0.35]`` of ideal gas 5/3 (200 particles at spacing 0.035) with
    walls on every side; ``region`` overrides the block's state."""
    reg = {"shape": "rect", "x0": 0.0, "x1": 0.7, "y0": 0.0, "y1": 0.35, "material": "gas",
           "rho": 1.0, "P": 1.0}
    reg.update(region)
    return {"dimension": 2, "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
            "regions": [reg], "t_end": 0.02, "spacing": SPACING, "mass": SPACING ** 2,
            "boundaries": {s: "wall" for s in ("left", "right", "bottom", "top")}}


def _two_gases(e_right: float) -> dict[str, Any]:
    """Two blocks of ideal gas side by side, free sides, periodic in y; the right one's
    energy ``e_right`` (negative: ``c^2 <= 0`` at the first rates; huge: the forces overflow)."""
    gas = {"shape": "rect", "y0": 0.0, "y1": 0.35, "material": "gas", "rho": 1.0}
    return {"dimension": 2, "materials": {"gas": {"eos": "ideal", "gamma": 5.0 / 3.0}},
            "regions": [dict(gas, x0=0.0, x1=0.35, e=1.0), dict(gas, x0=0.35, x1=0.7, e=e_right)],
            "t_end": 0.02, "spacing": SPACING, "mass": SPACING ** 2, "width": 0.35,
            "boundaries": {"left": "free", "right": "free", "bottom": "periodic", "top": "periodic"}}


#: test1's lattice: its middle layer is 4 times lighter (equal mass: twice the spacing), so its
#: y-period holds 16 rows of the outer layer to stay above 2 q_max h
T1 = {"rows": 16, "spacing": 0.05}

#: test2's lattice: its right state is 10 times lighter (equal mass: sqrt(10) times the spacing)
T2 = {"rows": 24, "spacing": 0.06}


def case_dicts() -> dict[str, dict[str, Any]]:
    """The named case dictionaries the runs use."""
    walls = {"left": "wall", "right": "wall", "bottom": "periodic", "top": "periodic"}
    boxed = {"left": "wall", "right": "wall", "bottom": "wall", "top": "wall"}
    return {
        "test1": _extruded("test1", **T1),                 # free in x, periodic in y
        "test1-walls": _extruded("test1", boundaries=walls, **T1),
        "test1-boxed": _extruded("test1", boundaries=boxed, **T1),
        "test2": _extruded("test2", **T2),
        "test2-periodic": _extruded("test2", boundaries={s: "periodic" for s in ("left", "right", "bottom", "top")}, **T2),
        "test3": _extruded("test3", spacing=0.05, rows=8),
        "noh": _noh(),
        "narrow": _extruded("test2", rows=4),              # period below 2 q_max h
        "into-wall": _gas_block(vx=1.0),                   # a block pushed into the right wall
        "cold": _two_gases(-0.5),
        "hot": _two_gases(1.5e308),
    }


def case(label: str):
    """The 2D case object ``label`` of :func:`case_dicts`."""
    from pipeline.twod.config import case_from_dict

    return case_from_dict(f"golden-{label}", case_dicts()[label])


# --------------------------------------------------------------------------------------------
# Runs and rate evaluations
# --------------------------------------------------------------------------------------------


def _runs() -> dict[str, tuple[str, dict[str, Any]]]:
    """``label -> (case label, run options)``: short runs covering every 2D code path."""
    runs: dict[str, tuple[str, dict[str, Any]]] = {}
    fixed = dict(dt0=2e-3, t_end=0.04, snapshots=3, diag_every=2)
    # the four schemes x both lattice layouts x both integrators, test1 extruded (fixed steps)
    for scheme in SCHEMES:
        for layout in LAYOUTS:
            for integ in INTEGRATORS:
                runs[f"test1-{scheme}-{layout}-{integ}"] = (
                    "test1", dict(scheme=scheme, layout=layout, integrator=integ, **fixed))
    # the traditional scheme's other gradient averages (mean is above)
    for grad in ("hbar", "own"):
        for integ in INTEGRATORS:
            runs[f"test1-traditional-{grad}-{integ}"] = (
                "test1", dict(scheme="traditional", gradient_average=grad, integrator=integ, **fixed))
    # CFL steps (with and without dt_max), every scheme, both integrators
    for scheme in SCHEMES:
        for integ in INTEGRATORS:
            runs[f"test2-{scheme}-cfl-{integ}"] = (
                "test2", dict(scheme=scheme, integrator=integ, timestep="cfl", cfl=0.3, alpha_e=0.5,
                              t_end=0.03, snapshots=3, diag_every=2))
    runs["test2-m-cfl-dtmax"] = ("test2", dict(scheme="m", timestep="cfl", dt_max=1e-3, t_end=0.01,
                                               snapshots=2))
    # boundary kinds: walls in x (periodic y), walls on every side, periodic on every side
    for scheme in ("m", "traditional"):
        for label in ("test1-walls", "test1-boxed"):
            runs[f"{label}-{scheme}"] = (label, dict(scheme=scheme, alpha_e=0.5, **fixed))
    for scheme in ("n", "v"):
        runs[f"test2-periodic-{scheme}-cfl"] = (
            "test2-periodic", dict(scheme=scheme, timestep="cfl", alpha_e=0.5, t_end=0.03, snapshots=2))
    # test3 (polynomial EOS, cm-g-us) with conduction
    for scheme in ("v", "traditional"):
        runs[f"test3-{scheme}"] = ("test3", dict(scheme=scheme, layout="equal-spacing", alpha_e=4.0,
                                                 dt0=2e-3, t_end=0.02, snapshots=2))
    # free on every side: Noh's disc on the lattice and on both centroidal Voronoi layouts
    for layout in ("equal-spacing", "cvt-equal-volume", "cvt-equal-mass"):
        runs[f"noh-m-{layout}"] = ("noh", dict(scheme="m", layout=layout, timestep="cfl", t_end=0.05,
                                               snapshots=3))
    runs["noh-traditional-cvt-equal-mass-paper"] = (
        "noh", dict(scheme="traditional", layout="cvt-equal-mass", integrator="paper", dt0=5e-3,
                    t_end=0.05, snapshots=2))
    # refine 2 and a last step that is not a whole step
    runs["test1-n-refine2-short-last-step"] = ("test1", dict(scheme="n", refine=2, dt0=2e-3, t_end=0.0123,
                                                            snapshots=2))
    # failures, one of each kind a valid state reaches: a large step (rho <= 0, h <= 0,
    # non-finite), a particle through a wall, c^2 <= 0 at the first rates, a period too short,
    # forces that overflow
    large = dict(alpha_p=3.0, t_end=0.4, snapshots=2)
    for label, case_label, scheme, integ, dt0 in (
            ("test1-m-large-dt-kdk", "test1", "m", "kdk", 0.03),                  # rho <= 0
            ("test1-m-large-dt-paper", "test1", "m", "paper", 0.05),              # rho <= 0
            ("test1-m-h-outgrows-period", "test1", "m", "kdk", 0.02),             # period short mid-run
            ("test1-traditional-large-dt-kdk", "test1", "traditional", "kdk", 0.02),  # rho <= 0
            ("test2-traditional-large-dt-kdk", "test2", "traditional", "kdk", 0.03),  # h <= 0
            ("test2-traditional-large-dt-paper", "test2", "traditional", "paper", 0.03)):
        runs[label] = (case_label, dict(scheme=scheme, integrator=integ, dt0=dt0, **large))
    runs["into-wall-large-dt"] = ("into-wall", dict(dt0=0.03, t_end=0.09, snapshots=2))
    runs["cold-gas"] = ("cold", dict(t_end=0.01, dt0=1e-3, snapshots=2))
    runs["narrow-period"] = ("narrow", dict(t_end=0.01, dt0=1e-3, snapshots=2))
    runs["hot-gas"] = ("hot", dict(t_end=0.01, dt0=1e-3, snapshots=2))
    return runs


#: runs re-done as a checkpoint-restart (interrupted after this many snapshots, then resumed)
RESTARTS = {"restart-test2-m-cfl-kdk": ("test2-m-cfl-kdk", 1),
            "restart-test1-traditional-equal-mass-paper": ("test1-traditional-equal-mass-paper", 1)}


def _rates() -> dict[str, tuple[str, dict[str, Any]]]:
    """``label -> (particle set, run options)`` whose rates are kept."""
    out: dict[str, tuple[str, dict[str, Any]]] = {}
    for scheme in SCHEMES:
        for box in ("periodic", "walls", "free"):
            out[f"rates-{box}-{scheme}"] = (box, dict(scheme=scheme, alpha_e=0.5, timestep="cfl"))
    for grad in ("hbar", "own"):
        out[f"rates-walls-traditional-{grad}"] = ("walls", dict(scheme="traditional", gradient_average=grad,
                                                                alpha_e=0.5))
    return out


RUNS = _runs()
#: the fixture's runs use the paper's unlimited mass flux (the default before the run option
#: ``mass_flux`` existed, so their run_ids and arrays are those of the fixture as made then)
PAPER_FLUX = {"mass_flux": "paper"}
RATES = _rates()


def config(label: str):
    """The run configuration of run ``label`` (a run of :data:`RUNS` or :data:`RESTARTS`)."""
    from pipeline.cases import make_run

    name, opts = RUNS[RESTARTS[label][0] if label in RESTARTS else label]
    return make_run(case(name), **{**PAPER_FLUX, **opts})


def _kept(ds) -> dict[str, np.ndarray]:
    out = {k: ds[k].values[-1] for k in FIELDS}
    out["time"] = ds["time"].values
    out["diag_time"] = ds["diag_time"].values
    for k in SERIES:
        out[k] = ds[k].values
    for k in ("status", "failure", "run_id"):
        out[k] = np.array(str(ds.attrs[k]))
    return out


class _Interrupt(Exception):
    pass


def run_arrays(label: str, threads: int = 1) -> dict[str, np.ndarray]:
    """The kept arrays and strings of run ``label`` with ``threads`` threads; a restart is
    interrupted after its snapshot and resumed from the checkpoint it wrote."""
    from pipeline.twod.solver import run_case

    cfg = config(label)
    if label not in RESTARTS:
        return _kept(run_case(cfg, threads=threads, progress=False))
    stop_after = RESTARTS[label][1]
    calls: list[float] = []

    def stop(t: float, t_end: float) -> None:
        calls.append(t)
        if len(calls) == stop_after:
            raise _Interrupt

    with tempfile.TemporaryDirectory(prefix="golden2d-ckpt-") as tmp:
        try:
            run_case(cfg, threads=threads, checkpoint_dir=tmp, checkpoint=True, progress=stop)
        except _Interrupt:
            pass
        else:
            raise AssertionError(f"{label}: the run was not interrupted")
        if not list(Path(tmp).glob("*.ckpt.npz")):
            raise AssertionError(f"{label}: no checkpoint written")
        return _kept(run_case(cfg, threads=threads, checkpoint_dir=tmp, checkpoint=True, progress=False))


def particle_set(kind: str):
    """A jittered 14 x 10 lattice of ideal gas and aluminium with random velocities and
    energies (a fixed seed), in a box with the sides ``kind`` (periodic, walls, free)."""
    from pipeline.config import EOS_CODE, EOS_TABLE_WIDTH
    from pipeline.twod.particles import Box, Particles2D

    rng = np.random.default_rng(20261218)
    nx, ny, dx = 14, 10, 0.05
    xs, ys = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx, indexing="ij")
    x = xs.ravel() + rng.uniform(-0.1, 0.1, nx * ny) * dx
    y = ys.ravel() + rng.uniform(-0.1, 0.1, nx * ny) * dx
    n = x.size
    mat = (x > 0.5 * nx * dx).astype(np.int64)
    rho = np.where(mat == 1, 2.785, 1.0) * rng.uniform(0.95, 1.05, n)
    m = rho * dx * dx * rng.uniform(0.9, 1.1, n)
    kinds = np.array([EOS_CODE["ideal"], EOS_CODE["polynomial"]], dtype=np.int64)
    par = np.zeros((2, EOS_TABLE_WIDTH))
    par[0, 0] = 5.0 / 3.0
    par[1, :6] = (2.785, 0.791, 1.325, 0.8058, 2.03, 2.03)
    sides = {"periodic": ("periodic",) * 4, "walls": ("wall", "wall", "wall", "wall"),
             "free": ("free",) * 4}[kind]
    return Particles2D(x=x, y=y, vx=rng.normal(0, 0.3, n), vy=rng.normal(0, 0.3, n), rho=rho,
                       e=rng.uniform(0.5, 1.5, n), h=1.2 * np.sqrt(m / rho) * rng.uniform(0.9, 1.1, n),
                       m=m, material=mat, mat_kind=kinds, mat_par=par,
                       box=Box(0.0, nx * dx, 0.0, ny * dx, *sides), material_names=("gas", "al"))


def rate_arrays(label: str, threads: int = 1) -> dict[str, np.ndarray]:
    """:func:`pipeline.twod.solver.evaluate_rates` of entry ``label``."""
    from pipeline.config import Numerics
    from pipeline.twod.solver import evaluate_rates

    kind, opts = RATES[label]
    rates = evaluate_rates(particle_set(kind), Numerics(**{**PAPER_FLUX, **opts}), threads=threads)
    return {k: rates[k] for k in RATE_KEYS}


def compute_all(threads: int = 1) -> dict[str, np.ndarray]:
    """Every array of the fixture, keyed ``'<label>/<name>'``."""
    arrays: dict[str, np.ndarray] = {}
    for label in list(RUNS) + list(RESTARTS):
        for k, a in run_arrays(label, threads).items():
            arrays[f"{label}/{k}"] = a
    for label in RATES:
        for k, a in rate_arrays(label, threads).items():
            arrays[f"{label}/{k}"] = a
    return arrays


def main() -> None:
    from pipeline.io import atomic_target
    from pipeline.twod.solver import warmup

    warmup()
    arrays = compute_all()
    with atomic_target(FIXTURE) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    failed = [k.split("/")[0] for k, a in arrays.items() if k.endswith("/status") and str(a) == "failed"]
    print(f"wrote {FIXTURE.relative_to(ROOT)}: {len(arrays)} arrays, {FIXTURE.stat().st_size / 1e6:.2f} MB; "
          f"{len(RUNS) + len(RESTARTS)} runs ({', '.join(failed) or 'none'} failed), {len(RATES)} rate evaluations")
    for k, a in arrays.items():
        if k.endswith("/failure") and str(a):
            print(f"  {k.split('/')[0]}: {a}")


if __name__ == "__main__":
    main()
