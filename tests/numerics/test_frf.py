"""Fast frequency responses: closed forms, python-control, defective fallback, stacks, errors."""

import control as ct
import numpy as np
import pytest

from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import vehicle_state_space
from regen_suspension.numerics.frf import frequency_response, frequency_response_data
from regen_suspension.vehicle import paper_vehicle

OMEGA = np.geomspace(0.1, 2000.0, 700)


def channel_error(ours, ref):
    """Max error of each channel relative to its own peak over frequency."""
    return np.max(np.abs(ours - ref) / np.abs(ref).max(axis=-1, keepdims=True))


@pytest.fixture(scope="module")
def vehicle_sys():
    return vehicle_state_space(VehicleModel(paper_vehicle()))


def test_sdof_closed_form():
    m, c, k = 80.0, 400.0, 2e5
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0], [1.0 / m]])
    C = np.array([[1.0, 0.0], [0.0, 1.0], [-k / m, -c / m]])  # displacement, velocity, accel.
    D = np.array([[0.0], [0.0], [1.0 / m]])
    H = frequency_response((A, B, C, D), OMEGA)
    x = 1.0 / (k - m * OMEGA**2 + 1j * c * OMEGA)
    exact = np.stack([x, 1j * OMEGA * x, -(OMEGA**2) * x])[:, None, :]
    assert H.shape == (3, 1, OMEGA.size)
    assert channel_error(H, exact) < 1e-12


def test_vehicle_matches_python_control(vehicle_sys):
    H = frequency_response(vehicle_sys, OMEGA)
    ref = ct.frequency_response(vehicle_sys, OMEGA).frdata
    assert H.shape == (vehicle_sys.noutputs, vehicle_sys.ninputs, OMEGA.size)
    assert channel_error(H, ref) < 1e-10
    assert channel_error(frequency_response(vehicle_sys, OMEGA, method="solve"), ref) < 1e-12


def test_real_and_complex_eigenvalues_match_direct_solve():
    rng = np.random.default_rng(3)
    # Real eigenvalues -1, -5 and a lightly damped pair, in a random basis.
    blocks = np.zeros((4, 4))
    blocks[0, 0], blocks[1, 1] = -1.0, -5.0
    blocks[2:, 2:] = [[-0.2, 30.0], [-30.0, -0.2]]
    T = rng.standard_normal((4, 4))
    A = T @ blocks @ np.linalg.inv(T)
    B, C, D = rng.standard_normal((4, 3)), rng.standard_normal((2, 4)), rng.standard_normal((2, 3))
    eye = np.eye(4)
    ref = np.stack([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in OMEGA], axis=-1)
    assert channel_error(frequency_response((A, B, C, D), OMEGA, method="modal"), ref) < 1e-10


def test_defective_matrix_falls_back_to_solves():
    A = np.array([[-1.0, 1.0], [0.0, -1.0]])  # Jordan block: no eigenvector basis
    B = np.eye(2)
    C = np.eye(2)
    D = np.zeros((2, 2))
    s = 1j * OMEGA
    exact = np.zeros((2, 2, OMEGA.size), dtype=complex)
    exact[0, 0] = exact[1, 1] = 1.0 / (s + 1.0)
    exact[0, 1] = 1.0 / (s + 1.0) ** 2
    H = frequency_response((A, B, C, D), OMEGA)
    assert np.max(np.abs(H - exact)) < 1e-13
    assert np.max(np.abs(frequency_response((A, B, C, D), OMEGA, method="solve") - exact)) < 1e-13


def test_stack_equals_each_system(vehicle_sys):
    scaled = [1.0, 0.5, 2.0]
    A = np.stack([vehicle_sys.A * s for s in scaled])
    B, C, D = vehicle_sys.B, vehicle_sys.C, vehicle_sys.D
    H = frequency_response((A, B, C, D), OMEGA)  # B, C, D broadcast over the stack
    assert H.shape == (3, vehicle_sys.noutputs, vehicle_sys.ninputs, OMEGA.size)
    for i in range(3):
        np.testing.assert_allclose(H[i], frequency_response((A[i], B, C, D), OMEGA), rtol=1e-13)


def test_named_frequency_response_data(vehicle_sys):
    frd = frequency_response_data(vehicle_sys, OMEGA)
    assert frd.output_labels == vehicle_sys.output_labels
    assert frd.input_labels == vehicle_sys.input_labels
    ref = ct.frequency_response(vehicle_sys, OMEGA).frdata
    assert channel_error(frd.frdata, ref) < 1e-10


@pytest.mark.parametrize(
    ("system", "omega", "kwargs", "message"),
    [
        ((np.ones((2, 3)), np.ones((2, 1)), np.ones((1, 2)), np.ones((1, 1))), [1.0], {}, "square"),
        ((np.eye(2), np.ones((3, 1)), np.ones((1, 2)), np.ones((1, 1))), [1.0], {}, "B must"),
        ((-np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.ones((1, 1))), [np.nan], {}, "omega"),
        (
            (-np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.ones((1, 1))),
            [1.0],
            {"method": "x"},
            "method",
        ),
        (ct.ss(0.5, 1.0, 1.0, 0.0, dt=0.1), [1.0], {}, "continuous"),
    ],
)
def test_bad_input_is_rejected(system, omega, kwargs, message):
    with pytest.raises(ValueError, match=message):
        frequency_response(system, omega, **kwargs)


def test_out_buffer_is_filled_and_validated():
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    B = np.array([[0.0], [1.0]])
    C = np.eye(2)
    D = np.zeros((2, 1))
    w = np.linspace(0.1, 10.0, 50)
    fresh = frequency_response((A, B, C, D), w)
    buffer = np.empty_like(fresh)
    assert frequency_response((A, B, C, D), w, out=buffer) is buffer
    np.testing.assert_array_equal(buffer, fresh)
    with pytest.raises(ValueError, match="out must be"):
        frequency_response((A, B, C, D), w, out=np.empty((2, 1, 49), complex))
