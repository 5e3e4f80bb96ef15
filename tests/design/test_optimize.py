"""Design optimisation (regen_suspension.design.optimize): derivatives, references, contract."""

import json
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from regen_suspension.design.optimize import (
    OptimizeSpecError,
    load_spec,
    optimize,
    parse_spec,
    trace_front,
)
from regen_suspension.design.optimize.covariance import SymbolicCovariance
from regen_suspension.design.optimize.solve import Problem, design_vehicle
from regen_suspension.design.sweep.designs import design_batch
from regen_suspension.design.sweep.evaluate import evaluate_designs
from regen_suspension.design.sweep.pareto import pareto_mask
from regen_suspension.design.sweep.sampling import design_columns
from regen_suspension.model import VehicleModel
from regen_suspension.model.state_space import vehicle_state_space
from regen_suspension.random_road import WEIGHTED, RoadSpec, output_covariance, road_system
from regen_suspension.vehicle import paper_vehicle, vehicle_to_toml

ROAD = {"road_class": "C", "speed": 20.0}
AXLES = [
    {
        "name": "front_damping",
        "target": "harvester_damping",
        "axle": "front",
        "range": [500.0, 6000.0],
    },
    {
        "name": "rear_damping",
        "target": "harvester_damping",
        "axle": "rear",
        "range": [500.0, 6000.0],
    },
]


def spec_of(**parts):
    data = {"variable": AXLES, "road": ROAD, "solver": {"starts": 1}} | parts
    return parse_spec(data, "<test>")


@pytest.mark.parametrize(
    "road",
    [
        RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True),
        RoadSpec("B", 15.0, tracks="identical", band=(0.011, 2.83)),
        RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True, waviness=2.5),
    ],
)
def test_symbolic_covariance_equals_output_covariance(road):
    """The CasADi block-Lyapunov covariance is random_road.output_covariance, output by output,
    on a design away from the base (stiffness and tire changed too)."""
    base = paper_vehicle()
    units = [
        replace(u, spring_stiffness=u.spring_stiffness * (1.0 + 0.1 * i), tire_damping=30.0)
        for i, u in enumerate(base.units)
    ]
    model = VehicleModel(replace(base, units=tuple(units)))
    rm = road_system(model, road)
    p = ca.MX.sym("p", len(model.p))
    cov = SymbolicCovariance(model, rm, p, WEIGHTED)
    ref = output_covariance(vehicle_state_space(model, coordinates="quasi_static"), rm)
    names = ["heave_acc_Wk", "roll_acc_We", "pitch_acc_We", "heave_acc", "pitch_rate"]
    names += [
        f"{b}_{i}" for b in ("travel", "travel_rate", "tire_load", "body_acc") for i in (1, 4)
    ]
    pairs = [("travel_rate_2", "travel_3"), ("unsprung_1_rate", "tire_deflection_1")]
    if road.band is not None:
        names += ["tire_load_total_2", "unsprung_acc_3", "hdot_1"]
        pairs += [("hdot_2", "tire_load_total_2")]
    got = ca.Function("v", [p], [ca.vertcat(*(cov.variance(n) for n in names))])(model.p)
    want = [ref.variance(n) for n in names]
    scale = max(want)
    np.testing.assert_allclose(np.asarray(got).ravel(), want, rtol=1e-9, atol=1e-12 * scale)
    for a, b in pairs:
        value = float(ca.Function("c", [p], [cov.covariance(a, b)])(model.p))
        assert value == pytest.approx(ref.covariance(a, b), rel=1e-9, abs=1e-12 * scale)


