"""Sweep files: validation messages, hashing, sampling (grid/LHS/Sobol) and design arrays."""

from __future__ import annotations

import copy
import itertools
import math
import pickle
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from regen_suspension.design.sweep.designs import design_batch
from regen_suspension.design.sweep.sampling import design_columns
from regen_suspension.design.sweep.spec import SweepSpecError, load_spec, parse_spec
from regen_suspension.model import parameter_layout, parameter_vector
from regen_suspension.vehicle import Harvester, paper_vehicle, parse_vehicle, vehicle_to_toml

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SRC = "sweep.toml"


def base_spec() -> dict:
    return {
        "sampling": {"method": "grid"},
        "parameter": [
            {
                "name": "front_damping",
                "target": "harvester_damping",
                "axle": "front",
                "scale": [0.25, 1.5],
                "points": 3,
            },
            {"name": "speed", "target": "speed", "values": [10.0, 20.0]},
        ],
        "road": {"road_class": "C"},
        "outputs": {"metrics": ["rms_tire_load_n", "harvested_power_total_w"], "chunk_size": 4},
    }


def problems_of(data: dict) -> list[str]:
    with pytest.raises(SweepSpecError) as info:
        parse_spec(data, SRC)
    err = info.value
    assert str(err).startswith(f"{SRC}: {len(err.problems)} problem(s):\n  - ")
    assert pickle.loads(pickle.dumps(err)).problems == err.problems
    return err.problems


def test_base_spec_parses_with_counts_and_columns():
    spec = parse_spec(base_spec(), SRC)
    assert spec.n_designs == 3 * 2
    assert spec.n_chunks == 2
    assert list(spec.chunk_range(1)) == [4, 5]
    assert spec.parameters[0].units == (0, 1)  # the paper's units 1 and 2 are the front axle
    # Outputs in the fixed catalogue order; per-unit metrics give one column per unit + max.
    assert spec.output_columns == (
        "harvested_power_total_w",
        *(f"rms_tire_load_n_u{i}" for i in range(1, 5)),
        "rms_tire_load_n_max",
    )
    with pytest.raises(ValueError, match="out of range"):
        spec.chunk_range(2)


