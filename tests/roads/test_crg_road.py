"""OpenCRG roads (simulate --road crg): heights and rates against the OpenCRG evaluator, the
sinusoid reference, reference-line removal and the errors of bad files and runs."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pycrg
import pytest

from regen_suspension.cli import main
from regen_suspension.roads import crg
from regen_suspension.roads.crg import CrgError, CrgSurface, default_start
from regen_suspension.roads.profiles import road_input
from regen_suspension.time_domain.runs import build_road, sine_from_start, time_grid
from regen_suspension.vehicle import paper_vehicle

DATA = Path(__file__).resolve().parents[1] / "data" / "opencrg"
STRAIGHT = DATA / "handmade_straight.crg"
ARC = DATA / "handmade_arc.crg"
VEHICLE = paper_vehicle()
X = np.array([u.x for u in VEHICLE.units])
Y = np.array([u.y for u in VEHICLE.units])


def _simulate(capsys, *argv):
    code = main(["simulate", *argv, "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return json.loads(captured.out)


def _error(capsys, *argv) -> str:
    assert main(["simulate", *argv]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return captured.err


def _sampled_uv(start, offset, speed, t):
    """(u, v) of every unit at times t, from the issue's formula, shape (N, nt)."""
    tau = (X.max() - X) / speed
    return start + speed * (t[None, :] - tau[:, None]), np.broadcast_to(
        (offset + Y)[:, None], (X.size, t.size)
    )


@pytest.mark.parametrize(("path", "start", "offset"), [(STRAIGHT, None, 0.0), (ARC, 5.0, -0.4)])
def test_heights_under_each_wheel_are_the_evaluators(path, start, offset):
    speed, duration = 10.0, 1.5
    t = time_grid(duration, 0.0005)
    with CrgSurface.open(path) as surface:
        road = build_road(
            VEHICLE, "crg", speed, duration, surface=surface, crg_start=start, crg_offset=offset
        )
        u0 = default_start(surface, X) if start is None else start
        h, rate = road.heights(t), road.rates(t)
    u, v = _sampled_uv(u0, offset, speed, t)
    # The outside client: pycrg's own evaluator on a fresh data set of the file. These files
    # have a level reference line without banking, so nothing is removed from the heights.
    with pycrg.RoadSurface.open(path) as crg:
        expected = crg.uv_to_z_many(u, v)
        # The rate is the derivative of the evaluator's interpolation: a central difference
        # over 1 mm inside the sample's cross-section interval (away from its ends).
        du = crg.increments()[0]
        within = (u - crg.u_range()[0]) % du
        inside = (within > 1e-3) & (within < du - 1e-3)
        eps = 5e-4
        slope = (crg.uv_to_z_many(u + eps, v) - crg.uv_to_z_many(u - eps, v)) / (2 * eps)
    assert np.isfinite(expected).all() and np.ptp(expected) > 0.01
    np.testing.assert_allclose(h, expected, rtol=0, atol=1e-12)
    assert inside.mean() > 0.9
    np.testing.assert_allclose(rate[inside], speed * slope[inside], rtol=1e-6, atol=1e-9)


HILL_SLOPE, HILL_BANKING = 0.05, 0.02


def _hill_file(tmp_path):
    """A random surface on a 5 % climb with 2 % banking, 20 m x 3 m at 0.1 m x 1.5 m."""
    v = np.array([-1.5, 0.0, 1.5])
    z = np.random.default_rng(3).normal(0.0, 0.01, (201, v.size))
    path = tmp_path / "hill.crg"
    pycrg.write(path, z, 0.1, v, 0.0, slope=HILL_SLOPE, banking=HILL_BANKING)
    return path, z, v


