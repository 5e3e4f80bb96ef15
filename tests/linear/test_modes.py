"""Natural modes of the case study reproduce the paper's Table 1."""

import numpy as np
import pytest

from regen_suspension.linear.modes import natural_modes
from regen_suspension.model import VehicleModel
from regen_suspension.vehicle import load_vehicle, paper_vehicle

# Table 1 as printed (MODEL.md): f (Hz), omega (rad/s), symmetry.
TABLE_1 = [
    (1.3274, 8.3401, "AS"),
    (1.3414, 8.4280, "S"),
    (1.5682, 9.8530, "S"),
    (8.5404, 53.659, "AS"),
    (8.5560, 53.757, "S"),
    (8.6366, 54.267, "AS"),
    (8.6450, 54.317, "S"),
]


@pytest.fixture(scope="module")
def paper_modes():
    model = VehicleModel(paper_vehicle())
    return model, natural_modes(model)


def test_frequencies_match_table_1_to_printed_digits(paper_modes):
    _, modes = paper_modes
    f = modes.frequencies_hz
    printed = np.array([row[0] for row in TABLE_1])
    # Six of seven agree after rounding to the printed 4 decimals. Mode 6 computes to
    # 8.63654 Hz against a printed 8.6366 (0.6 of the last digit): reported, not tuned.
    rounded = np.round(f, 4)
    assert list(rounded[[0, 1, 2, 3, 4, 6]]) == list(printed[[0, 1, 2, 3, 4, 6]])
    assert abs(f[5] - printed[5]) < 1e-4


def test_angular_frequencies_match_table_1(paper_modes):
    """The paper's omega column is not exactly 2 pi f (e.g. 2 pi 1.3274 = 8.3403, printed
    8.3401); ours agree with it to 5e-5 relative."""
    _, modes = paper_modes
    printed = np.array([row[1] for row in TABLE_1])
    np.testing.assert_allclose(modes.omega, printed, rtol=5e-5)


def test_symmetry_column(paper_modes):
    _, modes = paper_modes
    assert modes.symmetry == tuple(row[2] for row in TABLE_1)


def test_dominant_motions(paper_modes):
    _, modes = paper_modes
    assert modes.motion[0] == "body roll"
    assert modes.motion[1].startswith("body heave-pitch")
    assert modes.motion[2].startswith("body heave-pitch")
    assert modes.motion[3:] == (
        "unsprung rear, roll",
        "unsprung rear, heave",
        "unsprung front, roll",
        "unsprung front, heave",
    )


def test_mass_normalised_and_orthogonal(paper_modes):
    model, modes = paper_modes
    m = model.matrices
    Phi = modes.shapes
    np.testing.assert_allclose(Phi.T @ m.M @ Phi, np.eye(7), atol=1e-12)
    np.testing.assert_allclose(Phi.T @ m.K @ Phi, np.diag(modes.omega**2), atol=1e-8)


def test_asymmetric_vehicle_has_no_symmetry_labels():
    from dataclasses import replace

    vehicle = paper_vehicle()
    units = list(vehicle.units)
    units[0] = replace(units[0], spring_stiffness=40e3)
    modes = natural_modes(VehicleModel(replace(vehicle, units=tuple(units))))
    assert set(modes.symmetry) == {"none"}


def test_truck_modes(examples_dir):
    model = VehicleModel(load_vehicle(examples_dir / "truck_6.toml"))
    modes = natural_modes(model)
    assert len(modes.omega) == 9
    assert set(modes.symmetry) <= {"S", "AS"}
    assert np.all(np.diff(modes.omega) > 0)


def test_multi_axle_labels_are_axle_numbers_and_match_the_shapes(examples_dir):
    """Truck: axles numbered from the front (as in sweep files); the tandem's modes share
    their energy between axles 2 and 3, so they are named for both, with the relative phase
    read off the shapes."""
    from regen_suspension.vehicle import load_vehicle

    model = VehicleModel(load_vehicle(examples_dir / "truck_6.toml"))
    modes = natural_modes(model)
    assert modes.motion[3:] == (
        "unsprung axle 1, roll",
        "unsprung axle 1, heave",
        "unsprung axles 2+3, roll, out of phase",
        "unsprung axles 2+3, heave, out of phase",
        "unsprung axles 2+3, roll, in phase",
        "unsprung axles 2+3, heave, in phase",
    )
    z = modes.shapes[3:]  # units 3, 4 on axle 2 and 5, 6 on axle 3 (left, right alternate)
    for i, together in ((5, False), (6, False), (7, True), (8, True)):
        axle2, axle3 = z[2:4, i], z[4:6, i]
        if "heave" in modes.motion[i]:
            same = np.sign(axle2.sum()) == np.sign(axle3.sum())
        else:
            same = np.sign(axle2[0] - axle2[1]) == np.sign(axle3[0] - axle3[1])
        assert same == together, modes.motion[i]