def test_every_problem_is_reported_at_once():
    data = base_spec()
    data["colour"] = "red"
    data["sampling"] = {"method": "lhs", "samples": 10}  # no seed
    data["parameter"] += [
        {"name": "k", "target": "spring_stiffness", "units": [5], "range": [1.0, 2.0]},
        {"name": "tyre", "target": "tire_stiffness", "range": [3.0, 1.0]},
        {"name": "x", "target": "wheel_size", "values": [1.0]},
        {"name": "m", "target": "mass", "values": [1.0], "scale": [1.0, 2.0]},
    ]
    data["outputs"]["metrics"] = ["comfort"]
    problems = problems_of(data)
    expected = [
        'top level: unknown key "colour"',
        'sampling: method "lhs" needs an integer "seed"',
        'outputs: unknown metrics string "comfort"',
    ]
    for text in expected:
        assert any(p.startswith(text) for p in problems), (text, problems)
    assert len(problems) == len(expected)

    data["sampling"]["seed"] = 3
    data["outputs"]["metrics"] = ["rms_tire_load_n"]
    problems = problems_of(data)
    expected = [
        'top level: unknown key "colour"',
        'parameter 1 ("front_damping"): "points" applies to "range"/"scale" on a grid only',
        'parameter 3 ("k"): key "units": 5 is not a unit of "paper sedan"',
        'parameter 4 ("tyre"): key "range": low must be below high, got [3.0, 1.0]',
        'parameter 5 ("x"): key "target": must be one of',
        'parameter 6 ("m"): give exactly one of "range", "scale"',
    ]
    for text in expected:
        assert any(p.startswith(text) for p in problems), (text, problems)
    assert len(problems) == len(expected)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda d: d["parameter"][0].update(scale=[-1.0, 1.0]),
            "harvester_damping must be >= 0, but the levels reach -2500.0 (-1.0 x base 2500.0)",
        ),
        (
            lambda d: d["parameter"][1].update(values=[0.0, 10.0]),
            "speed must be > 0, but the levels reach 0.0",
        ),
        (lambda d: d["parameter"][0].pop("points"), 'a grid needs "points"'),
        (lambda d: d["parameter"][0].update(points=1), 'key "points": must be an integer >= 2'),
        (lambda d: d["parameter"][1].update(values=[10.0, 10.0]), "lists a value twice"),
        (lambda d: d["parameter"][1].update(name="front_damping"), "the name is used twice"),
        (
            lambda d: d["parameter"].append(
                {"name": "c1", "target": "harvester_damping", "units": [1], "values": [1.0]}
            ),
            'parameters "front_damping" and "c1" both set harvester_damping of unit 1',
        ),
        (lambda d: d["parameter"][1].update(units=[1]), '"speed" is not a unit quantity'),
        (lambda d: d["parameter"][0].update(axle="middle"), 'key "axle": must be "front"'),
        (lambda d: d["parameter"][0].update(units=[1]), 'give "units" or "axle", not both'),
        (
            lambda d: d["parameter"].append(
                {"name": "R", "target": "load_resistance", "values": [4.0]}
            ),
            "load_resistance needs the electrical form [unit.harvester], but unit 1 "
            '("front right")',
        ),
        (
            lambda d: d["parameter"].append(
                {"name": "road", "target": "road_class", "values": ["C", "Z"]}
            ),
            'must be a non-empty array of classes "A".."H"',
        ),
        (lambda d: d.pop("road"), 'road: give "road_class"'),
        (lambda d: d["road"].update(tracks="crossed"), 'road: key "tracks": must be one of'),
        (lambda d: d["sampling"].update(seed=1), "seed apply to lhs and sobol only"),
        (
            lambda d: d.update(sampling={"method": "sobol", "samples": 100, "seed": 0}),
            "Sobol points keep their balance only in powers of 2, got 100 (use 64 or 128",
        ),
        (lambda d: d["outputs"].update(chunk_size=0), 'key "chunk_size": must be an integer >= 1'),
        (
            lambda d: d["parameter"][1].update(name="rms_tire_load_n_max"),
            "the name is a reserved result column",
        ),
        (
            lambda d: d.update(pareto={"objectives": {"rms_tire_load_n_max": "least"}}),
            'objective "rms_tire_load_n_max": must be "min" or "max"',
        ),
        (
            lambda d: d.update(lqr={"travel": 100.0}),
            'lqr: weights apply to the "lqr_comparison" metric, which is not listed',
        ),
        (
            lambda d: (
                d["outputs"]["metrics"].append("lqr_comparison") or d.update(lqr={"force": 0})
            ),
            "lqr: LQR weight force must be >= 1e-18",
        ),
        (
            lambda d: (
                d["outputs"]["metrics"].append("lqr_comparison") or d.update(lqr={"comfort": 1})
            ),
            'lqr: unknown key "comfort"',
        ),
        (lambda d: d.pop("outputs"), "missing table [outputs]"),
        (lambda d: d.pop("sampling"), "missing table [sampling]"),
        (lambda d: d.pop("parameter"), "no parameters"),
    ],
)
def test_single_problems(change, message):
    data = copy.deepcopy(base_spec())
    change(data)
    problems = problems_of(data)
    assert any(message in p for p in problems), problems


def test_load_spec_file_errors_and_relative_base_vehicle(tmp_path):
    with pytest.raises(SweepSpecError, match="file not found"):
        load_spec(tmp_path / "missing.toml")
    (tmp_path / "broken.toml").write_text("[sampling\n")
    with pytest.raises(SweepSpecError, match="TOML syntax error"):
        load_spec(tmp_path / "broken.toml")

    truck = (EXAMPLES / "truck_6.toml").read_text()
    (tmp_path / "cars").mkdir()
    (tmp_path / "cars" / "truck.toml").write_text(truck)
    spec_text = """
base_vehicle = "cars/truck.toml"
[sampling]
method = "lhs"
samples = 8
seed = 2
[[parameter]]
name = "rear_springs"
target = "spring_stiffness"
axle = "rear"
scale = [0.8, 1.2]
[road]
road_class = "B"
speed = 25.0
[outputs]
metrics = ["harvested_power_total_w"]
"""
    (tmp_path / "s.toml").write_text(spec_text)
    spec = load_spec(tmp_path / "s.toml")
    assert spec.base_vehicle.n_units == 6
    assert spec.parameters[0].units == (4, 5)  # rear axle of the three-axle truck
    # A bad base vehicle's own problems are passed on.
    (tmp_path / "cars" / "truck.toml").write_text(truck.replace("mass = 12000.0", "mass = -1.0"))
    with pytest.raises(SweepSpecError, match=r'base vehicle .*truck\.toml: body: key "mass"'):
        load_spec(tmp_path / "s.toml")


