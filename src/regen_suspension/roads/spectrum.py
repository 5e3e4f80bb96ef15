"""ISO 8608 spectra of road profiles: displacement PSD, fitted roughness and waviness, class.

A track is a profile sampled uniformly at spacing dx [m]. Its one-sided displacement PSD
G_d(n) [m^3 = m^2/(cycles/m)] over the spatial frequency n [cycles/m] is Welch's estimate:
Hann window, half-overlapping segments of 2 / 0.011 = 182 m (or the whole record if shorter),
each with its linear trend removed (so a residual slope does not leak into the
low frequencies). The ISO 8608 law G_d(n) = G_d(n0) (n/n0)^-w, n0 = 0.1 cycles/m, is fitted by
least squares in log-log to the PSD averaged in third-octave bands (centres n0 2^(k/3)), so
that every band counts once instead of the many high-frequency bins. The fit range is the ISO
band ``roads.ISO8608_BAND`` (0.011-2.83 cycles/m) cut to what the track resolves: from twice
the lowest Welch frequency (the window's leakage) to half the Nyquist frequency. A record
shorter than 2 / n0 = 20 m does not reach n0: G_d(n0) is then the fitted line extended below
the data.

The class is the ISO 8608 class whose range holds the fitted G_d(n0): class c spans a factor of
4 about its geometric mean ``roads.ISO8608_CLASSES[c]`` (e.g. C: 128e-6 to 512e-6 m^3), class A
reaching down to 0 and class H up without bound. ISO 8608 states the classes for w = 2; the
fitted w is reported beside the class so that a surface far from w = 2 shows as such.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from .. import errors
from ..errors import InputError
from .profiles import ISO8608_BAND, ISO8608_CLASSES, ISO8608_N0, SampledProfile

# A class spans a factor of 4 about its geometric mean: [mean / 2, 2 mean).
_CLASS_HALF_WIDTH = 2.0
# Welch segment length [m]: long enough that twice its lowest frequency is the ISO band's lower
# end; a shorter record is one segment, its variance tamed by the third-octave averaging.
_SEGMENT_LENGTH_M = 2.0 / ISO8608_BAND[0]
# Fewer third-octave bands than this is no line fit; fewer samples no spectrum.
_MIN_BANDS = 3
_MIN_SAMPLES = 64


def class_bounds() -> dict[str, tuple[float, float]]:
    """ISO 8608 class -> (lower, upper) bound of G_d(n0) [m^3]; A from 0, H to infinity."""
    letters = list(ISO8608_CLASSES)
    bounds = {}
    for i, c in enumerate(letters):
        mean = ISO8608_CLASSES[c]
        lower = 0.0 if i == 0 else mean / _CLASS_HALF_WIDTH
        upper = math.inf if i == len(letters) - 1 else mean * _CLASS_HALF_WIDTH
        bounds[c] = (lower, upper)
    return bounds


def iso8608_class(roughness_m3: float) -> str:
    """The ISO 8608 class whose range holds the roughness G_d(n0).

    Parameters
    ----------
    roughness_m3 : float
        G_d(n0) [m^3] > 0.

    Returns
    -------
    str
        "A".."H".
    """
    if not (math.isfinite(roughness_m3) and roughness_m3 > 0.0):
        raise InputError(f"roughness must be finite and > 0 [m^3], got {roughness_m3}")
    for c, (lower, upper) in class_bounds().items():
        if lower <= roughness_m3 < upper:
            return c
    raise AssertionError("the class ranges cover (0, inf)")


def displacement_psd(height: ArrayLike, dx: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Welch estimate of G_d: (n [cycles/m], G_d [m^3], segment length in samples).

    ``height`` [m] sampled every ``dx`` [m]; n = 0 is left out.
    """
    h = np.asarray(height, dtype=float)
    if h.ndim != 1 or h.size < _MIN_SAMPLES:
        raise InputError(f"needs at least {_MIN_SAMPLES} samples, got {h.size}")
    if not np.all(np.isfinite(h)):
        raise InputError("heights must be finite")
    if not (math.isfinite(dx) and dx > 0.0):
        raise InputError(f"sample spacing must be finite and > 0 [m], got {dx}")
    segment = min(h.size, round(_SEGMENT_LENGTH_M / dx))
    n, psd = signal.welch(
        h, fs=1.0 / dx, window="hann", nperseg=segment, noverlap=segment // 2, detrend="linear"
    )
    return n[1:], psd[1:], segment


