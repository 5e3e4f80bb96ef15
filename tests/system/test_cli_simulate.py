"""`regen-suspension simulate`: the JSON contract, outputs, defaults and errors."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.model import VehicleModel
from regen_suspension.tables import read_csv
from regen_suspension.time_domain.runs import build_road, run_road
from regen_suspension.vehicle import paper_vehicle

TRUCK = Path(__file__).resolve().parents[2] / "examples" / "truck_6.toml"
CONTRACT = (
    "harvested_energy_j",
    "input_energy_j",
    "energy_residual_j",
    "peak_body_acceleration_m_s2",
)


def _json(capsys, *argv):
    assert main(["simulate", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_contract_matches_the_library_run(capsys):
    data = _json(capsys, "--road", "ramp", "--speed", "30", "--units", "1,3")
    for key in CONTRACT:
        assert key in data
    assert len(data["harvested_energy_j"]) == 4 and len(data["input_energy_j"]) == 4
    # Defaults as in the paper.
    assert data["method"] == "newmark" and data["dt_s"] == 0.0005 and data["duration_s"] == 1.5
    assert data["height_m"] == 0.2 and data["wavenumber_rad_m"] == 1.0
    assert data["bump_length_m"] == pytest.approx(math.pi)
    assert data["units_hit"] == [1, 3]
    vehicle = paper_vehicle()
    run = run_road(VehicleModel(vehicle), build_road(vehicle, "ramp", 30.0, 1.5, units=[1, 3]))
    np.testing.assert_allclose(data["harvested_energy_j"], run.ledger.harvested_energy_j)
    np.testing.assert_allclose(data["input_energy_j"], run.ledger.input_energy_j)
    assert data["energy_residual_j"] == pytest.approx(run.ledger.residual_j, abs=1e-9)
    peak = np.abs(run.response.a[:, 0]).max()
    assert data["peak_body_acceleration_m_s2"] == pytest.approx(peak)
    # Units 2 and 4 meet an even road: no input, but their harvesters still collect.
    assert data["input_energy_j"][1] == 0.0 and data["harvested_energy_j"][1] > 0.0
    assert abs(data["energy_residual_j"]) < 1e-8 * sum(data["input_energy_j"])


def test_exact_method_and_damping_scale(capsys):
    base = ["--road", "sine", "--speed", "50", "--units", "1", "--duration", "0.5"]
    newmark = _json(capsys, *base)
    exact = _json(capsys, *base, "--method", "exact")
    np.testing.assert_allclose(
        newmark["harvested_energy_j"], exact["harvested_energy_j"], rtol=1e-3
    )
    soft = _json(capsys, *base, "--damping-scale", "0.25")
    assert soft["damping_scale"] == 0.25
    assert soft["harvested_energy_j"] != newmark["harvested_energy_j"]


def test_iso8608_road_is_seeded_and_uses_both_tracks(capsys):
    base = ["--road", "iso8608", "--speed", "20", "--road-class", "B", "--duration", "0.5"]
    first = _json(capsys, *base, "--seed", "7")
    again = _json(capsys, *base, "--seed", "7")
    other = _json(capsys, *base, "--seed", "8")
    assert first["harvested_energy_j"] == again["harvested_energy_j"]
    assert first["harvested_energy_j"] != other["harvested_energy_j"]
    assert first["road_class"] == "B" and first["tracks"] == "coherent"
    assert all(e > 0 for e in first["input_energy_j"])
    assert "height_m" not in first


def test_out_writes_time_history_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["simulate", "--road", "ramp", "--speed", "70", "--duration", "0.2", "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "harvested" in text and "peak body acceleration" in text
    table = read_csv(out / "time_history.csv")
    assert table["time_s"].size == 401
    assert table["road_3_m"][table["time_s"] < (1.016 + 1.524) / 70 - 1e-9].max() == 0.0
    for name in ("displacements.png", "powers.png"):
        assert (out / name).stat().st_size > 1000
    summary = json.loads((out / "summary.json").read_text())
    assert set(CONTRACT) <= set(summary)


def test_other_vehicle(capsys):
    data = _json(
        capsys,
        "--vehicle",
        str(TRUCK),
        "--road",
        "ramp",
        "--speed",
        "20",
        "--duration",
        "0.3",
        "--units",
        "1,3,5",
    )
    assert len(data["harvested_energy_j"]) == 6 and data["units_hit"] == [1, 3, 5]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--road", "ramp", "--speed", "0"], "--speed"),
        (["--road", "ramp", "--speed", "nan"], "--speed"),
        (["--road", "ramp", "--speed", "10", "--dt", "-1"], "--dt"),
        (["--road", "ramp", "--speed", "10", "--duration", "0.0007"], "whole number"),
        (["--road", "ramp", "--speed", "10", "--height", "0"], "--height"),
        (["--road", "ramp", "--speed", "10", "--damping-scale", "-1"], "--damping-scale"),
        (["--road", "ramp", "--speed", "1e160"], "--speed: must be <= 10000 m/s"),
        (["--road", "ramp", "--speed", "10", "--dt", "1e-12"], "GiB of memory"),
        (["--road", "ramp", "--speed", "10", "--duration", "1e6"], "GiB of memory"),
        (["--road", "iso8608", "--speed", "10", "--duration", "1e6"], "GiB of memory"),
        (["--road", "ramp", "--speed", "10", "--units", "5"], "out of range"),
        (["--road", "ramp", "--speed", "10", "--road-class", "A"], "iso8608 only"),
        (["--road", "iso8608", "--speed", "10", "--height", "0.1"], "ramp or sine or step only"),
        (["--road", "iso8608", "--speed", "10", "--road-class", "J"], "class"),
        (["--road", "ramp", "--speed", "10", "--vehicle", "/nonexistent.toml"], "nonexistent"),
    ],
)
def test_bad_input_exits_2_with_a_message(argv, message, capsys):
    assert main(["simulate", *argv]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv", [["--road", "bumpy", "--speed", "10"], ["--speed", "10"], ["--road", "ramp"]]
)
def test_argparse_errors_exit_2(argv):
    assert main(["simulate", *argv]) == 2


def test_vehicle_with_inductances_defaults_to_exact_method(tmp_path, capsys):
    """Newmark integrates the mechanical model only; the RL-circuit model needs the exact one."""
    from regen_suspension.cli import main
    from regen_suspension.design.load_resistance import with_harvesters
    from regen_suspension.vehicle import paper_vehicle, vehicle_to_toml

    path = tmp_path / "rl.toml"
    path.write_text(vehicle_to_toml(with_harvesters(paper_vehicle(), 140.0, 4.0, 4.0, 0.01)))
    assert (
        main(["simulate", "--vehicle", str(path), "--road", "ramp", "--speed", "30", "--json"]) == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == "exact"
    assert abs(data["energy_residual_j"]) < 1e-3 * sum(data["input_energy_j"])


@pytest.mark.parametrize(
    "argv, need",
    [
        (["--road", "sine", "--speed", "30", "--wavenumber", "200", "--height", "0.005"], 5.24e-5),
        (
            ["--road", "sine", "--speed", "20", "--wavenumber", "6283", "--model", "nonlinear"],
            2.5e-6,
        ),
        (["--road", "ramp", "--speed", "10000"], 3.14e-5),  # a bump shorter than one step
    ],
    ids=["sine", "sine-nonlinear", "ramp"],
)
def test_a_road_the_step_cannot_resolve_is_refused_with_the_step_it_needs(argv, need, capsys):
    """These ran at exit 0 with step-dependent numbers (13x between dt 5e-4 and 2e-5)."""
    assert main(["simulate", *argv, "--duration", "0.3"]) == 2
    err = capsys.readouterr().err
    assert f"give --dt {need:.3g} or less" in err and "Traceback" not in err


def test_at_the_step_it_needs_the_energy_is_within_2_percent_of_a_finer_step(capsys):
    argv = ["simulate", "--road", "sine", "--speed", "30", "--wavenumber", "200"]
    argv += ["--height", "0.005", "--duration", "0.3", "--json"]
    energies = []
    for dt in ("5e-5", "1e-5"):  # 10.5 steps per half wave (10 needed), and 52
        assert main([*argv, "--dt", dt]) == 0
        energies.append(json.loads(capsys.readouterr().out)["harvested_energy_total_j"])
    assert energies[0] == pytest.approx(energies[1], rel=0.02)


def test_a_one_step_nonlinear_run_closes_its_ledger(capsys):
    """One step made CasADi's road interpolant fail (exit 70)."""
    argv = ["simulate", "--model", "nonlinear", "--road", "ramp", "--speed", "20"]
    assert main([*argv, "--dt", "0.01", "--duration", "0.01", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["relative_energy_residual"] < 1e-6 and data["input_energy_total_j"] > 0
