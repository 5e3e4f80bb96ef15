"""Time-history figures in the layout of the paper's Figs. 10-15.

Each function takes one :class:`~regen_suspension.time_domain.runs.TimeRun` per case (usually per
speed). "Per case" figures put one column per run; "comparison" figures overlay the runs.
``full``: the same cases on the full vehicle (``NonlinearRun``, one per run), drawn dashed in
the colour of the linear curve, so that no linear time history is shown without it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..errors import InputError
from ..time_domain.runs import TimeRun
from .style import grid, panel_label, save


def event_end(runs: Sequence[TimeRun], fraction: float = 1e-3) -> float:
    """Time [s] after which every run's total collected power stays below ``fraction`` of its
    peak (the end of a bump's event), with a 10 % margin, at most the runs' duration."""
    ends = []
    for run in runs:
        total = run.harvested_power_w.sum(axis=1)
        active = np.flatnonzero(np.abs(total) > fraction * np.abs(total).max(initial=0.0))
        ends.append(run.t[active[-1]] if active.size else run.t[-1])
    return float(min(1.1 * max(ends), max(r.t[-1] for r in runs)))


def _zoom(axes: np.ndarray, runs: Sequence[TimeRun], zoom: bool) -> None:
    if zoom:
        end = event_end(runs)
        for ax in axes.flat:
            ax.set_xlim(0.0, end)


FULL_NOTE = "solid: linear model, dashed: full vehicle"


def _pairs(runs: Sequence[TimeRun], full: Sequence | None) -> list[tuple]:
    """(linear run, full-vehicle run or None) per case."""
    if full is None:
        return [(run, None) for run in runs]
    if len(full) != len(runs):
        raise InputError(f"need one full-vehicle run per linear run, got {len(full)}/{len(runs)}")
    return list(zip(runs, full, strict=True))


def _plot(ax: plt.Axes, run, other, values, label: str) -> None:
    """``values(run)`` solid and, if ``other`` (the full vehicle) is given, dashed beside it."""
    (line,) = ax.plot(run.t, values(run), lw=0.9, label=label)
    if other is not None:
        ax.plot(other.t, values(other), lw=0.8, ls="--", color=line.get_color())


def _title(title: str, full) -> str:
    return title if full is None else f"{title}\n({FULL_NOTE})"


def _run_label(run: TimeRun) -> str:
    return run.label or f"V = {run.speed:g} m/s"


def _finish(fig: plt.Figure, axes: np.ndarray, path) -> Path:
    for i, ax in enumerate(axes.flat):
        ax.grid(True, lw=0.3)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7, loc="upper right")
        panel_label(ax, i)
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)", fontsize=8)
    return save(fig, path)


_BODY = ("$z$", "$\\theta_X$", "$\\theta_Y$")


def _grid(rows: int, cols: int, title: str) -> tuple[plt.Figure, np.ndarray]:
    width = 3.5 if cols > 1 else 7.0
    return grid(rows, cols, (width, 1.7), title, sharex="col")


def _check_units(runs: Sequence[TimeRun], units: Sequence[int]) -> None:
    n = runs[0].model.n_units
    bad = [u for u in units if not 1 <= u <= n]
    if bad:
        raise InputError(f"unit numbers {bad} out of range 1..{n}")


def plot_displacements(
    runs: Sequence[TimeRun],
    path: str | Path,
    title: str,
    units: Sequence[int] | None = None,
    body: bool = False,
    zoom: bool = False,
    full: Sequence | None = None,
) -> Path:
    """Figs. 10 / 12, one column per run: body points Z_l, unsprung masses z_l of ``units``
    (default all) and, with ``body``, the heave z, roll theta_X and pitch theta_Y. ``zoom``:
    time axis up to :func:`event_end` (a bump's event)."""
    units = tuple(range(1, runs[0].model.n_units + 1)) if units is None else tuple(units)
    _check_units(runs, units)
    rows = 5 if body else 2
    fig, axes = _grid(rows, len(runs), _title(title, full))
    for c, (run, other) in enumerate(_pairs(runs, full)):
        col = axes[:, c]
        for u in units:
            _plot(col[0], run, other, lambda r, u=u: r.body_points[:, u - 1], f"$Z_{u}$")
            _plot(col[1], run, other, lambda r, u=u: r.response.q[:, 2 + u], f"$z_{u}$")
        col[0].set_title(_run_label(run), fontsize=9)
        col[0].set_ylabel("body points $Z$ (m)", fontsize=8)
        col[1].set_ylabel("unsprung masses $z$ (m)", fontsize=8)
        if body:
            body_rows = zip(col[2:], range(3), _BODY, ("m", "rad", "rad"), strict=True)
            for ax, i, label, unit in body_rows:
                _plot(ax, run, other, lambda r, i=i: r.response.q[:, i], label)
                ax.set_ylabel(f"{label} ({unit})", fontsize=8)
    _zoom(axes, runs, zoom)
    return _finish(fig, axes, path)


def plot_body_motion(
    runs: Sequence[TimeRun],
    path: str | Path,
    title: str,
    zoom: bool = False,
    full: Sequence | None = None,
) -> Path:
    """Fig. 13: heave z at the mass centre, roll theta_X, pitch theta_Y; runs overlaid."""
    fig, axes = _grid(3, 1, _title(title, full))
    names = ("heave", "roll", "pitch")
    for ax, i, name, symbol, unit in zip(
        axes[:, 0], range(3), names, _BODY, ("m", "rad", "rad"), strict=True
    ):
        for run, other in _pairs(runs, full):
            _plot(ax, run, other, lambda r, i=i: r.response.q[:, i], _run_label(run))
        ax.set_ylabel(f"{name} {symbol} ({unit})", fontsize=8)
    _zoom(axes, runs, zoom)
    return _finish(fig, axes, path)


def plot_unit_powers(
    runs: Sequence[TimeRun],
    path: str | Path,
    title: str,
    zoom: bool = False,
    log_decades: float | None = None,
    full: Sequence | None = None,
) -> Path:
    """Fig. 14, one column per run: road input power per unit's wheel (paper split; the full
    vehicle's is the road's work rate on the tire) and power collected per harvester.
    ``log_decades``: collected power on a log axis spanning that many decades below its peak,
    so that small shares (units a bump misses) are visible."""
    fig, axes = _grid(2, len(runs), _title(title, full))
    for c, (run, other) in enumerate(_pairs(runs, full)):
        n = run.model.n_units
        for u in range(n):
            label = f"unit {u + 1}"
            _plot(axes[0, c], run, other, lambda r, u=u: r.input_power_w[:, u], label)
            _plot(axes[1, c], run, other, lambda r, u=u: r.harvested_power_w[:, u], label)
        axes[0, c].set_title(_run_label(run), fontsize=9)
        axes[0, c].set_ylabel("input power $P_l$ (W)", fontsize=8)
        axes[1, c].set_ylabel("collected power $\\hat{P}_l$ (W)", fontsize=8)
        if log_decades is not None:
            peak = float(run.harvested_power_w.max(initial=0.0))
            if peak > 0.0:
                axes[1, c].set_yscale("log")
                axes[1, c].set_ylim(peak * 10.0**-log_decades, 2.0 * peak)
    _zoom(axes, runs, zoom)
    return _finish(fig, axes, path)


def plot_total_powers(
    runs: Sequence[TimeRun],
    path: str | Path,
    title: str,
    zoom: bool = False,
    full: Sequence | None = None,
) -> Path:
    """Figs. 11 / 15: total road input power and total collected power; runs overlaid."""
    fig, axes = _grid(2, 1, _title(title, full))
    for run, other in _pairs(runs, full):
        label = _run_label(run)
        _plot(axes[0, 0], run, other, lambda r: r.input_power_w.sum(axis=1), label)
        _plot(axes[1, 0], run, other, lambda r: r.harvested_power_w.sum(axis=1), label)
    axes[0, 0].set_ylabel("total input power $P$ (W)", fontsize=8)
    axes[1, 0].set_ylabel("total collected power $\\hat{P}$ (W)", fontsize=8)
    _zoom(axes, runs, zoom)
    return _finish(fig, axes, path)
