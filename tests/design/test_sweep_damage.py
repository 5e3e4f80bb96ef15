"""Damaged sweep folders and oversized sweeps: resume ends in the complete, duplicate-free,
correct result or a clear error; a sweep that cannot fit is refused before it starts."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from regen_suspension.cli import main
from regen_suspension.design.sweep import budget
from regen_suspension.design.sweep.evaluate import evaluate_chunk, result_schema
from regen_suspension.design.sweep.execute import run_sweep
from regen_suspension.design.sweep.sampling import _grid_values, _unit_cube
from regen_suspension.design.sweep.spec import Parameter, load_spec
from regen_suspension.design.sweep.store import (
    CHECKSUM_KEY,
    CHUNK_KEY,
    IDS_KEY,
    ResultStoreError,
    data_checksum,
    part_name,
    read_results,
)

SPEC = """
[sampling]
method = "{method}"
samples = {samples}
seed = 3

[[parameter]]
name = "front_c"
target = "harvester_damping"
axle = "front"
scale = [0.25, 1.75]

[[parameter]]
name = "road"
target = "road_class"
values = ["B", "C"]

[road]
speed = 20.0
tracks = "independent"
wheelbase_delay = false

[outputs]
metrics = ["natural_frequencies_hz", "harvested_power_total_w"]
chunk_size = {chunk}
"""
N_CHUNKS = 5


def write_spec(folder: Path, samples: int = 40, chunk: int = 8, method: str = "lhs") -> Path:
    path = folder / "sweep.toml"
    path.write_text(SPEC.format(samples=samples, chunk=chunk, method=method))
    return path


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A complete run (40 designs in 5 chunks): its spec path, folder and results."""
    folder = tmp_path_factory.mktemp("clean")
    spec_path = write_spec(folder)
    out = folder / "sweep.parquet"
    run_sweep(load_spec(spec_path), out, progress=False, threads=1)
    return spec_path, out, read_results(out)


def copy_of(clean, tmp_path: Path) -> Path:
    out = tmp_path / "sweep.parquet"
    shutil.copytree(clean[1], out)
    return out


def resume(spec_path: Path, out: Path, capsys) -> tuple[int, str]:
    code = main(["sweep", str(spec_path), "--out", str(out), "--no-progress"])
    return code, capsys.readouterr().err


def assert_complete(out: Path, reference) -> None:
    table = read_results(out)
    ids = table.column("design_id").to_pylist()
    assert ids == list(range(reference.num_rows))  # every design once
    assert table.equals(reference)  # bitwise the clean run's numbers
    assert pq.read_table(out).num_rows == reference.num_rows  # also for dataset readers


# --- the three cases found by fuzzing, reproduced -------------------------------------------


def test_part_records_chunk_design_ids_and_checksum(clean):
    _, out, _ = clean
    table = pq.read_table(out / part_name(2))
    meta = table.schema.metadata
    assert meta[CHUNK_KEY] == b"2" and meta[IDS_KEY] == b"16-23"
    assert meta[CHECKSUM_KEY] == data_checksum(table).encode()
    # The checksum covers every value: one changed number changes it.
    values = table.column("natural_frequency_1_hz").to_pylist()
    values[3] = values[3] * (1 + 2**-52)
    changed = table.set_column(
        table.schema.get_field_index("natural_frequency_1_hz"),
        "natural_frequency_1_hz",
        [values],
    )
    assert data_checksum(changed) != data_checksum(table)


def test_truncated_part_is_named_and_recomputed(clean, tmp_path, capsys):
    out = copy_of(clean, tmp_path)
    part = out / part_name(1)
    part.write_bytes(part.read_bytes()[:1000])
    # Reading the folder says which part is damaged and what to do.
    with pytest.raises(ResultStoreError, match=r"part-000001\.parquet: unreadable.*rerun"):
        read_results(out)
    code, err = resume(clean[0], out, capsys)
    assert code == 0
    assert "part-000001.parquet: unreadable" in err and "computing chunk 1 again" in err
    assert_complete(out, clean[2])


def test_flipped_byte_in_a_data_page_is_caught_by_the_checksum(clean, tmp_path, capsys):
    out = copy_of(clean, tmp_path)
    part = out / part_name(3)
    original = part.read_bytes()
    good = pq.read_table(part)
    column = pq.ParquetFile(part).metadata.row_group(0).column(3)  # natural_frequency_1_hz
    assert column.path_in_schema == "natural_frequency_1_hz"
    # Find a bit flip inside the column's data that Parquet itself reads without complaint.
    for offset in range(column.data_page_offset, column.data_page_offset + 200):
        data = bytearray(original)
        data[offset] ^= 0x01
        part.write_bytes(bytes(data))
        try:
            silent = not pq.read_table(part).equals(good)
        except Exception:  # Parquet itself detects this flip: try the next
            continue
        if silent:
            break
    else:
        pytest.fail("no silently accepted flip found")
    code, err = resume(clean[0], out, capsys)
    assert code == 0
    assert "part-000003.parquet: its data do not match its SHA-256 checksum" in err
    assert_complete(out, clean[2])