def test_reference_slope_and_banking_removed_unless_kept(tmp_path):
    path, z, v = _hill_file(tmp_path)
    du, slope, banking = 0.1, HILL_SLOPE, HILL_BANKING
    rng = np.random.default_rng(4)
    u = 2.0 + 7.3 * rng.random(50)
    w = rng.uniform(-1.5, 1.5, 50)
    with CrgSurface.open(path) as removed, CrgSurface.open(path, keep_reference=True) as kept:
        surface, hill = removed.heights(u, w), kept.heights(u, w)
    # The grid alone, interpolated bilinearly (independently of OpenCRG), sits where the
    # file's default modifiers put the start of the reference line: the surface there at 0.
    grid = pycrg.RoadSurface.open(path)
    start = grid.uv_to_z(0.0, 0.0)
    grid.close()
    i, fu = np.divmod(u / du, 1.0)
    i = i.astype(int)
    j = (w > 0).astype(int)
    fv = (w - v[j]) / 1.5
    bilinear = (
        (1 - fu) * (1 - fv) * z[i, j]
        + fu * (1 - fv) * z[i + 1, j]
        + (1 - fu) * fv * z[i, j + 1]
        + fu * fv * z[i + 1, j + 1]
    ).astype(float)
    # OpenCRG keeps the grid in single precision.
    np.testing.assert_allclose(surface, bilinear - z[0, 1] + start, atol=2e-9)
    np.testing.assert_allclose(hill - surface, slope * u + banking * w, atol=1e-9)


def test_keep_reference_option_reaches_the_run(tmp_path, capsys):
    path, _, _ = _hill_file(tmp_path)
    run = ("--road", "crg", "--crg", str(path), "--speed", "5", "--duration", "1")
    removed = _simulate(capsys, *run)
    kept = _simulate(capsys, *run, "--crg-keep-reference")
    assert removed["crg_keep_reference"] is False and kept["crg_keep_reference"] is True
    # The 5 % climb and 2 % banking are a ramp input on top of the same surface.
    assert kept["input_energy_total_j"] > removed["input_energy_total_j"] + 1.0


def test_crg_of_a_sinusoid_reproduces_the_sine_road(tmp_path, capsys):
    height, wavenumber, speed, duration, du = 0.2, 1.0, 10.0, 0.5, 0.001
    sine = sine_from_start(height, wavenumber, speed * duration)
    # Grid from 3 m behind the front unit's start (the rear units start 2.54 m behind) on.
    u = np.arange(-3000, 6001) * du
    z = np.repeat(sine.height(u)[:, None], 2, axis=1)
    path = tmp_path / "sine.crg"
    pycrg.write(path, z, du, np.array([-1.0, 1.0]), 0.0, u0=float(u[0]), mods={})
    t = time_grid(duration, 0.0005)
    reference = road_input(X, speed, [sine] * X.size)
    with CrgSurface.open(path) as surface:
        crg = build_road(VEHICLE, "crg", speed, duration, surface=surface, crg_start=0.0)
        h, rate = crg.heights(t), crg.rates(t)
    # Heights: float32 storage (6e-8 relative) and linear interpolation between grid points
    # (H beta^2 du^2 / 8); rates: the chord slope of a cell differs from the sine's slope by
    # at most H beta^2 du (a whole cell's change of slope), times V.
    np.testing.assert_allclose(h, reference.heights(t), rtol=0, atol=height * (1e-7 + du**2 / 8))
    bound = speed * height * wavenumber**2 * du
    assert np.max(np.abs(rate - reference.rates(t))) <= bound
    common = ("--speed", str(speed), "--duration", str(duration))
    crg_run = _simulate(capsys, "--road", "crg", "--crg", str(path), "--crg-start", "0", *common)
    sine_run = _simulate(capsys, "--road", "sine", "--height", str(height), *common)
    # The rate differs by O(beta du) relative, the energies (rate squared) by twice that.
    np.testing.assert_allclose(
        crg_run["harvested_energy_j"], sine_run["harvested_energy_j"], rtol=2 * wavenumber * du
    )
    assert crg_run["crg_start_m"] == 0.0 and crg_run["crg_offset_m"] == 0.0
    assert crg_run["crg_keep_reference"] is False
    assert abs(crg_run["relative_energy_residual"]) < 1e-4


def test_default_start_puts_the_rear_unit_on_the_first_cross_section(capsys):
    data = _simulate(capsys, "--road", "crg", "--crg", str(STRAIGHT), "--speed", "10")
    assert data["crg_start_m"] == pytest.approx(X.max() - X.min())
    assert data["road"] == "crg" and len(data["harvested_energy_j"]) == 4
    kept = _simulate(
        capsys, "--road", "crg", "--crg", str(STRAIGHT), "--speed", "10", "--crg-keep-reference"
    )
    # A level reference line without banking: keeping it changes nothing.
    assert kept["harvested_energy_j"] == pytest.approx(data["harvested_energy_j"], rel=1e-12)


