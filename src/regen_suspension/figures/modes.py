"""Mode-shape figure in the manner of the paper's Fig. 2."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..linear.modes import Modes
from ..model import VehicleModel
from .style import save

_SIDE_LEVELS = (0.0, 2.2)  # base level of the right and of the left side


def plot_modes(model: VehicleModel, modes: Modes, path: Path) -> Path:
    """One panel per mode: side view of each vehicle side (front on the left, as the paper).

    Each side has two levels: unsprung masses (squares) and the body line above them; dotted:
    static position; markers and solid line: the mass-normalised mode shape (phi^T M phi = 1,
    displacements in m/sqrt(kg)) scaled so that its largest vertical displacement is 0.4 of
    the level spacing; each panel states that largest displacement. The horizontal axis is
    the distance behind the front-most unit [m].
    """
    units = model.vehicle.units
    x = np.array([u.x for u in units])
    sides = [
        ("right", np.array([u.y < 0 for u in units])),
        ("left", np.array([u.y >= 0 for u in units])),
    ]
    n = len(modes.omega)
    cols = 4
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.axis("off")
            continue
        phi = modes.shapes[:, i]
        Z = model.body_point_matrix @ phi
        z = phi[3:]
        largest = max(np.abs(Z).max(), np.abs(z).max())
        scale = 0.4 / largest
        for base, (label, on) in zip(_SIDE_LEVELS, sides, strict=True):
            order = np.argsort(-x[on])
            xs = x.max() - x[on][order]  # distance behind the front, front on the left
            for level in (base, base + 1):
                ax.plot(xs, np.full_like(xs, level), "k:", lw=0.7)
            ax.plot(xs, base + 1 + scale * Z[on][order], "-o", ms=3, label=f"body, {label}")
            ax.plot(xs, base + scale * z[on][order], "s", ms=4, label=f"unsprung, {label}")
        ax.set_title(
            f"mode {i + 1}: {modes.frequencies_hz[i]:.4f} Hz ({modes.symmetry[i]})\n"
            f"{modes.motion[i]}",
            fontsize=8,
        )
        gap = (_SIDE_LEVELS[0] + 1 + _SIDE_LEVELS[1]) / 2  # between the sides
        ax.text(
            0.5,
            gap,
            f"largest displacement {largest:.3g} m/√kg (mass-normalised)",
            transform=ax.get_yaxis_transform(),
            ha="center",
            va="center",
            fontsize=6,
        )
        ax.set_xlabel("distance behind the front-most axle (m)", fontsize=7)
        ax.set_yticks(
            [lvl + d for lvl in _SIDE_LEVELS for d in (0, 1)],
            ["unspr. R", "body R", "unspr. L", "body L"],
            fontsize=6,
        )
        ax.tick_params(labelsize=7)
    fig.suptitle(f"Natural modes of {model.vehicle.name}")
    fig.tight_layout()
    return save(fig, path, dpi=120)
