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
:func:`regen_suspension.linear.energy.harmonic_powers`).

Self-check: every solution is put back into its equations before it is returned; a residual
above ``SOLVE_RTOL`` of the forcing raises :class:`~regen_suspension.errors.IllConditionedError`
(the system is too ill-conditioned for double precision at that frequency, e.g. a harvester
damping of 1e300 N s/m next to stiffnesses of 1e5 N/m).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from .. import errors
from ..errors import IllConditionedError, InputError
from ..model import VehicleModel
from ..roads.profiles import harmonic_road_phasors
from .modes import natural_modes

if TYPE_CHECKING:
    from .energy import HarmonicPowers


SOLVE_RTOL = 1e-8
"""Largest accepted max |A x - b| / max |b| of a harmonic solve, per frequency (A x = b the
physical equations: (K - w^2 M + j w C) Q = F, or the circuit state equations)."""


@dataclass(frozen=True)
class HarmonicResponse:
    """Complex amplitudes of the steady state over frequency.

    Rates follow as j omega times the amplitude.

    Attributes
    ----------
    omega : numpy.ndarray, shape (nw,)
        Angular frequencies [rad/s].
    road : numpy.ndarray, shape (nw, N)
        Road height amplitudes H_l [m].
    q : numpy.ndarray, shape (nw, 3+N)
        Displacement amplitudes [m, rad].
    current : numpy.ndarray or None, shape (nw, N)
        Coil current amplitudes [A] for the RL-circuit model; None for the damper model.
    model : VehicleModel or None
        The vehicle model that produced it (for :attr:`ledger`).
    """

    omega: np.ndarray
    road: np.ndarray
    q: np.ndarray
    current: np.ndarray | None = None
    model: VehicleModel | None = field(default=None, repr=False, compare=False)

    @cached_property
    def ledger(self) -> HarmonicPowers:
        """Mean powers per unit and mechanism
        (:func:`regen_suspension.linear.energy.harmonic_powers`)."""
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


def check_solution(dynamic: np.ndarray, x: np.ndarray, rhs: np.ndarray, omega, what: str) -> None:
    """Raise IllConditionedError unless dynamic @ x = rhs to SOLVE_RTOL at every frequency.

    dynamic (nw, n, n), x and rhs (nw, n). The residual is relative to the forcing, not to
    |dynamic| |x|: a solve that is backward stable but whose answer is swamped by rounding
    in a term 10^16 times the forcing leaves a residual of the forcing's size, and fails.
    """
    with np.errstate(all="ignore"):
        residual = np.abs(np.einsum("wij,wj->wi", dynamic, x) - rhs).max(axis=1, initial=0.0)
        size = np.abs(rhs).max(axis=1, initial=0.0)
        relative = np.where(size > 0.0, residual / size, np.where(residual > 0.0, np.inf, 0.0))
    bad = ~(relative <= SOLVE_RTOL)  # also NaN
    if np.any(bad):
        i = int(np.argmax(np.where(bad, np.nan_to_num(relative, nan=np.inf), -1.0)))
        raise IllConditionedError(
            f"{what}: the harmonic solve is ill-conditioned at omega = {omega[i]:.6g} rad/s: "
            f"its solution leaves a residual of {relative[i]:.2g} of the forcing (tolerance "
            f"{SOLVE_RTOL:g}); the vehicle's parameters differ too much in scale for double "
            "precision"
        )


def _forcing(model: VehicleModel, omega, road) -> np.ndarray:
    m = model.matrices
    return road @ m.K_road.T + (1j * omega[:, None] * road) @ m.C_road.T


def _dynamic(model: VehicleModel, omega: np.ndarray) -> np.ndarray:
    """K - w^2 M + j w C for every w, (nw, n, n)."""
    m = model.matrices
    w = omega[:, None, None]
    with np.errstate(all="ignore"):
        return m.K[None] - w**2 * m.M[None] + 1j * w * m.C[None]


def direct(model: VehicleModel, omega, road) -> HarmonicResponse:
    """Solve (K - w^2 M + j w C) Q = F for every w (batched), then check it (SOLVE_RTOL)."""
    omega, road = _inputs(omega, road, model.n_units)
    dynamic = _dynamic(model, omega)
    forcing = _forcing(model, omega, road)
    with np.errstate(all="ignore"):
        q = np.linalg.solve(dynamic, forcing[..., None])[..., 0]
    check_solution(dynamic, q, forcing, omega, f"harmonic response of {model.vehicle.name!r}")
    return HarmonicResponse(omega, road, q, model=model)


