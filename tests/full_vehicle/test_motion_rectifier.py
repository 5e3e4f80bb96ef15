"""The mechanical motion rectifier (issue 19): event-located runs against an independent
solve_ivp implementation with events, its limits (a strut that only extends, J -> 0), the
ledger over both phases, the vehicle file and the CLI."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from benchmarks.nonlinear_reference import solve_ivp_rectified
from regen_suspension.cli import main
from regen_suspension.full_vehicle.nonlinear import simulate_nonlinear
from regen_suspension.model import VehicleModel
from regen_suspension.time_domain.runs import build_road, time_grid
from regen_suspension.vehicle import VehicleFileError, load_vehicle, parse_vehicle

EXAMPLE = Path(__file__).parents[2] / "examples" / "mmr_sedan.toml"


@pytest.fixture(scope="module")
def mmr_sedan():
    return load_vehicle(EXAMPLE)


def samples(vehicle, kind, duration, speed=10.0, height=0.01, wavenumber=3.14159, units="all"):
    road = build_road(
        vehicle, kind, speed, duration, height=height, wavenumber=wavenumber, units=units
    )
    t = time_grid(duration, 0.0005)
    return t, road.heights(t).T, road.rates(t).T


def with_rectifiers(vehicle, units, **harvester):
    """The vehicle with motion_rectifier set on the 1-based ``units`` only (others plain)."""
    return replace(
        vehicle,
        units=tuple(
            replace(
                u,
                harvester=replace(u.harvester, motion_rectifier=i in units, **harvester),
            )
            for i, u in enumerate(vehicle.units, start=1)
        ),
    )


@pytest.fixture(scope="module")
def sine_runs(mmr_sedan):
    t, h, h_dot = samples(mmr_sedan, "sine", 0.4)
    ours = simulate_nonlinear(VehicleModel(mmr_sedan), t, h, h_dot)
    x, ref = solve_ivp_rectified(mmr_sedan, t, h, h_dot)
    return ours, x, ref


def test_agrees_with_event_located_solve_ivp(sine_runs):
    ours, x, ref = sine_runs
    led = ours.ledger
    assert ours.rectifier.switches.sum() == ref["events"] >= 8
    np.testing.assert_allclose(led.load_energy_j, ref["load"], rtol=1e-6)
    np.testing.assert_allclose(led.rectifier_energy_j, ref["into"], rtol=1e-6)
    np.testing.assert_allclose(
        ours.rectifier.engaged_time_s, ref["engaged_time"], rtol=0, atol=1e-8
    )
    np.testing.assert_allclose(led.flywheel_energy_end_j, ref["flywheel_end"], rtol=1e-6)
    assert np.abs(ours.state - x).max() < 1e-7


def test_ledger_closes_over_both_phases(sine_runs):
    ours, _, _ = sine_runs
    led = ours.ledger
    fraction = ours.rectifier.engaged_fraction
    assert np.all(fraction < 1) and np.all(fraction > 0.9)
    assert led.relative_residual < 1e-6
    # Into the rectifier = coil + load + flywheel at the end, per unit.
    balance = led.rectifier_energy_j - led.coil_loss_j - led.load_energy_j
    np.testing.assert_allclose(balance, led.flywheel_energy_end_j, rtol=1e-6)
    assert np.all(led.flywheel_energy_end_j > 0)
    # The flywheel never runs backwards or slower than the input while coasting.
    r = ours.rectifier
    assert r.flywheel_speed.min() >= -1e-9
    coasting = r.engaged == 0
    assert np.all(r.input_speed[coasting] <= r.flywheel_speed[coasting] + 1e-6)


def test_a_strut_that_only_extends_is_the_plain_rotary_harvester(mmr_sedan):
    # A dip under unit 1: its strut extends ever faster over the first 40 ms, so the clutch
    # stays engaged, and the rectifier is the plain rotary harvester (same k_t, n, J).
    vehicle = with_rectifiers(mmr_sedan, {1})
    t, h, h_dot = samples(vehicle, "ramp", 0.04, speed=20.0, height=-0.05, wavenumber=1.0)
    h[:, 1:], h_dot[:, 1:] = 0.0, 0.0
    mmr = simulate_nonlinear(VehicleModel(vehicle), t, h, h_dot)
    plain = simulate_nonlinear(VehicleModel(with_rectifiers(mmr_sedan, set())), t, h, h_dot)
    assert mmr.rectifier.switches.sum() == 0
    assert np.all(np.diff(mmr.rectifier.input_speed[:, 0]) >= 0)
    np.testing.assert_allclose(
        mmr.ledger.harvested_energy_j[0], plain.ledger.harvested_energy_j[0], rtol=1e-8
    )
    # Restarted in chunks, CVODES takes other steps: states agree to its tolerance.
    np.testing.assert_allclose(mmr.state, plain.state, rtol=0, atol=1e-8)


def test_vanishing_flywheel_is_the_damper(mmr_sedan):
    # J -> 0: the share of time coasting and the harvested energy's distance from the damper
    # C = c_e n^2 both fall in proportion to J (first order, halving J halves both).
    t, h, h_dot = samples(mmr_sedan, "sine", 0.3)
    damper = simulate_nonlinear(
        VehicleModel(with_rectifiers(mmr_sedan, set(), rotor_inertia=0.0)), t, h, h_dot
    )
    coasting, errors = [], []
    for inertia in (2e-5, 1e-5):
        vehicle = with_rectifiers(mmr_sedan, {1, 2, 3, 4}, rotor_inertia=inertia)
        run = simulate_nonlinear(VehicleModel(vehicle), t, h, h_dot)
        coasting.append(1 - run.rectifier.engaged_fraction)
        diff = run.ledger.harvested_energy_j - damper.ledger.harvested_energy_j
        errors.append(np.abs(diff) / damper.ledger.harvested_energy_j)
    np.testing.assert_allclose(coasting[0] / coasting[1], 2.0, rtol=0.1)
    np.testing.assert_allclose(errors[0] / errors[1], 2.0, rtol=0.1)
    assert np.all(errors[1] < 0.02) and np.all(coasting[1] < 0.01)
    # Further down the limit (once refused as clutch chatter) both keep falling with J, and
    # every coasting phase is still found (the step is capped at J / 2 c_e).
    tiny = with_rectifiers(mmr_sedan, {1, 2, 3, 4}, rotor_inertia=2e-6)
    run = simulate_nonlinear(VehicleModel(tiny), t, h, h_dot)
    diff = run.ledger.harvested_energy_j - damper.ledger.harvested_energy_j
    np.testing.assert_allclose(
        errors[1] / (np.abs(diff) / damper.ledger.harvested_energy_j), 5, rtol=0.1
    )
    np.testing.assert_allclose(coasting[1] / (1 - run.rectifier.engaged_fraction), 5, rtol=0.1)


def test_switching_on_a_coarse_random_road(mmr_sedan):
    # A class-C road sampled at 5 ms: the Python event loop once stopped a disengagement
    # 1e-12 s short of the torque's zero, the coasting phase started there ended at once, and
    # the unit chattered in place at t = 0.1718 s on the rear right.
    road = build_road(mmr_sedan, "iso8608", 20.0, 0.25, road_class="C")
    t = time_grid(0.25, 0.005)
    run = simulate_nonlinear(VehicleModel(mmr_sedan), t, road.heights(t).T, road.rates(t).T)
    assert run.ledger.relative_residual < 1e-6
    assert np.all(run.rectifier.engaged_fraction < 1) and np.all(run.rectifier.switches >= 2)


def test_a_unit_at_rest_stays_engaged_and_harvests_when_the_road_starts(mmr_sedan):
    # A drive starts at rest: the clutch torque was rounding noise, opened the clutch, and the
    # coasting flywheel at w = 0 never saw its gap cross zero again (nothing harvested, the
    # wheels airborne for most of the HWFET). A second of rest, then a sine under every unit.
    t = time_grid(2.0, 0.0005)
    moving = t >= 1.0
    phase = np.pi * 10.0 * (t - 1.0)  # 10 m/s on a 2 m wave, 1 cm high
    h = np.where(moving, 0.01 * np.sin(phase), 0.0)[:, None] * np.ones(4)
    h_dot = np.where(moving, 0.01 * np.pi * 10.0 * np.cos(phase), 0.0)[:, None] * np.ones(4)
    h_dot[~moving] = 0.0
    run = simulate_nonlinear(VehicleModel(mmr_sedan), t, h, h_dot)
    rest = ~moving
    assert np.all(run.rectifier.engaged[rest] == 1)
    # Engaged for nearly all of the motion (as on the sine from t = 0), harvesting.
    assert np.all(run.rectifier.engaged_fraction > 0.95)
    assert np.all(run.ledger.load_energy_j > 10.0)


def test_cli_ramp_json(capsys):
    code = main(
        [
            "simulate",
            "--vehicle",
            str(EXAMPLE),
            "--model",
            "nonlinear",
            "--road",
            "ramp",
            "--height",
            "0.05",
            "--units",
            "1,3",
            "--speed",
            "20",
            "--json",
        ]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert all(0.9 < f < 1 for f in data["engaged_fraction"])
    assert all(e >= 0 for e in data["flywheel_energy_end_j"])
    assert data["relative_energy_residual"] < 1e-6


def test_units_without_a_rectifier_report_null(capsys):
    code = main(["simulate", "--model", "nonlinear", "--road", "ramp", "--speed", "20", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engaged_fraction"] == [None] * 4
    assert data["flywheel_energy_end_j"] == [None] * 4


@pytest.mark.parametrize(
    "argv",
    [["modes"], ["simulate", "--road", "ramp", "--speed", "10"], ["export-fmu", "--out", "x.fmu"]],
)
def test_linear_analyses_refuse_a_motion_rectifier(argv, capsys):
    assert main([*argv, "--vehicle", str(EXAMPLE)]) == 2
    err = capsys.readouterr().err
    assert "motion rectifier" in err and "simulate --model nonlinear" in err


def _vehicle_dict(**harvester):
    data = {
        "name": "t",
        "body": {"mass": 1440.0, "roll_inertia": 900.0, "pitch_inertia": 2000.0},
        "unit": [],
    }
    for x, y in ((1.0, -0.75), (1.0, 0.75), (-1.5, -0.75), (-1.5, 0.75)):
        data["unit"].append(
            {
                "x": x,
                "y": y,
                "spring_stiffness": 35000.0,
                "unsprung_mass": 80.0,
                "tire_stiffness": 2e5,
                "tire_damping": 10.0,
                "harvester": {"coil_resistance": 1.0, "load_resistance": 3.0, **harvester},
            }
        )
    return data


def test_vehicle_file_rules():
    rotary = {"torque_constant": 0.3, "transmission_ratio": 628.3, "rotor_inertia": 5e-5}
    vehicle = parse_vehicle(_vehicle_dict(**rotary, motion_rectifier=True), "t")
    assert vehicle.rectifier_units == (1, 2, 3, 4)
    for bad, words in (
        ({"flux_length": 50.0, "motion_rectifier": True}, "rotary form"),
        ({**rotary, "motion_rectifier": "yes"}, "true or false"),
        ({**rotary, "motion_rectifier": True, "diode_drop": 0.3}, "diode bridge"),
    ):
        with pytest.raises(VehicleFileError) as err:
            parse_vehicle(_vehicle_dict(**bad), "t")
        assert words in str(err.value.problems)


def test_a_model_kept_across_roads_gives_the_fresh_model_numbers(mmr_sedan):
    # The switched vehicle is built once per model: the phases and counters of one run must
    # not carry into the next.
    kept = VehicleModel(mmr_sedan)
    ramp = samples(mmr_sedan, "ramp", 0.4, speed=20.0, height=0.05, units=[1, 3])
    sine = samples(mmr_sedan, "sine", 0.4)
    first = simulate_nonlinear(kept, *ramp)
    simulate_nonlinear(kept, *sine)
    again = simulate_nonlinear(kept, *ramp)
    fresh = simulate_nonlinear(VehicleModel(mmr_sedan), *ramp)
    for run in (again, fresh):
        np.testing.assert_array_equal(run.ledger.load_energy_j, first.ledger.load_energy_j)
        np.testing.assert_array_equal(run.rectifier.switches, first.rectifier.switches)
