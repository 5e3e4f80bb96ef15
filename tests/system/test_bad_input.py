"""Bad input never gives a traceback: one error type for user input (exit 2), everything else
an internal error (exit 70, traceback with --debug); the inputs found to crash the CLI; output
files never replaced without --force; vehicle names; one wording per check; fuzzing of vehicle
files and options.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from regen_suspension import errors
from regen_suspension.cli import EXIT_INTERNAL, main
from regen_suspension.design.load_resistance import with_harvesters
from regen_suspension.design.sweep.execute import MissingDependency
from regen_suspension.design.sweep.spec import SweepSpecError
from regen_suspension.design.sweep.store import ResultStoreError
from regen_suspension.linear.harmonic import sinusoid
from regen_suspension.model import TopologyNotGenerated, VehicleModel
from regen_suspension.model.state_space import pattern_response
from regen_suspension.random_road import RoadSpec
from regen_suspension.tomldata import DataFileError, toml_string
from regen_suspension.vehicle import VehicleFileError, paper_vehicle, vehicle_to_toml

SEDAN = vehicle_to_toml(paper_vehicle())
CLI = "import sys; from regen_suspension.cli import main; sys.exit(main(sys.argv[1:]))"


def run(argv, capsys) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def vehicle_file(tmp_path, text: str, name: str = "v.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def scaled(key: str, factor: float, text: str = SEDAN) -> str:
    """The vehicle file with every value of ``key`` multiplied by ``factor``."""

    def rep(m):
        return f"{m.group(1)}{float(m.group(2)) * factor!r}"

    return re.sub(rf"^({key} = )([-+0-9.e]+)", rep, text, flags=re.M)


# --- the error type and the exit codes ---------------------------------------------------------


def test_every_user_error_type_is_an_input_error():
    for cls in (DataFileError, VehicleFileError, SweepSpecError, TopologyNotGenerated):
        assert issubclass(cls, errors.InputError)
    for cls in (MissingDependency, ResultStoreError):
        assert issubclass(cls, errors.InputError)
    assert issubclass(errors.InputError, ValueError)  # callers catching ValueError still work


def _failing_modes(monkeypatch, exc):
    import regen_suspension.cli.modes as modes

    def boom(args):
        raise exc

    monkeypatch.setattr(modes, "run", boom)


def test_a_bug_is_an_internal_error_not_bad_input(monkeypatch, capsys):
    # A plain ValueError is a bug (today's CLI turned every ValueError into exit 2).
    _failing_modes(monkeypatch, ValueError("boom"))
    code, _, err = run(["modes"], capsys)
    assert code == EXIT_INTERNAL == 70
    lines = err.strip().splitlines()
    assert lines[0] == "regen-suspension modes: internal error, please report: ValueError: boom"
    assert "--debug" in lines[1] and "Traceback" not in err and len(lines) == 2


def test_debug_prints_the_traceback(monkeypatch, capsys):
    _failing_modes(monkeypatch, KeyError("boom"))
    code, _, err = run(["--debug", "modes"], capsys)
    assert code == 70
    assert "internal error, please report: KeyError" in err
    assert "Traceback (most recent call last)" in err and "in boom" in err


def test_debug_after_the_command_and_multiline_messages(monkeypatch, capsys):
    _failing_modes(monkeypatch, RuntimeError("\nfirst line\nsecond line"))
    code, _, err = run(["modes"], capsys)
    assert code == 70 and err.splitlines()[0].endswith("RuntimeError: first line")
    code, _, err = run(["modes", "--debug"], capsys)
    assert code == 70 and "Traceback" in err


def test_input_error_exits_2_with_its_message_only(monkeypatch, capsys):
    _failing_modes(monkeypatch, errors.InputError("--thing must be nicer"))
    code, _, err = run(["--debug", "modes"], capsys)
    assert (code, err) == (2, "regen-suspension modes: error: --thing must be nicer\n")


def test_numerical_warning_is_not_printed_but_stops_the_command(monkeypatch, capsys):
    def overflow(args):
        np.exp(np.array([1e300]))
        return 0

    import regen_suspension.cli.modes as modes

    monkeypatch.setattr(modes, "run", overflow)
    code, _, err = run(["modes"], capsys)
    assert code == 2 and "overflow" in err and "ill-conditioned" in err
    assert "RuntimeWarning:" not in err.splitlines()[0][:40]  # not Python's warning line


def test_help_and_option_errors_return_their_status(capsys):
    assert main(["--help"]) == 0
    assert main(["modes", "--no-such-option"]) == 2
    assert main([]) == 2


# --- found today --------------------------------------------------------------------------------


def test_flux_length_overflow_is_a_file_problem(tmp_path, capsys):
    electrical = vehicle_to_toml(with_harvesters(paper_vehicle(), 140.0, 4.0, 4.0))
    path = vehicle_file(tmp_path, scaled("flux_length", 1e155 / 140.0, electrical))
    code, _, err = run(["modes", "--vehicle", path], capsys)
    assert code == 2 and str(path) in err and "Traceback" not in err
    assert "flux_length" in err and "beyond what any vehicle has" in err


def test_gravity_below_any_body_is_an_option_error(capsys):
    """g = 5e-324 (a subnormal) was blamed on the stiffnesses by the static solve."""
    code, _, err = run(["static", "--gravity", "5e-324"], capsys)
    assert code == 2 and "--gravity: must be >= 1e-06 m/s^2, got 5e-324" in err
    assert run(["static", "--gravity", "1e-6"], capsys)[0] == 0


def test_deeply_nested_toml_is_a_file_problem(tmp_path, capsys):
    path = vehicle_file(tmp_path, "a = " + "[" * 5000 + "]" * 5000 + "\n")
    code, _, err = run(["modes", "--vehicle", path], capsys)
    assert code == 2 and "nesting too deep" in err


def test_folder_as_vehicle_file(tmp_path, capsys):
    code, _, err = run(["modes", "--vehicle", tmp_path], capsys)
    assert code == 2 and "it is a folder" in err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs POSIX FIFOs")
def test_fifo_as_vehicle_file_is_refused_without_waiting(tmp_path):
    fifo = tmp_path / "v.toml"
    os.mkfifo(fifo)
    result = subprocess.run(
        [sys.executable, "-c", CLI, "modes", "--vehicle", str(fifo)],
        capture_output=True,
        text=True,
        timeout=120,  # before the fix: hangs forever waiting for a writer
    )
    assert result.returncode == 2 and "not a regular file" in result.stderr


@pytest.mark.parametrize(
    "argv, message",
    [
        (["random-road", "--road-class", "C", "--speed", "1e160"], "must be <= 10000 m/s"),
        (["bode", "--speed", "1e160"], "must be <= 10000 m/s"),
        (["random-road", "--road-class", "C", "--speed", "20", "--band", "1e-160,1e160"], "LO"),
        (["lqr", "--road-class", "C", "--speed", "20", "--weight", "travel=1e308"], "travel"),
        (["lqr", "--road-class", "C", "--speed", "20", "--weight", "force=1e-300"], "force"),
        (["simulate", "--road", "ramp", "--speed", "20", "--dt", "1e-12"], "GiB"),
        (["simulate", "--road", "ramp", "--speed", "20", "--duration", "1e6"], "GiB"),
        (["simulate", "--road", "iso8608", "--speed", "20", "--duration", "1e6"], "GiB"),
        (["bode", "--points", "1e8"], "GiB"),
        (["harmonic", "--speed", "20", "--damping-scale", "1e300"], "--damping-scale"),
        (["bode", "--fmax", "1e300"], "--fmax"),
    ],
)
def test_extreme_options_are_refused(argv, message, capsys, tmp_path):
    code, _, err = run([*argv, *(["--out", tmp_path] if argv[0] == "bode" else [])], capsys)
    assert code == 2 and message in err and "Traceback" not in err


def test_memory_refusal_names_the_size(capsys):
    code, _, err = run(["simulate", "--road", "ramp", "--speed", "20", "--dt", "1e-12"], capsys)
    # 1.5e12 samples x (4 x 18 + 12 x 4) doubles, in GiB
    need = 8.0 * (1.5 / 1e-12 + 1) * (4 * 18 + 12 * 4) / 2**30
    assert f"about {need:.3g} GiB" in err and "1.5e+12 samples" in err


def test_memory_check_refuses_by_physical_memory(monkeypatch):
    monkeypatch.setattr(errors, "physical_memory_bytes", lambda: 4.0 * 2**30)
    errors.check_memory(1.9 * 2**30, "a request", "less")  # under half of 4 GiB: fine
    with pytest.raises(errors.InputError, match=r"a request needs about 2.1 GiB .* 4 GiB; less"):
        errors.check_memory(2.1 * 2**30, "a request", "less")


@pytest.mark.parametrize("key, factor", [("mass", 1e-9), ("spring_stiffness", 1e300)])
def test_random_road_on_ill_conditioned_vehicles(tmp_path, capsys, key, factor):
    path = vehicle_file(tmp_path, scaled(key, factor))
    for command in ("random-road", "lqr"):
        argv = [command, "--road-class", "C", "--speed", "20", "--vehicle", path]
        code, _, err = run(argv, capsys)
        # Refused by the file's magnitude bounds, or else by the solvers' self-checks.
        refused = "ill-conditioned" in err or "beyond what any vehicle has" in err
        assert code == 2 and refused, err


def test_lqr_on_a_vehicle_slycot_only_warns_about(tmp_path, capsys):
    """slycot's 'solution may be inaccurate' used to print a warning and go on."""
    path = vehicle_file(tmp_path, scaled("unsprung_mass", 1e-9))
    code, _, err = run(["lqr", "--road-class", "C", "--speed", "20", "--vehicle", path], capsys)
    refused = "the LQR design (Riccati equation) failed" in err
    assert code == 2 and (refused or "beyond what any vehicle has" in err), err