@pytest.mark.parametrize("waviness", [2.0, 1.8])
def test_gradients_against_finite_differences(waviness):
    """Exact gradients, also through a shaping filter (fixed; the vehicle varies)."""
    spec = spec_of(
        road={**ROAD, "waviness": waviness},
        variable=[
            *AXLES,
            {"name": "k_rear", "target": "spring_stiffness", "axle": "rear", "scale": [0.7, 1.3]},
        ],
        objective={"maximize": "harvested_power_total_w"},
        constraint=[
            {"metric": "rms_weighted_acceleration_m_s2", "max": 0.8},
            {"metric": "rms_suspension_travel_m[3]", "max": 0.02},
            {"metric": "rms_body_acceleration_m_s2.pitch", "max": 2.0},
        ],
    )
    problem = Problem(spec)
    d = ca.MX.sym("d", 3)
    jac = ca.Function("j", [d], [ca.jacobian(problem.evaluate(d), d)])
    x = np.array([1800.0, 2600.0, 1.1])
    J = np.asarray(jac(x))
    for k in range(3):
        h = 1e-5 * x[k]
        e = np.zeros(3)
        e[k] = h
        fd = (
            np.asarray(problem.evaluate(x + e)).ravel()
            - np.asarray(problem.evaluate(x - e)).ravel()
        ) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, rtol=2e-5, atol=1e-9 * np.abs(J).max())
    assert np.all(np.abs(J) > 0.0)  # every metric depends on every variable here


def test_known_answer_white_road_power_is_n_k_q_over_2():
    """With c = 0 and a white road velocity w at every wheel (identical tracks, no delay, so
    the tire deflections are stationary: E[(h - z)(hdot - z')] = 0),
    each wheel takes in k E[w (h - z)] = k q / 2 whatever the damping, and all of it ends in
    the harvesters: total N k q / 2 (docs/random-road.md)."""
    base = paper_vehicle()
    vehicle = replace(base, units=tuple(replace(u, tire_damping=0.0) for u in base.units))
    road = RoadSpec("C", 20.0)
    spec = spec_of(
        objective={"maximize": "harvested_power_total_w"},
        road={**ROAD, "tracks": "identical", "wheelbase_delay": False},
    )
    spec = replace(spec, base_vehicle=vehicle)
    sol = optimize(spec)
    q = road.intensity.two_sided_hz
    expected = sum(u.tire_stiffness for u in vehicle.units) * q / 2.0
    assert sol.status == "optimal"
    assert sol.values["harvested_power_total_w"] == pytest.approx(expected, rel=1e-7)


def test_known_answer_best_load_resistance(tmp_path):
    """Electrical harvesters (coil r = 1 ohm) on the closed-form road of the test above: the
    harvesters dissipate N k q / 2 whatever their damping, the loads collect R / (R + r) of it,
    so the best load is the largest allowed and the power R_max / (R_max + r) N k q / 2. Checks
    the load-resistance mapping (damping (B l)^2 / (R + r), load share) end to end."""
    from regen_suspension.vehicle import Harvester

    base = paper_vehicle()
    units = tuple(
        replace(
            u,
            tire_damping=0.0,
            harvester_damping=100.0**2 / 5.0,
            harvester=Harvester(100.0, 1.0, 4.0),
        )
        for u in base.units
    )
    (tmp_path / "car.toml").write_text(vehicle_to_toml(replace(base, units=units)))
    data = {
        "base_vehicle": "car.toml",
        "variable": [{"name": "R", "target": "load_resistance", "range": [0.5, 20.0]}],
        "road": {**ROAD, "tracks": "identical", "wheelbase_delay": False},
        "objective": {"maximize": "harvested_power_total_w"},
        "solver": {"starts": 2},
    }
    sol = optimize(parse_spec(data, str(tmp_path / "spec.toml")))
    q = RoadSpec("C", 20.0).intensity.two_sided_hz
    expected = 20.0 / 21.0 * sum(u.tire_stiffness for u in units) * q / 2.0
    assert sol.status == "optimal"
    assert sol.design["R"] == pytest.approx(20.0, rel=1e-6)
    assert sol.values["harvested_power_total_w"] == pytest.approx(expected, rel=1e-7)
    assert sol.vehicle.units[0].harvester_damping == pytest.approx(100.0**2 / 21.0, rel=1e-6)