def _grid_file(tmp_path, z, **kwargs) -> Path:
    path = tmp_path / "surface.crg"
    pycrg.write(path, z, 0.1, np.array([-1.0, 0.0, 1.0]), 0.0, **kwargs)
    return path


def test_border_modes_of_the_file_are_honoured(tmp_path, capsys):
    # Three whole waves on 10 m: the repeated surface is continuous.
    z = 0.01 * np.sin(2 * np.pi * 3 * np.arange(101)[:, None] / 100 + np.zeros(3))
    plain = _grid_file(tmp_path, z)
    outside = ("--road", "crg", "--crg", str(plain), "--speed", "5", "--duration", "1")
    outside += ("--crg-offset", "0.5")
    assert "outside the surface's width [-1, 1] m" in _error(capsys, *outside)
    assert "declares no border_mode_v" in _error(capsys, *outside)
    keep = _grid_file(tmp_path, z, opts={"border_mode_v": 2, "border_mode_u": 3})
    data = _simulate(
        capsys,
        "--road",
        "crg",
        "--crg",
        str(keep),
        "--speed",
        "5",
        "--crg-offset",
        "0.5",
        "--duration",
        "4",
    )  # 20 m on a 10 m surface
    assert all(math.isfinite(e) and e > 0 for e in data["harvested_energy_j"])
    # Repeating a surface whose ends differ is a step at every repeat: no rate there.
    z[-1] += 0.01
    step = _grid_file(tmp_path, z, opts={"border_mode_u": 3})
    err = _error(capsys, "--road", "crg", "--crg", str(step), "--speed", "5", "--duration", "4")
    assert "at (u, v) = (10.0025, -0.75) m the evaluated surface is not linear" in err


def test_smoothing_and_zero_border_are_refused(tmp_path, capsys):
    z = np.zeros((101, 3))
    smooth = _grid_file(tmp_path, z, opts={"border_smooth_ubeg": 1.0})
    assert "border_smooth_ubeg" in _error(
        capsys, "--road", "crg", "--crg", str(smooth), "--speed", "5", "--duration", "1"
    )
    zero = _grid_file(tmp_path, z, opts={"border_mode_u": 1})
    assert "step" in _error(capsys, "--road", "crg", "--crg", str(zero), "--speed", "5")


def test_run_leaving_the_surface_is_an_error(capsys):
    base = ("--road", "crg", "--crg", str(STRAIGHT), "--speed", "10")
    err = _error(capsys, *base, "--duration", "2")
    # 22 m long, front unit starts at 2.54 m: it reaches the end after 1.946 s.
    assert "reaches the end of the surface (u = 22 m) at t = 1.946 s" in err
    err = _error(capsys, *base, "--crg-start", "1.0")
    assert "rear-most unit is at u = -1.54 m" in err and "--crg-start >= 2.54" in err


