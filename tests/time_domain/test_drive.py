"""Drives: speed profiles, roads in space, agreement with the stationary random-road result."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.errors import InputError
from regen_suspension.model import VehicleModel
from regen_suspension.time_domain import drive as drives
from regen_suspension.vehicle import resolve_vehicle


def test_standard_cycles_have_their_published_length_and_duration():
    udds, hwfet = drives.SpeedProfile.standard("udds"), drives.SpeedProfile.standard("HWFET")
    assert udds.duration == 1369.0 and hwfet.duration == 765.0
    # The data README: 11.99 km (7.45 mi) and 16.5 km (10.26 mi).
    assert udds.total_distance == pytest.approx(7.45 * 1609.344, rel=1e-3)
    assert hwfet.total_distance == pytest.approx(10.26 * 1609.344, rel=1e-3)
    with pytest.raises(InputError, match="unknown drive cycle"):
        drives.SpeedProfile.standard("nedc")


def test_distance_and_its_inverse_are_exact_for_the_linear_speed():
    profile = drives.SpeedProfile([0.0, 2.0, 5.0, 6.0], [0.0, 4.0, 4.0, 1.0])
    t = np.linspace(0.0, 6.0, 61)
    # Closed form: s = t^2 on [0, 2], 4 + 4 (t - 2) on [2, 5], then 16 + 4 u - 1.5 u^2.
    u = t - 5.0
    expected = np.where(t <= 2, t**2, np.where(t <= 5, 4 + 4 * (t - 2), 16 + 4 * u - 1.5 * u**2))
    np.testing.assert_allclose(profile.distance(t), expected, rtol=0, atol=1e-12)
    moving = t > 0
    np.testing.assert_allclose(profile.time_at(expected[moving]), t[moving], atol=1e-9)
    samples = profile.sample_times(ds=0.05, dt_max=0.05)
    assert np.all(np.diff(samples) > 0) and np.max(np.diff(samples)) <= 0.05 + 1e-12
    # Where the car moves fast, the samples follow the distance, not the clock.
    fast = (samples[1:] > 2.5) & (samples[1:] < 5.0)
    np.testing.assert_allclose(np.diff(samples)[fast], 0.05 / 4.0, rtol=1e-9)


def test_rear_wheels_meet_the_front_track_one_wheelbase_later():
    vehicle = resolve_vehicle(None)
    speed = drives.SpeedProfile([0.0, 10.0, 20.0], [2.0, 12.0, 5.0])
    profiles = drives.iso8608_unit_profiles(vehicle, 400.0, "C", tracks="identical")
    road = drives.DrivenRoad(vehicle, profiles, speed)
    t = np.linspace(0.0, 20.0, 2001)
    s = speed.distance(t)
    wheelbase = float(road.offsets_m.max())
    heights = road.heights(t)
    front, rear = int(np.argmin(road.offsets_m)), int(np.argmax(road.offsets_m))
    late = s > wheelbase
    t_rear = speed.time_at(s[late] - wheelbase)
    np.testing.assert_allclose(heights[rear][late], road.heights(t_rear)[front], atol=1e-9)


def test_constant_speed_drive_agrees_with_random_road_within_its_statistical_error(capsys):
    """300 s at 20 m/s (6 km) on class C, independent tracks, linear car, against the
    stationary Lyapunov result for the same tracks (rear wheels delayed). Error bound: 3
    standard errors of the drive's mean power, estimated by batch means (20 blocks of 15 s,
    each much longer than the ride's correlation time of about 1 s), plus 1 % for the
    generated road's band (0.011-2.83 cycles/m) that the ideal white road velocity lacks."""
    vehicle = resolve_vehicle(None)
    speed = drives.SpeedProfile.constant(20.0, 300.0)
    length = drives.road_length(vehicle, speed.total_distance)
    profiles = drives.iso8608_unit_profiles(vehicle, length, "C", tracks="independent", seed=3)
    run = drives.drive(VehicleModel(vehicle), speed, profiles, progress=False)
    power = run.run.harvested_power_w[run.t >= 5.0]  # after the start-up transient
    blocks = np.array([b.mean(axis=0) for b in np.array_split(power, 20)])
    error = blocks.std(axis=0, ddof=1) / math.sqrt(blocks.shape[0])
    argv = ["random-road", "--road-class", "C", "--speed", "20", "--tracks", "independent"]
    assert main([*argv, "--json"]) == 0
    reference = np.array(json.loads(capsys.readouterr().out)["harvested_power_w"])
    assert np.all(np.abs(blocks.mean(axis=0) - reference) <= 3 * error + 0.01 * reference)
    mean_power = run.summary()["mean_harvested_power_w"]
    assert mean_power == pytest.approx(run.harvested_energy_j.sum() / 300.0)


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_drive_cli_json_has_the_contract_keys(tmp_path, capsys, model):
    cycle = tmp_path / "cycle.csv"
    cycle.write_text("time_s,speed_m_s\n0,0\n2,8\n6,8\n8,0\n", "utf-8")
    out = tmp_path / "out"
    code = main(["drive", "--cycle", str(cycle), "--model", model, "--json", "--out", str(out)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    keys = {
        "distance_km",
        "duration_s",
        "harvested_energy_j",
        "harvested_energy_total_j",
        "energy_per_km_wh",
        "mean_harvested_power_w",
        "rms_weighted_acceleration_m_s2",
        "min_tire_load_n",
        "airborne_time_s",
        "warnings",
    }
    assert keys <= set(data)
    assert data["distance_km"] == pytest.approx(0.048)
    assert data["energy_per_km_wh"] == pytest.approx(
        data["harvested_energy_total_j"] / 3600 / data["distance_km"]
    )
    header = (out / "time_history.csv").read_text("utf-8").splitlines()[0].split(",")
    for column in ("time_s", "speed_m_s", "distance_m", "road_1_m", "profile_1_m"):
        assert column in header
    assert "harvested_power_1_w" in header and (out / "drive.png").exists()
    # The files are never replaced without --force (checked before the run).
    assert main(["drive", "--cycle", str(cycle), "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err


def test_drive_cli_rejects_a_bad_cycle(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,speed\n0,1\n", "utf-8")
    assert main(["drive", "--cycle", str(bad)]) == 2
    assert "expected header" in capsys.readouterr().err
    assert main(["drive", "--cycle", "udds", "--waviness", "5"]) == 2


def test_segments_join_continuously_and_their_slope_is_the_height_derivative():
    from regen_suspension.roads.profiles import Sinusoid

    first, second = Sinusoid(0.01, 2.0), Sinusoid(0.03, 0.5)
    road = drives.SegmentedProfile([0.0, 10.0], [first, second])
    s = np.linspace(0.0, 20.0, 200001)
    h = road.height(s)
    np.testing.assert_allclose(h[s < 10.0], first.height(s[s < 10.0]), atol=1e-15)
    after = s >= 10.0 + drives.JOINT_M
    np.testing.assert_allclose(h[after], second.height(s[after] - 10.0), atol=1e-15)
    # The slope integrates to the height (the joint included): trapezoid to 1e-8 m.
    integral = np.r_[0.0, np.cumsum(np.diff(s) * 0.5 * (road.slope(s)[1:] + road.slope(s)[:-1]))]
    assert np.max(np.abs(h[0] + integral - h)) < 1e-8


def test_drive_cli_on_segments_of_classes_and_a_crg_file(tmp_path, capsys):
    """100 m of class B, the 22 m handmade CRG surface (20 m of it, 1 m joint), class D."""
    crg = Path(__file__).parents[1] / "data" / "opencrg" / "handmade_straight.crg"
    segments = tmp_path / "segments.csv"
    segments.write_text(f"length_m,road\n100,B\n20,{crg}\n100,d\n", "utf-8")
    cycle = tmp_path / "cycle.csv"
    cycle.write_text("time_s,speed_m_s\n0,10\n20,10\n", "utf-8")
    argv = ["drive", "--cycle", str(cycle), "--segments", str(segments), "--json"]
    assert main(argv) == 0, capsys.readouterr().err
    assert json.loads(capsys.readouterr().out)["road"] == "segments"
    # 200 m of drive + wheelbase > 220 m of segments? No: a too-short road is an input error.
    cycle.write_text("time_s,speed_m_s\n0,10\n30,10\n", "utf-8")
    assert main(argv) == 2
    assert "segments cover" in capsys.readouterr().err


def test_drive_with_the_tire_envelope_feels_the_envelope(tmp_path, capsys):
    cycle = tmp_path / "cycle.csv"
    cycle.write_text("time_s,speed_m_s\n0,5\n6,5\n", "utf-8")
    out = tmp_path / "out"
    argv = ["drive", "--cycle", str(cycle), "--tire", "envelope", "--tire-radius", "0.3"]
    assert main([*argv, "--road-class", "E", "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["tire"] == "envelope"
    table = np.genfromtxt(out / "time_history.csv", delimiter=",", names=True)
    lift = table["road_1_m"] - table["profile_1_m"]
    # The ring rests on the highest point within reach: never below the surface under it.
    assert lift.min() >= -1e-12 and lift.max() > 1e-4


def test_motion_rectifier_drive_on_a_rough_road(tmp_path, capsys):
    """The MMR sedan from rest over a class-C road: it once stopped as "clutch chatter" at
    the drive's sampling, and then (a clutch opened at rest by rounding noise) harvested
    nothing with its wheels in the air. Now its clutches switch, it harvests and its ledger
    closes; the JSON carries the clutch fields as simulate's does."""
    cycle = tmp_path / "cycle.csv"
    cycle.write_text("time_s,speed_m_s\n0,0\n1,0\n4,20\n8,20\n", "utf-8")
    vehicle = Path(__file__).resolve().parents[2] / "examples" / "mmr_sedan.toml"
    argv = ["drive", "--vehicle", str(vehicle), "--cycle", str(cycle), "--model", "nonlinear"]
    assert main([*argv, "--road-class", "C", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert all(0.5 < f < 1.0 for f in data["engaged_fraction"])
    assert data["clutch_events"] > 20 and all(e >= 0 for e in data["flywheel_energy_end_j"])
    # About 300 W in all at 20 m/s on class C (the HWFET mean is 298 W): not a stuck clutch.
    assert data["mean_harvested_power_w"] > 100.0
    assert max(data["airborne_time_s"]) < 0.1
    assert data["relative_energy_residual"] < 2e-3


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_drive_reports_the_store_of_a_vehicle_with_electronics(tmp_path, capsys, model):
    """The storage keys of the electronics chain, closing on the drive's own load energy."""
    cycle = tmp_path / "cycle.csv"
    cycle.write_text("time_s,speed_m_s\n0,0\n2,8\n6,8\n8,0\n", "utf-8")
    vehicle = Path(__file__).resolve().parents[2] / "examples" / "electronics_sedan.toml"
    out = tmp_path / "out"
    argv = ["drive", "--vehicle", str(vehicle), "--cycle", str(cycle), "--model", model]
    assert main([*argv, "--json", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("stored_energy_j", "converter_loss_j", "storage_loss_j", "curtailed_j"):
        assert data[key] >= 0.0
    assert isinstance(data["self_powered"], bool)
    level = "soc" if data["storage_kind"] == "battery" else "storage_voltage_v"
    assert level in data
    header = (out / "time_history.csv").read_text("utf-8").splitlines()[0].split(",")
    assert level in header
    # What the converter is offered is what the loads collected (the drive's ledger).
    offered = sum(data[k] for k in ("stored_energy_j", "converter_loss_j", "storage_loss_j"))
    offered += data["electronics_energy_j"] + data["curtailed_j"] - data["unmet_j"]
    assert offered == pytest.approx(data["harvested_energy_total_j"], rel=1e-3)