def test_known_answer_active_travel_constraint_by_bisection():
    """min Wk with one damping for all units, travel limited below its value at the
    unconstrained optimum: the optimum is where travel meets the limit (bisection)."""
    one = [{"name": "damping", "target": "harvester_damping", "range": [300.0, 8000.0]}]
    free = optimize(spec_of(variable=one, objective={"minimize": "rms_weighted_acceleration_m_s2"}))
    assert free.status == "optimal"
    c_free = free.design["damping"]
    assert 300.0 < c_free < 8000.0  # an interior minimum
    travel = "rms_suspension_travel_m[1]"
    spec = spec_of(
        variable=one,
        objective={"minimize": "rms_weighted_acceleration_m_s2"},
        constraint=[{"metric": travel, "max": 1.0}],
    )

    def travel_at(c):
        from regen_suspension.random_road import random_road_response

        v = design_vehicle(spec, {"damping": c})
        return random_road_response(VehicleModel(v), spec.road_spec).ride[
            "rms_suspension_travel_m"
        ][0]

    limit = 0.8 * travel_at(c_free)
    lo, hi = c_free, 8000.0
    assert travel_at(hi) < limit  # travel falls with damping: a root in between
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if travel_at(mid) > limit else (lo, mid)
    spec = spec_of(
        variable=one,
        objective={"minimize": "rms_weighted_acceleration_m_s2"},
        constraint=[{"metric": travel, "max": limit}],
    )
    sol = optimize(spec)
    assert sol.status == "optimal"
    assert sol.design["damping"] == pytest.approx(0.5 * (lo + hi), rel=1e-5)
    assert sol.values[travel] == pytest.approx(limit, rel=1e-6)


def _box_sweep(spec, points):
    sweep = spec.sweep_spec(points, ("harvested_power_total_w", "rms_weighted_acceleration_m_s2"))
    columns = design_columns(sweep, range(sweep.n_designs))
    return columns | evaluate_designs(sweep, design_batch(sweep, columns))


@pytest.mark.slow  # IPOPT and a dense sweep
def test_optimum_and_front_beat_a_dense_sweep_of_the_same_box():
    spec = spec_of(
        objective={"maximize": "harvested_power_total_w"},
        constraint=[{"metric": "rms_weighted_acceleration_m_s2", "max": 0.76}],
        solver={"starts": 2},
    )
    sol = optimize(spec)
    assert sol.status == "optimal"
    best = sol.values["harvested_power_total_w"]
    out = _box_sweep(spec, 12)
    power, wk = out["harvested_power_total_w"], out["rms_weighted_acceleration_m_s2"]
    feasible = wk <= 0.76
    assert feasible.any() and not feasible.all()
    assert best >= power[feasible].max() * (1.0 - 1e-9)
    assert sol.values["rms_weighted_acceleration_m_s2"] <= 0.76 * (1.0 + 1e-6)

    front = trace_front(spec, 6)
    fx = np.array([p["rms_weighted_acceleration_m_s2"] for p in front])
    fy = np.array([p["harvested_power_total_w"] for p in front])
    assert np.all(np.diff(fx) > 0) and np.all(np.diff(fy) >= -1e-9 * fy.max())
    mask = pareto_mask({"w": wk, "p": power}, [("w", "min"), ("p", "max")])
    assert mask.sum() >= 3
    # No sweep design dominates a front point: none is as comfortable and harvests more.
    for x, y in zip(fx, fy, strict=True):
        assert not np.any((wk <= x * (1.0 + 1e-9)) & (power > y * (1.0 + 1e-9))), (x, y)
    # and the front spans the sweep's Pareto points' comfort (nothing beats its comfort end).
    assert np.all(wk[mask] >= fx[0] * (1.0 - 1e-6))


@pytest.mark.slow  # IPOPT on an infeasible box
def test_infeasible_is_reported_with_the_least_violated_constraint():
    spec = spec_of(
        objective={"maximize": "harvested_power_total_w"},
        constraint=[{"metric": "rms_weighted_acceleration_m_s2", "max": 0.3}],
    )
    sol = optimize(spec)
    data = sol.as_dict()
    assert data["status"] == "infeasible"
    v = data["least_violated"]
    assert v["constraint"] == "rms_weighted_acceleration_m_s2" and v["value"] > 0.3
    # The least infeasible design is the most comfortable one in the box.
    free = optimize(spec_of(objective={"minimize": "rms_weighted_acceleration_m_s2"}))
    assert v["value"] == pytest.approx(free.values["rms_weighted_acceleration_m_s2"], rel=1e-5)


