"""Vehicle files: loader/validator messages, the built-in paper vehicle, writer round trip."""

from __future__ import annotations

import math
import pickle
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from regen_suspension.cli import main
from regen_suspension.vehicle import (
    Harvester,
    Vehicle,
    VehicleFileError,
    load_vehicle,
    paper_vehicle,
    parse_vehicle,
    resolve_vehicle,
    vehicle_to_toml,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SRC = "bad.toml"  # source name the parse_vehicle cases must quote


def paper_dict() -> dict:
    text = resources.files("regen_suspension").joinpath("data", "paper_sedan.toml").read_text()
    return tomllib.loads(text)


def problems_of(data: dict) -> list[str]:
    with pytest.raises(VehicleFileError) as info:
        parse_vehicle(data, SRC)
    err = info.value
    assert err.path == SRC
    assert str(err).startswith(f"{SRC}: {len(err.problems)} problem(s):\n  - ")
    return err.problems


def same(a: Vehicle, b: Vehicle) -> bool:
    """Equal apart from the file they came from."""
    return replace(a, source="") == replace(b, source="")


def electrical(data: dict, i: int, **harvester) -> None:
    unit = data["unit"][i]
    del unit["harvester_damping"]
    unit["harvester"] = {"flux_length": 140.0, "coil_resistance": 4.0, "load_resistance": 4.0}
    unit["harvester"].update(harvester)


def write(tmp_path: Path, text: str, name: str = "car.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# --- the built-in paper vehicle ----------------------------------------------------------------


def test_paper_vehicle_is_the_model_md_case_study():
    v = paper_vehicle()
    assert v.name == "paper sedan" and v.n_units == 4
    assert (v.body.mass, v.body.roll_inertia, v.body.pitch_inertia) == (1440.0, 900.0, 2000.0)
    a, b, d = 1.016, 1.524, 1.5
    expected = [  # paper numbering: name, x, y, K, C
        ("front right", a, -d / 2, 35000.0, 2500.0),
        ("front left", a, d / 2, 35000.0, 2500.0),
        ("rear right", -b, -d / 2, 30000.0, 2000.0),
        ("rear left", -b, d / 2, 30000.0, 2000.0),
    ]
    for u, (name, x, y, K, C) in zip(v.units, expected, strict=True):
        assert (u.name, u.x, u.y, u.spring_stiffness, u.harvester_damping) == (name, x, y, K, C)
        assert (u.unsprung_mass, u.tire_stiffness, u.tire_damping) == (80.0, 200000.0, 10.0)
        assert u.harvester is None and u.load_share == 1.0


def test_paper_vehicle_reproduces_table_1_frequencies():
    """Independent of the derivation package: MODEL.md's K and M blocks built with numpy."""
    v = paper_vehicle()
    xs = np.array([[u.y for u in v.units], [-u.x for u in v.units]])
    ks = np.diag([u.spring_stiffness for u in v.units])
    kt = np.diag([u.tire_stiffness for u in v.units])
    ones = np.ones((4, 1))
    stiffness = np.block(
        [
            [ones.T @ ks @ ones, ones.T @ ks @ xs.T, -ones.T @ ks],
            [xs @ ks @ ones, xs @ ks @ xs.T, -xs @ ks],
            [-ks @ ones, -ks @ xs.T, ks + kt],
        ]
    )
    mass = np.diag([1440.0, 900.0, 2000.0] + [u.unsprung_mass for u in v.units])
    f = np.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)) / (2 * np.pi)
    table_1 = [1.3274, 1.3414, 1.5682, 8.5404, 8.5560, 8.6366, 8.6450]
    np.testing.assert_allclose(f, table_1, atol=1.5e-4)


def test_example_paper_sedan_matches_packaged_file():
    packaged = resources.files("regen_suspension").joinpath("data", "paper_sedan.toml")
    assert (EXAMPLES / "paper_sedan.toml").read_text() == packaged.read_text()
    assert same(load_vehicle(EXAMPLES / "paper_sedan.toml"), paper_vehicle())


