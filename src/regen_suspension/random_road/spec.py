"""The random road a vehicle drives on: ISO 8608 class, speed, track model, band."""

from __future__ import annotations

from dataclasses import dataclass

from .. import errors
from ..errors import InputError
from ..roads.profiles import TRACKS, WhiteNoiseIntensity, road_class_key, road_velocity_intensity

__all__ = ["TRACKS", "RoadSpec"]


@dataclass(frozen=True)
class RoadSpec:
    """A random road and how the units meet it.

    road_class "A".."H" (ISO 8608 geometric means); speed V [m/s] > 0; tracks one of
    ``TRACKS``; wheelbase_delay (rear units see the front road delayed); band (n1, n2)
    [cycles/m] or None for the ideal white road velocity; pade_f_max [Hz] (None: twice the
    vehicle's highest undamped natural frequency) and pade_phase_tol [rad]: the Pade order of
    each delay is the smallest with phase error <= tol up to f_max.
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
