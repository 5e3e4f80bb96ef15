"""Road inputs: profiles along the track, ISO 8608 random roads, per-unit delayed inputs.

A road profile is a function of the distance s [m] travelled along one wheel track, with
``height(s)`` [m] and ``slope(s)`` = dh/ds [1], both vectorised over numpy arrays.

A vehicle moving at constant speed V [m/s] meets the profile unit by unit: unit l, at body
x-position x_l [m], is at distance s_l(t) = V (t - tau_l) with tau_l = (x_front - x_l) / V and
x_front = max_l x_l, so a feature at s = 0 reaches the front-most unit at t = 0 and unit l at
tau_l (paper Eqs. 20-21, 39, 42). Its road height is h_l(t) = h(s_l(t)) [m] and its road
velocity dh_l/dt = V slope(s_l(t)) [m/s].

ISO 8608 conventions used throughout (see ``iso8608_psd`` and ``road_velocity_intensity``):
spatial frequency n in cycles/m, one-sided displacement PSD G_d(n) in m^3 = m^2/(cycles/m),
reference n0 = 0.1 cycles/m, class values are the geometric means of each class.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike
from scipy import fft, special

from .. import errors
from ..errors import InputError
from .iso8608 import ISO8608_CLASSES, ISO8608_N0, ISO8608_WAVINESS, road_class_key
from .options import DEFAULTS, RoadOptions

# --------------------------------------------------------------------------------------------
# Profiles
# --------------------------------------------------------------------------------------------


@runtime_checkable
class RoadProfile(Protocol):
    """Road height h(s) [m] and slope dh/ds [1] along one track, s [m] the distance."""

    def height(self, s: ArrayLike) -> np.ndarray: ...

    def slope(self, s: ArrayLike) -> np.ndarray: ...


@dataclass(frozen=True)
class Flat:
    """The even road: h = 0."""

    def height(self, s: ArrayLike) -> np.ndarray:
        return np.zeros_like(np.asarray(s, dtype=float))

    def slope(self, s: ArrayLike) -> np.ndarray:
        return np.zeros_like(np.asarray(s, dtype=float))


@dataclass(frozen=True)
class Sinusoid:
    """Sinusoidal road h = H sin(beta s) (paper Eq. 38).

    At speed V the temporal circular frequency is omega = beta V [rad/s]; the paper uses
    beta = 1 rad/m, so omega equals V numerically.

    Parameters
    ----------
    height : float
        H [m].
    wavenumber : float
        beta [rad/m].
    """

    amplitude: float
    wavenumber: float

    def __init__(self, height: float = 1.0, wavenumber: float = 1.0):
        object.__setattr__(self, "amplitude", errors.road_height("height", height))
        object.__setattr__(self, "wavenumber", errors.wavenumber("wavenumber", wavenumber))

    def height(self, s: ArrayLike) -> np.ndarray:
        return self.amplitude * np.sin(self.wavenumber * np.asarray(s, dtype=float))

    def slope(self, s: ArrayLike) -> np.ndarray:
        beta = self.wavenumber
        return self.amplitude * beta * np.cos(beta * np.asarray(s, dtype=float))


@dataclass(frozen=True)
class HalfSineBump:
    """Single half-sine ramp (paper Eq. 42-1): h = +-H sin(beta s) on 0 <= s <= x0, else 0.

    The road is 0 before the bump (s < 0) too. Each unit sees this profile at its own delayed
    distance s_l = V (t - tau_l). For the paper's rear wheels (tau = (a + b)/V) that gives
    h = sin(beta (V t - (a + b))) on (a + b)/V <= t <= (a + b + x0)/V and 0 otherwise. The
    paper's Eq. 42-3 misprints this as sin(V t) on (a + b)/V < t < x0/V.

    Parameters
    ----------
    height : float
        H [m].
    wavenumber : float
        beta [rad/m].
    length : float, optional
        x0 [m]; default pi/beta (one whole convex bump).
    concave : bool
        Flip the sign (a dip).
    """

    amplitude: float
    wavenumber: float
    length: float
    concave: bool

    def __init__(
        self,
        height: float = 1.0,
        wavenumber: float = 1.0,
        length: float | None = None,
        concave: bool = False,
    ):
        beta = errors.wavenumber("wavenumber", wavenumber)
        object.__setattr__(self, "amplitude", errors.road_height("height", height))
        object.__setattr__(self, "wavenumber", beta)
        object.__setattr__(
            self, "length", math.pi / beta if length is None else errors.positive("length", length)
        )
        object.__setattr__(self, "concave", bool(concave))

    def _signed_inside(self, s: np.ndarray) -> np.ndarray:
        sign = -1.0 if self.concave else 1.0
        return np.where((s >= 0.0) & (s <= self.length), sign * self.amplitude, 0.0)

    def height(self, s: ArrayLike) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return self._signed_inside(s) * np.sin(self.wavenumber * s)

    def slope(self, s: ArrayLike) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return self._signed_inside(s) * self.wavenumber * np.cos(self.wavenumber * s)


@dataclass(frozen=True)
class Step:
    """A kerb: h = H [m] for s >= ``at`` [m], 0 before (H < 0: a step down). Its slope is 0
    except at the edge, where a point contact meets it as a jump (an envelope rounds it off).
    """

    amplitude: float
    at: float

    def __init__(self, height: float = 0.1, at: float = 0.0):
        object.__setattr__(self, "amplitude", errors.road_height("height", height))
        object.__setattr__(self, "at", float(at))

    @property
    def edges(self) -> tuple[float, ...]:
        """Distances [m] where the height jumps (for ``roads.envelope``)."""
        return (self.at,)

    def height(self, s: ArrayLike) -> np.ndarray:
        return np.where(np.asarray(s, dtype=float) >= self.at, self.amplitude, 0.0)

    def slope(self, s: ArrayLike) -> np.ndarray:
        return np.zeros_like(np.asarray(s, dtype=float))


_CSV_HEADER = ("distance_m", "height_m")


class SampledProfile:
    """Profile through samples (distance, height), linearly interpolated.

    Outside [distance[0], distance[-1]] the road is 0 (h and slope), unless ``periodic``: then
    the samples are one period of length distance[-1] - distance[0], repeated for all s, and
    height[-1] must equal height[0], so the road is continuous. ``slope`` is the slope of the
    segment starting at s.

    Parameters
    ----------
    distance : array_like
        Strictly increasing distances [m], at least two, finite.
    height : array_like
        Heights [m] at those distances, finite.
    periodic : bool
        Repeat the samples as one period.

    Raises
    ------
    InputError
        Bad samples.
    """

    def __init__(self, distance: ArrayLike, height: ArrayLike, *, periodic: bool = False):
        d = np.array(distance, dtype=float)
        h = np.array(height, dtype=float)
        if d.ndim != 1 or h.shape != d.shape:
            raise InputError(
                f"distance and height must be 1-D of equal length, got shapes {d.shape}, {h.shape}"
            )
        if d.size < 2:
            raise InputError(f"a sampled profile needs at least 2 samples, got {d.size}")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(h))):
            raise InputError("distance and height must be finite")
        steps = np.diff(d)
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0))
            raise InputError(
                f"distance must be strictly increasing: sample {i + 1} ({d[i + 1]}) "
                f"does not exceed sample {i} ({d[i]})"
            )
        if periodic and h[-1] != h[0]:
            raise InputError(
                f"a periodic profile needs height[-1] == height[0], got {h[-1]} and {h[0]}"
            )
        d.flags.writeable = False
        h.flags.writeable = False
        self._d, self._h, self._periodic = d, h, bool(periodic)
        self._segment_slope = np.diff(h) / steps

    @property
    def distance(self) -> np.ndarray:
        """Sample distances [m] (read-only)."""
        return self._d

    @property
    def height_samples(self) -> np.ndarray:
        """Sample heights [m] (read-only)."""
        return self._h

    @property
    def periodic(self) -> bool:
        return self._periodic

    @property
    def period(self) -> float:
        """``distance[-1] - distance[0]`` [m] (the repeat length when ``periodic``)."""
        return float(self._d[-1] - self._d[0])

    def _local(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Distances mapped into the sampled span, and a mask of those inside it."""
        s = np.asarray(s, dtype=float)
        if self._periodic:
            s = self._d[0] + np.mod(s - self._d[0], self.period)
            return s, np.ones(s.shape, dtype=bool)
        return s, (s >= self._d[0]) & (s <= self._d[-1])

    def height(self, s: ArrayLike) -> np.ndarray:
        s, inside = self._local(s)
        return np.where(inside, np.interp(s, self._d, self._h), 0.0)

    def slope(self, s: ArrayLike) -> np.ndarray:
        s, inside = self._local(s)
        segment = np.clip(np.searchsorted(self._d, s, side="right") - 1, 0, self._d.size - 2)
        return np.where(inside, self._segment_slope[segment], 0.0)

    @classmethod
    def from_csv(cls, path: str | Path, *, periodic: bool = False) -> SampledProfile:
        """Read a CSV with header ``distance_m,height_m`` and one sample per row (as data only).

        Blank lines are skipped. Raises ValueError naming the file and line on a wrong header,
        a row without exactly two fields, a value that is not a finite number, or a distance
        that does not increase.
        """
        path = Path(path)
        distance: list[float] = []
        height: list[float] = []
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:
            raise InputError(
                f"{path}: not a UTF-8 text file (byte {err.start}: {err.reason})"
            ) from None
        except OSError as err:
            raise InputError(f"{path}: cannot be read ({err.strerror or err})") from None
        reader = csv.reader(io.StringIO(text, newline=""))
        header = next(reader, None)
        if header is None or tuple(c.strip() for c in header) != _CSV_HEADER:
            raise InputError(
                f"{path}, line 1: expected header {','.join(_CSV_HEADER)!r}, got {header!r}"
            )
        for row in reader:
            if not row:
                continue
            where = f"{path}, line {reader.line_num}"
            if len(row) != 2:
                raise InputError(f"{where}: expected 2 fields, got {len(row)}: {row!r}")
            try:
                s, h = (float(c) for c in row)
            except ValueError:
                raise InputError(f"{where}: not a number in {row!r}") from None
            if not (math.isfinite(s) and math.isfinite(h)):
                raise InputError(f"{where}: values must be finite, got {row!r}")
            if distance and s <= distance[-1]:
                raise InputError(
                    f"{where}: distance {s} does not exceed the previous {distance[-1]}"
                )
            distance.append(s)
            height.append(h)
        if len(distance) < 2:
            raise InputError(f"{path}: needs at least 2 samples, got {len(distance)}")
        return cls(distance, height, periodic=periodic)

    def to_csv(self, path: str | Path) -> None:
        """Write the samples with header ``distance_m,height_m`` (round-trip exact floats)."""
        with Path(path).open("w", newline="", encoding="utf-8") as f:
            writer = csv.writer(f)
            writer.writerow(_CSV_HEADER)
            writer.writerows(
                (repr(float(s)), repr(float(h))) for s, h in zip(self._d, self._h, strict=True)
            )