def test_paper_vehicle_does_not_depend_on_working_directory(tmp_path, monkeypatch):
    paper_vehicle.cache_clear()
    monkeypatch.chdir(tmp_path)
    assert paper_vehicle().body.mass == 1440.0


def test_truck_example_is_a_symmetric_three_axle_truck():
    v = load_vehicle(EXAMPLES / "truck_6.toml")
    assert v.n_units == 6 and v.body.mass == 12000.0
    assert sorted({u.x for u in v.units}) == [-2.9, -1.5, 2.5]
    for right, left in zip(v.units[::2], v.units[1::2], strict=True):
        assert (right.y, left.y) == (-1.0, 1.0)
        assert replace(right, name="", y=0.0) == replace(left, name="", y=0.0)
    car = paper_vehicle().units[0]
    assert all(u.spring_stiffness > car.spring_stiffness for u in v.units)
    assert all(u.tire_stiffness > car.tire_stiffness for u in v.units)
    assert all(u.unsprung_mass > car.unsprung_mass for u in v.units)


def test_resolve_vehicle(tmp_path):
    assert resolve_vehicle(None) is paper_vehicle()
    path = write(tmp_path, vehicle_to_toml(paper_vehicle()))
    loaded = resolve_vehicle(str(path))
    assert loaded.source == str(path) and same(loaded, paper_vehicle())


# --- accepted forms ------------------------------------------------------------------------------


def test_electrical_form_gives_damping_and_load_share():
    data = paper_dict()
    for i in range(4):
        electrical(data, i, flux_length=150.0, coil_resistance=1.5, load_resistance=6.0)
    v = parse_vehicle(data, "e.toml")
    for u in v.units:
        assert u.harvester == Harvester(150.0, 1.5, 6.0, None)
        assert u.harvester_damping == pytest.approx(150.0**2 / 7.5, rel=1e-15)  # 3000 N s/m
        assert u.load_share == pytest.approx(6.0 / 7.5, rel=1e-15)


def test_inductance_on_every_unit_is_accepted():
    data = paper_dict()
    for i in range(4):
        electrical(data, i, inductance=0.01)
    v = parse_vehicle(data, "rl.toml")
    assert all(u.harvester.inductance == 0.01 for u in v.units)


def test_integers_accepted_as_floats_and_defaults():
    data = paper_dict()
    del data["name"]
    data["body"]["mass"] = 1440
    del data["unit"][2]["name"]
    v = parse_vehicle(data, "some/dir/my_car.toml")
    assert v.name == "my_car" and v.source == "some/dir/my_car.toml"
    assert type(v.body.mass) is float and v.body.mass == 1440.0
    assert v.units[2].name == "unit 3"


# --- writer ---------------------------------------------------------------------------------------


def test_round_trip_paper_and_truck(tmp_path):
    for v in (paper_vehicle(), load_vehicle(EXAMPLES / "truck_6.toml")):
        assert same(load_vehicle(write(tmp_path, vehicle_to_toml(v))), v)


def test_round_trip_electrical_scaled_and_odd_names(tmp_path):
    data = paper_dict()
    for i in range(4):
        electrical(data, i, coil_resistance=0.3 * (i + 1), inductance=0.002)
    data["name"] = 'quote " back \\ tab \t newline \n del \x7f é ✓'
    data["unit"][0]["x"] = 1.0 / 3.0  # needs all 17 digits
    v = parse_vehicle(data, "odd.toml")
    assert same(load_vehicle(write(tmp_path, vehicle_to_toml(v))), v)
    damper = paper_vehicle().with_damping_scale(0.37)
    assert same(load_vehicle(write(tmp_path, vehicle_to_toml(damper))), damper)


def test_writer_refuses_inconsistent_harvester():
    v = parse_vehicle(paper_dict(), "p.toml")
    unit = replace(v.units[0], harvester=Harvester(140.0, 4.0, 4.0))  # C 2450 != 2500
    with pytest.raises(ValueError, match=r"unit 1 \('front right'\).*2450"):
        vehicle_to_toml(replace(v, units=(unit, *v.units[1:])))


