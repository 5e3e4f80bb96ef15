"""Harvester design: load resistance, collection share, and when the coil inductance matters.

Electrical harvester of one unit (paper Eqs. 13-18): force constant B l [N/A], coil resistance
r [ohm], load resistance R [ohm], inductance L [H]. Neglecting L it is the damper
C = (B l)^2 / (R + r) [N s/m] and collects the share R / (R + r) of what it dissipates.

Load design. Two different questions have two different answers:

- A *required damping* C fixes the vehicle's motion, hence the harvester dissipation; the
  collected part R / (R + r) then grows with R, so the best load is the largest one the
  transducer allows, R = (B l)^2 / C - r (:func:`load_for_damping`).
- A *given transducer* (B l, r) leaves R free, and R changes C and hence the motion. Impedance
  matching R = r maximises the load power for a fixed relative velocity (a velocity source),
  but the vehicle is not one. :func:`optimal_load` maximises the collected power over R with
  the full vehicle model on a :class:`HarmonicRoad` or a :class:`WhiteRoad`; docs/harvester.md
  compares the result with impedance matching.

RL reduction. With L the coil current lags the EMF: in the frequency domain the harvester force
is C (Z' - z') / (1 + j w tau), tau = L / (R + r), i.e. the damper C in series with a spring
(B l)^2 / L. :func:`lag_band` gives the bands of w tau where that first-order lag changes the
force or the absorbed power by less than a tolerance; :func:`reduction_error` measures the
difference between the RL-circuit and the damper model on a whole vehicle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
import scipy.linalg as sla
from scipy.optimize import minimize_scalar

from .. import errors
from ..errors import InputError
from ..linear import harmonic
from ..model import VehicleModel
from ..vehicle import Harvester, Vehicle
from ..vehicle.harvester import load_share

# --- single harvester ----------------------------------------------------------------------------


def load_for_damping(damping: float, flux_length: float, coil_resistance: float) -> float:
    """Load R = (B l)^2 / C - r [ohm] that gives damping C [N s/m] with B l [N/A], r [ohm]."""
    c = errors.positive("damping", damping)
    bl = errors.positive("flux_length", flux_length)
    r = errors.non_negative("coil_resistance", coil_resistance)
    load = bl**2 / c - r
    if not load > 0.0:
        raise InputError(
            f"B l = {bl} N/A with r = {r} ohm gives at most (B l)^2 / r = {bl**2 / r if r else 0}"
            f" N s/m; damping {c} N s/m needs a stronger transducer (B l > sqrt(C r))"
        )
    return load


def collection_share(load_resistance: float, coil_resistance: float) -> float:
    """R / (R + r): share of the harvester dissipation collected in the load (Eq. 18)."""
    load = errors.positive("load_resistance", load_resistance)
    return load_share(load, errors.non_negative("coil_resistance", coil_resistance))


def time_constant(harvester: Harvester) -> float:
    """Electrical time constant tau = L / (R + r) [s] (0 when the inductance is neglected)."""
    if harvester.inductance is None:
        return 0.0
    return harvester.inductance / (harvester.load_resistance + harvester.coil_resistance)


def lag_errors(omega_tau) -> dict[str, np.ndarray]:
    """Relative errors of the damper reduction for the lag 1 / (1 + j w tau), per w tau [1].

    ``force``: |1 - 1/(1 + j w tau)| = w tau / sqrt(1 + (w tau)^2) (complex force error);
    ``force_magnitude``: 1 - 1/sqrt(1 + (w tau)^2); ``power``: mean absorbed power at a given
    relative velocity, 1 - Re 1/(1 + j w tau) = (w tau)^2 / (1 + (w tau)^2).
    """
    x = np.asarray(omega_tau, dtype=float)
    return {
        "force": x / np.sqrt(1.0 + x**2),
        "force_magnitude": 1.0 - 1.0 / np.sqrt(1.0 + x**2),
        "power": x**2 / (1.0 + x**2),
    }


def lag_band(tolerance: float = 0.01) -> dict[str, float]:
    """Largest w tau [1] for which each :func:`lag_errors` measure stays <= ``tolerance``."""
    tol = float(tolerance)
    if not 0.0 < tol < 1.0:
        raise InputError(f"tolerance must be in (0, 1), got {tolerance}")
    return {
        "force": tol / math.sqrt(1.0 - tol**2),
        "force_magnitude": math.sqrt(1.0 / (1.0 - tol) ** 2 - 1.0),
        "power": math.sqrt(tol / (1.0 - tol)),
    }


# --- vehicles with electrical harvesters ---------------------------------------------------------


def _per_unit(name: str, value, n: int) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,))
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite")
    return arr


def with_harvesters(
    vehicle: Vehicle,
    flux_length,
    coil_resistance,
    load_resistance,
    inductance=None,
) -> Vehicle:
    """The vehicle with every unit's harvester in the electrical form.

    Each argument is one value for all units or one per unit: B l [N/A], r [ohm], R [ohm],
    L [H] (None: neglected). Each unit's damping becomes (B l)^2 / (R + r).
    """
    n = vehicle.n_units
    bl = _per_unit("flux_length", flux_length, n)
    r = _per_unit("coil_resistance", coil_resistance, n)
    load = _per_unit("load_resistance", load_resistance, n)
    ind = [None] * n if inductance is None else _per_unit("inductance", inductance, n)
    if np.any(bl <= 0) or np.any(r < 0) or np.any(load <= 0):
        raise InputError("need B l > 0, r >= 0 and R > 0 on every unit")
    if inductance is not None and np.any(np.asarray(ind) <= 0):
        raise InputError("inductances must be > 0 (or None to neglect them)")
    units = []
    for u, b, ri, ra, li in zip(vehicle.units, bl, r, load, ind, strict=True):
        h = Harvester(float(b), float(ri), float(ra), None if li is None else float(li))
        units.append(replace(u, harvester=h, harvester_damping=h.damping))
    return replace(vehicle, units=tuple(units))


@dataclass(frozen=True)
class ReductionError:
    """Damper reduction vs RL-circuit model over frequency.

    omega (nw,) [rad/s]; ``response`` (nw,) ||y_rl - y_damper|| / ||y_damper|| with y the body
    points Z_l and unsprung displacements z_l [m]; ``harvested_power`` (nw,) |P_rl / P_damper - 1|
    of the total collected power.
    """

    omega: np.ndarray
    response: np.ndarray
    harvested_power: np.ndarray

    def band(self, tolerance: float = 0.01, measure: str = "response") -> float:
        """Lowest omega [rad/s] at which ``measure`` exceeds ``tolerance`` (inf: never)."""
        error = getattr(self, measure)
        above = np.flatnonzero(error > tolerance)
        return float(self.omega[above[0]]) if above.size else math.inf


def reduction_error(model: VehicleModel, omega, road) -> ReductionError:
    """Compare :func:`harmonic.circuit` with :func:`harmonic.direct` for road amplitudes."""
    rl = harmonic.circuit(model, omega, road)
    damper = harmonic.direct(model, omega, road)
    n = model.n_units
    select = np.vstack([model.body_point_matrix, np.eye(n, model.n_dofs, k=3)])

    def lengths(r):
        return r.q @ select.T

    diff = np.linalg.norm(lengths(rl) - lengths(damper), axis=1)
    power = rl.ledger.total_harvested_w / damper.ledger.total_harvested_w - 1.0
    return ReductionError(
        damper.omega, diff / np.linalg.norm(lengths(damper), axis=1), np.abs(power)
    )


# --- roads for the load study ------------------------------------------------------------------


class Road(Protocol):
    def harvested_power(self, vehicle: Vehicle) -> float:
        """Total mean power collected in the loads [W]."""
        ...


@dataclass(frozen=True)
class HarmonicRoad:
    """h = height sin(beta x) at ``speed`` V [m/s] (omega = beta V) on the 1-based ``units``
    (None: all), delayed by distance behind the front-most unit; wavenumber beta [rad/m],
    height [m]."""

    speed: float
    wavenumber: float = 1.0
    units: Sequence[int] | None = None
    height: float = 1.0

    def response(self, vehicle: Vehicle) -> harmonic.HarmonicResponse:
        model = VehicleModel(vehicle)
        return harmonic.sinusoid(model, self.speed, self.wavenumber, self.units, self.height)

    def harvested_power(self, vehicle: Vehicle) -> float:
        return float(self.response(vehicle).ledger.total_harvested_w[0])


@dataclass(frozen=True)
class WhiteRoad:
    """Minimal local random road: white road velocities h_l' with two-sided intensity
    ``intensity`` q [m^2/s] (E[h'(t) h'(t+s)] = q delta(s); ISO 8608 class at speed V:
    ``roads.road_velocity_intensity(cls, V).two_sided_hz``), independent between units.

    Independence ignores the left-right coherence and the wheelbase delay of a real road (the
    full ISO 8608 treatment belongs to the random-road analysis); for choosing a load it keeps
    the one feature that matters, a flat road-velocity spectrum. ``covariance`` (N, N)
    [m^2/s] replaces q I when given.
    """

    intensity: float = 1.0
    covariance: np.ndarray | None = None

    def harvested_power(self, vehicle: Vehicle) -> float:
        return float(white_road_powers(VehicleModel(vehicle), self._covariance(vehicle)).sum())

    def _covariance(self, vehicle: Vehicle) -> np.ndarray:
        if self.covariance is None:
            return errors.positive("intensity", self.intensity) * np.eye(vehicle.n_units)
        return np.asarray(self.covariance, dtype=float)


def white_road_powers(model: VehicleModel, covariance: np.ndarray) -> np.ndarray:
    """Mean power [W] collected in each unit's load for white road velocities (Lyapunov).

    covariance (N, N) [m^2/s]: intensity matrix of the road velocities w = h'. The road height
    is the integral of w and not stationary, so the state is taken relative to the static
    response to h: x~ = x - E h with A E + B_h = 0 obeys x~' = A x~ + (B_hdot - E) w, and the
    velocities and currents that set the powers are the same in x and x~ (a static response
    has none: the first block row of A E + B_h = 0 reads q' = 0, and the circuit's I = 0).
    Uses the RL-circuit model when the vehicle has inductances.
    """
    n = model.n_units
    W = np.asarray(covariance, dtype=float)
    if W.shape != (n, n) or not np.allclose(W, W.T) or np.linalg.eigvalsh(W).min() < 0:
        raise InputError(f"covariance must be a symmetric positive semi-definite {n}x{n} matrix")
    circuit = model.has_circuit
    A, B = model.circuit_state_space if circuit else model.state_space
    G = B[:, n:] + np.linalg.solve(A, B[:, :n])  # B_hdot - E
    P = sla.solve_continuous_lyapunov(A, -G @ W @ G.T)
    nq = model.n_dofs
    if circuit:
        loads = model.circuit_parameters[1][model.layout.circuit_columns("R")]
        variance = np.diag(P[2 * nq :, 2 * nq :])
        return loads * variance
    D = np.hstack([np.zeros((n, nq)), model.deflection_matrix])
    return model.load_share * model.wheel_damping * np.diag(D @ P @ D.T)


# --- load choice -------------------------------------------------------------------------------


@dataclass(frozen=True)
class LoadChoice:
    """One load resistance R (the same on every unit) and what it gives on a road.

    Attributes
    ----------
    load_resistance : float
        R [ohm].
    damping : numpy.ndarray, shape (N,)
        The damping it gives per unit [N s/m].
    collection_share : numpy.ndarray, shape (N,)
        R / (R + r) per unit [1].
    harvested_power_w : float
        Total mean power collected in the loads [W].
    at_bound : bool
        True when an optimum sits at an end of the searched interval.
    """

    load_resistance: float
    damping: np.ndarray
    collection_share: np.ndarray
    harvested_power_w: float
    at_bound: bool = False


def evaluate_load(
    vehicle: Vehicle, road: Road, flux_length, coil_resistance, load_resistance, inductance=None
) -> LoadChoice:
    """Collected power with load R [ohm] on every unit, transducers B l [N/A], r [ohm]."""
    v = with_harvesters(vehicle, flux_length, coil_resistance, load_resistance, inductance)
    return LoadChoice(
        load_resistance=float(load_resistance),
        damping=np.array([u.harvester_damping for u in v.units]),
        collection_share=np.array([u.load_share for u in v.units]),
        harvested_power_w=road.harvested_power(v),
    )


def matched_load(vehicle: Vehicle, road: Road, flux_length, coil_resistance, inductance=None):
    """Impedance matching R = r, with what it gives on ``road``.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose harvesters get the load.
    road : Road
        The road (``HarmonicRoad`` or ``WhiteRoad``).
    flux_length : float or array_like
        Force constant B l per unit [N/A].
    coil_resistance : float or array_like
        Coil resistance r [ohm], one value > 0 shared by all units.
    inductance : float or array_like, optional
        Coil inductance L per unit [H].

    Returns
    -------
    LoadChoice
        R = r and its damping, collection share and power.

    Raises
    ------
    InputError
        The units do not share one coil resistance r > 0.
    """
    r = np.unique(np.broadcast_to(np.asarray(coil_resistance, dtype=float), (vehicle.n_units,)))
    if r.size != 1 or not r[0] > 0:
        raise InputError("impedance matching needs one coil resistance r > 0 for all units")
    return evaluate_load(vehicle, road, flux_length, coil_resistance, r[0], inductance)


def optimal_load(
    vehicle: Vehicle,
    road: Road,
    flux_length,
    coil_resistance,
    bounds: tuple[float, float] = (0.01, 1000.0),
    inductance=None,
    grid: int = 41,
) -> LoadChoice:
    """The common load resistance R in ``bounds`` that maximises the total collected power.

    A log-spaced scan of ``grid`` loads finds the best bracket (the power need not be unimodal
    on a multi-mode vehicle), then a bounded 1-D search refines it in log R.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose harvesters get the load.
    road : Road
        The road (``HarmonicRoad`` or ``WhiteRoad``).
    flux_length : float or array_like
        Force constant B l per unit [N/A].
    coil_resistance : float or array_like
        Coil resistance r per unit [ohm].
    bounds : tuple of float
        Search range of R [ohm].
    inductance : float or array_like, optional
        Coil inductance L per unit [H].
    grid : int
        Number of loads in the scan.

    Returns
    -------
    LoadChoice
        The load [ohm], the damping [N s/m] and collection share it gives, the power [W] and
        whether it sits on a bound.

    Raises
    ------
    InputError
        Bad bounds or harvester values.
    """
    lo, hi = (errors.positive("bounds", b) for b in bounds)
    if not lo < hi:
        raise InputError(f"bounds must be increasing, got {bounds}")

    def power(log_r: float) -> float:
        choice = evaluate_load(
            vehicle, road, flux_length, coil_resistance, math.exp(log_r), inductance
        )
        return choice.harvested_power_w

    logs = np.linspace(math.log(lo), math.log(hi), grid)
    values = np.array([power(x) for x in logs])
    best = int(np.argmax(values))
    if best in (0, grid - 1):
        r_best = math.exp(logs[best])
        choice = evaluate_load(vehicle, road, flux_length, coil_resistance, r_best, inductance)
        return replace(choice, at_bound=True)
    found = minimize_scalar(
        lambda x: -power(x),
        bounds=(logs[best - 1], logs[best + 1]),
        method="bounded",
        options={"xatol": 1e-6},
    )
    return evaluate_load(vehicle, road, flux_length, coil_resistance, math.exp(found.x), inductance)
