"""`semi-active` with [electronics]: each case is self-powered from the store, not from an
assumed overhead budget."""

import json
from pathlib import Path

import pytest

from regen_suspension.cli import main
from regen_suspension.ride_control.semi_active import compare_semi_active
from regen_suspension.vehicle import load_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "electronics_sedan.toml"
ROAD = dict(road_class="C", speed=20.0, duration=1.0, warmup=0.2, dt=0.002)


def _vehicle(tmp_path, controller_power: float) -> Path:
    text = EXAMPLE.read_text(encoding="utf-8")
    text = text.replace("controller_power = 1.0", f"controller_power = {controller_power!r}")
    text = text.replace("capacitance = 58.0", "capacitance = 5.0")
    path = tmp_path / "car.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_every_case_reports_its_store():
    result = compare_semi_active(load_vehicle(EXAMPLE), **ROAD)
    assert result["settings"]["self_powered_from"] == "store"
    cases = {c["name"]: c for c in result["cases"]}
    for case in cases.values():
        assert case["self_powered"] is True
        assert case["storage_voltage_v"] > 8.0
    # The passive case runs no controller: only the converter's quiescent 0.5 W per unit.
    assert cases["passive"]["electronics_energy_j"] == pytest.approx(4 * 0.5 * 1.0, rel=1e-12)
    assert cases["skyhook"]["electronics_energy_j"] == pytest.approx(4 * 1.5 * 1.0, rel=1e-12)


def test_a_hungry_controller_empties_the_store(tmp_path, capsys):
    # 600 W of controllers against 160 J in the supercapacitor (5 F at 8 V).
    path = _vehicle(tmp_path, 150.0)
    argv = ["semi-active", "--vehicle", str(path), "--road-class", "C", "--speed", "20"]
    argv += ["--duration", "1", "--warmup", "0.2", "--dt", "0.002", "--law", "skyhook"]
    assert main([*argv, "--json"]) == 0
    cases = {c["name"]: c for c in json.loads(capsys.readouterr().out)["cases"]}
    assert cases["passive"]["self_powered"] is True
    assert cases["skyhook"]["self_powered"] is False
    assert 0.0 < cases["skyhook"]["store_empty_time_s"] < 1.0
    assert main([*argv, "--out", str(tmp_path / "out")]) == 0
    text = capsys.readouterr().out
    assert "skyhook electronics: " in text and "NOT self-powered: the store emptied" in text
