"""Road options: how the units meet a random road, with the one set of defaults.

:class:`RoadOptions` is the single declaration of the options every random-road question
shares: the CLI (``cli.common.add_road_options``), the Python API (``random_road.RoadSpec``
is these options plus class and speed), sweeps and optimisation specs (the TOML ``[road]``
table, read by :meth:`RoadOptions.from_table`) and the generated time-domain tracks
(``roads.iso8608_tracks``, ``time_domain.build_road``). The defaults are the physically
sensible road: coherent left/right tracks (an isotropic surface) with the wheelbase delay.

A new option is one field here with its check in ``_CHECKS`` (that gives the Python
argument, its TOML key and its JSON form), its ``--option`` in ``cli.common`` and its use in
the road model.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from .. import errors
from ..errors import InputError
from ..tomldata import describe

__all__ = ["DEFAULTS", "TOML_KEYS", "TRACKS", "RoadOptions", "number_text"]

TRACKS = ("independent", "identical", "coherent")
"""Track models: each lateral line of units its own white noise, one profile under all,
or two profiles with the isotropic coherency (``profiles.isotropic_coherency``)."""


def number_text(value: float) -> str:
    """Shortest command-line text that reads back as the same float ("20" for 20.0)."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def _tracks(name: str, value: object) -> str:
    if not isinstance(value, str) or value not in TRACKS:
        raise InputError(f"{name} must be one of {', '.join(TRACKS)}, got {value!r}".strip())
    return value


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, bool):
        raise InputError(f"{name} must be true or false, got {describe(value)}".strip())
    return value


def _band(name: str, value: object) -> tuple[float, float] | None:
    if value is None:
        return None
    if isinstance(value, str) or any(isinstance(b, bool) for b in value):
        raise InputError(f"{name} must be [n1, n2] in cycles/m, got {describe(value)}".strip())
    return errors.spatial_band(name, value)


@dataclass(frozen=True, kw_only=True)
class RoadOptions:
    """How the units meet a random road (keyword arguments only).

    Parameters
    ----------
    tracks : str
        One of :data:`TRACKS`: "coherent" (default; isotropic left/right coherence),
        "identical" (left = right) or "independent" (each lateral line of units its own
        white road velocity).
    wheelbase_delay : bool
        Rear units see the front road (x_front - x_l) / V later (default True); False: units
        at different x see independent draws.
    band : tuple of float or None
        (n1, n2) [cycles/m] band-limits the road velocity (2nd-order Butterworth high- and
        low-pass); None (default) is the ideal white ISO 8608 road velocity.

    Raises
    ------
    InputError
        If an option is out of its range.
    """

    tracks: str = "coherent"
    wheelbase_delay: bool = True
    band: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        for name in TOML_KEYS:
            object.__setattr__(self, name, _CHECKS[name](name, getattr(self, name)))

    @property
    def road_options(self) -> RoadOptions:
        """These options alone (also of a subclass that adds class and speed)."""
        return RoadOptions(**self.option_values())

    def option_values(self) -> dict:
        """Option name -> value, as keyword arguments of :class:`RoadOptions`."""
        return {name: getattr(self, name) for name in TOML_KEYS}

    def as_dict(self) -> dict:
        """The options as JSON data (the band as a list or null)."""
        out = asdict(self.road_options)
        out["band"] = None if self.band is None else list(self.band)
        return out

    def cli_args(self) -> list[str]:
        """The command-line options (``cli.common.add_road_options``) that give these options."""
        args = ["--tracks", self.tracks]
        args.append("--wheelbase-delay" if self.wheelbase_delay else "--no-wheelbase-delay")
        if self.band is not None:
            args += ["--band", ",".join(number_text(b) for b in self.band)]
        return args

    @classmethod
    def from_table(cls, table: dict, where: str, problems: list[str]) -> RoadOptions | None:
        """The options given in a TOML table (absent keys take the defaults).

        Parameters
        ----------
        table : dict
            The parsed table (e.g. a spec's ``[road]``); keys other than :data:`TOML_KEYS`
            are the caller's.
        where : str
            Names the table in messages ("road").
        problems : list of str
            Every bad key is appended here.

        Returns
        -------
        RoadOptions or None
            None if any key was bad.
        """
        values, n_before = {}, len(problems)
        for name in TOML_KEYS & set(table):
            try:
                values[name] = _CHECKS[name](f'{where}: key "{name}":', table[name])
            except InputError as err:
                problems.append(str(err))
        return None if len(problems) > n_before else cls(**values)


_CHECKS = {"tracks": _tracks, "wheelbase_delay": _flag, "band": _band}
TOML_KEYS = frozenset(f.name for f in fields(RoadOptions))
"""The options' names: Python keywords, TOML keys and JSON keys alike."""
if TOML_KEYS != set(_CHECKS):  # a new option needs its check
    raise AssertionError(f"RoadOptions fields {sorted(TOML_KEYS)} != checks {sorted(_CHECKS)}")

DEFAULTS = RoadOptions()
"""The default road options (coherent tracks with the wheelbase delay)."""
