"""Regenerative semi-active suspension: a modulated harvester load, in the time domain.

Each harvester's load is electronically switched or modulated, so the unit behaves as a damper
whose coefficient c_l(t) the controller chooses in [0, C_max,l]: the strut force on the body is
f_l = -c_l v_l (v_l = Z_l' - z_l', the travel rate; f positive pushing body and wheel apart),
which can only oppose the motion (strut power f_l v_l = -c_l v_l^2 <= 0). Open circuit gives
c = 0, the smallest load resistance R_min the largest damping C_max = (B l)^2 / (R_min + r).

The vehicle is the active variant of :func:`~regen_suspension.model.state_space.vehicle_state_space`
(harvesters removed, springs and tires kept, a force input per unit), in absolute coordinates
x = [q; q']. The controller samples the state every ``dt`` and holds its command over the step,
as a digital controller does:

- semi-active and passive: the damping c_k is held on [t_k, t_k+1), so the force follows the
  travel rate inside the step, f = -c_k v(t), and never injects energy at any instant;
- active LQR (the comparison): the actuator force f_k is held.

Over a step the system x' = (A - B_f diag(c_k) S_v) x + B_road u(t) + B_f f_k is linear with
the road u = [h; h'] linear between samples (first-order hold), so every step is integrated
exactly by the Van Loan matrix exponential
(:func:`regen_suspension.numerics.integrators.discretize`);
with c held at the nominal C this is the passive vehicle, sample for sample.

Laws (the desired force projected onto what the harvester can produce, c = clip(-f_d / v,
c_min, C_max), c = c_min at v = 0):

- ``skyhook``: f_d,l = -c_sky,l Z_l', Z_l' the absolute velocity of the body point above unit l,
  c_sky = C_max, with the floor c_min = ``SKYHOOK_FLOOR`` x nominal C (without it the wheels
  hop: the strut is open whenever body and strut velocities disagree);
- ``clipped-lqr``: f_d = -K x~, the LQR force of :mod:`regen_suspension.ride_control.active` (x~
= x - E h,
  the deviation from the rest position on the current road heights), c_min = 0.

Harvested power: with the coil current I = f / (B l) the load collects R I^2 and the coil loses
r I^2 of the dissipation c v^2 = (R + r) I^2, so the load collects c v^2 (1 - c r / (B l)^2). A
unit given in damper form has no electrical data: all of c v^2 is collected (r -> 0, as in the
rest of the project) and C_max = factor x nominal C (``max_damping_factor``). For the active
LQR the harvested power is what a lossless four-quadrant drive would recover, mean (-f v)^+,
beside the power it must supply, mean (f v)^+. The switching electronics (sensors, controller,
gate drivers) need a per-unit overhead [W]; the suspension is self-powered when the harvested
power covers it (and, for the active case, the supplied power).

With a motion ratio MR_l the harvester sits on the strut: v_l above is the strut velocity
MR_l (Z_l' - z_l'), c and C_max are strut values (MR^2 c at the wheel), skyhook uses the body
velocity seen at the strut MR_l Z_l', and the LQR's wheel force is divided by MR_l. Harvesters
with a rectifier (diode drop, battery) are rejected: the modulated load here is resistive.

Vehicles with harvester inductances are simulated with the damper reduction (see
``docs/harvester.md`` for when it holds). Every run checks its energy ledger (road input =
stored + tire + harvester dissipation, with the strut work integrated per step) before any
number is reported.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from threadpoolctl import threadpool_limits

from .. import errors
from ..errors import IllConditionedError, InputError
from ..linear.energy import energy_terms
from ..model import VehicleModel
from ..model.state_space import quasi_static_gain, vehicle_state_space
from ..numerics.comfort import weighting_realisation
from ..numerics.integrators import discretize, exact_foh
from ..roads.options import DEFAULTS
from ..time_domain.runs import build_road, n_steps, time_grid
from ..time_domain.storage import StorageResult, store_steps
from ..vehicle import Vehicle
from ..vehicle.harvester import damping as harvester_damping
from .active import LqrWeights, design_lqr

__all__ = [
    "CASES",
    "LAWS",
    "HarvesterLimits",
    "LedgerError",
    "StrutRun",
    "case_metrics",
    "compare_semi_active",
    "constant_damping",
    "harvester_limits",
    "lqr_active",
    "project_force",
    "semi_active_law",
    "simulate_struts",
    "weighted_rms",
]

LAWS = ("skyhook", "clipped-lqr")
CASES = ("passive", *LAWS, "active-lqr")
DEFAULT_DURATION = 20.0  # s simulated
DEFAULT_WARMUP = 2.0  # s left out of the statistics (start from rest on the road)
DEFAULT_DT = 0.001  # s, step and control period (1 kHz, usual for semi-active dampers)
DEFAULT_MAX_DAMPING_FACTOR = 2.0  # C_max / nominal C for units in damper form
DEFAULT_OVERHEAD_W = 2.0  # W per unit for the switching electronics
# Skyhook keeps at least this share of the nominal damping: with c = 0 whenever the body and
# strut velocities disagree the wheel-hop mode is left undamped (tire load x 2.5-4.5 on class C).
SKYHOOK_FLOOR = 0.5
# The ledger residual is the trapezoidal quadrature error of the powers, O(dt^2): about 1e-4
# of the energy flow at dt = 1 ms on class C; past this it is a failure, not a number.
LEDGER_RTOL = 1e-3


class LedgerError(IllConditionedError):
    """A run's energy ledger does not close: the step is too coarse for its quadrature."""


