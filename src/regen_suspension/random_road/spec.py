"""The random road a vehicle drives on: ISO 8608 class and speed, plus the road options."""

from __future__ import annotations

from dataclasses import dataclass

from .. import errors
from ..roads.options import TRACKS, RoadOptions, number_text
from ..roads.profiles import WhiteNoiseIntensity, road_class_key, road_velocity_intensity

__all__ = ["TRACKS", "RoadOptions", "RoadSpec"]


@dataclass(frozen=True)
class RoadSpec(RoadOptions):
    """A random ISO 8608 road and how the units meet it: the road options plus class and speed.

    Attributes
    ----------
    road_class : str
        ISO 8608 class "A".."H" (geometric-mean roughness G_d(n0), n0 = 0.1 cycles/m).
    speed : float
        Speed V [m/s] > 0.
    pade_f_max : float or None
        Highest frequency the Pade delay must match [Hz]; None: twice the vehicle's highest
        undamped natural frequency.
    pade_phase_tol : float
        Phase error allowed up to ``pade_f_max`` [rad]; sets each delay's Pade order.
    tracks : str
        Keyword-only road option (``roads.options.RoadOptions``, as the other two): one of
        ``TRACKS``, "coherent" (default), "identical" or "independent" (left/right).
    wheelbase_delay : bool
        Rear units see the front road delayed by (x_front - x_l) / V (default True).
    band : tuple of float or None
        (n1, n2) band of the road velocity [cycles/m]; None (default): the ideal white road
        velocity.

    Raises
    ------
    InputError
        If the class, speed or an option is out of range.
    """

    road_class: str
    speed: float
    pade_f_max: float | None = None
    pade_phase_tol: float = 0.01

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "road_class", road_class_key(self.road_class))
        object.__setattr__(self, "speed", errors.speed("speed", self.speed))

    @classmethod
    def on(cls, options: RoadOptions, road_class: str, speed: float) -> RoadSpec:
        """The road of ``options`` at ISO 8608 class ``road_class`` and speed [m/s]."""
        return cls(str(road_class), float(speed), **options.option_values())

    @property
    def intensity(self) -> WhiteNoiseIntensity:
        """White-noise level of the road velocity (before any band filter)."""
        return road_velocity_intensity(self.road_class, self.speed)

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band as temporal frequencies f = n V [Hz]."""
        return None if self.band is None else (self.band[0] * self.speed, self.band[1] * self.speed)

    def cli_args(self) -> list[str]:
        """The ``random-road`` options that ask for this road."""
        road = ["--road-class", self.road_class, "--speed", number_text(self.speed)]
        return road + super().cli_args()
