"""The paper job on a reduced case: files, CSV data, claims, Table 1, clean re-runs."""

import json
import math
import re

import numpy as np
import pytest

from regen_suspension.report import PaperConfig, run_paper
from regen_suspension.report.output_folder import GENERATOR, MANIFEST, sha256_of
from regen_suspension.report.paper_values import TABLE_1
from regen_suspension.tables import read_csv

# Fewer frequencies, damping cases and speeds, shorter runs; the same code path.
REDUCED = PaperConfig(
    omega=tuple(np.concatenate([np.linspace(0.5, 20, 80), np.linspace(45, 65, 60)])),
    damping_scales=(0.5, 1.0),
    sine_speeds=(30.0, 50.0),
    bump_speeds=(30.0, 70.0),
    duration=0.3,
)
CLAIMS = {
    "symmetric-modes-only",
    "right-side-moves-right-more",
    "collection-ratio-near-one",
    "bump-share-by-speed",
    "bump-energy-grows-with-speed",
    "sine-power-peaks-at-50",
    "rear-wheel-delay",
    "bump-hit-units-dominate",
}


# Left in the folder by an earlier run (listed in its manifest) and by the user (not listed).
STALE = ("data/spectra_symmetric_025pct.csv", "figures/fig99_old.png")
USER_FILE = "notes.txt"


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    for relative in STALE:
        (out / relative).parent.mkdir(parents=True, exist_ok=True)
        (out / relative).write_text("old")
    (out / USER_FILE).write_text("mine")
    files = {relative: sha256_of(out / relative) for relative in STALE}
    manifest = {"generator": GENERATOR, "format": 2, "complete": True, "files": files}
    (out / MANIFEST).write_text(json.dumps(manifest))
    return run_paper(out, REDUCED, progress=False, workers=2)


def test_every_figure_and_data_file_is_written(job):
    folder = job.folder
    figures = sorted(p.name for p in (folder / "figures").glob("*.png"))
    numbers = sorted(int(re.match(r"fig(\d+)_", n).group(1)) for n in figures)
    assert numbers == list(range(2, 16))
    for path in job.files:
        assert path.exists() and path.stat().st_size > 0, path
    manifest = json.loads((folder / MANIFEST).read_text())
    assert sorted(manifest["files"]) == sorted(p.relative_to(folder).as_posix() for p in job.files)
    for pattern in ("symmetric", "right"):
        for pct in (50, 100):
            table = read_csv(folder / f"data/spectra_{pattern}_{pct:03d}pct.csv")
            np.testing.assert_allclose(table["omega_rad_s"], REDUCED.omega)
            assert np.all(np.isfinite(table["harvested_power_total_w"]))
    run = read_csv(folder / "data/bump_units13_v30.csv")
    assert run["time_s"].size == 601 and run["time_s"][-1] == pytest.approx(0.3)
    assert not run["road_2_m"].any() and run["road_1_m"].max() == pytest.approx(0.2, rel=1e-3)


def test_report_states_every_claim_with_a_verdict(job):
    assert {c.key for c in job.claims} == CLAIMS
    table = read_csv(job.folder / "data/claims.csv")
    assert set(table["claim"]) == CLAIMS
    assert set(table["verdict"]) <= {"confirmed", "refuted"}
    md = job.report_md.read_text(encoding="utf-8")
    for claim in job.claims:
        assert claim.statement in md
        assert f"{claim.statement} — {claim.verdict.upper()}" in md
    # Claims that do not depend on the reduced grid or durations come out as in the full run.
    verdicts = {c.key: c.verdict for c in job.claims}
    assert verdicts["symmetric-modes-only"] == "confirmed"
    assert verdicts["right-side-moves-right-more"] == "confirmed"
    assert verdicts["rear-wheel-delay"] == "confirmed"


def test_table1_side_by_side_with_the_paper(job):
    table = read_csv(job.folder / "data/table1_modes.csv")
    np.testing.assert_array_equal(table["paper_f_hz"], [m.f_hz for m in TABLE_1])
    # Our frequencies agree with the printed ones to about their last printed digit.
    np.testing.assert_allclose(table["f_hz"], table["paper_f_hz"], rtol=0, atol=1e-4)
    np.testing.assert_allclose(table["omega_rad_s"], 2 * math.pi * table["f_hz"], rtol=1e-12)
    assert list(table["symmetry"]) == [m.symmetry for m in TABLE_1]
    md = job.report_md.read_text(encoding="utf-8")
    for m in TABLE_1:
        assert f"| {m.f_hz:.4f} |" in md
    assert "swapped" in md  # the mode 2 / mode 3 front-rear labels


