"""`paper --out DIR` in hostile folders: no file the job did not write is ever overwritten or
deleted; non-empty foreign folders need --force; bad manifests are refused first."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from regen_suspension.cli import main
from regen_suspension.report import PaperConfig, run_paper
from regen_suspension.report.output_folder import (
    GENERATOR,
    MANIFEST,
    OutputFolder,
    OutputFolderError,
    sha256_of,
)

# What a (simulated) job writes, and what an earlier run of it left.
PLANNED = ("report.md", "report.html", "figures/fig02_modes.png", "data/claims.csv")
EARLIER = ("report.md", "data/old.csv")
FOREIGN = ("notes.txt", "figures/mine.png", "data/claims.csv", "report.html", "data/x.csv")
MANIFESTS = (
    "none",
    "valid",
    "pending",  # a run that died while writing: hashes unknown
    "bad json",
    "not a dict",
    "other generator",
    "old format",
    "absolute path",
    "escaping path",
    "unknown path",
    "manifest symlink",
    "listed file symlink",
    "listed folder symlink",
    "listed file edited",
)
BAD_MANIFESTS = set(MANIFESTS) - {"none", "valid", "pending"} - {"listed file edited"}


def tree(root: Path) -> dict[str, object]:
    """Every entry under ``root``: file -> bytes, symlink -> ('link', target), dir -> 'dir'."""
    out = {}
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.is_symlink():
            out[rel] = ("link", os.readlink(path))
        elif path.is_dir():
            out[rel] = "dir"
        else:
            out[rel] = path.read_bytes()
    return out


def make_folder(base: Path, manifest: str, foreign: set[str], link: bool):
    """The output folder ``base/out`` (and a folder ``base/outside`` that links point to);
    returns (folder, the foreign entries whose exact state must survive)."""
    out, outside = base / "out", base / "outside"
    for d in (out, outside):
        shutil.rmtree(d, ignore_errors=True)
        d.mkdir()
    (outside / "target.txt").write_text("outside, not ours")
    (outside / "fig02_modes.png").write_text("outside, not ours")
    files: dict[str, str | None] = {}
    if manifest not in ("none",):
        for rel in EARLIER:
            (out / rel).parent.mkdir(exist_ok=True)
            (out / rel).write_text("written by an earlier run")
            files[rel] = None if manifest == "pending" else sha256_of(out / rel)
    data = {"generator": GENERATOR, "format": 2, "complete": manifest != "pending", "files": files}
    if manifest == "listed file symlink":
        (out / "report.md").unlink()
        (out / "report.md").symlink_to(outside / "target.txt")
    if manifest == "listed folder symlink":
        (out / "figures").symlink_to(outside, target_is_directory=True)
        files["figures/fig02_modes.png"] = sha256_of(outside / "fig02_modes.png")
    changes = {
        "other generator": {"generator": "someone else"},
        "old format": {"format": 1},
        "absolute path": {"files": {str(outside / "target.txt"): None}, "complete": False},
        "escaping path": {"files": {"../outside/target.txt": None}, "complete": False},
        "unknown path": {"files": {"notes.txt": None}, "complete": False},
    }
    data |= changes.get(manifest, {})
    text = {"bad json": '{"generator": "regen-suspension paper", ', "not a dict": "[1, 2]"}
    if manifest == "manifest symlink":
        (outside / MANIFEST).write_text(json.dumps(data))
        (out / MANIFEST).symlink_to(outside / MANIFEST)
    elif manifest != "none":
        (out / MANIFEST).write_text(text.get(manifest, json.dumps(data)))
    if manifest == "listed file edited":
        (out / "report.md").write_text("edited by its owner since")
    for rel in foreign:
        (out / rel).parent.mkdir(exist_ok=True)
        if link and rel == "report.html":
            (out / rel).symlink_to(outside / "target.txt")
        else:
            (out / rel).write_text(f"foreign {rel}")
    ours = set() if manifest in BAD_MANIFESTS else set(EARLIER)
    keep = {k: v for k, v in tree(out).items() if k not in ours | {MANIFEST}}
    keep = {k: v for k, v in keep.items() if v != "dir"}
    if manifest in BAD_MANIFESTS or manifest == "listed file edited":
        keep = {k: v for k, v in tree(out).items() if v != "dir"}  # nothing may change at all
    return out, keep


def simulate_job(out: Path, force: bool) -> None:
    """What run_paper does with the folder, without the 10 s of computing."""
    folder = OutputFolder(out, force=force).open()
    paths = [out / rel for rel in PLANNED]
    folder.prepare(paths)
    for path in paths:
        path.parent.mkdir(exist_ok=True)
        path.write_text(f"new {path.name}")
    folder.finish(paths)


def expected_to_succeed(manifest: str, foreign: set[str], force: bool) -> bool:
    if manifest in BAD_MANIFESTS or manifest == "listed file edited":
        return False
    if manifest == "none" and foreign and not force:
        return False
    return not foreign & set(PLANNED)


@settings(
    max_examples=60,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    manifest=st.sampled_from(MANIFESTS),
    foreign=st.sets(st.sampled_from(FOREIGN), max_size=3),
    force=st.booleans(),
    link=st.booleans(),
)
def test_hostile_output_folders_never_lose_a_foreign_file(tmp_path, manifest, foreign, force, link):
    out, keep = make_folder(tmp_path, manifest, foreign, link)
    outside = tree(tmp_path / "outside")
    try:
        simulate_job(out, force)
        succeeded = True
    except OutputFolderError as err:
        succeeded = False
        assert str(out) in str(err)
    assert succeeded == expected_to_succeed(manifest, foreign, force), (manifest, foreign)
    after = tree(out)
    for rel, state in keep.items():  # every foreign entry exactly as it was
        assert after.get(rel) == state, rel
    assert tree(tmp_path / "outside") == outside
    if succeeded:
        listed = json.loads((out / MANIFEST).read_text())
        assert listed["complete"] and sorted(listed["files"]) == sorted(PLANNED)
        assert all(sha256_of(out / rel) == h for rel, h in listed["files"].items())
        assert not (out / "data/old.csv").exists()  # the earlier run's stale file is gone


def test_error_messages_say_what_is_wrong(tmp_path):
    out, _ = make_folder(tmp_path, "escaping path", set(), False)
    with pytest.raises(OutputFolderError, match=r"'\.\./outside/target\.txt', which is outside"):
        simulate_job(out, force=True)
    out, _ = make_folder(tmp_path, "listed file edited", set(), False)
    with pytest.raises(OutputFolderError, match="report.md changed since regen-suspension paper"):
        simulate_job(out, force=True)
    out, _ = make_folder(tmp_path, "none", {"report.html"}, False)
    with pytest.raises(OutputFolderError, match="report.html: not written by regen-suspension"):
        simulate_job(out, force=True)


# --- the real job ------------------------------------------------------------------------------

TINY = PaperConfig(
    omega=tuple(np.linspace(1.0, 60.0, 12)),
    damping_scales=(1.0,),
    sine_speeds=(30.0,),
    bump_speeds=(30.0,),
    duration=0.05,
)


def test_cli_needs_force_for_a_non_empty_folder_and_keeps_its_files(tmp_path, capsys):
    out = tmp_path / "thesis"
    out.mkdir()
    (out / "chapter1.tex").write_text("mine")
    assert main(["paper", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "regen-suspension paper: error:" in err and "is not empty (chapter1.tex" in err
    assert "--force" in err and [p.name for p in out.iterdir()] == ["chapter1.tex"]


@pytest.mark.slow  # two paper runs
def test_forced_run_writes_beside_foreign_files_and_never_over_them(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "chapter1.tex").write_text("mine")
    (out / "data").mkdir()
    (out / "data" / "measured.csv").write_text("mine too")
    first = run_paper(out, TINY, progress=False, workers=1, force=True)
    assert (out / "chapter1.tex").read_text() == "mine"
    assert (out / "data" / "measured.csv").read_text() == "mine too"
    # A re-run needs no --force (the folder holds our manifest; tests/test_paper.py checks
    # that it replaces our files), but a foreign file where the job writes one is refused,
    # after computing, before writing.
    manifest = json.loads((out / MANIFEST).read_text())
    del manifest["files"]["report.md"]
    (out / MANIFEST).write_text(json.dumps(manifest))
    (out / "report.md").write_text("my own report")
    with pytest.raises(OutputFolderError, match="report.md: not written by"):
        run_paper(out, TINY, progress=False, workers=1)
    assert (out / "report.md").read_text() == "my own report"
    assert all(p.exists() for p in first.files)  # nothing of ours was deleted either
