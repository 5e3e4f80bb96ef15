"""Time histories of a vehicle on a road: Newmark (as the paper) or the exact reference.

Road heights h and rates h_dot are sampled per unit at t_k = k dt; the force on the model is
F = K_road h + C_road h_dot. ``method="newmark"`` is the paper's average-acceleration Newmark
(beta = 1/4, gamma = 1/2); ``method="exact"`` is the exact discretisation of the generated
state space with the road treated as piecewise linear between samples (first-order hold).

Vehicles whose harvesters all have an inductance are simulated with the RL-circuit model (coil
currents as states, generated ``circuit_state_space``) by the exact method. Newmark's method is
a scheme for the second-order mechanical model M q'' + C q' + K q = F only, so asking for it on
the circuit model is an error (pass ``use_circuit=False`` for the damper reduction instead).
Every response carries its energy ledger (``response.ledger``,
:func:`regen_suspension.linear.energy.time_ledger`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..model import VehicleModel
from ..numerics.integrators import TimeHistory, exact_foh, newmark

if TYPE_CHECKING:
    from .energy import Ledger

METHODS = ("newmark", "exact")
PAPER_DT = 0.0005  # s, the paper's Newmark step


@dataclass(frozen=True)
class TimeResponse:
    """A time history of the linear vehicle.

    Attributes
    ----------
    t : numpy.ndarray, shape (nt,)
        Sample times [s].
    q, v, a : numpy.ndarray, shape (nt, 3+N)
        Displacements [m, rad], velocities [m/s, rad/s] and accelerations [m/s^2, rad/s^2].
    h, h_dot : numpy.ndarray, shape (nt, N)
        Road heights [m] and rates [m/s].
    method : str
        The integrator ("newmark" or "exact").
    current : numpy.ndarray or None, shape (nt, N)
        Coil currents [A] for the RL-circuit model; None for the damper model.
    model : VehicleModel or None
        The vehicle model that produced it (for :attr:`ledger`).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    h: np.ndarray
    h_dot: np.ndarray
    method: str
    current: np.ndarray | None = None
    model: VehicleModel | None = field(default=None, repr=False, compare=False)

    @property
    def state(self) -> np.ndarray:
        """x = [q; q'] per sample (nt, 2 (3+N))."""
        return np.hstack([self.q, self.v])

    @cached_property
    def ledger(self) -> Ledger:
        """Energy balance over the history (:func:`regen_suspension.linear.energy.time_ledger`)."""
        if self.model is None:
            raise InputError("response has no model; use energy.time_ledger(model, response)")
        from .energy import time_ledger

        return time_ledger(self.model, self)


def simulate(
    model: VehicleModel,
    h,
    h_dot,
    dt: float = PAPER_DT,
    method: str = "newmark",
    q0=None,
    v0=None,
    use_circuit: bool | None = None,
    i0=None,
) -> TimeResponse:
    """Time response of the linear vehicle to sampled road input.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    h, h_dot : array_like, shape (nt, N)
        Road heights [m] and their rates [m/s] under each unit, sampled at step ``dt``.
    dt : float
        Time step [s].
    method : str
        "newmark" (average acceleration) or "exact" (exact discretisation for a
        first-order-hold input).
    q0, v0 : array_like, shape (3+N,), optional
        Initial displacements [m, rad] and velocities [m/s, rad/s]; default rest.
    use_circuit : bool or None
        RL-circuit model; None: whenever the vehicle has inductances (needs ``method="exact"``).
    i0 : array_like, shape (N,), optional
        Initial coil currents [A]; default zero.

    Returns
    -------
    TimeResponse
        ``t`` [s], ``q``, ``v``, ``a`` and the road samples; ``time_ledger`` balances it.

    Raises
    ------
    InputError
        Inconsistent shapes, a bad step or method.
    """
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    h, h_dot = (np.asarray(a, dtype=float) for a in (h, h_dot))
    if h.shape != h_dot.shape or h.ndim != 2 or h.shape[1] != model.n_units:
        raise InputError(f"h and h_dot must both have shape (nt, {model.n_units})")
    if use_circuit is None:
        use_circuit = model.has_circuit
    if use_circuit and method == "newmark":
        raise InputError(
            "Newmark's method integrates the mechanical model only; the RL-circuit model "
            "(harvester inductances given) needs method='exact', or pass use_circuit=False "
            "for the damper reduction C = (B l)^2 / (R + r)"
        )
    if not use_circuit and i0 is not None:
        raise InputError("i0 (initial coil currents) needs the RL-circuit model")
    m = model.matrices
    n = model.n_dofs
    current = None
    if method == "newmark":
        force = h @ m.K_road.T + h_dot @ m.C_road.T
        hist = newmark(m.M, m.C, m.K, force, dt, q0, v0)
    else:
        A, B = model.circuit_state_space if use_circuit else model.state_space
        parts = [np.zeros(n) if q0 is None else q0, np.zeros(n) if v0 is None else v0]
        if use_circuit:
            parts.append(np.zeros(model.n_units) if i0 is None else i0)
        u = np.hstack([h, h_dot])
        t, x = exact_foh(A, B, u, dt, np.concatenate(parts))
        xdot = x @ A.T + u @ B.T
        hist = TimeHistory(t, x[:, :n], x[:, n : 2 * n], xdot[:, n : 2 * n])
        if use_circuit:
            current = x[:, 2 * n :]
    return TimeResponse(
        hist.t, hist.q, hist.v, hist.a, h, h_dot, method, current=current, model=model
    )


def batch_simulate(models, h, h_dot, dt: float, method: str = "newmark") -> list:
    """``simulation.simulate`` for each model on the same sampled road (list of TimeResponse).

    The recurrences are already vectorised over time (recursive doubling), so a loop over
    designs costs only its small per-design setup; h, h_dot (nt, N) [m, m/s], dt [s].
    """
    return [simulate(m, h, h_dot, dt, method) for m in models]
