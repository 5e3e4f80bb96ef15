"""Exact time response to roads made of sinusoidal pieces: no time-step error at all.

The paper's road inputs -- a sinusoid (Eq. 38) and the half-sine ramp (Eq. 42) -- are, at
every unit, a single sinusoid of the temporal frequency omega = beta V switched on and off at
known times. Between consecutive switching times (breakpoints) the input of x' = A x + B u is
u(t) = Im(U e^{j omega t}) with a constant complex amplitude U, so the response is exact:

    x(t) = e^{A (t - t0)} (x(t0) - x_p(t0)) + x_p(t),   x_p(t) = Im(X e^{j omega t}),
    X = (j omega I - A)^-1 B U.

The homogeneous part uses one eigendecomposition A = V diag(lambda) V^-1 for all samples at
once (accurate to about cond(V) eps; when V is ill-conditioned each sample uses expm instead).
Sampled integrators (Newmark, first-order hold) instead interpolate the input between samples
and so carry an O(dt^2) error plus an O(dt) one at breakpoints that fall between samples.

Units: t [s], omega [rad/s]; road heights [m] and rates [m/s] as u = [h; h_dot].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import InputError
from .profiles import Flat, HalfSineBump, RoadInput, Sinusoid

__all__ = ["HarmonicPieces", "harmonic_pieces", "piecewise_harmonic_response", "road_response"]

# cond(V) above which the homogeneous part is computed by expm per sample.
_MAX_CONDITION = 1e6


@dataclass(frozen=True)
class HarmonicPieces:
    """u(t) = Im(amplitudes[i] e^{j omega t}) for breakpoints[i] <= t < breakpoints[i + 1].

    breakpoints (n_pieces,) [s] increasing (the last piece extends to +inf); amplitudes
    (n_pieces, nu) complex; omega [rad/s]. Before breakpoints[0] the input is zero.
    """

    breakpoints: np.ndarray
    amplitudes: np.ndarray
    omega: float

    def __call__(self, t) -> np.ndarray:
        """u at times t (nt,) as (nt, nu)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        piece = np.searchsorted(self.breakpoints, t, side="right") - 1
        amp = np.where(piece[:, None] >= 0, self.amplitudes[np.maximum(piece, 0)], 0.0)
        return np.imag(amp * np.exp(1j * self.omega * t)[:, None])


def harmonic_pieces(road: RoadInput) -> HarmonicPieces:
    """The road heights and rates of ``road`` as harmonic pieces, u = [h_1..h_N; hdot_1..hdot_N].

    Every profile must be a :class:`~regen_suspension.roads.profiles.Sinusoid`,
    :class:`~regen_suspension.roads.profiles.HalfSineBump` or ``Flat``, all non-flat ones with
    the same
    wavenumber beta [rad/m] (one temporal frequency omega = beta V).
    """
    shaped = [p for p in road.profiles if not isinstance(p, Flat)]
    unsupported = [p for p in shaped if not isinstance(p, Sinusoid | HalfSineBump)]
    if unsupported:
        raise InputError(
            f"exact response needs Sinusoid, HalfSineBump or Flat profiles, got {unsupported[0]!r}"
        )
    betas = {p.wavenumber for p in shaped}
    if len(betas) > 1:
        raise InputError(f"all profiles need one wavenumber, got {sorted(betas)} rad/m")
    beta = betas.pop() if betas else 1.0
    V = road.speed
    omega = beta * V
    N = road.n_units
    # Per unit: switch-on/off times and the amplitude while on (h = Im(H e^{j w t})).
    on, off, amp = np.full(N, -np.inf), np.full(N, np.inf), np.zeros(N, dtype=complex)
    for i, (p, tau) in enumerate(zip(road.profiles, road.delays_s, strict=True)):
        if isinstance(p, Flat):
            continue
        sign = -1.0 if isinstance(p, HalfSineBump) and p.concave else 1.0
        amp[i] = sign * p.amplitude * np.exp(-1j * omega * tau)
        if isinstance(p, HalfSineBump):
            on[i], off[i] = tau, tau + p.length / V
    times = np.concatenate([on, off])
    breakpoints = np.unique(times[np.isfinite(times)])
    if breakpoints.size == 0 or np.any(np.isinf(on) & (amp != 0)):
        breakpoints = np.concatenate([[-np.inf], breakpoints])  # a sinusoid runs from -inf
    active = (on[None, :] <= breakpoints[:, None]) & (breakpoints[:, None] < off[None, :])
    heights = np.where(active, amp[None, :], 0.0)
    return HarmonicPieces(breakpoints, np.hstack([heights, 1j * omega * heights]), omega)