# --------------------------------------------------------------------------------------------
# ISO 8608 random roads
# --------------------------------------------------------------------------------------------

ISO8608_BAND = (0.011, 2.83)
"""Spatial-frequency band [cycles/m] over which ISO 8608 states the w = 2 law."""


def _class_value(road_class: str) -> float:
    return ISO8608_CLASSES[road_class_key(road_class)]


def iso8608_psd(n: ArrayLike, road_class: str, *, waviness: float = ISO8608_WAVINESS) -> np.ndarray:
    """One-sided displacement PSD G_d(n) = G_d(n0) (n/n0)^-w of an ISO 8608 road.

    The unbanded law: the variance of h in [n1, n2] is the integral of G_d over [n1, n2].

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m] > 0.
    road_class : str
        "A".."H" (geometric means).
    waviness : float
        w [1].

    Returns
    -------
    numpy.ndarray
        G_d(n) [m^3].
    """
    n = np.asarray(n, dtype=float)
    if not np.all(n > 0.0):
        raise InputError("spatial frequencies n must be > 0 [cycles/m]")
    return _class_value(road_class) * (n / ISO8608_N0) ** (-errors.positive("waviness", waviness))


@dataclass(frozen=True)
class WhiteNoiseIntensity:
    """Level of a white-noise signal w(t) in the three common conventions.

    one_sided_hz  G(f), f >= 0 [unit^2/Hz]: variance in a band df is G df.
    two_sided_hz  S(f) = G/2, f in R [unit^2/Hz]; also the intensity q of the covariance
                  E[w(t) w(t + tau)] = q delta(tau), i.e. the q in the Lyapunov equation
                  A P + P A^T + B q B^T = 0 for dx/dt = A x + B w.
    two_sided_rad S(omega) = q / (2 pi), omega in R [unit^2/(rad/s)].
    """

    one_sided_hz: float
    two_sided_hz: float
    two_sided_rad: float


