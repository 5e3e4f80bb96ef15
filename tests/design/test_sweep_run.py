"""Running sweeps: batched metrics against the per-design reference, chunking independence,
Parquet store and resume (also after SIGKILL), Dask = in-process bitwise, Pareto fronts."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from regen_suspension.cli import main
from regen_suspension.design.sweep.designs import design_batch
from regen_suspension.design.sweep.evaluate import (
    evaluate_chunk,
    evaluate_designs,
    natural_frequencies_hz,
)
from regen_suspension.design.sweep.execute import MissingDependency, require, run_sweep
from regen_suspension.design.sweep.pareto import best_designs, pareto_mask, summary_table
from regen_suspension.design.sweep.sampling import design_columns
from regen_suspension.design.sweep.spec import load_spec, parse_spec
from regen_suspension.design.sweep.store import ResultStore, ResultStoreError, read_results
from regen_suspension.linear.modes import natural_modes
from regen_suspension.model import VehicleModel
from regen_suspension.random_road import RoadSpec, random_road_response, tolerances
from regen_suspension.random_road import batch as random_road_batch
from regen_suspension.random_road.batch import RoadOptions, random_road_metrics
from regen_suspension.ride_control.active import LqrWeights, compare_lqr
from regen_suspension.roads.shaping import RoadSpectrum

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# Independent tracks without the wheelbase delay: the batched fast path for every design.
NO_DELAY = {"tracks": "independent", "wheelbase_delay": False}

SPEC_TEXT = """
[sampling]
method = "lhs"
samples = {samples}
seed = 5

[[parameter]]
name = "front_c"
target = "harvester_damping"
axle = "front"
scale = [0.25, 1.75]

[[parameter]]
name = "rear_k"
target = "spring_stiffness"
axle = "rear"
range = [24000.0, 36000.0]

[[parameter]]
name = "speed"
target = "speed"
range = [10.0, 35.0]

[[parameter]]
name = "road"
target = "road_class"
values = ["B", "C", "D"]

[road]
tracks = "independent"
wheelbase_delay = false

[outputs]
metrics = ["natural_frequencies_hz", "harvested_power_total_w", "harvested_power_w",
           "rms_weighted_acceleration_m_s2", "rms_tire_load_n"]
