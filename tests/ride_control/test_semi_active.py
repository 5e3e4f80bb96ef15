"""Regenerative semi-active suspension: passivity, the ledger, the passive limit, an independent
integration (scipy solve_ivp from the generated matrices), the Lyapunov random-road metrics,
the ISO 2631 filter, the comparison on the paper car and the CLI contract."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from regen_suspension.cli import main
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import quasi_static_gain
from regen_suspension.numerics.comfort import weighting_gain
from regen_suspension.random_road import RoadSpec, random_road_response
from regen_suspension.ride_control import semi_active as sa
from regen_suspension.time_domain.runs import build_road, time_grid
from regen_suspension.vehicle import Harvester, paper_vehicle, vehicle_to_toml

VEHICLE = paper_vehicle()
MODEL = VehicleModel(VEHICLE)
LIMITS = sa.harvester_limits(VEHICLE)
NOMINAL = np.array([u.harvester_damping for u in VEHICLE.units])


def electrical_vehicle(load=4.0, coil=1.0):
    """The paper sedan with each harvester given electrically (same damping C)."""
    units = tuple(
        replace(
            u,
            harvester=Harvester(math.sqrt(u.harvester_damping * (load + coil)), coil, load),
        )
        for u in VEHICLE.units
    )
    return replace(VEHICLE, units=units)


def class_c_road(vehicle, duration, dt, seed=0):
    t = time_grid(duration, dt)
    road = build_road(vehicle, "iso8608", 20.0, duration, road_class="C", seed=seed)
    h, h_dot = road.heights(t).T, road.rates(t).T
    model = VehicleModel(vehicle)
    x0 = np.zeros(2 * model.n_dofs)
    x0[: model.n_dofs] = quasi_static_gain(model) @ h[0]
    return h, h_dot, x0


def all_laws(model, limits):
    laws = {name: sa.semi_active_law(model, name, limits) for name in sa.LAWS}
    return laws | {"active-lqr": sa.lqr_active(model)}


# --------------------------------------------------------------------------------------------
# Limits and the projection
# --------------------------------------------------------------------------------------------


def test_harvester_limits_damper_and_electrical_forms():
    np.testing.assert_allclose(sa.harvester_limits(VEHICLE, 3.0).max_damping, 3.0 * NOMINAL)
    assert sa.harvester_limits(VEHICLE).coil_ratio.tolist() == [0.0] * 4
    ev = electrical_vehicle(load=4.0, coil=1.0)
    lim = sa.harvester_limits(ev, 2.0)  # R_min = (4 + 1) / 2 - 1 = 1.5 ohm
    assert lim.min_load_resistance == (1.5,) * 4
    bl2 = np.array([u.harvester.flux_length**2 for u in ev.units])
    np.testing.assert_allclose(lim.max_damping, bl2 / 2.5, rtol=1e-14)
    np.testing.assert_allclose(lim.max_damping, 2.0 * NOMINAL, rtol=1e-12)
    lim0 = sa.harvester_limits(ev, min_load_resistance=0.0)  # short circuit: (B l)^2 / r
    np.testing.assert_allclose(lim0.max_damping, bl2 / 1.0, rtol=1e-14)
    # the load share R / (R + r) at the nominal damping is 4 / 5
    np.testing.assert_allclose(lim.load_share(NOMINAL), 0.8, rtol=1e-12)
    with pytest.raises(ValueError, match="unit 1.*coil"):
        sa.harvester_limits(ev, 6.0)  # needs R_min = 5/6 - 1 < 0
    with pytest.raises(ValueError, match="electrical"):
        sa.harvester_limits(VEHICLE, min_load_resistance=1.0)
    with pytest.raises(ValueError, match=">= 1"):
        sa.harvester_limits(VEHICLE, 0.5)
    rectified = replace(
        ev,
        units=tuple(replace(u, harvester=replace(u.harvester, diode_drop=0.7)) for u in ev.units),
    )
    with pytest.raises(ValueError, match="rectifier"):
        sa.harvester_limits(rectified)


def test_project_force_only_opposes_the_motion():
    c_max = np.array([100.0, 100.0, 100.0, 100.0])
    v = np.array([1.0, -2.0, 0.5, 0.0])
    desired = np.array([-50.0, -50.0, -500.0, 30.0])
    c = sa.project_force(desired, v, np.zeros(4), c_max)
    # pulls against v = 1 exactly; pushing while v < 0 is impossible; saturates; v = 0: none
    np.testing.assert_array_equal(c, [50.0, 0.0, 100.0, 0.0])
    floor = np.full(4, 10.0)
    np.testing.assert_array_equal(sa.project_force(desired, v, floor, c_max), [50, 10, 100, 10])


# --------------------------------------------------------------------------------------------
# Integration
# --------------------------------------------------------------------------------------------


def motion_ratio_vehicle(ratio=0.7):
    """The paper sedan with struts at a motion ratio (same strut C: MR^2 C at the wheel)."""
    return replace(VEHICLE, units=tuple(replace(u, motion_ratio=ratio) for u in VEHICLE.units))


@pytest.mark.parametrize(
    "vehicle",
    [VEHICLE, electrical_vehicle(), motion_ratio_vehicle()],
    ids=["damper", "electrical", "motion-ratio"],
)
def test_constant_modulation_is_the_passive_harvester(vehicle):
    model = VehicleModel(vehicle)
    h, h_dot, x0 = class_c_road(vehicle, 3.0, 0.001)
    nominal = np.array([u.harvester_damping for u in vehicle.units])
    limits = sa.harvester_limits(vehicle)
    run = sa.simulate_struts(model, h, h_dot, 0.001, sa.constant_damping(nominal), limits, x0)
    ref = simulate(model, h, h_dot, 0.001, method="exact", q0=x0[: model.n_dofs])
    scale = np.abs(ref.state).max(axis=0)
    assert np.max(np.abs(run.x - ref.state) / scale) < 1e-10
    np.testing.assert_allclose(
        run.harvested_energy.sum(axis=0), ref.ledger.harvested_energy_j, rtol=1e-10
    )
    np.testing.assert_allclose(run.accelerations, ref.a, rtol=0, atol=1e-9 * np.abs(ref.a).max())


def reference_run(model, h, h_dot, dt, law, x0):
    """Step by step with solve_ivp (DOP853) on M q'' = F from the generated matrices; the law is
    evaluated on the reference's own state at each step start and held over the step."""
    bare = VehicleModel(model.vehicle.with_damping_scale(0.0)).matrices
    ratios = np.array([u.motion_ratio for u in model.vehicle.units])
    D = ratios[:, None] * model.deflection_matrix  # strut deflection
    n = model.n_dofs
    Minv = np.linalg.inv(bare.M)

    def rhs(t, x, k, c, f):
        s = t / dt - k
        hk = (1 - s) * h[k] + s * h[k + 1]
        hdk = (1 - s) * h_dot[k] + s * h_dot[k + 1]
        q, v = x[:n], x[n:]
        strut = f - c * (D @ v)
        F = bare.K_road @ hk + bare.C_road @ hdk - bare.C @ v - bare.K @ q + D.T @ strut
        return np.concatenate([v, Minv @ F])

    x = [np.asarray(x0, dtype=float)]
    for k in range(h.shape[0] - 1):
        c, f = law(x[-1], h[k])
        sol = solve_ivp(
            rhs, (k * dt, (k + 1) * dt), x[-1], "DOP853", args=(k, c, f), rtol=1e-12, atol=1e-14
        )
        x.append(sol.y[:, -1])
    return np.array(x)


