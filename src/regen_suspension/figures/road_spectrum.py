"""Log-log displacement PSD of road tracks over the ISO 8608 class bands."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..roads.profiles import ISO8608_BAND, ISO8608_N0
from ..roads.spectrum import TrackSpectrum, class_bounds
from .style import save

# Tracks drawn one by one up to this count; more (every long section of a CRG) are drawn
# thin and light so the class bands stay readable.
_DISTINCT_TRACKS = 8


def plot_road_spectra(spectra: Sequence[TrackSpectrum], path: str | Path, title: str) -> Path:
    """Welch PSD of each track, its fitted ISO 8608 line, the class bands A-H (w = 2)."""
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    n_lo = min(ISO8608_BAND[0], min(s.n[0] for s in spectra))
    n_hi = max(s.n[-1] for s in spectra)
    n = np.geomspace(n_lo, n_hi, 200)
    law = (n / ISO8608_N0) ** -2.0
    for i, (letter, (lower, upper)) in enumerate(class_bounds().items()):
        # Open-ended A and H drawn one class width (a factor of 4) beyond their bound.
        lower, upper = (upper / 4.0, upper) if lower == 0.0 else (lower, min(upper, 4.0 * lower))
        ax.fill_between(n, lower * law, upper * law, color="0.9" if i % 2 else "0.8", lw=0)
        ax.text(n[-1] / 1.3, 2.0 * lower * law[-1], letter, va="center", clip_on=True)
    distinct = len(spectra) <= _DISTINCT_TRACKS
    for s in spectra:
        style = {"lw": 1.0, "label": s.name} if distinct else {"lw": 0.3, "alpha": 0.1, "c": "C0"}
        (line,) = ax.loglog(s.n, s.psd, **style)
        fit_n = np.geomspace(*s.fit_band, 20)
        colour = line.get_color() if distinct else "C3"
        ax.loglog(fit_n, s.fitted(fit_n), "--", c=colour, lw=1.2 if distinct else 0.4)
    roughness = np.array([s.roughness_m3 for s in spectra])
    waviness = np.array([s.waviness for s in spectra])
    classes = sorted({s.iso8608_class for s in spectra})
    ax.set_title(
        f"{title}\n{len(spectra)} track(s): G_d(n0) {roughness.min():.3g} to "
        f"{roughness.max():.3g} m^3, w {waviness.min():.2f} to {waviness.max():.2f}, "
        f"class {', '.join(classes)}",
        fontsize=10,
    )
    ax.set_xlim(n[0], n[-1])
    values = np.concatenate([s.psd[s.psd > 0] for s in spectra])
    ax.set_ylim(max(values.min(), values.max() * 1e-9) / 3.0, values.max() * 3.0)
    ax.set_xlabel("spatial frequency n (cycles/m)")
    ax.set_ylabel("displacement PSD G_d (m^3)")
    ax.grid(True, which="both", lw=0.3)
    if distinct:
        ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    return save(fig, path)
