"""Shared look of the analysis figures: panel grids with fixed margins, labels, saving.

Margins are fixed in inches instead of computed by ``tight_layout``: the figures have many
panels, and the layout pass costs as much as drawing them.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

DPI = 100  # enough to read the figures; keeps the paper job fast
ZERO_RTOL = 1e-10
"""A signal whose largest value is below this fraction of its reference signal's is round-off
(e.g. roll under a symmetric road, ~1e-14 of pitch): it is not drawn; the caption says so."""
# Margins [in]: left (room for y labels), right, bottom (x labels), top (title), and the gaps
# between panels.
_LEFT, _RIGHT, _BOTTOM, _TOP, _WGAP, _HGAP = 0.75, 0.15, 0.5, 0.55, 0.75, 0.5
_TITLE_LINE = 0.22  # [in] more top margin per further line of the title
_TICKS = 4  # largest number of major tick intervals on a panel's value axis


def grid(
    rows: int, cols: int, panel_size: tuple[float, float], title: str, sharex=False
) -> tuple[plt.Figure, np.ndarray]:
    """A rows x cols grid of panels of ``panel_size`` (width, height) [in] under ``title``."""
    w, h = panel_size
    top = _TOP + _TITLE_LINE * title.count("\n")
    width = _LEFT + _RIGHT + cols * w + (cols - 1) * _WGAP
    height = _BOTTOM + top + rows * h + (rows - 1) * _HGAP
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), squeeze=False, sharex=sharex)
    fig.subplots_adjust(
        left=_LEFT / width,
        right=1 - _RIGHT / width,
        bottom=_BOTTOM / height,
        top=1 - top / height,
        wspace=_WGAP / w,
        hspace=_HGAP / h,
    )
    fig.suptitle(title, y=1 - 0.15 / height, va="top")
    for ax in axes.flat:  # a few ticks suffice on small panels, and each costs drawing time
        ax.yaxis.set_major_locator(MaxNLocator(nbins=_TICKS))
        ax.xaxis.set_major_locator(MaxNLocator(nbins=_TICKS + 1))
    return fig, axes


def save(fig: plt.Figure, path: str | Path, dpi: int = DPI) -> Path:
    """Write ``fig`` as PNG to ``path`` (folders created) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def panel_label(ax: plt.Axes, index: int) -> None:
    """'a)', 'b)', ... in the top-left corner, as the paper labels its panels."""
    ax.text(0.01, 0.97, f"{chr(ord('a') + index)})", transform=ax.transAxes, va="top", ha="left")
