"""Pareto fronts over chosen objectives, and the best design per objective.

Objectives are result columns with a sense, "min" or "max". Design a dominates design b when
a is at least as good in every objective and strictly better in one; the front is the set of
designs no other design dominates (equal designs are all kept). Designs with a NaN objective
are never on the front.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ...errors import InputError

SENSES = ("min", "max")


def _as_minimisation(
    columns: Mapping[str, np.ndarray], objectives: Sequence[tuple[str, str]]
) -> np.ndarray:
    """(n, k) array of the objectives, signs flipped so that smaller is better in each."""
    if not objectives:
        raise InputError("need at least one objective")
    cols = []
    for name, sense in objectives:
        if sense not in SENSES:
            raise InputError(f'objective {name!r}: sense must be "min" or "max", got {sense!r}')
        if name not in columns:
            raise InputError(f"objective {name!r} is not a result column")
        values = np.asarray(columns[name], dtype=float)
        cols.append(values if sense == "min" else -values)
    return np.column_stack(cols)


def pareto_mask(
    columns: Mapping[str, np.ndarray], objectives: Sequence[tuple[str, str]]
) -> np.ndarray:
    """The designs on the Pareto front of ``objectives``.

    Parameters
    ----------
    columns : mapping of str to numpy.ndarray
        Result columns, one value per design.
    objectives : sequence of (str, str)
        (column, "min" or "max") pairs.

    Returns
    -------
    numpy.ndarray of bool
        True for each design no other design dominates.
    """
    y = _as_minimisation(columns, objectives)
    valid = np.flatnonzero(~np.any(np.isnan(y), axis=1))
    # In lexicographic order no design can be dominated by a later one, so one pass that
    # checks each design against the front found so far is exact.
    order = valid[np.lexsort(y[valid].T[::-1])]
    mask = np.zeros(len(y), dtype=bool)
    front = np.empty((0, y.shape[1]))
    for i in order:
        row = y[i]
        if len(front) and np.any(np.all(front <= row, axis=1) & np.any(front < row, axis=1)):
            continue
        mask[i] = True
        front = np.vstack([front, row])
    return mask


def best_designs(
    columns: Mapping[str, np.ndarray], objectives: Sequence[tuple[str, str]]
) -> list[dict]:
    """For each objective, the design that is best in it.

    Ties go to the lowest row (i.e. the lowest design_id in a sorted table); NaNs are skipped.

    Parameters
    ----------
    columns : mapping of str to numpy.ndarray
        Result columns, one value per design.
    objectives : sequence of (str, str)
        (column, "min" or "max") pairs.

    Returns
    -------
    list of dict
        Per objective: ``objective``, ``sense``, ``row``, ``value``.
    """
    y = _as_minimisation(columns, objectives)
    out = []
    for k, (name, sense) in enumerate(objectives):
        if np.all(np.isnan(y[:, k])):
            raise InputError(f"objective {name!r} is NaN for every design")
        row = int(np.nanargmin(y[:, k]))
        out.append(
            {"objective": name, "sense": sense, "row": row, "value": float(columns[name][row])}
        )
    return out


def summary_table(
    columns: Mapping[str, np.ndarray],
    objectives: Sequence[tuple[str, str]],
    parameters: Sequence[str],
) -> list[dict]:
    """One record per objective: its best design's id, parameters and every objective value."""
    records = []
    for best in best_designs(columns, objectives):
        row = best["row"]
        record = {"best_in": f"{best['sense']} {best['objective']}"}
        record["design_id"] = int(columns["design_id"][row])
        record |= {p: _plain(columns[p][row]) for p in parameters}
        record |= {name: float(columns[name][row]) for name, _ in objectives}
        records.append(record)
    return records


def _plain(value):
    return value.item() if isinstance(value, np.generic) else value
