"""FMU export checked by an independent FMI client (FMPy) against simulate(method="exact").

The FMUs are compiled once per session (a few seconds each): the paper sedan through the CLI,
and the sedan with RL-circuit harvesters through the library.
"""

import os
import signal
import subprocess
import sys
import time
import zipfile
from dataclasses import replace
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from regen_suspension.cli import main
from regen_suspension.export import fmu as fmu_module
from regen_suspension.export.fmu import FmuExportError, export_fmu
from regen_suspension.linear.energy import energy_terms
from regen_suspension.linear.simulation import simulate
from regen_suspension.model import VehicleModel, load_topology
from regen_suspension.time_domain.runs import build_road, time_grid
from regen_suspension.vehicle import Harvester, load_vehicle, paper_vehicle, vehicle_to_toml

DURATION = 1.5  # s, the paper's time histories
TIGHT_RTOL = 1e-10  # CVode relative tolerance for the smooth (step) runs
STATES = ("heave", "roll", "pitch", "z_1", "z_2", "z_3", "z_4")


def rl_vehicle(vehicle, inductance=0.01, bl=140.0, coil=4.0):
    """The vehicle with RL harvesters of the same damping, C = (B l)^2 / (R + r)."""
    units = tuple(
        replace(u, harvester=Harvester(bl, coil, bl**2 / u.harvester_damping - coil, inductance))
        for u in vehicle.units
    )
    return replace(vehicle, units=units)


pytestmark = pytest.mark.slow  # FMU builds (gcc) and FMI simulations


@pytest.fixture(scope="session")
def sedan_fmu(tmp_path_factory, gcc):
    path = tmp_path_factory.mktemp("fmu") / "sedan.fmu"
    assert main(["export-fmu", "--out", str(path)]) == 0
    return path


@pytest.fixture(scope="session")
def rl_fmu(tmp_path_factory, gcc):
    return export_fmu(rl_vehicle(paper_vehicle()), tmp_path_factory.mktemp("fmu") / "rl.fmu")


def reference_outputs(model, response):
    """The FMU's outputs, computed from an exact-discretisation response by the project."""
    r = response
    k = np.array([u.tire_stiffness for u in model.vehicle.units])
    out = {name: r.q[:, i] for i, name in enumerate(STATES)}
    out |= {"heave_acc": r.a[:, 0], "roll_acc": r.a[:, 1], "pitch_acc": r.a[:, 2]}
    travel = r.q @ model.deflection_matrix.T
    power = energy_terms(model, r.state, r.h, r.h_dot, r.current)["harvested_power"]
    for i in range(model.n_units):
        out[f"travel_{i + 1}"] = travel[:, i]
        out[f"tire_load_{i + 1}"] = k[i] * (r.h[:, i] - r.q[:, 3 + i])
        out[f"harvested_power_{i + 1}"] = power[:, i]
        if r.current is not None:
            out[f"current_{i + 1}"] = r.current[:, i]
    return out


def input_table(t, h, h_dot):
    names = [f"h_{i}" for i in range(1, h.shape[1] + 1)]
    names += [f"h_dot_{i}" for i in range(1, h.shape[1] + 1)]
    table = np.zeros(len(t), dtype=[("time", float)] + [(n, float) for n in names])
    table["time"] = t
    for name, column in zip(names, np.hstack([h, h_dot]).T, strict=True):
        table[name] = column
    return table


def step_run(fmu, vehicle, heights, dt=1e-3, start_values=None):
    """(FMPy result, reference outputs) for the road stepping to ``heights`` at t = 0."""
    model = VehicleModel(vehicle)
    t = time_grid(DURATION, dt)
    h = np.tile(heights, (t.size, 1))
    ref = simulate(model, h, np.zeros_like(h), dt=dt, method="exact")
    expected = reference_outputs(model, ref)
    result = fmpy.simulate_fmu(
        str(fmu),
        stop_time=DURATION,
        output_interval=dt,
        relative_tolerance=TIGHT_RTOL,
        input=input_table(t[:1], h[:1], np.zeros_like(h[:1])),
        start_values=start_values or {},
        output=list(expected),
    )
    np.testing.assert_allclose(result["time"], ref.t, rtol=0, atol=1e-12)
    return result, expected


def max_relative_error(result, expected):
    """Largest over outputs of max_t |FMU - reference| / max_t |reference|."""
    return max(
        np.max(np.abs(result[name] - y)) / np.max(np.abs(y))
        for name, y in expected.items()
        if np.max(np.abs(y)) > 0
    )


STEP = np.array([0.05, 0.0, 0.02, 0.0])  # m: a kerb under units 1 and 3, from rest