def modal(model: VehicleModel, omega, road) -> HarmonicResponse:
    """Mode summation with the coupled (non-diagonal) modal damping matrix (Eqs. 29-36),
    checked in physical coordinates (SOLVE_RTOL)."""
    omega, road = _inputs(omega, road, model.n_units)
    modes = natural_modes(model)
    Phi = modes.shapes
    d = Phi.T @ model.matrices.C @ Phi
    w = omega[:, None, None]
    modal_dynamic = np.diag(modes.omega**2)[None] - w**2 * np.eye(len(Phi))[None] + 1j * w * d
    forcing = _forcing(model, omega, road)
    with np.errstate(all="ignore"):
        eta = np.linalg.solve(modal_dynamic, (forcing @ Phi)[..., None])[..., 0]
    q = eta @ Phi.T
    # Checked in physical coordinates: the same test as ``direct``, independent of the modes.
    check_solution(
        _dynamic(model, omega), q, forcing, omega, f"modal response of {model.vehicle.name!r}"
    )
    return HarmonicResponse(omega, road, q, model=model)


def circuit(model: VehicleModel, omega, road) -> HarmonicResponse:
    """RL-circuit model: X = (j w I - A_e)^-1 B_e U, x_e = [q; q'; I], U = [H; j w H]."""
    omega, road = _inputs(omega, road, model.n_units)
    A, B = model.circuit_state_space
    u = np.hstack([road, 1j * omega[:, None] * road])
    dynamic = 1j * omega[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    rhs = u @ B.T
    with np.errstate(all="ignore"):
        x = np.linalg.solve(dynamic, rhs[..., None])[..., 0]
    check_solution(dynamic, x, rhs, omega, f"RL-circuit response of {model.vehicle.name!r}")
    nq = model.n_dofs
    return HarmonicResponse(omega, road, x[:, :nq], current=x[:, 2 * nq :], model=model)


def steady_state(model: VehicleModel, omega, road, use_circuit: bool | None = None):
    """The harmonic steady state of the linear vehicle under sinusoidal road input.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    omega : float or array_like
        Angular frequencies [rad/s].
    road : array_like, shape (N,) or (n_omega, N)
        Complex road-height phasors per unit [m].
    use_circuit : bool or None
        RL-circuit model (coil currents as states); None: whenever the vehicle has inductances
        (``model.has_circuit``). Otherwise the damper model.

    Returns
    -------
    HarmonicResponse
        Complex amplitudes of the coordinates (and currents), with their energy terms.

    Raises
    ------
    IllConditionedError
        The solve residual exceeds its tolerance.
    InputError
        Bad frequencies or road phasors.
    """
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
    """Steady state on the road h = height sin(beta x) at ``speed`` V, omega = beta V.

    Met by the 1-based ``units`` (None: all), each delayed by its distance behind the front-most
    unit: h_l(t) = height sin(beta (V t - (x_front - x_l))).

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    speed : float
        Speed V [m/s].
    wavenumber : float
        Road wavenumber beta [rad/m] > 0.
    units : sequence of int, optional
        1-based units on the sinusoid; default all.
    height : float
        Road amplitude [m] > 0.
    use_circuit : bool or None
        Model choice as in :func:`steady_state`.

    Returns
    -------
    HarmonicResponse
        The complex amplitudes at omega = beta V.

    Raises
    ------
    InputError
        Bad speed, wavenumber, height or units.
    """
    speed = errors.speed("speed", speed)
    wavenumber = errors.wavenumber("wavenumber", wavenumber)
    height = errors.road_amplitude("height", height)
    units = range(1, model.n_units + 1) if units is None else units
    x = [u.x for u in model.vehicle.units]
    road = height * harmonic_road_phasors(x, units, wavenumber)
    return steady_state(model, [wavenumber * speed], road, use_circuit)


def tire_load_amplitude(model: VehicleModel, response: HarmonicResponse) -> np.ndarray:
    """Complex amplitude of each dynamic tire load k (H - z) + c jw (H - z) [N], (nw, N):
    the generated ``tire_load`` output on x = [q; jw q] and [H; jw H]."""
    C, D = model.output_matrices["tire_load"]
    jw = 1j * response.omega[:, None]
    x = np.hstack([response.q, jw * response.q])
    road = np.hstack([response.road, jw * response.road])
    return x @ C.T + road @ D.T