def road_velocity_intensity(road_class: str, speed: float) -> WhiteNoiseIntensity:
    """White-noise level of the temporal road velocity dh/dt of an ISO 8608 road, w = 2.

    At speed V, f = n V and the velocity PSD is flat: one_sided_hz = (2 pi n0)^2 G_d(n0) V
    [m^2/s^2 per Hz], two_sided_hz = q = half of that [m^2/s], two_sided_rad = q / (2 pi). Only
    the ideal (unbanded) law is white.

    Parameters
    ----------
    road_class : str
        "A".."H".
    speed : float
        V [m/s] > 0.

    Returns
    -------
    WhiteNoiseIntensity
        ``one_sided_hz``, ``two_sided_hz``, ``two_sided_rad``.
    """
    return velocity_intensity(_class_value(road_class), speed)


def velocity_intensity(roughness_m3: float, speed: float) -> WhiteNoiseIntensity:
    """White-noise level of the road velocity of a w = 2 law with G_d(n0) = ``roughness_m3``
    [m^3] at ``speed`` [m/s] (as :func:`road_velocity_intensity`, any roughness > 0)."""
    one_sided = (2.0 * math.pi * ISO8608_N0) ** 2 * errors.positive("roughness", roughness_m3)
    one_sided *= errors.speed("speed", speed)
    return WhiteNoiseIntensity(one_sided, one_sided / 2.0, one_sided / (4.0 * math.pi))


