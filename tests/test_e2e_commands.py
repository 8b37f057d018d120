"""Every documented command works as a user types it, through the command line.

- ``pipeline sweep --dry-run`` of every file in ``studies/`` (the directory is listed, so a new
  study is covered the day it is added): exit 0, an estimate and the largest run's memory,
  nothing written.
- ``make -n`` of every ``make`` target the README names (the target exists and its recipe
  expands).
- The README's code blocks that run in seconds, executed as written (``.venv/bin/pipeline`` is
  this interpreter's ``-m pipeline``, ``/tmp/`` a test directory); every other block is listed
  in :data:`NOT_RUN` with the reason, so a new block fails here until it is run or listed.
- The memory guard: a 2D disc of radius 100 at spacing 0.02 (a typo for 1.0: 78 million
  particles) is refused in well under a second, one line, exit 2, nothing written.
- ``--checkpoint-dir`` always checkpoints: a short run given the directory and killed after its
  first snapshot has left a checkpoint, and the same command resumes from it.
"""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _cli_helpers import cli

ROOT = Path(__file__).resolve().parents[1]
STUDIES = sorted(p.name for p in (ROOT / "studies").glob("*.yaml"))


# --------------------------------------------------------------------------------------------
# studies/: every file passes --dry-run
# --------------------------------------------------------------------------------------------


def test_the_studies_directory_is_not_empty():
    assert len(STUDIES) >= 5, STUDIES  # the parametrised test below would pass vacuously