def test_cli_json_reproduced_by_random_road(tmp_path, capsys):
    from regen_suspension.cli import main

    spec = tmp_path / "opt.toml"
    spec.write_text(
        """
[[variable]]
name = "front_damping"
target = "harvester_damping"
axle = "front"
scale = [0.3, 2.0]
[[variable]]
name = "rear_spring"
target = "spring_stiffness"
units = ["rear right", "rear left"]
range = [20000.0, 45000.0]
[road]
road_class = "C"
speed = 20
[objective]
minimize = "rms_weighted_acceleration_m_s2"
[[constraint]]
metric = "harvested_power_w[1]"
min = 95.0
[[constraint]]
metric = "rms_tire_load_n[3]"
max = 1500.0
[solver]
starts = 2
"""
    )
    out = tmp_path / "out"
    assert main(["optimize", str(spec), "--json", "--out", str(out)]) == 0
    result = json.loads(capsys.readouterr().out)
    assert json.loads((out / "result.json").read_text()) == result
    assert result["status"] == "optimal"
    assert set(result) >= {"status", "objective", "constraints", "design", "road_args"}
    assert result["road_args"] == [
        "--road-class",
        "C",
        "--speed",
        "20",
        "--tracks",
        "coherent",
        "--wheelbase-delay",
    ]
    assert set(result["design"]) == {"front_damping", "rear_spring"}
    for start in result["solver"]["starts"]:
        assert start["return_status"] == "Solve_Succeeded"
        assert start["kkt"]["dual_infeasibility"] <= 1e-8
        assert start["kkt"]["primal_infeasibility"] <= 1e-8
    argv = ["random-road", "--vehicle", str(out / "optimal_vehicle.toml"), *result["road_args"]]
    assert main([*argv, "--json"]) == 0
    road = json.loads(capsys.readouterr().out)

    def lookup(name):
        key, _, index = name.partition("[")
        return road[key][int(index[:-1]) - 1] if index else road[key]

    assert lookup(result["objective"]["name"]) == pytest.approx(
        result["objective"]["value"], rel=1e-12
    )
    for name, c in result["constraints"].items():
        assert lookup(name) == pytest.approx(c["value"], rel=1e-12)
        assert c["sense"] in ("<=", ">=")
        ok = (
            c["value"] <= c["limit"] * (1 + 1e-6)
            if c["sense"] == "<="
            else (c["value"] >= c["limit"] * (1 - 1e-6))
        )
        assert ok, name
    optimal = (out / "optimal_vehicle.toml").read_text()
    assert vehicle_to_toml(design_vehicle(load_spec(spec), result["design"])) == optimal
    assert main(["optimize", str(spec)]) == 0
    assert "status: optimal" in capsys.readouterr().out


@pytest.mark.parametrize(
    "change, message",
    [
        ({"objective": {"maximize": "harvested_power_w"}}, "harvested_power_w[i]"),
        ({"objective": {"maximize": "nonsense"}}, "unknown random-road key"),
        ({"objective": {"maximize": "rms_suspension_travel_m[9]"}}, "1..4"),
        ({"objective": {}}, "exactly one of"),
        ({"constraint": [{"metric": "rms_weighted_acceleration_m_s2"}]}, '"max", "min"'),
        ({"variable": [{"name": "v", "target": "speed", "range": [1.0, 2.0]}]}, "design variable"),
        ({"variable": [{**AXLES[0], "points": 3}]}, "continuous"),
        ({"variable": [{**AXLES[0], "range": [-1.0, 2.0]}]}, ">= 0"),
        ({"road": {"road_class": "C"}}, '"speed"'),
        ({"extra": 1}, 'unknown key "extra"'),
        ({"solver": {"starts": 0}}, "starts"),
    ],
)
def test_spec_errors(change, message):
    data = {"variable": AXLES, "road": ROAD, "objective": {"maximize": "harvested_power_total_w"}}
    with pytest.raises(OptimizeSpecError) as err:
        parse_spec(data | change, "<test>")
    assert message in str(err.value)


