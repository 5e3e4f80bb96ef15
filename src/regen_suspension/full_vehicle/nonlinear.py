"""Time histories of the full (nonlinear) vehicle: weight, tire lift-off, stops, rectifier.

The equations are the generated ``nonlinear_dynamics`` (derived in SymPy with the rest of the
model): the state x = [q; q'] is measured from the static equilibrium q_static
(:mod:`regen_suspension.full_vehicle.static`), the tire pushes with max(0, F_static + k (h - z) +
c (h' - z')) and never pulls, stops engage beyond their clearances, and electrical harvesters
conduct through a diode bridge into a battery only while their EMF exceeds 2 V_d + V_b (coil
inductance neglected). With small inputs every switch stays on one side and the model is the
linear one.

Integration: CasADi's CVODES (variable-order Adams with error control) over the whole run, the
road the piecewise cubic Hermite interpolant of the sampled h and h'
(:mod:`regen_suspension.full_vehicle.road_samples`), output at the samples. The contact and
stop laws are continuous with a jump in their derivative; there is no event location, so
accuracy at the kinks comes from the step control (error test failures shrink the step
there), which a convergence test checks.
The energies dissipated and delivered are integrated as quadrature states by the same solver,
so the ledger is accurate to the solver tolerance rather than to a quadrature rule. A vehicle
with motion rectifiers is a switched system and runs on CasADi's event-locating Runge-Kutta
integrator instead (:mod:`regen_suspension.full_vehicle.motion_rectifier`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model import VehicleModel
from ..model.batch import VectorisedFunction, evaluate_generated
from .motion_rectifier import RECTIFIER_POWERS, RectifierHistory, integrate_rectified
from .road_samples import integrate_samples, road_function, sample_pieces
from .static import StaticState, checked_static_state

# Per-unit powers (W) integrated as quadratures, from the generated nonlinear_energy.
POWERS = (
    "road_power",
    "tire_loss",
    "harvester_power",
    "damper_loss",
    "battery_power",
    "load_power",
    "diode_loss",
    "coil_loss",
)
STORES = ("kinetic", "gravity", "spring", "stop", "tire")
# What the harvesters collect: a damper-form unit's parallel damper (the paper's r -> 0), and
# an electrical one's battery and load; the diodes and the coil lose the rest.
HARVESTED = ("damper_loss", "battery_power", "load_power")
LOSSES = ("diode_loss", "coil_loss")
DEFAULT_RTOL = 1e-9
# A ledger residual beyond this fraction of the energy turnover is an error, not a result.
LEDGER_TOL = 1e-6


@dataclass(frozen=True)
class NonlinearLedger:
    """Energy balance of a run of the full vehicle [J].

    ``harvested_energy_j`` = damper-form collection + battery + load.

    Attributes
    ----------
    road_energy_j : numpy.ndarray, shape (N,)
        Work of the road on each tire.
    tire_loss_j : numpy.ndarray, shape (N,)
        Energy dissipated in the tires.
    harvester_energy_j : numpy.ndarray, shape (N,)
        Energy absorbed by each harvester, split into the next five.
    damper_loss_j : numpy.ndarray, shape (N,)
        Parallel mechanical damper (for a damper-form harvester, what it collects).
    battery_energy_j, load_energy_j : numpy.ndarray, shape (N,)
        Energy into the battery and the load resistance.
    diode_loss_j, coil_loss_j : numpy.ndarray, shape (N,)
        Rectifier and coil losses.
    store_change_j : dict of str to float
        Stored-energy changes (kinetic, gravity, spring, stop, tire).
    residual_j : float
        E_road - dE - D.
    split_residual_j : float
        Harvester energy minus the sum of its split.
    rectifier_energy_j : numpy.ndarray, shape (N,) or None
        Motion rectifiers (zero for other units): mechanical energy into the rectifier (part
        of ``harvester_energy_j``); its generator's load energy and coil loss are in
        ``load_energy_j`` and ``coil_loss_j``.
    flywheel_energy_end_j : numpy.ndarray, shape (N,) or None
        J w^2 / 2 of each rectifier's flywheel at the end (from rest).
    """

    road_energy_j: np.ndarray
    tire_loss_j: np.ndarray
    harvester_energy_j: np.ndarray
    damper_loss_j: np.ndarray
    battery_energy_j: np.ndarray
    load_energy_j: np.ndarray
    diode_loss_j: np.ndarray
    coil_loss_j: np.ndarray
    store_change_j: dict[str, float]
    residual_j: float
    split_residual_j: float
    rectifier_energy_j: np.ndarray | None = None
    flywheel_energy_end_j: np.ndarray | None = None

    @property
    def harvested_energy_j(self) -> np.ndarray:
        return self.damper_loss_j + self.battery_energy_j + self.load_energy_j

    @property
    def total_road_j(self) -> float:
        return float(self.road_energy_j.sum())

    @property
    def total_harvested_j(self) -> float:
        return float(self.harvested_energy_j.sum())

    @property
    def scale_j(self) -> float:
        """Energy turnover the residual is judged against."""
        moved = np.abs(self.road_energy_j).sum() + self.tire_loss_j.sum()
        moved += np.abs(self.harvester_energy_j).sum()
        moved += sum(abs(v) for v in self.store_change_j.values())
        return float(moved) or 1.0

    @property
    def relative_residual(self) -> float:
        return abs(self.residual_j) / self.scale_j


@dataclass(frozen=True)
class NonlinearResponse:
    """A time history of the full vehicle.

    Attributes
    ----------
    t : numpy.ndarray, shape (nt,)
        Sample times [s], strictly increasing (uniform or not: a drive's follow its speed).
    q, v, a : numpy.ndarray, shape (nt, 3+N)
        Displacements [m, rad], velocities and accelerations from the static equilibrium.
    h, h_dot : numpy.ndarray, shape (nt, N)
        Road heights [m] and rates [m/s].
    terms : dict of str to numpy.ndarray
        The generated ``nonlinear_energy`` outputs per sample.
    energy : dict of str to numpy.ndarray
        The integral over the run of each power per unit, shape (N,) [J].
    static : StaticState
        The equilibrium it started from.
    rtol : float
        The solver's relative tolerance.
    model : VehicleModel
        The vehicle model.
    method : str
        The integrator (CasADi's "cvodes").
    rectifier : RectifierHistory or None
        Clutch phases, flywheel and input speeds [rad/s] of the motion-rectifier units (None
        for a vehicle without one).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    h: np.ndarray
    h_dot: np.ndarray
    terms: dict[str, np.ndarray]
    energy: dict[str, np.ndarray]
    static: StaticState
    rtol: float
    model: VehicleModel = field(repr=False, compare=False)
    method: str = "cvodes"
    rectifier: RectifierHistory | None = None

    @property
    def state(self) -> np.ndarray:
        return np.hstack([self.q, self.v])

    @cached_property
    def tire_load(self) -> np.ndarray:
        """Total tire load per unit (nt, N) [N]: >= 0, 0 while the wheel is in the air."""
        return self.terms["tire_force"]

    @cached_property
    def ledger(self) -> NonlinearLedger:
        final = self.energy
        store = {k: float(self.terms[k][-1] - self.terms[k][0]) for k in STORES}
        zero = np.zeros(self.model.n_units)
        into_rectifier = final.get("rectifier_power", zero)
        flywheel = zero if self.rectifier is None else self.rectifier.flywheel_energy_end_j
        load = final["load_power"] + final.get("rectifier_load_power", zero)
        coil = final["coil_loss"] + final.get("rectifier_coil_loss", zero)
        absorbed = final["harvester_power"] + into_rectifier
        split = final["damper_loss"] + final["battery_power"] + load
        split = split + final["diode_loss"] + coil + flywheel
        residual = final["road_power"].sum() - sum(store.values())
        residual -= final["tire_loss"].sum() + absorbed.sum()
        return NonlinearLedger(
            road_energy_j=final["road_power"],
            tire_loss_j=final["tire_loss"],
            harvester_energy_j=absorbed,
            damper_loss_j=final["damper_loss"],
            battery_energy_j=final["battery_power"],
            load_energy_j=load,
            diode_loss_j=final["diode_loss"],
            coil_loss_j=coil,
            store_change_j=store,
            residual_j=float(residual),
            split_residual_j=float((absorbed - split).sum()),
            rectifier_energy_j=into_rectifier,
            flywheel_energy_end_j=flywheel,
        )

    @property
    def harvested_power_w(self) -> np.ndarray:
        power = sum(self.terms[k] for k in HARVESTED)
        if self.rectifier is not None:
            power = power + self.rectifier.load_power_w
        return power


def _folded(model: VehicleModel, qs: np.ndarray) -> tuple[ca.Function, VectorisedFunction]:
    """The vehicle as one SX function (x, h, h') -> (x', powers) with this vehicle's numbers
    folded in (the mass-matrix solve becomes constants), and its NumPy replay for the samples:
    CVODES's right-hand sides then run in SX, four times faster than through the MX graph
    (only the road lookup is MX), and the accelerations at the samples come from it at a third
    of the generic function's work. Kept with the model (``VehicleModel.kept``)."""
    n, nq = model.n_units, model.n_dofs
    p, e = model.nonlinear_parameters
    xs, hs, hds = ca.SX.sym("x", 2 * nq), ca.SX.sym("h", n), ca.SX.sym("h_dot", n)
    parts = model.function("nonlinear_energy")(x=xs, h=hs, h_dot=hds, p=p, e=e, q_static=qs)
    x_dot = model.function("nonlinear_dynamics")(xs, hs, hds, p, e, qs)
    powers = ca.vertcat(*[parts[k] for k in POWERS])
    vehicle = ca.Function(
        "vehicle", [xs, hs, hds], [x_dot, powers], ["x", "h", "h_dot"], ["x_dot", "powers"]
    )
    return vehicle, VectorisedFunction(vehicle, ["x_dot"])


def _integrate(vehicle: ca.Function, road, t: np.ndarray, x0: np.ndarray, options: dict):
    """One CVODES run of the folded ``vehicle`` over the samples: the states after the first
    sample (nt - 1, 2 (3+N)) and the final quadratures."""
    nx = vehicle.size1_in(0)
    x = ca.MX.sym("x", nx)
    time = ca.MX.sym("t")
    xdot, quad = vehicle(x, *road(time))
    dae = {"x": x, "t": time, "ode": xdot, "quad": quad}
    integrator = ca.integrator("nonlinear", "cvodes", dae, float(t[0]), t[1:], options)
    states, quadratures = integrate_samples(integrator, x0)
    return states, quadratures[-1]


def max_step(t: np.ndarray, h: np.ndarray, h_dot: np.ndarray) -> float:
    """The longest CVODES step [s] that cannot step over a road feature: half the shortest
    stretch on which some unit's road rate h' [m/s] (samples ``h_dot`` (nt, N) at times ``t``)
    keeps its sign, or its change keeps its sign, never less than one sample step.

    From rest on a flat road the step grows unchecked and would step over a bump that starts
    later (a rear-only or delayed road); a smooth road (a sine, one bump) allows steps of a
    fraction of its half wave, a sampled rough road one sample step. A kink (the rate's change
    flips for one sample where a sine or a bump starts) is a point, not a stretch to step
    over: the step control resolves it.
    """
    t = np.asarray(t, dtype=float)
    dt = float(np.min(np.diff(t)))
    shortest = float(t[-1] - t[0])
    rate = np.asarray(h_dot, dtype=float).reshape(len(t), -1)
    scale = np.abs(rate).max(initial=0.0) or 1.0
    change = np.diff(rate, axis=0)
    for signs, times, least in (
        # Rounding noise of a flat stretch is no feature.
        (np.sign(np.where(np.abs(rate) > 1e-12 * scale, rate, 0.0)), t, 0.0),
        (np.sign(np.where(np.abs(change) > 1e-12 * scale, change, 0.0)), t[1:], 1.5 * dt),
    ):
        for column in signs.T:
            # A zero sample where the sign flips is the crossing, not a stretch of its own.
            lone = np.flatnonzero((column[1:-1] == 0) & (column[:-2] != 0) & (column[2:] != 0)) + 1
            column = column.copy()
            column[lone] = column[lone + 1]
            starts = np.flatnonzero(np.diff(column)) + 1
            edges = times[np.r_[0, starts, len(times) - 1]]
            pieces = np.diff(edges)[1:-1]  # the first and last pieces may be cut by the run
            pieces = pieces[pieces > least]
            if pieces.size:
                shortest = min(shortest, float(pieces.min()))
    return max(0.5 * shortest, dt)


def cvodes_options(rtol: float, max_step_size: float) -> dict:
    """CVODES settings of every full-vehicle run at relative tolerance ``rtol``, no step
    longer than ``max_step_size`` [s] (:func:`max_step` of the road).

    The vehicle is not stiff (its fastest modes, wheel hop and stop contact, are tens of
    Hz): Adams with fixed-point iteration needs no Jacobian. The quadratures (the ledger)
    are under error control too; CVODES leaves them out by default. Absolute tolerances:
    displacements 1e-3 m, velocities 1e-2 m/s and energies 1 J times rtol.
    """
    return {
        "reltol": rtol,
        "abstol": rtol * 1e-3,
        "max_num_steps": 10**6,
        "quad_err_con": True,
        "linear_multistep_method": "adams",
        "nonlinear_solver_iteration": "functional",
        "max_step_size": float(max_step_size),
    }


def simulate_nonlinear(
    model: VehicleModel,
    t: np.ndarray,
    h: np.ndarray,
    h_dot: np.ndarray,
    *,
    q0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    rtol: float = DEFAULT_RTOL,
    static: StaticState | None = None,
    ledger_tol: float = LEDGER_TOL,
    chunks: int = 1,
    progress: Callable[[float], None] | None = None,
) -> NonlinearResponse:
    """Integrate the full vehicle (tire lift-off, stops, rectifier) on sampled road input.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    t : numpy.ndarray, shape (nt,)
        Sample times [s], strictly increasing (uniform or not: a drive's follow its speed).
    h, h_dot : numpy.ndarray, shape (nt, N)
        Road heights [m] and rates [m/s] under each unit.
    q0, v0 : numpy.ndarray, shape (3+N,), optional
        Initial state relative to the static equilibrium [m, rad; m/s, rad/s]; default at rest
        there.
    rtol : float
        The solver's relative tolerance; absolute tolerances scale with it (displacements
        1e-3 m, velocities 1e-2 m/s and energies 1 J times rtol).
    static : StaticState, optional
        The static equilibrium, when already known.
    ledger_tol : float
        Largest accepted ledger residual, as a fraction of the energy moved.
    chunks : int
        The run is integrated in this many consecutive pieces of output samples (the solver
        restarts at each, each holding its own stretch of road, the clutch phases carried
        over), so that ``progress`` can be called.
    progress : callable, optional
        Called after each piece with the simulated time it covered [s].

    Returns
    -------
    NonlinearResponse
        States, contact forces and the energy ledger over ``t``.

    Raises
    ------
    InputError
        Inconsistent shapes or tolerances.
    IllConditionedError
        The ledger residual exceeds ``ledger_tol``.
    """
    t = np.asarray(t, dtype=float)
    h, h_dot = (np.asarray(a, dtype=float) for a in (h, h_dot))
    n, nq = model.n_units, model.n_dofs
    if h.shape != h_dot.shape or h.shape != (t.size, n):
        raise InputError(f"h and h_dot must both have shape ({t.size}, {n})")
    if static is None:
        static = checked_static_state(model)
    p, e = model.nonlinear_parameters
    qs = static.q
    road_function(t, h, h_dot)  # checks the sample times
    x0 = np.r_[np.zeros(nq) if q0 is None else q0, np.zeros(nq) if v0 is None else v0]
    step_cap = max_step(t, h, h_dot)
    rectifier = None
    if model.has_rectifier:
        X, qf, rectifier = integrate_rectified(
            model,
            t,
            h,
            h_dot,
            road_function,
            x0,
            POWERS,
            rtol,
            step_cap,
            static,
            chunks=chunks,
            progress=progress,
        )
        xs = X[:, : 2 * nq]
        quantities = POWERS + RECTIFIER_POWERS
        accelerations = rectifier.accelerations
    else:
        options = cvodes_options(rtol, step_cap)
        vehicle, replay = model.kept(("folded vehicle", qs.tobytes()), lambda: _folded(model, qs))
        states, qf = [x0[None, :]], np.zeros(len(POWERS) * n)
        for first, last in sample_pieces(t.size, chunks):
            span = slice(first, last + 1)
            piece = road_function(t[span], h[span], h_dot[span])
            x_piece, q_piece = _integrate(vehicle, piece, t[span], states[-1][-1], options)
            states.append(x_piece)
            qf = qf + q_piece
            if progress is not None:
                progress(float(t[last] - t[first]))
        xs = np.vstack(states)
        quantities = POWERS
        rates = replay(x=xs, h=h, h_dot=h_dot)["x_dot"]
        accelerations = rates[:, nq:, 0]
    energies = {k: qf[i * n : (i + 1) * n] for i, k in enumerate(quantities)}
    at_samples = {"x": xs, "h": h, "h_dot": h_dot, "p": p, "e": e, "q_static": qs}
    samples = evaluate_generated(n, "nonlinear_energy", **at_samples)
    response = NonlinearResponse(
        t=t,
        q=xs[:, :nq],
        v=xs[:, nq:],
        a=accelerations,
        h=h,
        h_dot=h_dot,
        terms=samples,
        energy=energies,
        static=static,
        rtol=rtol,
        model=model,
        rectifier=rectifier,
    )
    ledger = response.ledger
    if not ledger.relative_residual <= ledger_tol:
        raise InputError(
            f"the nonlinear run's energy ledger does not close (residual "
            f"{ledger.residual_j:.3g} J, {ledger.relative_residual:.2g} of the energy moved, "
            f"limit {ledger_tol:g}); the integration is not trustworthy at rtol = {rtol:g}"
        )
    if abs(ledger.split_residual_j) > ledger_tol * ledger.scale_j:
        raise InputError(
            f"the harvesters' energy split does not close (absorbed minus damper, battery, "
            f"load, diodes, coil and flywheel: {ledger.split_residual_j:.3g} J, limit "
            f"{ledger_tol:g} of the energy moved); the integration is not trustworthy at "
            f"rtol = {rtol:g}"
        )
    return response
