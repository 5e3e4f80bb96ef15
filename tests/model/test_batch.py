"""Batched evaluation: stacked layout against docs/model.md's closed forms, CasADi map and
one-by-one evaluation, the vectorised SX replay on every kind of instruction, and batched
analyses."""

import casadi as ca
import numpy as np
import pytest
from conftest import HARVESTER_KINDS, harvester_kind_vehicle

from regen_suspension.linear.simulation import batch_simulate, simulate
from regen_suspension.model import (
    VehicleModel,
    generated_function,
    parameter_layout,
    parameter_vector,
)
from regen_suspension.model.batch import (
    DesignBatch,
    VectorisedFunction,
    batch_frequency_response,
    batch_matrices,
    batch_state_space,
    evaluate_many,
    parameter_matrix,
)
from regen_suspension.model.state_space import vehicle_state_space
from regen_suspension.numerics.frf import frequency_response
from regen_suspension.random_road import RoadSpec, random_road_response
from regen_suspension.random_road.batch import batch_random_road
from regen_suspension.vehicle import paper_vehicle

N_UNITS = 4


@pytest.fixture(scope="module")
def P():
    """Random parameter sets around the paper's sedan (every entry different per set)."""
    p = parameter_vector(paper_vehicle())
    P = p * np.random.default_rng(11).uniform(0.7, 1.3, size=(257, p.size))
    P[:, LAYOUT.unit_columns("MR")] = 1.0  # the paper's special case (no inerters, no bars)
    return P


LAYOUT = parameter_layout(N_UNITS)


def unit_columns(P, base):
    """Per-unit parameter ``base`` (x, y, K, C, m, k, c, ...) of every set: (n_sets, N)."""
    return P[:, LAYOUT.unit_columns(base)]


def test_matrices_layout_against_closed_forms(P):
    out = batch_matrices(N_UNITS, P)
    x, y, K, C, m, k, c = (unit_columns(P, b) for b in ("x", "y", "K", "C", "m", "k", "c"))
    n = 3 + N_UNITS
    assert out["M"].shape == (len(P), n, n) and out["K_road"].shape == (len(P), n, N_UNITS)
    # MODEL.md: M = diag(M, J_X, J_Y, m_l); K_road = [0; diag(k)], C_road = [0; diag(c)].
    expect_M = np.zeros((len(P), n, n))
    body = P[:, [LAYOUT.column(name) for name in ("M", "J_X", "J_Y")]]
    expect_M[:, range(n), range(n)] = np.hstack([body, m])
    np.testing.assert_array_equal(out["M"], expect_M)
    np.testing.assert_array_equal(out["K_road"][:, 3:, :], k[:, :, None] * np.eye(N_UNITS))
    np.testing.assert_array_equal(out["C_road"][:, 3:, :], c[:, :, None] * np.eye(N_UNITS))
    # Body blocks: I^T K_s I, I^T K_s X^T, X K_s X^T with X's columns [y_l, -x_l].
    Ks = out["K"]
    np.testing.assert_allclose(Ks[:, 0, 0], K.sum(axis=1), rtol=1e-14)
    np.testing.assert_allclose(Ks[:, 0, 1], (K * y).sum(axis=1), rtol=1e-13)
    np.testing.assert_allclose(Ks[:, 1, 2], -(K * x * y).sum(axis=1), rtol=1e-13)
    np.testing.assert_allclose(Ks[:, 2, 2], (K * x**2).sum(axis=1), rtol=1e-13)
    np.testing.assert_allclose(Ks[:, 3:, 3:], (K + k)[:, :, None] * np.eye(N_UNITS), rtol=1e-14)
    np.testing.assert_allclose(out["C"][:, 1, 3:], -C * y, rtol=1e-14)
    np.testing.assert_allclose(out["C"][:, 3:, 2], C * x, rtol=1e-14)


def test_numpy_replay_equals_casadi_map_and_single_calls(P):
    fast = batch_matrices(N_UNITS, P)
    mapped = batch_matrices(N_UNITS, P, method="map")
    f = generated_function(N_UNITS, "matrices")
    for name in fast:
        np.testing.assert_array_equal(fast[name], mapped[name])
        for i in (0, 100, len(P) - 1):
            np.testing.assert_array_equal(fast[name][i], f(p=P[i])[name].full())


def test_state_space_stack_matches_model(P):
    A, B = batch_state_space(N_UNITS, P[:5])
    m = batch_matrices(N_UNITS, P[:5])
    n = 3 + N_UNITS
    Minv = np.linalg.inv(m["M"])
    np.testing.assert_allclose(A[:, n:, :n], -Minv @ m["K"], rtol=1e-13, atol=0)
    np.testing.assert_allclose(B[:, n:, N_UNITS:], Minv @ m["C_road"], rtol=1e-13, atol=0)
    model = VehicleModel(paper_vehicle())
    A1, B1 = batch_state_space(N_UNITS, parameter_vector(paper_vehicle())[None])
    np.testing.assert_array_equal(A1[0], model.state_space[0])
    np.testing.assert_array_equal(B1[0], model.state_space[1])