@pytest.mark.parametrize("ratio", [1.0, 0.7])
@pytest.mark.parametrize("name", [*sa.LAWS, "active-lqr"])
def test_integration_against_solve_ivp(name, ratio):
    dt = 0.001
    vehicle = motion_ratio_vehicle(ratio)
    model = VehicleModel(vehicle)
    limits = sa.harvester_limits(vehicle)
    h, h_dot, x0 = class_c_road(vehicle, 0.4, dt, seed=3)
    law = all_laws(model, limits)[name]
    run = sa.simulate_struts(model, h, h_dot, dt, law, limits, x0)
    ref = reference_run(model, h, h_dot, dt, law, x0)
    scale = np.abs(ref).max(axis=0)
    assert np.max(np.abs(run.x - ref) / scale) < 1e-8
    if name != "active-lqr":  # the law did modulate, within the harvester's range
        assert run.damping.min() >= 0.0 and np.all(run.damping <= limits.max_damping)
        assert np.ptp(run.damping) > 0.5 * limits.max_damping.min()


@pytest.mark.parametrize("vehicle", [VEHICLE, electrical_vehicle()], ids=["damper", "electrical"])
def test_semi_active_never_injects_energy_and_the_ledger_closes_at_second_order(vehicle):
    model = VehicleModel(vehicle)
    limits = sa.harvester_limits(vehicle)
    residuals = {}
    for dt in (0.002, 0.001):
        h, h_dot, x0 = class_c_road(vehicle, 3.0, dt, seed=1)
        for name, law in all_laws(model, limits).items():
            run = sa.simulate_struts(model, h, h_dot, dt, law, limits, x0)
            p0, p1 = run.strut_power
            if name == "active-lqr":
                assert max(p0.max(), p1.max()) > 1.0  # the actuator does push (W)
            else:
                assert p0.max() <= 0.0 and p1.max() <= 0.0
                assert run.supplied_energy.sum() == 0.0
                # collected = load share x dissipated, never more than the struts absorb
                absorbed = -run.strut_work.sum()
                assert 0.0 < run.harvested_energy.sum() <= absorbed * (1 + 1e-12)
            led = run.ledger
            assert led["relative_residual"] < 2e-4 * (dt / 0.001) ** 2
            residuals.setdefault(name, []).append(abs(led["residual_j"]))
    for name, (coarse, fine) in residuals.items():
        # trapezoidal quadrature of the powers: the residual falls as dt^2
        assert 3.5 < coarse / fine < 4.5, name


