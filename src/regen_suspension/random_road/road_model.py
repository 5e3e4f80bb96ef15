"""The road model: white noises -> per-unit road velocities and the bounded road heights.

Track models, coherence, wheelbase delays and the band filter as in the package docstring
(:mod:`regen_suspension.random_road`); the unbounded (random-walk) part of the heights is
returned separately as ``RoadModel.random_walk``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import control as ct
import numpy as np

from ..errors import IllConditionedError, InputError
from ..model import VehicleModel
from ..model.state_space import pade_delay, pade_order
from .spec import RoadSpec
from .tolerances import POSITION_TOL, STATIC_RTOL

__all__ = [
    "COHERENCE_RTOL",
    "COHERENCE_XC",
    "RoadModel",
    "band_filter",
    "coherence_factor",
    "coherence_model",
    "road_system",
]

# Coherence model rho(x) ~ x_c^2 / (x_c^2 + x^2), x = 2 pi n B: the minimax fit to the
# isotropic x K_1(x) (max error 0.033 over all x; see docs/random-road.md and the tests).
COHERENCE_XC = 1.1825


class _Lti(NamedTuple):
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    @classmethod
    def gain(cls, D) -> _Lti:
        D = np.atleast_2d(np.asarray(D, dtype=float))
        return cls(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D)

    @classmethod
    def of(cls, sys: ct.StateSpace) -> _Lti:
        return cls(*(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D)))

    def then(self, other: _Lti) -> _Lti:
        """Series connection: ``other`` after ``self``."""
        n1, n2 = self.A.shape[0], other.A.shape[0]
        A = np.block([[self.A, np.zeros((n1, n2))], [other.B @ self.C, other.A]])
        B = np.vstack([self.B, other.B @ self.D])
        C = np.hstack([other.D @ self.C, other.C])
        return _Lti(A, B, C, other.D @ self.D)


def _block_diag(parts: list[_Lti]) -> _Lti:
    from scipy.linalg import block_diag

    return _Lti(*(block_diag(*(getattr(p, k) for p in parts)) for k in "ABCD"))


def band_filter(spec: RoadSpec) -> ct.StateSpace | None:
    """The band filter F_b(s) = HP2(s) LP2(s) of a banded road, or None for the ideal road.

    Butterworth second order, corners n1 V and n2 V [Hz]. The road velocity of a banded road
    is F_b applied to the white road velocity, so its one-sided PSD is G_v |F_b(j 2 pi f)|^2;
    F_b(0) = 0 makes road heights stationary.

    Parameters
    ----------
    spec : RoadSpec
        The road (its ``band`` [cycles/m] and ``speed`` [m/s]).

    Returns
    -------
    control.StateSpace or None
        The filter, or None without a band.
    """
    if spec.band is None:
        return None
    w1, w2 = (2.0 * math.pi * f for f in spec.band_hz)
    r2 = math.sqrt(2.0)
    hp = ct.tf([1.0, 0.0, 0.0], [1.0, r2 * w1, w1**2])
    lp = ct.tf([w2**2], [1.0, r2 * w2, w2**2])
    return ct.ss(hp * lp)


def coherence_model(track_width: float, speed: float) -> tuple[ct.TransferFunction, ...]:
    """Sum and difference filters (F_s, F_d) of the left/right coherence model.

    v_left = F_s w_s + F_d w_d, v_right = F_s w_s - F_d w_d with w_s, w_d independent white
    noises of the road's intensity. With omega_c = x_c V / B [rad/s]:
    F_d = (1/sqrt2) s / (s + omega_c) and F_s = (omega_c + s/sqrt2) / (s + omega_c), so
    |F_s|^2 + |F_d|^2 = 1 (each track keeps the exact ISO 8608 spectrum) and the coherency is
    rho = |F_s|^2 - |F_d|^2 = x_c^2 / (x_c^2 + x^2), x = 2 pi n B = omega B / V.

    Parameters
    ----------
    track_width : float
        Distance B between the left and right tracks [m].
    speed : float
        Speed V [m/s].

    Returns
    -------
    tuple of control.TransferFunction
        (F_s, F_d).
    """
    wc = COHERENCE_XC * float(speed) / float(track_width)
    r2 = math.sqrt(2.0)
    return ct.tf([1.0 / r2, wc], [1.0, wc]), ct.tf([1.0 / r2, 0.0], [1.0, wc])


COHERENCE_RTOL = 1e-4
"""Largest |G G^H - R| accepted of the multi-line coherence factor (:func:`coherence_factor`),
far below the coherence model's own error against the isotropic surface (0.033)."""
_COHERENCE_EPS = 1e-8  # the regularisation of the factor's spectrum (well below the check)