# --- with_damping_scale ---------------------------------------------------------------------------


def test_with_damping_scale():
    scaled = paper_vehicle().with_damping_scale(0.25)
    assert [u.harvester_damping for u in scaled.units] == [625.0, 625.0, 500.0, 500.0]
    assert [u.spring_stiffness for u in scaled.units] == [35000.0, 35000.0, 30000.0, 30000.0]
    data = paper_dict()
    for i in range(4):
        electrical(data, i, coil_resistance=2.0, load_resistance=6.0)
    half = parse_vehicle(data, "e.toml").with_damping_scale(0.5)
    for u in half.units:
        assert u.harvester_damping == pytest.approx(0.5 * 140.0**2 / 8.0, rel=1e-14)
        assert u.harvester.damping == pytest.approx(u.harvester_damping, rel=1e-14)
        assert u.load_share == 0.75
    for bad in (-0.1, math.nan):
        with pytest.raises(ValueError, match="damping scale must be finite and >= 0"):
            paper_vehicle().with_damping_scale(bad)


# --- rejected inputs: one problem each ------------------------------------------------------------


def _set(*path_and_value):
    *path, value = path_and_value

    def mutate(data):
        target = data
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value

    return mutate


def _delete(*path):
    def mutate(data):
        target = data
        for key in path[:-1]:
            target = target[key]
        del target[path[-1]]

    return mutate


def _electrical_unit_2(**harvester):
    return lambda data: electrical(data, 1, **harvester)


