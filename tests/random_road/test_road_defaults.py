"""One set of road defaults: the same question asked from Python with defaults and from the
command line with defaults gives the same number (random-road, lqr, a sweep row)."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from regen_suspension.cli import main
from regen_suspension.cli.common import add_road_options, road_spec_from
from regen_suspension.design.sweep.evaluate import evaluate_chunk
from regen_suspension.design.sweep.spec import parse_spec
from regen_suspension.model import VehicleModel
from regen_suspension.random_road import RoadOptions, RoadSpec, random_road_response
from regen_suspension.ride_control.active import compare_lqr
from regen_suspension.roads.options import DEFAULTS
from regen_suspension.roads.shaping import RoadSpectrum
from regen_suspension.vehicle import paper_vehicle

ROAD = ["--road-class", "C", "--speed", "20"]


def _cli_json(capsys, argv: list[str]) -> dict:
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def model():
    return VehicleModel(paper_vehicle())


def test_the_defaults_are_the_physical_road():
    assert DEFAULTS == RoadOptions(tracks="coherent", wheelbase_delay=True, band=None)
    assert RoadSpec("C", 20.0).road_options == DEFAULTS


def test_random_road_python_defaults_equal_the_cli_defaults(model, capsys):
    python = random_road_response(model, RoadSpec("C", 20.0)).as_dict()
    cli = _cli_json(capsys, ["random-road", *ROAD])
    assert cli["road"]["tracks"] == "coherent" and cli["road"]["wheelbase_delay"]
    for key in ("harvested_power_total_w", "rms_weighted_acceleration_m_s2"):
        assert python[key] == pytest.approx(cli[key], rel=1e-12, abs=0.0)
    # The paper car's number of issue 17: 394 W from both (389 W was independent tracks).
    assert python["harvested_power_total_w"] == pytest.approx(394.0, abs=0.5)


def test_lqr_python_defaults_equal_the_cli_defaults(model, capsys):
    python = compare_lqr(model, RoadSpec("C", 20.0))
    cli = _cli_json(capsys, ["lqr", *ROAD])
    for mine, theirs in zip(python["designs"], cli["designs"], strict=True):
        assert mine["design"] == theirs["design"]
        assert mine["rms_weighted_acceleration_m_s2"] == pytest.approx(
            theirs["rms_weighted_acceleration_m_s2"], rel=1e-12, abs=0.0
        )


def test_sweep_row_with_default_road_equals_the_cli_random_road(capsys, tmp_path):
    data = {
        "sampling": {"method": "grid"},
        "parameter": [{"name": "c", "target": "harvester_damping", "scales": [1.0]}],
        "road": {"road_class": "C", "speed": 20.0},
        "outputs": {"metrics": ["harvested_power_total_w", "rms_weighted_acceleration_m_s2"]},
    }
    spec = parse_spec(data, str(tmp_path / "sweep.toml"))
    assert spec.road.road_options == DEFAULTS
    row = evaluate_chunk(spec, 0)
    cli = _cli_json(capsys, ["random-road", *ROAD])
    for key in ("harvested_power_total_w", "rms_weighted_acceleration_m_s2"):
        assert row[key][0] == pytest.approx(cli[key], rel=1e-12, abs=0.0)


def test_options_read_the_same_from_python_toml_and_the_command_line():
    problems: list[str] = []
    toml = RoadOptions.from_table({"tracks": "identical", "band": [0.011, 2.83]}, "road", problems)
    assert problems == []
    python = RoadOptions(tracks="identical", band=(0.011, 2.83))
    assert toml == python
    assert python.cli_args() == [
        "--tracks",
        "identical",
        "--wheelbase-delay",
        "--band",
        "0.011,2.83",
    ]
    assert RoadOptions(wheelbase_delay=False).cli_args()[2] == "--no-wheelbase-delay"


def test_bad_options_are_reported_each(capsys):
    problems: list[str] = []
    table = {"tracks": "crossed", "wheelbase_delay": "yes", "band": [2.0, 1.0]}
    assert RoadOptions.from_table(table, "road", problems) is None
    assert [p.split(":")[0] for p in problems] == ["road"] * 3
    assert any('key "tracks": must be one of' in p for p in problems)
    assert any('key "wheelbase_delay": must be true or false' in p for p in problems)
    with pytest.raises(ValueError, match="tracks must be one of"):
        RoadOptions(tracks="crossed")


def test_the_spectrum_options_read_the_same_from_python_toml_and_the_command_line(tmp_path):
    """waviness and road_psd are road options like the others: one check for Python, the TOML
    [road] table (a relative road_psd next to the spec) and the command line."""
    n = np.geomspace(0.01, 10.0, 9)
    (tmp_path / "psd.csv").write_text(
        "wavenumber_cycles_per_m,psd_m3\n"
        + "".join(f"{a!r},{3e-4 * (a / 0.1) ** -2.2!r}\n" for a in n.tolist())
    )
    problems: list[str] = []
    spec_file = tmp_path / "sweep.toml"
    toml = RoadOptions.from_table({"road_psd": "psd.csv"}, "road", problems, spec_file)
    assert problems == [] and toml.road_psd == RoadSpectrum.from_file(tmp_path / "psd.csv")
    assert toml.shaped and not DEFAULTS.shaped
    assert RoadOptions(road_psd=tmp_path / "psd.csv") == toml
    parser = argparse.ArgumentParser()
    add_road_options(parser)
    args = RoadSpec.on(toml, None, 20.0).cli_args()
    assert args[:2] == ["--speed", "20"] and args[-2:] == ["--road-psd", str(tmp_path / "psd.csv")]
    assert road_spec_from(parser.parse_args(args)) == RoadSpec.on(toml, None, 20.0)
    wavy = RoadSpec("C", 20.0, waviness=2.5)
    assert road_spec_from(parser.parse_args(wavy.cli_args())) == wavy
    # The w = 2 law keeps its JSON form (and so a sweep's hash) without the spectrum keys.
    assert set(DEFAULTS.as_dict()) == {"tracks", "wheelbase_delay", "band"}
    assert wavy.as_dict()["waviness"] == 2.5
    bad = {"road_psd": "psd.csv", "waviness": 2.5}
    assert RoadOptions.from_table(bad, "road", problems, spec_file) is None
    assert "not both" in problems[-1]
    with pytest.raises(ValueError, match="waviness must be in"):
        RoadOptions(waviness=0.5)
    with pytest.raises(ValueError, match="unbounded variance"):
        RoadOptions(waviness=3.5)
    with pytest.raises(ValueError, match="not both"):
        RoadSpec("C", 20.0, road_psd=toml.road_psd)