def coherence_factor(lateral: np.ndarray, speed: float) -> ct.StateSpace:
    """Stable G with G(j w) G(j w)^H = R(w) for road lines at ``lateral`` y [m] (distinct).

    R_ij = x_c^2 / (x_c^2 + x_ij^2), x_ij = w |y_i - y_j| / V (the coherence model of
    :func:`coherence_model` at each pair's own separation), R_ii = 1: line i's velocity is
    (G w)_i with w white noises of the road's intensity, so each line keeps the exact
    spectrum, and at zero frequency all lines are one (R(0) = 1 1^T), exactly as in G(0).

    Construction: in the coordinates (v_1, v_k - v_1) the differences vanish at zero
    frequency, so write v = T D(s) G~(s) w with D = diag(1, s / (s + a), ...) and factor
    R~ = D^-1 T^-1 R T^-T D^-H, which is finite and positive definite but at w = 0 (where it
    is regularised by 1e-8 I): R~(s) = K + sum_c [R_c / (s + c) + R_c^T / (c - s)] over the
    pair corners c = x_c V / |y_i - y_j| (residues from R's, D analytic there), and
    G~ = L + C (sI - A)^-1 (B - P C^T) L^-T with L L^T = K and P the stabilising solution of
    the positive-real Riccati equation (scipy's ``solve_continuous_are``). Checked: max
    |G G^H - R| on a frequency grid <= ``COHERENCE_RTOL``.

    Parameters
    ----------
    lateral : array_like
        Lateral positions y of the distinct road lines [m].
    speed : float
        Road speed V [m/s].

    Returns
    -------
    control.StateSpace
        G: inputs the lines' white noises, outputs the lines' road velocities (per unit of
        the white noise's intensity).

    Raises
    ------
    IllConditionedError
        The factor misses the coherence model by more than ``COHERENCE_RTOL`` (lines too
        close together for double precision).
    """
    from scipy.linalg import block_diag, solve_continuous_are

    y = np.asarray(lateral, dtype=float)
    m = y.size
    pairs = [(i, j) for i in range(m) for j in range(i + 1, m)]
    corner = np.array([COHERENCE_XC * speed / abs(y[i] - y[j]) for i, j in pairs])
    a = float(np.exp(np.mean(np.log(corner)))) if pairs else 1.0
    T = np.eye(m)
    T[1:, 0] = 1.0  # v = T (v_1, d_2, ..., d_m), d_k = v_k - v_1
    Tinv = np.linalg.inv(T)

    def undo(s: complex) -> np.ndarray:  # D(s)^-1 = diag(1, (s + a) / s)
        return np.diag([1.0] + [(s + a) / s] * (m - 1))

    blocks_A, blocks_B, blocks_C = [], [], []
    for (i, j), c in zip(pairs, corner, strict=True):
        E = np.zeros((m, m))
        E[i, j] = E[j, i] = c / 2.0  # residue of R at s = -c
        residue = (undo(-c) @ Tinv @ E @ Tinv.T @ undo(c).T).real
        U, S, Vt = np.linalg.svd(residue)
        r = int(np.sum(S > 1e-14 * S.max()))
        blocks_A.append(-c * np.eye(r))
        blocks_B.append(S[:r, None] * Vt[:r])
        blocks_C.append(U[:, :r])
    A = block_diag(*blocks_A) if pairs else np.zeros((0, 0))
    B = np.vstack(blocks_B) if pairs else np.zeros((0, m))
    C = np.hstack(blocks_C) if pairs else np.zeros((m, 0))
    K = Tinv @ Tinv.T + _COHERENCE_EPS * np.eye(m)
    L = np.linalg.cholesky(K)
    if pairs:
        Kinv = np.linalg.inv(K)
        # (A - B K^-1 C) P + P (.)^T + P C^T K^-1 C P + B K^-1 B^T = 0, as X = -P
        X = solve_continuous_are((A - B @ Kinv @ C).T, C.T, -B @ Kinv @ B.T, K)
        Bg = (B + X @ C.T) @ np.linalg.inv(L).T  # (B - P C^T) L^-T
    else:
        Bg = B
    shaped = _Lti(A, Bg, C, L)
    lag = _Lti(-a * np.eye(m - 1), np.eye(m - 1), -a * np.eye(m - 1), np.eye(m - 1))
    D_s = _block_diag([_Lti.gain([[1.0]]), lag]) if m > 1 else _Lti.gain([[1.0]])
    G = shaped.then(D_s).then(_Lti.gain(T))
    w = np.geomspace(1e-3, 1e3, 61) * max(corner.max(initial=1.0), 1.0)
    sys = ct.ss(*G)
    response = np.moveaxis(sys(1j * w), -1, 0)  # (nw, m, m)
    gap = np.abs(y[:, None] - y[None, :])
    exact = COHERENCE_XC**2 / (COHERENCE_XC**2 + (w[:, None, None] * gap / speed) ** 2)
    error = float(np.abs(response @ np.conj(np.swapaxes(response, 1, 2)) - exact).max())
    if not error <= COHERENCE_RTOL:
        raise IllConditionedError(
            f"coherence of {m} lateral lines: the spectral factor misses the coherence model by "
            f"{error:.2g} (tolerance {COHERENCE_RTOL:g}); lines too close for double precision"
        )
    return sys


