"""The Newmark loop a user would write by hand: the "peer" that
regen_suspension.numerics.integrators
is benchmarked (and tested) against.

Deliberately plain: one Python iteration per time step, the textbook predictor-corrector form,
one linear solve per step. No vehicle
knowledge; SI units as for the fast version.
"""

import numpy as np


def plain_newmark(M, C, K, force, dt, q0, v0, beta=0.25, gamma=0.5):
    """Integrate M q'' + C q' + K q = F(t) step by step.

    force (n_steps + 1, ndof): F at t_k = k dt [N]; dt [s]; q0, v0 (ndof,) initial state.
    Returns (q, v, a), each (n_steps + 1, ndof).
    """
    M, C, K = (np.asarray(X, dtype=float) for X in (M, C, K))
    force = np.asarray(force, dtype=float)
    n_samples, ndof = force.shape
    q = np.zeros((n_samples, ndof))
    v = np.zeros((n_samples, ndof))
    a = np.zeros((n_samples, ndof))
    q[0] = q0
    v[0] = v0
    a[0] = np.linalg.solve(M, force[0] - C @ v[0] - K @ q[0])

    S = M + gamma * dt * C + beta * dt**2 * K  # effective "stiffness" for the new acceleration
    for k in range(n_samples - 1):
        # Predictors: what q and v would be if a stayed a[k] (the explicit part of the update).
        q_pred = q[k] + dt * v[k] + (0.5 - beta) * dt**2 * a[k]
        v_pred = v[k] + (1.0 - gamma) * dt * a[k]
        # Equilibrium at t_{k+1} fixes the new acceleration.
        a[k + 1] = np.linalg.solve(S, force[k + 1] - C @ v_pred - K @ q_pred)
        q[k + 1] = q_pred + beta * dt**2 * a[k + 1]
        v[k + 1] = v_pred + gamma * dt * a[k + 1]
    return q, v, a
