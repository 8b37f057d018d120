"""The golden fixture: final arrays of short runs and the smoke study's summary, bit for bit.

``tests/golden/golden_1d.npz`` holds, for every entry of :data:`RUNS`, the last snapshot of the
Run dataset (``x, v, rho, P, e, h, c``), its snapshot times, the conservation series on
``diag_time``, ``status``, ``failure`` and ``run_id``; for every entry of :data:`RATES`, the
arrays of :func:`pipeline.oned.solver.evaluate_rates` at a case's initial state; and every numeric
variable and coordinate of the ``summary.nc`` of ``studies/smoke.yaml`` (its wall times
excepted) with its ``run_id`` and ``status`` strings. ``tests/test_golden.py`` re-computes them
and asserts bit-identity, so that a refactor of the Numba layer or the solver proves it changes
no result.

Regenerating the fixture is deliberate, never a side effect of a test: only when a change of
results is intended (a physics fix, a new default), and say so in the commit message::

    make golden                        # or: .venv/bin/python -m tests.golden.make_golden

The values are those of this platform's compiled code and math library (x86-64, glibc); on
another platform the test may differ in the last bits and the fixture is regenerated there.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = Path(__file__).resolve().parent / "golden_1d.npz"

#: per-particle arrays of the last snapshot
FIELDS = ("x", "v", "rho", "P", "e", "h", "c")
#: series on diag_time
SERIES = ("momentum", "abs_momentum", "kinetic_energy", "internal_energy", "abs_energy", "total_energy")
#: arrays returned by evaluate_rates
RATE_KEYS = ("drho", "dv", "de", "dh", "P", "c", "omega", "drho_scheme", "de_scheme", "h")

SCHEMES = ("m", "n", "v", "traditional")
LAYOUTS = ("equal-mass", "equal-spacing")
INTEGRATORS = ("kdk", "paper")


def _tear_case():
    """Aluminium (test3's EOS) torn apart at 1 cm/us: tension until ``c^2 <= 0``."""
    from pipeline import cases
    from pipeline.config import Case, Region

    al = cases.get("test3").materials[0]
    regions = (Region(0.0, 0.5, al.name, 2.785, v=-1.0, e=0.0), Region(0.5, 1.0, al.name, 2.785, v=1.0, e=0.0))
    return Case(name="tear", materials=(al,), regions=regions, t_end=0.01, spacing=0.0025, mass=0.0025 * 2.785)


def _cold_case():
    """Ideal gas with a negative energy on the right: ``c^2 <= 0`` at the first rates."""
    from pipeline.config import Case, Material, Region

    gas = Material("gas", "ideal", (("gamma", 5.0 / 3.0),))
    regions = (Region(0.0, 0.5, "gas", 1.0, e=1.0), Region(0.5, 1.0, "gas", 1.0, e=-0.5))
    return Case(name="cold", materials=(gas,), regions=regions, t_end=0.01, spacing=0.01, mass=0.01)


def _runs() -> dict[str, tuple[str, dict[str, Any]]]:
    """``label -> (case, run options)``: short runs covering every code path of the 1D solver."""
    runs: dict[str, tuple[str, dict[str, Any]]] = {}
    # the four schemes x both layouts x both integrators, test1 to t = 0.02 (200 steps)
    for scheme in SCHEMES:
        for layout in LAYOUTS:
            for integ in INTEGRATORS:
                runs[f"test1-{scheme}-{layout}-{integ}"] = (
                    "test1", dict(scheme=scheme, layout=layout, integrator=integ, t_end=0.02))
    # the traditional scheme's other two gradient averages (mean is above)
    for grad in ("hbar", "own"):
        for layout in LAYOUTS:
            runs[f"test1-traditional-{grad}-{layout}"] = (
                "test1", dict(scheme="traditional", gradient_average=grad, layout=layout, t_end=0.02))
    runs["test1-traditional-hbar-paper"] = (
        "test1", dict(scheme="traditional", gradient_average="hbar", integrator="paper", t_end=0.02))
    # test2 (ideal gas) and test3 (polynomial EOS), conduction on, a couple of schemes each
    for scheme in ("m", "v", "traditional"):
        for layout in LAYOUTS:
            runs[f"test2-{scheme}-{layout}"] = (
                "test2", dict(scheme=scheme, layout=layout, alpha_e=0.5, t_end=0.02))
    runs["test2-price-n-equal-mass-paper"] = (
        "test2-price", dict(scheme="n", layout="equal-mass", integrator="paper", t_end=0.02))
    for scheme in ("n", "traditional"):
        runs[f"test3-{scheme}-equal-spacing"] = (
            "test3", dict(scheme=scheme, layout="equal-spacing", alpha_e=4.0, t_end=0.02))
    runs["test3-m-equal-mass-paper"] = (
        "test3", dict(scheme="m", layout="equal-mass", integrator="paper", t_end=0.02))
    # other settings: another Mach ratio, refine 2, viscosity off, three snapshots, and an end
    # time that is not a whole number of steps (the shortened last step)
    runs["test1-n-mach0.5-refine2"] = (
        "test1", dict(scheme="n", layout="equal-spacing", mach_ratio=0.5, refine=2, t_end=0.01,
                      snapshots=3))
    runs["test1-v-short-last-step"] = (
        "test1", dict(scheme="v", layout="equal-mass", alpha_p=0.0, alpha_e=0.2, t_end=0.01234))
    # runs that fail, one of each kernel status: particles overtaking at the contact (test2
    # without dissipation), c^2 <= 0 at the first rates (cold gas) and mid-run (aluminium torn
    # apart), rho <= 0 (kdk: in the predicted state) and h <= 0 (traditional) at a large dt
    for integ in INTEGRATORS:
        runs[f"test2-m-blowup-{integ}"] = (
            "test2", dict(scheme="m", layout="equal-spacing", alpha_p=0.0, alpha_v=0.0,
                          integrator=integ, t_end=0.01))
        runs[f"tear-{integ}"] = (_tear_case(), dict(integrator=integ, t_end=0.01))
        for scheme in ("m", "traditional"):
            runs[f"test1-{scheme}-large-dt-{integ}"] = (
                "test1", dict(scheme=scheme, integrator=integ, dt0=1e-3, alpha_p=3.0, t_end=0.02))
    runs["cold-gas"] = (_cold_case(), dict(t_end=0.01))
    return runs


def _rates() -> dict[str, tuple[str, dict[str, Any]]]:
    """``label -> (case, run options)`` whose rates at the initial state are kept."""
    out: dict[str, tuple[str, dict[str, Any]]] = {}
    for scheme in SCHEMES:
        out[f"rates-test3-{scheme}"] = ("test3", dict(scheme=scheme, layout="equal-spacing", alpha_e=4.0))
        out[f"rates-test2-{scheme}"] = ("test2", dict(scheme=scheme, layout="equal-mass", alpha_e=0.5))
    for grad in ("hbar", "own"):
        out[f"rates-test1-traditional-{grad}"] = (
            "test1", dict(scheme="traditional", gradient_average=grad, layout="equal-mass"))
    return out


RUNS = _runs()
RATES = _rates()
#: the fixture's runs use the paper's unlimited mass flux (the default before the run option
#: ``mass_flux`` existed, so their run_ids and arrays are those of the fixture as made then)
PAPER_FLUX = {"mass_flux": "paper"}
SMOKE = ROOT / "studies" / "smoke.yaml"


def run_arrays(case, options: dict[str, Any]) -> dict[str, np.ndarray]:
    """The kept arrays and strings of one run."""
    from pipeline.cases import make_run
    from pipeline.oned.solver import run_case

    ds = run_case(make_run(case, **{**PAPER_FLUX, **options}), progress=False)
    out = {k: ds[k].values[-1] for k in FIELDS}
    out["time"] = ds["time"].values
    out["diag_time"] = ds["diag_time"].values
    for k in SERIES:
        out[k] = ds[k].values
    for k in ("status", "failure", "run_id"):
        out[k] = np.array(str(ds.attrs[k]))
    return out


def rate_arrays(case: str, options: dict[str, Any]) -> dict[str, np.ndarray]:
    """:func:`pipeline.oned.solver.evaluate_rates` at the case's initial state."""
    from pipeline.cases import make_run
    from pipeline.oned.solver import evaluate_rates, initial_particles

    cfg = make_run(case, **{**PAPER_FLUX, **options})
    rates = evaluate_rates(cfg, initial_particles(cfg))
    return {k: rates[k] for k in RATE_KEYS}


def smoke_summary() -> dict[str, np.ndarray]:
    """The smoke study run and aggregated in this process (no Dask cluster), in a temporary
    directory: every numeric variable and coordinate of the summary except its wall times, and
    the ``run_id`` and ``status`` strings."""
    from pipeline import aggregate, sweep
    from pipeline.study import load_study

    study = load_study(SMOKE)
    with tempfile.TemporaryDirectory(prefix="golden-smoke-") as tmp:
        out = Path(tmp)
        sweep.prepare_directory(study, out)
        for spec in study.runs():
            sweep.execute_run(spec.config.to_json(), spec.run_id, str(sweep.run_path(out, spec.run_id)))
        summary = aggregate.aggregate(out, figures=False).summary.load()
    kept: dict[str, np.ndarray] = {}
    for name, var in {**summary.coords, **summary.data_vars}.items():
        if name in ("run_id", "status"):
            kept[name] = np.asarray(var.values, dtype=str)
        elif np.issubdtype(var.dtype, np.number) and name != "wall_time_s":
            kept[name] = var.values
    return kept


def compute_all() -> dict[str, np.ndarray]:
    """Every array of the fixture, keyed ``'<label>/<name>'`` (the summary under ``smoke/``)."""
    arrays: dict[str, np.ndarray] = {}
    for label, (case, opts) in RUNS.items():
        for k, a in run_arrays(case, opts).items():
            arrays[f"{label}/{k}"] = a
    for label, (case, opts) in RATES.items():
        for k, a in rate_arrays(case, opts).items():
            arrays[f"{label}/{k}"] = a
    for k, a in smoke_summary().items():
        arrays[f"smoke/{k}"] = a
    return arrays


def main() -> None:
    from pipeline.io import atomic_target

    arrays = compute_all()
    with atomic_target(FIXTURE) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    failed = [k.split("/")[0] for k, a in arrays.items() if k.endswith("/status") and str(a) == "failed"]
    print(f"wrote {FIXTURE.relative_to(ROOT)}: {len(arrays)} arrays, {FIXTURE.stat().st_size / 1e6:.2f} MB; "
          f"{len(RUNS)} runs ({', '.join(failed) or 'none'} failed), {len(RATES)} rate evaluations, smoke summary")


if __name__ == "__main__":
    main()
