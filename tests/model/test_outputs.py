"""The generated outputs (body points, travel, tire loads) against the formulas they replace.

The references are the runtime's former hand-written formulas, written from the vehicle's
fields: Z_l = z + y_l theta_X - x_l theta_Y, s_l = Z_l - z_l, tire loads k (h - z) and
k (h - z) + c (h' - z').
"""

import numpy as np
import pytest

from regen_suspension.full_vehicle.static import static_state
from regen_suspension.full_vehicle.validity import linear_tire_load
from regen_suspension.model import VehicleModel
from regen_suspension.model.batch import batch_output_matrices, parameter_matrix
from regen_suspension.vehicle import load_vehicle, paper_vehicle


@pytest.fixture(scope="module", params=["paper", "rotary_sedan.toml", "truck_6.toml"])
def model(request, examples_dir):
    v = paper_vehicle() if request.param == "paper" else load_vehicle(examples_dir / request.param)
    return VehicleModel(v)


def _fields(model, key):
    return np.array([getattr(u, key) for u in model.vehicle.units])


def _old_body_point(model):
    T = np.zeros((model.n_units, model.n_dofs))
    for i, u in enumerate(model.vehicle.units):
        T[i, :3] = (1.0, u.y, -u.x)
    return T


def test_body_point_and_deflection_equal_the_former_formulas(model):
    T = _old_body_point(model)
    unsprung = np.hstack([np.zeros((model.n_units, 3)), np.eye(model.n_units)])
    np.testing.assert_array_equal(model.body_point_matrix, T)
    np.testing.assert_array_equal(model.deflection_matrix, T - unsprung)


def test_output_matrices_equal_the_former_formulas(model):
    N, n = model.n_units, model.n_dofs
    k, c = _fields(model, "tire_stiffness"), _fields(model, "tire_damping")
    deflection = _old_body_point(model) - np.hstack([np.zeros((N, 3)), np.eye(N)])
    zeros_q, zeros_u, eye = np.zeros((N, n)), np.zeros((N, 2 * N)), np.eye(N)
    unsprung = np.hstack([np.zeros((N, 3)), eye])
    expected = {
        "body_point": (np.hstack([_old_body_point(model), zeros_q]), zeros_u),
        "travel": (np.hstack([deflection, zeros_q]), zeros_u),
        "travel_rate": (np.hstack([zeros_q, deflection]), zeros_u),
        "tire_deflection": (np.hstack([-unsprung, zeros_q]), np.hstack([eye, 0 * eye])),
        "tire_spring_load": (
            np.hstack([-k[:, None] * unsprung, zeros_q]),
            np.hstack([np.diag(k), 0 * eye]),
        ),
        "tire_load": (
            np.hstack([-k[:, None] * unsprung, -c[:, None] * unsprung]),
            np.hstack([np.diag(k), np.diag(c)]),
        ),
    }
    assert set(model.output_matrices) == set(expected)
    for name, (C, D) in expected.items():
        np.testing.assert_array_equal(model.output_matrices[name][0], C, err_msg=name)
        np.testing.assert_array_equal(model.output_matrices[name][1], D, err_msg=name)


def test_outputs_function_equals_its_matrices_and_the_energy_power(model):
    N = model.n_units
    rng = np.random.default_rng(3)
    x = rng.standard_normal((5, 2 * model.n_dofs)) * 0.01
    h, h_dot = rng.standard_normal((5, N)) * 0.01, rng.standard_normal((5, N)) * 0.1
    out = model.evaluate("outputs", x=x, h=h, h_dot=h_dot, p=model.p, load_share=model.load_share)
    for name in model.output_matrices:
        expected = model.linear_output(name, x, h, h_dot)
        np.testing.assert_allclose(out[name], expected, rtol=1e-12, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(
        out["harvested_power"], model.energy(x, h, h_dot)["harvested_power"], rtol=1e-13
    )


def test_batched_output_matrices_equal_the_single_vehicle(model):
    P = parameter_matrix([model.vehicle, model.vehicle])
    names = ("travel_rate", "tire_load")
    out = batch_output_matrices(model.n_units, P, names=names)
    for name in names:
        for C_or_D, single in zip(out[name], model.output_matrices[name], strict=True):
            np.testing.assert_array_equal(C_or_D[1], single)


def test_linear_tire_load_equals_the_former_formula(model):
    N = model.n_units
    static = static_state(model)
    rng = np.random.default_rng(4)
    q, v = rng.standard_normal((7, model.n_dofs)), rng.standard_normal((7, model.n_dofs))
    h, h_dot = rng.standard_normal((7, N)), rng.standard_normal((7, N))
    k, c = _fields(model, "tire_stiffness"), _fields(model, "tire_damping")
    old = static.tire_load + k * (h - q[:, 3:]) + c * (h_dot - v[:, 3:])
    np.testing.assert_allclose(linear_tire_load(model, static, q, v, h, h_dot), old, rtol=1e-13)