@dataclass(frozen=True)
class TrackSpectrum:
    """The spectrum of one measured track and its ISO 8608 fit.

    Attributes
    ----------
    name : str
        The track's name.
    n, psd : numpy.ndarray
        Welch bins [cycles/m] and G_d [m^3].
    fit_band : tuple of float
        (n_low, n_high) of the fit [cycles/m].
    band_n, band_psd : numpy.ndarray
        Third-octave centres [cycles/m] and mean G_d [m^3] fitted.
    roughness_m3 : float
        Fitted G_d(n0) [m^3].
    waviness : float
        Fitted w [1].
    """

    name: str
    n: np.ndarray
    psd: np.ndarray
    fit_band: tuple[float, float]
    band_n: np.ndarray
    band_psd: np.ndarray
    roughness_m3: float
    waviness: float

    @property
    def iso8608_class(self) -> str:
        return iso8608_class(self.roughness_m3)

    def fitted(self, n: ArrayLike) -> np.ndarray:
        """The fitted law G_d(n0) (n/n0)^-w [m^3] at n [cycles/m]."""
        return self.roughness_m3 * (np.asarray(n, dtype=float) / ISO8608_N0) ** -self.waviness

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "roughness_m3": self.roughness_m3,
            "waviness": self.waviness,
            "iso8608_class": self.iso8608_class,
            "fit_band_cycles_m": list(self.fit_band),
        }


def track_spectrum(name: str, height: ArrayLike, dx: float) -> TrackSpectrum:
    """PSD and ISO 8608 fit of a sampled track (see the module docstring).

    Parameters
    ----------
    name : str
        The track's name.
    height : array_like
        Heights [m] at equal spacing.
    dx : float
        Spacing [m].

    Returns
    -------
    TrackSpectrum
        Welch PSD and the fitted roughness and waviness.

    Raises
    ------
    InputError
        Too few samples or a bad spacing.
    """
    try:
        n, psd, segment = displacement_psd(height, dx)
    except ValueError as err:
        raise InputError(f"track {name!r}: {err}") from None
    low = max(ISO8608_BAND[0], 2.0 / (segment * dx))
    high = min(ISO8608_BAND[1], 0.25 / dx)
    # Third-octave bands n0 2^(k/3) centred in [low, high], each cut to [low, high].
    k = np.arange(
        math.ceil(3.0 * math.log2(low / ISO8608_N0) - 1e-9),
        math.floor(3.0 * math.log2(high / ISO8608_N0) + 1e-9) + 1,
    )
    centres = ISO8608_N0 * 2.0 ** (k / 3.0)
    usable = (n >= low) & (n <= high)
    band_n, band_psd = [], []
    for centre in centres:
        inside = usable & (n >= centre * 2.0 ** (-1 / 6)) & (n < centre * 2.0 ** (1 / 6))
        if np.any(inside):
            band_n.append(centre)
            band_psd.append(psd[inside].mean())
    if len(band_n) < _MIN_BANDS:
        raise InputError(
            f"track {name!r}: {len(band_n)} third-octave bands between {low:.3g} and "
            f"{high:.3g} cycles/m hold spectrum estimates, fewer than the {_MIN_BANDS} an "
            f"ISO 8608 fit needs; the track is too short ({(len(height) - 1) * dx:g} m) "
            f"or too coarsely sampled ({dx:g} m)"
        )
    band_n, band_psd = np.array(band_n), np.array(band_psd)
    if not np.all(band_psd > 0.0):
        raise InputError(f"track {name!r} is flat over the ISO 8608 band: no roughness to fit")
    slope, intercept = np.polyfit(np.log10(band_n / ISO8608_N0), np.log10(band_psd), 1)
    return TrackSpectrum(
        name=name,
        n=n,
        psd=psd,
        fit_band=(low, high),
        band_n=band_n,
        band_psd=band_psd,
        roughness_m3=float(10.0**intercept),
        waviness=float(-slope),
    )


RESAMPLING_ARRAYS = 8


def uniform_samples(profile: SampledProfile) -> tuple[np.ndarray, float]:
    """Heights [m] of ``profile`` resampled at its smallest sample spacing dx [m], and dx.

    The resampling is the profile's own linear interpolation (what a simulation sees).
    """
    d = profile.distance
    dx = float(np.min(np.diff(d)))
    count = math.floor((d[-1] - d[0]) / dx + 1e-9) + 1
    # Before allocating: the positions, heights, interpolation temporaries and the spectrum's
    # working copies, about RESAMPLING_ARRAYS float64 arrays of the resampled length.
    errors.check_memory(
        8.0 * RESAMPLING_ARRAYS * count,
        f"resampling the profile at its smallest spacing {dx:g} m ({count:.3g} samples)",
        "the smallest distance step sets the resampling: thin the profile or remove "
        "near-duplicate distances",
    )
    return profile.height(d[0] + dx * np.arange(count)), dx
