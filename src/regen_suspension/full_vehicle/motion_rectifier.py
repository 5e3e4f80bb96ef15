"""The full vehicle with mechanical motion rectifiers: a switched system with located events.

Each rectifier unit is in one of two phases (the generated ``rectifier_dynamics``):

- engaged: the flywheel turns at w = n |MR s'| and the unit is the rotary harvester (inerter
  J n^2 and damper c_e n^2 at the strut);
- coasting: the clutches are open, the strut feels nothing and J w' = -c_e w.

The switching functions are the generated ``rectifier_terms``: an engaged clutch opens when
its torque J d(n |MR s'|)/dt + c_e n |MR s'| would turn negative, a coasting one closes when
n |MR s'| rises to w. CasADi's integrators have no event location, so the run integrates in
chunks of samples with CVODES, checks the switching functions at every sample, and where one
changes sign finds the time by Brent's method on re-integrations from the last sample
(``brentq`` to :data:`EVENT_XTOL`); the run restarts there in the new phase. Nothing is
smoothed. The energy integrals are quadrature states of the same solver, so the ledger
(mechanical energy into each rectifier = coil loss + load energy + flywheel energy at the
end) closes to the solver tolerance.

Every unit starts at rest (w = 0) and engaged. Which clutch drives an engaged unit (the sign
of its strut rate) is fixed from the first sample at which the strut moves.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from ..errors import IllConditionedError, InputError
from ..model import VehicleModel
from ..model.batch import evaluate_generated
from .static import StaticState

# Rectifier powers (W) integrated as quadratures next to the vehicle's POWERS.
RECTIFIER_POWERS = ("rectifier_power", "rectifier_coil_loss", "rectifier_load_power")
# Event times are located to this absolute tolerance [s] (far below any step CVODES takes).
EVENT_XTOL = 1e-12
# Samples integrated per CVODES call between event checks.
CHUNK = 64
# Units whose margins are within this much [rad/s] of the located one switch with it.
SIMULTANEOUS = 1e-7
TINY = np.finfo(float).tiny


@dataclass(frozen=True)
class RectifierHistory:
    """What the switching run adds: ``engaged`` (nt, N) the phase at each sample (after an
    event that falls on it); ``engaged_time_s`` (N,) [s]; ``duration_s`` [s]; ``events``
    (time [s], 1-based unit, "engage" | "disengage") in order; ``terms`` the generated
    rectifier_terms at the samples ((nt, N) each); ``accelerations`` q'' (nt, 3+N) at the
    samples in their phase; ``units`` the 1-based rectifier units."""

    engaged: np.ndarray
    engaged_time_s: np.ndarray
    duration_s: float
    events: list[tuple[float, int, str]]
    terms: dict[str, np.ndarray]
    accelerations: np.ndarray
    units: tuple[int, ...]

    @property
    def flywheel_speed(self) -> np.ndarray:
        """Generator speed w (nt, N) [rad/s]."""
        return self.terms["flywheel_speed"]

    @property
    def input_speed(self) -> np.ndarray:
        """n |MR s'| (nt, N) [rad/s]: the speed the strut offers the clutches."""
        return self.terms["speed_gap"] + np.where(self.engaged == 1, 0.0, self.flywheel_speed)

    @property
    def load_power_w(self) -> np.ndarray:
        """Power into each rectifier's load R I^2 (nt, N) [W]."""
        return self.terms["rectifier_load_power"]

    @property
    def flywheel_energy_end_j(self) -> np.ndarray:
        """J w^2 / 2 at the end of the run (N,) [J] (0 for units without a rectifier)."""
        return self.terms["flywheel_energy"][-1]

    @property
    def engaged_fraction(self) -> np.ndarray:
        """Share of the run each unit's clutches were engaged (N,) (1 without a rectifier)."""
        fraction = self.engaged_time_s / self.duration_s
        others = np.setdiff1d(np.arange(fraction.size), np.array(self.units) - 1)
        fraction[others] = 1.0
        return fraction


