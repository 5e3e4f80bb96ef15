"""The drive figure: speed, harvested power (and state of charge, where there is one) over time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .style import grid, save


def plot_drive(
    t: np.ndarray,
    speed: np.ndarray,
    harvested_power: np.ndarray,
    path: str | Path,
    title: str,
    soc: np.ndarray | None = None,
) -> Path:
    """Speed [m/s] and total harvested power [W] (1 s means) over time t [s]; a third panel
    with the state of charge [1] when ``soc`` is given."""
    rows = 2 if soc is None else 3
    fig, axes = grid(rows, 1, (7.0, 1.8), title, sharex=True)
    axes[0, 0].plot(t, speed, lw=0.8)
    axes[0, 0].set_ylabel("speed (m/s)")
    # Instantaneous power varies at wheel-hop rates; 1 s means show the trend along the cycle.
    edges = np.arange(np.floor(t[0]), np.ceil(t[-1]) + 1.0)
    energy = np.r_[0.0, np.cumsum(np.diff(t) * 0.5 * (harvested_power[1:] + harvested_power[:-1]))]
    at_edges = np.interp(edges, t, energy)
    axes[1, 0].step(edges[1:], np.diff(at_edges) / np.diff(edges), where="pre", lw=0.8)
    axes[1, 0].set_ylabel("harvested (W, 1 s mean)")
    if soc is not None:
        axes[2, 0].plot(t, soc, lw=0.8)
        axes[2, 0].set_ylabel("state of charge")
    axes[-1, 0].set_xlabel("time (s)")
    return save(fig, path)