def test_hash_follows_the_results_not_the_formatting():
    spec = parse_spec(base_spec(), SRC)
    reordered = base_spec()
    reordered["outputs"]["metrics"].reverse()  # columns come in catalogue order anyway
    reordered["pareto"] = {
        "objectives": {"rms_tire_load_n_max": "min", "harvested_power_total_w": "max"}
    }
    assert parse_spec(reordered, "elsewhere.toml").hash == spec.hash
    for change in (
        lambda d: d["outputs"].update(chunk_size=5),
        lambda d: d["parameter"][0].update(points=4),
        lambda d: d["road"].update(road_class="D"),
        lambda d: d["parameter"][1].update(values=[10.0, 20.000000001]),
    ):
        data = copy.deepcopy(base_spec())
        change(data)
        assert parse_spec(data, SRC).hash != spec.hash


def test_hash_covers_the_base_vehicle_content(tmp_path):
    text = resources.files("regen_suspension").joinpath("data", "paper_sedan.toml").read_text()
    data = base_spec() | {"base_vehicle": "car.toml"}
    (tmp_path / "car.toml").write_text(text)
    same_car = parse_spec(data, str(tmp_path / "s.toml")).hash
    assert same_car == parse_spec(base_spec(), SRC).hash  # the built-in car is the same car
    (tmp_path / "car.toml").write_text("# a comment\n" + text)
    assert parse_spec(data, str(tmp_path / "s.toml")).hash == same_car
    (tmp_path / "car.toml").write_text(text.replace("mass = 1440.0", "mass = 1441.0"))
    assert parse_spec(data, str(tmp_path / "s.toml")).hash != same_car


# --- sampling --------------------------------------------------------------------------------


def test_grid_is_the_cartesian_product_in_c_order():
    data = base_spec()
    data["parameter"].append({"name": "road", "target": "road_class", "values": ["B", "D"]})
    spec = parse_spec(data, SRC)
    cols = design_columns(spec, range(spec.n_designs))
    got = list(zip(cols["front_damping"], cols["speed"], cols["road"], strict=True))
    expected = list(itertools.product([0.25, 0.875, 1.5], [10.0, 20.0], ["B", "D"]))
    assert got == expected
    # Any block of ids gives the same designs as the whole.
    block = design_columns(spec, range(5, 9))
    assert list(block["speed"]) == list(cols["speed"][5:9])


@pytest.mark.parametrize("method", ["lhs", "sobol"])
def test_random_sampling_is_stratified_seeded_and_block_stable(method):
    n = 64
    data = base_spec()
    data["sampling"] = {"method": method, "samples": n, "seed": 7}
    del data["parameter"][0]["points"]
    data["parameter"][1]["values"] = [10.0, 20.0, 30.0, 40.0]
    spec = parse_spec(data, SRC)
    cols = design_columns(spec, range(n))
    u = (cols["front_damping"] - 0.25) / 1.25
    # LHS: one point per stratum of width 1/n; scrambled Sobol with n = 2^m: the same (a net).
    assert np.array_equal(np.sort(np.floor(u * n)), np.arange(n))
    # A list of 4 levels gets a quarter of the designs each.
    assert sorted(np.unique(cols["speed"], return_counts=True)[1]) == [16] * 4
    again = design_columns(parse_spec(data, SRC), range(10, 20))
    assert np.array_equal(again["front_damping"], cols["front_damping"][10:20])
    data["sampling"]["seed"] = 8
    other = design_columns(parse_spec(data, SRC), range(n))
    assert not np.array_equal(other["front_damping"], cols["front_damping"])


# --- designs as arrays -----------------------------------------------------------------------


def test_design_arrays_match_vehicles_built_field_by_field():
    data = base_spec()
    data["parameter"] += [
        {"name": "rear_k", "target": "spring_stiffness", "units": [3, 4], "values": [31000.0]},
        {"name": "mass", "target": "mass", "scales": [1.1]},
        {
            "name": "x_front",
            "target": "x",
            "units": ["front left", "front right"],
            "range": [1.0, 1.2],
            "points": 2,
        },
    ]
    spec = parse_spec(data, SRC)
    cols = design_columns(spec, range(spec.n_designs))
    batch = design_batch(spec, cols)
    base = paper_vehicle()
    for i in range(spec.n_designs):
        s = cols["front_damping"][i]
        units = list(base.units)
        for j in (0, 1):
            units[j] = replace(
                units[j],
                harvester_damping=base.units[j].harvester_damping * s,
                x=cols["x_front"][i],
            )
        for j in (2, 3):
            units[j] = replace(units[j], spring_stiffness=31000.0)
        body = replace(base.body, mass=1440.0 * 1.1)
        expected = replace(base, body=body, units=tuple(units))
        assert batch.vehicle(i) == expected
        np.testing.assert_array_equal(batch.p[i], parameter_vector(expected))
    np.testing.assert_array_equal(batch.speed, cols["speed"])
    assert set(batch.road_class) == {"C"}
    np.testing.assert_array_equal(batch.load_share, 1.0)


