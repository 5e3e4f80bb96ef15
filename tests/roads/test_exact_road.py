"""Exact response to sinusoidal road pieces: against a tight ODE reference restarted at every
breakpoint, the harmonic steady state, the input it encodes, and FOH convergence."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from regen_suspension.linear import harmonic
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import VehicleModel
from regen_suspension.roads.exact import harmonic_pieces, piecewise_harmonic_response, road_response
from regen_suspension.roads.profiles import (
    Flat,
    HalfSineBump,
    RoadInput,
    Sinusoid,
    harmonic_road_phasors,
    pattern_road_input,
)
from regen_suspension.vehicle import paper_vehicle

SPEED = 30.0


@pytest.fixture(scope="module")
def model():
    return VehicleModel(paper_vehicle())


def bump(model, which=(1, 3), **kw):
    u = model.vehicle.units
    return pattern_road_input(
        [x.x for x in u], [x.y for x in u], SPEED, HalfSineBump(0.2, **kw), which
    )


def per_channel(a, b):
    return np.max(np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0))


def test_pieces_reproduce_the_road(model):
    road = bump(model, which="all", concave=True)
    pieces = harmonic_pieces(road)
    t = np.linspace(-0.05, 0.4, 2001)
    expected = np.vstack([road.heights(t), road.rates(t)]).T
    assert np.max(np.abs(pieces(t) - expected)) < 1e-14
    assert pieces.omega == pytest.approx(SPEED)


def test_bump_against_tight_ode_reference(model):
    road = bump(model)
    t = np.arange(0, 801) * 5e-4  # 0.4 s: front and rear bumps and the ring-down after
    A, B = model.state_space
    pieces = harmonic_pieces(road)
    edges = np.unique(np.clip(np.concatenate([[t[0], t[-1]], pieces.breakpoints]), t[0], t[-1]))
    x = np.zeros(14)
    ref = np.empty((t.size, 14))
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        # Constant complex amplitude inside a piece: integrate that sinusoid piece by piece.
        index = np.searchsorted(pieces.breakpoints, 0.5 * (a + b), side="right") - 1
        amp = pieces.amplitudes[index] if index >= 0 else np.zeros(8)

        def rhs(time, state, amp=amp):
            return A @ state + B @ np.imag(amp * np.exp(1j * pieces.omega * time))

        sel = (t >= a) & (t <= b)
        sol = solve_ivp(
            rhs, (a, b), x, "DOP853", t_eval=t[sel], rtol=1e-12, atol=1e-15, dense_output=True
        )
        ref[sel] = sol.y.T
        x = sol.sol(b)
    assert per_channel(road_response(model, road, t), ref) < 1e-9


def test_long_sinusoid_reaches_the_harmonic_steady_state(model):
    u = model.vehicle.units
    xs = [x.x for x in u]
    road = pattern_road_input(xs, [x.y for x in u], SPEED, Sinusoid(1.0, 1.0), [1, 3])
    t = np.linspace(0.0, 20.0, 4001)  # slowest decay ~ exp(-2.1 t): gone by t = 20 s
    x = road_response(model, road, t)
    steady = harmonic.direct(model, [SPEED], harmonic_road_phasors(xs, [1, 3], 1.0))
    late = t > 15.0
    q_expected = np.imag(steady.q[0][None, :] * np.exp(1j * SPEED * t[late])[:, None])
    assert np.max(np.abs(x[late, :7] - q_expected)) < 1e-9 * np.abs(steady.q).max()


def test_first_order_hold_converges_to_it_at_second_order(model):
    road = bump(model)
    errors = []
    for dt in (4e-4, 1e-4):
        t = np.arange(0, round(0.3 / dt) + 1) * dt
        exact = road_response(model, road, t)
        foh = simulate(model, road.heights(t).T, road.rates(t).T, dt, "exact").state
        errors.append(per_channel(foh, exact))
    # The FOH error is O(dt^2) away from breakpoints plus an O(dt) contribution from the rate
    # jumps of the bump between samples: a 4x smaller step must cut it well below first order.
    assert errors[1] < 0.2 * errors[0]
    assert errors[0] < 1e-4


def test_initial_state_decays_freely(model):
    A, _ = model.state_space
    from scipy.linalg import expm

    road = RoadInput([Flat()] * 4, np.zeros(4), SPEED)
    x0 = np.linspace(-0.01, 0.02, 14)
    t = np.array([0.0, 0.1, 0.37])
    x = road_response(model, road, t, x0)
    expected = np.stack([expm(A * s) @ x0 for s in t])
    np.testing.assert_allclose(x, expected, rtol=1e-10, atol=1e-14)


def test_defective_system_uses_matrix_exponentials():
    w = 20.0  # critically damped oscillator: a double eigenvalue -w with one eigenvector
    A = np.array([[0.0, 1.0], [-(w**2), -2.0 * w]])
    B = np.array([[0.0, 0.0], [w**2, 0.0]])  # driven by u_1 = h
    road = RoadInput([HalfSineBump(0.1, 1.0)], [0.05], SPEED)
    pieces = harmonic_pieces(road)
    t = np.linspace(0.0, 0.4, 81)
    x = piecewise_harmonic_response(A, B, pieces, t)

    def rhs(time, state):
        return A @ state + B @ pieces(np.array([time]))[0]

    edges = [0.0, 0.05, 0.05 + np.pi / SPEED, 0.4]
    state, ref = np.zeros(2), []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sel = (t >= a) & (t < b) if b < 0.4 else (t >= a)
        sol = solve_ivp(
            rhs, (a, b), state, "DOP853", t_eval=t[sel], rtol=1e-12, atol=1e-15, dense_output=True
        )
        ref.append(sol.y.T)
        state = sol.sol(b)
    assert per_channel(x, np.vstack(ref)) < 1e-9


def test_bad_input_is_rejected(model):
    two = RoadInput([Sinusoid(1.0, 1.0), Sinusoid(1.0, 2.0), Flat(), Flat()], np.zeros(4), SPEED)
    with pytest.raises(ValueError, match="one wavenumber"):
        harmonic_pieces(two)
    A, B = model.state_space
    pieces = harmonic_pieces(bump(model))
    with pytest.raises(ValueError, match="increasing"):
        piecewise_harmonic_response(A, B, pieces, [0.2, 0.1])
    undamped = np.array([[0.0, 1.0], [-(SPEED**2), 0.0]])  # resonant at omega = 30 rad/s
    one = harmonic_pieces(RoadInput([Sinusoid(1.0, 1.0)], [0.0], SPEED))
    with pytest.raises(ValueError, match="eigenvalue"):
        piecewise_harmonic_response(undamped, np.array([[0.0, 0.0], [1.0, 0.0]]), one, [0.0, 1.0])
