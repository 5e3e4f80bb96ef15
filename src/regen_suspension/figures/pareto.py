"""Pareto-front figure of a sweep: every design, the front highlighted, best designs marked."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..errors import InputError
from .style import save


def plot_pareto(
    columns: Mapping[str, np.ndarray],
    objectives: Sequence[tuple[str, str]],
    mask: np.ndarray,
    path: Path,
    *,
    title: str = "",
) -> Path:
    """Scatter of the first two objectives (all designs grey, front in colour, joined in order).

    With three or more objectives the front points are coloured by the third; the other
    objectives still decide which designs are on the front.
    """
    if len(objectives) < 2:
        raise InputError("a Pareto figure needs at least 2 objectives")
    (nx, sx), (ny, sy) = objectives[:2]
    x, y = (np.asarray(columns[n], dtype=float) for n in (nx, ny))
    fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
    ax.scatter(x[~mask], y[~mask], s=4, c="0.75", label="dominated", rasterized=True)
    front = np.flatnonzero(mask)
    if len(objectives) >= 3:
        nz = objectives[2][0]
        points = ax.scatter(
            x[front], y[front], s=14, c=columns[nz][front], cmap="viridis", label="Pareto front"
        )
        fig.colorbar(points, ax=ax, label=f"{nz} ({objectives[2][1]})")
    else:
        order = front[np.argsort(x[front])]
        ax.plot(x[order], y[order], "-o", ms=3, lw=1, color="C0", label="Pareto front")
    for name, sense in objectives[:2]:
        values = np.asarray(columns[name], dtype=float)
        i = int(np.nanargmin(values) if sense == "min" else np.nanargmax(values))
        ax.plot(x[i], y[i], "*", ms=12, color="C3")
        ax.annotate(f"best {name}", (x[i], y[i]), textcoords="offset points", xytext=(6, 6))
    ax.set_xlabel(f"{nx} ({sx})")
    ax.set_ylabel(f"{ny} ({sy})")
    summary = f"Pareto front: {int(mask.sum())} of {len(mask)} designs"
    ax.set_title(f"{title}: {summary}" if title else summary)
    ax.legend(loc="best", fontsize="small")
    ax.grid(True, alpha=0.3)
    return save(fig, path, dpi=150)