def test_electrical_harvesters_follow_their_fields(tmp_path):
    data = tomllib.loads(vehicle_to_toml(paper_vehicle()))
    for unit in data["unit"]:
        del unit["harvester_damping"]
        unit["harvester"] = {"flux_length": 140.0, "coil_resistance": 4.0, "load_resistance": 4.0}
    vehicle = parse_vehicle(data, "electric.toml")
    (tmp_path / "electric.toml").write_text(vehicle_to_toml(vehicle))
    spec_data = {
        "base_vehicle": "electric.toml",
        "sampling": {"method": "grid"},
        "parameter": [
            {"name": "R", "target": "load_resistance", "axle": "front", "values": [2.0, 12.0]},
            {"name": "rear_c", "target": "harvester_damping", "axle": "rear", "scales": [0.5]},
        ],
        "road": {"road_class": "C", "speed": 20.0},
        "outputs": {"metrics": ["harvested_power_total_w"]},
    }
    spec = parse_spec(spec_data, str(tmp_path / SRC))
    batch = design_batch(spec, design_columns(spec, range(2)))
    for i, R in enumerate((2.0, 12.0)):
        front = Harvester(140.0, 4.0, R)
        rear = vehicle.with_damping_scale(0.5).units[2].harvester
        v = batch.vehicle(i)
        assert v.units[0].harvester == front and v.units[1].harvester == front
        assert v.units[2].harvester == rear
        # C = (B l)^2 / (R + r): front from the swept R, rear at half the base 140^2 / 8.
        expected = [front.damping] * 2 + [0.5 * 140.0**2 / 8.0] * 2
        damping = parameter_layout(4).unit_columns("C")
        np.testing.assert_allclose(batch.p[i, damping], expected, rtol=1e-15)
        np.testing.assert_allclose(
            batch.load_share[i], [R / (R + 4.0)] * 2 + [0.5, 0.5], rtol=1e-15
        )
        assert math.isclose(rear.damping, 0.5 * 140.0**2 / 8.0, rel_tol=1e-14)
        assert v.units[2].harvester_damping == batch.p[i, damping[2]]


def test_road_spectrum_keys(tmp_path):
    """[road] waviness and road_psd (issue 20): parsed, hashed only when set, checked."""
    plain = parse_spec(base_spec(), SRC)
    data = base_spec()
    data["road"]["waviness"] = 2.0
    assert parse_spec(data, SRC).hash == plain.hash  # w = 2 is today's road
    data["road"]["waviness"] = 2.5
    wavy = parse_spec(data, SRC)
    assert wavy.road.waviness == 2.5 and wavy.hash != plain.hash
    n = np.geomspace(0.01, 10.0, 13)
    (tmp_path / "psd.csv").write_text(
        "wavenumber_cycles_per_m,psd_m3\n"
        + "".join(f"{a!r},{3e-4 * (a / 0.1) ** -2.2!r}\n" for a in n.tolist())
    )
    data = base_spec()
    data["road"] = {"road_psd": "psd.csv"}
    measured = parse_spec(data, str(tmp_path / "sweep.toml"))
    assert measured.road.road_psd.table_n == tuple(n.tolist())
    batch = design_batch(measured, design_columns(measured, range(2)))
    from regen_suspension.design.sweep.evaluate import evaluate_designs

    out = evaluate_designs(measured, batch)
    assert np.all(np.isfinite(out["harvested_power_total_w"]))
    for road, message in [
        ({"road_class": "C", "road_psd": "psd.csv"}, "not both"),
        ({"road_class": "C", "waviness": 0.9}, "waviness"),
        ({"road_psd": 3}, "file name"),
        ({"road_psd": "absent.csv"}, "cannot read"),
    ]:
        data = base_spec()
        data["road"] = road
        with pytest.raises(SweepSpecError) as info:
            parse_spec(data, str(tmp_path / "sweep.toml"))
        assert any(message in p for p in info.value.problems), (road, info.value.problems)