# A law maps (state x (nx,), road heights h (N,)) to (damping c (N,) >= 0, held force f (N,)).
Law = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


# --------------------------------------------------------------------------------------------
# What the harvester can do
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HarvesterLimits:
    """Per-unit range of a modulated harvester.

    The load collects c v^2 (1 - c r / (B l)^2) at damping c and strut velocity v.

    Attributes
    ----------
    max_damping : numpy.ndarray, shape (N,)
        Largest damping C_max [N s/m].
    coil_ratio : numpy.ndarray, shape (N,)
        r / (B l)^2 [m/(N s)] (0 for the damper form).
    min_load_resistance : tuple of float or None
        Smallest load R_min [ohm] per unit (None for the damper form).
    """

    max_damping: np.ndarray
    coil_ratio: np.ndarray
    min_load_resistance: tuple[float | None, ...]

    def load_share(self, damping: np.ndarray) -> np.ndarray:
        """R / (R + r) at damping c [N s/m]: 1 - c r / (B l)^2."""
        return 1.0 - damping * self.coil_ratio


def harvester_limits(
    vehicle: Vehicle,
    max_damping_factor: float = DEFAULT_MAX_DAMPING_FACTOR,
    min_load_resistance: float | None = None,
) -> HarvesterLimits:
    """The range of each harvester under modulation: C_max per unit.

    C_max = factor x C (damper form) or (B l)^2 / (R_min + r) (electrical form). For electrical
    units R_min is ``min_load_resistance`` when given, else the load that gives factor x C,
    R_min = (R + r) / factor - r.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    max_damping_factor : float
        Largest damping relative to the nominal one [1].
    min_load_resistance : float, optional
        Smallest load resistance the electronics can switch [ohm].

    Returns
    -------
    HarvesterLimits
        C_max, coil ratio and R_min per unit.

    Raises
    ------
    InputError
        R_min would be negative (the coil resistance alone limits the damping to (B l)^2 / r).
    """
    factor = float(max_damping_factor)
    if not (math.isfinite(factor) and factor >= 1.0):
        raise InputError(f"max damping factor must be finite and >= 1, got {max_damping_factor}")
    electrical = [u.harvester is not None for u in vehicle.units]
    if min_load_resistance is not None:
        r_min = float(min_load_resistance)
        if not (math.isfinite(r_min) and r_min >= 0.0):
            raise InputError(f"min load resistance must be finite and >= 0 ohm, got {r_min}")
        if not any(electrical):
            raise InputError(
                "a min load resistance needs units with an electrical [unit.harvester] table; "
                f"{vehicle.name!r} has none (use the max damping factor instead)"
            )
    c_max, ratio, r_mins = [], [], []
    for i, u in enumerate(vehicle.units, 1):
        h = u.harvester
        if h is not None and h.has_rectifier:
            raise InputError(
                f"unit {i} ({u.name!r}): the modulated load is resistive; a rectifier "
                "(diode_drop, battery_voltage) is for the nonlinear model only"
            )
        if h is None:
            c_max.append(factor * u.harvester_damping)
            ratio.append(0.0)
            r_mins.append(None)
            continue
        r = h.coil_resistance
        lowest = (h.load_resistance + r) / factor - r
        rm = float(min_load_resistance) if min_load_resistance is not None else lowest
        if rm < 0.0:
            raise InputError(
                f"unit {i} ({u.name!r}): max damping factor {factor:g} needs a load resistance "
                f"of {rm:.4g} ohm < 0; the coil (r = {r:g} ohm) allows at most "
                f"{(h.load_resistance + r) / r:.4g}, or give a min load resistance"
            )
        if rm + r == 0.0:
            raise InputError(
                f"unit {i} ({u.name!r}): R_min + r = 0 gives unbounded damping; "
                "give a min load resistance > 0"
            )
        c_max.append(harvester_damping(h.force_constant, rm, r))
        ratio.append(r / (h.force_constant * h.force_constant))
        r_mins.append(rm)
    return HarvesterLimits(np.array(c_max), np.array(ratio), tuple(r_mins))


