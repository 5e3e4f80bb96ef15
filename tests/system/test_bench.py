"""Smoke run of the benchmarks (no timing is asserted: benchmarks are not timed tests), the
JSON contract, the agreement of ours and every peer, and the bench command's checkout lookup."""

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from regen_suspension.cli import bench, main

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow  # the benchmark suite's smoke run (--quick: its smallest sizes)
# Agreement of ours and the peer each task must reach (correctness, not speed).
AGREEMENT = {
    "frf": 1e-10,
    "frf_45_outputs": 1e-10,
    "random_road_metrics": 1e-9,
    "newmark": 1e-12,
    "reference_integration": 1e-6,  # the peer, DOP853 at rtol 1e-9, is the less accurate one
    "nonlinear_bump": 1e-6,
    "drive_udds_nonlinear": 1e-4,  # --quick: the first 25 s of the cycle
    "mmr_sine": 1e-6,
    "batch_matrices": 1e-13,
    "derive_n4": 1e-12,
    "optimize_vs_sweep": 1e-2,  # --quick: the sweep stops within 1 % of the optimum
}


def test_quick_run_json_contract():
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--quick", "--json"],
        cwd=REPO,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    results = json.loads(proc.stdout)
    assert [r["name"] for r in results] == list(AGREEMENT)
    for r in results:
        assert {"name", "ours_s", "peer_s", "ratio", "max_rel_error"} <= set(r)
        assert r["ours_s"] > 0 and r["peer_s"] > 0
        assert math.isclose(r["ratio"], r["peer_s"] / r["ours_s"], rel_tol=1e-12)
        assert r["max_rel_error"] <= AGREEMENT[r["name"]], r
    reference = next(r for r in results if r["name"] == "reference_integration")
    assert reference["ours_error_vs_accurate"] < 1e-10


def test_bench_command_runs_one_task(monkeypatch, capfd):
    monkeypatch.chdir(REPO)
    assert main(["bench", "--quick", "--json", "--only", "newmark"]) == 0
    (result,) = json.loads(capfd.readouterr().out)
    assert result["name"] == "newmark" and result["max_rel_error"] < 1e-12


def test_bench_without_checkout_says_why(monkeypatch, capsys):
    monkeypatch.setattr(bench, "_checkout", lambda: None)
    assert main(["bench", "--quick"]) == 2
    assert "source checkout" in capsys.readouterr().err


def test_unknown_task_is_an_error(monkeypatch, capfd):
    monkeypatch.chdir(REPO)
    assert main(["bench", "--only", "nonsense"]) == 2
    assert "unknown benchmark tasks" in capfd.readouterr().err


def test_bench_leaves_the_interpreter_path_alone(monkeypatch, capfd):
    """The checkout goes on the child's path, never on this process's sys.path."""
    monkeypatch.chdir(REPO)
    before = list(sys.path)
    assert main(["bench", "--quick", "--json", "--only", "batch_matrices"]) == 0
    assert sys.path == before and "benchmarks.run" not in sys.modules
    capfd.readouterr()


def test_module_help():
    proc = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--help"],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0 and "--quick" in proc.stdout


def test_scaling_prints_each_n_as_it_finishes_without_the_suite():
    """--scaling alone runs no task of the suite and prints every N before the next starts."""
    code = """
import sys
import benchmarks.run as run, benchmarks.scaling as scaling
def fake(units=(4, 6)):
    for n in units:
        yield {"n_units": n, "seconds": 1.5, "load_average": 0.25}
        print(f"[after {n}]")
def no_suite(*args):
    raise SystemExit("the suite ran")
scaling.derivation_scaling = fake
run.run_task = no_suite
sys.exit(run.main(["--scaling"]))
"""
    proc = subprocess.run(
        [sys.executable, "-c", code],
        cwd=REPO,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stdout.splitlines() if "units" in line or "[after" in line]
    assert lines == [
        "derive + generate, 4 units: 1.50 s (load average 0.25)",
        "[after 4]",
        "derive + generate, 6 units: 1.50 s (load average 0.25)",
        "[after 6]",
    ]


def test_a_result_bound_target_judges_the_floor_and_the_agreement():
    sys.path.insert(0, str(REPO))
    try:
        from benchmarks.harness import Target
    finally:
        sys.path.remove(str(REPO))
    target = Target(max_error=1e-10, max_over_floor=1.5)
    assert target.met(0.01, 1.0, 1e-12, {"ours_over_floor": 1.4})
    assert not target.met(0.01, 1.0, 1e-12, {"ours_over_floor": 1.6})
    assert not target.met(0.01, 1.0, 1e-9, {"ours_over_floor": 1.0})
    assert not target.met(0.01, 1.0, 1e-12, {})


def test_quick_run_announces_its_own_sizes(monkeypatch, capfd):
    """--quick shrinks the frequency grid and the parameter sets: it says so, not "10 000"."""
    monkeypatch.chdir(REPO)
    assert main(["bench", "--quick", "--only", "batch_matrices"]) == 0
    err = capfd.readouterr().err
    assert "M, C, K for 1 000 parameter sets" in err and "10 000" not in err
    from benchmarks.tasks import TASKS

    frf = next(t for t in TASKS if t.name == "frf")
    assert frf.describe(quick=False).startswith("frequency response at 10 000 frequencies")
    assert frf.describe(quick=True).startswith("frequency response at 1 000 frequencies")


def test_frf_bound_reports_each_part_against_the_floor(capsys):
    from benchmarks import frf_bound

    assert frf_bound.main(["--rounds", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("1-minute load average")
    assert lines[1].startswith("write floor") and "GFlop/s" in lines[1]
    assert lines[2].startswith("full product") and lines[3].startswith("quarter product + fills")
    ratios = [float(m) for m in re.findall(r"= ([0-9.]+) floors", "\n".join(lines))]
    assert len(ratios) == 2 and all(math.isfinite(r) and r > 0.0 for r in ratios)
    with pytest.raises(SystemExit):
        frf_bound.main(["--rounds", "0"])
