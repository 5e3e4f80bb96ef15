"""The random road a vehicle drives on: ISO 8608 class, speed, track model, band."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..roads import ISO8608_CLASSES, TRACKS, WhiteNoiseIntensity, road_velocity_intensity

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
        key = str(self.road_class).strip().upper()
        if key not in ISO8608_CLASSES:
            raise ValueError(f"unknown ISO 8608 road class {self.road_class!r}; use one of A..H")
        object.__setattr__(self, "road_class", key)
        speed = float(self.speed)
        if not (math.isfinite(speed) and speed > 0.0):
            raise ValueError(f"speed must be > 0 m/s, got {self.speed}")
        object.__setattr__(self, "speed", speed)
        if self.tracks not in TRACKS:
            raise ValueError(f"tracks must be one of {', '.join(TRACKS)}, got {self.tracks!r}")
        if self.band is not None:
            lo, hi = (float(b) for b in self.band)
            if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
                raise ValueError(f"band must be 0 < LO < HI cycles/m, got {self.band}")
            object.__setattr__(self, "band", (lo, hi))

    @property
    def intensity(self) -> WhiteNoiseIntensity:
        """White-noise level of the road velocity (before any band filter)."""
        return road_velocity_intensity(self.road_class, self.speed)

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band as temporal frequencies f = n V [Hz]."""
        return None if self.band is None else (self.band[0] * self.speed, self.band[1] * self.speed)
