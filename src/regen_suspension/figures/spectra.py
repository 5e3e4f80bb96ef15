"""Frequency-spectrum figures in the layout of the paper's Figs. 3-9.

Each function takes one :class:`~regen_suspension.linear.spectra.Spectra` per damping case (same
road
pattern and frequencies) and draws one curve per case.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..errors import InputError
from ..linear.spectra import ANGULAR_SUFFIXES, LINEAR_SUFFIXES, Spectra
from .style import ZERO_RTOL, grid, panel_label, save, zero_note

_KIND_TITLES = ("displacement", "velocity", "acceleration")
_LINEAR = ("m", "m/s", "m/s$^2$")
_ANGULAR = ("rad", "rad/s", "rad/s$^2$")


def _case_label(s: Spectra) -> str:
    return f"{100 * s.damping_scale:g} % C"


def _x_label(s: Spectra) -> str:
    return f"$\\omega = \\beta V$ (rad/s), $\\beta$ = {s.wavenumber:g} rad/m"


def _grid(rows: int, cols: int, title: str) -> tuple[plt.Figure, np.ndarray]:
    return grid(rows, cols, (3.4, 1.9), title)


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


def _derivative_rows(axes_row, spectra, keys, symbol, units, reference=None) -> None:
    """One row: the displacement, velocity, acceleration columns ``keys``, per unit H.

    reference: (keys, symbol) of a row this one is compared with; a signal below ZERO_RTOL
    of it over every case is round-off and is named instead of plotted."""
    for k, ax in enumerate(axes_row):
        peak = max(float(np.max(s.columns()[keys[k]])) for s in spectra)
        name = f"${_derivative(symbol, k)}$"
        if reference is not None:
            ref_keys, ref_symbol = reference
            scale = max(float(np.max(s.columns()[ref_keys[k]])) for s in spectra)
            if peak <= ZERO_RTOL * scale:
                zero_note(ax, name, peak / scale, f"${_derivative(ref_symbol, k)}$")
                ax.set_title(f"${symbol}$: {_KIND_TITLES[k]}", fontsize=9)
                continue
        for s in spectra:
            ax.plot(s.omega, s.columns()[keys[k]] / s.height, lw=1.0, label=_case_label(s))
        ax.set_ylabel(f"|{name}| ({units[k]} per m)", fontsize=8)
        ax.set_title(f"${symbol}$: {_KIND_TITLES[k]}", fontsize=9)


def plot_body_spectra(spectra: Sequence[Spectra], path: str | Path, title: str) -> Path:
    """Figs. 3 / 6: rows heave z, roll theta_X, pitch theta_Y; columns d, v, a."""
    fig, axes = _grid(3, 3, title)
    rows = (
        ("heave", "z", _LINEAR, LINEAR_SUFFIXES),
        ("roll", "\\theta_X", _ANGULAR, ANGULAR_SUFFIXES),
        ("pitch", "\\theta_Y", _ANGULAR, ANGULAR_SUFFIXES),
    )
    keys = {name: [f"{name}_{x}" for x in suffix] for name, _, _, suffix in rows}
    # Roll and pitch are judged against each other: under a symmetric road roll is round-off.
    against = {"roll": (keys["pitch"], rows[2][1]), "pitch": (keys["roll"], rows[1][1])}
    for r, (name, symbol, units, _) in enumerate(rows):
        _derivative_rows(axes[r], spectra, keys[name], symbol, units, against.get(name))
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
    spectra: Sequence[Spectra], path: str | Path, title: str, zoom: float = 15.0
) -> Path:
    """Figs. 5 / 9: mean road input power, mean collected power (totals over the units, per
    H^2, with a zoom on omega <= ``zoom`` rad/s) and the collection ratio."""
    fig, axes = _grid(1, 3, title)
    panels = (
        ("input_power_total_w", "road input $\\langle P\\rangle$ (W per m$^2$)"),
        ("harvested_power_total_w", "collected $\\langle \\hat{P}\\rangle$ (W per m$^2$)"),
    )
    for ax, (key, label) in zip(axes[0, :2], panels, strict=True):
        inset = ax.inset_axes([0.64, 0.5, 0.33, 0.38])
        for s in spectra:
            y = s.columns()[key] / s.height**2
            ax.plot(s.omega, y, lw=1.0, label=_case_label(s))
            low = s.omega <= zoom
            inset.plot(s.omega[low], y[low], lw=0.8)
        inset.set_title(f"$\\omega \\leq$ {zoom:g} rad/s", fontsize=6)
        inset.tick_params(labelsize=6)
        inset.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
        inset.yaxis.get_offset_text().set_fontsize(6)
        ax.set_ylabel(label, fontsize=8)
        ax.set_title(label.split(" (")[0], fontsize=9)
    ax = axes[0, 2]
    for s in spectra:
        ax.plot(s.omega, s.powers.collection_ratio, lw=1.0, label=_case_label(s))
    ax.set_ylabel(
        "collection ratio $\\langle \\hat{P}\\rangle / \\langle P\\rangle$ (-)", fontsize=8
    )
    ax.set_title("energy collection ratio", fontsize=9)
    return _finish(fig, axes, spectra, path, legend=2)