def test_vectorised_replay_of_every_instruction_kind():
    x = ca.SX.sym("x", 3)
    k = ca.SX.sym("k")
    outputs = [
        ca.vertcat(ca.sin(x[0]) * ca.exp(x[1]), ca.sqrt(x[2]), ca.fmax(x[0], x[1]) / k),
        ca.if_else(x[0] > x[1], ca.tanh(x[2]) ** 3, 2 * x[0] - 7.5),
        ca.horzcat(x[0] ** x[2], ca.fabs(x[1]), ca.atan2(x[0], x[1]), 1 / x[2]),
        ca.sparsify(ca.diag(ca.vertcat(x[0], 0, x[2]))),
    ]
    f = ca.Function("f", [x, k], outputs, ["x", "k"], ["a", "b", "c", "d"])
    X = np.random.default_rng(2).uniform(0.2, 2.0, size=(40, 3))
    got = VectorisedFunction(f)(x=X, k=[3.0])  # k: one value for every set
    for i in range(len(X)):
        ref = f(x=X[i], k=3.0)
        for name in ("a", "b", "c", "d"):
            np.testing.assert_allclose(got[name][i], ref[name].full(), rtol=1e-15, atol=0)


def test_energy_over_a_trajectory_with_shared_parameters():
    model = VehicleModel(paper_vehicle())
    rng = np.random.default_rng(5)
    x, h, hd = (
        rng.standard_normal((30, 14)),
        rng.standard_normal((30, 4)),
        rng.standard_normal((30, 4)),
    )
    inputs = {"x": x, "h": h, "h_dot": hd, "p": model.p, "load_share": model.load_share}
    got = evaluate_many(model.function("energy"), inputs, outputs=["kinetic", "harvested_power"])
    ref = model.energy(x, h, hd)
    np.testing.assert_allclose(got["kinetic"][:, 0, 0], ref["kinetic"], rtol=1e-14)
    np.testing.assert_allclose(got["harvested_power"][:, :, 0], ref["harvested_power"], rtol=1e-13)


def test_batched_frequency_responses_and_time_histories():
    vehicles = [paper_vehicle().with_damping_scale(s) for s in (0.25, 0.5, 1.0)]
    models = [VehicleModel(v) for v in vehicles]
    omega = np.linspace(1.0, 100.0, 50)
    systems = [vehicle_state_space(m) for m in models]
    H = batch_frequency_response(systems, omega)
    for i, s in enumerate(systems):
        np.testing.assert_allclose(H[i], frequency_response(s, omega), rtol=1e-13, atol=0)
    A, B = batch_state_space(N_UNITS, parameter_matrix(vehicles))
    states = batch_frequency_response((A, B, np.eye(14), np.zeros((14, 8))), omega)
    np.testing.assert_allclose(states[:, :14], H[:, :14], rtol=1e-12, atol=1e-18)

    t = np.arange(200) * 5e-4
    h = np.zeros((200, 4))
    h[:, 0] = 0.01 * np.sin(30 * t)
    hd = np.zeros((200, 4))
    hd[:, 0] = 0.3 * np.cos(30 * t)
    for resp, m in zip(batch_simulate(models, h, hd, 5e-4), models, strict=True):
        np.testing.assert_array_equal(resp.q, simulate(m, h, hd, 5e-4).q)


def test_batched_random_road_equals_the_per_design_reference():
    vehicles = [paper_vehicle().with_damping_scale(s) for s in (0.3, 1.0, 1.7)]
    spec = RoadSpec(
        "D", 25.0, tracks="identical", wheelbase_delay=False
    )  # identical tracks: travel is bounded
    got = batch_random_road(vehicles, spec)
    for i, v in enumerate(vehicles):
        ref = random_road_response(VehicleModel(v), spec).as_dict()
        for key, value in got.items():
            expect = ref[key]
            if key == "rms_body_acceleration_m_s2":
                expect = [expect[d] for d in ("heave", "roll", "pitch")]
            # An RMS that is zero by symmetry (roll on identical tracks) is Lyapunov rounding
            # in both: sqrt(eps) of the field's scale.
            finite = np.abs(np.atleast_1d(expect))
            scale = np.max(finite[np.isfinite(finite)], initial=0.0)
            np.testing.assert_allclose(value[i], expect, rtol=1e-9, atol=1e-7 * scale)
    assert np.all(np.isfinite(got["rms_suspension_travel_m"]))


def test_bad_input_is_rejected(P):
    with pytest.raises(ValueError, match="shape"):
        batch_matrices(N_UNITS, P[:, :-1])
    with pytest.raises(ValueError, match="method"):
        batch_matrices(N_UNITS, P, method="loop")
    with pytest.raises(ValueError, match="unknown outputs"):
        batch_matrices(N_UNITS, P, names=("M", "Q"))
    f = generated_function(N_UNITS, "energy")
    with pytest.raises(ValueError, match="missing"):
        evaluate_many(f, {"x": np.zeros(14)})
    with pytest.raises(ValueError, match="disagree"):
        evaluate_many(
            f,
            {
                "x": np.zeros((3, 14)),
                "h": np.zeros((2, 4)),
                "h_dot": np.zeros(4),
                "p": P[0],
                "load_share": np.ones(4),
            },
        )
    with pytest.raises(ValueError, match="same number of units"):
        parameter_matrix([paper_vehicle(), _three_unit(paper_vehicle())])
    x = ca.SX.sym("x")
    with pytest.raises(ValueError, match="no NumPy mapping"):
        VectorisedFunction(ca.Function("g", [x], [ca.erfinv(x)]))


def _three_unit(vehicle):
    from dataclasses import replace

    return replace(vehicle, units=vehicle.units[:3])


@pytest.mark.parametrize("kind", HARVESTER_KINDS)
def test_design_batch_of_vehicles_rebuilds_each_vehicle(kind):
    base = harvester_kind_vehicle(kind)
    vehicles = [base, base.with_damping_scale(0.5), base.with_damping_scale(2.0)]
    batch = DesignBatch.of_vehicles(vehicles, 20.0, "C")
    for i, v in enumerate(vehicles):
        assert batch.vehicle(i) == v
        np.testing.assert_array_equal(batch.p[i], parameter_vector(v))
