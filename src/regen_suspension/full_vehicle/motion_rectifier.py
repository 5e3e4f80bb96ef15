"""The full vehicle with mechanical motion rectifiers: a switched system with located events.

Each rectifier unit is in one of two phases (the generated ``rectifier_dynamics``):

- engaged: the flywheel turns at w = n |MR s'| and the unit is the rotary harvester (inerter
  J n^2 and damper c_e n^2 at the strut);
- coasting: the clutches are open, the strut feels nothing and J w' = -c_e w.

The switching functions are the generated ``rectifier_terms``: an engaged clutch opens when
its torque J d(n |MR s'|)/dt + c_e n |MR s'| would turn negative, a coasting one closes when
n |MR s'| rises to w. Each unit's phase is a state of the integrator (constant between
events) and its margin, the torque over c_e while engaged or w - n |MR s'| while coasting
[rad/s], is a zero-crossing indicator of CasADi's explicit Runge-Kutta integrator (rk45,
error-controlled): the integrator locates a margin's sign change on its dense output and
restarts from the transition, which switches every unit at its switching point at that
instant (twins on an axle switch together). Nothing is smoothed, and the whole run is one
compiled call instead of a restart in Python per event. The energy integrals are
quadratures of the same solver, so the ledger (mechanical energy into each rectifier = coil
loss + load energy + flywheel energy at the end) closes to its tolerance.

A unit at rest (input speed below :data:`AT_REST`) stays engaged: there the two phases are
the same state and the torque's sign is rounding noise.

Which clutch drives an engaged unit is the sign of its strut rate: a strut whose rate falls
towards zero makes the clutch torque negative before it gets there (it decelerates faster
than the coasting flywheel can), so an engaged unit never sees its rate change sign, and one
that starts from rest sees its torque grow from zero. Every unit starts at rest (w = 0) and
engaged.
"""

from __future__ import annotations

import os
import sys
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ..errors import IllConditionedError
from ..model import VehicleModel
from ..model.batch import VectorisedFunction, evaluate_generated
from .road_samples import integrate_samples, sample_pieces
from .static import StaticState

# Rectifier powers (W) integrated as quadratures next to the vehicle's POWERS.
RECTIFIER_POWERS = ("rectifier_power", "rectifier_coil_loss", "rectifier_load_power")
# Units whose margins are within this much [rad/s] of zero at an event switch with it.
SIMULTANEOUS = 1e-7
# Input speed n |MR s'| [rad/s] below which an engaged clutch stays closed: at rest (w = 0,
# s' = 0) the two phases are the same state, and the clutch torque is rounding noise whose
# sign would open the clutch; a coasting flywheel at w = 0 then never sees its speed gap
# cross zero again (it starts there) and the unit would stay open for good. 1e-5 rad/s is
# J w^2 / 2 ~ 1e-15 J for the example's flywheel, and far above SIMULTANEOUS.
AT_REST = 1e-5
# Clutch switches per rectifier unit and second of run beyond which the run is refused as
# chatter (a real run on a rough road switches tens of times a second).
MAX_SWITCH_RATE = 2000.0


@dataclass(frozen=True)
class RectifierHistory:
    """What the switching run adds: ``engaged`` (nt, N) the phase at each sample (after an
    event that falls on it); ``engaged_time_s`` (N,) [s]; ``duration_s`` [s];
    ``switches`` (N,) clutch switches per unit (engage or disengage); ``terms`` the generated
    rectifier_terms at the samples ((nt, N) each); ``accelerations`` q'' (nt, 3+N) at the
    samples in their phase; ``units`` the 1-based rectifier units."""

    engaged: np.ndarray
    engaged_time_s: np.ndarray
    duration_s: float
    switches: np.ndarray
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