# --- names --------------------------------------------------------------------------------------

NAMED = SEDAN.replace('name = "paper sedan"', 'name = "Model 3 v1.2 (test.)"')


@pytest.mark.parametrize(
    "argv",
    [
        ["modes"],
        ["harmonic", "--speed", "20"],
        ["random-road", "--road-class", "C", "--speed", "20", "--wheelbase-delay"],
        ["bode", "--points", "20", "--scales", "1"],
        ["lqr", "--road-class", "C", "--speed", "20", "--band", "0.011,2.83"],
        ["simulate", "--road", "ramp", "--speed", "20", "--duration", "0.05"],
    ],
    ids=lambda argv: argv[0],
)
def test_a_name_with_dots_works_in_every_command(argv, tmp_path, capsys):
    path = vehicle_file(tmp_path, NAMED)
    out = ["--out", tmp_path] if argv[0] == "bode" else []
    code, stdout, err = run([*argv, "--vehicle", path, *out], capsys)
    assert (code, err) == (0, "")
    if argv[0] != "bode":
        assert "Model 3 v1.2 (test.)" in stdout  # the vehicle keeps its name


def test_a_name_with_dots_in_a_sweep_with_lqr_metric(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    vehicle = vehicle_file(tmp_path, NAMED, "named.toml")
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        'base_vehicle = "named.toml"\n'
        '[sampling]\nmethod = "grid"\n'
        '[[parameter]]\nname = "damping"\ntarget = "harvester_damping"\nscale = [0.5, 1.0]\n'
        "points = 2\n"
        '[road]\nroad_class = "c"\nspeed = 20.0\nband = [0.011, 2.83]\n'
        '[outputs]\nmetrics = ["lqr_comparison"]\n',
        encoding="utf-8",
    )
    assert vehicle.exists()
    code, out, err = run(["sweep", spec, "--json", "--no-progress"], capsys)
    assert (code, err) == (0, "")
    assert json.loads(out)["n_designs"] == 2


