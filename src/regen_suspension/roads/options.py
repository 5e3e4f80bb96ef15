"""Road options: how the units meet a random road, with the one set of defaults.

:class:`RoadOptions` is the single declaration of the options every random-road question
shares: the CLI (``cli.common.add_road_options``), the Python API (``random_road.RoadSpec``
is these options plus class and speed), sweeps and optimisation specs (the TOML ``[road]``
table, read by :meth:`RoadOptions.from_table`) and the generated time-domain tracks
(``roads.iso8608_tracks``, ``time_domain.build_road``). The defaults are the physically
sensible road: coherent left/right tracks (an isotropic surface) with the wheelbase delay.

The spectrum is a road option too: ``waviness`` w of the ISO 8608 law, or ``road_psd``, a
measured table (``roads.shaping.RoadSpectrum``) instead of a class.

A new option is one field here with its check in ``_CHECKS`` (that gives the Python
argument, its TOML key and its JSON form), its ``--option`` in ``cli.common`` and its use in
the road model.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING

from .. import errors
from ..errors import InputError
from ..tomldata import describe
from .iso8608 import ISO8608_WAVINESS

if TYPE_CHECKING:
    from .shaping import RoadSpectrum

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


def _waviness(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{name} must be a number, got {describe(value)}".strip())
    if value == 2.0:  # the default law: no need to load SciPy's optimisers for its check
        return 2.0
    from .shaping import check_waviness

    return check_waviness(value, name)


def _road_psd(name: str, value: object) -> RoadSpectrum | None:
    """None, a RoadSpectrum, or a file (str or path) that ``RoadSpectrum.from_file`` reads."""
    if value is None:  # the default: no need to load the shaping module
        return None
    from .shaping import RoadSpectrum

    if isinstance(value, RoadSpectrum):
        return value
    if not isinstance(value, str | os.PathLike) or not os.fspath(value):
        raise InputError(
            f"{name} must be a file name (a PSD table) or a RoadSpectrum, got "
            f"{describe(value)}".strip()
        )
    try:
        return RoadSpectrum.from_file(Path(value))
    except InputError as err:
        raise InputError(f"{name.rstrip(':')}: {err}") from None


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
        low-pass); None (default) is the unbanded spectrum.
    waviness : float
        Waviness w of the class's law G_d(n0) (n/n0)^-w [1], 1 < w <= 4 (default 2: white
        road velocity; otherwise a fitted shaping filter; w >= 3 needs a band).
    road_psd : RoadSpectrum or None
        A measured spectrum (``roads.shaping.RoadSpectrum``, or the CSV/JSON file its
        ``from_file`` reads) instead of an ISO 8608 class; None (default): the class's law.

    Raises
    ------
    InputError
        If an option is out of its range, a waviness comes with a PSD table, or the road
        velocity's variance is unbounded (w >= 3) without a band.
    """

    tracks: str = "coherent"
    wheelbase_delay: bool = True
    band: tuple[float, float] | None = None
    waviness: float = ISO8608_WAVINESS
    road_psd: RoadSpectrum | None = None

    def __post_init__(self) -> None:
        for name in TOML_KEYS:
            object.__setattr__(self, name, _CHECKS[name](name, getattr(self, name)))
        if self.road_psd is not None and self.waviness != ISO8608_WAVINESS:
            raise InputError("give a waviness (of a class's law) or a road PSD table, not both")
        w = self.waviness if self.road_psd is None else self.road_psd.waviness
        if self.band is None and w >= 3.0:
            raise InputError(
                f"a road spectrum with waviness {w:.3g} >= 3 (at low frequency) has road "
                "velocity of unbounded variance, so every random-road result would be "
                "unbounded; band-limit it (band / --band LO,HI)"
            )

    @property
    def shaped(self) -> bool:
        """True when the spectrum needs a shaping filter (not the w = 2 law)."""
        return self.road_psd is not None or self.waviness != ISO8608_WAVINESS

    @property
    def road_options(self) -> RoadOptions:
        """These options alone (also of a subclass that adds class and speed)."""
        return RoadOptions(**self.option_values())

    def option_values(self) -> dict:
        """Option name -> value, as keyword arguments of :class:`RoadOptions`."""
        return {name: getattr(self, name) for name in TOML_KEYS}

    def as_dict(self) -> dict:
        """The options as JSON data (the band as a list or null; ``waviness`` and
        ``road_psd``, the table's columns, only when set, so that the hashes of sweeps on
        the w = 2 law stay as they were)."""
        out = {k: getattr(self, k) for k in ("tracks", "wheelbase_delay")}
        out["band"] = None if self.band is None else list(self.band)
        if self.waviness != ISO8608_WAVINESS:
            out["waviness"] = self.waviness
        if self.road_psd is not None:
            from .shaping import PSD_COLUMNS

            table = (list(self.road_psd.table_n), list(self.road_psd.table_psd))
            out["road_psd"] = dict(zip(PSD_COLUMNS, table, strict=True))
        return out

    def cli_args(self) -> list[str]:
        """The command-line options (``cli.common.add_road_options``) that give these options."""
        args = ["--tracks", self.tracks]
        args.append("--wheelbase-delay" if self.wheelbase_delay else "--no-wheelbase-delay")
        if self.band is not None:
            args += ["--band", ",".join(number_text(b) for b in self.band)]
        if self.waviness != ISO8608_WAVINESS:
            args += ["--waviness", number_text(self.waviness)]
        if self.road_psd is not None:
            args += ["--road-psd", self.road_psd.source]
        return args

    @classmethod
    def from_table(
        cls, table: dict, where: str, problems: list[str], source: str | os.PathLike = ""
    ) -> RoadOptions | None:
        """The options given in a TOML table (absent keys take the defaults).

        Parameters
        ----------
        table : dict
            The parsed table (e.g. a spec's ``[road]``); keys other than :data:`TOML_KEYS`
            are the caller's.
        where : str
            Names the table in messages ("road").
        problems : list of str
            Every bad key, or a bad combination of keys, is appended here.
        source : str or path-like
            The file the table is read from: a relative ``road_psd`` file is taken relative
            to its folder ("": the working directory).

        Returns
        -------
        RoadOptions or None
            None if any key was bad.
        """
        values, n_before = {}, len(problems)
        for name in TOML_KEYS & set(table):
            value = table[name]
            if name == "road_psd" and isinstance(value, str) and value:
                value = Path(source).parent / value
            try:
                values[name] = _CHECKS[name](f'{where}: key "{name}":', value)
            except InputError as err:
                problems.append(str(err))
        if len(problems) > n_before:
            return None
        try:
            return cls(**values)
        except InputError as err:
            problems.append(f"{where}: {err}")
            return None


_CHECKS = {
    "tracks": _tracks,
    "wheelbase_delay": _flag,
    "band": _band,
    "waviness": _waviness,
    "road_psd": _road_psd,
}
TOML_KEYS = frozenset(f.name for f in fields(RoadOptions))
"""The options' names: Python keywords, TOML keys and JSON keys alike."""
if TOML_KEYS != set(_CHECKS):  # a new option needs its check
    raise AssertionError(f"RoadOptions fields {sorted(TOML_KEYS)} != checks {sorted(_CHECKS)}")

DEFAULTS = RoadOptions()
"""The default road options (coherent tracks with the wheelbase delay)."""
