"""Steady state under harmonic road input (paper Eqs. 29-36), two independent ways.

Road heights h_l(t) = Im{H_l e^{j w t}} give q(t) = Im{Q e^{j w t}} with
(K - w^2 M + j w C) Q = (K_road + j w C_road) H. :func:`direct` solves that system;
:func:`modal` uses mode summation with the undamped modes and the full, non-diagonal modal
damping d = Phi^T C Phi (the damping is not proportional, so the modal equations stay coupled):
(Lambda^2 - w^2 I + j w d) eta = Phi^T F, Q = Phi eta.

Physical signals are imaginary parts; time averages of products are (1/2) Re(conj(a) b)
(:func:`mean_product`), never products of complex amplitudes.

Both are the damper model (harvesters as C_l = (B l)^2 / (R + r)). :func:`circuit` is the
RL-circuit model (coil currents as states, from the generated ``circuit_state_space``) by its
frequency response; :func:`steady_state` picks the circuit model whenever every unit has an
inductance. Every response carries its mean-power ledger (``response.ledger``,
:func:`regen_suspension.energy.harmonic_powers`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from . import errors
from .errors import InputError
from .model import VehicleModel
from .modes import natural_modes
from .roads import harmonic_road_phasors

if TYPE_CHECKING:
    from .energy import HarmonicPowers


@dataclass(frozen=True)
class HarmonicResponse:
    """Complex amplitudes over frequency.

    omega (nw,) [rad/s]; road (nw, N) road height amplitudes H_l [m]; q (nw, 3+N)
    displacement amplitudes [m, rad]. Rates follow as j w times the amplitude. ``current``
    (nw, N) coil current amplitudes [A] for the RL-circuit model, None for the damper model.
    ``model`` is the vehicle model that produced it (for :attr:`ledger`).
    """

    omega: np.ndarray
    road: np.ndarray
    q: np.ndarray
    current: np.ndarray | None = None
    model: VehicleModel | None = field(default=None, repr=False, compare=False)

    @cached_property
    def ledger(self) -> HarmonicPowers:
        """Mean powers per unit and mechanism (:func:`regen_suspension.energy.harmonic_powers`)."""
        if self.model is None:
            raise InputError("response has no model; use energy.harmonic_powers(model, response)")
        from .energy import harmonic_powers

        return harmonic_powers(self.model, self)

    @property
    def road_rate(self) -> np.ndarray:
        return 1j * self.omega[:, None] * self.road

    @property
    def velocity(self) -> np.ndarray:
        return 1j * self.omega[:, None] * self.q

    @property
    def acceleration(self) -> np.ndarray:
        return -(self.omega[:, None] ** 2) * self.q


def mean_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Time average of Im{a e^{jwt}} Im{b e^{jwt}} over a period: (1/2) Re(conj(a) b)."""
    return 0.5 * np.real(np.conj(a) * b)


def _inputs(omega, road, n_units) -> tuple[np.ndarray, np.ndarray]:
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega < 0):
        raise InputError("omega must be a 1-D array of finite frequencies >= 0 [rad/s]")
    road = np.asarray(road, dtype=complex)
    if road.ndim == 1:
        road = np.broadcast_to(road, (omega.size, road.size))
    if road.shape != (omega.size, n_units):
        raise InputError(f"road amplitudes must have shape ({n_units},) or (nw, {n_units})")
    return omega, road


def _forcing(model: VehicleModel, omega, road) -> np.ndarray:
    m = model.matrices
    return road @ m.K_road.T + (1j * omega[:, None] * road) @ m.C_road.T


def direct(model: VehicleModel, omega, road) -> HarmonicResponse:
    """Solve (K - w^2 M + j w C) Q = F for every w (batched)."""
    omega, road = _inputs(omega, road, model.n_units)
    m = model.matrices
    w = omega[:, None, None]
    dynamic = m.K[None] - w**2 * m.M[None] + 1j * w * m.C[None]
    q = np.linalg.solve(dynamic, _forcing(model, omega, road)[..., None])[..., 0]
    return HarmonicResponse(omega, road, q, model=model)


def modal(model: VehicleModel, omega, road) -> HarmonicResponse:
    """Mode summation with the coupled (non-diagonal) modal damping matrix (Eqs. 29-36)."""
    omega, road = _inputs(omega, road, model.n_units)
    modes = natural_modes(model)
    Phi = modes.shapes
    d = Phi.T @ model.matrices.C @ Phi
    w = omega[:, None, None]
    modal_dynamic = np.diag(modes.omega**2)[None] - w**2 * np.eye(len(Phi))[None] + 1j * w * d
    generalised = _forcing(model, omega, road) @ Phi
    eta = np.linalg.solve(modal_dynamic, generalised[..., None])[..., 0]
    return HarmonicResponse(omega, road, eta @ Phi.T, model=model)


def circuit(model: VehicleModel, omega, road) -> HarmonicResponse:
    """RL-circuit model: X = (j w I - A_e)^-1 B_e U, x_e = [q; q'; I], U = [H; j w H]."""
    omega, road = _inputs(omega, road, model.n_units)
    A, B = model.circuit_state_space
    u = np.hstack([road, 1j * omega[:, None] * road])
    dynamic = 1j * omega[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    x = np.linalg.solve(dynamic, (u @ B.T)[..., None])[..., 0]
    nq = model.n_dofs
    return HarmonicResponse(omega, road, x[:, :nq], current=x[:, 2 * nq :], model=model)


def steady_state(model: VehicleModel, omega, road, use_circuit: bool | None = None):
    """The harmonic steady state: RL-circuit model if ``use_circuit`` (default: whenever the
    vehicle has inductances, ``model.has_circuit``), else the damper model (:func:`direct`)."""
    if use_circuit is None:
        use_circuit = model.has_circuit
    return circuit(model, omega, road) if use_circuit else direct(model, omega, road)


def sinusoid(
    model: VehicleModel,
    speed: float,
    wavenumber: float = 1.0,
    units=None,
    height: float = 1.0,
    use_circuit: bool | None = None,
) -> HarmonicResponse:
    """Steady state on the road h = height sin(beta x) at ``speed`` V [m/s], omega = beta V.

    Met by the 1-based ``units`` (None: all), each delayed by its distance behind the
    front-most unit: h_l(t) = height sin(beta (V t - (x_front - x_l))). wavenumber beta
    [rad/m] > 0, height [m] > 0; model choice as in :func:`steady_state`.
    """
    speed = errors.speed("speed", speed)
    wavenumber = errors.wavenumber("wavenumber", wavenumber)
    height = errors.road_amplitude("height", height)
    units = range(1, model.n_units + 1) if units is None else units
    x = [u.x for u in model.vehicle.units]
    road = height * harmonic_road_phasors(x, units, wavenumber)
    return steady_state(model, [wavenumber * speed], road, use_circuit)