chunk_size = {chunk}
"""


def write_spec(folder: Path, samples: int = 120, chunk: int = 10) -> Path:
    path = folder / "sweep.toml"
    path.write_text(SPEC_TEXT.format(samples=samples, chunk=chunk))
    return path


def columns_of(table) -> dict[str, np.ndarray]:
    return {name: table.column(name).to_numpy() for name in table.column_names}


# --- the numbers -----------------------------------------------------------------------------


def _small_batch(n: int = 6):
    data = {
        "sampling": {"method": "lhs", "samples": n, "seed": 11},
        "parameter": [
            {"name": "c", "target": "harvester_damping", "scale": [0.2, 2.0]},
            {"name": "kf", "target": "spring_stiffness", "axle": "front", "scale": [0.6, 1.4]},
            {"name": "m", "target": "mass", "scale": [0.8, 1.3]},
            {"name": "v", "target": "speed", "range": [8.0, 40.0]},
            {"name": "x_rear", "target": "x", "axle": "rear", "range": [-1.8, -1.3]},
        ],
        "road": {"road_class": "D", "tracks": "independent", "wheelbase_delay": False},
        "outputs": {"metrics": ["harvested_power_total_w"]},
    }
    spec = parse_spec(data, "t.toml")
    return design_batch(spec, design_columns(spec, range(n)))


# A measured-like table smooth enough for real poles and zeros alone (a sharply peaked one
# gets resonant sections, whose modal batch solution agrees to ~1e-7 only).
_N = np.geomspace(0.01, 10.0, 16)
SMOOTH_TABLE = RoadSpectrum.from_table(_N, 3e-4 * (_N / 0.1) ** -2.3)


def _reference_fields(batch, options: RoadOptions) -> dict[str, np.ndarray]:
    out = {k: [] for k in random_road_batch.FIELDS}
    for i in range(len(batch)):
        spec = RoadSpec.on(options, batch.road_class[i], batch.speed[i])
        ref = random_road_response(VehicleModel(batch.vehicle(i)), spec).as_dict()
        for k in out:
            v = ref[k]
            out[k].append([v[d] for d in ("heave", "roll", "pitch")] if isinstance(v, dict) else v)
    return {k: np.array(v, dtype=float) for k, v in out.items()}


@pytest.mark.parametrize(
    "options",
    [
        RoadOptions(**NO_DELAY),  # white road velocity: travel and tire load unbounded (warp)
        RoadOptions(**NO_DELAY, band=(0.011, 2.83)),
        RoadOptions(tracks="identical", wheelbase_delay=False),
        RoadOptions(tracks="coherent", wheelbase_delay=False),
        RoadOptions(tracks="coherent", wheelbase_delay=False, waviness=2.5),
        RoadOptions(tracks="coherent", wheelbase_delay=False, road_psd=SMOOTH_TABLE),
    ],
    ids=["independent", "band", "identical", "coherent", "waviness", "table"],
)
def test_batched_random_road_equals_the_per_design_reference(options):
    batch = _small_batch()
    got = random_road_metrics(batch, options)
    ref = _reference_fields(batch, options)
    for key in random_road_batch.FIELDS:
        a, b = got[key], ref[key]
        assert np.array_equal(np.isinf(a), np.isinf(b)), key
        finite = np.isfinite(b)
        if not finite.any():
            continue
        # Compare second moments: a quantity that vanishes by symmetry (roll on identical
        # tracks) is rounding noise in both, so the tolerance is relative to the field's size.
        sq = (a[finite] ** 2, b[finite] ** 2) if key.startswith("rms") else (a[finite], b[finite])
        scale = np.max(np.abs(sq[1]))
        np.testing.assert_allclose(sq[0], sq[1], rtol=1e-9, atol=1e-12 * scale, err_msg=key)
    if options == RoadOptions(**NO_DELAY):
        assert np.all(np.isinf(got["rms_tire_load_n"]))


def test_ill_conditioned_designs_fall_back_to_the_reference(monkeypatch):
    batch = _small_batch(3)
    options = RoadOptions(**NO_DELAY, band=(0.02, 2.0))
    monkeypatch.setattr(tolerances, "MAX_CONDITION", 0.0)  # every design "defective"
    got = random_road_metrics(batch, options)
    ref = _reference_fields(batch, options)
    for key in random_road_batch.FIELDS:
        np.testing.assert_array_equal(got[key], ref[key], err_msg=key)


def test_natural_frequencies_match_scipy_eigh():
    batch = _small_batch()
    got = natural_frequencies_hz(batch)
    for i in range(len(batch)):
        expected = natural_modes(VehicleModel(batch.vehicle(i))).frequencies_hz
        np.testing.assert_allclose(got[i], expected, rtol=1e-12)
    spec = parse_spec(_one_design_spec(), "p.toml")
    paper = design_batch(spec, {"c": np.array([1.0])})
    # Table 1 of the paper (MODEL.md), 4-5 significant digits.
    table1 = [1.3274, 1.3414, 1.5682, 8.5404, 8.5560, 8.6366, 8.6450]
    np.testing.assert_allclose(natural_frequencies_hz(paper)[0], table1, rtol=6e-5)


def test_lqr_comparison_is_the_active_module_on_each_design():
    data = _one_design_spec()
    data["parameter"][0]["scales"] = [0.5, 1.0]
    data["parameter"].append(
        {"name": "kr", "target": "spring_stiffness", "axle": "rear", "scales": [1.0, 1.2]}
    )
    data["road"]["band"] = [0.011, 2.83]
    data["outputs"]["metrics"] = ["lqr_comparison"]
    data["lqr"] = {"travel": 100.0}
    spec = parse_spec(data, "lqr.toml")
    out = evaluate_chunk(spec, 0)
    weights = LqrWeights(travel=100.0)
    for i, k_scale in enumerate([1.0, 1.2, 1.0, 1.2]):  # grid: damping outer, springs inner
        vehicle = design_batch(spec, design_columns(spec, range(4))).vehicle(i)
        assert vehicle.units[2].spring_stiffness == 30000.0 * k_scale
        row = compare_lqr(
            VehicleModel(vehicle), RoadSpec("C", 20.0, band=(0.011, 2.83)), weights, ()
        )
        lqr = row["designs"][-1]
        expected = [
            lqr["rms_weighted_acceleration_m_s2"],
            max(lqr["rms_suspension_travel_m"]),
            max(lqr["rms_tire_load_n"]),
            lqr["actuator_power_total_w"],
            lqr["actuator_supplied_power_total_w"],
        ]
        got = [out[c][i] for c in spec.output_columns]
        np.testing.assert_allclose(got, expected, rtol=1e-12)


def _one_design_spec() -> dict:
    return {
        "sampling": {"method": "grid"},
        "parameter": [{"name": "c", "target": "harvester_damping", "scales": [1.0]}],
        "road": {"road_class": "C", "speed": 20.0},
        "outputs": {"metrics": ["natural_frequencies_hz"]},
    }


def test_a_design_does_not_depend_on_its_chunk(tmp_path):
    spec = load_spec(write_spec(tmp_path, samples=13, chunk=13))
    whole = evaluate_chunk(spec, 0)
    for size in (1, 4, 6):
        other = replace(spec, chunk_size=size)
        parts = [evaluate_chunk(other, c) for c in range(other.n_chunks)]
        for name, values in whole.items():
            joined = np.concatenate([p[name] for p in parts])
            assert joined.dtype == values.dtype
            assert np.array_equal(joined, values), (size, name)  # bitwise
    # The same holds for the batched metrics on a banded road (a bigger road model).
    batch = _small_batch(7)
    options = RoadOptions(**NO_DELAY, band=(0.011, 2.83))
    all_at_once = random_road_metrics(batch, options)
    one_by_one = [
        random_road_metrics(replace(batch, **_rows(batch, [i])), options) for i in range(7)
    ]
    for key, values in all_at_once.items():
        assert np.array_equal(np.concatenate([o[key] for o in one_by_one]), values), key


def _rows(batch, rows) -> dict:
    return {
        f: getattr(batch, f)[rows] for f in ("p", "load_share", "electrical", "speed", "road_class")
    }


# --- store, resume, Dask ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    """In-process run of the test sweep (120 designs, 12 chunks) and its results."""
    folder = tmp_path_factory.mktemp("reference")
    spec = load_spec(write_spec(folder))
    summary = run_sweep(spec, folder / "out.parquet", progress=False)
    return spec, summary, read_results(folder / "out.parquet")


def test_in_process_run_writes_every_design_once_and_resumes(reference_run, tmp_path):
    spec, summary, table = reference_run
    assert (summary.computed, summary.skipped) == (12, 0)
    assert table.column("design_id").to_pylist() == list(range(120))
    assert pq.read_table(summary.out).num_rows == 120  # the folder reads as one dataset
    meta = pq.read_schema(summary.out / "part-000003.parquet").metadata
    assert meta[b"regen_suspension.spec_hash"] == spec.hash.encode()
    assert set(table.column("road").to_pylist()) == {"B", "C", "D"}
    # One thread or several: the same numbers.
    one = run_sweep(spec, tmp_path / "one_thread.parquet", threads=1, progress=False)
    assert read_results(one.out).equals(table)
    again = run_sweep(spec, summary.out, progress=False)
    assert (again.computed, again.skipped) == (0, 12)
    assert read_results(summary.out).equals(table)
    # Another spec is refused, with the reason and the way out.
    changed = replace(spec, chunk_size=20)
    with pytest.raises(ResultStoreError, match="holds results of a different sweep"):
        run_sweep(changed, summary.out, progress=False)
    # Two runs cannot write one folder at the same time.
    with ResultStore(tmp_path / "busy", spec, table.schema):
        with pytest.raises(ResultStoreError, match="another sweep is writing"):
            ResultStore(tmp_path / "busy", spec, table.schema).__enter__()


@pytest.mark.slow  # starts a local Dask cluster of two worker processes (~15 s of CPU)
def test_local_dask_cluster_gives_identical_results(reference_run, tmp_path):
    spec, _, table = reference_run
    summary = run_sweep(spec, tmp_path / "dask.parquet", workers=2, progress=False)
    assert summary.computed == 12
    assert read_results(tmp_path / "dask.parquet").equals(table)  # bitwise, same schema


# Three sweeps of 12000 designs (~13 s of CPU). Resuming a folder with missing parts and
# leftover temporary files stays in the fast suite (tests/design/test_sweep_damage.py);
# this test adds a real SIGKILL of the writing process.
@pytest.mark.slow
def test_killed_sweep_resumes_to_exactly_the_complete_result(tmp_path):
    spec_path = write_spec(tmp_path, samples=3000, chunk=50)  # 60 chunks, ~1-2 s of work
    out = tmp_path / "killed.parquet"
    entry = "import sys; from regen_suspension.cli import main; sys.exit(main(sys.argv[1:]))"
    cmd = [sys.executable, "-c", entry, "sweep", str(spec_path)]
    cmd += ["--out", str(out), "--no-progress"]
    child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 45.0
    while len(list(out.glob("part-*.parquet"))) < 3:
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the sweep wrote no chunks"
        time.sleep(0.005)
    child.send_signal(signal.SIGKILL)
    child.wait()
    parts = sorted(out.glob("part-*.parquet"))
    assert 3 <= len(parts) < 60
    for part in parts:  # every visible chunk is complete
        assert pq.read_table(part).num_rows == 50
    assert main(["sweep", str(spec_path), "--out", str(out), "--no-progress"]) == 0
    resumed = read_results(out)
    assert not list(out.glob(".*.tmp"))
    # Exactly the complete result: every design once, the same numbers as one clean run.
    clean = run_sweep(load_spec(spec_path), tmp_path / "clean.parquet", progress=False)
    assert resumed.column("design_id").to_pylist() == list(range(3000))
    assert resumed.equals(read_results(clean.out))


# --- CLI -------------------------------------------------------------------------------------


def test_cli_says_which_extra_is_missing(tmp_path, capsys, monkeypatch):
    spec = write_spec(tmp_path, samples=4, chunk=2)
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if not installed
    assert main(["sweep", str(spec)]) == 2
    assert "needs the Python package 'pyarrow'" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["sweep", str(spec), "--workers", "2"]) == 2
    err = capsys.readouterr().err
    assert "pip install 'regen-suspension[sweep]'" in err


def test_cli_reports_bad_specs_and_options(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[sampling]\nmethod = "random"\n')
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "regen-suspension sweep: error:" in err and 'key "method": must be one of' in err
    assert "missing table [outputs]" in err
    spec = write_spec(tmp_path, samples=4, chunk=2)
    assert main(["sweep", str(spec), "--workers", "0"]) == 2
    assert "--workers: must be an integer >= 1" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--figure", str(tmp_path / "f.png")]) == 2
    assert "--figure needs [pareto] objectives" in capsys.readouterr().err
    with pytest.raises(MissingDependency, match=r"pip install 'regen-suspension\[sweep\]'"):
        require("no_such_module_for_sweeps", "this test")


def test_example_sweep_parses(examples_dir):
    spec = load_spec(examples_dir / "sweep.toml")
    assert len(spec.parameters) >= 2 and spec.pareto is not None
    assert {"rms_weighted_acceleration_m_s2", "harvested_power_total_w"} <= set(spec.metrics)
    assert spec.road.band is not None  # finite travel and tire loads on independent tracks


def test_cli_runs_pareto_summary_and_figure(tmp_path, capsys):
    text = (EXAMPLES / "sweep.toml").read_text()
    text = re.sub(r"(?m)^samples = \d+", "samples = 64", text)
    text = re.sub(r"(?m)^chunk_size = \d+", "chunk_size = 32", text)
    spec_path = tmp_path / "small.toml"
    spec_path.write_text(text)
    figure = tmp_path / "front.png"
    argv = ["sweep", str(spec_path), "--figure", str(figure), "--no-progress"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "64 designs in 2 chunks (2 computed, 0 already done)" in out
    assert "Pareto front:" in out and "best (max harvested_power_total_w)" in out
    assert figure.stat().st_size > 10_000
    table = read_results(spec_path.with_suffix(".parquet"))
    assert table.num_rows == 64


# --- Pareto ----------------------------------------------------------------------------------


def _brute_force_front(y: np.ndarray) -> np.ndarray:
    """Non-dominated rows of y (minimise every column), straight from the definition."""
    n = len(y)
    mask = np.zeros(n, dtype=bool)
    for i in range(n):
        if np.any(np.isnan(y[i])):
            continue
        others = y[~np.any(np.isnan(y), axis=1)]
        dominated = np.any(np.all(others <= y[i], axis=1) & np.any(others < y[i], axis=1))
        mask[i] = not dominated
    return mask


def test_pareto_front_matches_the_definition():
    rng = np.random.default_rng(3)
    for k in (2, 3):
        y = np.round(rng.random((300, k)), 1)  # coarse values: many ties and duplicates
        y[::37, 0] = np.nan
        cols = {f"o{j}": y[:, j] for j in range(k)}
        cols["o1"] = -cols["o1"]  # maximised objective
        objectives = [("o0", "min"), ("o1", "max")] + [(f"o{j}", "min") for j in range(2, k)]
        mask = pareto_mask(cols, objectives)
        assert np.array_equal(mask, _brute_force_front(y))
        assert 0 < mask.sum() < 300
    best = best_designs(cols, objectives)
    assert best[1]["row"] == int(np.nanargmax(cols["o1"]))
    assert best[0]["value"] == np.nanmin(cols["o0"])
    cols["design_id"] = np.arange(300) + 1000
    records = summary_table(cols, objectives, ["o2"])
    assert records[0]["design_id"] == 1000 + best[0]["row"]
    with pytest.raises(ValueError, match='sense must be "min" or "max"'):
        pareto_mask(cols, [("o0", "least"), ("o1", "max")])


def test_evaluate_designs_columns_follow_the_spec(reference_run):
    spec, _, table = reference_run
    cols = columns_of(table)
    assert list(table.column_names) == [
        "design_id",
        *[p.name for p in spec.parameters],
        *spec.output_columns,
    ]
    # harvested_power_w_max is the largest unit, and the total is their sum.
    per_unit = np.column_stack([cols[f"harvested_power_w_u{i}"] for i in range(1, 5)])
    np.testing.assert_array_equal(cols["harvested_power_w_max"], per_unit.max(axis=1))
    np.testing.assert_allclose(cols["harvested_power_total_w"], per_unit.sum(axis=1), rtol=1e-15)
    batch = design_batch(spec, design_columns(spec, range(3)))
    direct = evaluate_designs(spec, batch)
    for name in spec.output_columns:
        np.testing.assert_array_equal(direct[name], cols[name][:3])
