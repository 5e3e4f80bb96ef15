"""Generic linear time integrators for M q'' + C q' + K q = F(t) and x' = A x + B u.

No vehicle knowledge lives here: matrices and sampled inputs in, sampled states out. Units are
whatever the caller uses consistently (SI in this project: q [m or rad], v [m/s or rad/s],
a [m/s^2 or rad/s^2], F [N or N m], t and dt [s]).

Both methods reduce to one discrete recurrence on a state x (sampled at t_k = k dt)::

    x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 u_{k+1}

- :func:`newmark`: Newmark's method (default average acceleration, beta = 1/4, gamma = 1/2, the
  paper's choice). Because it enforces M a_k + C v_k + K q_k = F_k at every sample, a_k is a
  function of (q_k, v_k, F_k), so the state is x = [q; v] and the map is exact algebra on the
  textbook scheme, not an approximation of it.
- :func:`exact_foh`: exact discretisation of x' = A x + B u for u piecewise linear between
  samples (first-order hold) or piecewise constant (zero-order hold), via Van Loan's block
  matrix exponential.

:func:`linear_recurrence` runs the recurrence for all samples at once by recursive doubling
(a parallel-prefix scan: about log2(n_samples) matrix products instead of one small product per
step), which removes the per-step Python overhead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .. import errors
from ..errors import InputError

__all__ = [
    "TimeHistory",
    "discretize",
    "exact_foh",
    "exact_second_order",
    "linear_recurrence",
    "newmark",
    "newmark_map",
    "second_order_state_space",
]


@dataclass(frozen=True)
class TimeHistory:
    """Sampled response of M q'' + C q' + K q = F.

    t (nt,) [s]; q (nt, ndof) displacements; v (nt, ndof) velocities; a (nt, ndof)
    accelerations, row k at time t[k].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


# ---------------------------------------------------------------------------------------------
# Input checks
# ---------------------------------------------------------------------------------------------


