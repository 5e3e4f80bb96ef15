"""Frequency-spectrum figures in the layout of the paper's Figs. 3-9.

Each function takes one :class:`~regen_suspension.linear.spectra.Spectra` per damping case (same
road pattern and frequencies) and draws one curve per case. Frequency axes are logarithmic, so
that the body modes (1-10 rad/s) and the wheel-hop modes (about 55 rad/s) both get room.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import LogLocator

from ..errors import InputError
from ..linear.spectra import ANGULAR_SUFFIXES, LINEAR_SUFFIXES, Spectra
from .style import ZERO_RTOL, grid, panel_label, save

_KIND_TITLES = ("displacement", "velocity", "acceleration")
_LINEAR = ("m", "m/s", "m/s$^2$")
_ANGULAR = ("rad", "rad/s", "rad/s$^2$")


def _case_label(s: Spectra) -> str:
    return f"{100 * s.damping_scale:g} % C"


def _x_label(s: Spectra) -> str:
    return f"$\\omega = \\beta V$ (rad/s), $\\beta$ = {s.wavenumber:g} rad/m"


def _grid(rows: int, cols: int, title: str) -> tuple[plt.Figure, np.ndarray]:
    # One shared frequency axis: tick labels on the bottom row only (text costs most of the
    # drawing time), and one log scale for all panels.
    fig, axes = grid(rows, cols, (3.4, 1.9), title, sharex=True)
    axes.flat[0].set_xscale("log")
    axes.flat[0].xaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
    return fig, axes


def _finish(
    fig: plt.Figure, axes: np.ndarray, spectra: Sequence[Spectra], path, legend: int = 0
) -> Path:
    for i, ax in enumerate(axes.flat):
        ax.grid(True, lw=0.3)
        ax.tick_params(labelsize=8)
        panel_label(ax, i)
    for ax in axes[-1]:
        ax.set_xlabel(_x_label(spectra[0]), fontsize=8)
    axes.flat[legend].legend(fontsize=7, loc="lower right" if legend else "upper right")
    return save(fig, path)


def _derivative(symbol: str, k: int) -> str:
    """Mathtext of the k-th time derivative of ``symbol`` (a mathtext expression)."""
    if k == 0:
        return symbol
    if " " in symbol:  # a difference: primes on the bracket
        return f"({symbol}){chr(39) * k}"
    return f"\\{'d' * k}ot{{{symbol}}}"


def _derivative_rows(axes_row, spectra, keys, symbol, units) -> None:
    """One row: the displacement, velocity, acceleration columns ``keys``, per unit H."""
    for k, ax in enumerate(axes_row):
        name = f"${_derivative(symbol, k)}$"
        for s in spectra:
            ax.plot(s.omega, s.columns()[keys[k]] / s.height, lw=1.0, label=_case_label(s))
        ax.set_ylabel(f"|{name}| ({units[k]} per m)", fontsize=8)
        ax.set_title(f"${symbol}$: {_KIND_TITLES[k]}", fontsize=9)


_BODY_ROWS = (
    ("heave", "z", _LINEAR, LINEAR_SUFFIXES),
    ("roll", "\\theta_X", _ANGULAR, ANGULAR_SUFFIXES),
    ("pitch", "\\theta_Y", _ANGULAR, ANGULAR_SUFFIXES),
)
# Roll and pitch are judged against each other: under a symmetric road roll is round-off.
_COUNTERPART = {"roll": "pitch", "pitch": "roll"}


def round_off_rows(spectra: Sequence[Spectra]) -> dict[str, tuple[str, float]]:
    """Body rows that are zero to round-off over every case (and are not drawn): name ->
    (its counterpart, its largest value over the counterpart's, below ZERO_RTOL); roll and
    pitch are each other's counterparts."""
    out = {}
    for name, other in _COUNTERPART.items():
        peak, scale = (
            max(float(np.max(s.columns()[f"{row}_{ANGULAR_SUFFIXES[0]}"])) for s in spectra)
            for row in (name, other)
        )
        if peak <= ZERO_RTOL * scale:
            out[name] = (other, peak / scale)
    return out


def plot_body_spectra(spectra: Sequence[Spectra], path: str | Path, title: str) -> Path:
    """Figs. 3 / 6: rows heave z, roll theta_X, pitch theta_Y (less those that are zero to
    round-off, :func:`round_off_rows`); columns displacement, velocity, acceleration."""
    dropped = round_off_rows(spectra)
    rows = [row for row in _BODY_ROWS if row[0] not in dropped]
    fig, axes = _grid(len(rows), 3, title)
    for r, (name, symbol, units, suffixes) in enumerate(rows):
        keys = [f"{name}_{x}" for x in suffixes]
        _derivative_rows(axes[r], spectra, keys, symbol, units)
    return _finish(fig, axes, spectra, path)


def plot_unit_spectra(spectra: Sequence[Spectra], unit: int, path: str | Path, title: str) -> Path:
    """Figs. 4 / 7 / 8: unsprung mass z_l, body point Z_l and Z_l - z_l; columns d, v, a."""
    if not 1 <= unit <= spectra[0].n_units:
        raise InputError(f"unit {unit} out of range 1..{spectra[0].n_units}")
    fig, axes = _grid(3, 3, title)
    rows = (
        ("unsprung", f"z_{unit}"),
        ("body_point", f"Z_{unit}"),
        ("deflection", f"Z_{unit} - z_{unit}"),
    )
    for r, (name, symbol) in enumerate(rows):
        keys = [f"{name}_{unit}_{x}" for x in LINEAR_SUFFIXES]
        _derivative_rows(axes[r], spectra, keys, symbol, _LINEAR)
    return _finish(fig, axes, spectra, path)


def plot_power_spectra(
    spectra: Sequence[Spectra],
    path: str | Path,
    title: str,
    contact: Sequence[np.ndarray] | None = None,
    height: float | None = None,
) -> Path:
    """Figs. 5 / 9: a) mean road input power, b) mean collected power (totals over the units,
    per H^2, in W with the SI prefix that suits them), c) the collection ratio and, with
    ``contact`` (per case, the largest road amplitude [m] with every tire in contact at each
    frequency), d) that amplitude on a log axis with the road amplitude ``height`` [m] of the
    time histories marked."""
    fig, axes = _grid(2, 2, title)
    if contact is None:
        axes[1, 1].set_axis_off()
    powers = (
        ("input_power_total_w", "road input $\\langle P\\rangle$"),
        ("harvested_power_total_w", "collected $\\langle \\hat{P}\\rangle$"),
    )
    for ax, (key, label) in zip(axes.flat[:2], powers, strict=True):
        values = [s.columns()[key] / s.height**2 for s in spectra]
        factor, prefix = si_prefix(max(float(np.max(v)) for v in values))
        for s, v in zip(spectra, values, strict=True):
            ax.plot(s.omega, v / factor, lw=1.0, label=_case_label(s))
        ax.set_ylabel(f"{label} ({prefix}W per m² of H²)", fontsize=8)
        ax.set_title(label, fontsize=9)
    ax = axes[1, 0]
    for s in spectra:
        ax.plot(s.omega, s.powers.collection_ratio, lw=1.0, label=_case_label(s))
    ax.set_ylabel(
        "collection ratio $\\langle \\hat{P}\\rangle / \\langle P\\rangle$ (-)", fontsize=8
    )
    ax.set_title("energy collection ratio", fontsize=9)
    if contact is not None:
        ax = axes[1, 1]
        for s, amplitude in zip(spectra, contact, strict=True):
            ax.plot(s.omega, amplitude, lw=1.0, label=_case_label(s))
        if height is not None:
            ax.axhline(height, color="k", ls="--", lw=0.8)
            ax.text(
                0.98,
                height,
                f"H = {height:g} m",
                transform=ax.get_yaxis_transform(),
                ha="right",
                va="bottom",
                fontsize=7,
            )
        ax.set_yscale("log")
        ax.set_ylabel("largest road amplitude with\nevery tire in contact (m)", fontsize=8)
        ax.set_title("linear range: $H_{max}$", fontsize=9)
    return _finish(fig, axes, spectra, path, legend=2)


_PREFIXES = {-6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G", 12: "T"}


def si_prefix(peak: float) -> tuple[float, str]:
    """(factor, SI prefix) that puts ``peak`` between 1 and 1000, e.g. 1.3e8 -> (1e6, 'M')."""
    if not peak > 0.0:
        return 1.0, ""
    exponent = min(max(3 * int(np.floor(np.log10(peak) / 3)), -6), 12)
    return 10.0**exponent, _PREFIXES[exponent]