def test_model_description_is_valid_and_documented(sedan_fmu):
    assert validate_fmu(str(sedan_fmu)) == []
    md = fmpy.read_model_description(str(sedan_fmu))
    assert md.fmiVersion == "3.0" and md.modelExchange is not None
    variables = {v.name: v for v in md.modelVariables}
    for i in range(1, 5):
        assert (variables[f"h_{i}"].causality, variables[f"h_{i}"].unit) == ("input", "m")
        assert (variables[f"h_dot_{i}"].causality, variables[f"h_dot_{i}"].unit) == (
            "input",
            "m/s",
        )
    units = {"heave": "m", "roll": "rad", "pitch": "rad", "heave_acc": "m/s2"}
    for i in range(1, 5):
        units |= {f"z_{i}": "m", f"travel_{i}": "m", f"tire_load_{i}": "N"}
        units |= {f"harvested_power_{i}": "W", f"z_{i}_rate": "m/s"}
    for name, unit in units.items():
        assert variables[name].causality == "output", name
        assert variables[name].unit == unit, name
        assert variables[name].description, name
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == list(STATES) + [f"{s}_rate" for s in STATES]
    # Every generated parameter is tunable, starting at the vehicle's value (looked up by name).
    model = VehicleModel(paper_vehicle())
    names = load_topology(4).PARAMETERS
    for name, value in zip(names, model.p, strict=True):
        v = variables[name]
        assert (v.causality, v.variability) == ("parameter", "tunable"), name
        assert float(v.start) == value, name
        assert v.unit and v.description, name
    assert variables["M"].unit == "kg" and variables["C_1"].unit == "N.s/m"
    with zipfile.ZipFile(sedan_fmu) as zf:
        files = set(zf.namelist())
    assert "binaries/x86_64-linux/regen_suspension_n4.so" in files
    assert "sources/regen_suspension_n4.c" in files
    assert "sources/buildDescription.xml" in files


def test_step_road_matches_exact_reference(sedan_fmu):
    result, expected = step_run(sedan_fmu, paper_vehicle(), STEP)
    assert max_relative_error(result, expected) <= 1e-6


def test_paper_bump_as_input_table_matches_to_the_input_sampling_error(sedan_fmu):
    """The paper's 0.2 m bump on units 1 and 3 at 30 m/s, given as a table of h and h_dot.

    FMPy sets inputs only at output points and holds them over each output interval Delta,
    so the FMU sees the road late by up to Delta. The bound used: each output differs from
    the exact response by at most what it changes over one interval, Delta max|y'|. That this
    is input sampling and nothing else shows as first-order convergence: halving Delta
    halves the error. (The jumps in the held inputs stop CVode at tight tolerances, so this
    run uses rtol 1e-6, far below the sampling error.)
    """
    vehicle = paper_vehicle()
    model = VehicleModel(vehicle)
    road = build_road(vehicle, "ramp", 30.0, DURATION, units=[1, 3])
    fine = 1e-4  # s, the reference's step
    t = time_grid(DURATION, fine)
    ref = simulate(model, road.heights(t).T, road.rates(t).T, dt=fine, method="exact")
    expected = reference_outputs(model, ref)
    errors = {}
    for delta in (2e-3, 1e-3):
        t_in = time_grid(DURATION, delta)
        result = fmpy.simulate_fmu(
            str(sedan_fmu),
            stop_time=DURATION,
            output_interval=delta,
            relative_tolerance=1e-6,
            input=input_table(t_in, road.heights(t_in).T, road.rates(t_in).T),
            output=list(expected),
        )
        every = round(delta / fine)
        for name, y in expected.items():
            error = np.max(np.abs(result[name] - y[::every]))
            bound = delta * np.max(np.abs(np.gradient(y, fine)))
            assert error <= bound, (name, delta, error, bound)
            errors.setdefault(name, []).append(error)
    for name, (coarse, finer) in errors.items():
        assert 1.6 <= coarse / finer <= 2.4, (name, coarse / finer)


def test_tuned_parameters_act_like_the_same_change_in_the_vehicle_file(sedan_fmu, tmp_path):
    base = paper_vehicle()
    changes = {"M": 1.25 * base.body.mass, "C_1": 2.0 * base.units[0].harvester_damping}
    changes |= {"k_3": 0.7 * base.units[2].tire_stiffness, "x_2": base.units[1].x + 0.2}
    units = list(base.units)
    units[0] = replace(units[0], harvester_damping=changes["C_1"])
    units[1] = replace(units[1], x=changes["x_2"])
    units[2] = replace(units[2], tire_stiffness=changes["k_3"])
    changed = replace(base, body=replace(base.body, mass=changes["M"]), units=tuple(units))
    path = tmp_path / "changed.toml"
    path.write_text(vehicle_to_toml(changed))
    tuned, expected = step_run(sedan_fmu, load_vehicle(path), STEP, start_values=changes)
    assert max_relative_error(tuned, expected) <= 1e-6
    untuned, _ = step_run(sedan_fmu, base, STEP)
    assert max_relative_error(untuned, expected) > 1e-2  # the change is far above the tolerance


def test_rl_circuit_vehicle_has_coil_currents_and_matches(rl_fmu):
    assert validate_fmu(str(rl_fmu)) == []
    md = fmpy.read_model_description(str(rl_fmu))
    variables = {v.name: v for v in md.modelVariables}
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states[-4:] == [f"current_{i}" for i in range(1, 5)]
    assert variables["current_1"].unit == "A"
    vehicle = rl_vehicle(paper_vehicle())
    for i, u in enumerate(vehicle.units, start=1):
        assert float(variables[f"L_{i}"].start) == u.harvester.inductance
        assert float(variables[f"R_{i}"].start) == u.harvester.load_resistance
        assert float(variables[f"C_{i}"].start) == 0.0  # the coil is the harvester
    result, expected = step_run(rl_fmu, vehicle, STEP)
    assert any(name.startswith("current_") for name in expected)
    assert max_relative_error(result, expected) <= 1e-6