def _matrix(x, name: str, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    """Finite float matrix, with its shape checked where rows/cols are given."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or rows not in (None, arr.shape[0]) or cols not in (None, arr.shape[1]):
        want = f"{rows or '?'}x{cols or '?'}"
        raise InputError(f"{name} must be a {want} matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains non-finite entries")
    return arr


def _square(x, name: str) -> np.ndarray:
    arr = _matrix(x, name)
    if arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise InputError(f"{name} must be square and non-empty, got shape {arr.shape}")
    return arr


def _mck(M, C, K) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    M = _square(M, "M")
    n = M.shape[0]
    return M, _matrix(C, "C", n, n), _matrix(K, "K", n, n)


def _lu_nonsingular(A: np.ndarray, name: str):
    if np.linalg.cond(A) * np.finfo(float).eps >= 1.0:
        raise InputError(f"{name} is singular (or numerically so)")
    return sla.lu_factor(A, check_finite=False)


def _eom_terms(M, C, K) -> tuple[np.ndarray, np.ndarray]:
    """(M^-1, M^-1 [K, C]): the equation of motion solved for a is a = M^-1 F - M^-1 [K, C] x.

    Both methods need M^-1 (initial acceleration, state space); a singular M means massless
    DOFs, which these ODE methods cannot integrate.
    """
    Minv = sla.lu_solve(_lu_nonsingular(M, "M"), np.eye(M.shape[0]))
    return Minv, np.hstack([Minv @ K, Minv @ C])


def _samples(u, width: int, name: str) -> np.ndarray:
    """Sampled input as (nt, width); a 1-D array is accepted only when width == 1."""
    arr = np.asarray(u, dtype=float)
    if arr.ndim == 1 and width == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] != width or arr.shape[0] < 1:
        raise InputError(f"{name} must have shape (n_steps + 1, {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains non-finite entries")
    return arr


def _initial(x0, n: int, name: str) -> np.ndarray:
    if x0 is None:
        return np.zeros(n)
    arr = np.asarray(x0, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be a finite vector of length {n}, got shape {arr.shape}")
    return arr


def _step(dt) -> float:
    return errors.positive("dt", dt, "s")


# ---------------------------------------------------------------------------------------------
# The shared recurrence
# ---------------------------------------------------------------------------------------------


def linear_recurrence(Phi, Gamma0, Gamma1, u, x0) -> np.ndarray:
    """All states of x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 u_{k+1}, k = 0 .. nt-2.

    Phi (nx, nx); Gamma0, Gamma1 (nx, nu); u (nt, nu) input samples; x0 (nx,).
    Returns x (nt, nx) with x[0] = x0.

    With g_0 = x0 and g_k = Gamma0 u_{k-1} + Gamma1 u_k, x_k = sum_{j<=k} Phi^(k-j) g_j.
    Recursive doubling builds that sum in ceil(log2 nt) passes: after the pass with shift s,
    row k holds the sum over j in (k - 2s, k], using Phi^s from repeated squaring. Rounding
    differs from a step-by-step loop at the level of nt * eps, which is also the level at which
    such a loop drifts from exact arithmetic on an undamped system.
    """
    Phi = _square(Phi, "Phi")
    nx = Phi.shape[0]
    Gamma0 = _matrix(Gamma0, "Gamma0", nx)
    Gamma1 = _matrix(Gamma1, "Gamma1", nx, Gamma0.shape[1])
    u = _samples(u, Gamma0.shape[1], "u")
    nt = u.shape[0]
    y = np.empty((nt, nx))
    y[0] = _initial(x0, nx, "x0")
    # All input contributions in two matrix products (row form: rows are time samples).
    y[1:] = u[:-1] @ Gamma0.T + u[1:] @ Gamma1.T
    power_t = Phi.T.copy()  # (Phi^s)^T, applied to rows
    shift = 1
    while shift < nt:
        y[shift:] += y[:-shift] @ power_t  # right side is evaluated before the in-place add
        shift *= 2
        if shift < nt:
            power_t = power_t @ power_t
    return y


# ---------------------------------------------------------------------------------------------
# Newmark
# ---------------------------------------------------------------------------------------------


def newmark_map(M, C, K, dt, beta=0.25, gamma=0.5):
    """One-step map of Newmark's method on x = [q; v]: returns (Phi, Gamma0, Gamma1).

    Textbook scheme, with S = M + gamma dt C + beta dt^2 K factorised once::

        S a_{k+1} = F_{k+1} - K q_k - (C + dt K) v_k - ((1-gamma) dt C + (1/2-beta) dt^2 K) a_k
        q_{k+1}   = q_k + dt v_k + dt^2 ((1/2 - beta) a_k + beta a_{k+1})
        v_{k+1}   = v_k + dt ((1 - gamma) a_k + gamma a_{k+1})

    and a_k = M^-1 (F_k - C v_k - K q_k), which the scheme satisfies at every sample.
    dt [s]; beta, gamma dimensionless (>= 0).
    """
    M, C, K = _mck(M, C, K)
    dt = _step(dt)
    beta, gamma = float(beta), float(gamma)
    if not (np.isfinite(beta) and np.isfinite(gamma) and beta >= 0.0 and gamma >= 0.0):
        raise InputError(f"beta and gamma must be finite and >= 0, got {beta}, {gamma}")
    n = M.shape[0]
    eye = np.eye(n)
    lu_s = _lu_nonsingular(
        M + gamma * dt * C + beta * dt**2 * K, "S = M + gamma dt C + beta dt^2 K"
    )

    # a_{k+1} = Aq q_k + Av v_k + Aa a_k + Af F_{k+1}
    Af = sla.lu_solve(lu_s, eye)
    Aq = -Af @ K
    Av = -Af @ (C + dt * K)
    Aa = -Af @ ((1.0 - gamma) * dt * C + (0.5 - beta) * dt**2 * K)
    # Rows of [q_{k+1}; v_{k+1}] in terms of (q_k, v_k, a_k, F_{k+1}).
    bq, gv = beta * dt**2, gamma * dt
    Pq = np.block([[eye + bq * Aq, dt * eye + bq * Av], [gv * Aq, eye + gv * Av]])
    Pa = np.vstack([(0.5 - beta) * dt**2 * eye + bq * Aa, (1.0 - gamma) * dt * eye + gv * Aa])
    Gamma1 = np.vstack([bq * Af, gv * Af])
    # Eliminate a_k = Minv F_k - Minv [K, C] x_k.
    Minv, Minv_kc = _eom_terms(M, C, K)
    Phi = Pq - Pa @ Minv_kc
    Gamma0 = Pa @ Minv
    return Phi, Gamma0, Gamma1


def _history(dt: float, x: np.ndarray, force: np.ndarray, M, C, K) -> TimeHistory:
    """History from states x = [q, v] (nt, 2 ndof); accelerations from the equation of motion."""
    Minv, Minv_kc = _eom_terms(M, C, K)
    n = M.shape[0]
    return TimeHistory(
        t=dt * np.arange(x.shape[0]),
        q=x[:, :n],
        v=x[:, n:],
        a=force @ Minv.T - x @ Minv_kc.T,
    )


def newmark(M, C, K, force, dt, q0=None, v0=None, beta=0.25, gamma=0.5) -> TimeHistory:
    """Newmark integration of M q'' + C q' + K q = F(t).

    force (n_steps + 1, ndof): F at t_k = k dt [N]; dt [s]; q0, v0 (ndof,) initial
    displacement and velocity (default zero). The initial acceleration comes from the equation
    of motion at t = 0. Default beta = 1/4, gamma = 1/2: average acceleration (unconditionally
    stable, no numerical damping; a mode of frequency w [rad/s] oscillates at w_h with
    tan(w_h dt / 2) = w dt / 2, i.e. the period is elongated).
    """
    M, C, K = _mck(M, C, K)
    n = M.shape[0]
    dt = _step(dt)
    force = _samples(force, n, "force")
    x0 = np.concatenate([_initial(q0, n, "q0"), _initial(v0, n, "v0")])
    Phi, Gamma0, Gamma1 = newmark_map(M, C, K, dt, beta, gamma)
    x = linear_recurrence(Phi, Gamma0, Gamma1, force, x0)
    return _history(dt, x, force, M, C, K)


# ---------------------------------------------------------------------------------------------
# Exact discretisation
# ---------------------------------------------------------------------------------------------


def discretize(A, B, dt, hold="foh"):
    """Exact one-step map (Phi, Gamma0, Gamma1) of x' = A x + B u over dt [s].

    hold="foh": u linear between samples; hold="zoh": u constant (= u_k) on [t_k, t_k+1).
    Van Loan: expm(dt [[A, B, 0], [0, 0, I/dt], [0, 0, 0]]) has top blocks
    Phi = e^(A dt), G1 = int_0^dt e^(A s) ds B and G2 = int_0^dt e^(A (dt-s)) B s/dt ds, so
    x_{k+1} = Phi x_k + G1 u_k + G2 (u_{k+1} - u_k).
    """
    A = _square(A, "A")
    nx = A.shape[0]
    B = _matrix(B, "B", nx)
    dt = _step(dt)
    if hold not in ("foh", "zoh"):
        raise InputError(f"hold must be 'foh' or 'zoh', got {hold!r}")
    nu = B.shape[1]
    block = np.zeros((nx + 2 * nu, nx + 2 * nu))
    block[:nx, :nx] = A * dt
    block[:nx, nx : nx + nu] = B * dt
    block[nx : nx + nu, nx + nu :] = np.eye(nu)
    expo = sla.expm(block)
    Phi = expo[:nx, :nx]
    G1 = expo[:nx, nx : nx + nu]
    if hold == "zoh":
        return Phi, G1, np.zeros_like(G1)
    G2 = expo[:nx, nx + nu :]
    return Phi, G1 - G2, G2


def exact_foh(A, B, u, dt, x0=None, hold="foh"):
    """Exact sampled response of x' = A x + B u for held input samples.

    u (n_steps + 1, nu) input at t_k = k dt (1-D allowed for one input); dt [s]; x0 (nx,)
    (default zero); hold "foh" (piecewise linear) or "zoh" (piecewise constant).
    Returns (t (nt,), x (nt, nx)).
    """
    Phi, Gamma0, Gamma1 = discretize(A, B, dt, hold)
    x = linear_recurrence(Phi, Gamma0, Gamma1, u, x0)
    return float(dt) * np.arange(x.shape[0]), x


def second_order_state_space(M, C, K):
    """(A, Bf) with x = [q; q'] and x' = A x + Bf F.

    A = [[0, I], [-M^-1 K, -M^-1 C]], Bf = [0; M^-1]; units as for M, C, K (SI: kg, N s/m, N/m).
    """
    M, C, K = _mck(M, C, K)
    n = M.shape[0]
    Minv, Minv_kc = _eom_terms(M, C, K)
    A = np.vstack([np.hstack([np.zeros((n, n)), np.eye(n)]), -Minv_kc])
    Bf = np.vstack([np.zeros((n, n)), Minv])
    return A, Bf


def exact_second_order(M, C, K, force, dt, q0=None, v0=None) -> TimeHistory:
    """Exact response of M q'' + C q' + K q = F(t) for F linear between samples.

    The reference for :func:`newmark`: same arguments (force (n_steps + 1, ndof) [N],
    dt [s], q0, v0), same output, accelerations from the equation of motion.
    """
    A, Bf = second_order_state_space(M, C, K)
    M, C, K = _mck(M, C, K)
    n = M.shape[0]
    x0 = np.concatenate([_initial(q0, n, "q0"), _initial(v0, n, "v0")])
    force = _samples(force, n, "force")
    _, x = exact_foh(A, Bf, force, dt, x0)
    return _history(float(dt), x, force, M, C, K)
