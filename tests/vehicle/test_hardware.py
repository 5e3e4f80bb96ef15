"""Real suspension hardware: motion ratios, rotary harvesters (inerters), anti-roll bars, and
the one parameter layout every consumer reads from the generated module."""

from __future__ import annotations

import importlib
import json
import math
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from regen_suspension.derivation import codegen, symbols

from regen_suspension import model as model_module
from regen_suspension.cli import main
from regen_suspension.full_vehicle.static import static_state
from regen_suspension.linear.energy import time_ledger
from regen_suspension.linear.harmonic import sinusoid
from regen_suspension.linear.modes import natural_modes
from regen_suspension.model import VehicleModel, parameter_layout
from regen_suspension.roads.profiles import Sinusoid, pattern_road_input
from regen_suspension.time_domain.runs import build_road, run_road
from regen_suspension.vehicle import (
    AntiRollBar,
    Harvester,
    VehicleFileError,
    load_vehicle,
    paper_vehicle,
    parse_vehicle,
    vehicle_to_toml,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ROTARY = EXAMPLES / "rotary_sedan.toml"
PAPER = paper_vehicle()


def linear_twin(vehicle):
    """The same car with linear harvesters of equal damping (no rotor inertia)."""
    units = tuple(
        replace(
            u,
            harvester=Harvester(
                u.harvester.force_constant, u.harvester.coil_resistance, u.harvester.load_resistance
            ),
        )
        for u in vehicle.units
    )
    return replace(vehicle, units=units)


# --- vehicle files ----------------------------------------------------------------------------


def test_rotary_example_loads_and_round_trips(tmp_path):
    v = load_vehicle(ROTARY)
    h = v.units[0].harvester
    assert h.rotary and h.inertance == pytest.approx(5e-5 * (2 * math.pi / 0.01) ** 2)
    assert v.units[0].harvester_damping == pytest.approx(h.force_constant**2 / 2.0)
    assert v.anti_roll_bars == (AntiRollBar((1, 2), 20000.0), AntiRollBar((3, 4), 10000.0))
    path = tmp_path / "again.toml"
    path.write_text(vehicle_to_toml(v))
    assert replace(load_vehicle(path), source="") == replace(v, source="")


def rotary_dict() -> dict:
    return tomllib.loads(ROTARY.read_text())


def problems(data) -> list[str]:
    with pytest.raises(VehicleFileError) as info:
        parse_vehicle(data, "bad.toml")
    return info.value.problems


def test_hardware_keys_are_validated():
    data = rotary_dict()
    data["unit"][0]["harvester"]["flux_length"] = 140.0  # both forms
    del data["unit"][1]["harvester"]["rotor_inertia"]  # rotary form incomplete
    del data["unit"][2]["stop_stiffness"]  # stops: all three or none
    data["unit"][3]["motion_ratio"] = -0.5
    data["anti_roll_bar"][0]["units"] = [1, 1]
    data["anti_roll_bar"][1]["units"] = [3, 9]
    found = problems(data)
    assert len(found) == 6, found
    assert any("unit 1" in p and "exactly one form" in p and '"flux_length"' in p for p in found)
    assert any("unit 2" in p and "rotary" in p and "all three" in p for p in found)
    assert any("unit 3" in p and "stop_stiffness" in p for p in found)
    assert any("unit 4" in p and "motion_ratio" in p and "> 0" in p for p in found)
    assert any("anti_roll_bar 1" in p and "two different units" in p for p in found)
    assert any("anti_roll_bar 2" in p for p in found)


# --- closed forms ------------------------------------------------------------------------------


def pinned(vehicle, inertia=1e6):
    """Body nearly pinned (large inertia): each wheel is a quarter car on a fixed body."""
    body = replace(vehicle.body, mass=inertia, roll_inertia=inertia, pitch_inertia=inertia)
    return replace(vehicle, body=body, anti_roll_bars=())


def test_inerter_lowers_wheel_hop_as_a_quarter_car():
    """Fixed body: omega^2 = (MR^2 K + k) / (m + MR^2 b) for each wheel. The wheel block of
    the matrices is exactly that; with a body 10^4 times the wheels the modes approach it
    to O(m / M)."""
    v = pinned(load_vehicle(ROTARY))
    m = VehicleModel(v).matrices
    mass = [u.unsprung_mass + u.motion_ratio**2 * u.inertance for u in v.units]
    stiffness = [u.motion_ratio**2 * u.spring_stiffness + u.tire_stiffness for u in v.units]
    np.testing.assert_allclose(np.diag(m.M)[3:], mass, rtol=1e-14)
    np.testing.assert_allclose(np.diag(m.K)[3:], stiffness, rtol=1e-14)
    modes = natural_modes(VehicleModel(v))
    expected = sorted(k / mm for k, mm in zip(stiffness, mass, strict=True))
    np.testing.assert_allclose(np.sort(modes.omega)[3:] ** 2, expected, rtol=1e-3)


def test_anti_roll_bar_adds_its_roll_stiffness():
    """A bar across an axle adds k (y_i - y_j)^2 to the roll stiffness (wheels held)."""
    bar = AntiRollBar((1, 2), 15000.0)
    K0 = VehicleModel(PAPER).matrices.K
    K1 = VehicleModel(replace(PAPER, anti_roll_bars=(bar,))).matrices.K
    dy = PAPER.units[0].y - PAPER.units[1].y
    difference = K1 - K0
    assert difference[1, 1] == pytest.approx(15000.0 * dy**2, rel=1e-14)
    assert difference[0, 0] == 0.0 and difference[2, 2] == pytest.approx(0.0, abs=1e-9)
    # Pure heave moves both ends alike: the bar does not resist it.
    heave = np.zeros(7)
    heave[[0, 3, 4, 5, 6]] = 1.0
    assert heave @ difference @ heave == pytest.approx(0.0, abs=1e-8)


def test_motion_ratio_scales_strut_elements_by_its_square():
    units = tuple(
        replace(
            u,
            motion_ratio=0.5,
            spring_stiffness=4 * u.spring_stiffness,
            harvester_damping=4 * u.harvester_damping,
        )
        for u in PAPER.units
    )
    a, b = VehicleModel(PAPER).matrices, VehicleModel(replace(PAPER, units=units)).matrices
    for name in ("M", "C", "K", "K_road", "C_road"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-14, atol=1e-9)


def test_neutral_hardware_reproduces_the_paper_bit_for_bit():
    """MR = 1, J = 0 rotary harvesters of the same damping, no bars: the paper's numbers."""
    units = []
    for u in PAPER.units:
        h = Harvester(
            None,
            0.0,
            1.0,
            torque_constant=math.sqrt(u.harvester_damping) / 100.0,
            transmission_ratio=100.0,
            rotor_inertia=0.0,
        )
        units.append(replace(u, harvester=h, harvester_damping=h.damping, motion_ratio=1.0))
    neutral = replace(PAPER, units=tuple(units))
    a, b = VehicleModel(PAPER), VehicleModel(neutral)
    for name in ("M", "C", "K", "K_road", "C_road"):
        np.testing.assert_allclose(
            getattr(b.matrices, name), getattr(a.matrices, name), rtol=1e-14, atol=0
        )
    np.testing.assert_allclose(b.state_space[0], a.state_space[0], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(natural_modes(b).omega, natural_modes(a).omega, rtol=1e-14)


# --- ledgers over random hardware mixes ---------------------------------------------------------


@st.composite
def hardware(draw):
    units = []
    for u in PAPER.units:
        mr = draw(st.floats(0.5, 1.2))
        inertia = draw(st.sampled_from([0.0, 2e-5, 8e-5]))
        ratio = draw(st.floats(300.0, 900.0))
        R = draw(st.floats(0.5, 5.0))
        h = Harvester(
            None,
            0.5,
            R,
            torque_constant=draw(st.floats(0.05, 0.3)),
            transmission_ratio=ratio,
            rotor_inertia=inertia,
        )
        units.append(replace(u, harvester=h, harvester_damping=h.damping, motion_ratio=mr))
    bars = draw(st.sampled_from([(), (AntiRollBar((1, 2), 2e4),), (AntiRollBar((1, 4), 5e3),)]))
    return replace(PAPER, units=tuple(units), anti_roll_bars=bars)


PROFILE = settings(
    max_examples=10,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


@given(hardware())
@PROFILE
def test_ledgers_close_for_random_hardware(vehicle):
    model = VehicleModel(vehicle)
    xy = ([u.x for u in vehicle.units], [u.y for u in vehicle.units])
    smooth = pattern_road_input(*xy, 20.0, Sinusoid(0.02, 1.0), "right")
    run = run_road(model, smooth, 1.0, dt=0.0005, method="exact")
    led = time_ledger(model, run.response)
    assert led.relative_residual < 2e-5 and led.relative_residual_physical < 2e-5
    road = build_road(vehicle, "ramp", 20.0, 1.0, height=0.02, units=[1, 3])
    response = sinusoid(model, 12.0, 1.0, [1, 3], 0.01)
    powers = response.ledger
    assert abs(powers.residual_w[0]) <= 1e-9 * np.abs(powers.input_power_w).sum()
    full = run_road(model, road, 1.0, dt=0.0005, kind="nonlinear")
    assert abs(full.ledger.residual_j) <= 1e-6 * full.ledger.scale_j
    assert static_state(model).tire_load.sum() == pytest.approx(17265.6, rel=1e-12)


# --- every command on the rotary car ------------------------------------------------------------


@pytest.mark.parametrize(
    "command",
    [
        ["matrices", "--json"],
        ["modes", "--json"],
        ["static", "--json"],
        ["harmonic", "--speed", "20", "--json"],
        ["simulate", "--road", "ramp", "--speed", "20", "--height", "0.05", "--json"],
        ["simulate", "--road", "ramp", "--speed", "20", "--model", "nonlinear", "--json"],
        [
            "random-road",
            "--road-class",
            "C",
            "--speed",
            "20",
            "--tracks",
            "coherent",
            "--wheelbase-delay",
            "--json",
        ],
        [
            "lqr",
            "--road-class",
            "C",
            "--speed",
            "20",
            "--tracks",
            "coherent",
            "--wheelbase-delay",
            "--json",
        ],
    ],
)
def test_commands_take_the_rotary_car(command, capsys):
    assert main([*command, "--vehicle", str(ROTARY)]) == 0
    json.loads(capsys.readouterr().out)


def test_export_c_takes_the_rotary_car(tmp_path, capsys):
    assert main(["export-c", "--vehicle", str(ROTARY), "--out", str(tmp_path / "c")]) == 0
    assert (tmp_path / "c" / "regen_suspension_n4.c").exists()


def test_random_road_power_sees_the_motion_ratio(capsys):
    """Harvested power = load share x MR^2 C E[s'^2]: halving MR with 4x the strut damping
    and stiffness is the same car, so the same power."""
    units = tuple(
        replace(
            u,
            motion_ratio=0.5,
            spring_stiffness=4 * u.spring_stiffness,
            harvester_damping=4 * u.harvester_damping,
        )
        for u in PAPER.units
    )
    from regen_suspension.random_road import RoadSpec, random_road_response

    spec = RoadSpec("C", 20.0, tracks="coherent", wheelbase_delay=True)
    a = random_road_response(VehicleModel(PAPER), spec)
    b = random_road_response(VehicleModel(replace(PAPER, units=units)), spec)
    assert b.harvested_power_total_w == pytest.approx(a.harvested_power_total_w, rel=1e-9)


# --- one parameter layout -------------------------------------------------------------------------


@pytest.mark.slow
def test_nothing_reads_stale_positions(tmp_path, monkeypatch, generated_topologies):
    """Derive a 5-unit model with the per-unit parameters in reversed order: every consumer
    (model, static state, batch, sweeps' designs, nonlinear run) gives the same numbers as the
    session's 5-unit model in the usual order."""
    from regen_suspension.model.batch import batch_matrices, parameter_matrix

    truck = load_vehicle(EXAMPLES / "truck_6.toml")
    five = replace(truck, units=truck.units[:5])

    def results(folder):
        monkeypatch.setenv(model_module.CACHE_ENV, str(folder))
        for cached in (
            model_module.load_topology,
            model_module.generated_function,
            model_module.parameter_layout,
        ):
            cached.cache_clear()
        import regen_suspension.model.batch as batch

        batch._generated.cache_clear()
        m = VehicleModel(five)
        out = {
            "K": m.matrices.K,
            "A": m.state_space[0],
            "static": static_state(m).q,
            "batch": batch_matrices(5, parameter_matrix([five]))["K"][0],
            "names": tuple(parameter_layout(5).names),
        }
        road = build_road(five, "ramp", 20.0, 0.3, height=0.05)
        out["nonlinear"] = run_road(m, road, 0.3, kind="nonlinear").response.q
        return out

    normal, permuted = generated_topologies, tmp_path / "permuted"
    monkeypatch.setattr(symbols, "UNIT_PARAMETERS", tuple(reversed(symbols.UNIT_PARAMETERS)))
    monkeypatch.setattr(codegen, "UNIT_PARAMETERS", symbols.UNIT_PARAMETERS)
    codegen.write_topology(5, permuted)
    monkeypatch.undo()
    try:
        a, b = results(normal), results(permuted)
    finally:
        for cached in (
            model_module.load_topology,
            model_module.generated_function,
            model_module.parameter_layout,
        ):
            cached.cache_clear()
    assert a["names"] != b["names"]  # the layouts really differ
    for key in ("K", "A", "static", "batch", "nonlinear"):
        np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-12, err_msg=key)
    importlib.invalidate_caches()


def test_sweeps_vary_the_hardware(tmp_path):
    """Motion ratio per axle, rotor inertia grouped, torque constant per unit: each design's
    arrays equal the parameter vector of the vehicle built field by field."""
    from regen_suspension.design.sweep.designs import design_batch
    from regen_suspension.design.sweep.sampling import design_columns
    from regen_suspension.design.sweep.spec import parse_spec
    from regen_suspension.model import parameter_vector

    data = {
        "base_vehicle": str(ROTARY),
        "sampling": {"method": "grid"},
        "parameter": [
            {"name": "mr_front", "target": "motion_ratio", "axle": "front", "values": [0.7, 0.9]},
            {"name": "J", "target": "rotor_inertia", "units": [1, 2, 3, 4], "scales": [0.5, 2]},
            {"name": "kt_3", "target": "torque_constant", "units": [3], "values": [0.2]},
        ],
        "road": {"road_class": "C", "speed": 20.0, "tracks": "coherent", "wheelbase_delay": True},
        "outputs": {"metrics": ["harvested_power_total_w"]},
    }
    spec = parse_spec(data, str(tmp_path / "sweep.toml"))
    cols = design_columns(spec, range(spec.n_designs))
    batch = design_batch(spec, cols)
    base = load_vehicle(ROTARY)
    assert spec.n_designs == 4
    for i in range(4):
        units = list(base.units)
        for j, u in enumerate(units):
            h = replace(u.harvester, rotor_inertia=u.harvester.rotor_inertia * cols["J"][i])
            if j == 2:
                h = replace(h, torque_constant=0.2)
            mr = cols["mr_front"][i] if j < 2 else u.motion_ratio
            units[j] = replace(u, harvester=h, harvester_damping=h.damping, motion_ratio=mr)
        expected = replace(base, units=tuple(units))
        np.testing.assert_allclose(batch.p[i], parameter_vector(expected), rtol=1e-15)
        rebuilt = batch.vehicle(i)
        np.testing.assert_allclose(parameter_vector(rebuilt), batch.p[i], rtol=1e-15)