def test_cli_errors_write_nothing(tmp_path, monkeypatch, capsys):
    out = tmp_path / "x.fmu"
    assert main(["export-fmu", "--out", str(tmp_path / "x.zip")]) == 2
    assert ".fmu" in capsys.readouterr().err
    monkeypatch.setenv("PATH", str(tmp_path))  # no gcc on it
    assert main(["export-fmu", "--out", str(out)]) == 2
    assert "gcc" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_failed_build_leaves_no_file(tmp_path, monkeypatch, gcc):
    # Without the FMI headers the compile fails: no FMU and no partial file may remain.
    monkeypatch.setattr(fmu_module, "FMI_HEADERS", tmp_path / "no-headers")
    with pytest.raises(FmuExportError, match="building the FMU failed"):
        export_fmu(paper_vehicle(), tmp_path / "x.fmu")
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_while_gcc_compiles_exits_130(tmp_path, gcc):
    # CasADi compiles through system(), which ignores SIGINT in our process: Ctrl-C killed
    # gcc alone and the command reported "Compilation failed" with exit 2.
    out = tmp_path / "x.fmu"
    cli = "import sys; from regen_suspension.cli import main; sys.exit(main())"
    command = [sys.executable, "-c", cli, "export-fmu", "--out", str(out)]
    child = subprocess.Popen(command, start_new_session=True, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not _compiling(child.pid):
        assert child.poll() is None and time.monotonic() < deadline, "gcc never started"
        time.sleep(0.02)
    os.killpg(child.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
    _, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    assert "interrupted" in err and "Compilation failed" not in err
    assert not out.exists() and not list(tmp_path.glob(".x.*"))


def _compiling(pid: int) -> bool:
    """Whether a compiler process (cc1) runs in the process group of ``pid``."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)
            name = fields[0].split("(", 1)[1]
            group = int(fields[1].split()[2])
        except (OSError, IndexError, ValueError):
            continue
        if group == pid and name.startswith("cc1"):
            return True
    return False


@pytest.fixture(scope="session")
def nonlinear_fmu(tmp_path_factory, gcc):
    return export_fmu(paper_vehicle(), tmp_path_factory.mktemp("fmu") / "nl.fmu", kind="nonlinear")


def test_nonlinear_fmu_matches_the_nonlinear_run(nonlinear_fmu):
    """A 10 cm drop of the road under unit 1 and a 2 cm kerb under unit 3 from rest: wheel 1
    leaves the road. FMPy's CVode on the FMU against the project's CVODES run."""
    from regen_suspension.full_vehicle.nonlinear import simulate_nonlinear

    assert validate_fmu(str(nonlinear_fmu)) == []
    step = np.array([-0.10, 0.0, 0.02, 0.0])
    dt = 1e-3
    t = time_grid(DURATION, dt)
    h = np.tile(step, (t.size, 1))
    ours = simulate_nonlinear(VehicleModel(paper_vehicle()), t, h, np.zeros_like(h), rtol=1e-10)
    outputs = ["heave", "pitch", "z_1", "z_3", "tire_load_1", "tire_load_3"]
    result = fmpy.simulate_fmu(
        str(nonlinear_fmu),
        stop_time=DURATION,
        output_interval=dt,
        relative_tolerance=TIGHT_RTOL,
        input=input_table(t[:1], h[:1], np.zeros_like(h[:1])),
        output=outputs,
    )
    expected = {"heave": ours.q[:, 0], "pitch": ours.q[:, 2], "z_1": ours.q[:, 3]}
    expected["z_3"] = ours.q[:, 5]
    for i in (0, 2):
        expected[f"tire_load_{i + 1}"] = ours.tire_load[:, i] - ours.static.tire_load[i]
    assert max_relative_error(result, expected) <= 1e-6
    assert ours.tire_load[:, 0].min() == 0.0  # the wheel was in the air


def test_nonlinear_fmu_of_a_vehicle_in_tension_at_rest_is_refused(tmp_path, capsys):
    """Units all ahead of the mass centre: the rear springs would pull at rest, so the FMU
    could not start at rest; `static` refuses this vehicle, and so does the export."""
    units = tuple(replace(u, x=u.x + 3.0) for u in paper_vehicle().units)
    path = tmp_path / "tipping.toml"
    path.write_text(vehicle_to_toml(replace(paper_vehicle(), units=units)))
    out = tmp_path / "x.fmu"
    argv = ["export-fmu", "--vehicle", str(path), "--model", "nonlinear", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "tension" in err and "Traceback" not in err
    assert main(["static", "--vehicle", str(path)]) == 2
    assert "tension" in capsys.readouterr().err
    assert not out.exists()