FL = 'unit 2 ("front left")'
BAD_CASES = {
    "missing body key": (_delete("body", "mass"), 'body: missing key "mass"'),
    "missing body": (_delete("body"), "missing table [body]"),
    "body not a table": (_set("body", 3), 'top level: key "body": must be a table'),
    "missing unit key": (
        _delete("unit", 1, "tire_stiffness"),
        f'{FL}: missing key "tire_stiffness"',
    ),
    "unknown top key": (_set("colour", "red"), 'top level: unknown key "colour"'),
    "unknown body key": (_set("body", "yaw_inertia", 1.0), 'body: unknown key "yaw_inertia"'),
    "unknown unit key": (_set("unit", 1, "sprng", 1.0), f'{FL}: unknown key "sprng"'),
    "unknown harvester key": (
        lambda d: (_electrical_unit_2()(d), _set("unit", 1, "harvester", "B", 1.0)(d)),
        f'{FL}, harvester: unknown key "B"',
    ),
    "string number": (_set("body", "mass", "1440"), 'body: key "mass": must be a number, got '),
    "bool number": (
        _set("unit", 1, "x", True),
        f'{FL}: key "x": must be a number, got boolean true',
    ),
    "array number": (
        _set("unit", 1, "tire_stiffness", [1.0]),
        f'{FL}: key "tire_stiffness": must be a number, got an array',
    ),
    "name not a string": (_set("unit", 1, "name", 2), 'unit 2: key "name": must be a non-empty'),
    "top name empty": (_set("name", " "), 'top level: key "name": must be a non-empty string'),
    "nan": (_set("unit", 1, "y", math.nan), f'{FL}: key "y": must be finite, got nan'),
    "inf": (_set("body", "roll_inertia", math.inf), 'key "roll_inertia": must be finite, got inf'),
    "huge int": (_set("body", "mass", 10**400), 'body: key "mass": must be finite'),
    "zero mass": (_set("body", "mass", 0.0), 'body: key "mass": must be > 0, got 0.0'),
    "negative roll inertia": (
        _set("body", "roll_inertia", -1),
        'body: key "roll_inertia": must be > 0, got -1',
    ),
    "zero pitch inertia": (_set("body", "pitch_inertia", 0), 'key "pitch_inertia": must be > 0'),
    "negative spring": (
        _set("unit", 1, "spring_stiffness", -1.0),
        f'{FL}: key "spring_stiffness": must be > 0, got -1.0',
    ),
    "zero unsprung mass": (
        _set("unit", 1, "unsprung_mass", 0.0),
        f'{FL}: key "unsprung_mass": must be > 0',
    ),
    "zero tire stiffness": (
        _set("unit", 1, "tire_stiffness", 0.0),
        f'{FL}: key "tire_stiffness": must be > 0',
    ),
    "negative harvester damping": (
        _set("unit", 1, "harvester_damping", -5.0),
        f'{FL}: key "harvester_damping": must be >= 0, got -5.0',
    ),
    "negative tire damping": (
        _set("unit", 1, "tire_damping", -1e-3),
        f'{FL}: key "tire_damping": must be >= 0',
    ),
    "zero flux length": (
        _electrical_unit_2(flux_length=0.0),
        f'{FL}, harvester: key "flux_length": must be > 0',
    ),
    "negative coil resistance": (
        _electrical_unit_2(coil_resistance=-0.5),
        f'{FL}, harvester: key "coil_resistance": must be >= 0, got -0.5',
    ),
    "zero load resistance": (
        _electrical_unit_2(load_resistance=0.0),
        f'{FL}, harvester: key "load_resistance": must be > 0',
    ),
    "missing load resistance": (
        lambda d: (_electrical_unit_2()(d), _delete("unit", 1, "harvester", "load_resistance")(d)),
        f'{FL}, harvester: missing key "load_resistance"',
    ),
    "harvester not a table": (
        lambda d: (_delete("unit", 1, "harvester_damping")(d), _set("unit", 1, "harvester", 1)(d)),
        f'{FL}: key "harvester": must be a table ([unit.harvester])',
    ),
    "both forms": (
        lambda d: (_electrical_unit_2()(d), _set("unit", 1, "harvester_damping", 2450.0)(d)),
        f'{FL}: give exactly one of "harvester_damping"',
    ),
    "neither form": (_delete("unit", 1, "harvester_damping"), "or a [unit.harvester] table"),
    "two units": (lambda d: d["unit"].__delitem__(slice(2, None)), "need at least 3 units"),
    "no units": (_delete("unit"), "no units: give at least 3 [[unit]] tables"),
    "unit as single table": (
        _set("unit", {"x": 1.0}),
        'top level: key "unit": must be an array of tables ([[unit]]',
    ),
    "unit not a table": (_set("unit", 3, 4.0), "unit 4: must be a table ([[unit]]), got 4.0"),
}


@pytest.mark.parametrize("case", list(BAD_CASES))
def test_bad_input_is_reported(case):
    mutate, expected = BAD_CASES[case]
    data = paper_dict()
    mutate(data)
    problems = problems_of(data)
    assert any(expected in p for p in problems), problems
    assert len(problems) == 1, problems  # one fault, one message: no knock-on reports


def test_both_forms_message_says_which():
    data = paper_dict()
    electrical(data, 1)
    data["unit"][1]["harvester_damping"] = 2450.0
    (problem,) = problems_of(data)
    assert problem.endswith("got both")
    del data["unit"][1]["harvester_damping"], data["unit"][1]["harvester"]
    (problem,) = problems_of(data)
    assert problem.startswith(FL) and problem.endswith("got neither")


def test_inductance_is_all_or_nothing():
    data = paper_dict()
    electrical(data, 0, inductance=0.01)  # unit 1 has L
    electrical(data, 2)  # unit 3 electrical without L; units 2, 4 damper form
    problems = problems_of(data)
    labels = ('unit 2 ("front left")', 'unit 3 ("rear right")', 'unit 4 ("rear left")')
    for unit, p in zip(labels, problems, strict=True):
        assert p.startswith(unit)
        assert 'unit 1 ("front right") gives one' in p and "all-or-nothing" in p
        assert '[unit.harvester] with an "inductance"' in p