class _Phases:
    """CVODES integrators of the vehicle in each combination of clutch phases, built on demand.

    Time is scaled to tau in [0, 1] with the start t0 and length T as parameters, so one
    integrator serves every interval; the vehicle's numbers and the phases are folded into
    its SX right-hand side (constant mass matrix per phase).
    """

    def __init__(self, model, road, powers, options, static_q):
        self.model, self.road, self.powers, self.options = model, road, powers, options
        self.qs = static_q
        self.n, self.nq = model.n_units, model.n_dofs
        self.p, self.e = model.nonlinear_parameters
        self.mmr = model.rectifier_parameters

    @cache  # noqa: B019 - one object per run, dropped with it
    def vehicle(self, engaged: tuple[int, ...]) -> ca.Function:
        """SX function (X, h, h', direction) -> (X', powers, switching terms) in ``engaged``."""
        n, nq = self.n, self.nq
        X, h, hd = ca.SX.sym("X", 2 * nq + n), ca.SX.sym("h", n), ca.SX.sym("h_dot", n)
        d = ca.SX.sym("direction", n)
        x, w = X[: 2 * nq], X[2 * nq :]
        on = np.array(engaged, dtype=float)
        common = {"h": h, "h_dot": hd, "p": self.p, "e": self.e, "q_static": self.qs}
        Xdot = self.model.function("rectifier_dynamics")(
            x=x, w=w, mmr=self.mmr, engaged=on, **common
        )["x_dot"]
        parts = self.model.function("nonlinear_energy")(x=x, **common)
        terms = self.model.function("rectifier_terms")(
            x=x, a=Xdot[nq : 2 * nq], w=w, p=self.p, mmr=self.mmr, engaged=on, direction=d
        )
        quad = ca.vertcat(*[parts[k] for k in self.powers], *[terms[k] for k in RECTIFIER_POWERS])
        switching = ca.vertcat(terms["clutch_torque"], terms["speed_gap"], terms["flywheel_speed"])
        return ca.Function("vehicle", [X, h, hd, d], [Xdot, quad, switching])

    @cache  # noqa: B019
    def integrator(self, engaged: tuple[int, ...], samples: int) -> ca.Function:
        """Integrator over [t0, t0 + T] with output at ``samples`` equal subintervals."""
        n = self.n
        X = ca.MX.sym("X", 2 * self.nq + n)
        par = ca.MX.sym("par", 2 + n)  # t0, T, direction
        tau = ca.MX.sym("tau")
        t0, T, d = par[0], par[1], par[2:]
        Xdot, quad, _ = self.vehicle(engaged)(X, *self.road(t0 + T * tau), d)
        dae = {"x": X, "p": par, "t": tau, "ode": T * Xdot, "quad": T * quad}
        grid = list(np.arange(1, samples + 1) / samples)
        return ca.integrator("rectified", "cvodes", dae, 0.0, grid, self.options)

    def integrate(self, engaged, X0, t0, T, direction, samples=1):
        """(X (nx, samples), quadratures (nquad, samples) from t0) over [t0, t0 + T]."""
        try:
            out = self.integrator(engaged, samples)(x0=X0, p=np.r_[t0, T, direction])
        except RuntimeError as err:
            raise InputError(f"the nonlinear integration failed: {err}") from None
        return np.asarray(out["xf"].full()), np.asarray(out["qf"].full())

    def switching(self, engaged, X, h, hd, direction) -> np.ndarray:
        """(clutch torque, speed gap, flywheel speed) stacked, per column of X."""
        f = self.vehicle(engaged)
        out = f.map(X.shape[1])(X, h, hd, np.tile(direction[:, None], X.shape[1]))[2]
        return np.asarray(out.full())


def _phase_margin(switching: np.ndarray, engaged: np.ndarray, units: np.ndarray, c_e) -> np.ndarray:
    """Per rectifier unit, how far from switching in rad/s: the clutch torque over c_e while
    engaged, minus the speed gap while coasting (negative: the phase has ended). Rows: units,
    columns: samples."""
    n = engaged.size
    torque, gap = switching[:n], switching[n : 2 * n]
    margin = np.where(engaged[:, None] == 1, torque / c_e[:, None], -gap)
    return margin[units]


