"""Vehicle time histories: Newmark against the exact reference, road delays, run helpers.

References: the exact first-order-hold discretisation of the generated state space at the same
samples (its difference to Newmark is Newmark's own O(dt^2) error, so halving dt divides it by
about 4); SciPy's DOP853 on the continuous road (the FOH treatment of the road costs O(dt^2)
too, not the O(dt) of a zero-order hold); the closed-form delayed bump of MODEL.md.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from regen_suspension.model import VehicleModel
from regen_suspension.roads import profiles as roads
from regen_suspension.time_domain.runs import build_road, run_road, sine_from_start, time_grid
from regen_suspension.vehicle import paper_vehicle

VEHICLE = paper_vehicle()
MODEL = VehicleModel(VEHICLE)
X = np.array([u.x for u in VEHICLE.units])
Y = np.array([u.y for u in VEHICLE.units])
A, B = X.max(), -X.min()  # 1.016 m, 1.524 m
H = 0.2  # m


def _bump(speed, units=(1, 3)):
    return roads.pattern_road_input(X, Y, speed, roads.HalfSineBump(H, 1.0), units)


def _sine(speed, duration):
    return roads.pattern_road_input(X, Y, speed, sine_from_start(H, 1.0, speed * duration), "right")


def _errors(road, duration, dt):
    """Newmark vs exact at step dt: (displacement error, harvested-energy error), relative."""
    newmark = run_road(MODEL, road, duration, dt=dt, method="newmark")
    exact = run_road(MODEL, road, duration, dt=dt, method="exact")
    q_err = np.abs(newmark.response.q - exact.response.q).max() / np.abs(exact.response.q).max()
    e_n = newmark.ledger.harvested_energy_j
    e_x = exact.ledger.harvested_energy_j
    return q_err, np.abs(e_n - e_x).max() / np.abs(e_x).max()


@pytest.mark.parametrize(
    "road, duration",
    [(_bump(30.0), 0.4), (_bump(70.0), 0.4), (_sine(50.0, 0.4), 0.4)],
    ids=["bump-30", "bump-70", "sine-50"],
)
def test_newmark_error_against_exact_reference_is_second_order(road, duration):
    steps = (0.002, 0.001, 0.0005)
    errors = np.array([_errors(road, duration, dt) for dt in steps])
    ratios = errors[:-1] / errors[1:]
    # Halving dt divides both errors by ~4 (O(dt^2)); at the paper's step they are small.
    assert np.all((ratios > 3.9) & (ratios < 4.1)), ratios
    assert errors[-1, 0] < 5e-4 and errors[-1, 1] < 5e-4, errors[-1]


def test_exact_reference_converges_to_the_continuous_solution_at_second_order():
    """FOH sampling of the road vs DOP853 on the continuous bump, piecewise between kinks."""
    speed, duration = 30.0, 0.3
    road = _bump(speed)
    Amat, Bmat = MODEL.state_space

    def rhs(t, x):
        u = np.concatenate([road.heights([t])[:, 0], road.rates([t])[:, 0]])
        return Amat @ x + Bmat @ u

    x0_len = math.pi  # bump length pi/beta
    tau3 = (A + B) / speed
    kinks = sorted({0.0, x0_len / speed, tau3, tau3 + x0_len / speed, duration})
    t_all = time_grid(duration, 0.0005)
    reference = np.zeros((t_all.size, Amat.shape[0]))
    x = np.zeros(Amat.shape[0])
    for t0, t1 in zip(kinks[:-1], kinks[1:], strict=True):
        # Evaluate inside the piece (the slope jumps at its ends).
        eps = 1e-12
        inside = (t_all >= t0) & (t_all <= t1)
        sol = solve_ivp(
            rhs,
            (t0 + eps, t1 - eps),
            x,
            method="DOP853",
            rtol=1e-11,
            atol=1e-13,
            dense_output=True,
        )
        reference[inside] = sol.sol(np.clip(t_all[inside], t0 + eps, t1 - eps)).T
        x = sol.y[:, -1]
    n = MODEL.n_dofs
    errors = []
    for stride in (2, 1):  # dt = 0.001 s and 0.0005 s, on the reference's grid
        run = run_road(MODEL, road, duration, dt=0.0005 * stride, method="exact")
        ref = reference[::stride, :n]
        errors.append(np.abs(run.response.q - ref).max() / np.abs(ref).max())
    assert 3.5 < errors[0] / errors[1] < 4.5, errors
    assert errors[1] < 1e-4


@pytest.mark.parametrize("speed", [30.0, 50.0, 70.0])
def test_bump_reaches_rear_units_after_the_wheelbase_delay(speed):
    dt = 0.0005
    run = run_road(MODEL, _bump(speed), 0.5, dt=dt)
    t, h = run.t, run.response.h
    x0 = math.pi
    for unit in (1, 3):
        tau = (A - X[unit - 1]) / speed
        start, end = tau, tau + x0 / speed
        before, after = t < start - 1e-12, t > end + 1e-12
        inside = (t > start + dt) & (t < end - dt)
        assert not h[before, unit - 1].any() and not h[after, unit - 1].any()
        assert np.all(h[inside, unit - 1] > 0)
        # Closed form (MODEL.md): h = H sin(beta (V t - (x_front - x_l))) while on the bump.
        s = speed * t[inside] - (A - X[unit - 1])
        np.testing.assert_allclose(h[inside, unit - 1], H * np.sin(s), rtol=0, atol=1e-14)
        assert not run.input_power_w[before, unit - 1].any()
    # Units 2 and 4 never meet the bump.
    assert not h[:, [1, 3]].any() and not run.input_power_w[:, [1, 3]].any()
    # The paper's misprinted Eq. 42-3 would end the rear input at x0/V; the rear wheel is in
    # fact still on the bump then.
    on_bump_at_misprint_end = (A + B) / speed < x0 / speed < (A + B + x0) / speed
    assert on_bump_at_misprint_end
    k = np.searchsorted(t, x0 / speed) + 1
    assert h[k, 2] > 0


def test_sine_from_start_is_even_before_and_a_whole_number_of_half_waves():
    profile = sine_from_start(0.2, 2.0, 10.0)
    assert profile.length >= 10.0 and profile.length < 10.0 + math.pi / 2.0
    assert math.isclose(profile.length / (math.pi / 2.0), round(profile.length / (math.pi / 2.0)))
    assert profile.height(np.array([-1.0, -1e-9]))[0] == 0.0
    assert abs(float(profile.height(profile.length))) < 1e-12  # continuous where it ends
    with pytest.raises(ValueError):
        sine_from_start(0.2, 1.0, 0.0)


def test_run_columns_and_energy_ledger_of_a_bump():
    run = run_road(MODEL, _bump(50.0), 0.5)
    cols = run.columns()
    assert cols["time_s"].size == 1001
    np.testing.assert_allclose(
        np.column_stack([cols[f"body_point_{i}_m"] for i in range(1, 5)]),
        run.response.q @ MODEL.body_point_matrix.T,
    )
    np.testing.assert_allclose(
        cols["harvested_power_total_w"], run.harvested_power_w.sum(axis=1), rtol=1e-14
    )
    assert run.ledger.relative_residual < 1e-8
    assert run.peak_body_acceleration == pytest.approx(np.abs(run.response.a[:, 0]).max())


def test_build_road_patterns_and_errors():
    road = build_road(VEHICLE, "ramp", 30.0, 0.5, units=[1, 3])
    assert isinstance(road.profiles[1], roads.Flat) and not isinstance(road.profiles[0], roads.Flat)
    np.testing.assert_allclose(road.delays_s, (A - X) / 30.0)
    iso = build_road(VEHICLE, "iso8608", 20.0, 1.5, road_class="B", seed=3)
    left, right = iso.profiles[1], iso.profiles[0]
    assert iso.profiles[3] is left and iso.profiles[2] is right and left is not right
    with pytest.raises(ValueError, match="road must be"):
        build_road(VEHICLE, "bumpy", 30.0, 1.0)
    with pytest.raises(ValueError, match="class"):
        build_road(VEHICLE, "iso8608", 30.0, 1.0, road_class="Z")
    with pytest.raises(ValueError, match="whole number"):
        time_grid(1.00025, 0.0005 * 3)
    with pytest.raises(ValueError, match="units"):
        run_road(VehicleModel(VEHICLE), roads.road_input([0.0, 1.0], 10.0, [roads.Flat()] * 2))