def isotropic_coherency(
    n: ArrayLike, track_width: float, *, waviness: float = ISO8608_WAVINESS
) -> np.ndarray:
    """Coherency rho(n) of two parallel tracks on a homogeneous isotropic surface.

    For a 1-D PSD proportional to n^-w the cross-spectrum of tracks a distance B apart is
    rho(n) G_d(n), rho = 2^(1 - nu) / Gamma(nu) x^nu K_nu(x), nu = w/2, x = 2 pi n B; for w = 2:
    rho = x K_1(x). Model: C. J. Dodds and J. D. Robson, J. Sound Vib. 31(2), 1973; M. A.
    Kamash and J. D. Robson, J. Sound Vib. 57(1), 1978.

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m].
    track_width : float
        B [m].
    waviness : float
        w [1].

    Returns
    -------
    numpy.ndarray
        rho [1], 1 at n -> 0.
    """
    n = np.asarray(n, dtype=float)
    if not np.all(n >= 0.0):
        raise InputError("spatial frequencies n must be >= 0 [cycles/m]")
    nu = errors.positive("waviness", waviness) / 2.0
    x = 2.0 * math.pi * n * errors.positive("track_width", track_width)
    with np.errstate(invalid="ignore", over="ignore"):
        rho = 2.0 ** (1.0 - nu) / special.gamma(nu) * x**nu * special.kv(nu, x)
    # x -> 0 is the limit 1; at large x, kv underflows to 0 (so does rho).
    return np.where(x > 0.0, np.nan_to_num(rho, nan=0.0), 1.0)


@dataclass(frozen=True)
class _SpectralGrid:
    """One period of an FFT synthesis: n_samples at spacing dx, cosine amplitudes per bin."""

    n_samples: int
    dx: float
    frequency: np.ndarray  # [cycles/m], rfft bins
    amplitude: np.ndarray  # [m], 0 outside the band


