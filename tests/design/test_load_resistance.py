"""Harvester design: load for a damping, RL-circuit model vs damper reduction, load choice,
white-road powers."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from regen_suspension.design import load_resistance as hv
from regen_suspension.linear import harmonic
from regen_suspension.model import VehicleModel
from regen_suspension.roads.profiles import harmonic_road_phasors
from regen_suspension.vehicle import Harvester, load_vehicle, paper_vehicle

BL, COIL = 140.0, 4.0  # N/A, ohm: REFERENCES.md's voice coil scaled to the paper's damping


def paper_loads():
    return [BL**2 / u.harvester_damping - COIL for u in paper_vehicle().units]


def electrical_paper(inductance):
    return hv.with_harvesters(paper_vehicle(), BL, COIL, paper_loads(), inductance)


def right_side(vehicle):
    return harmonic_road_phasors([u.x for u in vehicle.units], [1, 3], 1.0)


# --- single harvester -------------------------------------------------------------------------


def test_load_for_damping_inverts_eq_17():
    load = hv.load_for_damping(2500.0, BL, COIL)
    assert load == pytest.approx(140.0**2 / 2500.0 - 4.0)  # 3.84 ohm
    assert Harvester(BL, COIL, load).damping == pytest.approx(2500.0, rel=1e-12)
    with pytest.raises(ValueError, match="stronger transducer"):
        hv.load_for_damping(2500.0, 50.0, COIL)  # (B l)^2 / r = 625 N s/m < 2500
    with pytest.raises(ValueError, match="damping"):
        hv.load_for_damping(0.0, BL, COIL)


def test_collection_share_and_time_constant():
    assert hv.collection_share(4.0, 4.0) == 0.5
    assert hv.collection_share(12.0, 4.0) == 0.75
    with pytest.raises(ValueError, match="load_resistance"):
        hv.collection_share(0.0, 4.0)
    assert hv.time_constant(Harvester(BL, 4.0, 4.0, 0.01)) == pytest.approx(1.25e-3)
    assert hv.time_constant(Harvester(BL, 4.0, 4.0)) == 0.0


def test_lag_band_closed_forms():
    band = hv.lag_band(0.01)
    # |j x / (1 + j x)| = 0.01, 1/sqrt(1 + x^2) = 0.99, x^2 / (1 + x^2) = 0.01
    assert band["force"] == pytest.approx(0.01 / math.sqrt(0.9999), rel=1e-12)
    assert band["force_magnitude"] == pytest.approx(math.sqrt(1 / 0.99**2 - 1), rel=1e-12)
    assert band["power"] == pytest.approx(math.sqrt(1 / 99), rel=1e-12)
    for measure, x in band.items():
        lag = 1 / (1 + 1j * x)
        direct = {"force": abs(1 - lag), "force_magnitude": 1 - abs(lag), "power": 1 - lag.real}
        assert direct[measure] == pytest.approx(0.01, rel=1e-9)
        assert hv.lag_errors(x)[measure] == pytest.approx(0.01, rel=1e-9)
    with pytest.raises(ValueError, match="tolerance"):
        hv.lag_band(1.5)


def test_with_harvesters_sets_electrical_form():
    v = electrical_paper(0.01)
    np.testing.assert_allclose([u.harvester_damping for u in v.units], [2500, 2500, 2000, 2000])
    assert VehicleModel(v).has_circuit
    assert not VehicleModel(electrical_paper(None)).has_circuit
    with pytest.raises(ValueError, match="B l > 0"):
        hv.with_harvesters(paper_vehicle(), BL, -1.0, 4.0)
    with pytest.raises(ValueError, match="inductances"):
        hv.with_harvesters(paper_vehicle(), BL, COIL, 4.0, 0.0)


# --- RL circuit vs damper ---------------------------------------------------------------------


def lagged_damper_response(model, omega, road):
    """Independent closed form: the coil is the damper C_l / (1 + j w tau_l) (Maxwell element)."""
    units = model.vehicle.units
    m = model.matrices
    damping = np.array([u.harvester_damping for u in units])
    tau = np.array([hv.time_constant(u.harvester) for u in units])
    D = model.deflection_matrix
    tire = m.C - D.T @ np.diag(damping) @ D
    q = []
    for w, h in zip(omega, road, strict=True):
        C = tire + D.T @ np.diag(damping / (1 + 1j * w * tau)) @ D
        force = m.K_road @ h + 1j * w * m.C_road @ h
        q.append(np.linalg.solve(m.K - w**2 * m.M + 1j * w * C, force))
    return np.array(q)


@pytest.mark.parametrize("which", ["paper", "truck"])
def test_circuit_model_equals_lagged_damper(which, examples_dir):
    if which == "paper":
        vehicle = electrical_paper(0.01)
    else:
        truck = load_vehicle(examples_dir / "truck_6.toml")
        loads = [hv.load_for_damping(u.harvester_damping, 400.0, 2.0) for u in truck.units]
        vehicle = hv.with_harvesters(truck, 400.0, 2.0, loads, 0.05)
    model = VehicleModel(vehicle)
    omega = np.array([0.3, 5.0, 9.0, 30.0, 55.0, 70.0, 300.0])
    road = np.broadcast_to(right_side(vehicle), (omega.size, vehicle.n_units))
    r = harmonic.circuit(model, omega, road)
    expected = lagged_damper_response(model, omega, road)
    scale = np.abs(expected).max(axis=1, keepdims=True)
    np.testing.assert_allclose(r.q / scale, expected / scale, atol=1e-10)
    # Current = B l (Z' - z') / (R + r + j w L)
    h = [u.harvester for u in vehicle.units]
    bl = np.array([x.flux_length for x in h])
    resistance = np.array([x.load_resistance + x.coil_resistance for x in h])
    impedance = resistance + 1j * omega[:, None] * np.array([x.inductance for x in h])
    rel = r.velocity @ model.deflection_matrix.T
    np.testing.assert_allclose(r.current, bl * rel / impedance, rtol=1e-9)


def test_circuit_converges_to_damper_at_first_order():
    """Error ~ L as L -> 0 (the lag 1/(1 + j w tau) = 1 - j w tau + O(tau^2))."""
    omega = np.array([3.0, 8.4, 20.0, 54.3])
    inductances = 0.008 / 2.0 ** np.arange(6)
    errors = []
    for inductance in inductances:
        model = VehicleModel(electrical_paper(inductance))
        errors.append(hv.reduction_error(model, omega, right_side(model.vehicle)).response)
    errors = np.array(errors)
    order = np.log2(errors[:-1] / errors[1:])
    np.testing.assert_allclose(order, 1.0, atol=0.03)
    assert np.all(errors[-1] < 2e-3)  # 0.25 mH: well inside 1 %


def test_reduction_band_of_the_paper_harvester():
    """Paper sedan, B l = 140 N/A, r = 4 ohm, L = 10 mH (tau <= 1.28 ms): the damper model is
    within 1 % up to at least w tau = 0.01 (the complex-force bound) and fails near wheel hop;
    at L = 1 mH it holds at every frequency."""
    omega = np.logspace(-1, 4, 801)
    model = VehicleModel(electrical_paper(0.01))
    tau = max(hv.time_constant(u.harvester) for u in model.vehicle.units)
    err = hv.reduction_error(model, omega, right_side(model.vehicle))
    band = err.band(0.01)
    assert hv.lag_band(0.01)["force"] / tau < band < 54.0  # below wheel hop (about 54 rad/s)
    assert err.response.max() > 0.05
    small = VehicleModel(electrical_paper(0.001))
    assert hv.reduction_error(small, omega, right_side(small.vehicle)).band(0.01) == math.inf


# --- white road -------------------------------------------------------------------------------


def static_road_stiffness(model):
    """S = k - K_road^T K^-1 K_road: potential of the static response to road heights."""
    m = model.matrices
    k = np.diag([u.tire_stiffness for u in model.vehicle.units])
    return k - m.K_road.T @ np.linalg.solve(m.K, m.K_road)


@pytest.mark.parametrize("which", ["paper", "paper-rl", "truck"])
def test_white_road_dissipation_closed_form(which, examples_dir):
    """With c = 0 the road delivers q (sum k - tr S) / 2 on average, independent of the
    suspension: q sum k / 2 through the tires (Stratonovich), less the growth of the static
    warp energy of independent random-walk wheel heights. All of it is harvester dissipation."""
    base = {
        "paper": paper_vehicle,
        "paper-rl": lambda: electrical_paper(0.01),
        "truck": lambda: load_vehicle(examples_dir / "truck_6.toml"),
    }[which]()
    vehicle = replace(base, units=tuple(replace(u, tire_damping=0.0) for u in base.units))
    model = VehicleModel(vehicle)
    q = 0.37  # m^2/s
    harvested = hv.white_road_powers(model, q * np.eye(vehicle.n_units))
    dissipated = harvested / model.load_share
    k = sum(u.tire_stiffness for u in vehicle.units)
    expected = q * (k - np.trace(static_road_stiffness(model))) / 2
    assert dissipated.sum() == pytest.approx(expected, rel=1e-9)
    with pytest.raises(ValueError, match="covariance"):
        hv.white_road_powers(model, -np.eye(vehicle.n_units))


# --- load choice ------------------------------------------------------------------------------


def test_optimal_load_is_impedance_matching_for_a_velocity_source():
    """Body pinned (huge inertia), wheel glued to the road (stiff tire, light wheel): the
    relative velocity no longer depends on C, so R = r maximises R I^2 (matched load)."""
    v = paper_vehicle()
    units = tuple(replace(u, tire_stiffness=1e10, unsprung_mass=1.0) for u in v.units)
    pinned = replace(v, body=replace(v.body, mass=1e9, roll_inertia=1e9, pitch_inertia=1e9))
    pinned = replace(pinned, units=units)
    choice = hv.optimal_load(pinned, hv.HarmonicRoad(speed=3.0), BL, COIL)
    assert choice.load_resistance == pytest.approx(COIL, rel=1e-3)
    np.testing.assert_allclose(choice.collection_share, 0.5, rtol=1e-3)


@pytest.mark.parametrize(
    "road",
    [hv.HarmonicRoad(50.0, units=(1, 3), height=0.01), hv.WhiteRoad(1e-3)],
    ids=["harmonic-50", "white"],
)
def test_optimal_load_beats_a_dense_scan_and_matching(road):
    v = paper_vehicle()
    bounds = (0.1, 1e4)
    choice = hv.optimal_load(v, road, BL, COIL, bounds)
    assert not choice.at_bound
    scan = [
        hv.evaluate_load(v, road, BL, COIL, r).harvested_power_w for r in np.geomspace(*bounds, 301)
    ]
    assert choice.harvested_power_w >= max(scan) * (1 - 1e-9)
    matched = hv.matched_load(v, road, BL, COIL)
    assert matched.load_resistance == COIL
    np.testing.assert_allclose(matched.collection_share, 0.5)
    # Neither road is a velocity source: matching leaves power on the table here.
    assert choice.harvested_power_w > 1.3 * matched.harvested_power_w
    assert choice.load_resistance > 5 * COIL


def test_optimal_load_reports_bounds_and_rejects_bad_input():
    v = paper_vehicle()
    road = hv.HarmonicRoad(50.0, units=(1, 3))
    assert hv.optimal_load(v, road, BL, COIL, bounds=(0.1, 1.0)).at_bound
    with pytest.raises(ValueError, match="increasing"):
        hv.optimal_load(v, road, BL, COIL, bounds=(10.0, 1.0))
    with pytest.raises(ValueError, match="impedance matching"):
        hv.matched_load(v, road, BL, [4.0, 4.0, 2.0, 2.0])
