"""Elastic-plastic strength in the 2D solver (docs/equations.md, strength in two dimensions):
conservation of the pair forces, the normalised velocity gradient, Hooke's law with the Jaumann
terms, the von Mises return, energy at the integrator's order, thread-count invariance, and the
uniaxial-strain slab against the 1D solver (pipeline/sph2d/strength.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline import cases
from pipeline.config import SCHEMES, Numerics
from pipeline.sph2d import strength as st2
from pipeline.twod.solver import evaluate_rates, run_case, run_particles, sample_particles

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_strength import G, Y, plates, run  # noqa: E402  (the 1D plates of the same solid)


def solid_sample(seed=0, boundary="free", yield_stress=1e9):
    """:func:`sample_particles` (ideal gas | aluminium, random velocities and densities) with
    both materials given strength (different G) and a random deviatoric stress."""
    p = sample_particles(seed, boundary)
    rng = np.random.default_rng(seed + 100)
    p.str_model = np.array([1, 1])
    p.str_par = np.array([[0.3, yield_stress], [0.5, yield_stress]])
    p.sxx, p.sxy, p.syy = (rng.normal(0.0, 0.2, p.n) for _ in range(3))
    return p


@pytest.mark.parametrize("scheme", SCHEMES)
def test_forces_conserve_momentum_angular_momentum_and_energy(scheme):
    """With a random two-material state and random deviatoric stress (free sides): sum m_i dv_i
    = 0, sum r_i x m_i dv_i = 0 and sum m_i (v_i . dv_i + de_i) = 0, each relative to the sum
    of the magnitudes of its terms, to round-off (1e-14: ~100 ulp over 120 particles; measured
    below 2e-16). The torque vanishes only because the gradient is normalised (T_i N_i = V_i S_i
    symmetric): an unnormalised one leaves ~1e-2 here."""
    p = solid_sample(1)
    r = evaluate_rates(p, Numerics(scheme=scheme, alpha_e=0.5), threads=1)
    fx, fy = p.m * r["dvx"], p.m * r["dvy"]
    assert abs(fx.sum()) + abs(fy.sum()) <= 1e-14 * (np.abs(fx).sum() + np.abs(fy).sum())
    tq = p.x * fy - p.y * fx
    assert abs(tq.sum()) <= 1e-14 * (np.abs(p.x * fy).sum() + np.abs(p.y * fx).sum())
    pw = p.m * (p.vx * r["dvx"] + p.vy * r["dvy"] + r["de"])
    assert abs(pw.sum()) <= 1e-14 * np.abs(pw).sum()
    # and the deviatoric part is really there: the fluid's accelerations differ by O(1)
    p0 = sample_particles(1, "free")
    r0 = evaluate_rates(p0, Numerics(scheme=scheme, alpha_e=0.5), threads=1)
    assert np.max(np.abs(r["dvx"] - r0["dvx"])) > 0.1 * np.max(np.abs(r0["dvx"]))


@pytest.mark.parametrize("scheme", ["m", "v"])
def test_linear_velocity_field_is_differentiated_exactly(scheme):
    """v = A r (A random): the normalised gradient L_i = K_i N_i^{-1} is A at every particle,
    the free surface included, to round-off (1e-10 of |A|: N_i's condition is at most ~10 on
    this jittered lattice); Hooke then gives dS = 2G (D - tr D/3) + W S - S W exactly."""
    p = solid_sample(2)
    A = np.array([[0.3, -0.7], [0.4, 0.1]])
    p.vx[:] = A[0, 0] * p.x + A[0, 1] * p.y
    p.vy[:] = A[1, 0] * p.x + A[1, 1] * p.y
    r = evaluate_rates(p, Numerics(scheme=scheme), threads=1)
    for k, a in (("lxx", A[0, 0]), ("lxy", A[0, 1]), ("lyx", A[1, 0]), ("lyy", A[1, 1])):
        np.testing.assert_allclose(r[k], a, rtol=0, atol=1e-10)
    D = 0.5 * (A + A.T)
    W = 0.5 * (A - A.T)
    g = np.where(p.material == 0, 0.3, 0.5)
    for i in (0, 57, 119):
        S = np.array([[p.sxx[i], p.sxy[i]], [p.sxy[i], p.syy[i]]])
        dS = 2 * g[i] * (D - np.trace(D) / 3 * np.eye(2)) + W @ S - S @ W
        got = np.array([[r["dSxx"][i], r["dSxy"][i]], [r["dSxy"][i], r["dSyy"][i]]])
        np.testing.assert_allclose(got, dS, rtol=0, atol=1e-10)


def test_rigid_rotation_only_rotates_the_stress():
    """A rigid rotation v = w x r has no strain rate: dS/dt = W S - S W (the Jaumann terms),
    which keeps J2 (d J2/dt = S : dS = 0 to round-off)."""
    p = solid_sample(3)
    w = 0.8
    p.vx[:] = -w * p.y
    p.vy[:] = w * p.x
    r = evaluate_rates(p, Numerics(scheme="m"), threads=1)
    szz = -(p.sxx + p.syy)
    dj2 = p.sxx * r["dSxx"] + p.syy * r["dSyy"] - szz * (r["dSxx"] + r["dSyy"]) + 2 * p.sxy * r["dSxy"]
    scale = np.abs(p.sxx * r["dSxx"]).max()
    assert scale > 1e-3
    np.testing.assert_allclose(dj2, 0.0, atol=1e-10 * scale)


def test_radial_return_keeps_the_yield_surface():
    """The kick's return: a trial deviator beyond sqrt(3 J2) = Y is scaled onto it (direction
    kept, sqrt(3 J2) = Y to round-off: 1e-14) and eps_p grows by (sqrt(3 J2) - Y)/(3G); inside,
    nothing changes."""
    rng = np.random.default_rng(7)
    n = 200
    s = [rng.normal(0.0, 0.005, n) for _ in range(3)]
    ss = st2.new_stress(np.array([1]), np.array([[0.3, 0.01] + [0.0] * 4]), *(a.copy() for a in s),
                        np.zeros(n))
    st2.kick_stress(ss, np.zeros(n, dtype=np.int64), np.zeros(n), 1.0, False)
    seq0 = np.sqrt(3 * np.array([st2.j2_plane(*t) for t in zip(*s)]))
    seq = np.sqrt(3 * np.array([st2.j2_plane(a, b, c) for a, b, c in zip(ss.sxx, ss.sxy, ss.syy)]))
    out = seq0 > 0.01
    assert out.sum() > 20 and (~out).sum() > 20
    np.testing.assert_allclose(seq[out], 0.01, rtol=1e-14)
    np.testing.assert_array_equal(ss.sxx[~out], s[0][~out])
    np.testing.assert_allclose(ss.sxy[out] / s[1][out], 0.01 / seq0[out], rtol=1e-14)
    np.testing.assert_allclose(ss.eps_p, np.where(out, (seq0 - 0.01) / 0.9, 0.0), rtol=1e-14)


def _slab(n_half=25, rows=8, **plate_opts):
    """The 1D plates of tests/test_strength.py as a periodic-in-y slab of ``rows`` rows."""
    c1 = plates(n_half=n_half, **plate_opts)
    dx = c1["spacing"]
    width = rows * dx
    regions = [{"shape": "rect", "x0": r["x0"], "x1": r["x1"], "y0": 0.0, "y1": width,
                "material": "solid", "rho": 2.79, "P": 0.0, "vx": r["v"], "vy": 0.0}
               for r in c1["regions"]]
    c2 = {"dimension": 2, "description": "slab", "units": "cm-g-us", "materials": c1["materials"],
          "regions": regions, "t_end": c1["t_end"], "spacing": dx, "mass": 2.79 * dx * dx,
          "width": width, "boundaries": {"left": "free", "right": "free", "bottom": "periodic",
                                         "top": "periodic"}}
    return c1, c2


def test_uniaxial_slab_matches_the_1d_solver():
    """The ep-piston plates (elastic precursor, plastic shock, yield plateau) as a 2D slab
    periodic in y agree with the 1D solver at the same spacing: at t = 0.4 the velocity,
    S_xx and P profiles differ by at most 5% of their largest value anywhere (the fronts:
    measured 1%, 3%, 1%) and by 1% in the mean (measured 0.4%, 0.9%, 0.3%); S_yy = -S_xx/2,
    S_xy = 0, and sqrt(3 J2) <= Y at every snapshot; momentum and angular momentum to
    round-off."""
    c1, c2 = _slab()
    d1 = run(c1, scheme="m").isel(time=-1)
    d2 = run_case(cases.make_run("q", extra={"q": c2}, scheme="m"), threads=1, progress=False)
    assert d2.attrs["status"] == "ok", d2.attrs["failure"]
    last = d2.isel(time=-1)
    o1, o2 = np.argsort(d1.x.values), np.argsort(last.x.values)
    x1 = d1.x.values[o1]
    for n1, n2 in (("v", "vx"), ("sxx", "sxx"), ("P", "P")):
        f1 = d1[n1].values[o1]
        f2 = np.interp(x1, last.x.values[o2], last[n2].values[o2])
        big = np.abs(f1).max()
        assert np.abs(f1 - f2).max() <= 0.05 * big, n1
        assert np.mean(np.abs(f1 - f2)) <= 0.01 * big, n1
    yielded = np.abs(last.sxx.values) > 1e-6
    np.testing.assert_allclose(last.syy.values[yielded] / last.sxx.values[yielded], -0.5, atol=1e-9)
    assert np.abs(d2.sxy.values).max() <= 1e-12 * np.abs(d2.sxx.values).max()
    assert d2.von_mises.values.max() <= Y * (1 + 1e-12)
    assert d2.eps_p.values.max() > 0  # the plastic shock is there
    for k, scale in (("momentum_x", "abs_momentum"), ("angular_momentum", "abs_angular_momentum")):
        s = d2[k].values
        assert np.abs(s - s[0]).max() <= 1e-12 * d2[scale].values.max(), k


def _energy_error(dt):
    p = solid_sample(4, yield_stress=1e9)  # elastic: the return does not cut the smooth path
    num = Numerics(scheme="m", alpha_e=0.5, dt0=dt, snapshots=2, integrator="kdk")
    ds = run_particles(p, num, 0.02, threads=1, progress=False)
    e = ds.total_energy.values
    return abs(e[-1] - e[0]) / ds.abs_energy.values.max()


def test_energy_with_stress_work_converges_at_second_order():
    """kdk with the stress kicked beside the state: the total energy (kinetic + internal with
    the stress work) drifts as dt^2: halving dt divides the drift by 4 (accepted 3 to 5)."""
    e1, e2 = _energy_error(2e-4), _energy_error(1e-4)
    assert e1 > 1e-12
    assert 3.0 <= e1 / e2 <= 5.0, (e1, e2)


def test_results_do_not_depend_on_the_thread_count():
    """The strength passes sum over each row in its fixed order: 1 and 2 threads give the same
    bits (a yielding state: the return is exercised too)."""
    p = solid_sample(5, yield_stress=0.15)
    num = Numerics(scheme="n", alpha_e=0.5, dt0=1e-4, snapshots=2)
    a, b = (run_particles(p, num, 5e-3, threads=t, progress=False) for t in (1, 2))
    assert a.eps_p.values.max() > 0
    for k in ("x", "vx", "e", "sxx", "sxy", "syy", "eps_p"):
        np.testing.assert_array_equal(a[k].values, b[k].values)


def test_cli_runs_a_2d_case_with_strength_and_show_maps_it(cli_env, tmp_path):
    """``pipeline run --cases FILE`` runs the slab with strength; the file has the 2D strength
    variables with units; ``pipeline show`` writes the figure whose von Mises and eps_p maps are
    the dataset's; ``--artificial-stress`` reaches the 2D run."""
    import subprocess

    import xarray as xr
    import yaml

    from pipeline.figures.run import run_figure

    _, c2 = _slab(n_half=10, rows=8)  # the y period must exceed 2 q_max h = 7.2 spacings
    c2["t_end"] = 0.1
    (tmp_path / "cases.yaml").write_text(yaml.safe_dump({"cases": {"slab": c2}}))
    base = [sys.executable, "-m", "pipeline"]
    out = tmp_path / "slab.nc"
    proc = subprocess.run(base + ["run", "slab", "--cases", "cases.yaml", "--threads", "1",
                                  "--snapshots", "2", "--out", str(out)],
                          env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    with xr.open_dataset(out) as ds:
        ds = ds.load()
    for k in ("sxx", "sxy", "syy", "von_mises"):
        assert ds[k].attrs["units"] == "Mbar", k
    assert ds["eps_p"].attrs["units"] == "1"
    assert ds.von_mises.values.max() > 0.5 * Y
    drawn = run_figure(ds)
    for q in ("von_mises", "eps_p"):
        np.testing.assert_array_equal(np.asarray(drawn.artists[f"map_{q}"].get_array()),
                                      ds[q].isel(time=-1).values)
    proc = subprocess.run(base + ["show", str(out), "--out", str(tmp_path / "slab.png")],
                          env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "slab.png").read_bytes()[:4] == b"\x89PNG"
    art = tmp_path / "art.nc"
    proc = subprocess.run(base + ["run", "slab", "--cases", "cases.yaml", "--artificial-stress", "0.3",
                                  "--threads", "1", "--snapshots", "2", "--out", str(art)],
                          env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    from pipeline.config import RunConfig
    with xr.open_dataset(art) as da:
        # the run took the option (its effect on the forces: the tests above; the slab is in
        # compression until its free ends' release waves meet, after t_end)
        assert RunConfig.from_json(da.attrs["config"]).numerics.artificial_stress == 0.3
        assert da.attrs["status"] == "ok"


def test_artificial_stress_tensor_is_the_tensile_part_in_principal_axes():
    """Gray, Monaghan and Swift (2001): sigma with principal stresses (s1 > 0 > s2) along
    axes rotated by theta gives R = eps s1/rho^2 e1 e1^T (the compressive axis gets nothing);
    a fully compressive state gives R = 0."""
    th, s1, s2, eps, rho = 0.37, 2.0, -3.0, 0.3, 1.5
    e1, e2 = np.array([np.cos(th), np.sin(th)]), np.array([-np.sin(th), np.cos(th)])
    sig = s1 * np.outer(e1, e1) + s2 * np.outer(e2, e2)
    rxx, rxy, ryy = st2.artificial_tensor(eps, rho, sig[0, 0], sig[0, 1], sig[1, 1])
    want = eps * s1 / rho ** 2 * np.outer(e1, e1)
    np.testing.assert_allclose([[rxx, rxy], [rxy, ryy]], want, rtol=0, atol=1e-15)
    assert st2.artificial_tensor(eps, rho, -1.0, 0.2, -2.0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("scheme", ["m", "n", "v", "traditional"])
def test_artificial_stress_conserves_momentum_and_energy(scheme):
    """With the artificial stress on a tensile random state, linear momentum and energy stay
    conserved to round-off (1e-14 as above; its work on i and j is the pair's power). Its pair
    force (R_i + R_j) r_ij is not central: the angular momentum is not conserved by it
    (measured 1e-4 of the torques' scale here), as in Gray, Monaghan and Swift's form. It
    changes the accelerations (by 30% here), and ``artificial_stress = 0`` (the default) is off."""
    p = solid_sample(1)
    p.sxx = np.abs(p.sxx) + 2.0
    r0 = evaluate_rates(p, Numerics(scheme=scheme, alpha_e=0.5), threads=1)
    r = evaluate_rates(p, Numerics(scheme=scheme, alpha_e=0.5, artificial_stress=0.3), threads=1)
    fx, fy = p.m * r["dvx"], p.m * r["dvy"]
    assert abs(fx.sum()) + abs(fy.sum()) <= 1e-14 * (np.abs(fx).sum() + np.abs(fy).sum())
    pw = p.m * (p.vx * r["dvx"] + p.vy * r["dvy"] + r["de"])
    assert abs(pw.sum()) <= 1e-14 * np.abs(pw).sum()
    assert np.max(np.abs(r["dvx"] - r0["dvx"])) > 0.05 * np.max(np.abs(r0["dvx"]))