def integrate_rectified(
    model: VehicleModel,
    t: np.ndarray,
    h: np.ndarray,
    h_dot: np.ndarray,
    road,
    road_at,
    x0: np.ndarray,
    powers: tuple[str, ...],
    options: dict,
    static: StaticState,
) -> tuple[np.ndarray, np.ndarray, RectifierHistory]:
    """Integrate the switched vehicle; return (X at the samples (nt, nx), final quadratures,
    the rectifier history). ``options``: the run's CVODES options. ``road(time)`` gives the
    road (h, h') as CasADi expressions, ``road_at(time)`` the same road as numbers."""
    n, nq = model.n_units, model.n_dofs
    phases = _Phases(model, road, powers, options, static.q)
    units = np.array(model.vehicle.rectifier_units) - 1
    engaged = np.zeros(n, dtype=int)
    engaged[units] = 1
    direction = np.ones(n)
    # A unit at rest has no driving clutch yet; it gets one when its strut first moves.
    undecided = np.zeros(n, dtype=bool)
    undecided[units] = True
    rate_rows = _strut_rate_rows(model)
    c_e = np.array(
        [u.harvester.shaft_damping if u.motion_rectifier else 1.0 for u in model.vehicle.units]
    )

    nt = t.size
    X_out = np.zeros((nt, 2 * nq + n))
    X_out[0, : 2 * nq] = x0
    modes = np.zeros((nt, n), dtype=int)
    modes[0] = engaged
    directions = np.ones((nt, n))
    quad_total = None
    engaged_time = np.zeros(n)
    events: list[tuple[float, int, str]] = []

    k, t_now, X_now = 0, float(t[0]), X_out[0].copy()
    while k < nt - 1:
        # From an event between samples, first reach the next sample; then whole chunks.
        on_grid = abs(t_now - t[k]) <= EVENT_XTOL
        samples = min(CHUNK, nt - 1 - k) if on_grid else 1
        T = float(t[k + samples] - t_now)
        mode = tuple(int(v) for v in engaged)
        Xs, Qs = phases.integrate(mode, X_now, t_now, T, direction, samples)
        idx = np.arange(k + 1, k + samples + 1)
        # Fix the driving clutch of units that started moving.
        rates = rate_rows @ Xs[nq : 2 * nq]
        newly = undecided & np.any(rates != 0.0, axis=1)
        for i in np.flatnonzero(newly):
            first = np.flatnonzero(rates[i] != 0.0)[0]
            direction[i] = np.sign(rates[i, first])
            undecided[i] = False
        sw = phases.switching(mode, Xs, h[idx].T, h_dot[idx].T, direction)
        margin = _phase_margin(sw, engaged, units, c_e)
        margin[undecided[units]] = np.inf
        ended = np.flatnonzero(np.any(margin < 0.0, axis=0))
        if ended.size == 0:
            X_out[idx], modes[idx], directions[idx] = Xs.T, engaged, direction
            quad_total = _accumulate(quad_total, Qs[:, -1])
            engaged_time += engaged * T
            k, t_now, X_now = k + samples, float(t[k + samples]), Xs[:, -1].copy()
            continue
        j = int(ended[0])  # first sample past which a phase has ended
        if j > 0:  # keep the samples before it
            keep = idx[:j]
            X_out[keep], modes[keep], directions[keep] = Xs[:, :j].T, engaged, direction
            quad_total = _accumulate(quad_total, Qs[:, j - 1])
            engaged_time += engaged * float(t[keep[-1]] - t_now)
            k, t_now, X_now = int(keep[-1]), float(t[keep[-1]]), Xs[:, j - 1].copy()
        t_end = float(t[k + 1])

        def lowest_margin(time: float, mode=mode, X_start=X_now, t_start=t_now) -> float:
            if time <= t_start:
                Xe = X_start[:, None]
            else:
                Xe, _ = phases.integrate(mode, X_start, t_start, time - t_start, direction)
            he, hde = road_at(time)
            sw_e = phases.switching(mode, Xe, he[:, None], hde[:, None], direction)
            m = _phase_margin(sw_e, engaged, units, c_e)[~undecided[units]]
            # The phase holds at the start (an event just located there, or a checked sample).
            return float(m.min()) if time > t_start else max(float(m.min()), TINY)

        t_event = _locate(lowest_margin, t_now, t_end)
        Xe, Qe = phases.integrate(mode, X_now, t_now, t_event - t_now, direction)
        Xe = Xe[:, 0]
        he, hde = road_at(t_event)
        sw_e = phases.switching(mode, Xe[:, None], he[:, None], hde[:, None], direction)
        margins = _phase_margin(sw_e, engaged, units, c_e)[:, 0]
        margins[undecided[units]] = np.inf
        quad_total = _accumulate(quad_total, Qe[:, 0])
        engaged_time += engaged * (t_event - t_now)
        # Every unit at its switching point switches together (twins on one axle do).
        closing = []
        for unit in units[margins <= margins.min() + SIMULTANEOUS]:
            if engaged[unit]:
                Xe[2 * nq + unit] = sw_e[2 * n + unit, 0]  # the flywheel keeps the input's speed
                engaged[unit] = 0
                events.append((t_event, int(unit) + 1, "disengage"))
            else:
                engaged[unit] = 1
                closing.append(unit)
                events.append((t_event, int(unit) + 1, "engage"))
        # The clutch that closes is the one whose torque is positive: sign(J MR s'' + c_e MR s')
        # in the engaged phase (not sign(s'), which the location error may flip near s' = 0).
        if closing:
            trial = direction.copy()
            trial[closing] = 1.0
            new_mode = tuple(int(v) for v in engaged)
            torque = phases.switching(new_mode, Xe[:, None], he[:, None], hde[:, None], trial)[
                :n, 0
            ]
            for unit in closing:
                rate = float(rate_rows[unit] @ Xe[nq : 2 * nq])
                direction[unit] = np.sign(torque[unit]) or np.sign(rate) or 1.0
        _check_not_zeno(events, len(units))
        t_now, X_now = t_event, Xe
        if t_end - t_now <= EVENT_XTOL:  # the event fell on the sample itself
            k, t_now = k + 1, t_end
            X_out[k], modes[k], directions[k] = X_now, engaged, direction
    accelerations = _accelerations(model, X_out, h, h_dot, modes, static)
    terms = evaluate_generated(
        n,
        "rectifier_terms",
        x=X_out[:, : 2 * nq],
        a=accelerations,
        w=X_out[:, 2 * nq :],
        p=phases.p,
        mmr=phases.mmr,
        engaged=modes.astype(float),
        direction=directions,
    )
    history = RectifierHistory(
        engaged=modes,
        engaged_time_s=engaged_time,
        duration_s=float(t[-1] - t[0]),
        events=events,
        terms=terms,
        accelerations=accelerations,
        units=tuple(int(u) + 1 for u in units),
    )
    return X_out, quad_total, history


