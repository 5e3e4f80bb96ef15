"""Spectra of the paper's quantities: definitions, superposition, closed-form mean powers."""

import numpy as np
import pytest

from regen_suspension.linear import harmonic
from regen_suspension.linear.modes import natural_modes
from regen_suspension.linear.spectra import compute_spectra, frequency_grid
from regen_suspension.model import VehicleModel
from regen_suspension.tables import read_csv
from regen_suspension.vehicle import paper_vehicle

VEHICLE = paper_vehicle()
OMEGA = np.linspace(0.5, 100.0, 400)


@pytest.fixture(scope="module")
def right():
    return compute_spectra(VEHICLE, OMEGA, "right", damping_scale=0.5)


def test_columns_are_amplitudes_of_the_complex_response(right):
    c = right.columns()
    q = right.response.q
    w = right.omega
    np.testing.assert_allclose(c["heave_m"], np.abs(q[:, 0]))
    np.testing.assert_allclose(c["roll_rate_rad_s"], w * np.abs(q[:, 1]))
    np.testing.assert_allclose(c["pitch_acc_rad_s2"], w**2 * np.abs(q[:, 2]))
    for i, u in enumerate(VEHICLE.units, start=1):
        Z = q[:, 0] + u.y * q[:, 1] - u.x * q[:, 2]  # Eq. 3, independent of the model's map
        np.testing.assert_allclose(c[f"body_point_{i}_m"], np.abs(Z), rtol=1e-12)
        np.testing.assert_allclose(c[f"unsprung_{i}_rate_m_s"], w * np.abs(q[:, 2 + i]))
        np.testing.assert_allclose(
            c[f"deflection_{i}_acc_m_s2"], w**2 * np.abs(Z - q[:, 2 + i]), rtol=1e-12
        )
    alpha = right.isolation_factors
    np.testing.assert_allclose(alpha["displacement"][:, 0], c["heave_m"])
    np.testing.assert_allclose(alpha["velocity"][:, 3], c["body_point_3_rate_m_s"])
    np.testing.assert_allclose(alpha["acceleration"][:, 4], c["body_point_4_acc_m_s2"])


def test_mean_powers_match_closed_form(right):
    """<P_l> = (1/2) Re(conj(z_l') (k_l + j w c_l) H_l); <P^_l> = (1/2) C_l |Z_l' - z_l'|^2."""
    model = right.model
    w = right.omega[:, None]
    v = right.response.velocity
    k = np.array([u.tire_stiffness for u in model.vehicle.units])
    c = np.array([u.tire_damping for u in model.vehicle.units])
    C = np.array([u.harvester_damping for u in model.vehicle.units])
    road = right.response.road
    p_in = harmonic.mean_product(v[:, 3:], (k + 1j * w * c) * road)
    rel = v @ model.deflection_matrix.T
    np.testing.assert_allclose(right.powers.input_power_w, p_in, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(
        right.powers.harvested_power_w, 0.5 * C * np.abs(rel) ** 2, rtol=1e-9
    )
    cols = right.columns()
    np.testing.assert_allclose(
        cols["collection_ratio"],
        cols["harvested_power_total_w"] / cols["input_power_total_w"],
        rtol=1e-12,
    )
    # Only units 1 and 3 meet the road, so only they take power from it.
    assert not right.powers.input_power_w[:, [1, 3]].any()


def test_left_plus_right_is_the_symmetric_road_and_scaling_with_height():
    both = compute_spectra(VEHICLE, OMEGA, "all")
    left = compute_spectra(VEHICLE, OMEGA, "left")
    right = compute_spectra(VEHICLE, OMEGA, [1, 3], height=0.2)
    np.testing.assert_allclose(
        left.response.q + right.response.q / 0.2,
        both.response.q,
        rtol=0,
        atol=1e-12 * np.abs(both.response.q).max(),
    )
    unit = compute_spectra(VEHICLE, OMEGA, "right")
    np.testing.assert_allclose(right.columns()["heave_m"], 0.2 * unit.columns()["heave_m"])
    np.testing.assert_allclose(right.harvested_power_total, 0.04 * unit.harvested_power_total)
    np.testing.assert_allclose(
        right.isolation_factors["displacement"], unit.isolation_factors["displacement"], rtol=1e-12
    )
    np.testing.assert_allclose(unit.speed, OMEGA)  # beta = 1 rad/m: V = omega


def test_modal_and_direct_spectra_agree():
    a = compute_spectra(VEHICLE, OMEGA, "right", method="modal").columns()
    b = compute_spectra(VEHICLE, OMEGA, "right", method="direct").columns()
    for key in ("heave_m", "unsprung_1_m", "harvested_power_total_w"):
        np.testing.assert_allclose(a[key], b[key], rtol=1e-9)


def test_csv_round_trip(tmp_path, right):
    path = right.to_csv(tmp_path / "s.csv")
    table = read_csv(path)
    assert list(table) == list(right.columns())
    np.testing.assert_array_equal(table["deflection_2_m"], right.columns()["deflection_2_m"])


def test_frequency_grid_is_dense_near_every_natural_frequency():
    model = VehicleModel(VEHICLE)
    grid = frequency_grid(model, 100.0, step=0.1, fine_step=0.01, band=0.05)
    assert np.all(np.diff(grid) > 0) and grid[0] > 0 and grid[-1] <= 100.0 + 1e-9
    for w in natural_modes(model).omega:
        near = grid[np.abs(grid - w) < 0.05 * w]
        assert np.max(np.diff(near)) <= 0.01 + 1e-9
    with pytest.raises(ValueError):
        frequency_grid(model, 100.0, step=0.01, fine_step=0.1)


def test_bad_arguments():
    with pytest.raises(ValueError, match="method"):
        compute_spectra(VEHICLE, OMEGA, method="fft")
    with pytest.raises(ValueError, match="height"):
        compute_spectra(VEHICLE, OMEGA, height=0.0)
    with pytest.raises(ValueError, match="out of range"):
        compute_spectra(VEHICLE, OMEGA, [5])