def _spectral_grid(
    road_class: str, length: float, dx: float, band: tuple[float, float], waviness: float
) -> _SpectralGrid:
    length = errors.positive("length", length)
    dx = errors.positive("dx", dx)
    n1, n2 = errors.spatial_band("band", band)
    if n2 >= 0.5 / dx:
        raise InputError(
            f"band upper limit {n2} cycles/m must be below the Nyquist frequency 1/(2 dx) = "
            f"{0.5 / dx} cycles/m; reduce dx"
        )
    n_samples = fft.next_fast_len(math.ceil(length / dx - 1e-9))
    errors.check_memory(  # measured: ~15 doubles per sample for a pair of tracks
        16 * 8.0 * n_samples,
        f"a random road of {length:g} m at dx = {dx:g} m ({n_samples:.3g} samples)",
        "shorten the road (speed x duration) or use a larger dx",
    )
    frequency = fft.rfftfreq(n_samples, dx)
    if n1 * n_samples * dx < 1.0:
        raise InputError(
            f"length {length} m resolves spatial frequencies only down to 1/length; "
            f"the band starts at {n1} cycles/m, so use length >= {1.0 / n1:.4g} m"
        )
    inband = (frequency >= n1) & (frequency <= n2)
    amplitude = np.zeros_like(frequency)
    # h = sum a_k cos(2 pi n_k s + phi_k) with a_k^2 / 2 = G_d(n_k) dn: variance = int G_d dn.
    amplitude[inband] = np.sqrt(
        2.0 * iso8608_psd(frequency[inband], road_class, waviness=waviness) / (n_samples * dx)
    )
    return _SpectralGrid(n_samples, dx, frequency, amplitude)


def _synthesise(grid: _SpectralGrid, coefficients: np.ndarray) -> SampledProfile:
    """Periodic profile sum Re(c_k exp(2 pi i n_k s)) on the grid, closing sample appended."""
    h = fft.irfft(coefficients * (grid.n_samples / 2.0), grid.n_samples)
    distance = np.arange(grid.n_samples + 1) * grid.dx
    return SampledProfile(distance, np.append(h, h[0]), periodic=True)


def _random_phasors(rng: np.random.Generator, size: int) -> np.ndarray:
    return np.exp(1j * rng.uniform(0.0, 2.0 * math.pi, size))


def iso8608_profile(
    road_class: str,
    length: float,
    *,
    dx: float = 0.05,
    band: tuple[float, float] = ISO8608_BAND,
    seed: int | np.random.Generator = 0,
    waviness: float = ISO8608_WAVINESS,
) -> SampledProfile:
    """Random ISO 8608 profile with one-sided PSD G_d(n) inside ``band``, zero outside.

    Spectral representation (Shinozuka): h(s) = sum_k a_k cos(2 pi n_k s + phi_k) on the FFT
    grid n_k = k / P, a_k = sqrt(2 G_d(n_k) / P) in the band, phases uniform on [0, 2 pi) from
    ``numpy.random.default_rng(seed)``, P = N dx >= length. The result is one whole period, a
    *periodic* SampledProfile, continuous for every s; its mean is exactly 0.

    Parameters
    ----------
    road_class : str
        "A".."H" (geometric means of ``ISO8608_CLASSES``).
    length : float
        Least profile length [m] (>= 1 / band[0]).
    dx : float
        Sample spacing [m], band[1] < 1/(2 dx).
    band : tuple of float
        (n1, n2) [cycles/m].
    seed : int or numpy.random.Generator
        Seed of the phases.
    waviness : float
        w [1] (ISO classes are for w = 2).

    Returns
    -------
    SampledProfile
        Periodic, N + 1 samples at spacing ``dx``.

    Raises
    ------
    InputError
        Bad class, length, spacing or band.
    """
    grid = _spectral_grid(road_class, length, dx, band, waviness)
    rng = np.random.default_rng(seed)
    return _synthesise(grid, grid.amplitude * _random_phasors(rng, grid.frequency.size))