class _SwitchedVehicle:
    """The vehicle with its clutch phases as states: X = (x, w, engaged, switches).

    ``engaged`` (0 or 1 per unit) and ``switches`` (a count per unit) have zero rates; only
    the transition at an event changes them. The vehicle's numbers are folded into one SX
    function, so the right-hand side, the margins and the transition run compiled.
    """

    def __init__(self, model: VehicleModel, powers: tuple[str, ...], static: StaticState):
        self.model, self.powers = model, powers
        self.n, self.nq = model.n_units, model.n_dofs
        self.units = np.array(model.vehicle.rectifier_units) - 1
        self.rate_rows = _strut_rate_rows(model)
        self.p, self.e = model.nonlinear_parameters
        self.mmr = model.rectifier_parameters
        self.qs = static.q
        self.c_e = np.array(
            [u.harvester.shaft_damping if u.motion_rectifier else 1.0 for u in model.vehicle.units]
        )

    @property
    def longest_step(self) -> float:
        """The longest step [s] that cannot step over a coasting phase: a strut whose rate
        reverses opens its clutch about J / c_e before the reversal and closes it about as
        long after, and the integrator sees a margin's sign only at its steps, so at most
        half the shortest flywheel time constant J / c_e."""
        inertia = np.array([u.harvester.rotor_inertia for u in self.model.vehicle.units])
        return float(0.5 * np.min(inertia[self.units] / self.c_e[self.units]))

    @property
    def size(self) -> int:
        return 2 * self.nq + 3 * self.n

    def split(self, X):
        """(x, w, engaged, switches) of a state vector."""
        return tuple(X[part] for part in _slices(self.n, self.nq))

    @cached_property
    def functions(self) -> tuple[ca.Function, ca.Function]:
        """SX (X, h, h') -> (X', quadratures) and SX (X, h, h') -> (margins [rad/s], engaged
        flywheel speeds): two functions, so that the solver's zero-crossing checks and their
        time derivatives evaluate only what the margins need."""
        n, nq = self.n, self.nq
        X, h, hd = ca.SX.sym("X", self.size), ca.SX.sym("h", n), ca.SX.sym("h_dot", n)
        x, w, on, _ = self.split(X)
        common = {"h": h, "h_dot": hd, "p": self.p, "e": self.e, "q_static": self.qs}
        xdot = self.model.function("rectifier_dynamics")(
            x=x, w=w, mmr=self.mmr, engaged=on, **common
        )["x_dot"]
        parts = self.model.function("nonlinear_energy")(x=x, **common)
        direction = ca.sign(ca.mtimes(ca.DM(self.rate_rows), x[nq:]))
        terms = self.model.function("rectifier_terms")(
            x=x, a=xdot[nq : 2 * nq], w=w, p=self.p, mmr=self.mmr, engaged=on, direction=direction
        )
        quad = ca.vertcat(
            *[parts[k] for k in self.powers], *[terms[k] for k in RECTIFIER_POWERS], on
        )
        # n |MR s'|: the input's speed, what an engaged flywheel turns at.
        speed = terms["speed_gap"] + w
        engaged = ca.fmax(terms["clutch_torque"] / self.c_e, AT_REST - speed)
        margin = on * engaged - (1 - on) * terms["speed_gap"]
        margin = ca.vertcat(*[margin[i] for i in self.units])
        rates = ca.vertcat(xdot, ca.SX.zeros(2 * n))
        return (
            ca.Function(
                "switched", [X, h, hd], [rates, quad], ["X", "h", "h_dot"], ["rates", "quad"]
            ),
            ca.Function("clutch_margins", [X, h, hd], [margin, speed]),
        )

    @cached_property
    def replay(self) -> VectorisedFunction:
        """The right-hand side's rates replayed in NumPy over many states (the samples)."""
        return VectorisedFunction(self.functions[0], ["rates"])

    def integrator(self, road, t: np.ndarray, options: dict) -> ca.Function:
        """ERK integrator over the samples ``t`` with the clutch events; ``road(time)`` gives
        (h, h') as MX (one lookup, shared by the right-hand side and the transition)."""
        dynamics, clutches = self.functions
        X, time = ca.MX.sym("X", self.size), ca.MX.sym("t")
        h, hd = road(time)
        lookup = ca.Function("road", [time], [h, hd])
        rates, quad = dynamics(X, h, hd)
        margin, _ = clutches(X, h, hd)
        dae = {"x": X, "t": time, "ode": rates, "quad": quad, "zero": margin}
        opts = {**options, "transition": self._transition(lookup)}
        with _without_experimental_notice():
            return ca.integrator("rectified", "erk", dae, float(t[0]), t[1:], opts)

    def _transition(self, road: ca.Function) -> ca.Function:
        """CasADi event transition: every rectifier unit within SIMULTANEOUS of its
        switching point switches (engaged -> coasting with w = n |MR s'|, or coasting ->
        engaged) and counts it."""
        X, index, time = ca.MX.sym("x", self.size), ca.MX.sym("index"), ca.MX.sym("t")
        margin, speed = self.functions[1](X, *road(time))
        x, w, on, count = self.split(X)
        # 1 for each unit that switches: the event's own and any within SIMULTANEOUS of its
        # switching point. Phases are exactly 0 or 1 (their rates are zero), so the update
        # is arithmetic: a switching unit flips, and an opening clutch hands its flywheel the
        # input's speed.
        switch = ca.MX(self.n, 1)
        switch[self.units.tolist()] = ca.logic_or(
            index == ca.DM(range(self.units.size)), margin <= SIMULTANEOUS
        )
        post = ca.vertcat(
            x, w + switch * on * (speed - w), on + switch * (1 - 2 * on), count + switch
        )
        none = ca.MX(0, 1)
        return ca.Function(
            "clutches",
            [index, time, X, none, none, none],
            [post, none],
            ca.event_in(),
            ca.event_out(),
        )