# --- one wording per check ----------------------------------------------------------------------

SPEED_MESSAGE = "argument --speed: must be finite and > 0 m/s, got -1.0"


@pytest.mark.parametrize(
    "argv",
    [
        ["harmonic"],
        ["random-road", "--road-class", "C"],
        ["lqr", "--road-class", "C"],
        ["bode"],
        ["simulate", "--road", "ramp"],
    ],
    ids=lambda argv: argv[0],
)
def test_speed_check_reads_the_same_in_every_command(argv, capsys):
    code, _, err = run([*argv, "--speed", "-1"], capsys)
    assert code == 2 and err.strip().endswith(SPEED_MESSAGE)


def test_speed_check_reads_the_same_in_the_library():
    model = VehicleModel(paper_vehicle())
    message = "speed must be finite and > 0 m/s, got -1.0"
    for call in (
        lambda: sinusoid(model, -1.0),
        lambda: RoadSpec("C", -1.0),
        lambda: pattern_response(model, ["heave_acc"], [1.0], speed=-1.0),
    ):
        with pytest.raises(errors.InputError) as info:
            call()
        assert str(info.value) == message


def test_road_classes_in_any_case(capsys):
    lower = run(["random-road", "--road-class", "c", "--speed", "20", "--json"], capsys)
    upper = run(["random-road", "--road-class", "C", "--speed", "20", "--json"], capsys)
    assert lower[0] == upper[0] == 0 and lower[1] == upper[1]
    argv = ["simulate", "--road", "iso8608", "--speed", "20", "--duration", "0.05", "--json"]
    lower = run([*argv, "--road-class", "c"], capsys)
    assert lower[0] == 0 and json.loads(lower[1])["input_energy_total_j"] == pytest.approx(
        json.loads(run([*argv, "--road-class", "C"], capsys)[1])["input_energy_total_j"]
    )


