"""Column tables as CSV: named 1-D columns of equal length, the unit in each column's name.

The data behind every figure and report is written this way: a header row of column names
(``time_s``, ``heave_m``, ``input_power_1_w``, ...) and one row per sample. Numbers are
written with ``repr`` precision, so a file reads back to the same floats; integer columns (mode
numbers) as integers; text columns (mode labels, verdicts) as they are.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError


def _quote(text: str) -> str:
    """A CSV field (RFC 4180): quoted when it holds a comma, quote or line break."""
    if any(ch in text for ch in ',"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def _cells(name: str, values: np.ndarray) -> list[str]:
    if values.dtype.kind in "US":
        return [_quote(str(v)) for v in values]
    if values.dtype.kind == "c":
        raise InputError(f"column {name!r} is complex; write magnitudes or real parts")
    if values.dtype.kind not in "biuf":
        raise InputError(f"column {name!r} must hold numbers or text, got dtype {values.dtype}")
    if values.dtype.kind in "biu":  # integer columns (mode numbers, counts) stay integers
        return list(map(str, values.astype(np.int64).tolist()))
    return list(map(repr, values.astype(float).tolist()))


def write_csv(path: str | Path, columns: Mapping[str, ArrayLike]) -> Path:
    """Write ``columns`` (name -> 1-D array of numbers or text, equal lengths) to ``path``."""
    if not columns:
        raise InputError("a table needs at least one column")
    arrays = {name: np.asarray(values) for name, values in columns.items()}
    shapes = {name: a.shape for name, a in arrays.items()}
    if (
        len(set(shapes.values())) != 1
        or next(iter(shapes.values())) == ()
        or any(a.ndim != 1 for a in arrays.values())
    ):
        raise InputError(f"columns must be 1-D of equal length, got shapes {shapes}")
    cells = [_cells(name, a) for name, a in arrays.items()]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Joined by hand: several times faster than csv.writer for large numeric tables.
    lines = [",".join(_quote(name) for name in arrays)]
    lines += [",".join(row) for row in zip(*cells, strict=True)]
    path.write_text("\r\n".join(lines) + "\r\n", encoding="utf-8", newline="")
    return path


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read a table written by :func:`write_csv`: name -> float array (text columns as str)."""
    with Path(path).open(newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise InputError(f"{path}: empty file, expected a header row")
        rows = [row for row in reader if row]
    bad = [i + 2 for i, row in enumerate(rows) if len(row) != len(header)]
    if bad:
        raise InputError(f"{path}, line {bad[0]}: expected {len(header)} fields")
    table = {}
    for i, name in enumerate(header):
        column = [row[i] for row in rows]
        try:
            table[name] = np.array(column, dtype=float)
        except ValueError:
            table[name] = np.array(column, dtype=str)
    return table
