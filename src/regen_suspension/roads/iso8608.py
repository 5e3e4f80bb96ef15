"""The ISO 8608 road classes: reference spatial frequency and geometric-mean roughness.

A module of its own so that the road spectra (``roads.shaping``), which the road options
(``roads.options``) read, need not import the profiles (``roads.profiles``), which check their
arguments as road options.
"""

from __future__ import annotations

from ..errors import InputError

__all__ = ["ISO8608_CLASSES", "ISO8608_N0", "ISO8608_WAVINESS", "road_class_key"]

ISO8608_N0 = 0.1
"""Reference spatial frequency n0 [cycles/m]."""

ISO8608_WAVINESS = 2.0
"""The standard's waviness w [1] of G_d(n) = G_d(n0) (n/n0)^-w: a white road velocity."""

ISO8608_CLASSES: dict[str, float] = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
"""Geometric-mean G_d(n0) [m^3] of ISO 8608 classes A (16e-6) ... H (262144e-6)."""


def road_class_key(road_class: str) -> str:
    """The ISO 8608 class letter "A".."H" of ``road_class`` (case and spaces ignored).

    Parameters
    ----------
    road_class : str
        A class name such as "c" or " C ".

    Returns
    -------
    str
        The class letter.

    Raises
    ------
    InputError
        If it is not one of A..H.
    """
    key = str(road_class).strip().upper()
    if key not in ISO8608_CLASSES:
        raise InputError(f"unknown ISO 8608 road class {road_class!r}; use one of A..H")
    return key