def test_zero_inductance_is_rejected():
    data = paper_dict()
    for i in range(4):
        electrical(data, i, inductance=0.01)
    data["unit"][3]["harvester"]["inductance"] = 0.0
    (problem,) = problems_of(data)
    assert problem.startswith('unit 4 ("rear left"), harvester: key "inductance": must be > 0')


def _positions(data: dict, xy: list[tuple[float, float]]) -> dict:
    for unit, (x, y) in zip(data["unit"], xy, strict=True):
        unit["x"], unit["y"] = x, y
    return data


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
@pytest.mark.parametrize(
    "xy",
    [
        [(1.0, 0.0), (0.5, 0.0), (-1.0, 0.0), (-1.5, 0.0)],  # on the x axis: free roll
        [(1.0, 0.75), (1.0, -0.75), (1.0, 0.2), (1.0, -0.1)],  # one axle: free pitch
        [(1.0, 1.0), (0.0, 0.0), (-2.0, -2.0), (3.0, 3.0 + 1e-8)],  # diagonal, within 1e-6
    ],
)
def test_collinear_units_are_rejected_at_any_scale(xy, scale):
    data = _positions(paper_dict(), [(x * scale, y * scale) for x, y in xy])
    (problem,) = problems_of(data)
    assert "all 4 unit positions lie on one straight line" in problem
    assert "free to roll or pitch" in problem


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_nearly_but_not_collinear_units_are_accepted(scale):
    xy = [(1.0, 1.0), (0.0, 0.0), (-2.0, -2.0), (3.0, 3.0 + 1e-3)]
    data = _positions(paper_dict(), [(x * scale, y * scale) for x, y in xy])
    assert parse_vehicle(data, "ok.toml").units[3].y == pytest.approx(3.001 * scale)


def test_units_at_the_same_point_are_named():
    data = paper_dict()
    data["unit"][2]["x"], data["unit"][2]["y"] = 1.016, -0.75  # rear right onto front right
    (problem,) = problems_of(data)
    assert problem.startswith('unit 1 ("front right") and unit 3 ("rear right")')
    assert "same point" in problem


# --- files ------------------------------------------------------------------------------------


def test_several_problems_in_a_file_are_all_reported(tmp_path):
    text = vehicle_to_toml(paper_vehicle())
    text = text.replace("mass = 1440.0", "mass = -1.0")
    text = text.replace("tire_damping = 10.0", "tire_damping = 10.0\nbogus = 1", 1)
    head, tail = text.rsplit("spring_stiffness = 30000.0", 1)  # the last unit's
    text = head + 'spring_stiffness = "x"' + tail
    text = text.replace("harvester_damping = 2000.0", "harvester_damping = nan", 1)
    path = write(tmp_path, text)
    with pytest.raises(VehicleFileError) as info:
        load_vehicle(path)
    message = str(info.value)
    assert message.startswith(f"{path}: 4 problem(s):\n")
    for expected in (
        'body: key "mass": must be > 0, got -1.0',
        'unit 1 ("front right"): unknown key "bogus"',
        'unit 3 ("rear right"): key "harvester_damping": must be finite, got nan',
        'unit 4 ("rear left"): key "spring_stiffness": must be a number, got string "x"',
    ):
        assert expected in message, message


def test_toml_syntax_error_names_file_and_line(tmp_path):
    path = write(tmp_path, 'name = "x"\n[body]\nmass = = 3\n')
    with pytest.raises(VehicleFileError) as info:
        load_vehicle(path)
    assert info.value.path == str(path)
    (problem,) = info.value.problems
    assert problem.startswith("TOML syntax error:") and "line 3" in problem


def test_missing_file_and_unreadable_text(tmp_path):
    with pytest.raises(VehicleFileError, match=r"(?s)nope.toml: 1 problem.*file not found"):
        load_vehicle(tmp_path / "nope.toml")
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(VehicleFileError, match="not UTF-8"):
        load_vehicle(path)


