"""Road displacement spectra of any shape, and the rational shaping filter that makes them.

A road spectrum is the one-sided displacement PSD G_d(n) [m^3] over the spatial frequency
n [cycles/m]: the ISO 8608 power law G_d(n0) (n/n0)^-w (:meth:`RoadSpectrum.power_law`, any
waviness 1 < w <= 4) or a measured table (:meth:`RoadSpectrum.from_table`, e.g. the file that
``regen-suspension road-spectrum --out`` writes).

For the state-space analysis the spectrum is written as a white road velocity filtered:
the spatial road slope dh/ds of a w = 2 road with the spectrum's G_d(n0) is white, with
one-sided PSD (2 pi n0)^2 G_d(n0) per cycles/m, and the slope of any other spectrum is that
white slope through a filter F with

    |F(j 2 pi n)|^2 = T(n) = (n / n0)^2 G_d(n) / G_d(n0).

For w = 2, T = 1 (no filter: :attr:`RoadSpectrum.white_velocity`). Otherwise
:func:`shaping_filter` fits F(p) = K prod_k (p + 2 pi z_k) / (p + 2 pi p_k) (p the Laplace
variable of distance, rad/m; z_k, p_k > 0 cycles/m: stable and minimum phase by
construction) to T by least squares on log T over a band [n_lo, n_hi], with 2, 3, 4, 6 then 8
pole-zero pairs per decade until the largest relative error of the PSD on the band is at
most ``FIT_RTOL``. A measured table the real-pole fit misses by more than that (a sharp
peak) gets up to three resonant sections (p^2 + 2 c_z W_z p + W_z^2) / (p^2 + 2 c_p W_p p +
W_p^2), c > 0, fitted together with the rest. Outside the band the filter levels off (its
slope returns to 0). At speed V the temporal filter is F(s / V).

Every result quadratic in the road (a variance, a mean power) is an integral of
|H(f)|^2 G over frequency with a weight |H|^2 >= 0, so its relative error from the fit is at
most the PSD's largest relative error on the band, plus the part of the integral outside the
band (where the filter is level and the law is not). The random-road tests check the metrics
against a direct frequency-domain integral of the exact spectrum.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_lyapunov
from scipy.optimize import least_squares

from .. import errors
from ..errors import IllConditionedError, InputError
from ..tables import read_csv, write_csv
from .iso8608 import ISO8608_CLASSES, ISO8608_N0, ISO8608_WAVINESS, road_class_key

__all__ = [
    "FIT_MAX_RMS_LOG",
    "FIT_RTOL",
    "PSD_COLUMNS",
    "WAVINESS_RANGE",
    "check_waviness",
    "RoadSpectrum",
    "ShapingFilter",
    "shaping_filter",
]

WAVINESS_RANGE = (1.0, 4.0)
"""Accepted waviness w: 1 < w <= 4 (w <= 1 gives a road slope of infinite variance at any
band; w = 4 is the steepest law a real filter of finite order follows, one pole per pair)."""
FIT_RTOL = 2e-3
"""Largest relative PSD error |G_fit / G - 1| on the fit band the fit aims at."""
FIT_MAX_RMS_LOG = 0.5
"""Largest RMS of ln(G_fit / G) on the band accepted. A power law is always followed within
``FIT_RTOL``; a measured table with sharp peaks (e.g. the Belgian block's cobble spacing) is
followed only on average by a filter of real poles and zeros, and is accepted with its error
reported (``ShapingFilter.max_error``) up to this bound (a typical factor of 1.65), refused
beyond it."""
PSD_COLUMNS = ("wavenumber_cycles_per_m", "psd_m3")
"""Columns of a road PSD table (CSV): spatial frequency n [cycles/m] and G_d(n) [m^3]."""

_DENSITIES = (2, 3, 4, 6, 8)  # pole-zero pairs per decade, tried in turn
_GRID_PER_DECADE = 40  # fit and check points per decade
_MIN_TABLE_ROWS = 3
_MAX_EVALUATIONS = 100  # per fit: a power law converges in tens
_MAX_RESONANCES = 3  # resonant sections tried on a table's peaks (each a few s of fitting)
_RESONANT_DENSITY = 3  # real pole-zero pairs per decade beside them


def check_waviness(value: float, name: str = "waviness") -> float:
    """A waviness w in WAVINESS_RANGE (1 < w <= 4), else InputError naming ``name``."""
    lo, hi = WAVINESS_RANGE
    w = errors.finite(name, value)
    if not lo < w <= hi:
        raise InputError(f"{name} must be in ({lo:g}, {hi:g}], got {value}".strip())
    return w


@dataclass(frozen=True)
class RoadSpectrum:
    """A one-sided road displacement PSD G_d(n) [m^3] over n [cycles/m].

    Either the ISO 8608 law (``table_n`` empty): G_d(n) = roughness_m3 (n/n0)^-waviness; or a
    table (``table_n``, ``table_psd``): G_d interpolated linearly in log-log between its rows
    and extended beyond them by the law of slope -``waviness`` (the table's least-squares
    fit in log-log) through the end rows. ``roughness_m3`` is G_d(n0) [m^3], n0 = 0.1
    cycles/m; ``source`` names the class or file for reports. Build with
    :meth:`power_law`, :meth:`from_table` or :meth:`from_file`.
    """

    roughness_m3: float
    waviness: float = ISO8608_WAVINESS
    table_n: tuple[float, ...] = ()
    table_psd: tuple[float, ...] = ()
    source: str = ""

    @classmethod
    def power_law(cls, road_class: str, waviness: float = ISO8608_WAVINESS) -> RoadSpectrum:
        """ISO 8608 class "A".."H" (its geometric-mean G_d(n0)) with waviness 1 < w <= 4."""
        key = road_class_key(road_class)
        return cls(ISO8608_CLASSES[key], check_waviness(waviness), source=f"ISO 8608 class {key}")

    @classmethod
    def from_table(cls, n: ArrayLike, psd: ArrayLike, source: str = "table") -> RoadSpectrum:
        """A measured PSD: n [cycles/m] strictly increasing > 0, G_d [m^3] finite and > 0."""
        n = np.asarray(n, dtype=float)
        psd = np.asarray(psd, dtype=float)
        if n.ndim != 1 or n.shape != psd.shape or n.size < _MIN_TABLE_ROWS:
            raise InputError(
                f"{source}: a road PSD table needs at least {_MIN_TABLE_ROWS} rows of "
                f"{PSD_COLUMNS[0]} and {PSD_COLUMNS[1]}, got shapes {n.shape} and {psd.shape}"
            )
        if not (np.all(np.isfinite(n)) and n[0] > 0.0 and np.all(np.diff(n) > 0.0)):
            raise InputError(f"{source}: {PSD_COLUMNS[0]} must be finite, > 0 and increasing")
        bad = np.flatnonzero(~(np.isfinite(psd) & (psd > 0.0)))
        if bad.size:
            raise InputError(
                f"{source}: {PSD_COLUMNS[1]} must be finite and > 0, got {psd[bad[0]]!r} at "
                f"n = {n[bad[0]]:g} cycles/m"
            )
        slope = np.polyfit(np.log(n), np.log(psd), 1)[0]
        w = float(np.clip(-slope, WAVINESS_RANGE[0] + 1e-6, WAVINESS_RANGE[1]))
        table = cls(1.0, w, tuple(n.tolist()), tuple(psd.tolist()), source)
        return cls(float(table.psd(ISO8608_N0)), w, table.table_n, table.table_psd, source)

    @classmethod
    def from_file(cls, path: str | Path) -> RoadSpectrum:
        """Read a PSD table: a CSV with columns ``PSD_COLUMNS`` (others are ignored), or the
        JSON of ``regen-suspension road-spectrum --json`` (its ``psd_table``)."""
        path = Path(path)
        try:
            if path.suffix.lower() == ".json":
                data = json.loads(path.read_text(encoding="utf-8"))
                table = data["psd_table"] if isinstance(data, dict) else None
                if not isinstance(table, dict):
                    raise InputError(f"{path}: no psd_table object (road-spectrum --json)")
                columns = {k: table.get(k) for k in PSD_COLUMNS}
            else:
                columns = read_csv(path)
        except OSError as err:
            raise InputError(f"cannot read road PSD file {path}: {err.strerror}") from None
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            raise InputError(f"{path}: not a road PSD table ({err})") from None
        missing = [k for k in PSD_COLUMNS if columns.get(k) is None]
        if missing:
            raise InputError(f"{path}: missing column(s) {', '.join(missing)}")
        try:
            n, psd = (np.asarray(columns[k], dtype=float) for k in PSD_COLUMNS)
        except (TypeError, ValueError):
            raise InputError(f"{path}: {' and '.join(PSD_COLUMNS)} must be numbers") from None
        return cls.from_table(n, psd, str(path))

    def to_csv(self, path: str | Path) -> Path:
        """Write the table (``PSD_COLUMNS``) that :meth:`from_file` reads."""
        if not self.table_n:
            raise InputError("only a tabulated spectrum is written as a table")
        return write_csv(path, dict(zip(PSD_COLUMNS, (self.table_n, self.table_psd), strict=True)))

    @property
    def velocity_unbounded(self) -> bool:
        """True when the road velocity's variance diverges at low frequency: its PSD
        (2 pi n)^2 G_d ~ n^(2 - w) is not integrable at n -> 0 for w >= 3 (the law, or the
        table's extension below its first row)."""
        return self.waviness >= 3.0

    @property
    def white_velocity(self) -> bool:
        """True for the w = 2 law, whose road velocity is white (no shaping filter)."""
        return not self.table_n and self.waviness == ISO8608_WAVINESS

    def psd(self, n: ArrayLike) -> np.ndarray:
        """G_d(n) [m^3] at n > 0 [cycles/m]."""
        n = np.asarray(n, dtype=float)
        if not self.table_n:
            return self.roughness_m3 * (n / ISO8608_N0) ** -self.waviness
        tn, tp = np.log(self.table_n), np.log(self.table_psd)
        ln = np.log(n)
        inner = np.interp(ln, tn, tp)
        below = tp[0] - self.waviness * (ln - tn[0])
        above = tp[-1] - self.waviness * (ln - tn[-1])
        return np.exp(np.where(ln < tn[0], below, np.where(ln > tn[-1], above, inner)))

    def slope_shape(self, n: ArrayLike) -> np.ndarray:
        """T(n) = (n/n0)^2 G_d(n) / G_d(n0): the slope PSD relative to the white level."""
        n = np.asarray(n, dtype=float)
        return (n / ISO8608_N0) ** 2 * self.psd(n) / self.roughness_m3

    def describe(self) -> dict:
        """The spectrum's parameters for reports (SI)."""
        out = {"source": self.source, "gd_n0_m3": self.roughness_m3, "waviness": self.waviness}
        if self.table_n:
            out |= {"table_rows": len(self.table_n), "table_band_cycles_per_m": self.table_band}
        return out

    @property
    def table_band(self) -> list[float] | None:
        """[n_first, n_last] of the table [cycles/m], or None for a power law."""
        return [self.table_n[0], self.table_n[-1]] if self.table_n else None


@dataclass(frozen=True)
class ShapingFilter:
    """A stable, minimum-phase F(p) = K prod (p + 2 pi z_k) / (p + 2 pi p_k) times the
    resonant sections prod (p^2 + 2 c_z W_z p + W_z^2) / (p^2 + 2 c_p W_p p + W_p^2),
    W = 2 pi n_corner, p in rad/m.

    zeros, poles [cycles/m]; gain K [1]; band (n_lo, n_hi) [cycles/m] it was fitted on;
    max_error the largest |G_fit / G - 1| on the band; rms_log_error the RMS of
    ln(G_fit / G) there; resonances (n_z, n_p [cycles/m], c_z, c_p [1] > 0) per section
    (fitted to the peaks of a measured table only).
    """

    zeros: tuple[float, ...]
    poles: tuple[float, ...]
    gain: float
    band: tuple[float, float]
    max_error: float
    rms_log_error: float
    resonances: tuple[tuple[float, float, float, float], ...] = ()

    def magnitude_squared(self, n: ArrayLike) -> np.ndarray:
        """|F(j 2 pi n)|^2 at n [cycles/m]."""
        n2 = np.asarray(n, dtype=float)[..., None] ** 2
        z2, p2 = np.square(self.zeros), np.square(self.poles)
        first = self.gain**2 * np.prod((n2 + z2) / (n2 + p2), axis=-1)
        return first * np.exp(_resonant_log(np.asarray(self.resonances).ravel(), n2[..., 0]))

    def state_space(self, speed: float = 1.0) -> tuple[np.ndarray, ...]:
        """(A, B, C, D) of F(s / V) in time at speed V [m/s] (the sections in series)."""
        m = len(self.poles)
        p = 2.0 * math.pi * speed * np.asarray(self.poles)
        z = 2.0 * math.pi * speed * np.asarray(self.zeros)
        # Section k: (s + z_k)/(s + p_k) = 1 + (z_k - p_k)/(s + p_k), driven by the sum of the
        # earlier sections' outputs (each passes its input on with unit feedthrough).
        A = np.diag(-p) + np.tril(np.ones((m, m)), -1) * (z - p)[None, :]
        B = np.full((m, 1), self.gain)
        C = (z - p)[None, :].copy()
        D = np.array([[self.gain]])
        for nz, npole, cz, cp in self.resonances:
            wz, wp = 2.0 * math.pi * speed * nz, 2.0 * math.pi * speed * npole
            # (s^2 + 2 c_z w_z s + w_z^2)/(s^2 + 2 c_p w_p s + w_p^2) = 1 + (b1 s + b0)/(...)
            A2 = np.array([[0.0, 1.0], [-(wp**2), -2.0 * cp * wp]])
            C2 = np.array([[wz**2 - wp**2, 2.0 * (cz * wz - cp * wp)]])
            k = A.shape[0]
            A = np.block([[A, np.zeros((k, 2))], [np.array([[0.0], [1.0]]) @ C, A2]])
            B = np.vstack([B, np.array([[0.0], [1.0]]) @ D])
            C = np.hstack([C, C2])
        # States scaled to unit stationary variance under unit white input: the cascade's
        # own states span the spectrum's range (decades), which the Lyapunov check would
        # see as ill-conditioning.
        scale = np.sqrt(np.diag(solve_continuous_lyapunov(A, -B @ B.T)))
        return A * scale[None, :] / scale[:, None], B / scale[:, None], C * scale[None, :], D

    def describe(self) -> dict:
        """Fit band [cycles/m], order and errors, for reports; ``warning`` when the PSD
        error exceeds ``FIT_RTOL`` somewhere on the band (the metrics carry it)."""
        warning = None
        if self.max_error > FIT_RTOL:
            warning = (
                f"the shaping filter follows the road spectrum only within {self.max_error:.1%} "
                f"(RMS {self.rms_log_error:.1%} in log) on {self.band[0]:.3g}-{self.band[1]:.3g} "
                "cycles/m: the random-road metrics carry an error of that order"
            )
        return {
            "fit_band_cycles_per_m": list(self.band),
            "filter_order": len(self.poles) + 2 * len(self.resonances),
            "max_psd_error": self.max_error,
            "rms_log_psd_error": self.rms_log_error,
            "warning": warning,
        }


def _log_magnitude(params: np.ndarray, n2: np.ndarray, m: int) -> np.ndarray:
    """ln |F|^2 on the grid for params (ln z_k, ln p_k, ln K)."""
    z2, p2 = np.exp(2.0 * params[:m]), np.exp(2.0 * params[m : 2 * m])
    return 2.0 * params[-1] + np.sum(np.log(n2[:, None] + z2) - np.log(n2[:, None] + p2), axis=1)


def _log_magnitude_jacobian(params: np.ndarray, n2: np.ndarray, m: int) -> np.ndarray:
    z2, p2 = np.exp(2.0 * params[:m]), np.exp(2.0 * params[m : 2 * m])
    dz = 2.0 * z2 / (n2[:, None] + z2)
    dp = -2.0 * p2 / (n2[:, None] + p2)
    return np.hstack([dz, dp, np.full((n2.size, 1), 2.0)])


def _resonant_log(params: np.ndarray, n2: np.ndarray) -> np.ndarray:
    """ln |.|^2 of resonant sections, params (n_z, n_p, c_z, c_p) per section, on n^2."""
    out = np.zeros_like(n2)
    for nz, npole, cz, cp in np.reshape(params, (-1, 4)):
        z2, p2 = nz * nz, npole * npole
        out += np.log((z2 - n2) ** 2 + 4.0 * cz * cz * z2 * n2)
        out -= np.log((p2 - n2) ** 2 + 4.0 * cp * cp * p2 * n2)
    return out


def _with_resonances(filt: ShapingFilter, target_log: np.ndarray, n: np.ndarray):
    """``filt`` refined by up to ``_MAX_RESONANCES`` resonant sections, each started at the
    worst shortfall of the fit so far and fitted with all other parameters (log-scale)."""
    lo, hi = filt.band
    m = len(filt.poles)
    n2 = n * n
    x = np.log(np.concatenate([filt.zeros, filt.poles, [filt.gain]]))
    r = np.zeros(0)
    best = filt
    for count in range(1, _MAX_RESONANCES + 1):
        res = _log_magnitude(x, n2, m) + _resonant_log(np.exp(r), n2) - target_log
        peak = n[np.argmin(res)]
        r = np.concatenate([r, np.log([peak, peak, 0.5, 0.5])])
        corner = (math.log(lo / 10.0), math.log(hi * 10.0))
        section_lo = [corner[0], corner[0], math.log(0.02), math.log(0.02)]
        section_hi = [corner[1], corner[1], math.log(5.0), math.log(5.0)]
        lower = np.concatenate([np.full(2 * m, corner[0]), [-np.inf], np.tile(section_lo, count)])
        upper = np.concatenate([np.full(2 * m, corner[1]), [np.inf], np.tile(section_hi, count)])
        y0 = np.clip(np.concatenate([x, r]), lower + 1e-9, upper - 1e-9)
        fit = least_squares(
            lambda y: (
                _log_magnitude(y[: 2 * m + 1], n2, m)
                + _resonant_log(np.exp(y[2 * m + 1 :]), n2)
                - target_log
            ),
            y0,
            bounds=(lower, upper),
            max_nfev=3 * _MAX_EVALUATIONS,
        )
        x, r = fit.x[: 2 * m + 1], fit.x[2 * m + 1 :]
        e = np.exp(x)
        sections = tuple(tuple(row) for row in np.exp(r).reshape(-1, 4).tolist())
        zeros, poles = tuple(e[:m].tolist()), tuple(e[m : 2 * m].tolist())
        candidate = ShapingFilter(zeros, poles, float(e[-1]), filt.band, 0.0, 0.0, sections)
        max_error, rms_log = _realised_error(candidate, n, target_log)
        candidate = replace(candidate, max_error=max_error, rms_log_error=rms_log)
        if candidate.max_error < best.max_error:
            best = candidate
        if best.max_error <= FIT_RTOL:
            break
    return best


def _fit(target_log: np.ndarray, n: np.ndarray, band: tuple[float, float], density: int):
    lo, hi = band
    decades = math.log10(hi / lo)
    m = max(2, math.ceil(density * decades))
    ratio = (hi / lo) ** (1.0 / m)
    poles = lo * ratio ** (np.arange(m) + 0.5)
    # Oustaloup's start: a pair of local half-slope a has its zero a factor ratio^-a below its
    # pole (the pair then adds a to the log-log slope over one spacing).
    half_slope = 0.5 * np.gradient(target_log, np.log(n))
    a = np.interp(np.log(poles), np.log(n), half_slope)
    zeros = poles * ratio ** np.clip(-a, -1.0, 1.0)
    n2 = n**2
    x0 = np.concatenate([np.log(zeros), np.log(poles), [0.0]])
    x0[-1] = 0.5 * np.mean(target_log - _log_magnitude(x0, n2, m))
    # Corners at most a decade outside the band: a farther one (the fit's way to steepen the
    # slope at w near 4) is a mode far slower or faster than the vehicle's, ill-conditioned.
    bound = (math.log(lo / 10.0), math.log(hi * 10.0))
    lower = np.concatenate([np.full(2 * m, bound[0]), [-np.inf]])
    upper = np.concatenate([np.full(2 * m, bound[1]), [np.inf]])
    x0[: 2 * m] = np.clip(x0[: 2 * m], bound[0] + 1e-9, bound[1] - 1e-9)
    fit = least_squares(
        lambda x: _log_magnitude(x, n2, m) - target_log,
        x0,
        jac=lambda x: _log_magnitude_jacobian(x, n2, m),
        bounds=(lower, upper),
        max_nfev=_MAX_EVALUATIONS,
        tr_solver="lsmr",
    )
    x = fit.x
    return tuple(np.exp(x[:m]).tolist()), tuple(np.exp(x[m : 2 * m]).tolist()), math.exp(x[-1])


@lru_cache(maxsize=64)
def shaping_filter(spectrum: RoadSpectrum, band: tuple[float, float]) -> ShapingFilter:
    """The rational filter F with |F(j 2 pi n)|^2 ~ T(n) on ``band`` (see module docstring).

    band (n_lo, n_hi) [cycles/m]. The fit's own check evaluates the realised state space on a
    grid of the band; past ``FIT_MAX_RMS_LOG`` it raises :class:`InputError` (the spectrum is
    too jagged for the filter; smooth the table or narrow the band). A fit whose largest
    relative error exceeds ``FIT_RTOL`` is returned with that error: its metrics carry it.
    """
    if spectrum.white_velocity:
        raise InputError("a w = 2 power law has a white road velocity and no shaping filter")
    lo, hi = errors.spatial_band("fit band", band)
    n = np.geomspace(lo, hi, max(3, math.ceil(_GRID_PER_DECADE * math.log10(hi / lo))) + 1)
    target_log = np.log(spectrum.slope_shape(n))
    best = None
    for density in _DENSITIES:
        zeros, poles, gain = _fit(target_log, n, (lo, hi), density)
        candidate = ShapingFilter(zeros, poles, gain, (lo, hi), math.inf, math.inf)
        error = _realised_error(candidate, n, target_log)
        if best is None or error[0] < best.max_error:
            best = ShapingFilter(zeros, poles, gain, (lo, hi), *error)
        if best.max_error <= FIT_RTOL:
            break
    if best.max_error > FIT_RTOL and spectrum.table_n:  # a measured table's peaks
        start = _fit(target_log, n, (lo, hi), _RESONANT_DENSITY)
        base = ShapingFilter(*start, (lo, hi), math.inf, math.inf)
        refined = _with_resonances(base, target_log, n)
        if refined.max_error < best.max_error:
            best = refined
    if not best.rms_log_error <= FIT_MAX_RMS_LOG:
        raise InputError(
            f"road spectrum {spectrum.source}: no shaping filter of up to {_DENSITIES[-1]} "
            f"poles per decade follows it on {lo:.3g}-{hi:.3g} cycles/m (RMS of ln(G_fit/G) "
            f"{best.rms_log_error:.3g} > {FIT_MAX_RMS_LOG:g}); smooth the table (e.g. "
            "third-octave means, as road-spectrum --out writes) or narrow the band"
        )
    return best


def _realised_error(filt: ShapingFilter, n: np.ndarray, target_log: np.ndarray):
    """(max |G_fit/G - 1|, RMS ln(G_fit/G)) of the realised state space on the grid n."""
    A, B, C, D = filt.state_space()
    s = 2j * math.pi * n
    eye = np.eye(A.shape[0])
    response = np.array([(C @ np.linalg.solve(si * eye - A, B) + D)[0, 0] for si in s])
    log_ratio = np.log(np.abs(response) ** 2) - target_log
    if not np.all(np.isfinite(log_ratio)):
        raise IllConditionedError("shaping filter: its frequency response is not finite")
    return float(np.max(np.abs(np.expm1(log_ratio)))), float(np.sqrt(np.mean(log_ratio**2)))
