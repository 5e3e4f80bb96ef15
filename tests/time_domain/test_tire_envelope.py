"""``--tire envelope`` in time-domain runs: the profile the tire feels, and its forces."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.cli.common import with_tire_radius
from regen_suspension.model import VehicleModel
from regen_suspension.time_domain.runs import build_road, run_road
from regen_suspension.vehicle import resolve_vehicle

R = 0.3


def _runs(road: str, height: float, wavenumber: float = 1.0, duration: float = 1.5):
    vehicle = with_tire_radius(resolve_vehicle(None), R)
    model = VehicleModel(vehicle)
    out = {}
    for tire in ("point", "envelope"):
        road_input = build_road(
            vehicle, road, 10.0, duration, height=height, wavenumber=wavenumber, tire=tire
        )
        out[tire] = run_road(model, road_input, duration, dt=0.0005, kind="nonlinear")
    return out


@pytest.mark.parametrize(("road", "height"), [("step", 0.1), ("ramp", 0.2)])
def test_envelope_lowers_the_peak_tire_force(road, height):
    runs = _runs(road, height)
    peak = {k: float(np.max(r.tire_load)) for k, r in runs.items()}
    assert peak["envelope"] < peak["point"]
    cols = runs["envelope"].columns()
    # road_<i>_m is what the tire feels, profile_<i>_m the surface under the wheel centre.
    assert np.max(cols["road_1_m"] - cols["profile_1_m"]) > 1e-3
    assert np.all(cols["road_1_m"] >= cols["profile_1_m"] - 1e-12)


def test_long_wavelength_sine_gives_the_point_contact_result():
    """20 m wavelength, 5 mm: the envelope differs from the surface by R h'^2 / 2 ~ 1e-7 m."""
    runs = _runs("sine", 0.005, wavenumber=2 * math.pi / 20.0, duration=2.0)
    point, envelope = (runs[k].ledger.total_harvested_j for k in ("point", "envelope"))
    assert envelope == pytest.approx(point, rel=1e-4)
    loads = [np.max(runs[k].tire_load) for k in ("point", "envelope")]
    assert loads[1] == pytest.approx(loads[0], rel=1e-4)


def test_simulate_cli_envelope_needs_a_radius(capsys):
    argv = ["simulate", "--road", "step", "--height", "0.1", "--speed", "10", "--tire", "envelope"]
    assert main(argv) == 2
    assert "tire_radius" in capsys.readouterr().err
    assert main([*argv, "--tire-radius", "0.3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["tire"] == "envelope"


def test_semi_active_runs_with_the_envelope(capsys):
    argv = ["semi-active", "--road-class", "C", "--speed", "20", "--duration", "2"]
    argv += ["--warmup", "0.5", "--law", "skyhook", "--tire", "envelope", "--tire-radius", "0.3"]
    assert main([*argv, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["settings"]["tire"] == "envelope"
