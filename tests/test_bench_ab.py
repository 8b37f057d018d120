"""``pipeline bench --ab REV``: the A/B mode's bad input and its alternation (the timing itself
is the benchmark's job, never a test's)."""

import subprocess
import sys

import pytest

from pipeline.benchmarks import ab


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", "bench", *args], capture_output=True, text=True)


def test_unknown_revision_is_a_one_line_error():
    res = _cli("--ab", "no-such-revision-xyz", "--repeats", "1")
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0 and "Traceback" not in res.stderr
    assert "--ab: got 'no-such-revision-xyz'; allowed: a git revision" in res.stderr


def test_unknown_workload_and_workloads_without_ab():
    res = _cli("--ab", "HEAD", "--workloads", "3d-m")
    assert res.returncode == 2 and "workload: got '3d-m'; allowed: 1d-m" in res.stderr
    res = _cli("--workloads", "1d-m")
    assert res.returncode == 2 and "--workloads: only with --ab REV" in res.stderr


def test_alternation_flips_the_order_and_reports_medians():
    """A B, B A, A B, ... after one untimed warm-up each; the ratio is median(B)/median(A)."""
    calls = []
    a_times = iter([9.0, 1.0, 2.0, 3.0])  # warm-up, then three timed runs
    b_times = iter([9.0, 2.0, 4.0, 6.0])

    def run_a(name):
        calls.append("A")
        return next(a_times)

    def run_b(name):
        calls.append("B")
        return next(b_times)

    (row,) = ab.alternate(run_a, run_b, ["w"], repeats=3)
    assert calls == ["A", "B", "A", "B", "B", "A", "A", "B"]
    assert (row["base_s"], row["head_s"]) == (2.0, 4.0)
    assert row["ratio"] == pytest.approx(2.0) and row["pair_ratio"] == pytest.approx(2.0)