def project_force(
    desired: np.ndarray, v: np.ndarray, c_min: np.ndarray, c_max: np.ndarray
) -> np.ndarray:
    """Damping c in [c_min, c_max] [N s/m] whose force -c v is closest to the desired force [N].

    v [m/s] travel rate per unit. The force can only oppose v: c = clip(-f_d / v, c_min,
    c_max); at v = 0 no force is possible and c = c_min.
    """
    moving = v != 0.0
    ratio = -desired / np.where(moving, v, 1.0)
    return np.where(moving, np.clip(ratio, c_min, c_max), c_min).astype(float)


# --------------------------------------------------------------------------------------------
# Laws
# --------------------------------------------------------------------------------------------


def _motion_ratios(model: VehicleModel) -> np.ndarray:
    return np.array([u.motion_ratio for u in model.vehicle.units])


def _strut_matrix(model: VehicleModel) -> np.ndarray:
    """(N, 3+N): q -> strut deflection MR_l (Z_l - z_l), where the harvester acts."""
    return _motion_ratios(model)[:, None] * model.deflection_matrix


def _travel_rate_rows(model: VehicleModel) -> np.ndarray:
    """S_v (N, nx): x -> strut velocity MR_l (Z_l' - z_l')."""
    return np.hstack([np.zeros((model.n_units, model.n_dofs)), _strut_matrix(model)])


def constant_damping(damping: np.ndarray) -> Law:
    """The modulation held at ``damping`` [N s/m] per unit: the passive harvester."""
    c = np.array(damping, dtype=float)
    zero = np.zeros_like(c)
    return lambda x, h: (c, zero)


def semi_active_law(
    model: VehicleModel,
    law: str,
    limits: HarvesterLimits,
    *,
    skyhook_damping: np.ndarray | None = None,
    skyhook_floor: np.ndarray | None = None,
    weights: LqrWeights | None = None,
) -> Law:
    """The damping modulation of ``law``, clipped to ``limits``.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    law : str
        "skyhook" or "clipped-lqr".
    limits : HarvesterLimits
        The harvesters' range (:func:`harvester_limits`).
    skyhook_damping : numpy.ndarray, optional
        Skyhook coefficient c_sky per unit [N s/m]; default C_max.
    skyhook_floor : numpy.ndarray, optional
        Least damping the skyhook law keeps to hold the wheel-hop mode down [N s/m]; default
        ``SKYHOOK_FLOOR`` x nominal C, at most C_max.
    weights : LqrWeights, optional
        Weights of the LQR whose force the clipped-optimal law follows.

    Returns
    -------
    callable
        ``law(x, h) -> (damping [N s/m], force [N])`` per unit.

    Raises
    ------
    InputError
        An unknown law.
    """
    S_v = _travel_rate_rows(model)
    c_max = limits.max_damping
    zero = np.zeros(model.n_units)
    if law == "skyhook":
        c_sky = c_max if skyhook_damping is None else np.asarray(skyhook_damping, dtype=float)
        if not np.all(np.isfinite(c_sky) & (c_sky >= 0.0)):
            raise InputError(f"skyhook damping must be finite and >= 0 N s/m, got {c_sky}")
        nominal = np.array([u.harvester_damping for u in model.vehicle.units])
        floor = SKYHOOK_FLOOR * nominal if skyhook_floor is None else skyhook_floor
        floor = np.minimum(np.asarray(floor, dtype=float), c_max)
        # the body-point velocity seen at the strut, MR_l Z_l'
        body_rate = np.zeros((model.n_units, 2 * model.n_dofs))
        body_rate[:, model.n_dofs :] = _motion_ratios(model)[:, None] * model.body_point_matrix

        def skyhook(x, h):
            return project_force(-c_sky * (body_rate @ x), S_v @ x, floor, c_max), zero

        return skyhook
    if law == "clipped-lqr":
        desired = _lqr_force(model, weights)

        def clipped(x, h):
            return project_force(desired(x, h), S_v @ x, zero, c_max), zero

        return clipped
    raise InputError(f"law must be one of {', '.join(LAWS)}, got {law!r}")


