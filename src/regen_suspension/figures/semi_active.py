"""Semi-active comparison figure: comfort, power, travel and tire load per case."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .style import grid, panel_label, save


def _grouped(ax, cases: Sequence[Mapping], key: str, scale: float, ylabel: str) -> None:
    """Bars per unit, one group per case."""
    n = len(cases[0][key])
    width = 0.8 / n
    x = np.arange(len(cases))
    for i in range(n):
        values = [c[key][i] * scale for c in cases]
        ax.bar(x + (i - (n - 1) / 2) * width, values, width, label=f"unit {i + 1}")
    ax.set_xticks(x, [c["name"] for c in cases], fontsize=8)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=2)


def plot_comparison(cases: Sequence[Mapping], path: Path, *, title: str = "") -> Path:
    """Four panels over the cases of
    :func:`regen_suspension.ride_control.semi_active.compare_semi_active`.

    a) Wk-weighted RMS heave acceleration [m/s^2]; b) mean harvested power, power the actuators
    must be supplied and the electronics overhead [W]; c) RMS suspension travel per unit [mm];
    d) RMS dynamic tire load per unit [N].
    """
    fig, axes = grid(2, 2, (4.2, 2.8), title)
    names = [c["name"] for c in cases]
    x = np.arange(len(cases))
    ax = axes[0, 0]
    ax.bar(x, [c["rms_weighted_acceleration_m_s2"] for c in cases], color="C0")
    ax.set_xticks(x, names, fontsize=8)
    ax.set_ylabel("Wk-weighted RMS heave acc. (m/s²)")
    panel_label(ax, 0)
    ax = axes[0, 1]
    for offset, key, label in (
        (-0.27, "harvested_power_total_w", "harvested"),
        (0.0, "actuator_supplied_power_total_w", "actuators supplied"),
        (0.27, "electronics_power_w", "electronics overhead"),
    ):
        ax.bar(x + offset, [c[key] for c in cases], 0.27, label=label)
    ax.set_xticks(x, names, fontsize=8)
    ax.set_ylabel("mean power (W)")
    ax.set_ylim(top=1.3 * ax.get_ylim()[1])  # room for the legend
    ax.legend(fontsize=7, ncol=3)
    panel_label(ax, 1)
    _grouped(axes[1, 0], cases, "rms_suspension_travel_m", 1e3, "RMS suspension travel (mm)")
    panel_label(axes[1, 0], 2)
    _grouped(axes[1, 1], cases, "rms_tire_load_n", 1.0, "RMS dynamic tire load (N)")
    panel_label(axes[1, 1], 3)
    return save(fig, path)
