"""Stationary random-road response from one Lyapunov solution (ISO 8608, waviness 2).

Conventions (derived in ``docs/random-road.md``):

- With waviness w = 2 the temporal road velocity dh/dt of every track is white. Its one-sided
  PSD is (2 pi n0)^2 G_d(n0) V [m^2/s^2 per Hz] (``roads.road_velocity_intensity``); the
  white noises w_j driving the road model have the two-sided intensity q = half of that
  [m^2/s]: E[w_j(t) w_k(t')] = q delta_jk delta(t - t').
- The road model (:func:`road_system`) is a stable LTI system from w to the per-unit road
  velocities hdot_l and to the bounded part of the road heights; the unbounded part of h is a
  random walk, h = Gamma int w dt + h_bounded, with ``random_walk`` = Gamma.
- The vehicle is the quasi-static realisation of :mod:`regen_suspension.statespace` (inputs
  hdot_l, and h_l in the outputs only). Road, vehicle and the ISO 2631-1 Wk filter (in series
  on heave acceleration) form one asymptotically stable system x' = A x + B w, y = C x + D w;
  its covariance P solves A P + P A^T + q B B^T = 0 (``control.lyap``), and every metric is a
  quadratic form of C P C^T.
- An output is unbounded (variance infinite) when it has white feedthrough (D row != 0, e.g.
  unsprung acceleration or tire damping force with c > 0) or follows the random-walk road
  height statically (its h coefficient times Gamma != 0, e.g. suspension travel under the warp
  pattern of independent tracks). Such values are reported as unbounded, never as numbers.

Track models (``tracks``): "independent" (each lateral line its own white noise), "identical"
(all units on one profile) and "coherent" (two lines with the isotropic coherency of
``roads.isotropic_coherency``, approximated by the rational model of
:func:`coherence_model`). Without ``wheelbase_delay`` units at different x see independent
draws of the track model; with it, one draw, unit l delayed by (x_front - x_l)/V (Pade in
state space, :func:`~regen_suspension.statespace.pade_delay`). ``band`` = (n1, n2) cycles/m
band-limits the road velocity by Butterworth filters (second-order high-pass at n1 V and
low-pass at n2 V) so every quantity becomes finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import NamedTuple

import control as ct
import numpy as np

from . import errors
from .comfort import weighting_realisation
from .errors import InputError
from .model import VehicleModel
from .roads import ISO8608_CLASSES, WhiteNoiseIntensity, road_class_key, road_velocity_intensity
from .statespace import pade_delay, pade_order, road_response, unit_signals, vehicle_state_space

__all__ = [
    "COHERENCE_XC",
    "TRACKS",
    "WEIGHTED",
    "OutputCovariance",
    "RandomRoadResult",
    "RoadModel",
    "RoadSpec",
    "band_filter",
    "coherence_model",
    "output_covariance",
    "random_road_response",
    "road_system",
]

TRACKS = ("independent", "identical", "coherent")

# ISO 2631-1 weightings in series: Wk on vertical (heave) acceleration at the mass centre, We on
# the rotational accelerations. (Wd is for horizontal vibration, which this vertical model has
# not.)
# Per-unit RMS fields of the result -> the base name of the output (``<base>_<unit>``).
PER_UNIT_RMS = {
    "rms_body_point_acceleration_m_s2": "body_acc",
    "rms_unsprung_acceleration_m_s2": "unsprung_acc",
    "rms_suspension_travel_m": "travel",
    "rms_travel_rate_m_s": "travel_rate",
    "rms_tire_load_n": "tire_load",
    "rms_tire_load_total_n": "tire_load_total",
}
WEIGHTED = (("heave_acc", "Wk"), ("roll_acc", "We"), ("pitch_acc", "We"))

# Coherence model rho(x) ~ x_c^2 / (x_c^2 + x^2), x = 2 pi n B: the minimax fit to the
# isotropic x K_1(x) (max error 0.033 over all x; see docs/random-road.md and the tests).
COHERENCE_XC = 1.1825

# Positions closer than this [m] count as the same lateral line or the same axle.
_POSITION_TOL = 1e-6
# Relative size below which a static (random-walk) coefficient counts as an exact zero.
_STATIC_RTOL = 1e-8


# --------------------------------------------------------------------------------------------
# Road specification
# --------------------------------------------------------------------------------------------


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
        object.__setattr__(self, "road_class", road_class_key(self.road_class))
        object.__setattr__(self, "speed", errors.speed("speed", self.speed))
        if self.tracks not in TRACKS:
            raise InputError(f"tracks must be one of {', '.join(TRACKS)}, got {self.tracks!r}")
        if self.band is not None:
            object.__setattr__(self, "band", errors.spatial_band("band", self.band))

    @property
    def intensity(self) -> WhiteNoiseIntensity:
        """White-noise level of the road velocity (before any band filter)."""
        return road_velocity_intensity(self.road_class, self.speed)

    @property
    def band_hz(self) -> tuple[float, float] | None:
        """The band as temporal frequencies f = n V [Hz]."""
        return None if self.band is None else (self.band[0] * self.speed, self.band[1] * self.speed)


# --------------------------------------------------------------------------------------------
# Small LTI algebra on (A, B, C, D) tuples
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# Road model
# --------------------------------------------------------------------------------------------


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


def _groups(values: np.ndarray) -> np.ndarray:
    """Group index per value; values within _POSITION_TOL share a group (first-seen order)."""
    reps: list[float] = []
    index = np.empty(values.size, dtype=int)
    for i, v in enumerate(values):
        for g, r in enumerate(reps):
            if abs(v - r) <= _POSITION_TOL:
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
    lines = np.zeros(N, dtype=int) if spec.tracks == "identical" else _groups(y)
    n_lines = int(lines.max()) + 1
    if spec.tracks == "coherent" and n_lines != 2:
        raise InputError(
            f"tracks='coherent' needs the units on exactly two lateral lines (left and right "
            f"tracks), got {n_lines}"
        )
    axles = np.zeros(N, dtype=int) if spec.wheelbase_delay else _groups(x)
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
    gamma[np.abs(gamma) <= _STATIC_RTOL * max(np.abs(gamma).max(), 1.0)] = 0.0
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


# --------------------------------------------------------------------------------------------
# One Lyapunov solution: covariance of every output
# --------------------------------------------------------------------------------------------

_WHITE = (
    "white road velocity reaches it directly (feedthrough, e.g. through the tire damping "
    "c > 0), so its variance is infinite; finite for a band-limited road (--band)"
)
_TIRE_WHITE = (
    "tire damping c > 0 with white road velocity: the c hdot^2 term has infinite mean; "
    "finite for a band-limited road (--band)"
)
_STATIC = (
    "it follows road height statically (a height pattern the body cannot follow without "
    "deflecting the units, e.g. the warp of independent tracks), and ISO 8608 heights with "
    "waviness 2 have unbounded variance at low frequency; finite with --band, or with "
    "identical/coherent tracks"
)


@dataclass(frozen=True)
class OutputCovariance:
    """Stationary second moments of named outputs y = C x + D w + S int w dt.

    x has covariance P (A P + P A^T + q B B^T = 0); w is white of two-sided intensity q
    [per channel]; S is the static (random-walk road height) coefficient. An output (or linear
    combination) is bounded only when its D and S rows vanish.
    """

    names: tuple[str, ...]
    C: np.ndarray
    D: np.ndarray
    S: np.ndarray
    P: np.ndarray
    intensity: float
    # Name -> row, and the reasons of single outputs: metrics query each many times.
    _index: dict = field(init=False, repr=False, compare=False)
    _reasons: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_index", {name: i for i, name in enumerate(self.names)})
        # For one output the relative tests of _reason reduce to "row not exactly zero".
        static = np.any(self.S != 0.0, axis=1)
        white = np.any(self.D != 0.0, axis=1)
        reasons = {
            name: _STATIC if static[i] else (_WHITE if white[i] else None)
            for i, name in enumerate(self.names)
        }
        object.__setattr__(self, "_reasons", reasons)

    def _rows(self, combo) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
        """(c, d, s) of a name or {name: coefficient}, and the size scales of d and s."""
        items = {combo: 1.0}.items() if isinstance(combo, str) else dict(combo).items()
        c = np.zeros(self.C.shape[1])
        d = np.zeros(self.D.shape[1])
        s = np.zeros(self.S.shape[1])
        d_scale = s_scale = 0.0
        for name, coef in items:
            try:
                i = self._index[name]
            except KeyError:
                raise KeyError(f"no output {name!r}") from None
            c += coef * self.C[i]
            d += coef * self.D[i]
            s += coef * self.S[i]
            d_scale += abs(coef) * np.abs(self.D[i]).max(initial=0.0)
            s_scale += abs(coef) * np.abs(self.S[i]).max(initial=0.0)
        return c, d, s, d_scale, s_scale

    def reason(self, combo) -> str | None:
        """Why the variance of ``combo`` is infinite, or None when it is finite."""
        if isinstance(combo, str):
            if combo not in self._reasons:
                raise KeyError(f"no output {combo!r}")
            return self._reasons[combo]
        return self._reason(combo)

    def _reason(self, combo) -> str | None:
        _, d, s, d_scale, s_scale = self._rows(combo)
        if np.abs(s).max(initial=0.0) > _STATIC_RTOL * s_scale:
            return _STATIC
        if np.abs(d).max(initial=0.0) > _STATIC_RTOL * d_scale:
            return _WHITE
        return None

    def variance(self, combo) -> float:
        """E[y^2] of an output name or {name: coefficient} combination (inf when unbounded)."""
        if self.reason(combo) is not None:
            return math.inf
        if isinstance(combo, str):
            return float(max(self._output_variances[self._index[combo]], 0.0))
        c = self._rows(combo)[0]
        return float(max(c @ self.P @ c, 0.0))

    @cached_property
    def _output_variances(self) -> np.ndarray:
        """c_i P c_i^T of every output row at once (bounded or not; see :meth:`reason`)."""
        return np.einsum("ij,jk,ik->i", self.C, self.P, self.C)

    def rms(self, combo) -> float:
        return math.sqrt(self.variance(combo))

    def covariance(self, a, b) -> float:
        """E[y_a y_b] (inf when either is unbounded)."""
        if self.reason(a) is not None or self.reason(b) is not None:
            return math.inf
        return float(self._rows(a)[0] @ self.P @ self._rows(b)[0])


def _product(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """X @ Y with entries that cancel to rounding (relative to |X| @ |Y|) set to exact zeros."""
    out = X @ Y
    out[np.abs(out) <= _STATIC_RTOL * (np.abs(X) @ np.abs(Y))] = 0.0
    return out


def _input_index(sys: ct.StateSpace, names: list[str]) -> list[int]:
    missing = [n for n in names if n not in sys.input_labels]
    if missing:
        raise ValueError(f"system {sys.name!r} lacks inputs {missing}")
    return [sys.input_labels.index(n) for n in names]


def output_covariance(
    vehicle_sys: ct.StateSpace, road: RoadModel, *, weightings=WEIGHTED
) -> OutputCovariance:
    """Covariance of all outputs of a quasi-static vehicle system on a road model.

    vehicle_sys: inputs exactly ``hdot_1..hdot_N`` and ``h_1..h_N`` (h in the outputs only),
    e.g. ``vehicle_state_space(model, coordinates="quasi_static")`` or a closed loop. The
    outputs are the vehicle's, the road's ``hdot_l`` and ``h_l``, and for each (output,
    weighting) of ``weightings`` the ISO 2631-1 weighting in series on that output, named
    ``<output>_<weighting>``. One Lyapunov solution (``control.lyap``) gives them all.
    """
    N = road.random_walk.shape[0]
    hd = _input_index(vehicle_sys, [f"hdot_{i}" for i in range(1, N + 1)])
    hh = _input_index(vehicle_sys, [f"h_{i}" for i in range(1, N + 1)])
    if vehicle_sys.ninputs != 2 * N:
        raise ValueError("the vehicle system may have only road inputs (close any control loop)")
    Av, Bv, Cv, Dv = (
        np.asarray(m, dtype=float)
        for m in (vehicle_sys.A, vehicle_sys.B, vehicle_sys.C, vehicle_sys.D)
    )
    if np.abs(Bv[:, hh]).max(initial=0.0) > 0.0:
        raise ValueError("road heights h_l must enter the outputs only (quasi-static system)")
    At, Bt, Ct, Dt = (
        np.asarray(m, dtype=float)
        for m in (road.system.A, road.system.B, road.system.C, road.system.D)
    )
    Ctv, Cth, Dtv = Ct[:N], Ct[N:], Dt[:N]
    nv, nt, nw = Av.shape[0], At.shape[0], Bt.shape[1]
    A = np.block([[Av, Bv[:, hd] @ Ctv], [np.zeros((nt, nv)), At]])
    B = np.vstack([Bv[:, hd] @ Dtv, Bt])
    zv = np.zeros((N, nv))
    C = np.vstack(
        [
            np.hstack([Cv, Dv[:, hd] @ Ctv + Dv[:, hh] @ Cth]),
            np.hstack([zv, Ctv]),
            np.hstack([zv, Cth]),
        ]
    )
    D = np.vstack([_product(Dv[:, hd], Dtv), Dtv, np.zeros((N, nw))])
    S = np.vstack([_product(Dv[:, hh], road.random_walk), np.zeros((N, nw)), road.random_walk])
    names = list(vehicle_sys.output_labels) + [f"hdot_{i}" for i in range(1, N + 1)]
    names += [f"h_{i}" for i in range(1, N + 1)]
    for output, weighting in weightings:
        Aw, Bw, Cw, Dw = weighting_realisation(weighting)
        i = names.index(output)
        nx, nwx = A.shape[0], Aw.shape[0]
        A = np.block([[A, np.zeros((nx, nwx))], [Bw @ C[i : i + 1], Aw]])
        B = np.vstack([B, Bw @ D[i : i + 1]])
        C = np.vstack(
            [np.hstack([C, np.zeros((C.shape[0], nwx))]), np.hstack([Dw @ C[i : i + 1], Cw])]
        )
        D = np.vstack([D, Dw @ D[i : i + 1]])
        S = np.vstack([S, Dw @ S[i : i + 1]])
        names.append(f"{output}_{weighting}")
    # A is block triangular (vehicle driven by the road, weightings by both): its eigenvalues
    # are those of the diagonal blocks, and the ISO 2631 weightings are stable by design.
    growth = max(np.linalg.eigvals(b).real.max(initial=-np.inf) for b in (Av, At))
    if not growth < 0.0:
        raise InputError(
            f"the vehicle-road system is not asymptotically stable (max Re(eig) = {growth:.3g})"
        )
    # slycot's SlycotError is a RuntimeError
    with errors.solving("the random-road covariance (Lyapunov equation)", _SOLVE_FAILURES):
        P = ct.lyap(A, road.intensity * (B @ B.T))
    if not np.all(np.isfinite(P)):
        raise errors.ill_conditioned("the Lyapunov solution of the random-road covariance")
    P = 0.5 * (P + P.T)
    return OutputCovariance(tuple(names), C, D, S, P, road.intensity)


_SOLVE_FAILURES = (RuntimeError, ArithmeticError, np.linalg.LinAlgError)


# --------------------------------------------------------------------------------------------
# Metrics
# --------------------------------------------------------------------------------------------


def ride_metrics(cov: OutputCovariance, n_units: int) -> dict:
    """RMS comfort, working-space and road-holding values shared by passive and active designs.

    Keys (SI): rms_body_acceleration_m_s2 {heave, roll, pitch} (roll/pitch in rad/s^2),
    rms_weighted_acceleration_m_s2 (Wk on heave at the mass centre),
    rms_weighted_rotational_acceleration_rad_s2 {roll, pitch} (We),
    rms_body_point_acceleration_m_s2, rms_unsprung_acceleration_m_s2,
    rms_suspension_travel_m, rms_travel_rate_m_s, rms_tire_load_n (elastic k (h - z)),
    rms_tire_load_total_n (with c (hdot - z')); lists per unit, inf where unbounded.
    """
    per = PER_UNIT_RMS
    out = {
        "rms_body_acceleration_m_s2": {
            dof: cov.rms(f"{dof}_acc") for dof in ("heave", "roll", "pitch")
        },
        "rms_weighted_acceleration_m_s2": cov.rms("heave_acc_Wk"),
        "rms_weighted_rotational_acceleration_rad_s2": {
            dof: cov.rms(f"{dof}_acc_We") for dof in ("roll", "pitch")
        },
    }
    out |= {key: [cov.rms(n) for n in unit_signals(n_units, base)] for key, base in per.items()}
    return out


def unbounded_reasons(cov: OutputCovariance, fields: dict[str, list[str]]) -> dict[str, str]:
    """{field: reason} for result fields (each from the listed outputs) that are unbounded."""
    reasons = {}
    for key, outputs in fields.items():
        why = [r for r in (cov.reason(o) for o in outputs) if r is not None]
        if why:
            bad = [o for o in outputs if cov.reason(o) is not None]
            reasons[key] = f"{', '.join(bad)}: {why[0]}"
    return reasons


def ride_fields(n_units: int) -> dict[str, list[str]]:
    """The outputs each :func:`ride_metrics` field is made of (for :func:`unbounded_reasons`)."""
    return {
        "rms_body_acceleration_m_s2": ["heave_acc", "roll_acc", "pitch_acc"],
        "rms_weighted_acceleration_m_s2": ["heave_acc_Wk"],
        "rms_weighted_rotational_acceleration_rad_s2": ["roll_acc_We", "pitch_acc_We"],
        **{key: unit_signals(n_units, base) for key, base in PER_UNIT_RMS.items()},
    }


def road_power_metrics(cov: OutputCovariance, model: VehicleModel) -> tuple[dict, dict]:
    """Mean road input power and tire dissipation per wheel [W], and reasons where unbounded.

    Input power per wheel: E[hdot_l F_l] with F_l = k_l (h_l - z_l) + c_l (hdot_l - z_l') the
    tire force (power the road delivers through the tire). Computed directly when the road
    velocity is band-limited; for white road velocity it is unbounded when c_l > 0 (the
    c hdot^2 term), and for c_l = 0 it is k_l E[z_l' (h_l - z_l)] (stationary tire deflection
    gives E[(hdot - z')(h - z)] = 0). Tire dissipation c_l E[(hdot_l - z_l')^2].
    """
    m = model.matrices
    N = model.n_units
    k = np.diag(m.K_road[3:, :])
    c = np.diag(m.C_road[3:, :])
    dofs = model.dofs
    power, loss, static = [], [], []
    for i in range(N):
        hdot, rate, defl = f"hdot_{i + 1}", f"{dofs[3 + i]}_rate", f"tire_deflection_{i + 1}"
        if cov.reason(hdot) is None:  # band-limited road velocity
            power.append(cov.covariance(hdot, f"tire_load_total_{i + 1}"))
        elif c[i] == 0.0:
            power.append(k[i] * cov.covariance(rate, defl))
            if cov.reason(defl) is not None:
                static.append(i + 1)
        else:
            power.append(math.inf)
        loss.append(0.0 if c[i] == 0.0 else c[i] * cov.variance({hdot: 1.0, rate: -1.0}))
    reasons = {}
    if any(math.isinf(x) for x in loss):
        reasons["tire_dissipation_w"] = _TIRE_WHITE
    if static:
        reasons["input_power_w"] = f"tire deflection of units {static}: {_STATIC}"
    elif any(math.isinf(x) for x in power):
        reasons["input_power_w"] = _TIRE_WHITE
    return {"input_power_w": power, "tire_dissipation_w": loss}, reasons


@dataclass(frozen=True)
class RandomRoadResult:
    """Random-road performance of a harvesting vehicle (SI; per-unit lists in unit order).

    Non-finite values (inf) are unbounded quantities; ``unbounded`` says why, per field.
    ``as_dict()`` gives the JSON contract of ``regen-suspension random-road``.
    """

    harvested_power_w: list[float]
    harvested_power_total_w: float
    harvester_dissipation_w: list[float]
    input_power_w: list[float]
    tire_dissipation_w: list[float]
    ride: dict
    unbounded: dict[str, str]
    road: dict
    harvester_model: str

    def as_dict(self) -> dict:
        return {
            "harvested_power_w": self.harvested_power_w,
            "harvested_power_total_w": self.harvested_power_total_w,
            "harvester_dissipation_w": self.harvester_dissipation_w,
            "input_power_w": self.input_power_w,
            "tire_dissipation_w": self.tire_dissipation_w,
            **self.ride,
            "harvester_model": self.harvester_model,
            "road": self.road,
            "unbounded": self.unbounded,
        }


def road_description(spec: RoadSpec, road: RoadModel) -> dict:
    """The road's parameters and derived intensities, for reports (SI)."""
    level = spec.intensity
    return {
        "road_class": spec.road_class,
        "gd_n0_m3": ISO8608_CLASSES[spec.road_class],
        "speed_m_s": spec.speed,
        "tracks": spec.tracks,
        "wheelbase_delay": spec.wheelbase_delay,
        "band_cycles_per_m": None if spec.band is None else list(spec.band),
        "band_hz": None if spec.band is None else list(spec.band_hz),
        "velocity_psd_one_sided_m2_s2_per_hz": level.one_sided_hz,
        "velocity_intensity_two_sided_m2_s": level.two_sided_hz,
        "pade_orders": {f"{tau:.6g}": n for tau, n in road.pade_orders.items()},
    }


def random_road_response(
    model: VehicleModel, spec: RoadSpec, *, kind: str | None = None
) -> RandomRoadResult:
    """Random-road performance of ``model`` on ``spec`` from one Lyapunov solution.

    kind: "damper" or "circuit" (default: "circuit" when every unit has an inductance). Mean
    harvester dissipation per unit: C_l E[(Z_l' - z_l')^2] (damper) or (R_l + r_l) E[I_l^2]
    (circuit); mean harvested power: R_l/(R_l + r_l) C_l E[...] or R_l E[I_l^2].
    """
    kind = kind or ("circuit" if model.has_circuit else "damper")
    if kind not in ("damper", "circuit"):
        raise ValueError(f"kind must be 'damper' or 'circuit', got {kind!r}")
    road = road_system(model, spec)
    cov = output_covariance(vehicle_state_space(model, kind=kind, coordinates="quasi_static"), road)
    N = model.n_units
    units = model.vehicle.units
    if kind == "circuit":
        i2 = [cov.variance(n) for n in unit_signals(N, "current")]
        h = [u.harvester for u in units]
        dissipation = [
            (x.load_resistance + x.coil_resistance) * v for x, v in zip(h, i2, strict=True)
        ]
        harvested = [x.load_resistance * v for x, v in zip(h, i2, strict=True)]
    else:
        v2 = [cov.variance(n) for n in unit_signals(N, "travel_rate")]
        dissipation = [u.harvester_damping * v for u, v in zip(units, v2, strict=True)]
        harvested = [u.load_share * p for u, p in zip(units, dissipation, strict=True)]
    road_power, reasons = road_power_metrics(cov, model)
    fields = ride_fields(N)
    base = "current" if kind == "circuit" else "travel_rate"
    fields["harvester_dissipation_w"] = fields["harvested_power_w"] = unit_signals(N, base)
    return RandomRoadResult(
        harvested_power_w=harvested,
        harvested_power_total_w=float(sum(harvested)),
        harvester_dissipation_w=dissipation,
        input_power_w=road_power["input_power_w"],
        tire_dissipation_w=road_power["tire_dissipation_w"],
        ride=ride_metrics(cov, N),
        unbounded=unbounded_reasons(cov, fields) | reasons,
        road=road_description(spec, road),
        harvester_model=kind,
    )


# --------------------------------------------------------------------------------------------
# Frequency-domain reference (exact delays and coherence)
# --------------------------------------------------------------------------------------------


def velocity_cross_spectrum(model: VehicleModel, spec: RoadSpec, f_hz) -> np.ndarray:
    """One-sided cross-spectral matrix of the unit road velocities, (nf, N, N) [m^2/s^2/Hz].

    Exact in the frequency domain: S_ij = G_v rho_ij(f) e^(-j 2 pi f (tau_i - tau_j))
    |F_b|^2 for units on the same draw (all units with wheelbase delay, else the same axle),
    0 otherwise; rho_ij = 1 on the same line, else 0 (independent), 1 (identical) or
    ``roads.isotropic_coherency`` (coherent). G_v = (2 pi n0)^2 G_d(n0) V.
    """
    from .roads import isotropic_coherency

    f = np.asarray(f_hz, dtype=float)
    units = model.vehicle.units
    x = np.array([u.x for u in units])
    y = np.array([u.y for u in units])
    N = len(units)
    lines = np.zeros(N, dtype=int) if spec.tracks == "identical" else _groups(y)
    same_line = lines[:, None] == lines[None, :]
    same_draw = (
        np.ones((N, N), dtype=bool)
        if spec.wheelbase_delay
        else (_groups(x)[:, None] == _groups(x)[None, :])
    )
    rho = np.broadcast_to(same_line.astype(float), (f.size, N, N)).copy()
    if spec.tracks == "coherent":
        coh = isotropic_coherency(f / spec.speed, float(np.ptp(y)))
        rho[:, ~same_line] = coh[:, None]
    tau = (x.max() - x) / spec.speed if spec.wheelbase_delay else np.zeros(N)
    phase = np.exp(-2j * np.pi * f[:, None, None] * (tau[:, None] - tau[None, :]))
    S = spec.intensity.one_sided_hz * rho * same_draw * phase
    band = band_filter(spec)
    if band is not None:
        S = S * (np.abs(np.ravel(band.horner(2j * np.pi * f))) ** 2)[:, None, None]
    return S


def spectral_covariance(
    model: VehicleModel,
    spec: RoadSpec,
    outputs: list[str],
    *,
    kind: str = "damper",
    f_hz=None,
    f_range: tuple[float, float] | None = None,
) -> np.ndarray:
    """E[y_a y_b] for the named outputs by frequency-domain integration (a cross-check).

    Integrates Re(H S H^*) over f_hz (default 1e-4 .. 1e4 Hz, 8000 points per decade,
    trapezoidal) plus the [0, f_min] rectangle and an f^-2 tail above f_max; with
    ``f_range`` = (f1, f2) [Hz] only over that band (log grid, no end corrections). H is the
    response of the absolute-coordinate vehicle to the unit road velocities,
    H = G_h / (j omega) + G_hdot, and S is :func:`velocity_cross_spectrum` (exact delays, exact
    coherency). An output name may end in ``_Wk`` (or ``_Wd``, ``_We``) for that ISO 2631-1
    weighting in series. Only meaningful for bounded outputs: the integral of an unbounded one
    grows with the frequency range instead of converging.
    """
    if f_range is not None:
        f = np.geomspace(*f_range, 8000 * max(1, math.ceil(math.log10(f_range[1] / f_range[0]))))
    elif f_hz is None:
        f = np.geomspace(1e-4, 1e4, 64001)
    else:
        f = np.asarray(f_hz, dtype=float)
    s = 2j * np.pi * f
    G = road_response(model, outputs, s, kind=kind)  # (nf, ny, 2N): per h_l, then hdot_l
    N = model.n_units
    H = G[:, :, :N] / s[:, None, None] + G[:, :, N:]
    S = velocity_cross_spectrum(model, spec, f)
    integrand = (H @ S @ np.conj(np.swapaxes(H, 1, 2))).real
    total = np.trapezoid(integrand, f, axis=0)
    if f_range is None:  # below f_min the integrand is taken constant, above f_max ~ f^-2
        total = total + f[0] * integrand[0] + f[-1] * integrand[-1]
    return total
