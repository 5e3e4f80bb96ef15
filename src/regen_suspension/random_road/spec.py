"""The random road a vehicle drives on: ISO 8608 class, speed, track model, band."""

from __future__ import annotations

from dataclasses import dataclass

from .. import errors
from ..errors import InputError
from ..roads.profiles import TRACKS, WhiteNoiseIntensity, road_class_key, road_velocity_intensity

__all__ = ["TRACKS", "RoadSpec"]


@dataclass(frozen=True)
class RoadSpec:
    """A random ISO 8608 road and how the units meet it.

    Attributes
    ----------
    road_class : str
        ISO 8608 class "A".."H" (geometric-mean roughness G_d(n0), n0 = 0.1 cycles/m).
    speed : float
        Speed V [m/s] > 0.
    tracks : str
        One of ``TRACKS``: "independent", "identical" or "coherent" (left/right).
    wheelbase_delay : bool
        Rear units see the front road delayed by (x_front - x_l) / V.
    band : tuple of float or None
        (n1, n2) band of the road velocity [cycles/m]; None: the ideal white road velocity.
    pade_f_max : float or None
        Highest frequency the Pade delay must match [Hz]; None: twice the vehicle's highest
        undamped natural frequency.
    pade_phase_tol : float
        Phase error allowed up to ``pade_f_max`` [rad]; sets each delay's Pade order.
    """

    road_class: str
    speed: float
    tracks: str = "independent"
    wheelbase_delay: bool = False
    band: tuple[float, float] | None = None
    pade_f_max: float | None = None
    pade_phase_tol: float = 0.01

    def __post_init__(self):
        object.__setattr__(self, "road_class", road_class_key(self.road_class))
        object.__setattr__(self, "speed", errors.speed("speed", self.speed))
        if self.tracks not in TRACKS:
            raise InputError(f"tracks must be one of {', '.join(TRACKS)}, got {self.tracks!r}")
        if self.band is not None:
            object.__setattr__(self, "band", errors.spatial_band("band", self.band))

    @property
    def intensity(self) -> WhiteNoiseIntensity:
        """White-noise level of the road velocity (before any band filter)."""
        return road_velocity_intensity(self.road_class, self.speed)

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band as temporal frequencies f = n V [Hz]."""
        return None if self.band is None else (self.band[0] * self.speed, self.band[1] * self.speed)
