"""Named state-space models against the generated matrices and a direct frequency-domain solve."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import (
    output_names,
    pade_delay,
    pade_order,
    pade_phase_error,
    pattern_response,
    quasi_static_gain,
    vehicle_state_space,
)
from regen_suspension.numerics.comfort import weighting_gain
from regen_suspension.vehicle import Harvester, paper_vehicle

OMEGAS = (0.7, 8.4, 31.0, 54.0, 140.0)  # rad/s: below, at body and wheel-hop modes, above


@pytest.fixture(scope="module")
def model():
    return VehicleModel(paper_vehicle())


def electrical(vehicle, inductance=0.01, bl=140.0, coil=4.0):
    """Vehicle with RL harvesters of the same damping (R from C = (B l)^2 / (R + r))."""
    units = tuple(
        replace(u, harvester=Harvester(bl, coil, bl**2 / u.harvester_damping - coil, inductance))
        for u in vehicle.units
    )
    return replace(vehicle, units=units)


def response(sys, w):
    """Complex frequency response matrix (outputs x inputs) at omega = w [rad/s]."""
    return np.asarray(sys(1j * w)).reshape(sys.noutputs, sys.ninputs)


def direct(model, w, C=None, extra=None):
    """q per unit road height from (K - w^2 M + j w C) q = (K_road + j w C_road), (n x N)."""
    m = model.matrices
    Z = m.K - w**2 * m.M + 1j * w * (m.C if C is None else C)
    if extra is not None:
        Z = Z + extra
    return np.linalg.solve(Z, m.K_road + 1j * w * m.C_road)


def expected_outputs(model, w, q, road):
    """Outputs (output_names order) for amplitudes q (n x k) and road heights road (N x k)."""
    m = model.matrices
    n, N = model.n_dofs, model.n_units
    k_t, c_t = np.diag(m.K_road[3:]), np.diag(m.C_road[3:])
    v, a = 1j * w * q, -(w**2) * q
    tire = road - q[3:]
    rows = [q, v, a[:3], model.body_point_matrix @ a, a[3:]]
    rows += [model.deflection_matrix @ q, model.deflection_matrix @ v, tire]
    rows += [k_t[:, None] * tire, k_t[:, None] * tire + c_t[:, None] * 1j * w * tire]
    assert sum(r.shape[0] for r in rows) == 2 * n + 3 + 7 * N
    return np.vstack(rows)


def test_matrices_are_the_generated_ones(model):
    A, B = model.state_space
    sys = vehicle_state_space(model)
    np.testing.assert_array_equal(sys.A, A)
    np.testing.assert_array_equal(sys.B, B)
    assert sys.input_labels == [f"h_{i}" for i in range(1, 5)] + [f"hdot_{i}" for i in range(1, 5)]
    assert sys.state_labels[:3] == ["heave", "roll", "pitch"]
    assert list(sys.output_labels) == list(output_names(model))

    emodel = VehicleModel(electrical(paper_vehicle()))
    Ae, Be = emodel.circuit_state_space
    circuit = vehicle_state_space(emodel, kind="circuit")
    np.testing.assert_array_equal(circuit.A, Ae)
    np.testing.assert_array_equal(circuit.B, Be)
    assert circuit.state_labels[-4:] == [f"current_{i}" for i in range(1, 5)]

    bare = VehicleModel(paper_vehicle().with_damping_scale(0.0))
    active = vehicle_state_space(model, kind="active")
    np.testing.assert_array_equal(active.A, bare.state_space[0])
    np.testing.assert_array_equal(active.B[:, :8], bare.state_space[1])
    assert active.input_labels[8:] == [f"f_{i}" for i in range(1, 5)]


def test_frequency_response_equals_direct_solve(model):
    sys = vehicle_state_space(model)
    N = model.n_units
    for w in OMEGAS:
        G = response(sys, w)
        per_height = G[:, :N] + 1j * w * G[:, N:]  # h_l = 1, hdot_l = j w
        expected = expected_outputs(model, w, direct(model, w), np.eye(N))
        np.testing.assert_allclose(
            per_height, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max()
        )


def test_quasi_static_realisation_has_the_same_transfer_and_is_stable(model):
    absolute = vehicle_state_space(model)
    qs = vehicle_state_space(model, coordinates="quasi_static")
    N = model.n_units
    assert qs.input_labels == [f"hdot_{i}" for i in range(1, 5)] + [f"h_{i}" for i in range(1, 5)]
    assert np.all(qs.B[:, N:] == 0.0)  # road heights enter the outputs only
    assert np.linalg.eigvals(qs.A).real.max() < -1.0  # asymptotically stable
    for w in OMEGAS:
        Ga, Gq = response(absolute, w), response(qs, w)
        np.testing.assert_allclose(
            Gq[:, :N] * 1j * w + Gq[:, N:], Ga[:, :N] + 1j * w * Ga[:, N:], rtol=1e-8, atol=1e-8
        )


def test_static_road_height_coefficients(model):
    """h coefficient of the quasi-static outputs = static solve K q = K_road h."""
    qs = vehicle_state_space(model, coordinates="quasi_static")
    N = model.n_units
    Dh = qs.D[:, N:]
    m = model.matrices
    names = list(qs.output_labels)
    # a plane under the units (heave 1 cm, roll 0.02, pitch -0.01): followed without deflection
    x = np.array([u.x for u in model.vehicle.units])
    y = np.array([u.y for u in model.vehicle.units])
    plane = 0.01 + 0.02 * y + 0.01 * x
    warp = np.array([1.0, -1.0, -1.0, 1.0])  # FR, FL, RR, RL: no plane fits
    for h in (plane, warp):
        q = np.linalg.solve(m.K, m.K_road @ h)
        travel = model.deflection_matrix @ q
        got = Dh[[names.index(f"travel_{i}") for i in range(1, N + 1)]] @ h
        np.testing.assert_allclose(got, travel, atol=1e-12)
    assert np.abs(model.deflection_matrix @ quasi_static_gain(model) @ plane).max() < 1e-12
    assert np.abs(model.deflection_matrix @ quasi_static_gain(model) @ warp).min() > 0.1
    for name in ("heave_acc", "roll_acc", "pitch_acc", "travel_rate_1", "heave_rate"):
        assert np.all(Dh[names.index(name)] == 0.0)


def test_active_variant_actuator_response(model):
    sys = vehicle_state_space(model, kind="active")
    bare = VehicleModel(paper_vehicle().with_damping_scale(0.0))
    m = bare.matrices
    Dm = model.deflection_matrix
    for w in (0.9, 8.4, 54.0):
        G = response(sys, w)[:, 8:]
        Z = m.K - w**2 * m.M + 1j * w * m.C
        q = np.linalg.solve(Z, Dm.T)  # f_l pushes body up and unsprung mass down
        expected = expected_outputs(bare, w, q, np.zeros((4, 4)))
        # acceleration outputs are direct functions of f too: the solve already includes them
        np.testing.assert_allclose(G, expected, rtol=1e-9, atol=1e-12 * np.abs(expected).max())
    # energy check: with f = -C_l (Z' - z') the active model is the passive one
    passive = vehicle_state_space(model)
    A_fb = sys.A + sys.B[:, 8:] @ (
        -np.diag([u.harvester_damping for u in model.vehicle.units])
        @ np.hstack([np.zeros((4, 7)), Dm])
    )
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(A_fb)),
        np.sort_complex(np.linalg.eigvals(passive.A)),
        rtol=1e-9,
    )


def test_circuit_variant_equals_complex_damping():
    """Circuit: the harvester is the complex damping (B l)^2 / (R + r + j w L)."""
    vehicle = electrical(paper_vehicle(), inductance=0.02)
    model = VehicleModel(vehicle)
    sys = vehicle_state_space(model, kind="circuit")
    bare = VehicleModel(vehicle.with_damping_scale(0.0))
    N = model.n_units
    h = [u.harvester for u in vehicle.units]
    Dm = model.deflection_matrix
    for w in (0.9, 8.4, 54.0, 300.0):
        impedance = np.array(
            [x.load_resistance + x.coil_resistance + 1j * w * x.inductance for x in h]
        )
        bl = np.array([x.flux_length for x in h])
        extra = 1j * w * Dm.T @ np.diag(bl**2 / impedance) @ Dm
        q = direct(bare, w, extra=extra)
        current = (bl / impedance)[:, None] * (Dm @ (1j * w * q))
        expected = np.vstack([expected_outputs(bare, w, q, np.eye(N)), current])
        G = response(sys, w)
        np.testing.assert_allclose(
            G[:, :N] + 1j * w * G[:, N:], expected, rtol=1e-8, atol=1e-9 * np.abs(expected).max()
        )


def test_pattern_response_with_exact_wheelbase_delay(model):
    """One road profile on units 1 and 3 at 20 m/s: direct solve with e^(-j w tau_l) heights."""
    f = np.array([0.3, 1.35, 8.6, 20.0])
    V = 20.0
    outputs = ["heave", "pitch_acc", "travel_3", "tire_load_1", "heave_acc_Wk"]
    got = pattern_response(model, outputs, f, units=[1, 3], speed=V)
    x = np.array([u.x for u in model.vehicle.units])
    for k, fk in enumerate(f):
        w = 2 * math.pi * fk
        road = np.array([1.0, 0.0, 1.0, 0.0]) * np.exp(-1j * w * (x.max() - x) / V)
        q = direct(model, w) @ road
        expected = expected_outputs(model, w, q[:, None], road[:, None])[:, 0]
        names = list(output_names(model))
        want = [expected[names.index(o)] for o in outputs[:4]]
        np.testing.assert_allclose(got[:4, k], want, rtol=1e-9)
        heave_acc = expected[names.index("heave_acc")]
        assert abs(got[4, k]) == pytest.approx(abs(heave_acc) * weighting_gain("Wk", fk), rel=1e-9)
    per_velocity = pattern_response(model, ["travel_1"], f, per="velocity")
    per_height = pattern_response(model, ["travel_1"], f)
    np.testing.assert_allclose(per_velocity * (2j * np.pi * f), per_height, rtol=1e-12)
    with pytest.raises(ValueError, match="unknown output"):
        pattern_response(model, ["heave_jerk"], f)


def test_pade_delay_is_all_pass_with_the_stated_phase_error():
    tau = 0.127
    w = np.linspace(0.1, 200.0, 400)
    for order in (1, 3, 8, 20, 64):
        p = pade_delay(tau, order)
        assert p.nstates == order
        fr = np.ravel(p.horner(1j * w))
        np.testing.assert_allclose(np.abs(fr), 1.0, atol=1e-7)
        err = np.abs(np.angle(fr * np.exp(1j * w * tau)))
        np.testing.assert_allclose(err, pade_phase_error(order, w * tau), atol=1e-6)
        assert np.linalg.eigvals(p.A).real.max() < 0.0
    # the chosen order meets the budget and one less does not
    for tau, f_max in ((0.127, 17.3), (0.508, 17.3), (0.0635, 40.0)):
        n = pade_order(tau, f_max, 0.01)
        x = np.linspace(0.0, 2 * math.pi * f_max * tau, 512)
        assert pade_phase_error(n, x).max() <= 0.01
        if 1 < n <= 32:
            assert pade_phase_error(n - 1, x).max() > 0.01
    with pytest.raises(ValueError, match="delay"):
        pade_delay(0.0, 4)
    with pytest.raises(ValueError, match="multiple"):
        pade_delay(0.1, 33)


def test_bad_arguments(model):
    with pytest.raises(ValueError, match="kind"):
        vehicle_state_space(model, kind="magnetic")
    with pytest.raises(ValueError, match="coordinates"):
        vehicle_state_space(model, coordinates="modal")
    with pytest.raises(ValueError, match="inductance"):
        vehicle_state_space(model, kind="circuit")


def test_bode_cli_writes_png_and_csv(tmp_path, capsys):
    from regen_suspension.cli import main

    argv = ["bode", "--outputs", "heave_acc,travel_1", "--units", "1,3", "--wheelbase-delay"]
    assert main([*argv, "--points", "50", "--out", str(tmp_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["magnitude"]) == {"0.25 C", "0.5 C", "0.75 C", "1 C"}
    assert np.array(data["magnitude"]["1 C"]).shape == (2, 50)
    assert (tmp_path / "bode.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = (tmp_path / "bode.csv").read_text().splitlines()
    assert len(rows) == 51 and rows[0].startswith("frequency_hz,heave_acc 0.25 C magnitude")
    # Every magnitude column names its unit (per metre of road height by default).
    assert "heave_acc 0.25 C magnitude (m/s^2 per m),heave_acc 0.25 C phase_deg" in rows[0]
    assert "travel_1 1 C magnitude (m per m)" in rows[0]
    f = np.array(data["frequency_hz"])
    model = VehicleModel(paper_vehicle())
    expected = np.abs(pattern_response(model, ["travel_1"], f, units=[1, 3], speed=20.0))[0]
    np.testing.assert_allclose(data["magnitude"]["1 C"][1], expected, rtol=1e-12)
    assert main(["bode", "--outputs", "heave_jerk", "--out", str(tmp_path)]) == 2
    assert "unknown output" in capsys.readouterr().err
