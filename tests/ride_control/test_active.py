"""LQR active suspension: optimality with the cross term, closed-loop stability, random-road
metrics and actuator power against a Monte Carlo simulation, comparison with the harvesters."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import control as ct
import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import vehicle_state_space
from regen_suspension.numerics.comfort import iso2631_weighting
from regen_suspension.numerics.integrators import exact_foh
from regen_suspension.random_road import RoadSpec, random_road_response
from regen_suspension.ride_control.active import (
    LqrWeights,
    _cost_matrices,
    compare_lqr,
    design_lqr,
    positive_part_mean,
    tradeoff,
)
from regen_suspension.vehicle import paper_vehicle


@pytest.fixture(scope="module")
def model():
    return VehicleModel(paper_vehicle())


@pytest.fixture(scope="module")
def design(model):
    return design_lqr(model)


def closed_loop_cost(A, B, Q, R, N, K):
    """X of J = x0^T X x0 for u = -K x: (A - BK)^T X + X (A - BK) + Q - NK - K^T N^T + K^T R K."""
    Acl = A - B @ K
    L = Q - N @ K - K.T @ N.T + K.T @ R @ K
    return ct.lyap(Acl.T, 0.5 * (L + L.T))


def test_lqr_is_optimal_for_the_cost_with_cross_term(model, design):
    sys = vehicle_state_space(model, kind="active", coordinates="quasi_static")
    Q, R, N, f_cols = _cost_matrices(sys, model.n_units, LqrWeights())
    A, B = np.asarray(sys.A), np.asarray(sys.B)[:, f_cols]
    assert design.stable and design.poles.real.max() < -1.0
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(A - B @ design.gain)),
        np.sort_complex(design.poles),
        rtol=1e-8,
    )
    X = closed_loop_cost(A, B, Q, R, N, design.gain)
    rng = np.random.default_rng(3)
    base = np.trace(X)
    for _ in range(5):  # any small change of the gain costs more (second order)
        dK = rng.standard_normal(design.gain.shape) * 1e-3 * np.abs(design.gain).max()
        assert np.trace(closed_loop_cost(A, B, Q, R, N, design.gain + dK)) > base
    # ignoring the acceleration-force cross term gives a different, worse gain
    K_no_n, _, _ = ct.lqr(A, B, Q, R)
    assert np.trace(closed_loop_cost(A, B, Q, R, N, np.asarray(K_no_n))) > 1.01 * base


def test_positive_part_mean_closed_form():
    assert positive_part_mean(2.0, 2.0, 2.0) == pytest.approx(2.0)  # rho = 1: always >= 0
    assert positive_part_mean(-2.0, 2.0, 2.0) == pytest.approx(0.0, abs=1e-12)
    assert positive_part_mean(0.0, 1.0, 4.0) == pytest.approx(2.0 / math.pi)
    rng = np.random.default_rng(0)
    x, e = rng.standard_normal((2, 400_000))
    y = 0.3 * x + e
    cov = np.cov(x, y)
    expected = np.mean(np.maximum(x * y, 0.0))
    assert positive_part_mean(cov[0, 1], cov[0, 0], cov[1, 1]) == pytest.approx(expected, rel=0.01)


def test_closed_loop_random_road_against_monte_carlo(model):
    """LQR on identical tracks (each axle its own white road velocity), simulated in absolute
    coordinates with f = -K (x - E h) computed from the simulated states. A comfort-heavy
    design, so that the actuators must supply a sizeable power."""
    spec = RoadSpec("C", 20.0, tracks="identical", wheelbase_delay=False)
    weights = LqrWeights(heave_acc=10.0, roll_acc=10.0, pitch_acc=10.0)
    design = design_lqr(model, weights)
    lqr = compare_lqr(model, spec, weights, scales=(1.0,))["designs"][-1]
    assert lqr["design"] == "LQR" and lqr["stable"]
    active = vehicle_state_space(model, kind="active")
    n, N = model.n_dofs, model.n_units
    A, B = np.asarray(active.A), np.asarray(active.B)
    B_h, B_hd, B_f = B[:, :N], B[:, N : 2 * N], B[:, 2 * N :]
    m = model.matrices
    E = np.vstack([np.linalg.solve(m.K, m.K_road), np.zeros((n, N))])
    K = design.gain
    A_cl, B_hcl = A - B_f @ K, B_h + B_f @ K @ E
    q = spec.intensity.two_sided_hz
    dt, duration, skip = 2.5e-3, 1000.0, 4000
    nt = int(duration / dt) + 1
    rng = np.random.default_rng(21)
    axle = rng.standard_normal((nt, 2)) * math.sqrt(q / dt)  # front, rear
    v = axle[:, [0, 0, 1, 1]]
    h = np.vstack([np.zeros(N), np.cumsum(v[:-1] * dt, axis=0)])
    with threadpool_limits(limits=1):
        _, x_hat = exact_foh(A_cl, A_cl @ B_hd + B_hcl, h, dt)  # x^ = x - B_hd h
        x = x_hat + h @ B_hd.T
        f = -(x - h @ E.T) @ K.T
        acc = (x @ A.T + np.hstack([h, v, f]) @ B.T)[:, n]
        W = iso2631_weighting("Wk")
        _, xw = exact_foh(W.A, W.B, acc, dt)
    aw = (xw @ np.asarray(W.C).T)[skip:, 0]
    x, h, f = x[skip:], h[skip:], f[skip:]
    rate = x[:, n:] @ model.deflection_matrix.T
    travel = x[:, :n] @ model.deflection_matrix.T
    tire = np.diag(m.K_road[3:]) * (h - x[:, 3:n])
    samples = {
        "rms_weighted_acceleration_m_s2": aw**2,
        "rms_suspension_travel_m": travel**2,
        "rms_tire_load_n": tire**2,
        "rms_force_n": f**2,
    }
    power = {
        "actuator_power_w": f * rate,
        "actuator_supplied_power_w": np.maximum(f * rate, 0.0),
    }
    nb = 20
    for key, s in (samples | power).items():
        size = s.shape[0] // nb
        batches = s[: size * nb].reshape(nb, size, *s.shape[1:]).mean(axis=1)
        mean, se = batches.mean(axis=0), batches.std(axis=0, ddof=1) / math.sqrt(nb)
        expected = np.asarray(lqr[key], dtype=float)
        expected = expected**2 if key in samples else expected
        allowed = 4.0 * se + 0.005 * np.abs(expected)
        assert np.all(np.abs(mean - expected) <= allowed), (key, mean, se, expected)
        # teeth: a factor error (2, sqrt 2) or a lost term would be caught
        assert np.all(allowed <= 0.12 * np.abs(expected)), (key, se)
    assert lqr["actuator_power_total_w"] == pytest.approx(sum(lqr["actuator_power_w"]))


def test_comparison_with_the_harvesting_suspension(model):
    spec = RoadSpec("C", 20.0, tracks="identical", wheelbase_delay=True)
    res = compare_lqr(model, spec)
    rows = res["designs"]
    assert [r["design"] for r in rows] == [
        "passive 0.25 C",
        "passive 0.5 C",
        "passive 0.75 C",
        "passive 1 C",
        "LQR",
    ]
    for row, scale in zip(rows[:4], (0.25, 0.5, 0.75, 1.0), strict=True):
        direct = random_road_response(VehicleModel(paper_vehicle().with_damping_scale(scale)), spec)
        assert row["harvested_power_total_w"] == pytest.approx(direct.harvested_power_total_w)
        assert row["rms_weighted_acceleration_m_s2"] == pytest.approx(
            direct.ride["rms_weighted_acceleration_m_s2"]
        )
    lqr = rows[-1]
    # with the default weights the LQR rides better than every passive case at similar travel
    assert lqr["rms_weighted_acceleration_m_s2"] < min(
        r["rms_weighted_acceleration_m_s2"] for r in rows[:4]
    )
    assert lqr["actuator_supplied_power_total_w"] >= max(lqr["actuator_power_total_w"], 0.0)
    assert res["unbounded"] == {}
    # independent tracks: travel and tire load unbounded for every design, and said so
    res = compare_lqr(
        model, RoadSpec("C", 20.0, tracks="independent", wheelbase_delay=False), scales=(1.0,)
    )
    assert "rms_suspension_travel_m" in res["unbounded"]
    assert all(math.isinf(t) for t in res["designs"][-1]["rms_suspension_travel_m"])


def test_tradeoff_sweeps(model):
    spec = RoadSpec("C", 20.0, tracks="identical", wheelbase_delay=True)
    tr = tradeoff(model, spec, comfort_factors=(0.1, 10.0, 1000.0), damping_scales=(0.3, 1.0))
    # more weight on comfort: better comfort, more power to supply
    assert np.all(np.diff(tr["lqr_weighted_acc"]) < 0)
    assert np.all(np.diff(tr["lqr_supplied_power_w"]) > 0)
    assert tr["passive_harvested_w"].shape == (2,)
    assert np.all(np.isfinite(tr["passive_tire_load_n"]))


def test_weights_validation(model):
    with pytest.raises(ValueError, match="force"):
        LqrWeights(force=0.0)
    with pytest.raises(ValueError, match="travel"):
        LqrWeights(travel=-1.0)
    w = replace(LqrWeights(), heave_acc=10.0)
    assert design_lqr(model, w).stable


def test_lqr_cli(tmp_path, capsys):
    from regen_suspension.cli import main

    argv = ["lqr", "--road-class", "C", "--speed", "20", "--tracks", "identical"]
    assert main([*argv, "--weight", "heave_acc=2", "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["closed_loop"]["stable"] and data["weights"]["heave_acc"] == 2.0
    assert [d["design"] for d in data["designs"]][-1] == "LQR"
    for name in ("lqr.json", "lqr.csv", "tradeoff.csv"):
        assert (tmp_path / name).stat().st_size > 0
    assert (tmp_path / "tradeoff.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "lqr.json").read_text())["designs"] == data["designs"]
    assert main([*argv, "--weight", "force=0"]) == 2
    assert "force" in capsys.readouterr().err