def test_flipped_digit_in_the_footer_copy_of_the_checksum_is_damage(clean, tmp_path, capsys):
    """Parquet keeps the keys twice: in the footer and in the Arrow schema (the copy read and
    checked); a changed footer copy is damage as well."""
    out = copy_of(clean, tmp_path)
    part = out / part_name(4)
    original = part.read_bytes()
    checksum = pq.read_table(part).schema.metadata[CHECKSUM_KEY]
    assert original.count(checksum) == 1  # the footer's copy (the schema's is base64)
    at = original.index(checksum)
    digit = b"1" if original[at : at + 1] != b"1" else b"2"
    part.write_bytes(original[:at] + digit + original[at + 1 :])
    assert pq.read_table(part).schema.metadata[CHECKSUM_KEY] == checksum  # read copy intact
    code, err = resume(clean[0], out, capsys)
    assert code == 0
    assert "part-000004.parquet: its footer's copy of regen_suspension.sha256 differs" in err
    assert_complete(out, clean[2])


def test_copied_part_is_recomputed_without_duplicates(clean, tmp_path, capsys):
    out = copy_of(clean, tmp_path)
    shutil.copy(out / part_name(1), out / part_name(2))
    code, err = resume(clean[0], out, capsys)
    assert code == 0
    assert "part-000002.parquet: records regen_suspension.chunk 1, expected 2" in err
    assert_complete(out, clean[2])


def test_foreign_files_are_refused_not_mixed_in_or_deleted(clean, tmp_path, capsys):
    out = copy_of(clean, tmp_path)
    shutil.copy(out / part_name(1), out / "part-000099.parquet")  # beyond the 5 chunks
    (out / "notes.txt").write_text("mine")
    code, err = resume(clean[0], out, capsys)
    assert code == 2
    assert "notes.txt, part-000099.parquet: not part-files of this sweep" in err
    assert (out / "notes.txt").read_text() == "mine" and (out / "part-000099.parquet").exists()
    # Hidden names are skipped by dataset readers, so they may stay.
    (out / "notes.txt").rename(out / ".notes.txt")
    (out / "part-000099.parquet").unlink()
    assert resume(clean[0], out, capsys)[0] == 0
    assert_complete(out, clean[2])


def test_a_non_empty_folder_without_manifest_is_not_written_into(clean, tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("mine")
    code, err = resume(clean[0], out, capsys)
    assert code == 2 and "not empty (thesis.tex) and not a sweep results folder" in err
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]


# --- property test: any damage ends complete and correct, or in a clear error ----------------

PARTS = st.integers(0, N_CHUNKS - 1)
DAMAGE = st.one_of(
    st.tuples(st.just("truncate"), PARTS, st.floats(0.0, 0.99)),
    st.tuples(st.just("flip"), PARTS, st.floats(0.0, 0.999), st.integers(0, 7)),
    st.tuples(st.just("copy"), PARTS, PARTS),
    st.tuples(st.just("delete"), PARTS),
    st.tuples(
        st.just("garbage"),
        st.sampled_from(["notes.txt", "part-000007.parquet", "part-1.parquet", "data"]),
    ),
    st.tuples(st.just("hidden"), st.sampled_from([".DS_Store", "_SUCCESS", ".part-x.tmp"])),
)


def damage(out: Path, action: tuple) -> str | None:
    """Apply one damage; returns the name of a foreign entry it created (or None)."""
    kind = action[0]
    if kind in ("truncate", "flip", "copy", "delete"):
        part = out / part_name(action[1])
        if not part.is_file():
            return None
        if kind == "truncate":
            data = part.read_bytes()
            part.write_bytes(data[: int(action[2] * len(data))])
        elif kind == "flip":
            data = bytearray(part.read_bytes())
            data[int(action[2] * len(data))] ^= 1 << action[3]
            part.write_bytes(bytes(data))
        elif kind == "copy" and action[1] != action[2]:
            shutil.copy(part, out / part_name(action[2]))
        elif kind == "delete":
            part.unlink()
        return None
    name = action[1]
    if name == "data":
        (out / name).mkdir(exist_ok=True)
    else:
        (out / name).write_bytes(b"not a part-file")
    return name if kind == "garbage" else None