def test_html_is_self_contained(job):
    page = job.report_html.read_text(encoding="utf-8")
    images = re.findall(r'<img src="([^"]{0,40})', page)
    assert len(images) == 14 and all(src.startswith("data:image/png;base64,") for src in images)
    assert "http" not in page.split("<body>")[1].split("Data:")[0]


def test_ledgers_are_reported_and_balance(job):
    table = read_csv(job.folder / "data/energy_ledgers.csv")
    assert table["run"].size == 4
    # Powers are integrated by the trapezoidal rule: an O((w dt)^2) residual, w dt = 0.025 at
    # V = 50 m/s (beta = 1 rad/m), so (w dt)^2 / 12 = 5e-5 bounds it.
    assert np.all(np.abs(table["relative_residual"]) < 5e-5)
    assert "Energy ledgers" in job.report_md.read_text(encoding="utf-8")


def test_rerun_replaces_its_own_files_and_keeps_others(job):
    assert not any((job.folder / p).exists() for p in STALE)
    assert (job.folder / USER_FILE).read_text() == "mine"
    manifest = json.loads((job.folder / MANIFEST).read_text())
    listed = manifest["files"]
    assert USER_FILE not in listed and not set(STALE) & set(listed)
    assert manifest["complete"] and all(
        sha256_of(job.folder / rel) == digest for rel, digest in listed.items()
    )


def test_bad_manifest_and_output_path(tmp_path):
    manifest = {"generator": GENERATOR, "format": 2, "complete": False, "files": {"../x": None}}
    (tmp_path / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match="outside the folder"):
        run_paper(tmp_path, REDUCED, progress=False)
    target = tmp_path / "file"
    target.write_text("")
    with pytest.raises(ValueError, match="not a folder"):
        run_paper(target, REDUCED, progress=False)