def _lqr_force(model: VehicleModel, weights: LqrWeights | None):
    """Strut force of f(x, h) = -K (x - E h), the LQR (wheel) force of
    :func:`regen_suspension.ride_control.active.design_lqr`, divided by the motion ratio."""
    gain = design_lqr(model, weights).gain / _motion_ratios(model)[:, None]
    E = np.zeros((2 * model.n_dofs, model.n_units))
    E[: model.n_dofs] = quasi_static_gain(model)
    return lambda x, h: -gain @ (x - E @ h)


def lqr_active(model: VehicleModel, weights: LqrWeights | None = None) -> Law:
    """The unclipped LQR actuator force, held per step (the active comparison)."""
    force = _lqr_force(model, weights)
    zero = np.zeros(model.n_units)
    return lambda x, h: (zero, force(x, h))


# --------------------------------------------------------------------------------------------
# Integration
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StrutRun:
    """A sampled run with modulated struts.

    t (nt,) [s]; x (nt, nx) = [q; q'] [m, rad, m/s, rad/s]; h, h_dot (nt, N) road [m, m/s];
    damping (nt-1, N) [N s/m] and force (nt-1, N) [N] held on [t_k, t_k+1); the strut force
    inside step k is force_k - damping_k v(t). ``model`` is the vehicle with harvesters.
    """

    model: VehicleModel
    t: np.ndarray
    x: np.ndarray
    h: np.ndarray
    h_dot: np.ndarray
    damping: np.ndarray
    force: np.ndarray
    limits: HarvesterLimits

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    @cached_property
    def travel_rate(self) -> np.ndarray:
        """v_l = Z_l' - z_l' [m/s], (nt, N)."""
        return self.x @ _travel_rate_rows(self.model).T

    @cached_property
    def strut_power(self) -> tuple[np.ndarray, np.ndarray]:
        """Power the struts put into the motion [W] at the start and end of each step, (nt-1, N)."""
        v = self.travel_rate
        f0 = self.force - self.damping * v[:-1]
        f1 = self.force - self.damping * v[1:]
        return f0 * v[:-1], f1 * v[1:]

    @cached_property
    def _mean_square_rate(self) -> np.ndarray:
        """int v^2 dt over each step by the trapezoid [m^2/s], (nt-1, N)."""
        v = self.travel_rate
        return 0.5 * (v[:-1] ** 2 + v[1:] ** 2) * self.dt

    @cached_property
    def strut_work(self) -> np.ndarray:
        """Work the struts do on the motion in each step [J], (nt-1, N).

        Held force: force_k x (travel change), exact; damping: -c_k int v^2 dt.
        """
        travel = self.x[:, : self.model.n_dofs] @ _strut_matrix(self.model).T
        return self.force * np.diff(travel, axis=0) - self.damping * self._mean_square_rate

    @cached_property
    def harvested_energy(self) -> np.ndarray:
        """Electrical energy collected per step [J], (nt-1, N): the load share of the damping's
        c int v^2 dt, plus what a lossless drive recovers from the held force, int (-f v)^+ dt."""
        v = self.travel_rate
        p0, p1 = self.force * v[:-1], self.force * v[1:]
        recovered = 0.5 * (np.maximum(-p0, 0.0) + np.maximum(-p1, 0.0)) * self.dt
        damped = self.limits.load_share(self.damping) * self.damping * self._mean_square_rate
        return damped + recovered

    @cached_property
    def supplied_energy(self) -> np.ndarray:
        """Energy the held force must be supplied per step [J], (nt-1, N): int (f v)^+ dt."""
        v = self.travel_rate
        p0, p1 = self.force * v[:-1], self.force * v[1:]
        return 0.5 * (np.maximum(p0, 0.0) + np.maximum(p1, 0.0)) * self.dt

    @cached_property
    def accelerations(self) -> np.ndarray:
        """q'' at the samples (nt, 3+N); where the command switches, the mean of both sides."""
        m = self.model
        A, B, B_f = _bare_dynamics(m)
        v = self.travel_rate
        u = np.hstack([self.h, self.h_dot])
        n = m.n_dofs
        after = self.x[:-1] @ A.T + u[:-1] @ B.T + (self.force - self.damping * v[:-1]) @ B_f.T
        before = self.x[1:] @ A.T + u[1:] @ B.T + (self.force - self.damping * v[1:]) @ B_f.T
        acc = np.empty((self.t.size, n))
        acc[0], acc[-1] = after[0, n:], before[-1, n:]
        acc[1:-1] = 0.5 * (after[1:, n:] + before[:-1, n:])
        return acc

    @cached_property
    def ledger(self) -> dict:
        """Energy balance [J] over the run: road input (paper split) + strut work = stored
        change + tire dissipation; ``relative_residual`` against the energy flow."""
        terms = energy_terms(_bare_model(self.model), self.x, self.h, self.h_dot)
        e_in = float(np.trapezoid(terms["input_power_paper"].sum(axis=1), self.t))
        tire = float(np.trapezoid(terms["tire_dissipation_paper"].sum(axis=1), self.t))
        stored = sum(float(terms[k][-1] - terms[k][0]) for k in ("kinetic", "potential_paper"))
        work = float(self.strut_work.sum())
        residual = e_in + work - stored - tire
        scale = abs(e_in) + abs(tire) + float(np.abs(self.strut_work).sum())
        return {
            "input_energy_j": e_in,
            "strut_work_j": work,
            "stored_change_j": stored,
            "tire_dissipation_j": tire,
            "residual_j": residual,
            "relative_residual": abs(residual) / (scale or 1.0),
        }