def _accelerations(model, X, h, h_dot, modes, static) -> np.ndarray:
    """q'' at the samples in each sample's phase (nt, 3+N)."""
    p, e = model.nonlinear_parameters
    nq = model.n_dofs
    rates = evaluate_generated(
        model.n_units,
        "rectifier_dynamics",
        x=X[:, : 2 * nq],
        w=X[:, 2 * nq :],
        h=h,
        h_dot=h_dot,
        p=p,
        e=e,
        q_static=static.q,
        mmr=model.rectifier_parameters,
        engaged=modes.astype(float),
    )["x_dot"]
    return rates[:, nq : 2 * nq]


def _check_not_zeno(events: list[tuple[float, int, str]], n_rectifiers: int) -> None:
    """Refuse a run whose clutches switch back and forth without time passing."""
    window = events[-4 * n_rectifiers - 1 :]
    if len(window) > 4 * n_rectifiers and window[-1][0] - window[0][0] <= EVENT_XTOL:
        raise IllConditionedError(
            f"the motion rectifiers switch {len(window)} times at t = {window[-1][0]:.9g} s "
            "without time passing (clutch chatter); the run has no consistent clutch state"
        )


def _accumulate(total, increment):
    return increment.copy() if total is None else total + increment


def _locate(margin, t_start: float, t_end: float) -> float:
    """Earliest time in (t_start, t_end] at which ``margin`` reaches 0 (it is < 0 at t_end).

    At t_start the phase holds by construction (a located event, or a checked sample), so the
    bracket is taken as positive there even when the margin starts at 0.
    """
    return float(brentq(margin, t_start, t_end, xtol=EVENT_XTOL, rtol=4 * np.finfo(float).eps))


def _strut_rate_rows(model: VehicleModel) -> np.ndarray:
    """(N, 3+N) map q' -> strut rate MR s' of each unit."""
    ext = model.body_point_matrix.copy()
    ext[:, 3:] -= np.eye(model.n_units)
    mr = np.array([u.motion_ratio for u in model.vehicle.units])
    return mr[:, None] * ext
