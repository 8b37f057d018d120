"""``pipeline exact``: the Exact dataset on disk, the event table, and one-line errors (exit 2,
nothing written). Runs the real dispatcher (pipeline.cli.main) in-process."""

from __future__ import annotations

import json
import math

import pytest
import xarray as xr

from pipeline import cli
from pipeline.exact import valid_until
from pipeline.cases import make_run


@pytest.fixture
def run_cli(monkeypatch, tmp_path, capsys):
    monkeypatch.chdir(tmp_path)

    def call(*argv):
        code = cli.main(["exact", *argv])
        out, err = capsys.readouterr()
        return code, out, err

    return call


def files(tmp_path):
    return sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*") if p.is_file())


def test_default_output(run_cli, tmp_path):
    code, out, err = run_cli("test1")
    assert code == 0 and err == ""
    path = tmp_path / "results" / "exact" / "test1-t0.4.nc"
    assert path.is_file() and out.startswith(str(path.relative_to(tmp_path)))
    with xr.open_dataset(path) as ds:
        assert ds.sizes["x"] == 5601
        assert ds.attrs["case"] == "test1" and ds.attrs["t"] == 0.4
        # free ends follow the material: the projectile's end moved with v = 1 to x = 0.4
        assert float(ds.x[0]) == pytest.approx(0.4, rel=1e-14) and float(ds.x[-1]) == 1.4
        kinds = [w["kind"] for w in json.loads(ds.attrs["waves"])]
        assert kinds.count("shock") == 2 and kinds.count("rarefaction") == 1
        # the middle layer is shocked: P > 0 just behind the transmitted shock, 0 ahead
        assert float(ds.P.max()) > 0.6 and float(ds.P.min()) == 0.0


def test_mach_ratio_sets_default_time_and_name(run_cli, tmp_path):
    code, out, _ = run_cli("test1", "--mach-ratio", "0.5", "--points", "101")
    assert code == 0
    path = tmp_path / "results" / "exact" / "test1-Ma0.5-t0.3.nc"
    with xr.open_dataset(path) as ds:
        assert ds.attrs["t"] == 0.3 and ds.sizes["x"] == 101
        cfg = json.loads(ds.attrs["case_def"])
        assert cfg["materials"]["middle"]["Ma"] == 0.5


def test_explicit_out_and_time(run_cli, tmp_path):
    code, _, _ = run_cli("test3", "--t", "0.25", "--out", "sub/x.nc")
    assert code == 0
    with xr.open_dataset(tmp_path / "sub" / "x.nc") as ds:
        assert ds.attrs["t"] == 0.25 and ds.attrs["valid_until"] > 0.5


def test_events_table(run_cli, tmp_path):
    code, out, err = run_cli("test1", "--events")
    assert code == 0 and err == "" and files(tmp_path) == []
    lines = out.splitlines()
    assert "riemann" in lines[1] and "0.6" in lines[1]
    assert any("0.156155" in ln and "contact (material line from x = 0.8)" in ln for ln in lines)
    vu = valid_until(make_run("test1").case)
    assert lines[-1].startswith(f"valid_until = {vu:.9g}")
    # the impact's left shock reflects from the projectile's free end (t = 0.4685), then the
    # reflected rarefaction meets the one from x = 0.8: the first interaction without a closed form
    assert any("reflection" in ln and "left free end" in ln and "0.468466" in ln for ln in lines)
    assert any("unsolved" in ln and "rarefaction meets another wave" in ln for ln in lines)


@pytest.mark.parametrize("argv,needle", [
    (("nope",), "case: got 'nope'"),
    (("test1", "--t", "0.6"), "valid_until = 0.556"),
    (("test1", "--t", "nan"), "--t"),
    (("test1", "--points", "1"), "--points"),
    (("test1", "--mach-ratio", "-1"), "mach_ratio"),
    (("test2", "--mach-ratio", "2"), "no material with a Mach number"),
    (("test1", "--out", "/proc/forbidden/x.nc"), "cannot write"),
])
def test_bad_input_one_line_exit_2_nothing_written(run_cli, tmp_path, argv, needle):
    code, out, err = run_cli(*argv)
    assert code == 2
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err
    assert files(tmp_path) == []


def test_argparse_errors_are_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as ex:
        cli.main(["exact", "test1", "--points", "many"])
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--points" in err
    assert files(tmp_path) == []


def test_valid_until_reported_in_file(run_cli, tmp_path):
    run_cli("test2", "--out", "t2.nc")
    with xr.open_dataset(tmp_path / "t2.nc") as ds:
        vu = float(ds.attrs["valid_until"])
    assert math.isfinite(vu) and vu == pytest.approx(valid_until(make_run("test2").case), rel=1e-15)