def integrate_rectified(
    model: VehicleModel,
    t: np.ndarray,
    h: np.ndarray,
    h_dot: np.ndarray,
    road_function,
    x0: np.ndarray,
    powers: tuple[str, ...],
    rtol: float,
    max_step_size: float,
    static: StaticState,
    chunks: int = 1,
    progress=None,
) -> tuple[np.ndarray, np.ndarray, RectifierHistory]:
    """Integrate the switched vehicle; return (X at the samples (nt, nx), final quadratures,
    the rectifier history).

    ``road_function(t, h, h_dot)`` builds time -> (h, h') as CasADi expressions of a stretch
    of samples; the run is integrated in ``chunks`` consecutive pieces (the phases carry
    over in the state), calling ``progress`` with the simulated time of each.
    """
    vehicle = model.kept(
        ("switched vehicle", powers, static.q.tobytes()),
        lambda: _SwitchedVehicle(model, powers, static),
    )
    n, nq = vehicle.n, vehicle.nq
    X0 = np.zeros(vehicle.size)
    X0[: 2 * nq] = x0
    X0[2 * nq + n + vehicle.units] = 1.0
    duration = float(t[-1] - t[0])
    limit = int(MAX_SWITCH_RATE * max(duration, 1e-3) * vehicle.units.size) + 100
    options = {
        "reltol": rtol,
        "abstol": rtol * 1e-3,
        "max_step_size": min(float(max_step_size), vehicle.longest_step),
        "max_num_steps": 10**6,
        "max_events": limit,
    }
    states, quadratures = [X0[None, :]], None
    for first, last in sample_pieces(t.size, chunks):
        span = slice(first, last + 1)
        road = road_function(t[span], h[span], h_dot[span])
        piece, integrals = integrate_samples(
            vehicle.integrator(road, t[span], options), states[-1][-1]
        )
        states.append(piece)
        quadratures = integrals[-1] if quadratures is None else quadratures + integrals[-1]
        switches = vehicle.split(states[-1][-1])[3]
        if switches.sum() >= limit:
            raise IllConditionedError(
                f"the motion rectifiers switched {int(switches.sum())} times in "
                f"{float(t[last]):.6g} s (clutch chatter); the run has no consistent clutch state"
            )
        if progress is not None:
            progress(float(t[last] - t[first]))
    X_out = np.vstack(states)
    x, w, on, switches = (X_out[:, sl] for sl in _slices(n, nq))
    modes = np.rint(on).astype(int)
    # q'' at the samples in each sample's phase, from the run's own right-hand side (this
    # vehicle's numbers folded in: a third of the generic function's work).
    rates = vehicle.replay(X=X_out, h=h, h_dot=h_dot)
    accelerations = rates["rates"][:, nq : 2 * nq, 0]
    terms = evaluate_generated(
        n,
        "rectifier_terms",
        x=x,
        a=accelerations,
        w=w,
        p=vehicle.p,
        mmr=vehicle.mmr,
        engaged=modes.astype(float),
        direction=np.sign(x[:, nq:] @ vehicle.rate_rows.T),
    )
    quantities = len(powers) + len(RECTIFIER_POWERS)
    history = RectifierHistory(
        engaged=modes,
        engaged_time_s=quadratures[quantities * n :],
        duration_s=duration,
        switches=np.rint(switches[-1]).astype(int),
        terms=terms,
        accelerations=accelerations,
        units=tuple(int(u) + 1 for u in vehicle.units),
    )
    return X_out[:, : 2 * nq + n], quadratures[: quantities * n], history


@contextmanager
def _without_experimental_notice():
    """Drop CasADi's "Event support is experimental" line, which its C++ core writes to the
    process's stderr at every construction (the events are checked against an independent
    solve_ivp implementation in the tests); anything else written there passes through."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as capture:
        os.dup2(capture.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            capture.seek(0)
            for line in capture.read().decode(errors="replace").splitlines(keepends=True):
                if "Event support is experimental" not in line:
                    sys.stderr.write(line)


def _slices(n: int, nq: int) -> tuple[slice, ...]:
    """Column slices of x, w, engaged and switches in the switched state."""
    nx = 2 * nq
    return slice(0, nx), slice(nx, nx + n), slice(nx + n, nx + 2 * n), slice(nx + 2 * n, None)


def _strut_rate_rows(model: VehicleModel) -> np.ndarray:
    """(N, 3+N) map q' -> strut rate MR s' of each unit."""
    ext = model.body_point_matrix.copy()
    ext[:, 3:] -= np.eye(model.n_units)
    mr = np.array([u.motion_ratio for u in model.vehicle.units])
    return mr[:, None] * ext
