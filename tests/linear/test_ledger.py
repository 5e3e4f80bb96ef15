"""Energy ledgers: harmonic mean powers against closed forms, time ledgers against the harmonic
steady state, residuals of Newmark and of the exact method."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.design.load_resistance import with_harvesters
from regen_suspension.errors import IllConditionedError
from regen_suspension.linear import energy, harmonic
from regen_suspension.linear.harmonic import mean_product
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import VehicleModel
from regen_suspension.roads.profiles import Sinusoid, harmonic_road_phasors, pattern_road_input
from regen_suspension.time_domain.runs import build_road, time_grid
from regen_suspension.vehicle import paper_vehicle

OMEGA = np.array([0.5, 3.0, 8.4, 20.0, 50.0, 54.3, 120.0])  # rad/s, through both resonance groups


@pytest.fixture(scope="module")
def paper():
    return VehicleModel(paper_vehicle())


@pytest.fixture(scope="module")
def electrical():
    """Paper sedan with B l = 140 N/A, r = 4 ohm coils and loads for its dampings, L = 10 mH."""
    v = paper_vehicle()
    loads = [140.0**2 / u.harvester_damping - 4.0 for u in v.units]
    return VehicleModel(with_harvesters(v, 140.0, 4.0, loads, 0.01))


def right_side(model):
    return harmonic_road_phasors([u.x for u in model.vehicle.units], [1, 3], 1.0)


def closed_form_powers(model, r):
    """Mean powers from complex amplitudes with mean_product (no generated code involved)."""
    units = model.vehicle.units
    k = np.array([u.tire_stiffness for u in units])
    c = np.array([u.tire_damping for u in units])
    C = np.array([u.harvester_damping for u in units])
    z, zd = r.q[:, 3:], r.velocity[:, 3:]
    h, hd = r.road, r.road_rate
    rel = r.velocity @ model.deflection_matrix.T
    out = {
        "input_power_w": mean_product(zd, k * h + c * hd),
        "tire_dissipation_w": c * mean_product(zd, zd),
        "road_power_w": mean_product(hd, k * (h - z) + c * (hd - zd)),
        "tire_loss_w": c * mean_product(zd - hd, zd - hd),
    }
    if r.current is None:
        out["harvester_dissipation_w"] = C * mean_product(rel, rel)
        out["harvested_power_w"] = model.load_share * out["harvester_dissipation_w"]
    else:
        load = np.array([u.harvester.load_resistance for u in units])
        coil = np.array([u.harvester.coil_resistance for u in units])
        current = mean_product(r.current, r.current)
        out["harvester_dissipation_w"] = (load + coil) * current
        out["harvested_power_w"] = load * current
    return out


@pytest.mark.parametrize("solver", [harmonic.direct, harmonic.modal])
def test_harmonic_powers_equal_closed_forms_and_balance(paper, solver):
    r = solver(paper, OMEGA, right_side(paper))
    p = r.ledger
    for key, expected in closed_form_powers(paper, r).items():
        np.testing.assert_allclose(getattr(p, key), expected, rtol=1e-9, atol=1e-9, err_msg=key)
    assert np.all(np.abs(p.residual_w) < 1e-9 * p.total_input_w)
    assert np.all(np.abs(p.residual_physical_w) < 1e-9 * p.road_power_w.sum(axis=1))
    np.testing.assert_array_equal(p.coil_loss_w, 0.0)  # damper form: r -> 0, all collected
    # Paper's claim: the tire damping is small, so nearly everything is collected.
    assert np.all(p.collection_ratio > 0.97)


def test_rl_circuit_harmonic_powers_balance_and_split(electrical):
    r = harmonic.steady_state(electrical, OMEGA, right_side(electrical))
    assert r.current is not None  # inductances given: circuit model chosen
    p = r.ledger
    for key, expected in closed_form_powers(electrical, r).items():
        np.testing.assert_allclose(getattr(p, key), expected, rtol=1e-9, atol=1e-9, err_msg=key)
    assert np.all(np.abs(p.residual_w) < 1e-9 * p.total_input_w)
    assert np.all(np.abs(p.residual_physical_w) < 1e-9 * p.road_power_w.sum(axis=1))
    share = np.array([u.load_share for u in electrical.vehicle.units])
    np.testing.assert_allclose(p.harvested_power_w, share * p.harvester_dissipation_w, rtol=1e-12)
    np.testing.assert_allclose(
        p.coil_loss_w, (1 - share) * p.harvester_dissipation_w, rtol=1e-12, atol=1e-12
    )


def test_collection_ratio_undefined_without_input(paper):
    p = harmonic.direct(paper, [5.0], np.zeros(4)).ledger
    assert np.isnan(p.collection_ratio[0])


def _sine_run(model, dt, duration=3.0, method="exact", height=0.2, speed=50.0, **options):
    """Right-side 0.2 m sinusoid at V = 50 m/s (paper Figs. 10-11), from rest."""
    v = model.vehicle
    road = pattern_road_input(
        [u.x for u in v.units], [u.y for u in v.units], speed, Sinusoid(height, 1.0), "right"
    )
    t = np.arange(round(duration / dt) + 1) * dt
    return simulate(model, road.heights(t).T, road.rates(t).T, dt, method, **options)


def test_time_ledger_residuals_small_and_second_order(paper):
    """Trapezoidal power integrals: residuals O(dt^2) for both methods (numbers in the docs)."""
    res = {}
    for method in ("newmark", "exact"):
        for dt in (0.0005, 0.00025):
            ledger = _sine_run(paper, dt, method=method).ledger
            res[method, dt] = ledger
            assert ledger.relative_residual < 2e-5
            assert ledger.relative_residual_physical < 2e-5
    for method in ("newmark", "exact"):
        ratio = res[method, 0.0005].residual_j / res[method, 0.00025].residual_j
        assert 3.6 < ratio < 4.4, (method, ratio)


def test_newmark_has_no_algorithmic_energy_drift(paper):
    """Average-acceleration Newmark is the trapezoidal rule on [q; q']: with the powers taken at
    mean consecutive samples its paper-split balance closes to round-off; the exact method's
    does not (its trajectory is exact, that quadrature is only O(dt^2))."""
    newmark = energy.time_ledger(paper, _sine_run(paper, 0.0005, method="newmark"), "midpoint")
    assert newmark.quadrature == "midpoint"
    assert newmark.relative_residual < 1e-12
    exact = energy.time_ledger(paper, _sine_run(paper, 0.0005), "midpoint")
    assert exact.relative_residual > 1e-6
    with pytest.raises(ValueError, match="quadrature"):
        energy.time_ledger(paper, _sine_run(paper, 0.001, duration=0.01), "simpson")


def test_time_ledger_matches_harmonic_mean_power(paper):
    """After the transient, energy per period from the time ledger = harmonic mean power x T0."""
    dt, speed = 0.0005, 20.0  # omega = 20 rad/s, period 0.314 s
    run = _sine_run(paper, dt, duration=12.0, speed=speed)
    period = 2 * np.pi / speed
    n_periods = 10
    start = int(round((12.0 - n_periods * period) / dt))
    window = replace(
        run,
        t=run.t[start:],
        q=run.q[start:],
        v=run.v[start:],
        a=run.a[start:],
        h=run.h[start:],
        h_dot=run.h_dot[start:],
    )
    ledger = window.ledger
    mean = harmonic.direct(paper, [speed], 0.2 * right_side(paper)).ledger
    duration = ledger.duration_s
    np.testing.assert_allclose(
        ledger.harvested_energy_j / duration, mean.harvested_power_w[0], rtol=2e-3, atol=1e-3
    )
    np.testing.assert_allclose(
        ledger.input_energy_j.sum() / duration, mean.total_input_w[0], rtol=2e-3
    )


def test_free_vibration_ledger_has_no_input(paper):
    """From an initial velocity on an even road: stored energy lost = dissipation."""
    nt = 4001
    zero = np.zeros((nt, 4))
    v0 = np.zeros(7)
    v0[0], v0[3] = 0.5, -1.0
    ledger = simulate(paper, zero, zero, 0.0005, "exact", v0=v0).ledger
    assert ledger.total_input_j == 0.0 and np.all(ledger.road_energy_j == 0.0)
    lost = -(ledger.kinetic_change_j + ledger.potential_change_j)
    assert lost == pytest.approx(0.5 * (1440 * 0.25 + 80 * 1.0), rel=1e-2)  # nearly all decayed
    # Trapezoid error ~ (w dt)^2 / 12 = 6e-5 for wheel hop (54 rad/s) at dt = 0.0005 s.
    assert ledger.relative_residual < 1.5e-4


def test_rl_circuit_time_ledger(electrical):
    with pytest.raises(ValueError, match="method='exact'"):
        _sine_run(electrical, 0.0005, method="newmark")
    run = _sine_run(electrical, 0.0005)
    assert run.current is not None and run.current.shape == (run.t.size, 4)
    ledger = run.ledger
    assert ledger.relative_residual < 2e-5
    share = np.array([u.load_share for u in electrical.vehicle.units])
    np.testing.assert_allclose(ledger.harvested_energy_j, share * ledger.harvester_dissipation_j)
    assert ledger.magnetic_change_j != 0.0
    # The damper reduction of the same vehicle collects nearly the same energy (tau ~ 1 ms).
    damper = _sine_run(electrical, 0.0005, use_circuit=False)
    assert damper.current is None
    np.testing.assert_allclose(
        damper.ledger.harvested_energy_j, ledger.harvested_energy_j, rtol=0.1
    )


def test_ledger_needs_two_samples(paper):
    one = simulate(paper, np.zeros((1, 4)), np.zeros((1, 4)), 0.001, "exact")
    with pytest.raises(ValueError, match="two time samples"):
        energy.time_ledger(paper, one)


def test_a_run_shows_only_the_residual_it_judged(paper, capsys):
    """A one-step run: Newmark's midpoint balance closes to round-off while the trapezoidal
    energies it would print are 11 % out; the run is refused (exit 2), not shown with a residual
    nobody checked."""
    vehicle = paper_vehicle()
    road = build_road(vehicle, "ramp", 20.0, 0.0005, units=[1, 3])
    t = time_grid(0.0005, 0.0005)
    run = simulate(paper, road.heights(t).T, road.rates(t).T, 0.0005, "newmark")
    assert energy.time_ledger(paper, run, "midpoint").relative_residual < 1e-12
    shown = energy.time_ledger(paper, run, check=False)
    assert shown.relative_residual > 0.1
    with pytest.raises(IllConditionedError, match=r"trapezoid rule.*0\.11 of the energy"):
        energy.time_ledger(paper, run)
    assert main(["simulate", "--road", "ramp", "--speed", "20", "--duration", "0.0005"]) == 2
    assert "does not balance" in capsys.readouterr().err
    # The paper's default run is judged on what it prints, and passes.
    assert main(["simulate", "--road", "ramp", "--speed", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["relative_energy_residual"] < 1e-6