def test_cli_passes_options_and_rejects_bad_ones(tmp_path, monkeypatch, capsys, job):
    from regen_suspension.cli import main
    from regen_suspension.report import paper

    seen = {}

    def fake_run_paper(out, progress, workers, force):
        seen.update(out=out, progress=progress, workers=workers, force=force)
        return job

    monkeypatch.setattr(paper, "run_paper", fake_run_paper)
    assert main(["paper", "--out", str(tmp_path), "--jobs", "1", "--no-progress"]) == 0
    assert seen == {"out": tmp_path, "progress": False, "workers": 1, "force": False}
    assert main(["paper", "--out", str(tmp_path), "--force", "--no-progress"]) == 0
    assert seen["force"] is True
    out = capsys.readouterr().out
    assert "report.html" in out and "symmetric-modes-only: confirmed" in out
    assert main(["paper", "--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err


def test_claims_take_unit_numbers_from_the_roads_run(job):
    from regen_suspension.report.claims import _partner, _units_reached

    assert all(_units_reached(r) == (1, 3) for r in job.results.bump_runs)
    assert all(_units_reached(r) == (1, 3) for r in job.results.sine_runs)  # y < 0: right
    assert [_partner(job.results, i) for i in (1, 2, 3, 4)] == [2, 1, 4, 3]
    # The claims read the job's results; the extra spectra are computed by the job itself.
    assert job.results.lossless_spectra is not None and job.results.sine_steady is not None


def test_integer_columns_are_written_as_integers(job):
    lines = (job.folder / "data/table1_modes.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in lines[1:]] == [str(i) for i in range(1, 8)]


# --- the report tells the truth where it is read (issue 21) ----------------------------------


def _section(md: str, heading: str) -> str:
    start = md.index(f"## {heading}")
    return md[start : md.find("\n## ", start + 1)]


def _captions(md: str) -> dict[int, str]:
    found = re.findall(r"^\*Fig\. (\d+): (.*)\*$", md, flags=re.MULTILINE)
    return {int(number): text for number, text in found}


def test_claims_summary_has_a_verdict_per_model_and_an_overall_one(job):
    from regen_suspension.report.validity import RUN_CLAIMS

    full = {c.key: c for c in job.full_claims}
    assert set(full) == {*RUN_CLAIMS, "sine-power-peaks-at-50"}
    summary = _section(job.report_md.read_text(encoding="utf-8"), "Claims: summary")
    rows = [line.split(" | ") for line in summary.splitlines() if re.match(r"\| \d+ \|", line)]
    assert len(rows) == len(job.claims)
    assert "| linear model | full vehicle | overall | evidence |" in summary
    for claim, row in zip(job.claims, rows, strict=True):
        linear, full_vehicle, overall = row[2], row[3], row[4]
        assert linear == claim.verdict.upper()
        if claim.key in full:
            assert full_vehicle == full[claim.key].verdict.upper()
            if full[claim.key].verdict == "refuted":
                assert overall == "REFUTED"
        else:
            assert overall.endswith("(linear model only)")


def test_overall_verdict_never_confirms_what_the_full_vehicle_refutes():
    from regen_suspension.report.claims import Check, Claim
    from regen_suspension.report.validity import evidence, overall_verdict

    def claim(passed):
        check = Check("energy strictly increasing with speed", passed, "7.22e3, 7.54e3, 6.44e3 J")
        return Claim("k", "s", "statement", (check,))

    yes, no = claim(True), claim(False)
    assert overall_verdict(yes, no) == "refuted"
    assert overall_verdict(no, no) == "refuted"
    assert overall_verdict(yes, yes) == "confirmed"
    assert overall_verdict(no, yes).startswith("refuted by the linear model")
    assert overall_verdict(yes, None) == "confirmed (linear model only)"
    # The evidence of a refuted claim gives its numbers and says the criterion is not met.
    assert (
        evidence(no) == "7.22e3, 7.54e3, 6.44e3 J — so NOT: energy strictly increasing with speed"
    )
    assert evidence(yes) == "7.22e3, 7.54e3, 6.44e3 J"


def test_contact_amplitude_closed_form():
    from types import SimpleNamespace

    from regen_suspension.full_vehicle.validity import contact_amplitude

    static = SimpleNamespace(tire_load=np.array([1000.0, 2000.0]))
    per_m = np.array([[100.0, 100.0j], [0.0, 400.0], [0.0, 0.0]])
    np.testing.assert_array_equal(contact_amplitude(static, per_m), [10.0, 5.0, np.inf])


def test_contact_amplitude_is_where_the_least_tire_load_reaches_zero(job):
    """At H = H_max(w) the harmonic command's least tire load is zero at the critical tire."""
    from regen_suspension.full_vehicle.static import static_state
    from regen_suspension.full_vehicle.validity import harmonic_min_tire_load
    from regen_suspension.linear.harmonic import tire_load_amplitude

    static = static_state(job.results.model)
    for pattern, specs in job.results.spectra.items():
        table = read_csv(job.folder / f"data/contact_amplitude_{pattern}.csv")
        for s in specs:
            h_max = table[f"max_road_amplitude_{round(100 * s.damping_scale):03d}pct_m"]
            per_m = tire_load_amplitude(s.model, s.response) / s.height
            least = harmonic_min_tire_load(static, h_max[:, None] * per_m).min(axis=1)
            np.testing.assert_allclose(least, 0.0, atol=1e-9 * static.tire_load.max())
            assert np.all(h_max > 0)


def test_every_figure_caption_states_where_the_linear_model_holds(job):
    md = job.report_md.read_text(encoding="utf-8")
    captions = _captions(md)
    for number in range(3, 10):
        assert "H_max(ω)" in captions[number] and "H = 0.2 m" in captions[number], number
    runs = {10: job.results.sine_runs, 12: job.results.bump_runs}
    for number in range(10, 16):
        caption = captions[number]
        assert "dashed: full vehicle" in caption and "Validity:" in caption, number
        linear = runs[10 if number < 12 else 12]
        least = min(float(r.validity.min_tire_load_n.min()) for r in linear)
        if least < 0:
            assert f"up to {-least / 1e3:.3g} kN" in caption and "NOT within" in caption
    # The section with the verdicts comes before the time histories, not after them.
    assert md.index("## Where the linear model holds") < md.index("## Time histories")
    order = "units 1 front right, 2 front left, 3 rear right, 4 rear left"
    assert order in _section(md, "Where the linear model holds")


def _png_height(path) -> int:
    return int.from_bytes(path.read_bytes()[20:24], "big")  # IHDR: width, height


def test_round_off_roll_is_said_in_the_caption_not_drawn(job):
    caption = _captions(job.report_md.read_text(encoding="utf-8"))[3]
    assert "roll θX is zero to round-off" in caption and "not drawn" in caption
    figures = job.folder / "figures"
    # Fig. 3: heave and pitch rows only; Fig. 6 (right-side road) keeps all three.
    assert _png_height(figures / "fig03_symmetric_body.png") < _png_height(
        figures / "fig06_right_body.png"
    )


def test_si_prefix():
    from regen_suspension.figures.spectra import si_prefix

    assert si_prefix(1.3e8) == (1e6, "M")
    assert si_prefix(999.0) == (1.0, "")
    assert si_prefix(2e-4) == (1e-6, "µ")
    assert si_prefix(0.0) == (1.0, "")
