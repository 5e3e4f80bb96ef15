from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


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
