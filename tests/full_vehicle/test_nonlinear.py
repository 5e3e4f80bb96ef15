"""The full vehicle beyond the linear model: static state, lift-off, stops, rectifier,
ledgers, and agreement with an independent NumPy/solve_ivp implementation."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from benchmarks.nonlinear_reference import NonlinearVehicle, hermite_road, solve_ivp_nonlinear
from regen_suspension.cli import main
from regen_suspension.errors import InputError
from regen_suspension.full_vehicle.nonlinear import simulate_nonlinear
from regen_suspension.full_vehicle.static import (
    ImpossibleStaticState,
    checked_static_state,
    static_state,
)
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import VehicleModel
from regen_suspension.time_domain.runs import build_road, time_grid
from regen_suspension.vehicle import Harvester, paper_vehicle, vehicle_to_toml

PAPER = paper_vehicle()
DT, DURATION = 0.0005, 1.5


def road_samples(vehicle, kind="ramp", speed=30.0, height=0.2, units=(1, 3), duration=DURATION):
    road = build_road(vehicle, kind, speed, duration, height=height, units=list(units))
    t = time_grid(duration, DT)
    return t, road.heights(t).T, road.rates(t).T


def run(vehicle, **road):
    t, h, hd = road_samples(vehicle, **road)
    return simulate_nonlinear(VehicleModel(vehicle), t, h, hd)


# --- static state ---------------------------------------------------------------------------


def test_static_loads_sum_to_weight_and_follow_the_lever_arms():
    state = checked_static_state(VehicleModel(PAPER))
    m_body, m_wheel, g = 1440.0, 80.0, 9.81
    weight = (m_body + 4 * m_wheel) * g
    assert state.tire_load.sum() == pytest.approx(weight, rel=1e-14)
    # Symmetric car: each axle carries its lever-arm share of the body, plus its wheels.
    a, b = 1.016, 1.524
    front = m_body * g * b / (a + b) / 2 + m_wheel * g
    np.testing.assert_allclose(state.tire_load, [front, front, *[(weight - 2 * front) / 2] * 2])
    # The static compression at the wheel carries the static load through the springs.
    np.testing.assert_allclose(
        state.spring_compression * [35e3, 35e3, 30e3, 30e3], state.tire_load - m_wheel * g
    )


def test_static_is_indeterminate_for_four_units():
    """With N > 3 the loads depend on the stiffnesses: stiffer front springs on one diagonal
    shift load onto it (lever arms alone could not say so)."""
    units = list(PAPER.units)
    for i in (0, 3):  # front right and rear left
        units[i] = replace(units[i], spring_stiffness=3 * units[i].spring_stiffness)
    state = static_state(VehicleModel(replace(PAPER, units=tuple(units))))
    assert state.tire_load[0] > state.tire_load[1] and state.tire_load[3] > state.tire_load[2]
    assert state.tire_load.sum() == pytest.approx(17265.6, rel=1e-14)


def test_static_cli_json(capsys):
    assert main(["static", "--json", "--gravity", "9.81"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"tire_load_n", "spring_compression_m", "q_static", "dofs"}
    assert out["dofs"][:3] == ["heave", "roll", "pitch"] and len(out["q_static"]) == 7
    assert sum(out["tire_load_n"]) == pytest.approx(out["total_weight_n"], rel=1e-13)


def test_mass_centre_outside_the_support_is_bad_input(tmp_path, capsys):
    units = tuple(replace(u, x=u.x + 3.0) for u in PAPER.units)  # all units ahead of the CG
    path = tmp_path / "tipping.toml"
    path.write_text(vehicle_to_toml(replace(PAPER, units=units)))
    assert main(["static", "--vehicle", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and 'unit 1 ("front right")' in err and "tension" in err
    with pytest.raises(ImpossibleStaticState):
        checked_static_state(VehicleModel(replace(PAPER, units=units)))


# --- the paper's bump ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def bump_runs():
    return {v: run(PAPER, speed=v) for v in (30.0, 50.0, 70.0)}


def test_paper_bump_ledgers_close(bump_runs):
    for r in bump_runs.values():
        led = r.ledger
        assert abs(led.residual_j) <= 1e-6 * led.total_road_j
        assert abs(led.split_residual_j) <= 1e-9 * led.harvester_energy_j.sum()


def test_paper_bump_lifts_the_hit_wheels_only(bump_runs):
    for r in bump_runs.values():
        air = ((r.tire_load <= 0).sum(axis=0)) * DT
        assert air[0] > 0.1 and air[2] > 0.1 and air[1] == 0 and air[3] == 0
        assert r.tire_load.min() == 0.0  # the tire never pulls


def test_agrees_with_independent_solve_ivp(bump_runs):
    t, h, hd = road_samples(PAPER, speed=30.0)
    x_ref, energy_ref = solve_ivp_nonlinear(PAPER, t, h, hd, rtol=1e-10, atol=1e-13)
    ours = bump_runs[30.0]
    np.testing.assert_allclose(ours.ledger.harvested_energy_j, energy_ref, rtol=1e-6)
    assert np.abs(ours.state - x_ref).max() <= 1e-6 * np.abs(x_ref).max()
    ref = NonlinearVehicle(PAPER)
    np.testing.assert_allclose(ours.static.q, ref.q_static, rtol=1e-12, atol=1e-15)


def test_a_delayed_bump_is_not_stepped_over(capsys):
    """A bump under the rear wheels only arrives after a stretch of flat road; from rest the
    step must not grow past it. Time invariance is the reference: the same road started at
    once harvests the same energy."""
    t, h, hd = road_samples(PAPER, speed=20.0, units=(3, 4))
    k = int(np.flatnonzero(np.abs(h).max(axis=1) + np.abs(hd).max(axis=1))[0]) - 1  # last flat
    assert k * DT > 0.1  # the bump really is delayed
    model = VehicleModel(PAPER)
    delayed = simulate_nonlinear(model, t, h, hd).ledger
    at_once = simulate_nonlinear(model, t[: t.size - k], h[k:], hd[k:]).ledger
    np.testing.assert_allclose(delayed.harvested_energy_j, at_once.harvested_energy_j, rtol=1e-6)
    assert delayed.harvested_energy_j[2:].min() > 100.0  # the rear harvesters see the bump
    args = ["simulate", "--model", "nonlinear", "--road", "ramp", "--units", "3,4"]
    assert main([*args, "--speed", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["harvested_energy_total_j"] == pytest.approx(delayed.total_harvested_j, rel=1e-6)


def test_step_control_converges_at_the_kinks():
    t, h, hd = road_samples(PAPER, speed=30.0)
    model = VehicleModel(PAPER)
    best = simulate_nonlinear(model, t, h, hd, rtol=1e-11).ledger.total_harvested_j
    errors = [
        abs(simulate_nonlinear(model, t, h, hd, rtol=r).ledger.total_harvested_j - best)
        for r in (1e-7, 1e-8, 1e-9)
    ]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-6 * best
    # Too loose a tolerance is caught by the ledger, not shown.
    with pytest.raises(InputError, match="ledger does not close"):
        simulate_nonlinear(model, t, h, hd, rtol=1e-4)


# --- small inputs: the linear model ---------------------------------------------------------


def test_small_inputs_are_the_linear_model():
    """A 1 mm bump: no switch changes side, so the full vehicle is the linear one. Same road
    (cubic Hermite) through solve_ivp on x' = A x + B u: to integrator accuracy; the exact
    first-order-hold method differs only by its road interpolation."""
    t, h, hd = road_samples(PAPER, speed=20.0, height=0.001)
    model = VehicleModel(PAPER)
    full = simulate_nonlinear(model, t, h, hd)
    assert full.tire_load.min() > 0.9 * full.static.tire_load.min()
    A, B = model.state_space
    road = hermite_road(t, h, hd)
    sol = solve_ivp(
        lambda s, x: A @ x + B @ np.concatenate(road(s)),
        (0, t[-1]),
        np.zeros(14),
        t_eval=t,
        rtol=1e-11,
        atol=1e-15,
        method="DOP853",
    )
    peak = np.abs(sol.y).max()
    assert np.abs(full.state - sol.y.T).max() <= 1e-7 * peak
    exact = simulate(model, h, hd, dt=DT, method="exact")
    assert np.abs(full.q - exact.q).max() <= 1e-4 * np.abs(exact.q).max()


# --- stops and rectifier --------------------------------------------------------------------


def with_stops(vehicle, clearance, stiffness=5e5):
    units = tuple(
        replace(u, jounce_travel=clearance, rebound_travel=clearance, stop_stiffness=stiffness)
        for u in vehicle.units
    )
    return replace(vehicle, units=units)


def test_stops_engage_beyond_their_clearance_and_not_before():
    free = run(PAPER)
    travel = np.abs(free.q @ VehicleModel(PAPER).deflection_matrix.T).max()
    far = run(with_stops(PAPER, 10 * travel))
    np.testing.assert_allclose(far.state, free.state, rtol=0, atol=1e-9)
    assert far.terms["stop"].max() == 0.0
    near = run(with_stops(PAPER, 0.05))
    assert near.terms["stop"].max() > 0.0
    near_travel = -(near.q @ VehicleModel(PAPER).deflection_matrix.T)
    assert near_travel.max() < 0.75 * travel  # the stop holds the wheel back
    assert abs(near.ledger.residual_j) <= 1e-6 * near.ledger.total_road_j


def electrical(vehicle, diode=0.0, battery=0.0):
    """The same damping from a harvester circuit: Bl^2 / (R + r) = C, R = 3 ohm, r = 1 ohm."""
    units = tuple(
        replace(
            u,
            harvester=Harvester(
                (4.0 * u.harvester_damping) ** 0.5,
                1.0,
                3.0,
                diode_drop=diode,
                battery_voltage=battery,
            ),
        )
        for u in vehicle.units
    )
    return replace(vehicle, units=units)


def test_rectifier_at_zero_is_the_resistive_harvester():
    """Same right-hand side to round-off at random states; same run to solver accuracy."""
    rng = np.random.default_rng(3)
    x, h, hd = (
        rng.normal(0, 0.05, (50, 14)),
        rng.normal(0, 0.05, (50, 4)),
        rng.normal(0, 1, (50, 4)),
    )
    rates = []
    for vehicle in (PAPER, electrical(PAPER)):
        model = VehicleModel(vehicle)
        p, e = model.nonlinear_parameters
        qs = static_state(model).q
        f = model.evaluate("nonlinear_dynamics", x=x, h=h, h_dot=hd, p=p, e=e, q_static=qs)
        rates.append(f["x_dot"])
    np.testing.assert_allclose(rates[1], rates[0], rtol=1e-12, atol=1e-12 * np.abs(rates[0]).max())
    damper = run(PAPER, height=0.05, speed=10.0)
    resistive = run(electrical(PAPER), height=0.05, speed=10.0)
    peak = np.abs(damper.state).max()
    np.testing.assert_allclose(resistive.state, damper.state, rtol=0, atol=1e-7 * peak)
    led = resistive.ledger
    np.testing.assert_allclose(
        led.load_energy_j + led.coil_loss_j, damper.ledger.damper_loss_j, rtol=1e-6
    )
    np.testing.assert_allclose(led.load_energy_j, 0.75 * led.harvester_energy_j, rtol=1e-6)
    assert led.battery_energy_j.sum() == 0.0 and led.diode_loss_j.sum() == 0.0


def test_rectifier_conducts_only_above_its_threshold():
    vehicle = electrical(PAPER, diode=0.7, battery=12.0)
    r = run(vehicle, height=0.05, speed=10.0)
    model = VehicleModel(vehicle)
    bl = np.array([u.harvester.force_constant for u in vehicle.units])
    emf = bl * (r.v @ model.deflection_matrix.T)
    current = r.terms["current"]
    assert np.all(current[np.abs(emf) <= 13.4] == 0.0)
    assert np.any(current != 0.0)
    led = r.ledger
    magnitude = np.trapezoid(np.abs(current), r.t, axis=0)
    np.testing.assert_allclose(led.battery_energy_j, 12.0 * magnitude, rtol=1e-3)
    np.testing.assert_allclose(led.diode_loss_j, 1.4 * magnitude, rtol=1e-3)
    assert abs(led.residual_j) <= 1e-6 * led.total_road_j


# --- property: the ledger closes for random hardware and roads -------------------------------


@st.composite
def hardware_cases(draw):
    f = st.floats(0.5, 2.0)
    units = []
    for u in PAPER.units:
        stops = draw(st.booleans())
        units.append(
            replace(
                u,
                spring_stiffness=u.spring_stiffness * draw(f),
                harvester_damping=u.harvester_damping * draw(f),
                motion_ratio=draw(st.floats(0.5, 1.2)),
                jounce_travel=draw(st.floats(0.02, 0.2)) if stops else None,
                rebound_travel=draw(st.floats(0.02, 0.2)) if stops else None,
                stop_stiffness=draw(st.floats(1e5, 1e6)) if stops else None,
            )
        )
    vehicle = replace(PAPER, units=tuple(units))
    return vehicle, draw(st.floats(0.01, 0.2)), draw(st.floats(5.0, 40.0))


@given(hardware_cases())
@settings(
    max_examples=8,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
def test_ledger_closes_for_random_hardware_and_roads(case):
    vehicle, height, speed = case
    r = run(vehicle, height=height, speed=speed, duration=0.6)
    led = r.ledger
    assert abs(led.residual_j) <= 1e-6 * led.scale_j


# --- command line ---------------------------------------------------------------------------


def test_simulate_nonlinear_json(capsys):
    args = ["simulate", "--road", "ramp", "--speed", "30", "--units", "1,3", "--json"]
    assert main([*args, "--model", "nonlinear"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "nonlinear" and out["input_energy_split"] == "physical"
    assert out["min_tire_load_n"][0] == 0.0 and out["airborne_time_s"][0] > 0.2
    assert any("leaves the road" in w for w in out["warnings"])
    assert main(args) == 0
    linear = json.loads(capsys.readouterr().out)
    assert linear["min_tire_load_n"][0] < -20e3 and linear["airborne_time_s"][0] > 0.05
    assert any("outside its range of validity" in w for w in linear["warnings"])
    keys = ("max_suspension_compression_m", "max_suspension_extension_m")
    assert all(len(linear[k]) == 4 for k in keys)
    assert main([*args, "--model", "nonlinear", "--method", "exact"]) == 2


def test_harmonic_and_random_road_report_validity(capsys):
    assert main(["harmonic", "--speed", "50", "--units", "1,3", "--height", "0.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["min_tire_load_n"][0] < 0 < out["min_tire_load_n"][1]
    assert main(["harmonic", "--speed", "50", "--height", "0.001", "--json"]) == 0
    assert min(json.loads(capsys.readouterr().out)["min_tire_load_n"]) > 0
    road = ["random-road", "--road-class", "C", "--speed", "20", "--json"]
    assert main([*road, "--tracks", "coherent", "--wheelbase-delay"]) == 0
    p = json.loads(capsys.readouterr().out)["lift_off_probability"]
    assert all(0.0 < v < 1e-3 for v in p)
    assert main([*road, "--tracks", "independent", "--no-wheelbase-delay"]) == 0
    assert json.loads(capsys.readouterr().out)["lift_off_probability"] == [None] * 4


def test_the_step_cap_keeps_inside_every_road_feature():
    """max_step: half the shortest stretch of one rate sign, never below a sample step."""
    from regen_suspension.full_vehicle.nonlinear import max_step

    t = np.arange(0.0, 1.0 + 1e-12, 0.001)
    flat = np.zeros((t.size, 2))
    assert max_step(t, flat, flat) == pytest.approx(0.5 * (t[-1] - t[0]))
    # A bump on the second track only, 0.2 s to 0.3 s: rising 50 ms, falling 50 ms.
    rate = np.zeros((t.size, 2))
    inside = (t > 0.2) & (t < 0.3)
    rate[inside, 1] = np.sin(2 * np.pi * (t[inside] - 0.2) / 0.1)
    cap = max_step(t, np.zeros_like(rate), rate)
    assert 0.01 <= cap <= 0.025 + 1e-12  # never longer than half a 50 ms stretch
    noise = np.random.default_rng(0).standard_normal((t.size, 2))
    assert max_step(t, np.zeros_like(noise), noise) == pytest.approx(0.001)


def test_a_model_kept_across_roads_gives_the_fresh_model_numbers():
    # The folded vehicle is built once per model and reused for every road: no state of one
    # run may leak into the next.
    vehicle = paper_vehicle()
    kept = VehicleModel(vehicle)
    bump = road_samples(vehicle, "ramp", speed=20.0, height=0.05)
    sine = road_samples(vehicle, "sine", speed=10.0, height=0.01)
    first = simulate_nonlinear(kept, *bump).ledger.harvested_energy_j
    simulate_nonlinear(kept, *sine)
    again = simulate_nonlinear(kept, *bump).ledger.harvested_energy_j
    fresh = simulate_nonlinear(VehicleModel(vehicle), *bump).ledger.harvested_energy_j
    np.testing.assert_array_equal(again, first)
    np.testing.assert_array_equal(fresh, first)
