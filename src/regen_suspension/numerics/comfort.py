"""ISO 2631-1 whole-body vibration frequency weightings and comfort reactions.

Each weighting is the cascade W(s) = H_h H_l H_t H_s of ISO 2631-1:1997 Annex A (parameters as
restated in ISO 8041), with omega_i = 2 pi f_i:

- band-limiting high-pass  H_h = 1 / (1 + sqrt2 omega_1/s + (omega_1/s)^2)
- band-limiting low-pass   H_l = 1 / (1 + sqrt2 s/omega_2 + (s/omega_2)^2)
- a-v transition           H_t = (1 + s/omega_3) / (1 + s/(Q_4 omega_4) + (s/omega_4)^2)
- upward step              H_s = (s^2 + s omega_5/Q_5 + omega_5^2)
                                / (s^2 + s omega_6/Q_6 + omega_6^2)

H_s tends to 1 at high frequency (its low-frequency gain is (f_5/f_6)^2); an extra
(omega_6/omega_5)^2 factor would double Wk, which the standard's table rules out (see the tests).
An infinite f_3 drops the numerator of H_t; infinite f_3 and f_4 drop H_t; no f_5/f_6 drops H_s.

Input is acceleration (m/s^2; rad/s^2 for We), output is the weighted acceleration in the same
unit. Comfort labels follow ISO 2631-1:1997 Annex C.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

import numpy as np

from .. import errors
from ..errors import InputError

if TYPE_CHECKING:  # python-control takes seconds to import: imported where used
    import control as ct

__all__ = [
    "WEIGHTINGS",
    "comfort_reaction",
    "iso2631_weighting",
    "weighting_gain",
    "weighting_realisation",
]


@dataclass(frozen=True)
class _Params:
    """Corner frequencies f_i (Hz) and quality factors of one weighting; None = section absent."""

    f1: float
    f2: float
    f3: float | None
    f4: float | None
    q4: float
    f5: float | None = None
    q5: float = 1.0
    f6: float | None = None
    q6: float = 1.0


# ISO 2631-1:1997 Tables A.1/A.2 (same values in ISO 8041 Table 3.1); Q_1 = Q_2 = 1/sqrt2 is
# built into H_h and H_l. None stands for the standard's "infinity".
_PARAMS: dict[str, _Params] = {
    "Wk": _Params(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),  # vertical (z)
    "Wd": _Params(0.4, 100.0, 2.0, 2.0, 0.63),  # horizontal (x, y)
    "We": _Params(0.4, 100.0, 1.0, 1.0, 0.63),  # rotational
    "Wc": _Params(0.4, 100.0, 8.0, 8.0, 0.63),  # seat back (x)
    "Wj": _Params(0.4, 100.0, None, None, 1.0, 3.75, 0.91, 5.32, 0.91),  # recumbent head (x)
    "Wf": _Params(0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80),  # motion sickness
}

WEIGHTINGS: tuple[str, ...] = tuple(_PARAMS)


def _params(name: str) -> _Params:
    try:
        return _PARAMS[name]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown ISO 2631-1 weighting {name!r}; expected one of {', '.join(WEIGHTINGS)}"
        ) from None


def _sections(p: _Params) -> list[tuple[list[float], list[float]]]:
    """(numerator, denominator) polynomial coefficients in s, highest power first."""
    w1, w2 = 2 * math.pi * p.f1, 2 * math.pi * p.f2
    secs = [
        ([1.0, 0.0, 0.0], [1.0, math.sqrt(2) * w1, w1**2]),
        ([w2**2], [1.0, math.sqrt(2) * w2, w2**2]),
    ]
    if p.f4 is not None:
        w4 = 2 * math.pi * p.f4
        # (1 + s/w3) w4^2, or just w4^2 when f3 is infinite
        num = [w4**2] if p.f3 is None else [w4**2 / (2 * math.pi * p.f3), w4**2]
        secs.append((num, [1.0, w4 / p.q4, w4**2]))
    if p.f5 is not None:
        w5, w6 = 2 * math.pi * p.f5, 2 * math.pi * p.f6
        secs.append(([1.0, w5 / p.q5, w5**2], [1.0, w6 / p.q6, w6**2]))
    return secs


def weighting_gain(name: str, f_hz) -> np.ndarray:
    """|W(j 2 pi f)| (dimensionless) of weighting ``name`` at frequencies ``f_hz`` (Hz, >= 0).

    Evaluated directly from the section formulas (not from the state-space realisation), so it
    doubles as an independent check of :func:`iso2631_weighting`. Returns an array shaped like
    ``f_hz``.
    """
    p = _params(name)
    f = np.asarray(f_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequencies must be finite and >= 0 Hz")
    s = 2j * np.pi * f
    gain = np.ones_like(s)
    for num, den in _sections(p):
        gain = gain * np.polyval(num, s) / np.polyval(den, s)
    return np.abs(gain)


def iso2631_weighting(name: str) -> ct.StateSpace:
    """ISO 2631-1 weighting ``name`` ("Wk", "Wd", "We", "Wc", "Wj", "Wf") as a state space.

    Input ``"a"``: acceleration (m/s^2, or rad/s^2 for We); output ``"a_w"``: weighted
    acceleration, same unit. The realisation is minimal (order 2 per section, no cancellations)
    and balanced (equal, diagonal controllability and observability Gramians), which keeps the
    0.4 Hz and 100 Hz corners well conditioned. The system is named after the weighting; rename
    signals with ``sys.update_names`` before connecting two copies.
    """
    import control as ct

    A, B, C, D = weighting_realisation(name)
    return ct.ss(
        A,
        B,
        C,
        D,
        inputs=["a"],
        outputs=["a_w"],
        states=[f"{name}_x{i}" for i in range(A.shape[0])],
        name=name,
    )


@cache
def weighting_realisation(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of :func:`iso2631_weighting`, computed once per name (read-only arrays).

    Building the cascade and balancing it costs milliseconds; random-road metrics need it for
    every design, so it is cached.
    """
    import control as ct

    sections = [ct.ss(ct.tf(num, den)) for num, den in _sections(_params(name))]
    cascade = sections[0]
    for sec in sections[1:]:
        cascade = ct.series(cascade, sec)
    bal = ct.balred(cascade, cascade.nstates)  # full order: a balanced realisation, no truncation
    matrices = tuple(np.array(m, dtype=float) for m in (bal.A, bal.B, bal.C, bal.D))
    for m in matrices:
        m.setflags(write=False)
    return matrices


# ISO 2631-1:1997 Annex C, weighted r.m.s. acceleration in m/s^2: (label, lower, upper).
# Open-ended bands use the standard's strict "less than" / "greater than"; ranged bands are
# closed intervals.
_COMFORT_BANDS: tuple[tuple[str, float, float], ...] = (
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
)


def comfort_reaction(a_w_rms: float) -> str:
    """Likely passenger reaction to a weighted r.m.s. acceleration ``a_w_rms`` (m/s^2).

    The Annex C bands overlap; every label whose band contains the value is returned, mildest
    first, joined by " / " (e.g. 0.55 -> "a little uncomfortable / fairly uncomfortable").
    Below 0.315: "not uncomfortable"; above 2: "extremely uncomfortable" (alone or with
    "very uncomfortable" up to 2.5).
    """
    a = errors.non_negative("a_w_rms", a_w_rms, "m/s^2")
    if a < 0.315:
        return "not uncomfortable"
    labels = [label for label, lo, hi in _COMFORT_BANDS if lo <= a <= hi]
    if a > 2.0:
        labels.append("extremely uncomfortable")
    return " / ".join(labels)