def _bare_model(model: VehicleModel) -> VehicleModel:
    return VehicleModel(model.vehicle.with_damping_scale(0.0))


def _bare_dynamics(model: VehicleModel):
    """(A, B_road, B_f) of the vehicle without harvesters, inputs [h; h'] and the strut
    forces f (absolute; a strut force f acts at the wheel as MR f)."""
    sys = vehicle_state_space(model, kind="active")
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    N = model.n_units
    return A, B[:, : 2 * N], B[:, 2 * N :] * _motion_ratios(model)[None, :]


def simulate_struts(
    model: VehicleModel,
    h: np.ndarray,
    h_dot: np.ndarray,
    dt: float,
    law: Law,
    limits: HarvesterLimits,
    x0: np.ndarray | None = None,
) -> StrutRun:
    """Run ``law`` on the sampled road h, h_dot (nt, N) [m, m/s] at step dt [s] from x0.

    Each step holds the law's damping and force (see the module docstring) and is integrated
    exactly for the road linear between samples. x0 (2 (3+N),) default rest.
    """
    h, h_dot = (np.asarray(a, dtype=float) for a in (h, h_dot))
    N, n = model.n_units, model.n_dofs
    if h.shape != h_dot.shape or h.ndim != 2 or h.shape[1] != N or h.shape[0] < 2:
        raise InputError(f"h and h_dot must both have shape (nt >= 2, {N})")
    A, B_road, B_f = _bare_dynamics(model)
    S_v = _travel_rate_rows(model)
    u = np.hstack([h, h_dot])
    nt = h.shape[0]
    u_pairs = np.hstack([u[:-1], u[1:]])  # (u_k, u_k+1) per step
    maps: dict[bytes, tuple] = {}

    def step_map(c: np.ndarray, actuated: bool):
        key = c.tobytes() + bytes([actuated])
        if key not in maps:
            if len(maps) > 4096:  # continuous laws rarely repeat a command
                maps.clear()
            A_c = A - B_f @ (c[:, None] * S_v)
            B = np.hstack([B_road, B_f]) if actuated else B_road
            Phi, G0, G1 = discretize(A_c, B, dt, "foh")
            # a held force is constant over the step: its columns act as G0 + G1 on f_k
            Gf = G0[:, 2 * N :] + G1[:, 2 * N :] if actuated else None
            maps[key] = (Phi, np.hstack([G0[:, : 2 * N], G1[:, : 2 * N]]), Gf)
        return maps[key]

    x = np.zeros((nt, 2 * n))
    if x0 is not None:
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (2 * n,) or not np.all(np.isfinite(x0)):
            raise InputError(f"x0 must be a finite vector of length {2 * n}, got {x0.shape}")
        x[0] = x0
    damping, force = np.zeros((nt - 1, N)), np.zeros((nt - 1, N))
    with threadpool_limits(limits=1, user_api="blas"):  # threads only slow small matrices
        _march(x, u_pairs, h, law, step_map, damping, force)
    t = dt * np.arange(nt)
    return StrutRun(model, t, x, h, h_dot, damping, force, limits)