def iso8608_tracks(
    road_class: str,
    length: float,
    *,
    track_width: float,
    tracks: Literal["independent", "identical", "coherent"] = DEFAULTS.tracks,
    dx: float = 0.05,
    band: tuple[float, float] = ISO8608_BAND,
    seed: int | np.random.Generator = 0,
    waviness: float = ISO8608_WAVINESS,
) -> tuple[SampledProfile, SampledProfile]:
    """Left and right ISO 8608 tracks a distance ``track_width`` apart: (left, right).

    Both tracks have the PSD of ``iso8608_profile`` (same grid, same arguments); the left track
    is exactly ``iso8608_profile`` with the same seed. Per frequency bin, with L_k the left
    coefficient and W_k an independent one of the same amplitude,
    R_k = rho_k L_k + sqrt(1 - rho_k^2) W_k, so the expected cross-spectrum is rho G_d and the
    magnitude-squared coherence rho^2, with ``tracks`` (``options.TRACKS``)
      "identical":   rho = 1 (right = left),
      "independent": rho = 0,
      "coherent":    rho = ``isotropic_coherency(n, track_width, waviness)`` (Dodds and Robson's
                     isotropic surface; parameter-free, set by the PSD and the track width).
    For 0 < rho < 1 the right track's bin amplitudes are random (E|R_k|^2 = a_k^2), so its PSD
    matches G_d in expectation rather than bin by bin. The isotropic coherency belongs to the
    unbanded law; here it is applied bin by bin inside the band.

    Parameters
    ----------
    road_class : str
        "A".."H".
    length : float
        Least profile length [m].
    track_width : float
        Distance between the tracks [m].
    tracks : {"independent", "identical", "coherent"}
        How the tracks are related (``options.TRACKS``).
    dx : float
        Sample spacing [m].
    band : tuple of float
        (n1, n2) [cycles/m].
    seed : int or numpy.random.Generator
        Seed of the phases.
    waviness : float
        w [1].

    Returns
    -------
    tuple of SampledProfile
        (left, right).

    Raises
    ------
    InputError
        Bad arguments.
    """
    tracks = RoadOptions(tracks=tracks).tracks  # checked as every road option
    track_width = errors.positive("track_width", track_width)
    grid = _spectral_grid(road_class, length, dx, band, waviness)
    rng = np.random.default_rng(seed)
    left = grid.amplitude * _random_phasors(rng, grid.frequency.size)
    independent = grid.amplitude * _random_phasors(rng, grid.frequency.size)
    if tracks == "identical":
        rho = np.ones_like(grid.frequency)
    elif tracks == "independent":
        rho = np.zeros_like(grid.frequency)
    else:
        rho = isotropic_coherency(grid.frequency, track_width, waviness=waviness)
    right = rho * left + np.sqrt(1.0 - rho**2) * independent
    return _synthesise(grid, left), _synthesise(grid, right)


def iso8608_lines(
    road_class: str,
    length: float,
    lateral: ArrayLike,
    *,
    tracks: Literal["independent", "identical", "coherent"] = DEFAULTS.tracks,
    dx: float = 0.05,
    band: tuple[float, float] = ISO8608_BAND,
    seed: int | np.random.Generator = 0,
    waviness: float = ISO8608_WAVINESS,
) -> list[SampledProfile]:
    """ISO 8608 profiles of parallel road lines at any lateral positions, one per line.

    Every line has the PSD of :func:`iso8608_profile` (same grid and arguments). Per
    frequency bin the lines' coefficients are F z with z independent coefficients of that
    amplitude (uniform phases, drawn line by line from ``numpy.random.default_rng(seed)``)
    and F F^T = R, R_ij = rho(n, |y_i - y_j|): 1 ("identical"), 0 off the diagonal
    ("independent"), or :func:`isotropic_coherency` at each pair's own separation
    ("coherent"); F from the eigen-decomposition of R (R is positive semidefinite).

    Parameters
    ----------
    road_class : str
        ISO 8608 class "A".."H".
    length : float
        Road length [m] (>= 1 / band[0]).
    lateral : array_like
        Lateral positions y of the lines [m] (distinct).
    tracks : {"independent", "identical", "coherent"}
        How the lines are related (``options.TRACKS``).
    dx : float
        Sample spacing [m], band[1] < 1 / (2 dx).
    band : tuple of float
        (n1, n2) [cycles/m] of the profile's spectrum.
    seed : int or numpy.random.Generator
        Seed of the random phases.
    waviness : float
        Waviness w of the law G_d(n0) (n/n0)^-w.

    Returns
    -------
    list of SampledProfile
        One periodic profile per line, in the order of ``lateral``.

    Raises
    ------
    InputError
        Bad class, length, spacing, band, tracks or positions.
    """
    tracks = RoadOptions(tracks=tracks).tracks  # checked as every road option
    y = _positions("lateral", lateral)
    grid = _spectral_grid(road_class, length, dx, band, waviness)
    rng = np.random.default_rng(seed)
    draws = np.array([_random_phasors(rng, grid.frequency.size) for _ in y]) * grid.amplitude
    m = y.size
    if tracks == "identical":
        draws[1:] = draws[0]
        return [_synthesise(grid, d) for d in draws]
    if tracks == "independent" or m == 1:
        return [_synthesise(grid, d) for d in draws]
    gap = np.abs(y[:, None] - y[None, :])
    inband = grid.amplitude > 0.0
    R = np.broadcast_to(np.eye(m), (grid.frequency.size, m, m)).copy()
    for i in range(m):
        for j in range(i + 1, m):
            rho = isotropic_coherency(grid.frequency[inband], gap[i, j], waviness=waviness)
            R[inband, i, j] = R[inband, j, i] = rho
    lam, V = np.linalg.eigh(R)
    F = V * np.sqrt(np.maximum(lam, 0.0))[:, None, :]
    coefficients = np.einsum("fij,jf->if", F, draws)
    return [_synthesise(grid, c) for c in coefficients]