def test_weighted_rms_of_a_sinusoid_is_the_weighting_gain():
    dt, f = 0.001, 5.0
    t = np.arange(0.0, 20.0 + dt / 2, dt)
    a = 2.0 * np.sin(2 * np.pi * f * t)
    start = int(10.0 / dt)  # the 0.4 Hz high-pass has settled
    expected = 2.0 / math.sqrt(2.0) * weighting_gain("Wk", f)
    assert sa.weighted_rms(a, dt, start) == pytest.approx(expected, rel=2e-3)


# --------------------------------------------------------------------------------------------
# The comparison
# --------------------------------------------------------------------------------------------


def test_passive_and_active_time_domain_metrics_match_the_lyapunov_solution():
    result = sa.compare_semi_active(VEHICLE, "C", 20.0, laws=(), duration=32.0, dt=0.001)
    passive, active = result["cases"]
    spec = RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True)
    lyap = random_road_response(MODEL, spec)
    # one 30 s sample of a random road: a few per cent statistical scatter
    assert passive["rms_weighted_acceleration_m_s2"] == pytest.approx(
        lyap.ride["rms_weighted_acceleration_m_s2"], rel=0.06
    )
    travel, expected = passive["rms_suspension_travel_m"], lyap.ride["rms_suspension_travel_m"]
    np.testing.assert_allclose(travel, expected, rtol=0.12)  # travel: slower, more scatter
    assert np.mean(np.square(travel)) == pytest.approx(np.mean(np.square(expected)), rel=0.1)
    assert passive["harvested_power_total_w"] == pytest.approx(
        lyap.harvested_power_total_w, rel=0.06
    )
    from regen_suspension.ride_control.active import compare_lqr as lqr_compare

    lqr = lqr_compare(MODEL, spec, scales=())["designs"][0]
    assert active["rms_weighted_acceleration_m_s2"] == pytest.approx(
        lqr["rms_weighted_acceleration_m_s2"], rel=0.06
    )
    assert active["actuator_supplied_power_total_w"] == pytest.approx(
        lqr["actuator_supplied_power_total_w"], rel=0.15
    )


@pytest.fixture(scope="module")
def paper_comparison():
    return sa.compare_semi_active(VEHICLE, "C", 20.0, duration=12.0, dt=0.001)


