"""Figure of an optimised trade-off front beside a sweep's designs and Pareto points."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from .style import save


def plot_front(
    front: list[dict],
    x: tuple[str, str],
    y: tuple[str, str],
    path: Path,
    *,
    sweep: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    optimum: tuple[float, float] | None = None,
    title: str = "",
) -> Path:
    """Front points (x value, y value) joined in order; ``sweep`` = (x, y, Pareto mask) of a
    sweep's designs; ``optimum`` = (x, y) of the spec's optimum, marked with a star.

    x, y: (metric name, sense "min"/"max") of the constraint metric and the objective.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
    if sweep is not None:
        sx, sy, mask = sweep
        ax.scatter(sx[~mask], sy[~mask], s=4, c="0.75", label="sweep designs", rasterized=True)
        order = np.argsort(sx[mask])
        ax.plot(sx[mask][order], sy[mask][order], "s", ms=4, color="C1", label="sweep Pareto")
    fx = [p[x[0]] for p in front]
    fy = [p[y[0]] for p in front]
    ax.plot(fx, fy, "-o", ms=4, lw=1.2, color="C0", label="optimised front (IPOPT)")
    if optimum is not None:
        ax.plot(*optimum, "*", ms=14, color="C3", label="optimum of the spec")
    ax.set_xlabel(f"{x[0]} ({x[1]})")
    ax.set_ylabel(f"{y[0]} ({y[1]})")
    ax.set_title(title or "epsilon-constraint front")
    ax.legend(loc="best", fontsize="small")
    ax.grid(True, alpha=0.3)
    return save(fig, path, dpi=150)
