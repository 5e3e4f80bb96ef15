"""The [electronics] table of a vehicle file: parsed, validated (all problems at once),
written back equal."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import pytest

from regen_suspension.vehicle import VehicleFileError, load_vehicle, parse_vehicle, vehicle_to_toml
from regen_suspension.vehicle.types import Battery, Supercapacitor

EXAMPLE = Path(__file__).parents[2] / "examples" / "electronics_sedan.toml"


def example_dict() -> dict:
    return tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))


def problems_of(data: dict) -> list[str]:
    with pytest.raises(VehicleFileError) as info:
        parse_vehicle(data, "bad.toml")
    return info.value.problems


BATTERY = {
    "kind": "battery",
    "voltage": 12.0,
    "internal_resistance": 0.05,
    "capacity_wh": 10.0,
    "initial_soc": 0.5,
}


def test_example_parses_and_round_trips():
    vehicle = load_vehicle(EXAMPLE)
    e = vehicle.electronics
    assert (e.converter_quiescent_power, e.converter_series_resistance) == (0.5, 0.05)
    assert e.controller_power == 1.0
    assert e.storage == Supercapacitor(58.0, 0.02, 8.0, 16.0)
    back = parse_vehicle(tomllib.loads(vehicle_to_toml(vehicle)), "back.toml")
    assert back == vehicle


def test_battery_round_trips():
    data = example_dict()
    data["electronics"]["storage"] = dict(BATTERY)
    vehicle = parse_vehicle(data, "car.toml")
    assert vehicle.electronics.storage == Battery(12.0, 0.05, 10.0, 0.5)
    assert parse_vehicle(tomllib.loads(vehicle_to_toml(vehicle)), "b.toml") == vehicle


def test_without_electronics_nothing_changes():
    data = example_dict()
    del data["electronics"]
    assert parse_vehicle(data, "car.toml").electronics is None


def test_every_problem_reported_at_once():
    data = example_dict()
    e = data["electronics"]
    e["converter_quiescent_power"] = -1.0
    e["controller_power"] = "1 W"
    e["extra"] = 1
    e["storage"]["initial_voltage"] = 20.0  # above max_voltage
    del data["unit"][1]["harvester"]
    data["unit"][1]["harvester_damping"] = 2500.0  # damper form: no coil to convert
    data["unit"][2]["harvester"]["diode_drop"] = 0.7
    text = "\n".join(problems_of(data))
    assert '"converter_quiescent_power": must be >= 0' in text
    assert '"controller_power": must be a number' in text
    assert "extra" in text
    assert "initial_voltage" in text and "max_voltage" in text
    assert 'unit 2 ("front left"): [electronics] converts a coil' in text
    assert "electrical form" in text
    assert "replaces the diode bridge" in text


@pytest.mark.parametrize(
    ("storage", "needle"),
    [
        ({"kind": "flywheel"}, 'key "kind": must be "battery" or "supercapacitor"'),
        ({**BATTERY, "initial_soc": 1.5}, '"initial_soc": 1.5 is beyond'),
        ({**BATTERY, "capacitance": 1.0}, "capacitance"),
        ({k: v for k, v in BATTERY.items() if k != "voltage"}, 'missing key "voltage"'),
        ({**BATTERY, "voltage": 1e9}, '"voltage": 1000000000.0 is beyond'),
    ],
)
def test_bad_storage(storage, needle):
    data = example_dict()
    data["electronics"]["storage"] = storage
    assert needle in "\n".join(problems_of(data))


def test_missing_storage_table():
    data = copy.deepcopy(example_dict())
    del data["electronics"]["storage"]
    assert "missing table [electronics.storage]" in "\n".join(problems_of(data))