def position_groups(values: np.ndarray) -> np.ndarray:
    """Group index per value; values within POSITION_TOL share a group (first-seen order)."""
    reps: list[float] = []
    index = np.empty(values.size, dtype=int)
    for i, v in enumerate(values):
        for g, r in enumerate(reps):
            if abs(v - r) <= POSITION_TOL:
                index[i] = g
                break
        else:
            reps.append(float(v))
            index[i] = len(reps) - 1
    return index


def _highest_natural_frequency(model: VehicleModel) -> float:
    """Highest undamped natural frequency [Hz] of the vehicle (sqrt of max eig(K, M))."""
    m = model.matrices
    return math.sqrt(np.linalg.eigvals(np.linalg.solve(m.M, m.K)).real.max()) / (2.0 * math.pi)


@dataclass(frozen=True)
class RoadModel:
    """Stable road model driven by white noises w, each of two-sided intensity ``intensity``.

    The full road heights are h = random_walk @ int w dt + h_out.

    Attributes
    ----------
    system : control.StateSpace
        Inputs ``w_1..w_m``; outputs ``hdot_1..hdot_N`` [m/s] and ``h_1..h_N`` [m], the bounded
        part of the road heights.
    random_walk : numpy.ndarray, shape (N, m)
        Gamma, the random-walk part of the heights.
    intensity : float
        Two-sided intensity q of each white noise [m^2/s].
    pade_orders : dict of float to int
        Pade order per delay [s] (empty without wheelbase delay).
    """

    system: ct.StateSpace
    random_walk: np.ndarray
    intensity: float
    pade_orders: dict[float, int] = field(default_factory=dict)


def road_system(model: VehicleModel, spec: RoadSpec) -> RoadModel:
    """The road model of ``spec`` for the units of ``model`` (see the module docstring).

    It depends on the vehicle only through the unit positions and (for the Pade order of
    wheelbase delays) its highest natural frequency, so it is cached on those: a design sweep
    over dampings or stiffnesses reuses it. The returned model is shared; do not mutate it.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    spec : RoadSpec
        The road.

    Returns
    -------
    RoadModel
        White noises -> road velocities and bounded heights per unit.

    Raises
    ------
    InputError
        A road the model cannot represent (e.g. a bad band).
    """
    units = model.vehicle.units
    f_max = spec.pade_f_max or (
        2.0 * _highest_natural_frequency(model) if spec.wheelbase_delay else 0.0
    )
    return _road_system(tuple(u.x for u in units), tuple(u.y for u in units), f_max, spec)


