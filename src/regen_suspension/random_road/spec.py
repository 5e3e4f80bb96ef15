"""The random road a vehicle drives on: ISO 8608 class (or a measured spectrum) and speed,
plus the road options."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .. import errors
from ..errors import InputError
from ..roads.options import TRACKS, RoadOptions, number_text
from ..roads.profiles import WhiteNoiseIntensity, road_class_key, velocity_intensity

if TYPE_CHECKING:  # the shaping module (SciPy's optimisers) is loaded when a spectrum is used
    from ..roads.shaping import RoadSpectrum, ShapingFilter

__all__ = ["FIT_BAND_HZ", "TRACKS", "RoadOptions", "RoadSpec"]

FIT_BAND_HZ = (0.01, 100.0)
"""Default band [Hz] (at the road's speed) a shaping filter is fitted on: a decade beyond the
body, wheel-hop and comfort-weighting frequencies of a road vehicle (0.1-50 Hz) on either
side, so that the filter's level tails outside it change the metrics by less than 0.2 %."""


@dataclass(frozen=True)
class RoadSpec(RoadOptions):
    """A random road and how the units meet it: the road options plus class and speed.

    Attributes
    ----------
    road_class : str or None
        ISO 8608 class "A".."H" (geometric-mean roughness G_d(n0), n0 = 0.1 cycles/m); None
        with the option ``road_psd`` (a measured spectrum instead of a class).
    speed : float
        Speed V [m/s] > 0.
    pade_f_max : float or None
        Highest frequency the Pade delay must match [Hz]; None: twice the vehicle's highest
        undamped natural frequency.
    pade_phase_tol : float
        Phase error allowed up to ``pade_f_max`` [rad]; sets each delay's Pade order.
    fit_band_hz : tuple of float
        (f1, f2) [Hz] on which a shaping filter follows a spectrum other than w = 2.
    tracks : str
        Keyword-only road option (``roads.options.RoadOptions``, as the four below): one of
        ``TRACKS``, "coherent" (default; every pair of lateral lines at its own separation),
        "identical" or "independent".
    wheelbase_delay : bool
        Rear units see the front road delayed by (x_front - x_l) / V (default True).
    band : tuple of float or None
        (n1, n2) band of the road velocity [cycles/m]; None (default): the unbanded spectrum.
    waviness : float
        Waviness w of the class's law G_d(n0) (n/n0)^-w, 1 < w <= 4 (default 2: white road
        velocity; w >= 3 needs a band).
    road_psd : RoadSpectrum or None
        A measured spectrum (:class:`~regen_suspension.roads.shaping.RoadSpectrum`) instead
        of a class; None (default): the class's law.

    Raises
    ------
    InputError
        Unknown class, both or neither of class and table, bad speed, fit band or option.
    """

    road_class: str | None
    speed: float
    pade_f_max: float | None = None
    pade_phase_tol: float = 0.01
    fit_band_hz: tuple[float, float] = FIT_BAND_HZ

    def __post_init__(self):
        super().__post_init__()
        if self.road_psd is None:
            object.__setattr__(self, "road_class", road_class_key(self.road_class))
        elif self.road_class is not None:
            raise InputError("give a road class (and waviness) or a road PSD table, not both")
        object.__setattr__(self, "speed", errors.speed("speed", self.speed))
        lo, hi = (errors.positive("fit band", f, "Hz") for f in self.fit_band_hz)
        if not lo < hi:
            raise InputError(f"fit band must be two frequencies f1 < f2 [Hz], got {(lo, hi)}")
        object.__setattr__(self, "fit_band_hz", (lo, hi))

    @classmethod
    def on(cls, options: RoadOptions, road_class: str | None, speed: float, **analysis) -> RoadSpec:
        """The road of ``options`` at ISO 8608 class ``road_class`` and speed [m/s];
        ``analysis``: ``pade_f_max``, ``pade_phase_tol`` or ``fit_band_hz``. With a
        ``road_psd`` table in ``options`` the class is not used (a batch's designs carry one
        column of classes whatever their spectrum)."""
        road_class = None if options.road_psd is not None else str(road_class)
        return cls(road_class, float(speed), **analysis, **options.option_values())

    @property
    def spectrum(self) -> RoadSpectrum:
        """The road's displacement spectrum (the ISO 8608 law of the class, or the table)."""
        from ..roads.shaping import RoadSpectrum

        if self.road_psd is not None:
            return self.road_psd
        return RoadSpectrum.power_law(self.road_class, self.waviness)

    @property
    def intensity(self) -> WhiteNoiseIntensity:
        """White-noise level of the road velocity before any shaping or band filter: that of
        the w = 2 law with the spectrum's G_d(n0)."""
        return velocity_intensity(self.spectrum.roughness_m3, self.speed)

    @property
    def shaping(self) -> ShapingFilter | None:
        """The spectrum's shaping filter (fitted on ``fit_band_hz``), None for w = 2."""
        from ..roads.shaping import shaping_filter

        spectrum = self.spectrum
        if spectrum.white_velocity:
            return None
        lo, hi = errors.SPATIAL_FREQUENCY_RANGE
        band = (
            max(self.fit_band_hz[0] / self.speed, lo),
            min(self.fit_band_hz[1] / self.speed, hi),
        )
        return shaping_filter(spectrum, band)

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band as temporal frequencies f = n V [Hz]."""
        return None if self.band is None else (self.band[0] * self.speed, self.band[1] * self.speed)

    def cli_args(self) -> list[str]:
        """The ``random-road`` options that ask for this road."""
        road = [] if self.road_class is None else ["--road-class", self.road_class]
        return road + ["--speed", number_text(self.speed), *super().cli_args()]