@pytest.mark.parametrize("name", STUDIES)
def test_every_study_passes_dry_run(name, tmp_path, cli_env):
    out = tmp_path / "out"
    r = cli("sweep", f"studies/{name}", "--dry-run", "--out", out, env=cli_env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Traceback" not in r.stderr
    assert re.search(r"^estimated time: \d+:\d\d", r.stdout, re.M), r.stdout
    assert re.search(r"^largest run: [\d,]+ particles", r.stdout, re.M), r.stdout
    assert not out.exists() or not any(out.rglob("*.nc")), "--dry-run wrote a run file"


# --------------------------------------------------------------------------------------------
# make -n of every target the README names
# --------------------------------------------------------------------------------------------


def readme_make_targets() -> list[str]:
    return sorted(set(re.findall(r"`make ([a-z0-9][a-z0-9-]*)`", (ROOT / "README.md").read_text())))


def test_readme_names_the_main_targets():
    assert {"sweep", "test", "sweep2d", "figures2d", "standard"} <= set(readme_make_targets())


@pytest.mark.parametrize("target", readme_make_targets())
def test_make_n_of_every_target_the_readme_names(target, tmp_path):
    r = subprocess.run(["make", "-n", target], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "No rule to make target" not in r.stderr


# --------------------------------------------------------------------------------------------
# The README's code blocks
# --------------------------------------------------------------------------------------------

#: blocks not run, by their first line, with the reason (anything else is run)
NOT_RUN = {
    "make sweep   # set up .venv, run studies/sweep.yaml on a local Dask cluster, aggregate":
        "minutes: make sweep and make test themselves (make -n above checks both expand)",
    "import xarray as xr\nfrom pipeline.aggregate import case_view":
        "needs results/sweep/summary.nc of make sweep; each selection is tested on a small summary in tests/test_aggregate.py",
    ".venv/bin/pipeline sweep studies/sweep.yaml --dry-run                # runs, done, estimated time":
        "starts a scheduler and workers that run until stopped; the dry run is tested above, a sweep on a "
        "separately started scheduler in tests/test_sweep.py",
}


def readme_blocks() -> list[tuple[str, str]]:
    """``(language, text)`` of every fenced block of the README (the layout tree excluded)."""
    text = (ROOT / "README.md").read_text()
    return [(m.group(1), m.group(2)) for m in re.finditer(r"^```(\w+)\n(.*?)^```", text, re.M | re.S)]


def _key(block: str) -> str:
    lines = block.splitlines()
    return "\n".join(lines[:2]) if lines[0].startswith("import xarray as xr") and "case_view" in block else lines[0]


def test_every_readme_code_block_is_run_or_listed_with_a_reason():
    keys = {_key(b) for lang, b in readme_blocks() if lang in ("bash", "python")}
    assert set(NOT_RUN) <= keys, set(NOT_RUN) - keys  # a listed block that no longer exists


def _shell_line(line: str, tmp: Path) -> list[str] | None:
    line = line.split("#")[0].strip()
    if not line:
        return None
    words = line.replace("/tmp/", f"{tmp}/").split()
    assert words[0] == ".venv/bin/pipeline", line
    return [sys.executable, "-m", "pipeline", *words[1:]]


@pytest.mark.slow
def test_the_readme_code_blocks_that_run_in_seconds(tmp_path, cli_env):
    """In the README's order: its ``pipeline`` command lines (each exit 0), the YAML file it
    asks for (``# mycases.yaml``), its Python snippets on the files those commands wrote."""
    ran = 0
    for lang, block in readme_blocks():
        if lang not in ("bash", "python", "yaml") or _key(block) in NOT_RUN:
            continue
        if lang == "yaml":
            first = block.splitlines()[0]
            if first.startswith("# ") and first.endswith(".yaml"):
                (tmp_path / first[2:]).write_text(block)
            continue
        if lang == "python":
            code = block.replace("/tmp/", f"{tmp_path}/")
            r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=cli_env,
                               cwd=tmp_path, timeout=120)
            assert r.returncode == 0, f"{block}\n{r.stderr}"
            ran += 1
            continue
        for line in block.splitlines():
            argv = _shell_line(line, tmp_path)
            if argv is None:
                continue
            r = subprocess.run(argv, capture_output=True, text=True, env=cli_env, cwd=tmp_path, timeout=240)
            assert r.returncode == 0, f"{line}\n{r.stdout}\n{r.stderr}"
            ran += 1
    assert ran >= 8  # the one-run and own-case commands and the Python snippet
    assert (tmp_path / "n.png").is_file() and (tmp_path / "my-sod.png").is_file()


# --------------------------------------------------------------------------------------------
# The memory guard
# --------------------------------------------------------------------------------------------

TYPO = """cases:
  big-disc:
    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.6666666666666667}}
    regions:
      - {shape: disc, cx: 0.0, cy: 0.0, r: 100.0, material: gas, rho: 1.0, P: 1.0e-6, v_radial: -1.0}
    t_end: 0.1
    spacing: 0.02
    mass: 0.0004
    window: {kind: noh, r_max: 0.35}
"""


def test_a_run_too_large_for_the_machine_is_refused_before_it_starts(tmp_path, cli_env):
    """pi 100^2 / 0.02^2 = 78.5 million particles, at the solver's measured bytes per particle
    tens of GiB beyond any limit given here: refused without allocating (well under a second
    of the command's own time once the interpreter is up; 20 s is generous for a loaded
    machine and still far from the minutes a started run would take)."""
    (tmp_path / "c.yaml").write_text(TYPO)
    out = tmp_path / "big.nc"
    t0 = time.monotonic()
    r = cli("run", "big-disc", "--cases", tmp_path / "c.yaml", "--layout", "equal-spacing", "--out", out,
            "--max-memory", "8GiB", env=cli_env, timeout=60)
    elapsed = time.monotonic() - t0
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "78,5" in lines[0] and "particles" in lines[0] and "8 GiB" in lines[0], lines[0]
    assert "--max-memory" in lines[0]
    assert not out.exists() and not list(tmp_path.glob(".*tmp"))
    assert elapsed < 20.0, elapsed
    # without --max-memory the limit is the memory available: 78 million particles exceed it
    # on any machine this test runs on (the estimate is tens of GiB)
    r = cli("run", "big-disc", "--cases", tmp_path / "c.yaml", "--layout", "equal-spacing", "--out", out,
            env=cli_env, timeout=60)
    assert r.returncode == 2 and "available memory" in r.stderr, r.stderr
    # the override: a bigger limit lets the check pass (the run itself is not started here:
    # a dry run of a study with the case shows the memory it would need)
    study = tmp_path / "s.yaml"
    study.write_text("name: big\n" + TYPO + "case: big-disc\nfixed: {layout: equal-spacing}\n")
    r = cli("sweep", study, "--dry-run", "--out", tmp_path / "o", env=cli_env, timeout=60)
    assert r.returncode == 2 and "largest run: 78,5" in r.stdout, r.stdout + r.stderr
    r = cli("sweep", study, "--dry-run", "--out", tmp_path / "o", "--max-memory", "10TiB", env=cli_env, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").rglob("*.nc"))


def test_the_memory_guard_builds_no_particle(monkeypatch, tmp_path):
    """The guard answers from the case alone: with the layouts made to fail, the typo case is
    still refused (by the guard, not by building 78 million particles first)."""
    from pipeline import cases, memory
    from pipeline.config import ConfigError
    from pipeline.study import load_cases
    from pipeline.twod import layouts

    def no_particles(config):
        raise AssertionError("the memory guard built the particles")

    monkeypatch.setattr(layouts, "initial_particles", no_particles)
    (tmp_path / "c.yaml").write_text(TYPO)
    config = cases.make_run("big-disc", load_cases(tmp_path / "c.yaml"), layout="equal-spacing")
    with pytest.raises(ConfigError, match=r"78,5\d\d,\d{3} particles need about"):
        memory.check(config, "8GiB")
    assert memory.check(config, "10TiB") > 8 * 2 ** 30  # tens of GiB: beyond 8 GiB, within 10 TiB


# --------------------------------------------------------------------------------------------
# --checkpoint-dir always checkpoints
# --------------------------------------------------------------------------------------------

#: Noh on a disc of radius 0.5 at spacing 0.025 (about 1,250 particles) to t = 0.3 with 41
#: snapshots: a few seconds, far below the automatic checkpoint threshold of two minutes
CKPT_CASE = """cases:
  noh-ck:
    dimension: 2
    materials: {gas: {eos: ideal, gamma: 1.6666666666666667}}
    regions:
      - {shape: disc, cx: 0.0, cy: 0.0, r: 0.5, material: gas, rho: 1.0, P: 1.0e-6, v_radial: -1.0}
    t_end: 0.3
    spacing: 0.025
    mass: 0.000625
    window: {kind: noh, r_max: 0.2}
"""


@pytest.mark.slow
def test_checkpoint_dir_always_checkpoints_and_a_killed_run_resumes(tmp_path, cli_env):
    """The run is killed (SIGKILL) as soon as its checkpoint appears, i.e. after its first
    snapshot: the file is there (before issue 16 a run estimated under two minutes wrote none),
    and the same command resumes from it (``resumed_at`` > 0; NaN for a run from t = 0) to the same final state as a run
    without interruption (the checkpoint restart is bit-identical, tests/test_sph2d_solver.py)."""
    (tmp_path / "c.yaml").write_text(CKPT_CASE)
    ck = tmp_path / "ck"
    args = ["run", "noh-ck", "--cases", tmp_path / "c.yaml", "--layout", "equal-spacing", "--timestep", "cfl",
            "--snapshots", "41", "--threads", "1", "--checkpoint-dir", ck]
    proc = subprocess.Popen([sys.executable, "-m", "pipeline", *map(str, args), "--out", tmp_path / "a.nc"],
                            env=cli_env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 180
        while not list(ck.glob("*.ckpt.npz")) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert list(ck.glob("*.ckpt.npz")), f"no checkpoint written: {proc.poll()} {proc.stderr.read() if proc.poll() is not None else ''}"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run finished before it was killed: make it longer"
    assert not (tmp_path / "a.nc").exists()
    r = cli(*args, "--out", tmp_path / "a.nc", env=cli_env)
    assert r.returncode == 0, r.stderr
    assert not list(ck.glob("*.ckpt.npz"))  # removed on completion
    import numpy as np
    import xarray as xr

    whole = cli(*args[:-2], "--out", tmp_path / "b.nc", env=cli_env)
    assert whole.returncode == 0, whole.stderr
    with xr.open_dataset(tmp_path / "a.nc") as a, xr.open_dataset(tmp_path / "b.nc") as b:
        assert float(a.attrs["resumed_at"]) > 0.0 and math.isnan(float(b.attrs["resumed_at"]))
        for k in ("x", "y", "vx", "vy", "rho", "e"):
            assert np.array_equal(a[k].values, b[k].values), k