def test_vehicle_file_error_pickles():
    err = VehicleFileError("f.toml", ["a", "b"])
    back = pickle.loads(pickle.dumps(err))
    assert (back.path, back.problems, str(back)) == ("f.toml", ["a", "b"], str(err))
    assert isinstance(back, ValueError)


def test_nothing_is_evaluated():
    data = paper_dict()
    data["body"]["mass"] = "__import__('os').getcwd()"
    (problem,) = problems_of(data)
    assert "must be a number, got string" in problem


def test_unit_keys_written_after_harvester_header_are_explained(tmp_path):
    text = (EXAMPLES / "paper_sedan.toml").read_text()
    # The last unit's tire keys end up inside its harvester table, as TOML scopes them.
    text = text.replace(
        "harvester_damping = 2000.0     # C, N s/m\nunsprung_mass = 80.0           # m, kg\n"
        "tire_stiffness = 200000.0      # k, N/m\ntire_damping = 10.0            # c, N s/m\n\n"
        "[[unit]]",
        "unsprung_mass = 80.0\n[unit.harvester]\nflux_length = 140.0\ncoil_resistance = 4.0\n"
        "load_resistance = 4.0\ntire_stiffness = 2e5\ntire_damping = 10.0\n\n[[unit]]",
    )
    with pytest.raises(VehicleFileError) as info:
        load_vehicle(write(tmp_path, text))
    problems = info.value.problems
    hint = 'unit 3 ("rear right"): unit keys tire_damping, tire_stiffness are inside'
    assert any(p.startswith(hint) for p in problems), problems
    assert 'unit 3 ("rear right"): missing key "tire_stiffness"' in problems


def test_stops_beyond_any_vehicle_are_a_file_problem(tmp_path, capsys):
    """Stops of 1e-6 m at 8e13 N/m (k_s / m = 1e12 s^-2) took 395 s on one bump with exit 0
    and no sign of progress: stops are bounded at k_s / m <= 1e9 s^-2 (a run there: 13 s)."""
    units = tuple(
        replace(u, jounce_travel=1e-6, rebound_travel=1e-6, stop_stiffness=8e10)
        for u in paper_vehicle().units
    )
    text = vehicle_to_toml(replace(paper_vehicle(), units=units))
    assert parse_vehicle(tomllib.loads(text), SRC).units[0].stop_stiffness == 8e10  # m = 80 kg
    path = write(tmp_path, text.replace("stop_stiffness = 80000000000.0", "stop_stiffness = 8e13"))
    argv = ["simulate", "--vehicle", str(path), "--model", "nonlinear", "--road", "ramp"]
    assert main([*argv, "--speed", "10"]) == 2
    err = capsys.readouterr().err
    assert "stop_stiffness" in err and "k_s / m" in err


@pytest.mark.parametrize("stiffness", [1e15, 1e300])
def test_an_anti_roll_bar_beyond_any_vehicle_is_a_file_problem(stiffness):
    """1e15 N/m ran for more than 10 minutes, 1e300 N/m was reported as spring tension: the
    bar is bounded against the lighter unit's mass, as the tire is (k_bar / m <= 1e11 s^-2)."""
    from regen_suspension.vehicle import AntiRollBar

    bars = (AntiRollBar(units=(1, 2), stiffness=13e3), AntiRollBar(units=(3, 4), stiffness=13e3))
    text = vehicle_to_toml(replace(paper_vehicle(), anti_roll_bars=bars))
    assert len(parse_vehicle(tomllib.loads(text), SRC).anti_roll_bars) == 2
    at_bound = text.replace("stiffness = 13000.0", "stiffness = 8e12", 1)  # m = 80 kg: 1e11
    assert parse_vehicle(tomllib.loads(at_bound), SRC).anti_roll_bars[0].stiffness == 8e12
    bad = text.replace("stiffness = 13000.0", f"stiffness = {stiffness!r}", 1)
    with pytest.raises(VehicleFileError, match=r"anti_roll_bar 1: key \"stiffness\".*k_bar / m"):
        parse_vehicle(tomllib.loads(bad), SRC)