@lru_cache(maxsize=256)
def _road_system(
    x_units: tuple[float, ...], y_units: tuple[float, ...], f_max: float, spec: RoadSpec
) -> RoadModel:
    N = len(x_units)
    x = np.array(x_units)
    y = np.array(y_units)
    lines = np.zeros(N, dtype=int) if spec.tracks == "identical" else position_groups(y)
    n_lines = int(lines.max()) + 1
    axles = np.zeros(N, dtype=int) if spec.wheelbase_delay else position_groups(x)
    n_axles = int(axles.max()) + 1

    # Track signals: one velocity per (axle group, line), from that group's own noises.
    if spec.tracks == "coherent" and n_lines != 2:  # every pair at its own separation
        lateral = np.array([y[np.argmax(lines == g)] for g in range(n_lines)])
        per_group = _Lti.of(coherence_factor(lateral, spec.speed))
    elif spec.tracks == "coherent":  # the closed form of two lines
        width = float(np.ptp(y))
        f_s, f_d = coherence_model(width, spec.speed)
        mix = _block_diag([_Lti.of(ct.ss(f_s)), _Lti.of(ct.ss(f_d))])
        # line 0 = sum + difference, line 1 = sum - difference (which is left is immaterial:
        # the difference noise is symmetric)
        sign = np.array([[1.0, 1.0], [1.0, -1.0]])
        per_group = mix.then(_Lti.gain(sign))
    else:
        per_group = _Lti.gain(np.eye(n_lines) if spec.tracks == "independent" else [[1.0]])
    tracks = _block_diag([per_group] * n_axles)
    n_w = tracks.B.shape[1]

    # A spectrum other than w = 2: each white noise through the shaping filter first (all
    # filters here are single-channel and linear, so the order of the series is immaterial).
    shaping = spec.shaping
    if shaping is not None:
        tracks = _block_diag([_Lti(*shaping.state_space(spec.speed))] * n_w).then(tracks)

    band = band_filter(spec)
    if band is not None:
        tracks = _block_diag([_Lti.of(band)] * n_w).then(tracks)

    # Per unit: its track signal (group g, line k -> index g n_lines + k), delayed if asked.
    # Units on the same signal with the same delay share one delay branch.
    signal = axles * n_lines + lines
    delays = (x.max() - x) / spec.speed if spec.wheelbase_delay else np.zeros(N)
    keys = [(int(signal[i]), round(float(delays[i]), 12)) for i in range(N)]
    branches = list(dict.fromkeys(keys))
    pade_orders: dict[float, int] = {}
    parts: list[_Lti] = []
    for _, tau in branches:
        if tau > 0.0:
            try:
                order = pade_order(tau, f_max, spec.pade_phase_tol)
            except InputError as err:
                top = "the set" if spec.pade_f_max else "twice the vehicle's highest natural"
                raise InputError(
                    f"the wheelbase delay at {spec.speed:g} m/s cannot be represented: {err}, "
                    f"{top} frequency; drive faster or model the road without the delay "
                    "(CLI: --no-wheelbase-delay)"
                ) from None
            pade_orders[tau] = order
            parts.append(_Lti.of(pade_delay(tau, order)))
        else:
            parts.append(_Lti.gain([[1.0]]))
    select = np.zeros((len(branches), tracks.C.shape[0]))
    select[np.arange(len(branches)), [sig for sig, _ in branches]] = 1.0
    pick = np.zeros((N, len(branches)))
    pick[np.arange(N), [branches.index(k) for k in keys]] = 1.0
    velocity = tracks.then(_Lti.gain(select)).then(_block_diag(parts)).then(_Lti.gain(pick))

    # h = T(0) int w + C A^-1 x: T(s) - T(0) = s C A^-1 (sI - A)^-1 B.
    A, B, C, D = velocity
    if A.shape[0]:
        C_height = np.linalg.solve(A.T, C.T).T
        gamma = D - C_height @ B
    else:
        C_height = np.zeros((N, 0))
        gamma = D.copy()
    if band is not None:
        gamma = np.zeros_like(gamma)  # F_b(0) = 0 exactly
    gamma[np.abs(gamma) <= STATIC_RTOL * max(np.abs(gamma).max(), 1.0)] = 0.0
    names = [f"{i}" for i in range(1, N + 1)]
    system = ct.ss(
        A,
        B,
        np.vstack([C, C_height]),
        np.vstack([D, np.zeros_like(D)]),
        inputs=[f"w_{j}" for j in range(1, n_w + 1)],
        outputs=[f"hdot_{n}" for n in names] + [f"h_{n}" for n in names],
        states=[f"road_x{i}" for i in range(A.shape[0])],
        name="road",
    )
    return RoadModel(system, gamma, spec.intensity.two_sided_hz, pade_orders)