def test_newmark_on_an_rl_vehicle_says_what_to_type(tmp_path, capsys):
    path = vehicle_file(
        tmp_path, vehicle_to_toml(with_harvesters(paper_vehicle(), 140.0, 4.0, 4.0, 0.01))
    )
    argv = ["simulate", "--vehicle", path, "--road", "ramp", "--speed", "20"]
    code, _, err = run([*argv, "--method", "newmark"], capsys)
    assert code == 2 and "use --method exact" in err and "method=" not in err


WARNING_FREE_COMMANDS = {
    "matrices": ["matrices", "--json"],
    "modes": ["modes", "--json"],
    "harmonic": ["harmonic", "--speed", "20", "--json"],
    "bode": ["bode", "--points", "50", "--wheelbase-delay", "--out", ".", "--force"],
    "random-road": ["random-road", "--road-class", "C", "--speed", "20"],
    "lqr": ["lqr", "--road-class", "C", "--speed", "20"],
    "simulate": ["simulate", "--road", "iso8608", "--speed", "20", "--duration", "0.1"],
}
WARNING_FREE_VEHICLES = {
    "damper": SEDAN,
    "rl-circuit": vehicle_to_toml(with_harvesters(paper_vehicle(), 140, 4, 4, 0.01)),
}
# Runs each command in its own folder and records (exit code, what it printed on stderr).
# Anything printed outside a command (import-time warnings, C libraries writing to the
# descriptor) lands on the interpreter's own stderr, which must be empty too.
WARNING_DRIVER = """
import contextlib, io, json, os, sys
from regen_suspension.cli import main
results = {}
for key, (folder, argv) in json.loads(sys.argv[1]).items():
    os.chdir(folder)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
    results[key] = [code, err.getvalue()]
with open(sys.argv[2], "w", encoding="utf-8") as out:
    json.dump(results, out)
"""


@pytest.fixture(scope="module")
def warning_free_runs(tmp_path_factory) -> dict:
    """Every command on every vehicle, in ONE fresh interpreter with RuntimeWarnings as errors
    (one interpreter start instead of fourteen; the first command still sees the imports)."""
    root = tmp_path_factory.mktemp("warnings")
    cases = {}
    for vehicle, text in WARNING_FREE_VEHICLES.items():
        for command, argv in WARNING_FREE_COMMANDS.items():
            folder = root / vehicle / command
            folder.mkdir(parents=True)
            path = vehicle_file(folder, text)
            cases[f"{vehicle}/{command}"] = (str(folder), [*argv, "--vehicle", str(path)])
    results = root / "results.json"
    driver = subprocess.run(
        [sys.executable, "-W", "error::RuntimeWarning", "-c", WARNING_DRIVER]
        + [json.dumps(cases), str(results)],
        capture_output=True,
        text=True,
        timeout=1200,
        cwd=root,
    )
    assert (driver.returncode, driver.stderr) == (0, "")
    return json.loads(results.read_text(encoding="utf-8"))


@pytest.mark.slow  # a fresh interpreter per command
@pytest.mark.parametrize("command", WARNING_FREE_COMMANDS)
def test_no_runtime_warnings_on_stderr(command, warning_free_runs):
    """With warnings as errors: nothing on stderr, exit 0, on both kinds of harvester."""
    for vehicle in WARNING_FREE_VEHICLES:
        assert warning_free_runs[f"{vehicle}/{command}"] == [0, ""], vehicle


# --- fuzzing (hypothesis, derandomised) ---------------------------------------------------------

