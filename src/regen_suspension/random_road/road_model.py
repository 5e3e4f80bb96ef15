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

from ..errors import InputError
from ..model import VehicleModel
from ..model.state_space import pade_delay, pade_order
from .spec import RoadSpec
from .tolerances import POSITION_TOL, STATIC_RTOL

__all__ = ["COHERENCE_XC", "RoadModel", "band_filter", "coherence_model", "road_system"]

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
    """F_b(s) = HP2(s) LP2(s): Butterworth 2nd order, corners n1 V and n2 V [Hz], or None.

    The road velocity of a banded road is F_b applied to the white road velocity, so its
    one-sided PSD is G_v |F_b(j 2 pi f)|^2. F_b(0) = 0 makes road heights stationary.
    """
    if spec.band is None:
        return None
    w1, w2 = (2.0 * math.pi * f for f in spec.band_hz)
    r2 = math.sqrt(2.0)
    hp = ct.tf([1.0, 0.0, 0.0], [1.0, r2 * w1, w1**2])
    lp = ct.tf([w2**2], [1.0, r2 * w2, w2**2])
    return ct.ss(hp * lp)


def coherence_model(track_width: float, speed: float) -> tuple[ct.TransferFunction, ...]:
    """(F_s, F_d): sum and difference filters of the left/right coherence model.

    v_left = F_s w_s + F_d w_d, v_right = F_s w_s - F_d w_d with w_s, w_d independent white
    noises of the road's intensity. With omega_c = x_c V / B [rad/s]:
    F_d = (1/sqrt2) s / (s + omega_c) and F_s = (omega_c + s/sqrt2) / (s + omega_c), so
    |F_s|^2 + |F_d|^2 = 1 (each track keeps the exact ISO 8608 spectrum) and the coherency is
    rho = |F_s|^2 - |F_d|^2 = x_c^2 / (x_c^2 + x^2), x = 2 pi n B = omega B / V.
    """
    wc = COHERENCE_XC * float(speed) / float(track_width)
    r2 = math.sqrt(2.0)
    return ct.tf([1.0 / r2, wc], [1.0, wc]), ct.tf([1.0 / r2, 0.0], [1.0, wc])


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
    """Stable road model driven by white noises w (two-sided intensity ``intensity`` each).

    system: inputs ``w_1..w_m``, outputs ``hdot_1..hdot_N`` [m/s] and ``h_1..h_N`` [m], the
    bounded part of the road heights; the full heights are h = random_walk @ int w dt + h_out.
    pade_orders: Pade order per delay [s] (empty without wheelbase delay).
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
    if spec.tracks == "coherent" and n_lines != 2:
        raise InputError(
            f"tracks='coherent' needs the units on exactly two lateral lines (left and right "
            f"tracks), got {n_lines}"
        )
    axles = np.zeros(N, dtype=int) if spec.wheelbase_delay else position_groups(x)
    n_axles = int(axles.max()) + 1

    # Track signals: one velocity per (axle group, line), from that group's own noises.
    if spec.tracks == "coherent":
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
            order = pade_order(tau, f_max, spec.pade_phase_tol)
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
