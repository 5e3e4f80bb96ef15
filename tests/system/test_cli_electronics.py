"""`simulate` with [electronics]: the store's JSON keys, text, CSV column and ledger."""

import json
from pathlib import Path

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.tables import read_csv

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "electronics_sedan.toml"
KEYS = (
    "stored_energy_j",
    "converter_loss_j",
    "storage_loss_j",
    "electronics_energy_j",
    "curtailed_j",
    "self_powered",
)
ROAD = ("--road", "sine", "--speed", "10", "--height", "0.02", "--duration", "1")


def _json(capsys, vehicle, *argv):
    assert main(["simulate", "--vehicle", str(vehicle), *ROAD, *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _vehicle(tmp_path, old, new) -> Path:
    text = EXAMPLE.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "car.toml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return path


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_json_has_the_store_and_its_ledger_closes(model, capsys):
    data = _json(capsys, EXAMPLE, "--model", model)
    for key in (*KEYS, "storage_voltage_v"):
        assert key in data
    assert data["self_powered"] is True and data["store_empty_time_s"] is None
    assert data["electronics_energy_j"] == pytest.approx(4 * 1.5 * 1.0, rel=1e-12)
    stored = data["stored_energy_j"]
    assert 58.0 * (data["storage_voltage_v"] ** 2 - 8.0**2) / 2 == pytest.approx(stored)
    losses = data["converter_loss_j"] + data["storage_loss_j"] + data["electronics_energy_j"]
    # The store's offered energy is the trapezoid of the load power; the run's ledger integrates
    # the same power its own way, so they agree to the run's accuracy.
    offered = stored + losses + data["curtailed_j"] - data["unmet_j"]
    assert offered == pytest.approx(data["harvested_energy_total_j"], rel=1e-4)


def test_text_and_csv(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["simulate", "--vehicle", str(EXAMPLE), *ROAD, "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "electronics: supercapacitor: stored" in text and "self-powered" in text
    columns = read_csv(out / "time_history.csv")
    voltage = np.asarray(columns["storage_voltage_v"])
    assert voltage[0] == pytest.approx(8.0)
    summary = json.loads((out / "summary.json").read_text())
    assert voltage[-1] == pytest.approx(summary["storage_voltage_v"])


def test_supercapacitor_that_fills(tmp_path, capsys):
    path = _vehicle(tmp_path, "capacitance = 58.0", "capacitance = 0.5")
    data = _json(capsys, path, "--height", "0.05")
    assert data["curtailed_j"] > 0.0
    assert data["storage_voltage_v"] == 16.0


def test_battery_that_empties(tmp_path, capsys):
    battery = (
        'kind = "battery"\nvoltage = 12.0\ninternal_resistance = 0.01\ncapacity_wh = 0.05\n'
        "initial_soc = 1.0\n"
    )
    text = EXAMPLE.read_text(encoding="utf-8")
    text = text[: text.index('kind = "supercapacitor"')] + battery
    text = text.replace("controller_power = 1.0", "controller_power = 200.0")
    path = tmp_path / "battery.toml"
    path.write_text(text, encoding="utf-8")
    data = _json(capsys, path)
    assert data["self_powered"] is False
    assert 0.0 < data["store_empty_time_s"] < 1.0
    assert data["soc"] == 0.0
    assert main(["simulate", "--vehicle", str(path), *ROAD]) == 0
    assert "NOT self-powered: the store emptied at t = " in capsys.readouterr().out


def test_random_road_mean_store_power_matches_a_long_run(capsys):
    assert (
        main(["random-road", "--vehicle", str(EXAMPLE), "--road-class", "C", "--speed", "20"]) == 0
    )
    assert "into the store: " in capsys.readouterr().out
    argv = ["random-road", "--vehicle", str(EXAMPLE), "--road-class", "C", "--speed", "20"]
    assert main([*argv, "--json"]) == 0
    stationary = json.loads(capsys.readouterr().out)
    harvested = stationary["harvested_power_total_w"]
    # i^2 = P_R / R: conduction r_s P_R / R; 4 units x (0.5 + 1.0) W of draws.
    assert stationary["converter_loss_w"] == pytest.approx(harvested * 0.05 / 3.0, rel=1e-12)
    assert stationary["store_power_w"] == pytest.approx(
        harvested * (1 - 0.05 / 3.0) - 6.0, rel=1e-12
    )
    # A 30 s time-domain run on the same class: what the converter delivered per second
    # (stored + storage loss + curtailed - unmet) agrees within the sampling error (~1 %).
    run = ["--road", "iso8608", "--speed", "20", "--duration", "30", "--dt", "0.001"]
    assert main(["simulate", "--vehicle", str(EXAMPLE), *run, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    delivered = d["stored_energy_j"] + d["storage_loss_j"] + d["curtailed_j"] - d["unmet_j"]
    assert delivered / d["duration_s"] == pytest.approx(stationary["store_power_w"], rel=0.03)
    assert d["curtailed_j"] > 0.0 and d["storage_voltage_v"] == 16.0  # it fills on the way