# --------------------------------------------------------------------------------------------
# Per-unit road input
# --------------------------------------------------------------------------------------------


def _positions(name: str, x: ArrayLike) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise InputError(f"{name} must be a non-empty 1-D sequence, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError(f"{name} must be finite")
    return x


def unit_delays(x_positions: ArrayLike, speed: float) -> np.ndarray:
    """tau_l = (x_front - x_l) / V [s], x_front = max x_l [m], V = speed [m/s] > 0."""
    x = _positions("x_positions", x_positions)
    return (x.max() - x) / errors.speed("speed", speed)


def _unit_mask(units_hit: Iterable[int], n_units: int) -> np.ndarray:
    """Boolean mask from 1-based unit numbers, each in 1..n_units and listed once."""
    mask = np.zeros(n_units, dtype=bool)
    for u in units_hit:
        if isinstance(u, bool) or not isinstance(u, (int, np.integer)):
            raise InputError(f"unit numbers must be integers (1-based), got {u!r}")
        if not 1 <= u <= n_units:
            raise InputError(f"unit number {u} out of range 1..{n_units}")
        if mask[u - 1]:
            raise InputError(f"unit number {u} listed twice")
        mask[u - 1] = True
    return mask


def hit_units(
    y_positions: ArrayLike, which: Literal["all", "right", "left"] | Iterable[int]
) -> tuple[int, ...]:
    """1-based numbers of the units that meet a profile.

    "all"; "right": units with y < 0; "left": units with y > 0 (ISO 8855, y to the left);
    or an explicit iterable of 1-based unit numbers (validated against the unit count).
    """
    y = _positions("y_positions", y_positions)
    if isinstance(which, str):
        masks = {"all": np.ones(y.size, dtype=bool), "right": y < 0.0, "left": y > 0.0}
        if which not in masks:
            raise InputError(f"which must be 'all', 'right', 'left' or unit numbers, got {which!r}")
        mask = masks[which]
    else:
        mask = _unit_mask(which, y.size)
    return tuple(int(i) + 1 for i in np.flatnonzero(mask))


class RoadInput:
    """Road heights and velocities at N units: unit l sees ``profiles[l]`` at s = V (t - tau_l).

    Parameters
    ----------
    profiles : sequence of RoadProfile
        One profile per unit.
    delays_s : array_like, shape (N,)
        Delays tau_l [s] (finite).
    speed : float
        Speed V [m/s] > 0.

    Raises
    ------
    InputError
        Mismatched lengths, a non-finite delay or a bad speed.
    """

    def __init__(self, profiles: Sequence[RoadProfile], delays_s: ArrayLike, speed: float):
        profiles = tuple(profiles)
        for p in profiles:
            if not isinstance(p, RoadProfile):
                raise TypeError(f"{p!r} is not a road profile (needs height(s) and slope(s))")
        delays = _positions("delays_s", delays_s)
        if delays.size != len(profiles):
            raise InputError(f"{len(profiles)} profiles but {delays.size} delays")
        delays.flags.writeable = False
        self.profiles = profiles
        self.delays_s = delays
        self.speed = errors.speed("speed", speed)

    @property
    def n_units(self) -> int:
        return len(self.profiles)

    def distances(self, t: ArrayLike) -> np.ndarray:
        """s_l(t) = V (t - tau_l) [m], shape (N, nt) for times t [s] (flattened to 1-D)."""
        t = np.ravel(np.asarray(t, dtype=float))
        return self.speed * (t[None, :] - self.delays_s[:, None])

    def heights(self, t: ArrayLike) -> np.ndarray:
        """h_l(t) [m], shape (N, nt)."""
        s = self.distances(t)
        return np.stack([p.height(s_l) for p, s_l in zip(self.profiles, s, strict=True)])

    def surface_heights(self, t: ArrayLike) -> np.ndarray:
        """The surface under each wheel centre [m], shape (N, nt): each profile's
        ``centre_height`` where it has one (a tire's envelope of a surface), else ``heights``."""
        s = self.distances(t)
        return np.stack(
            [
                getattr(p, "centre_height", p.height)(s_l)
                for p, s_l in zip(self.profiles, s, strict=True)
            ]
        )

    def rates(self, t: ArrayLike) -> np.ndarray:
        """dh_l/dt = V slope(s_l(t)) [m/s], shape (N, nt)."""
        s = self.distances(t)
        return self.speed * np.stack(
            [p.slope(s_l) for p, s_l in zip(self.profiles, s, strict=True)]
        )


def road_input(
    x_positions: ArrayLike, speed: float, profile_per_unit: Sequence[RoadProfile]
) -> RoadInput:
    """The road input of units at ``x_positions``, each delayed by its distance behind the front.

    Parameters
    ----------
    x_positions : array_like, shape (N,)
        Unit x positions [m].
    speed : float
        Speed V [m/s].
    profile_per_unit : sequence of RoadProfile
        One profile per unit.

    Returns
    -------
    RoadInput
        With the delays of ``unit_delays(x_positions, speed)``.
    """
    return RoadInput(profile_per_unit, unit_delays(x_positions, speed), speed)


def pattern_road_input(
    x_positions: ArrayLike,
    y_positions: ArrayLike,
    speed: float,
    profile: RoadProfile,
    which: Literal["all", "right", "left"] | Iterable[int] = "all",
) -> RoadInput:
    """``profile`` on the units chosen by ``hit_units(y_positions, which)``, Flat() elsewhere."""
    x = _positions("x_positions", x_positions)
    y = _positions("y_positions", y_positions)
    if x.size != y.size:
        raise InputError(f"{x.size} x positions but {y.size} y positions")
    hit = set(hit_units(y, which))
    return road_input(x, speed, [profile if u in hit else Flat() for u in range(1, x.size + 1)])


def track_road_input(
    x_positions: ArrayLike,
    y_positions: ArrayLike,
    speed: float,
    left: RoadProfile,
    right: RoadProfile,
) -> RoadInput:
    """Two-track road: units with y > 0 see ``left``, units with y < 0 see ``right``."""
    x = _positions("x_positions", x_positions)
    y = _positions("y_positions", y_positions)
    if x.size != y.size:
        raise InputError(f"{x.size} x positions but {y.size} y positions")
    if np.any(y == 0.0):
        raise InputError("a unit with y = 0 is on neither track")
    return road_input(x, speed, [left if yl > 0.0 else right for yl in y])


def harmonic_road_phasors(
    x_positions: ArrayLike, units_hit: Iterable[int], wavenumber: float
) -> np.ndarray:
    """Complex road amplitudes for a unit sinusoid of wavenumber beta [rad/m].

    h_l(t) = Im{Hhat_l exp(j omega t)}, omega = beta V, with
    Hhat_l = exp(-j beta (x_front - x_l)) for the 1-based ``units_hit`` and 0 for the others;
    this is ``Sinusoid(1, beta)`` seen through ``unit_delays`` (independent of V). The road
    velocity amplitude is j omega Hhat_l.
    """
    x = _positions("x_positions", x_positions)
    beta = errors.wavenumber("wavenumber", wavenumber)
    mask = _unit_mask(units_hit, x.size)
    return np.where(mask, np.exp(-1j * beta * (x.max() - x)), 0.0 + 0.0j)