def _march(x, u_pairs, h, law, step_map, damping, force) -> None:
    """Fill x[1:], damping and force step by step (x[0] given)."""
    for k in range(x.shape[0] - 1):
        c, f = law(x[k], h[k])
        actuated = bool(np.any(f))
        Phi, G, Gf = step_map(np.asarray(c, dtype=float), actuated)
        nxt = Phi @ x[k] + G @ u_pairs[k]
        x[k + 1] = nxt + Gf @ f if actuated else nxt
        damping[k], force[k] = c, f


# --------------------------------------------------------------------------------------------
# Metrics and the comparison
# --------------------------------------------------------------------------------------------


def weighted_rms(signal: np.ndarray, dt: float, start: int, weighting: str = "Wk") -> float:
    """RMS over samples start.. of ``signal`` through the ISO 2631-1 ``weighting`` [same unit].

    The filter (:func:`regen_suspension.numerics.comfort.iso2631_weighting`) runs from rest over the
    whole signal, discretised exactly for the signal linear between samples.
    """
    A, B, C, D = weighting_realisation(weighting)
    _, xw = exact_foh(A, B, signal, dt)
    y = xw @ C[0] + D[0, 0] * signal
    return float(np.sqrt(np.mean(y[start:] ** 2)))


def _rms(a: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(a**2, axis=0))