SCALED_KEYS = (
    "mass",
    "roll_inertia",
    "pitch_inertia",
    "spring_stiffness",
    "harvester_damping",
    "unsprung_mass",
    "tire_stiffness",
    "tire_damping",
    "x",
    "y",
)
FACTORS = (1e-300, 1e-150, 1e-9, 1e-3, 1e3, 1e9, 1e150, 1e300)
COMMANDS = (
    ["modes", "--json"],
    ["matrices", "--json"],
    ["harmonic", "--speed", "20", "--json"],
    ["random-road", "--road-class", "C", "--speed", "20", "--json"],
    ["lqr", "--road-class", "C", "--speed", "20", "--json"],
    ["simulate", "--road", "ramp", "--speed", "20", "--duration", "0.05", "--json"],
    ["simulate", "--road", "iso8608", "--speed", "20", "--duration", "0.05", "--json"],
)
RL_SEDAN = vehicle_to_toml(with_harvesters(paper_vehicle(), 140.0, 4.0, 4.0, 0.01))
RL_KEYS = ("flux_length", "coil_resistance", "load_resistance", "inductance", "mass", "x")
FUZZ = settings(
    derandomize=True,
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def assert_clean_exit(code: int, err: str) -> None:
    """Exit 0 or 2; never a traceback, an internal error or a printed warning."""
    event(f"exit {code}")
    assert code in (0, 2), err
    assert "Traceback" not in err and "internal error" not in err, err
    assert "Warning:" not in err, err


@FUZZ
@given(
    changes=st.lists(
        st.tuples(st.sampled_from(SCALED_KEYS), st.sampled_from(FACTORS)), min_size=1, max_size=3
    ),
    command=st.sampled_from(COMMANDS),
)
def test_fuzz_extreme_vehicle_magnitudes(tmp_path, capsys, changes, command):
    text = SEDAN
    for key, factor in changes:
        text = scaled(key, factor, text)
    path = vehicle_file(tmp_path, text)
    code, out, err = run([*command, "--vehicle", path], capsys)
    assert_clean_exit(code, err)
    if code == 0:
        json.loads(out)  # valid JSON (no NaN/inf tokens)


@FUZZ
@given(
    changes=st.lists(
        st.tuples(st.sampled_from(RL_KEYS), st.sampled_from(FACTORS)), min_size=1, max_size=2
    ),
    command=st.sampled_from(COMMANDS),
)
def test_fuzz_extreme_harvester_circuits(tmp_path, capsys, changes, command):
    text = RL_SEDAN
    for key, factor in changes:
        text = scaled(key, factor, text)
    code, out, err = run([*command, "--vehicle", vehicle_file(tmp_path, text)], capsys)
    assert_clean_exit(code, err)
    if code == 0:
        json.loads(out)


EXTREME = st.sampled_from(
    ["0", "-1", "1e-300", "1e-12", "1e-3", "7", "1e4", "1e160", "1e308", "1e400", "nan", "inf"]
)


@FUZZ
@given(
    command=st.sampled_from(("harmonic", "random-road", "lqr", "bode", "simulate")),
    values=st.fixed_dictionaries(
        {},
        optional={
            "--speed": EXTREME,
            "--damping-scale": EXTREME,
            "--wavenumber": EXTREME,
            "--height": EXTREME,
            "--dt": EXTREME,
            "--duration": EXTREME,
            "--fmin": EXTREME,
            "--fmax": EXTREME,
            "--points": EXTREME,
            "--band": st.tuples(EXTREME, EXTREME).map(",".join),
            "--weight": EXTREME.map(lambda v: f"travel={v}"),
        },
    ),
)
def test_fuzz_extreme_arguments(tmp_path, capsys, command, values):
    allowed = {
        "harmonic": {"--speed", "--damping-scale", "--wavenumber", "--height"},
        "random-road": {"--speed", "--damping-scale", "--band"},
        "lqr": {"--speed", "--band", "--weight"},
        "bode": {"--speed", "--fmin", "--fmax", "--points"},
        "simulate": {"--speed", "--damping-scale", "--wavenumber", "--height", "--dt"},
    }[command]
    argv = [command, "--speed", "20"]
    argv += {"random-road": ["--road-class", "C"], "lqr": ["--road-class", "C"]}.get(command, [])
    argv += {"simulate": ["--road", "sine", "--duration", "0.05"]}.get(command, [])
    argv += {"bode": ["--out", tmp_path, "--scales", "1"]}.get(command, [])
    for option, value in values.items():
        if option in allowed:
            argv += [option, value]
    if command == "bode" and "--points" not in values:
        argv += ["--points", "20"]
    code, _, err = run(argv, capsys)
    assert_clean_exit(code, err)


def test_any_name_in_the_c_export_header(tmp_path, capsys, gcc):
    name = 'v1.2 */ oops \\"'
    text = SEDAN.replace('name = "paper sedan"', f"name = {toml_string(name)}")
    code, _, err = run(
        ["export-c", "--vehicle", vehicle_file(tmp_path, text), "--out", tmp_path], capsys
    )
    assert (code, err) == (0, "")
    header = tmp_path / "regen_suspension_n4_vehicle.h"
    result = subprocess.run(
        [gcc, "-fsyntax-only", "-x", "c", str(header)], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr


# --- output files: never replaced without --force, no folders the user did not name ------------

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ROAD = ["--road-class", "C", "--speed", "20"]
# (command line writing into {out}, the file it would replace there). The refusal comes before
# any computation, so every case is cheap.
WRITERS = [
    (["simulate", "--road", "ramp", "--speed", "20", "--out", "{out}"], "summary.json"),
    (["optimize", EXAMPLES / "optimize.toml", "--out", "{out}"], "optimal_vehicle.toml"),
    (["export-fmu", "--out", "{out}/sedan.fmu"], "sedan.fmu"),
    (["export-c", "--out", "{out}"], "example.c"),
    (["lqr", *ROAD, "--out", "{out}"], "lqr.json"),
    (["semi-active", "--road-class", "C", "--speed", "20", "--out", "{out}"], "semi_active.png"),
    (["bode", "--out", "{out}"], "bode.csv"),
    (["modes", "--plot", "{out}/modes.png"], "modes.png"),
    (
        ["road-spectrum", "--csv", EXAMPLES / "data" / "pothole.csv", "--plot", "{out}/s.png"],
        "s.png",
    ),
]


def _argv(argv, out) -> list[str]:
    return [str(a).replace("{out}", str(out)) for a in argv]


@pytest.mark.parametrize(
    "argv, existing", WRITERS, ids=lambda v: v[0] if isinstance(v, list) else v
)
def test_no_command_replaces_a_file_without_force(argv, existing, tmp_path, capsys):
    (tmp_path / existing).write_text("the user's own file")
    code, _, err = run(_argv(argv, tmp_path), capsys)
    assert code == 2 and "Traceback" not in err
    assert str(tmp_path / existing) in err and "already exists" in err and "--force" in err
    assert (tmp_path / existing).read_text() == "the user's own file"
    assert sorted(p.name for p in tmp_path.iterdir()) == [existing]  # nothing else written


def test_force_replaces_the_file(tmp_path, capsys):
    plot = tmp_path / "modes.png"
    plot.write_text("old")
    code, out, err = run(["modes", "--plot", plot, "--force"], capsys)
    assert code == 0, err
    assert plot.read_bytes().startswith(b"\x89PNG") and f"wrote {plot}" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["road-spectrum", "--csv", EXAMPLES / "data" / "pothole.csv", "--plot", "{out}/new/s.png"],
        ["modes", "--plot", "{out}/new/m.png"],
        ["export-fmu", "--out", "{out}/new/sedan.fmu"],
    ],
    ids=lambda v: v[0],
)
def test_no_folder_is_created_for_an_output_file(argv, tmp_path, capsys):
    code, _, err = run(_argv(argv, tmp_path), capsys)
    assert code == 2 and "does not exist" in err and "Traceback" not in err
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["modes", "--plot", "{out}/m.txt"],
        ["road-spectrum", "--csv", EXAMPLES / "data" / "pothole.csv", "--plot", "{out}/x.txt"],
    ],
    ids=lambda v: v[0],
)
def test_a_plot_must_be_a_png(argv, tmp_path, capsys):
    code, _, err = run(_argv(argv, tmp_path), capsys)
    assert code == 2 and "must end in .png" in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())


def test_a_profile_that_is_not_utf8_text_is_named(tmp_path, capsys):
    path = tmp_path / "profile.csv"
    path.write_bytes(b"distance_m,height_m\n0,0\n1,0.\xff\n")
    code, _, err = run(["road-spectrum", "--csv", path], capsys)
    assert code == 2 and "not a UTF-8 text file (byte 28" in err and "Traceback" not in err
    code, _, err = run(["road-spectrum", "--csv", tmp_path], capsys)  # a folder
    assert code == 2 and "cannot be read" in err
