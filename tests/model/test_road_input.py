"""Road input of the state space: the height response G_h + j w G_hdot and the road-velocity
form, against the direct harmonic solve (K - w^2 M + j w C) Q = (K_road + j w C_road) H."""

import numpy as np
import pytest

from regen_suspension.linear import harmonic
from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import (
    height_response,
    road_response,
    vehicle_state_space,
)
from regen_suspension.vehicle import load_vehicle, paper_vehicle

OMEGA = np.array([0.7, 8.4, 31.0, 54.0, 140.0, 628.0])  # rad/s, through both mode groups
OUTPUTS = ("heave", "pitch", "unsprung_1", "travel_2", "tire_load_total_3", "travel_rate_4")


@pytest.fixture(scope="module", params=["paper", "truck_6.toml"])
def model(request, examples_dir):
    v = paper_vehicle() if request.param == "paper" else load_vehicle(examples_dir / request.param)
    return VehicleModel(v)


def _direct(model, unit):
    """The outputs' complex amplitudes per metre of road height under ``unit`` (0-based)."""
    road = np.zeros(model.n_units)
    road[unit] = 1.0
    r = harmonic.direct(model, OMEGA, road)
    Q = r.q
    jw = 1j * OMEGA[:, None]
    travel = Q @ model.deflection_matrix.T
    tire = harmonic.tire_load_amplitude(model, r)
    return np.stack(
        [Q[:, 0], Q[:, 2], Q[:, 3], travel[:, 1], tire[:, 2], (jw * travel)[:, 3]], axis=1
    )


def test_height_response_equals_the_direct_harmonic_solve(model):
    G = height_response(model, OUTPUTS, 1j * OMEGA)
    for unit in range(model.n_units):
        expected = _direct(model, unit)
        scale = np.abs(expected).max(axis=0)
        np.testing.assert_allclose(
            np.abs(G[:, :, unit] - expected) / scale, 0.0, atol=1e-9, err_msg=f"unit {unit}"
        )


def test_height_channel_alone_misses_the_tire_damping(model):
    """The h_l column without s G_hdot is off by about c omega / k: the 3.1 % at 100 Hz."""
    s = 2j * np.pi * np.array([100.0])
    alone = road_response(model, ("tire_load_total_1",), s)[:, :, 0]
    full = height_response(model, ("tire_load_total_1",), s)[:, :, 0]
    u = model.vehicle.units[0]
    expected = u.tire_damping * abs(s[0]) / u.tire_stiffness
    got = abs(alone[0, 0] - full[0, 0]) / abs(full[0, 0])
    assert got == pytest.approx(expected / np.sqrt(1 + expected**2), rel=1e-6)


def test_road_velocity_form_is_the_height_response_per_road_velocity(model):
    sys = vehicle_state_space(model, coordinates="road_velocity")
    N = model.n_units
    assert list(sys.input_labels) == [f"hdot_{i}" for i in range(1, N + 1)]
    assert list(sys.state_labels)[-N:] == [f"h_{i}" for i in range(1, N + 1)]
    labels = list(sys.output_labels)
    rows = [labels.index(name) for name in OUTPUTS]
    G = height_response(model, OUTPUTS, 1j * OMEGA)
    for k, w in enumerate(OMEGA):
        per_velocity = np.asarray(sys(1j * w))[rows]
        np.testing.assert_allclose(per_velocity * (1j * w), G[k], rtol=1e-8, atol=1e-12)
    # N integrators at 0 (the road heights), the vehicle's modes otherwise.
    poles = np.sort(np.abs(np.linalg.eigvals(sys.A)))
    assert np.all(poles[:N] < 1e-9) and poles[N] > 1e-3
