"""The tutorial notebooks (docs/tutorials/) run top to bottom without an error, and are
stored without outputs (the docs build executes them; outputs in git would go stale)."""

from __future__ import annotations

import nbformat
import pytest
from conftest import REPO
from nbclient import NotebookClient

TUTORIALS = sorted((REPO / "docs" / "tutorials").glob("*.ipynb"))


def test_there_are_six_tutorials():
    assert len(TUTORIALS) >= 6


@pytest.mark.parametrize("path", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_is_stored_without_outputs(path):
    book = nbformat.read(path, as_version=4)
    stale = [i for i, c in enumerate(book.cells) if c.cell_type == "code" and c.outputs]
    assert not stale, f"{path.name}: cells {stale} carry outputs"


@pytest.mark.slow
@pytest.mark.parametrize("path", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs(path):
    book = nbformat.read(path, as_version=4)
    client = NotebookClient(
        book, timeout=300, kernel_name="python3", resources={"metadata": {"path": path.parent}}
    )
    client.execute()  # raises CellExecutionError, naming the cell, on the first failure