def test_cli_bad_spec_exits_2(tmp_path, capsys):
    from regen_suspension.cli import main

    bad = tmp_path / "bad.toml"
    bad.write_text('[objective]\nmaximize = "x"\n')
    assert main(["optimize", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "Traceback" not in err


def test_example_spec_parses(examples_dir):
    spec = load_spec(examples_dir / "optimize.toml")
    assert spec.maximize and spec.objective.name == "harvested_power_total_w"
    assert spec.road.tracks == "coherent" and spec.road.wheelbase_delay


@pytest.mark.slow  # IPOPT front and sweep through the CLI
def test_cli_front_drawn_with_the_sweep_of_the_same_box(tmp_path, capsys, examples_dir):
    from regen_suspension.cli import main

    box = tmp_path / "box.toml"
    box.write_text(
        '[sampling]\nmethod = "grid"\n'
        + "".join(
            f'[[parameter]]\nname = "{v["name"]}"\ntarget = "harvester_damping"\n'
            f'axle = "{v["axle"]}"\nrange = {v["range"]}\npoints = 4\n'
            for v in AXLES
        )
        + '[road]\nroad_class = "C"\nspeed = 20.0\ntracks = "coherent"\nwheelbase_delay = true\n'
        + '[outputs]\nmetrics = ["harvested_power_total_w", "rms_weighted_acceleration_m_s2"]\n'
    )
    results = tmp_path / "box.parquet"
    assert main(["sweep", str(box), "--out", str(results), "--no-progress"]) == 0
    capsys.readouterr()
    out = tmp_path / "out"
    spec = examples_dir / "optimize.toml"
    argv = ["optimize", str(spec), "--front", "3", "--out", str(out), "--sweep", str(results)]
    assert main([*argv, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["front"]) == 3 and (out / "front.png").stat().st_size > 10_000
    assert main(["optimize", str(spec), "--sweep", str(results)]) == 2
    assert "--front" in capsys.readouterr().err
    # Only what is missing is named: with --out given the message asks for --front alone.
    assert main(["optimize", str(spec), "--sweep", str(results), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "give --front N" in err and "--out DIR" not in err
    other = tmp_path / "other.toml"
    other.write_text(box.read_text().replace("6000.0", "9000.0"))
    assert main(["sweep", str(other), "--out", str(tmp_path / "o.parquet"), "--no-progress"]) == 0
    capsys.readouterr()
    argv[-1] = str(tmp_path / "o.parquet")
    assert main(argv) == 2
    assert "not a sweep of the same box" in capsys.readouterr().err


def test_unbounded_metric_is_a_clear_error():
    """Independent tracks without delay: travel follows the warp random walk (unbounded)."""
    spec = spec_of(
        road={**ROAD, "tracks": "independent", "wheelbase_delay": False},
        objective={"maximize": "harvested_power_total_w"},
        constraint=[{"metric": "rms_suspension_travel_m[1]", "max": 0.02}],
    )
    with pytest.raises(ValueError, match=r"rms_suspension_travel_m\[1\]: unbounded"):
        optimize(spec)


def test_hardware_variables_on_the_rotary_car(tmp_path, capsys, examples_dir):
    """Motion ratio per axle and rotor inertia as design variables of the ball-screw car: the
    optimum's values are reproduced by random-road on the written vehicle (its self-check)."""
    from regen_suspension.cli import main

    spec = tmp_path / "rotary.toml"
    spec.write_text(
        f"""
base_vehicle = "{examples_dir / "rotary_sedan.toml"}"
[[variable]]
name = "mr_front"
target = "motion_ratio"
axle = "front"
range = [0.6, 1.0]
[[variable]]
name = "rotor"
target = "rotor_inertia"
scale = [0.2, 3.0]
[road]
road_class = "C"
speed = 20
[objective]
minimize = "rms_weighted_acceleration_m_s2"
[[constraint]]
metric = "rms_suspension_travel_m[1]"
max = 0.0105
"""
    )
    assert main(["optimize", str(spec), "--json", "--out", str(tmp_path / "out")]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["status"] in ("optimal", "acceptable")
    args = ["random-road", "--vehicle", str(tmp_path / "out" / "optimal_vehicle.toml")]
    assert main([*args, *result["road_args"], "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    travel = again["rms_suspension_travel_m"][0]
    assert travel == pytest.approx(result["constraints"]["rms_suspension_travel_m[1]"]["value"])
    assert again["rms_weighted_acceleration_m_s2"] == pytest.approx(result["objective"]["value"])


def test_lift_off_probability_constraint(tmp_path, capsys):
    """A lift-off probability limit on a class D road binds the rear damping from below: the
    optimum's value is random-road's, at the limit."""
    from regen_suspension.cli import main

    spec = tmp_path / "lift.toml"
    spec.write_text(
        """
[[variable]]
name = "rear_damping"
target = "harvester_damping"
axle = "rear"
range = [300.0, 6000.0]
[road]
road_class = "D"
speed = 20
[objective]
minimize = "rms_weighted_acceleration_m_s2"
[[constraint]]
metric = "lift_off_probability[3]"
max = 0.05
"""
    )
    assert main(["optimize", str(spec), "--json", "--out", str(tmp_path / "out")]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["status"] == "optimal"
    value = result["constraints"]["lift_off_probability[3]"]["value"]
    args = ["random-road", "--vehicle", str(tmp_path / "out" / "optimal_vehicle.toml")]
    assert main([*args, *result["road_args"], "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["lift_off_probability"][2] == pytest.approx(value, rel=1e-6)
    # Unconstrained, Wk is least near 1000 N s/m with lift-off 0.066: the limit binds.
    assert value == pytest.approx(0.05, rel=1e-4)
    assert 1000.0 < result["design"]["rear_damping"] < 2000.0


def test_an_optimum_no_vehicle_file_may_hold_is_refused(
    tmp_path, capsys, monkeypatch, examples_dir
):
    """A body mass of 9.9e8 kg was reported "acceptable" and written as optimal_vehicle.toml,
    which random-road then refused."""
    import types
    from dataclasses import replace

    import regen_suspension.design.optimize as optimize_package
    from regen_suspension.cli import main

    vehicle = paper_vehicle()
    heavy = replace(vehicle, body=replace(vehicle.body, mass=9.9e8))
    monkeypatch.setattr(
        optimize_package, "optimize", lambda spec: types.SimpleNamespace(vehicle=heavy)
    )
    out = tmp_path / "out"
    argv = ["optimize", str(examples_dir / "optimize.toml"), "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "body mass" in err and "outside what a vehicle file accepts" in err
    assert not out.exists()


def test_optimize_warns_that_a_rectifier_is_solved_as_a_resistor(tmp_path, capsys):
    """Its random-road model is linear: a vehicle with rectifiers gets the warning that
    random-road and the validity fields give."""
    from regen_suspension.cli import main
    from regen_suspension.design.load_resistance import with_harvesters

    electrical = with_harvesters(paper_vehicle(), 60.0, 4.0, 8.0)
    units = tuple(
        replace(u, harvester=replace(u.harvester, battery_voltage=12.0)) for u in electrical.units
    )
    (tmp_path / "rectified.toml").write_text(vehicle_to_toml(replace(electrical, units=units)))
    spec = tmp_path / "opt.toml"
    spec.write_text(
        """
base_vehicle = "rectified.toml"
[[variable]]
name = "rear_spring"
target = "spring_stiffness"
units = ["rear right", "rear left"]
range = [20000.0, 45000.0]
[road]
road_class = "C"
speed = 20
[objective]
minimize = "rms_weighted_acceleration_m_s2"
[solver]
starts = 1
"""
    )
    assert main(["optimize", str(spec), "--json"]) == 0
    (warning,) = json.loads(capsys.readouterr().out)["warnings"]
    assert "ignores the rectifier" in warning and "units 1, 2, 3, 4:" in warning
    assert "simulate --model nonlinear" in warning
