"""The converter and store over a run: closed forms for constant power, a store that fills, a
store that empties, and the ledger on real runs."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from regen_suspension.model import VehicleModel
from regen_suspension.time_domain.runs import build_road, run_road
from regen_suspension.time_domain.storage import run_storage, store_power
from regen_suspension.vehicle import load_vehicle, paper_vehicle
from regen_suspension.vehicle.types import Battery, Electronics, Supercapacitor

EXAMPLE = Path(__file__).parents[2] / "examples" / "electronics_sedan.toml"
N, R, P_UNIT = 4, 3.0, 50.0  # units, load resistance [ohm], load power per unit [W]
T = np.linspace(0.0, 2.0, 4001)  # s


def electronics(storage, quiescent=0.5, r_s=0.05, controller=1.0) -> Electronics:
    return Electronics(quiescent, r_s, controller, storage)


def constant(power=P_UNIT) -> np.ndarray:
    return np.full((T.size, N), power)


def test_battery_constant_power_matches_closed_form():
    battery = Battery(voltage=12.0, internal_resistance=0.08, capacity_wh=100.0, initial_soc=0.3)
    result = store_power(electronics(battery), T, constant(), np.full(N, R))
    duration = T[-1]
    converter = N * P_UNIT * 0.05 / R * duration  # i^2 r_s with i^2 = P_R / R
    draw = N * 1.5 * duration
    delivered = N * P_UNIT * duration - converter - draw
    p = delivered / duration
    # v I + R_b I^2 = p, solved in closed form.
    current = (-12.0 + math.sqrt(144.0 + 4 * 0.08 * p)) / (2 * 0.08)
    assert result.converter_loss_j == pytest.approx(converter, rel=1e-12)
    assert result.electronics_energy_j == pytest.approx(draw, rel=1e-12)
    assert result.storage_loss_j == pytest.approx(0.08 * current**2 * duration, rel=1e-9)
    assert result.stored_energy_j == pytest.approx(12.0 * current * duration, rel=1e-9)
    assert result.stored_energy_j == pytest.approx(delivered - result.storage_loss_j, rel=1e-9)
    e_max = 100.0 * 3600.0
    assert result.level[-1] == pytest.approx(0.3 + result.stored_energy_j / e_max, rel=1e-12)
    assert result.self_powered and result.curtailed_j == 0.0 and result.unmet_j == 0.0
    assert result.fields()["soc"] == result.level[-1]


def test_ideal_supercapacitor_voltage_closed_form():
    cap = Supercapacitor(capacitance=10.0, esr=0.0, initial_voltage=5.0, max_voltage=100.0)
    result = store_power(electronics(cap, 0.0, 0.0, 0.0), T, constant(), np.full(N, R))
    v_end = math.sqrt(5.0**2 + 2 * N * P_UNIT * T[-1] / 10.0)
    assert result.level[-1] == pytest.approx(v_end, rel=1e-12)
    assert result.fields()["storage_voltage_v"] == result.level[-1]
    assert result.storage_loss_j == 0.0


def test_supercapacitor_that_fills_curtails_and_stays_at_max_voltage():
    cap = Supercapacitor(capacitance=1.0, esr=0.01, initial_voltage=5.0, max_voltage=16.0)
    result = store_power(electronics(cap), T, constant(), np.full(N, R))
    assert result.curtailed_j > 100.0  # 0.5 (16^2 - 5^2) = 115.5 J fits, ~390 J are offered
    assert np.max(result.level) <= 16.0
    assert result.level[-1] == 16.0
    assert result.stored_energy_j == pytest.approx(0.5 * (16.0**2 - 5.0**2), rel=1e-12)
    assert result.self_powered


def test_store_that_empties_names_the_time():
    battery = Battery(voltage=12.0, internal_resistance=0.1, capacity_wh=1e-3, initial_soc=0.5)
    result = store_power(electronics(battery), T, constant(0.0), np.full(N, R))
    p = -N * 1.5  # W: only the draws
    current = 2 * p / (12.0 + math.sqrt(144.0 + 4 * 0.1 * p))
    empties = 0.5 * 3.6 / (-12.0 * current)  # s: E0 / (V |I|)
    assert not result.self_powered
    assert abs(result.empty_time_s - empties) <= T[1] - T[0]
    assert result.unmet_j > 0.0
    assert result.level[-1] == 0.0 and np.min(result.level) >= 0.0
    fields = result.fields()
    assert fields["self_powered"] is False
    assert fields["store_empty_time_s"] == result.empty_time_s


@pytest.mark.parametrize("kind", ["linear", "nonlinear"])
def test_ledger_of_a_run(kind):
    vehicle = load_vehicle(EXAMPLE)
    model = VehicleModel(vehicle)
    road = build_road(vehicle, "sine", 10.0, 1.0, height=0.02)
    run = run_road(model, road, 1.0, dt=0.001, kind=kind)
    result = run_storage(run)
    offered = np.trapezoid(run.harvested_power_w.sum(axis=1), run.t)
    assert result.offered_j == pytest.approx(offered, rel=1e-12)
    total = (
        result.stored_energy_j
        + result.converter_loss_j
        + result.storage_loss_j
        + result.electronics_energy_j
        + result.curtailed_j
        - result.unmet_j
    )
    assert total == pytest.approx(offered, rel=1e-9)
    assert result.stored_energy_j > 0.0


def test_no_electronics_no_store():
    model = VehicleModel(paper_vehicle())
    road = build_road(model.vehicle, "ramp", 10.0, 0.1)
    assert run_storage(run_road(model, road, 0.1)) is None


def test_store_that_cannot_deliver_the_draw():
    # v^2 < 4 R_b |p|: the battery's largest power v^2 / (4 R_b) is below the draw.
    battery = Battery(voltage=1.0, internal_resistance=1.0, capacity_wh=1.0, initial_soc=1.0)
    e = replace(electronics(battery), controller_power=10.0)
    result = store_power(e, T, constant(0.0), np.full(N, R))
    assert result.empty_time_s == 0.0 and result.stored_energy_j == 0.0
    assert result.unmet_j == pytest.approx(result.electronics_energy_j, rel=1e-12)
