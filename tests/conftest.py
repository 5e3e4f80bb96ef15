"""Fixtures shared by the whole suite: the examples folder, one symbolic derivation per
topology per session, and the generated code of the topologies the package does not ship.

The slow work of the suite is SymPy derivation (seconds to a minute per topology) and builds
(gcc, FMU); tests share each of them through the session fixtures here instead of redoing it.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# Topologies that tests need but the package does not ship (the property tests draw 3..8 units;
# the hardware and CLI tests use 5).
UNSHIPPED_TOPOLOGIES = (3, 5, 7, 8)


@pytest.fixture(scope="session")
def examples_dir() -> Path:
    return REPO / "examples"


HARVESTER_KINDS = ("damper", "electrical", "inductance", "rotary")
"""Every harvester kind a vehicle file accepts (electrical with and without inductance)."""


def harvester_kind_vehicle(kind: str):
    """A four-unit vehicle whose harvesters are all of ``kind`` (of HARVESTER_KINDS)."""
    from regen_suspension.design.load_resistance import with_harvesters
    from regen_suspension.vehicle import load_vehicle, paper_vehicle

    if kind == "rotary":
        return load_vehicle(REPO / "examples" / "rotary_sedan.toml")
    if kind == "damper":
        return paper_vehicle()
    inductance = 0.01 if kind == "inductance" else None
    return with_harvesters(paper_vehicle(), 60.0, 4.0, 8.0, inductance)


@pytest.fixture(scope="session")
def gcc() -> str:
    """The path of gcc; the tests that build C code or FMUs are skipped, with this reason in
    the summary, on a machine without it."""
    path = shutil.which("gcc")
    if path is None:
        pytest.skip("gcc is not on PATH: the C-export and FMU build tests need it")
    return path


@pytest.fixture(scope="session")
def _derivations() -> dict:
    """n -> DerivedModel(n), filled on first use (the instances cache their own terms)."""
    return {}


def _shared(derivations: dict):
    from regen_suspension.derivation.equations import DerivedModel

    def derived(n: int):
        if n not in derivations:
            derivations[n] = DerivedModel(n)
        return derivations[n]

    return derived


def _patch_derivations(mp: pytest.MonkeyPatch, derivations: dict):
    """Let the code generator and the energy-flow proofs build their models through the
    session's derivations (DerivedModel is immutable: sharing it changes no result)."""
    from regen_suspension.derivation import codegen, energy_flow

    derived = _shared(derivations)
    mp.setattr(codegen, "DerivedModel", derived)
    mp.setattr(energy_flow, "DerivedModel", derived)
    return derived


@pytest.fixture
def derived_model(_derivations, monkeypatch):
    """``derived_model(n)``: the session's one DerivedModel(n).

    While the test runs, ``codegen.generate`` and ``energy_flow`` use the same instances, so
    the derivation of a topology happens once per session whichever test needs it first. Not
    for tests that change the derivation's inputs (their model must be derived afresh).
    """
    return _patch_derivations(monkeypatch, _derivations)


@pytest.fixture(scope="session")
def generated_topologies(tmp_path_factory, _derivations) -> Path:
    """A folder with the generated modules of :data:`UNSHIPPED_TOPOLOGIES`, written once."""
    from regen_suspension.derivation.codegen import write_topology

    folder = tmp_path_factory.mktemp("generated")
    with pytest.MonkeyPatch.context() as mp:
        _patch_derivations(mp, _derivations)
        for n in UNSHIPPED_TOPOLOGIES:
            write_topology(n, folder)
    return folder


@pytest.fixture
def topology_cache(generated_topologies, tmp_path, monkeypatch) -> Path:
    """A fresh runtime cache folder (``$REGEN_SUSPENSION_CACHE``) holding the unshipped
    topologies, which the runtime then loads instead of asking for ``derive``."""
    from regen_suspension.model import CACHE_ENV

    folder = tmp_path / "cache"
    shutil.copytree(generated_topologies, folder)
    monkeypatch.setenv(CACHE_ENV, str(folder))
    return folder
