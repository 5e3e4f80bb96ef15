"""The road between its samples, as the full vehicle's integrators see it: the piecewise
cubic Hermite interpolant of the sampled heights h [m] and rates h' [m/s] under each unit.

:func:`road_function` looks the pieces up by time in CasADi (MX), for every integrator of a
run: one lookup table, so the solver's steps are free of the sample grid (per-interval
controls would end a step at every sample). :func:`sample_pieces` cuts a run into stretches
and :func:`integrate_samples` runs an integrator over one.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model.batch import call_into_numpy


def hermite_coefficients(dt, h: np.ndarray, h_dot: np.ndarray) -> np.ndarray:
    """Cubic Hermite pieces through the samples: (nt - 1, 4, N) coefficients a, b, c, d of
    h = a + b tau + c tau^2 + d tau^3 on [t_k, t_k+1], tau = (t - t_k)/dt_k.

    ``dt`` [s] is the step, one number or one per piece (nt - 1,) for a non-uniform grid. The
    road then matches h and h' at every sample, and its rate is the exact derivative of its
    height, so the road's work and the tire's stored energy agree to solver accuracy.
    """
    step = np.reshape(np.asarray(dt, dtype=float), (-1, 1))
    h0, h1 = h[:-1], h[1:]
    d0, d1 = step * h_dot[:-1], step * h_dot[1:]
    return np.stack([h0, d0, 3 * (h1 - h0) - 2 * d0 - d1, 2 * (h0 - h1) + d0 + d1], axis=1)


def _lookup_road(t: np.ndarray, h: np.ndarray, h_dot: np.ndarray, time: ca.MX):
    """(h(t), h'(t)) as CasADi expressions: the piecewise cubic Hermite road on the samples
    at times t (strictly increasing, uniform or not)."""
    steps = np.diff(t)
    coefficients = hermite_coefficients(steps, h, h_dot)  # (nt - 1, 4, N)
    pieces, n = coefficients.shape[0], h.shape[1]
    # One row per piece: the 4 N coefficients and 1/dt_k (the rate's time scale).
    table = np.hstack([coefficients.reshape(pieces, -1), 1.0 / steps[:, None]])
    # CasADi takes Python lists several times faster than NumPy arrays (which it converts
    # entry by entry): 5 ms instead of 17 ms for a 3 s run's 100 000 numbers.
    index = list(range(pieces))
    if np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
        position = (time - float(t[0])) / float(steps[0])
    else:  # the piece number k + tau, linear in time on each piece
        position = ca.interpolant("road_piece_at", "linear", [t.tolist()], list(range(t.size)))(
            ca.fmin(ca.fmax(time, float(t[0])), float(t[-1]))
        )
    k = ca.fmin(ca.fmax(ca.floor(position), 0.0), float(pieces - 1))
    tau = position - k
    if pieces == 1:  # a one-step run: CasADi's interpolant needs two grid points
        row = ca.DM(table[0])
    else:
        row = ca.interpolant("road_pieces", "linear", [index], table.ravel().tolist())(k)
    a, b, c, d = ca.vertsplit(ca.reshape(row[: 4 * n], n, 4).T, 1)
    height = a + tau * (b + tau * (c + tau * d))
    rate = (b + tau * (2 * c + 3 * tau * d)) * row[4 * n]
    return height.T, rate.T


def road_function(t: np.ndarray, h: np.ndarray, h_dot: np.ndarray):
    """time -> (h(t), h'(t)) as CasADi expressions of the Hermite road (checked grid)."""
    if not np.all(np.diff(t) > 0.0):
        raise InputError("the nonlinear model needs road samples at increasing times")
    return lambda time: _lookup_road(t, h, h_dot, time)


def sample_pieces(n_samples: int, pieces: int) -> list[tuple[int, int]]:
    """(first, last) sample indices of ``pieces`` consecutive stretches of ``n_samples``
    samples (as equal as whole samples allow, each sharing its last sample with the next's
    first), at most one per interval: the solver restarts at each, so that a progress bar
    can advance."""
    bounds = np.linspace(0, n_samples - 1, max(1, min(int(pieces), n_samples - 1)) + 1)
    bounds = bounds.round().astype(int)
    return list(zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True))


def integrate_samples(integrator: ca.Function, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Run a CasADi integrator from ``x0``: (states, quadratures) at its output times, one row
    per time, evaluated straight into NumPy (no DM conversion of the time history). Raises
    :class:`InputError` with CasADi's message when the integration fails."""
    arguments = [
        x0 if name == "x0" else np.zeros(integrator.nnz_in(j))
        for j, name in enumerate(integrator.name_in())
    ]
    try:
        out = call_into_numpy(integrator, arguments)
    except RuntimeError as err:
        raise InputError(f"the nonlinear integration failed: {err}") from None
    if out is None:
        raise InputError("the nonlinear integration failed (CasADi reported an error code)")
    named = dict(zip(integrator.name_out(), out, strict=True))
    return named["xf"], named["qf"]
