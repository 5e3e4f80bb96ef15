"""Contract of ``regen-suspension harmonic``: flags, JSON keys, units, delays, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.design.load_resistance import with_harvesters
from regen_suspension.linear.harmonic import direct, mean_product
from regen_suspension.model import VehicleModel
from regen_suspension.vehicle import paper_vehicle, vehicle_to_toml

PER_UNIT = (
    "input_power_w",
    "tire_dissipation_w",
    "road_power_w",
    "tire_loss_w",
    "harvester_dissipation_w",
    "harvested_power_w",
)


def run_json(capsys, *args):
    assert main(["harmonic", "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_contract_against_hand_built_road(capsys):
    data = run_json(capsys, "--speed", "30", "--wavenumber", "0.5", "--units", "1,3")
    for key in PER_UNIT:
        assert len(data[key]) == 4, key
    assert data["omega_rad_s"] == pytest.approx(15.0)
    # Reference: rear units lag by beta (a + b), units 2 and 4 see an even road.
    v = paper_vehicle()
    a, b = 1.016, 1.524
    road = np.array([1.0, 0.0, np.exp(-0.5j * (a + b)), 0.0])
    r = direct(VehicleModel(v), [15.0], road)
    rel = r.velocity @ VehicleModel(v).deflection_matrix.T
    damping = np.array([u.harvester_damping for u in v.units])
    np.testing.assert_allclose(
        data["harvester_dissipation_w"], damping * mean_product(rel, rel)[0], rtol=1e-9
    )
    zd = r.velocity[0, 3:]
    input_power = mean_product(zd, 2e5 * road + 10.0 * 15j * road)
    np.testing.assert_allclose(data["input_power_w"], input_power, rtol=1e-9, atol=1e-12)
    assert data["harvested_power_w"] == data["harvester_dissipation_w"]  # damper form: all kept
    ratio = sum(data["harvested_power_w"]) / sum(data["input_power_w"])
    assert data["collection_ratio"] == pytest.approx(ratio, rel=1e-12)
    assert data["model"] == "damper" and data["units"] == [1, 3]


def test_height_and_damping_scale(capsys):
    base = run_json(capsys, "--speed", "20")
    high = run_json(capsys, "--speed", "20", "--height", "0.2")
    np.testing.assert_allclose(
        high["harvested_power_w"], 0.04 * np.array(base["harvested_power_w"])
    )
    half = run_json(capsys, "--speed", "20", "--damping-scale", "0.5")
    v = paper_vehicle().with_damping_scale(0.5)
    assert [u.harvester_damping for u in v.units] == [1250.0, 1250.0, 1000.0, 1000.0]
    expected = direct(
        VehicleModel(v),
        [20.0],
        np.ones(4) * np.exp(-1j * (1.016 - np.array([u.x for u in v.units]))),
    )
    np.testing.assert_allclose(
        half["harvested_power_w"], expected.ledger.harvested_power_w[0], rtol=1e-12
    )


def test_rl_circuit_vehicle_and_table(capsys, tmp_path):
    v = paper_vehicle()
    loads = [140.0**2 / u.harvester_damping - 4.0 for u in v.units]
    path = tmp_path / "coil.toml"
    path.write_text(vehicle_to_toml(with_harvesters(v, 140.0, 4.0, loads, 0.01)))
    data = run_json(capsys, "--vehicle", str(path), "--speed", "50", "--units", "1,3")
    assert data["model"] == "rl-circuit"
    share = np.array(loads) / (np.array(loads) + 4.0)
    np.testing.assert_allclose(
        data["harvested_power_w"], share * np.array(data["harvester_dissipation_w"]), rtol=1e-12
    )
    assert abs(data["residual_w"]) < 1e-9 * sum(data["input_power_w"])

    assert main(["harmonic", "--vehicle", str(path), "--speed", "50", "--units", "1,3"]) == 0
    out = capsys.readouterr().out
    assert "rl-circuit model" in out and "front right" in out and "total" in out
    assert "collection ratio" in out


def test_truck_lists_have_six_entries(capsys, examples_dir):
    data = run_json(capsys, "--vehicle", str(examples_dir / "truck_6.toml"), "--speed", "15")
    assert all(len(data[key]) == 6 for key in PER_UNIT)
    assert data["units"] == [1, 2, 3, 4, 5, 6]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--speed", "0"], "speed"),
        (["--speed", "nan"], "speed"),
        (["--speed", "10", "--units", "5"], "out of range"),
        (["--speed", "10", "--units", "1,1"], "twice"),
        (["--speed", "10", "--height", "-1"], "height"),
        (["--speed", "10", "--wavenumber", "0"], "wavenumber"),
        (["--speed", "10", "--damping-scale", "-0.5"], "--damping-scale"),
        (["--speed", "10", "--vehicle", "missing.toml"], "file not found"),
    ],
)
def test_bad_input_exits_2_with_message(capsys, args, message):
    assert main(["harmonic", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_argparse_errors_exit_2(capsys):
    for args in (["--units", "1"], ["--speed", "10", "--units", "a"]):
        assert main(["harmonic", *args]) == 2