@pytest.mark.slow  # three laws in the time domain
def test_comfort_lies_between_passive_and_active_on_the_paper_car(paper_comparison):
    cases = {c["name"]: c for c in paper_comparison["cases"]}
    assert list(cases) == list(sa.CASES)
    wk = {name: c["rms_weighted_acceleration_m_s2"] for name, c in cases.items()}
    # the clipped LQR is the LQR constrained to what the harvester can do
    assert wk["passive"] > wk["clipped-lqr"] > wk["active-lqr"]
    assert wk["skyhook"] < wk["passive"]
    for name in ("passive", *sa.LAWS):
        assert cases[name]["max_injected_power_w"] <= 0.0
        assert cases[name]["actuator_supplied_power_total_w"] == 0.0
    assert cases["active-lqr"]["max_injected_power_w"] > 0.0
    for name in sa.LAWS:  # about 100 W per unit against a 2 W overhead
        c = cases[name]
        assert c["electronics_power_w"] == 4 * sa.DEFAULT_OVERHEAD_W
        assert c["net_power_w"] == pytest.approx(c["harvested_power_total_w"] - 8.0)
        assert c["electronics_energy_j"] == pytest.approx(8.0 * 10.0)
        assert c["harvested_energy_total_j"] == pytest.approx(10.0 * c["harvested_power_total_w"])
        assert c["self_powered"]
    assert cases["passive"]["electronics_power_w"] == 0.0


def test_compare_rejects_bad_settings():
    with pytest.raises(ValueError, match="law must be"):
        sa.compare_semi_active(VEHICLE, "C", 20.0, laws=("groundhook",), duration=1.0)
    with pytest.raises(ValueError, match="warmup"):
        sa.compare_semi_active(VEHICLE, "C", 20.0, duration=1.0, warmup=1.0)
    with pytest.raises(ValueError, match="overhead"):
        sa.compare_semi_active(VEHICLE, "C", 20.0, duration=1.0, overhead_w=-1.0)


# --------------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------------


def test_cli_json_contract(capsys):
    # The contract (keys, cases, no injected power) needs no long run.
    argv = ["semi-active", "--road-class", "C", "--speed", "20", "--duration", "1.5"]
    assert main([*argv, "--warmup", "0.5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in data["cases"]] == list(sa.CASES)
    for case in data["cases"]:
        assert isinstance(case["rms_weighted_acceleration_m_s2"], float)
        assert len(case["rms_suspension_travel_m"]) == 4
        assert isinstance(case["harvested_power_total_w"], float)
        if case["name"] != "active-lqr":
            assert case["max_injected_power_w"] <= 0.0
    assert main([*argv, "--warmup", "0.5", "--law", "skyhook", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in data["cases"]] == ["passive", "skyhook", "active-lqr"]


def test_cli_on_a_ring_of_anti_roll_bars(ring_vehicle, tmp_path, capsys):
    """Four bars of about 13 kN/m in a ring: the LQR case was refused as ill-conditioned."""
    path = tmp_path / "ring.toml"
    path.write_text(vehicle_to_toml(ring_vehicle))
    argv = ["semi-active", "--vehicle", str(path), "--road-class", "C", "--speed", "20"]
    assert main([*argv, "--duration", "3", "--warmup", "1", "--json"]) == 0
    cases = json.loads(capsys.readouterr().out)["cases"]
    assert [c["name"] for c in cases] == list(sa.CASES)


def test_cli_table_and_out(tmp_path, capsys):
    argv = ["semi-active", "--road-class", "B", "--speed", "15", "--duration", "2", "--warmup"]
    assert main([*argv, "0.5", "--law", "clipped-lqr", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "clipped-lqr" in out and "self-powered" in out
    for name in ("semi_active.json", "semi_active.csv", "semi_active.png"):
        assert (tmp_path / name).stat().st_size > 0
    data = json.loads((tmp_path / "semi_active.json").read_text())
    assert data["settings"]["road_class"] == "B"


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--law", "groundhook"], "invalid choice"),
        (["--duration", "-1"], "--duration"),
        (["--max-damping-factor", "0.5"], "max damping factor"),
        (["--min-load-resistance", "1"], "electrical"),
        (["--overhead", "nan"], "--overhead"),
        (["--road-class", "Z"], "ISO 8608 road class"),
        (["--dt", "0.01"], "ledger does not close"),
    ],
)
def test_cli_errors_exit_2(extra, message, capsys):
    argv = ["semi-active", "--road-class", "C", "--speed", "20", "--duration", "1"]
    try:
        code = main([*argv, "--warmup", "0.2", *extra])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