def test_bad_files_are_errors(tmp_path, capsys):
    run = ("--road", "crg", "--speed", "10", "--duration", "0.5")
    assert "no such CRG file" in _error(capsys, *run, "--crg", str(tmp_path / "none.crg"))
    text = tmp_path / "notes.crg"
    text.write_text("just some notes\n")
    assert "not a usable OpenCRG file" in _error(capsys, *run, "--crg", str(text))
    whole = _grid_file(tmp_path, np.zeros((201, 3)))
    truncated = tmp_path / "truncated.crg"
    truncated.write_bytes(whole.read_bytes()[: whole.stat().st_size // 2])
    assert "not a usable OpenCRG file" in _error(capsys, *run, "--crg", str(truncated))
    assert "--road crg needs --crg FILE" in _error(capsys, *run)
    assert "applies to --road crg only" in _error(
        capsys, "--road", "sine", "--speed", "10", "--crg", str(whole)
    )


def test_heights_no_road_has_are_errors(tmp_path, capsys):
    run = ("--road", "crg", "--speed", "10", "--duration", "0.5")
    damaged = np.zeros((101, 3))
    damaged[60, 1] = 1e38  # what a damaged single-precision binary file holds, at v = 0
    path = _grid_file(tmp_path, damaged)
    assert "which no road has" in _error(capsys, *run, "--crg", str(path), "--crg-offset", "0.25")
    holes = np.zeros((101, 3))
    holes[40:60, 2] = np.nan  # the left border missing; an empty modifier section keeps NaN
    path = _grid_file(tmp_path, holes, mods={})
    err = _error(capsys, *run, "--crg", str(path), "--crg-offset", "0.25")
    assert "has no height (NaN in the grid)" in err


def test_a_spike_or_cliff_no_road_has_is_refused_with_its_position(tmp_path, capsys, monkeypatch):
    """A height of 9999 m on one wheel track ran at exit 0 and reported 1.8e11 J harvested."""
    run = ("--road", "crg", "--speed", "10", "--duration", "0.5")
    spike = np.zeros((101, 3))
    spike[60, 1] = 9999.0
    err = _error(capsys, *run, "--crg", str(_grid_file(tmp_path, spike)))
    assert "the height is 9999 m about the reference line, which no road has" in err
    assert "at (u, v) = (" in err
    # Slopes: a 0.4 m step between neighbouring points, against a lowered limit.
    step = np.zeros((101, 3))
    step[60:, :] = 0.4
    monkeypatch.setattr(crg, "MAX_SLOPE", 0.5)
    err = _error(capsys, *run, "--crg", str(_grid_file(tmp_path, step)))
    assert "the slope to the next grid point along u is" in err and "which no road has" in err


def test_a_token_that_is_not_a_number_is_named(tmp_path, capsys):
    """OpenCRG reads a non-numeric token of a text data block as a missing height."""
    lines = STRAIGHT.read_text().split("\n")
    first = next(i for i, line in enumerate(lines) if line.startswith("$$$$")) + 1
    lines[first + 2] = lines[first + 2][:10] + "hello!!!! " + lines[first + 2][20:]
    path = tmp_path / "token.crg"
    path.write_text("\n".join(lines))
    err = _error(capsys, "--road", "crg", "--speed", "10", "--crg", str(path))
    assert f"line {first + 3}: 'hello!!!!' in the data block is not a number" in err
    code = main(["road-spectrum", "--crg", str(path)])
    assert code == 2 and "'hello!!!!'" in capsys.readouterr().err


def test_a_zero_reference_line_increment_is_refused(tmp_path, capsys):
    text = STRAIGHT.read_text()
    path = tmp_path / "zero.crg"
    path.write_text(re.sub(r"(REFERENCE_LINE_INCREMENT =) [0-9.]+", r"\1 0", text))
    simulate = ["simulate", "--road", "crg", "--crg", str(path), "--speed", "10"]
    for argv in (["road-spectrum", "--crg", str(path)], simulate):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "REFERENCE_LINE_INCREMENT must be > 0 m" in err and "Traceback" not in err


def test_the_shipped_example_surface_and_its_licence():
    """The OpenCRG worked example (docs, README) reads examples/data/belgian_block.crg."""
    examples = Path(__file__).resolve().parents[2] / "examples" / "data"
    assert "Apache License" in (examples / "LICENSE.opencrg").read_text()
    assert "belgian_block.crg" in (examples / "NOTICE.opencrg").read_text()
    with CrgSurface.open(examples / "belgian_block.crg") as surface:
        assert surface.u_range == pytest.approx((730.0, 740.0))
        assert surface.v_range == pytest.approx((-1.7, 1.7))
        assert surface.du == pytest.approx(0.01)


def test_surface_api_errors(tmp_path):
    with pytest.raises(CrgError, match="outside the surface"):
        with CrgSurface.open(STRAIGHT) as surface:
            surface.heights(30.0, 0.0)


@pytest.mark.parametrize("method", ["newmark", "exact"])
def test_run_starts_settled_on_the_surface(tmp_path, capsys, method):
    # A level surface 5 cm up (kept there by an empty modifier section): the vehicle starts
    # in its static equilibrium on it, so nothing moves and nothing is harvested.
    level = _grid_file(tmp_path, np.full((101, 3), 0.05), mods={})
    data = _simulate(
        capsys,
        "--road",
        "crg",
        "--crg",
        str(level),
        "--speed",
        "5",
        "--method",
        method,
        "--duration",
        "1",
    )
    assert max(data["harvested_energy_j"]) < 1e-20
    assert data["peak_body_acceleration_m_s2"] < 1e-9
