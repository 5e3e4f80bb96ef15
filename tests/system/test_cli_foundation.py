"""CLI contract of derive, matrices and modes; errors without tracebacks; no SymPy at runtime;
a start that imports only the command it runs."""

import argparse
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from regen_suspension.cli import build_parser, main
from regen_suspension.cli.commands import SUMMARIES
from regen_suspension.vehicle import paper_vehicle, vehicle_to_toml


def run_cli(*args, env=None):
    """Run the console entry point in a fresh interpreter; return the CompletedProcess."""
    return subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from regen_suspension.cli import main; sys.exit(main())",
            *args,
        ],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
    )


def test_matrices_json_contract(capsys):
    assert main(["matrices", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["dofs"] == ["heave", "roll", "pitch", *(f"unsprung_{i}" for i in range(1, 5))]
    for name in ("M", "C", "K"):
        assert np.array(data[name]).shape == (7, 7)
    for name in ("K_road", "C_road"):
        assert np.array(data[name]).shape == (7, 4)
    assert data["K"][0][0] == pytest.approx(2 * 35e3 + 2 * 30e3)
    assert data["K_road"][3][0] == pytest.approx(2e5)


def test_modes_json_contract_and_plot(capsys, tmp_path):
    png = tmp_path / "modes.png"
    assert main(["modes", "--json", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    f = data["frequencies_hz"]
    assert f == sorted(f) and len(f) == 7
    assert data["symmetry"] == ["AS", "S", "S", "AS", "S", "AS", "S"]
    assert np.array(data["shapes"]).shape == (7, 7)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_modes_table_for_truck(capsys, examples_dir):
    assert main(["modes", "--vehicle", str(examples_dir / "truck_6.toml")]) == 0
    out = capsys.readouterr().out
    assert "6 units, 9 DOFs" in out and out.count("unsprung") == 6


def test_bad_vehicle_file_error_no_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(vehicle_to_toml(paper_vehicle()).replace("35000.0", "-1.0", 1))
    result = run_cli("modes", "--vehicle", str(bad))
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert str(bad) in result.stderr and "spring_stiffness" in result.stderr


def _five_unit_vehicle(tmp_path):
    text = vehicle_to_toml(paper_vehicle())
    extra = text[text.rindex("[[unit]]") :].replace("-1.524", "-2.5").replace("rear left", "tail")
    path = tmp_path / "five.toml"
    path.write_text(text + "\n" + extra.replace("y = 0.75", "y = 0.0"))
    return path


@pytest.mark.slow  # derives a 5-unit model in a fresh interpreter
def test_missing_topology_says_how_to_generate_then_derive_makes_it(tmp_path):
    vehicle = _five_unit_vehicle(tmp_path)
    env = {"REGEN_SUSPENSION_CACHE": str(tmp_path / "cache")}
    missing = run_cli("modes", "--vehicle", str(vehicle), env=env)
    assert missing.returncode == 2 and "regen-suspension derive" in missing.stderr
    derived = run_cli("derive", "--vehicle", str(vehicle), env=env)
    assert derived.returncode == 0, derived.stderr
    assert "vehicle_n5.py" in derived.stdout
    modes = run_cli("modes", "--vehicle", str(vehicle), "--json", env=env)
    assert modes.returncode == 0, modes.stderr
    assert len(json.loads(modes.stdout)["frequencies_hz"]) == 8


@pytest.mark.slow  # derives a 6-unit model in a fresh interpreter
def test_derive_out_dir(tmp_path, examples_dir):
    result = run_cli(
        "derive", "--vehicle", str(examples_dir / "truck_6.toml"), "--out", str(tmp_path)
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "vehicle_n6.py").exists()


def test_runtime_never_imports_sympy():
    code = (
        "import sys; from regen_suspension.model import VehicleModel; "
        "from regen_suspension.linear.modes import natural_modes; "
        "from regen_suspension.vehicle import paper_vehicle; "
        "natural_modes(VehicleModel(paper_vehicle())); print('sympy' in sys.modules)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"


@pytest.mark.parametrize("command", ["derive", "matrices", "modes"])
def test_help(command, capsys):
    assert main([command, "--help"]) == 0
    assert "--vehicle" in capsys.readouterr().out


# Libraries that take seconds to import; the CLI start must not wait for them.
HEAVY = ("casadi", "control", "scipy", "matplotlib", "sympy")


@pytest.mark.parametrize("option", ["--version", "--help"])
def test_version_and_help_import_no_heavy_library(option):
    """`--version`/`--help` start within a bare NumPy import: they list the commands from
    cli.commands and import no command module (checked in sys.modules, robust under load)."""
    code = (
        "import sys; from regen_suspension.cli import main; status = main([sys.argv[1]]); "
        f"print(status, *[m for m in {HEAVY!r} if m in sys.modules])"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, option], capture_output=True, text=True, check=True
    )
    assert result.stdout.splitlines()[-1] == "0"


def test_modes_imports_no_python_control():
    code = (
        "import sys; from regen_suspension.cli import main; main(['modes', '--json']); "
        "print('control' in sys.modules, file=sys.stderr)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip() == "False"


@pytest.mark.parametrize("command", list(SUMMARIES))
def test_every_command_registers_under_its_summary(command):
    """Each command's module defines the parser the summary table names, with that summary."""
    parser = build_parser([command])
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert sub.choices[command]._actions[-1].dest == "debug"  # the full definition
    shown = {a.dest: a.help for a in sub._choices_actions}
    assert shown == SUMMARIES
