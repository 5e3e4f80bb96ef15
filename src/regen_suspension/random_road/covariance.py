"""One Lyapunov solution: the stationary covariance of every output of vehicle + road.

An output is unbounded when it has white feedthrough or follows the random-walk road height
statically (see the package docstring); ``OutputCovariance`` reports those as infinite, with
the reason, never as numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import control as ct
import numpy as np

from ..errors import IllConditionedError, InputError
from ..numerics.comfort import weighting_realisation
from .road_model import RoadModel
from .tolerances import LYAPUNOV_RTOL, STABILITY_RTOL, STATIC_RTOL

__all__ = [
    "WEIGHTED",
    "OutputCovariance",
    "exact_zero_product",
    "output_covariance",
    "solve_lyapunov",
]

# ISO 2631-1 weightings in series: Wk on vertical (heave) acceleration at the mass centre, We on
# the rotational accelerations. (Wd is for horizontal vibration, which this vertical model has
# not.)
WEIGHTED = (("heave_acc", "Wk"), ("roll_acc", "We"), ("pitch_acc", "We"))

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

    x has covariance P (A P + P A^T + q B B^T = 0); w is white of two-sided intensity q per
    channel; S is the static (random-walk road height) coefficient. An output (or linear
    combination) is bounded only when its D and S rows vanish.

    Attributes
    ----------
    names : tuple of str
        Output names, one per row of C, D, S.
    C, D, S : numpy.ndarray
        Output, feedthrough and random-walk coefficients.
    P : numpy.ndarray
        State covariance.
    intensity : float
        Two-sided intensity q of each white noise [m^2/s].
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
        if np.abs(s).max(initial=0.0) > STATIC_RTOL * s_scale:
            return _STATIC
        if np.abs(d).max(initial=0.0) > STATIC_RTOL * d_scale:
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
        # Row-wise dot of C P with C: a three-operand einsum is a Python-level loop, 15x slower.
        return np.einsum("ij,ij->i", self.C @ self.P, self.C)

    def rms(self, combo) -> float:
        return math.sqrt(self.variance(combo))

    def covariance(self, a, b) -> float:
        """E[y_a y_b] (inf when either is unbounded)."""
        if self.reason(a) is not None or self.reason(b) is not None:
            return math.inf
        return float(self._rows(a)[0] @ self.P @ self._rows(b)[0])


def exact_zero_product(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """X @ Y with entries that cancel to rounding (relative to |X| @ |Y|) set to exact zeros."""
    out = X @ Y
    out[np.abs(out) <= STATIC_RTOL * (np.abs(X) @ np.abs(Y))] = 0.0
    return out


def _input_index(sys: ct.StateSpace, names: list[str]) -> list[int]:
    missing = [n for n in names if n not in sys.input_labels]
    if missing:
        raise InputError(f"system {sys.name!r} lacks inputs {missing}")
    return [sys.input_labels.index(n) for n in names]


def output_covariance(
    vehicle_sys: ct.StateSpace, road: RoadModel, *, weightings=WEIGHTED
) -> OutputCovariance:
    """Covariance of all outputs of a quasi-static vehicle system on a road model.

    The outputs are the vehicle's, the road's ``hdot_l`` and ``h_l``, and for each (output,
    weighting) of ``weightings`` the ISO 2631-1 weighting in series on that output, named
    ``<output>_<weighting>``. One Lyapunov solution (``control.lyap``) gives them all.

    Parameters
    ----------
    vehicle_sys : control.StateSpace
        Inputs exactly ``hdot_1..hdot_N`` and ``h_1..h_N`` (h in the outputs only), e.g.
        ``vehicle_state_space(model, coordinates="quasi_static")`` or a closed loop.
    road : RoadModel
        The road model (:func:`road_system`).
    weightings : sequence of (str, str)
        (output, ISO 2631-1 weighting) pairs to put in series.

    Returns
    -------
    OutputCovariance
        Second moments of every output.

    Raises
    ------
    IllConditionedError
        The Lyapunov residual exceeds its tolerance.
    """
    N = road.random_walk.shape[0]
    hd = _input_index(vehicle_sys, [f"hdot_{i}" for i in range(1, N + 1)])
    hh = _input_index(vehicle_sys, [f"h_{i}" for i in range(1, N + 1)])
    if vehicle_sys.ninputs != 2 * N:
        raise InputError("the vehicle system may have only road inputs (close any control loop)")
    Av, Bv, Cv, Dv = (
        np.asarray(m, dtype=float)
        for m in (vehicle_sys.A, vehicle_sys.B, vehicle_sys.C, vehicle_sys.D)
    )
    if np.abs(Bv[:, hh]).max(initial=0.0) > 0.0:
        raise InputError("road heights h_l must enter the outputs only (quasi-static system)")
    At, Bt, Ct, Dt = (
        np.asarray(m, dtype=float)
        for m in (road.system.A, road.system.B, road.system.C, road.system.D)
    )
    Ctv, Cth, Dtv = Ct[:N], Ct[N:], Dt[:N]
    names = list(vehicle_sys.output_labels) + [f"hdot_{i}" for i in range(1, N + 1)]
    names += [f"h_{i}" for i in range(1, N + 1)]
    filters = [(names.index(output), weighting_realisation(w)) for output, w in weightings]
    names += [f"{output}_{w}" for output, w in weightings]
    # The whole system at its final size, block by block (vehicle, road, then each weighting
    # on its output): building it by repeated np.block cost more than the Lyapunov solve.
    nv, nt, nw, ny = Av.shape[0], At.shape[0], Bt.shape[1], Cv.shape[0]
    nx = nv + nt + sum(f[0].shape[0] for _, f in filters)
    road_states = slice(nv, nv + nt)
    A, B = np.zeros((nx, nx)), np.zeros((nx, nw))
    C, D, S = np.zeros((len(names), nx)), np.zeros((len(names), nw)), np.zeros((len(names), nw))
    A[:nv, :nv], A[:nv, road_states], A[road_states, road_states] = Av, Bv[:, hd] @ Ctv, At
    B[:nv], B[road_states] = Bv[:, hd] @ Dtv, Bt
    C[:ny, :nv], C[:ny, road_states] = Cv, Dv[:, hd] @ Ctv + Dv[:, hh] @ Cth
    C[ny : ny + N, road_states], C[ny + N : ny + 2 * N, road_states] = Ctv, Cth
    D[:ny], D[ny : ny + N] = exact_zero_product(Dv[:, hd], Dtv), Dtv
    S[:ny], S[ny + N : ny + 2 * N] = (
        exact_zero_product(Dv[:, hh], road.random_walk),
        road.random_walk,
    )
    first, row = nv + nt, ny + 2 * N
    for i, (Aw, Bw, Cw, Dw) in filters:
        states = slice(first, first + Aw.shape[0])
        A[states, :first], A[states, states] = Bw @ C[i : i + 1, :first], Aw
        B[states] = Bw @ D[i : i + 1]
        C[row, :first], C[row, states] = Dw @ C[i : i + 1, :first], Cw
        D[row], S[row] = Dw @ D[i : i + 1], Dw @ S[i : i + 1]
        first, row = states.stop, row + 1
    # A is block triangular (vehicle driven by the road, weightings by both): its eigenvalues
    # are those of the diagonal blocks, and the ISO 2631 weightings are stable by design.
    eigenvalues = np.concatenate([_eigenvalues(b) for b in (Av, At)])
    growth = float(eigenvalues.real.max(initial=-np.inf))
    if not growth < 0.0:
        size = float(np.abs(eigenvalues).max(initial=0.0))
        if np.isfinite(growth) and growth <= STABILITY_RTOL * size:  # rounding, not physics
            raise IllConditionedError(
                f"random-road covariance: the vehicle-road system's slowest mode has "
                f"Re(eig) = {growth:.3g} 1/s, within rounding ({STABILITY_RTOL:g} of its largest "
                f"eigenvalue, {size:.3g} 1/s) of instability; the vehicle's parameters differ "
                "too much in scale for double precision"
            )
        raise InputError(
            f"the vehicle-road system is not asymptotically stable (max Re(eig) = {growth:.3g})"
        )
    P = solve_lyapunov(A, road.intensity * (B @ B.T))
    return OutputCovariance(tuple(names), C, D, S, P, road.intensity)


def _eigenvalues(A: np.ndarray) -> np.ndarray:
    """Eigenvalues of A, remembered by its contents: a design's vehicle and road blocks come
    back for every road and metric evaluated on them."""
    A = np.ascontiguousarray(A, dtype=float)
    return _eigenvalues_of(A.shape, A.tobytes())


@lru_cache(maxsize=256)
def _eigenvalues_of(shape: tuple[int, ...], data: bytes) -> np.ndarray:
    values = np.linalg.eigvals(np.frombuffer(data).reshape(shape))
    values.setflags(write=False)
    return values


def solve_lyapunov(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """P with A P + P A^T + Q = 0 (``control.lyap``), symmetrised and checked.

    Self-check: max |A P + P A^T + Q| / max |Q| <= ``LYAPUNOV_RTOL``, else (or when the solver
    gives up) :class:`~regen_suspension.errors.IllConditionedError`.
    """
    try:
        with np.errstate(all="ignore"):
            P = ct.lyap(A, Q)
    except Exception as err:  # SlycotError, ControlArgument, LinAlgError: no usable solution
        raise IllConditionedError(
            f"random-road covariance: the Lyapunov solver failed ({type(err).__name__}: {err}); "
            "the vehicle-road system is too ill-conditioned for double precision"
        ) from None
    P = 0.5 * (P + P.T)
    with np.errstate(all="ignore"):
        residual = float(np.abs(A @ P + P @ A.T + Q).max() / np.abs(Q).max())
    if not residual <= LYAPUNOV_RTOL:  # also NaN
        raise IllConditionedError(
            f"random-road covariance is ill-conditioned: the Lyapunov solution leaves a "
            f"residual of {residual:.2g} of the road's forcing (tolerance {LYAPUNOV_RTOL:g}); "
            "the vehicle's parameters differ too much in scale for double precision"
        )
    return P