def _homogeneous(lam, V, Vinv_y, A, y, tau) -> np.ndarray:
    """e^{A tau_k} y for all tau (nk,) as (nk, nx)."""
    if V is None:
        return np.einsum("kij,j->ki", sla.expm(A[None] * tau[:, None, None]), y)
    return np.real((np.exp(np.outer(tau, lam)) * Vinv_y) @ V.T)


def piecewise_harmonic_response(A, B, pieces: HarmonicPieces, t, x0=None) -> np.ndarray:
    """Exact x(t) of x' = A x + B u for harmonic pieces u, sampled at increasing t (nt,).

    A (nx, nx), B (nx, nu); x0 (nx,) the state at t[0] (default zero). Pieces starting before
    t[0] take effect from t[0]. Raises ValueError when j omega is an eigenvalue of A (an
    undamped resonance has no bounded particular solution).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    t = np.asarray(t, dtype=float)
    nx = A.shape[0]
    if A.shape != (nx, nx) or B.shape != (nx, pieces.amplitudes.shape[1]):
        raise InputError(f"A must be square and B ({nx}, {pieces.amplitudes.shape[1]})")
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)):
        raise InputError("t must be a non-empty increasing 1-D array of finite times [s]")
    x = np.zeros(nx) if x0 is None else np.asarray(x0, dtype=float)
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) <= _MAX_CONDITION:
        Vinv = np.linalg.inv(V)
    else:  # (nearly) defective A: no reliable eigenbasis, expm per sample instead
        V = Vinv = None
    resolvent = 1j * pieces.omega * np.eye(nx) - A
    if np.linalg.cond(resolvent) * np.finfo(float).eps >= 1e-3:
        raise InputError(f"j omega = {pieces.omega:g}j rad/s is (nearly) an eigenvalue of A")
    X = np.linalg.solve(resolvent, B @ pieces.amplitudes.T).T  # (n_pieces, nx)

    def particular(piece: int, times: np.ndarray) -> np.ndarray:
        if piece < 0:  # before the first breakpoint: no input
            return np.zeros((times.size, nx))
        return np.imag(X[piece][None, :] * np.exp(1j * pieces.omega * times)[:, None])

    # Segments of the sampled span: (start time, piece in force), piece -1 = no input yet.
    inside = pieces.breakpoints[(pieces.breakpoints > t[0]) & (pieces.breakpoints <= t[-1])]
    starts = np.concatenate([[t[0]], inside])
    active = np.searchsorted(pieces.breakpoints, starts, side="right") - 1
    ends = np.append(starts[1:], np.inf)
    out = np.empty((t.size, nx))
    for t0, t1, piece in zip(starts, ends, active, strict=True):
        y = x - particular(piece, np.array([t0]))[0]
        Vinv_y = None if V is None else Vinv @ y
        sel = (t >= t0) & (t < t1)
        out[sel] = _homogeneous(lam, V, Vinv_y, A, y, t[sel] - t0) + particular(piece, t[sel])
        if np.isfinite(t1):  # the state is continuous across the breakpoint
            end = np.array([t1])
            x = _homogeneous(lam, V, Vinv_y, A, y, end - t0)[0] + particular(piece, end)[0]
    return out


def road_response(model, road: RoadInput, t, x0=None) -> np.ndarray:
    """Exact state history of the linear vehicle on a road made of sinusoid pieces.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    road : RoadInput
        Flat, sinusoid and half-sine-bump profiles only.
    t : array_like, shape (nt,)
        Sample times [s].
    x0 : array_like, shape (2 (3+N),), optional
        Initial state [q; q']; default rest.

    Returns
    -------
    numpy.ndarray, shape (nt, 2 (3+N))
        The state ``x = [q; q']`` [m, rad and m/s, rad/s].

    Raises
    ------
    InputError
        A profile that is not made of sinusoid pieces.
    """
    A, B = model.state_space
    return piecewise_harmonic_response(A, B, harmonic_pieces(road), t, x0)