@pytest.mark.slow  # hypothesis: many damaged sweeps
@settings(
    max_examples=25,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(actions=st.lists(DAMAGE, min_size=1, max_size=4))
def test_any_damage_ends_complete_and_correct_or_in_a_clear_error(clean, tmp_path, actions):
    spec_path, _, reference = clean
    out = tmp_path / "damaged.parquet"
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(clean[1], out)
    foreign = {name for a in actions if (name := damage(out, a)) is not None}
    spec = load_spec(spec_path)
    if foreign:
        with pytest.raises(ResultStoreError) as err:
            run_sweep(spec, out, progress=False, threads=1)
        assert "not part-files of this sweep" in str(err.value)
        assert all(name in str(err.value) for name in foreign)
        assert all((out / name).exists() for name in foreign)  # nothing deleted
        return
    summary = run_sweep(spec, out, progress=False, threads=1)
    assert set(summary.damaged) <= set(range(N_CHUNKS))
    assert_complete(out, reference)
    again = run_sweep(spec, out, progress=False, threads=1)  # and now nothing is left to do
    assert (again.computed, again.damaged) == (0, {})


# --- sweeps that could never finish ----------------------------------------------------------


@pytest.fixture
def small_machine(monkeypatch):
    """16 GiB of memory and 10 GiB of free disk, whatever this machine has."""
    monkeypatch.setattr(budget, "physical_memory", lambda: 16 * budget.GIB)
    monkeypatch.setattr(budget, "free_disk", lambda folder: (10 * budget.GIB, Path("/disk")))


def test_a_billion_samples_are_refused_up_front(tmp_path, capsys, small_machine):
    spec_path = write_spec(tmp_path, samples=10**9, chunk=1000)
    out = tmp_path / "big.parquet"
    code, err = resume(spec_path, out, capsys)
    assert code == 2
    assert "the sweep has 1000000000 designs (1000000000 still to compute)" in err
    assert "GiB of memory, more than the 16.0 GiB this machine has" in err
    assert "could never finish" in err and "Traceback" not in err
    assert not out.exists()  # refused before anything was written


def test_a_billion_grid_designs_are_refused_for_their_disk(tmp_path, capsys, small_machine):
    text = SPEC.format(samples=1, chunk=10000, method="grid").replace("samples = 1\nseed = 3\n", "")
    text = text.replace("scale = [0.25, 1.75]", "scale = [0.25, 1.75]\npoints = 500000000")
    spec_path = tmp_path / "grid.toml"
    spec_path.write_text(text)
    code, err = resume(spec_path, tmp_path / "grid.parquet", capsys)
    assert code == 2 and "the sweep has 1000000000 designs" in err
    assert "GiB of disk for its results, more than the 10.0 GiB free in /disk" in err


def test_memory_estimate_bounds_the_measured_peak(tmp_path):
    """The estimate, from probes of 16 and 64 designs, is an upper bound of the measured peak
    at the real size and not more than 1.5 times it."""
    spec = load_spec(write_spec(tmp_path, samples=100_000, chunk=600))
    cost = budget.chunk_cost(spec, evaluate_chunk, result_schema(spec))
    evaluate_chunk(spec, 0)  # the unit cube is cached before measuring one chunk
    measured, columns = budget._traced_peak(lambda: evaluate_chunk(spec, 0))
    assert measured <= cost.evaluation <= 1.5 * measured
    s = spec.sampling
    generated, _ = budget._traced_peak(lambda: _unit_cube.__wrapped__("lhs", 2, s.samples, 3))
    assert generated <= budget.sampler_bytes(spec) <= 1.5 * generated
    # Disk: an upper bound of the part-file of a whole chunk (Parquet compresses the natural
    # frequencies, which harvester damping does not change), at most its uncompressed size
    # plus the footer.
    out = tmp_path / "one.parquet"
    run_sweep(replace(spec, sampling=replace(s, samples=600)), out, progress=False)
    written = (out / part_name(0)).stat().st_size
    assert written <= cost.part_file <= read_results(out).nbytes + 16 * 1024
    assert cost.rows_in_memory == read_results(out).nbytes


def test_a_one_off_allocation_in_the_small_probe_keeps_the_estimate_an_upper_bound(tmp_path):
    """A cache filled on first use inside the smaller probe flattens the line through the two
    probes (the estimate once fell short of the peak so, on an idle machine); the bound holds."""
    spec = load_spec(write_spec(tmp_path, samples=100_000, chunk=600))
    held = []

    def evaluator(probe, chunk):
        if probe.chunk_size == budget._PROBE_ROWS[0] and not held:
            held.append(np.ones(200_000))  # 1.6 MB, kept: a one-off, not per design
        return evaluate_chunk(probe, chunk)

    cost = budget.chunk_cost(spec, evaluator, result_schema(spec))
    evaluate_chunk(spec, 0)
    measured, _ = budget._traced_peak(lambda: evaluate_chunk(spec, 0))
    assert held and measured <= cost.evaluation <= 1.5 * measured


@pytest.mark.parametrize(
    "lo, hi, points",
    [(0.25, 1.75, 5), (24e3, 36e3, 7), (1.0, 1.0, 3), (0.1, 0.3, 1), (3e-7, 2e5, 97)],
)
def test_grid_levels_are_computed_per_design_and_bitwise_linspace(lo, hi, points):
    """A grid of 10^9 points must not build all its levels for every chunk."""
    p = Parameter("a", "x", (), "range", (lo, hi), None, points)
    index = np.arange(points)[::-1]
    assert np.array_equal(_grid_values(p, index), np.linspace(lo, hi, points)[index])
