"""The random road a vehicle drives on: spectrum (ISO 8608 class and waviness, or a measured
table), speed, track model, band."""

from __future__ import annotations

from dataclasses import dataclass

from .. import errors
from ..errors import InputError
from ..roads.profiles import TRACKS, WhiteNoiseIntensity, road_class_key, velocity_intensity
from ..roads.shaping import RoadSpectrum, ShapingFilter, shaping_filter

__all__ = ["FIT_BAND_HZ", "TRACKS", "RoadSpec"]

FIT_BAND_HZ = (0.01, 100.0)
"""Default band [Hz] (at the road's speed) a shaping filter is fitted on: a decade beyond the
body, wheel-hop and comfort-weighting frequencies of a road vehicle (0.1-50 Hz) on either
side, so that the filter's level tails outside it change the metrics by less than 0.2 %."""


@dataclass(frozen=True)
class RoadSpec:
    """A random road (ISO 8608 class and waviness, or a measured spectrum) and how the units
    meet it.

    Attributes
    ----------
    road_class : str or None
        ISO 8608 class "A".."H" (geometric-mean roughness G_d(n0), n0 = 0.1 cycles/m); None
        with ``road_psd``.
    speed : float
        Speed V [m/s] > 0.
    tracks : str
        One of ``TRACKS``: "independent", "identical" or "coherent" (every pair of lateral
        lines at its own separation).
    wheelbase_delay : bool
        Rear units see the front road delayed by (x_front - x_l) / V.
    band : tuple of float or None
        (n1, n2) band of the road velocity [cycles/m]; None: the unbanded spectrum.
    pade_f_max : float or None
        Highest frequency the Pade delay must match [Hz]; None: twice the vehicle's highest
        undamped natural frequency.
    pade_phase_tol : float
        Phase error allowed up to ``pade_f_max`` [rad]; sets each delay's Pade order.
    waviness : float
        Waviness w of the class's law G_d(n0) (n/n0)^-w, 1 < w <= 4 (default 2: white road
        velocity; w >= 3 needs a band).
    road_psd : RoadSpectrum or None
        A measured spectrum (:class:`~regen_suspension.roads.shaping.RoadSpectrum`) instead
        of a class; set internally to the class's law when None.
    fit_band_hz : tuple of float
        (f1, f2) [Hz] on which a shaping filter follows a spectrum other than w = 2.

    Raises
    ------
    InputError
        Unknown class, both or neither of class and table, bad speed, tracks, band, fit band
        or waviness, or w >= 3 without a band.
    """

    road_class: str | None
    speed: float
    tracks: str = "independent"
    wheelbase_delay: bool = False
    band: tuple[float, float] | None = None
    pade_f_max: float | None = None
    pade_phase_tol: float = 0.01
    waviness: float = 2.0
    road_psd: RoadSpectrum | None = None
    fit_band_hz: tuple[float, float] = FIT_BAND_HZ

    def __post_init__(self):
        if self.road_psd is None:
            object.__setattr__(self, "road_class", road_class_key(self.road_class))
            object.__setattr__(
                self, "road_psd", RoadSpectrum.power_law(self.road_class, self.waviness)
            )
        elif self.road_class is not None or self.waviness != 2.0:
            raise InputError("give either a road class (and waviness) or a road PSD table")
        elif not isinstance(self.road_psd, RoadSpectrum):
            raise InputError(f"road_psd must be a RoadSpectrum, got {type(self.road_psd)}")
        object.__setattr__(self, "speed", errors.speed("speed", self.speed))
        if self.tracks not in TRACKS:
            raise InputError(f"tracks must be one of {', '.join(TRACKS)}, got {self.tracks!r}")
        if self.band is not None:
            object.__setattr__(self, "band", errors.spatial_band("band", self.band))
        elif self.road_psd.velocity_unbounded:
            raise InputError(
                f"a road spectrum with waviness {self.road_psd.waviness:.3g} >= 3 (at low "
                "frequency) has road velocity of unbounded variance, so every random-road "
                "result would be unbounded; band-limit it (band / --band LO,HI)"
            )
        lo, hi = (errors.positive("fit band", f, "Hz") for f in self.fit_band_hz)
        if not lo < hi:
            raise InputError(f"fit band must be two frequencies f1 < f2 [Hz], got {(lo, hi)}")
        object.__setattr__(self, "fit_band_hz", (lo, hi))

    @property
    def spectrum(self) -> RoadSpectrum:
        """The road's displacement spectrum (the ISO 8608 law of the class, or the table)."""
        return self.road_psd

    @property
    def intensity(self) -> WhiteNoiseIntensity:
        """White-noise level of the road velocity before any shaping or band filter: that of
        the w = 2 law with the spectrum's G_d(n0)."""
        return velocity_intensity(self.spectrum.roughness_m3, self.speed)

    @property
    def shaping(self) -> ShapingFilter | None:
        """The spectrum's shaping filter (fitted on ``fit_band_hz``), None for w = 2."""
        if self.spectrum.white_velocity:
            return None
        lo, hi = errors.SPATIAL_FREQUENCY_RANGE
        band = (
            max(self.fit_band_hz[0] / self.speed, lo),
            min(self.fit_band_hz[1] / self.speed, hi),
        )
        return shaping_filter(self.spectrum, band)

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band as temporal frequencies f = n V [Hz]."""
        return None if self.band is None else (self.band[0] * self.speed, self.band[1] * self.speed)