def case_metrics(run: StrutRun, warmup: float, overhead_w: float, electronics: bool) -> dict:
    """Comfort, travel, tire load, powers and the ledger of a run, statistics over t >= warmup.

    Means [W] and energies [J] over the window; ``electronics``: the case needs the per-unit
    overhead ``overhead_w`` [W].
    Raises :class:`LedgerError` when the energy ledger does not close to ``LEDGER_RTOL``.
    """
    led = run.ledger
    if not led["relative_residual"] <= LEDGER_RTOL:
        raise LedgerError(
            f"energy ledger does not close: residual {led['residual_j']:.3g} J "
            f"({led['relative_residual']:.2g} of the flow > {LEDGER_RTOL:g}); reduce the step dt"
        )
    m = run.model
    k0 = int(round(warmup / run.dt))
    window = float(run.t[-1] - run.t[k0])
    n = m.n_dofs
    q = run.x[:, :n]
    travel = q @ m.deflection_matrix.T
    # The elastic tire load k (h - z), the generated output.
    C, D = m.output_matrices["tire_spring_load"]
    tire_load = run.x @ C.T + np.hstack([run.h, run.h_dot]) @ D.T
    harvested = run.harvested_energy[k0:].sum(axis=0) / window
    supplied = float(run.supplied_energy[k0:].sum()) / window
    electronics_w = overhead_w * m.n_units if electronics else 0.0
    p0, p1 = run.strut_power
    net = float(harvested.sum()) - supplied - electronics_w
    return {
        "rms_weighted_acceleration_m_s2": weighted_rms(run.accelerations[:, 0], run.dt, k0),
        "rms_heave_acceleration_m_s2": float(_rms(run.accelerations[k0:, 0])),
        "rms_suspension_travel_m": _rms(travel[k0:]),
        "rms_tire_load_n": _rms(tire_load[k0:]),
        "harvested_power_w": harvested,
        "harvested_power_total_w": float(harvested.sum()),
        "harvested_energy_total_j": float(run.harvested_energy[k0:].sum()),
        "actuator_supplied_power_total_w": supplied,
        "electronics_power_w": electronics_w,
        "electronics_energy_j": electronics_w * window,
        "net_power_w": net,
        "self_powered": bool(net >= 0.0),
        "mean_damping_n_s_m": np.mean(run.damping[k0:], axis=0),
        "max_injected_power_w": float(max(p0.max(), p1.max())) + 0.0,  # no -0.0
        "energy_residual_j": led["residual_j"],
        "relative_energy_residual": led["relative_residual"],
    }


def case_storage(run: StrutRun, controlled: bool) -> StorageResult:
    """The vehicle's ``[electronics]`` store over a whole run of modulated struts.

    Each step offers the energy collected in the loads less what the held force must be
    supplied (the active case draws it from the store); the coil current of the damping part
    is i = c v / (B l), so the conduction loss of a step is r_s c^2 int v^2 dt / (B l)^2. The
    controller power is drawn only by the ``controlled`` cases (not the passive one).

    Parameters
    ----------
    run : StrutRun
        The run, of a vehicle with ``[electronics]`` (every unit in the electrical form).
    controlled : bool
        Whether the case's controller electronics run.

    Returns
    -------
    StorageResult
        The store's history and ledger.
    """
    vehicle = run.model.vehicle
    electronics = vehicle.electronics
    if not controlled:
        electronics = replace(electronics, controller_power=0.0)
    force_constant = np.array([u.harvester.force_constant for u in vehicle.units])
    coil_sq = run.damping**2 * run._mean_square_rate / force_constant**2  # int i^2 dt, A^2 s
    offered = run.harvested_energy.sum(axis=1) - run.supplied_energy.sum(axis=1)
    converter = electronics.converter_series_resistance * coil_sq.sum(axis=1)
    return store_steps(electronics, run.t, offered, converter, vehicle.n_units)


