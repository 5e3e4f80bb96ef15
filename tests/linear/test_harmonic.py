"""Harmonic steady state: mode summation (coupled modal damping) vs the direct solve.

The two methods share only the matrices. A third, independent reference is the generated
first-order state space, X = (j w I - A)^-1 B [H; j w H]. Errors are measured per frequency in
the kinetic-energy norm ||x||_M = sqrt(x^H M x), relative to the reference's norm: one number
per frequency for the whole response, so a component that is (near) zero, such as the roll
under a symmetric road, cannot inflate it, and nothing small is hidden behind a large one
either (the mass weights put every DOF in units of sqrt(J) per m of road).
"""

from pathlib import Path

import numpy as np
import pytest

from regen_suspension.linear import harmonic
from regen_suspension.linear.modes import natural_modes
from regen_suspension.model import VehicleModel
from regen_suspension.roads import profiles as roads
from regen_suspension.vehicle import load_vehicle, paper_vehicle

TRUCK = Path(__file__).resolve().parents[2] / "examples" / "truck_6.toml"
# Whole band: quasi-static to well past wheel hop (the paper's spectra reach 100 rad/s).
OMEGA = np.concatenate([[0.0], np.geomspace(1e-3, 400.0, 3000)])


def _model(name):
    return VehicleModel(paper_vehicle() if name == "paper" else load_vehicle(TRUCK))


def _relative_error(model, q, q_ref):
    """max over omega of ||q - q_ref||_M / ||q_ref||_M."""
    w = np.sqrt(np.diag(model.matrices.M))
    return np.max(np.linalg.norm((q - q_ref) * w, axis=1) / np.linalg.norm(q_ref * w, axis=1))


def _road(model, which):
    units = model.vehicle.units
    hit = roads.hit_units([u.y for u in units], which)
    return roads.harmonic_road_phasors([u.x for u in units], hit, 1.0)


def _state_space_reference(model, omega, road):
    A, B = model.state_space
    n = model.n_dofs
    out = []
    for w, h in zip(omega, road, strict=True):
        x = np.linalg.solve(1j * w * np.eye(2 * n) - A, B @ np.concatenate([h, 1j * w * h]))
        out.append(x[:n])
    return np.array(out)


@pytest.mark.parametrize("vehicle", ["paper", "truck"])
@pytest.mark.parametrize("which", ["all", "right"])
def test_mode_summation_matches_direct_solution_over_the_whole_band(vehicle, which):
    model = _model(vehicle)
    road = _road(model, which)
    modal = harmonic.modal(model, OMEGA, road)
    direct = harmonic.direct(model, OMEGA, road)
    assert _relative_error(model, modal.q, direct.q) < 1e-10
    # Body DOFs alone (tiny at high frequency next to the wheels) agree as tightly, so the
    # whole-vector norm does not hide them.
    body = slice(0, 3)
    w = np.sqrt(np.diag(model.matrices.M))[body]
    err = np.linalg.norm((modal.q[:, body] - direct.q[:, body]) * w, axis=1)
    assert np.max(err / np.linalg.norm(direct.q[:, body] * w, axis=1)) < 1e-10


@pytest.mark.parametrize("vehicle", ["paper", "truck"])
def test_direct_solution_matches_the_generated_state_space(vehicle):
    model = _model(vehicle)
    omega = OMEGA[::25]
    road = np.broadcast_to(_road(model, "right"), (omega.size, model.n_units))
    direct = harmonic.direct(model, omega, road)
    assert _relative_error(model, direct.q, _state_space_reference(model, omega, road)) < 1e-10


def test_modal_damping_is_not_diagonal_so_the_coupling_matters():
    """Dropping the off-diagonal modal damping changes the answer by far more than 1e-10."""
    model = _model("paper")
    modes = natural_modes(model)
    d = modes.shapes.T @ model.matrices.C @ modes.shapes
    off = d - np.diag(np.diag(d))
    assert np.abs(off).max() > 0.1 * np.abs(np.diag(d)).max()
    road = _road(model, "all")
    w = OMEGA[1:, None]
    forcing = road @ model.matrices.K_road.T + (1j * w * road) @ model.matrices.C_road.T
    eta = (forcing @ modes.shapes) / (modes.omega**2 - w**2 + 1j * w * np.diag(d))
    direct = harmonic.direct(model, OMEGA[1:], road)
    assert _relative_error(model, eta @ modes.shapes.T, direct.q) > 1e-2


def test_static_limit_and_symmetric_road_leaves_roll_at_rounding_level():
    model = _model("paper")
    road = _road(model, "all")
    m = model.matrices
    static = np.linalg.solve(m.K, m.K_road @ road)
    for solve in (harmonic.modal, harmonic.direct):
        q = solve(model, [0.0], road).q[0]
        np.testing.assert_allclose(q, static, rtol=0, atol=1e-12)
        q = solve(model, OMEGA, road).q
        assert np.max(np.abs(q[:, 1])) < 1e-12 * np.max(np.abs(q[:, 2]))


def test_bad_inputs_are_rejected():
    model = _model("paper")
    road = _road(model, "all")
    with pytest.raises(ValueError, match="omega"):
        harmonic.direct(model, [-1.0], road)
    with pytest.raises(ValueError, match="shape"):
        harmonic.modal(model, [1.0], road[:3])