def compare_semi_active(
    vehicle: Vehicle,
    road_class: str,
    speed: float,
    *,
    laws: Sequence[str] = LAWS,
    duration: float = DEFAULT_DURATION,
    warmup: float = DEFAULT_WARMUP,
    dt: float = DEFAULT_DT,
    seed: int = 0,
    tracks: str = DEFAULTS.tracks,
    tire: str = "point",
    waviness: float = DEFAULTS.waviness,
    max_damping_factor: float = DEFAULT_MAX_DAMPING_FACTOR,
    min_load_resistance: float | None = None,
    overhead_w: float = DEFAULT_OVERHEAD_W,
    weights: LqrWeights | None = None,
    keep_runs: bool = False,
) -> dict:
    """Passive harvesting, the semi-active ``laws`` and the active LQR on one ISO 8608 road.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    road_class : str
        ISO 8608 class "A".."H".
    speed : float
        Speed [m/s].
    laws : sequence of str
        Semi-active laws of ``LAWS`` ("skyhook", "clipped-lqr").
    duration : float
        Simulated time from the rest position on the road [s].
    warmup : float
        Statistics are taken over t >= warmup [s].
    dt : float
        Time step and control period [s].
    seed : int
        Seed of the road profile.
    tracks : str
        Track model, as in :func:`~regen_suspension.time_domain.runs.build_road`.
    tire : str
        "point" or "envelope" (each unit's rigid-ring envelope at its ``tire_radius``), as in
        :func:`~regen_suspension.time_domain.runs.build_road`.
    waviness : float
        ISO 8608 waviness w of the road, 1 < w <= 4.
    max_damping_factor : float
        Largest damping a law may set, relative to the passive damping [1].
    min_load_resistance : float, optional
        Smallest load resistance the electronics can switch [ohm]; default: from the harvester.
    overhead_w : float
        Power drawn by the switching electronics per unit [W].
    weights : LqrWeights, optional
        Weights of the LQR laws.
    keep_runs : bool
        Also return the time histories (``"runs"``).

    Returns
    -------
    dict
        ``{"cases": [{"name", comfort, travel, tire load, powers, ledger}, ...],
        "settings": {...}}`` in SI units (plus ``"runs"`` with ``keep_runs``).

    Raises
    ------
    InputError
        Bad road, law or limits.
    LedgerError
        A run's energy ledger does not close (reduce ``dt``).
    """
    for name in laws:
        if name not in LAWS:
            raise InputError(f"law must be one of {', '.join(LAWS)}, got {name!r}")
    overhead_w = float(overhead_w)
    if not (math.isfinite(overhead_w) and overhead_w >= 0.0):
        raise InputError(f"electronics overhead must be finite and >= 0 W, got {overhead_w}")
    samples = n_steps(duration, dt) + 1
    n_dofs, n = 3 + vehicle.n_units, vehicle.n_units
    # Per case and sample: states, rates and a few per-unit signals (forces, powers, travel).
    width = (len(laws) + 2) * (4 * 2 * n_dofs + 20 * n)
    errors.check_memory(
        8.0 * samples * width,
        f"a semi-active comparison of {samples:.3g} samples ({duration:g} s at dt = {dt:g} s)",
        "use a larger time step or a shorter duration",
    )
    t = time_grid(duration, dt)
    if not (math.isfinite(warmup) and 0.0 <= warmup < duration - dt):
        raise InputError(f"warmup must be >= 0 s and shorter than the duration, got {warmup}")
    model = VehicleModel(vehicle)
    limits = harvester_limits(vehicle, max_damping_factor, min_load_resistance)
    road = build_road(
        vehicle,
        "iso8608",
        speed,
        duration,
        road_class=road_class,
        seed=seed,
        tracks=tracks,
        tire=tire,
        waviness=waviness,
    )
    h, h_dot = road.heights(t).T, road.rates(t).T
    x0 = np.zeros(2 * model.n_dofs)
    x0[: model.n_dofs] = quasi_static_gain(model) @ h[0]
    nominal = np.array([u.harvester_damping for u in vehicle.units])
    controllers: dict[str, tuple[Law, bool]] = {"passive": (constant_damping(nominal), False)}
    for name in laws:
        controllers[name] = (semi_active_law(model, name, limits, weights=weights), True)
    controllers["active-lqr"] = (lqr_active(model, weights), True)
    if vehicle.electronics is not None:  # the file's draws replace the assumed overhead
        e = vehicle.electronics
        overhead_w = e.converter_quiescent_power + e.controller_power
    cases, runs = [], {}
    for name, (law, electronics) in controllers.items():
        run = simulate_struts(model, h, h_dot, dt, law, limits, x0)
        case = {"name": name} | case_metrics(run, warmup, overhead_w, electronics)
        if vehicle.electronics is not None:  # self-powered from the store, over the whole run
            case |= case_storage(run, electronics).fields()
        cases.append(case)
        runs[name] = run
    settings = {
        "vehicle": vehicle.name,
        "road_class": str(road_class).strip().upper(),
        "speed_m_s": float(speed),
        "tracks": tracks,
        "tire": tire,
        "waviness": float(waviness),
        "seed": seed,
        "duration_s": float(duration),
        "warmup_s": float(warmup),
        "dt_s": float(dt),
        "max_damping_n_s_m": limits.max_damping,
        "min_load_resistance_ohm": list(limits.min_load_resistance),
        "overhead_w_per_unit": overhead_w,
        "self_powered_from": "store" if vehicle.electronics is not None else "overhead",
        "harvester_model": "damper",
    }
    result = {"cases": cases, "settings": settings}
    if keep_runs:
        result["runs"] = runs
    return result
