"""Active suspension by LQR, compared with the passive harvesting suspension on a random road.

The active variant replaces every harvester by a force actuator f_l [N] between body and
unsprung mass (springs and tires stay;
:func:`~regen_suspension.model.state_space.vehicle_state_space`
with ``kind="active"``). The LQR is designed with ``control.lqr`` on the actuator inputs only,
in the quasi-static coordinates x~ = x - E h (deviation from the position the vehicle rests in
on the current road heights), for the cost

    J = int ( z^T W z + w_f |f|^2 ) dt,  z = [heave, roll, pitch accelerations, travel_l,
                                              tire_load_l] = C_z x~ + D_z f,

so Q = C_z^T W C_z, R = D_z^T W D_z + w_f I and the cross term N = C_z^T W D_z (body
accelerations depend on the actuator forces directly). The feedback f = -K x~ uses suspension
deflections, tire deflections and absolute velocities: x~ is a linear function of them (it
vanishes exactly when both deflections do), so no absolute road height is needed.

Mean actuator power per unit is E[f_l (Z_l' - z_l')] (positive: the actuator supplies it). An
actuator can also regenerate; for jointly Gaussian f and v with correlation rho,
E[(f v)^+] = sigma_f sigma_v (rho + (2/pi)(sqrt(1 - rho^2) + rho arcsin rho)) / 2 is the mean
power it must supply if nothing is recovered, reported beside the net mean.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

import control as ct
import numpy as np

from .. import errors
from ..errors import InputError
from ..model import VehicleModel
from ..model.state_space import system_name, vehicle_state_space
from ..random_road import (
    OutputCovariance,
    RoadSpec,
    output_covariance,
    random_road_response,
    ride_fields,
    ride_metrics,
    road_system,
    unbounded_reasons,
)

__all__ = [
    "DAMPING_CASES",
    "LqrDesign",
    "LqrWeights",
    "actuator_power",
    "compare_lqr",
    "design_lqr",
    "positive_part_mean",
    "tradeoff",
]

DAMPING_CASES = (0.25, 0.5, 0.75, 1.0)
WEIGHT_RANGE = 1e12  # accepted LQR weights: up to this factor above (force: below) the default
# Default trade-off sweeps: factors on the LQR acceleration weights, harvester damping scales.
COMFORT_FACTORS = tuple(float(f) for f in np.geomspace(0.1, 1e4, 11))
DAMPING_SWEEP = tuple(float(s) for s in np.linspace(0.1, 2.0, 12))


@dataclass(frozen=True)
class LqrWeights:
    """Weights of the LQR cost, each 1 / (acceptable size)^2 (Bryson's rule).

    Attributes
    ----------
    heave_acc : float
        Heave acceleration weight [1/(m/s^2)^2] (default: 1 m/s^2 acceptable).
    roll_acc, pitch_acc : float
        Roll and pitch acceleration weights [1/(rad/s^2)^2] (default: 1 rad/s^2).
    travel : float
        Suspension travel weight per unit [1/m^2] (default: 0.05 m).
    tire_load : float
        Dynamic tire load weight per unit [1/N^2] (default: 1000 N).
    force : float
        Actuator force weight per actuator [1/N^2] (default: 1000 N).
    """

    heave_acc: float = 1.0
    roll_acc: float = 1.0
    pitch_acc: float = 1.0
    travel: float = 1.0 / 0.05**2
    tire_load: float = 1.0 / 1000.0**2
    force: float = 1.0 / 1000.0**2

    def __post_init__(self):
        # Only ratios of weights matter; beyond 1e12 times the defaults the Riccati equation
        # leaves double precision.
        for f in fields(self):
            top = WEIGHT_RANGE * f.default
            value = errors.non_negative(f"LQR weight {f.name}", getattr(self, f.name), maximum=top)
            object.__setattr__(self, f.name, value)
        bottom = type(self).force / WEIGHT_RANGE  # the dataclass default
        if not self.force >= bottom:
            raise InputError(
                f"LQR weight force must be >= {bottom:g} (R must be positive definite), "
                f"got {self.force!r}"
            )

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


@dataclass(frozen=True)
class LqrDesign:
    """An LQR design of the active suspension, f = -K x~.

    Attributes
    ----------
    gain : numpy.ndarray, shape (N, n_x)
        The gain K [N per state unit].
    poles : numpy.ndarray
        Closed-loop poles [rad/s].
    closed_loop : control.StateSpace
        Inputs ``hdot_l``, ``h_l`` (quasi-static form, as for the passive vehicle); outputs the
        active vehicle's plus ``force_l`` [N].
    weights : LqrWeights
        The weights it was designed with.
    """

    gain: np.ndarray
    poles: np.ndarray
    closed_loop: ct.StateSpace
    weights: LqrWeights

    @property
    def stable(self) -> bool:
        return bool(self.poles.real.max() < 0.0)


def _cost_matrices(sys: ct.StateSpace, n_units: int, weights: LqrWeights):
    """(Q, R, N) of the LQR cost on the actuator inputs of the quasi-static active system."""
    rows, w = [], []
    for name, weight in (
        ("heave_acc", weights.heave_acc),
        ("roll_acc", weights.roll_acc),
        ("pitch_acc", weights.pitch_acc),
    ):
        rows.append(sys.output_labels.index(name))
        w.append(weight)
    for base, weight in (("travel", weights.travel), ("tire_load", weights.tire_load)):
        for i in range(1, n_units + 1):
            rows.append(sys.output_labels.index(f"{base}_{i}"))
            w.append(weight)
    f_cols = [sys.input_labels.index(f"f_{i}") for i in range(1, n_units + 1)]
    Cz = np.asarray(sys.C)[rows]
    Dz = np.asarray(sys.D)[np.ix_(rows, f_cols)]
    W = np.diag(w)
    Q = Cz.T @ W @ Cz
    R = Dz.T @ W @ Dz + weights.force * np.eye(n_units)
    N = Cz.T @ W @ Dz
    # exactly symmetric (control.lqr checks), the products are only so up to rounding
    Q, R = 0.5 * (Q + Q.T), 0.5 * (R + R.T)
    return Q, R, N, f_cols


def design_lqr(model: VehicleModel, weights: LqrWeights | None = None) -> LqrDesign:
    """LQR state feedback for the active variant of ``model`` (see the module docstring).

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model; its harvesters become force actuators.
    weights : LqrWeights, optional
        The cost weights; default ``LqrWeights()``.

    Returns
    -------
    LqrDesign
        The gain [N per state unit] and the closed loop.
    """
    weights = weights or LqrWeights()
    sys = vehicle_state_space(model, kind="active", coordinates="quasi_static")
    N = model.n_units
    Q, R, Ncross, f_cols = _cost_matrices(sys, N, weights)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    B_f = B[:, f_cols]
    # SlycotError is a RuntimeError; ControlArgument (a TypeError) on a Q rounded asymmetric
    failures = (RuntimeError, TypeError, ArithmeticError, np.linalg.LinAlgError)
    with errors.solving("the LQR design (Riccati equation)", failures):
        K, _, poles = ct.lqr(A, B_f, Q, R, Ncross)
    K = np.asarray(K)
    road_cols = [i for i in range(sys.ninputs) if i not in f_cols]
    A_cl = A - B_f @ K
    C_cl = np.vstack([C - D[:, f_cols] @ K, -K])
    D_cl = np.vstack([D[:, road_cols], np.zeros((N, len(road_cols)))])
    closed = ct.ss(
        A_cl,
        B[:, road_cols],
        C_cl,
        D_cl,
        inputs=[sys.input_labels[i] for i in road_cols],
        outputs=list(sys.output_labels) + [f"force_{i}" for i in range(1, N + 1)],
        states=list(sys.state_labels),
        name=system_name(model, "LQR"),
    )
    return LqrDesign(K, np.asarray(poles), closed, weights)


def positive_part_mean(cov_xy: float, var_x: float, var_y: float) -> float:
    """E[(X Y)^+] for zero-mean jointly Gaussian X, Y with the given (co)variances."""
    sx, sy = math.sqrt(var_x), math.sqrt(var_y)
    if sx == 0.0 or sy == 0.0:
        return 0.0
    rho = min(1.0, max(-1.0, cov_xy / (sx * sy)))
    absolute = (2.0 / math.pi) * sx * sy * (math.sqrt(1.0 - rho**2) + rho * math.asin(rho))
    return 0.5 * (cov_xy + absolute)


def actuator_power(cov: OutputCovariance, n_units: int) -> dict:
    """Mean actuator power per unit [W]: net E[f v] and supplied E[(f v)^+], v = Z' - z'."""
    net, supplied, rms_force = [], [], []
    for i in range(1, n_units + 1):
        f, v = f"force_{i}", f"travel_rate_{i}"
        c, vf, vv = cov.covariance(f, v), cov.variance(f), cov.variance(v)
        net.append(c)
        supplied.append(positive_part_mean(c, vf, vv))
        rms_force.append(math.sqrt(vf))
    return {
        "actuator_power_w": net,
        "actuator_power_total_w": float(sum(net)),
        "actuator_supplied_power_w": supplied,
        "actuator_supplied_power_total_w": float(sum(supplied)),
        "rms_force_n": rms_force,
    }


def _summary(ride: dict) -> dict:
    keep = (
        "rms_weighted_acceleration_m_s2",
        "rms_body_acceleration_m_s2",
        "rms_suspension_travel_m",
        "rms_tire_load_n",
    )
    return {k: ride[k] for k in keep}


def _active_row(model: VehicleModel, spec: RoadSpec, design: LqrDesign, road=None):
    """(row, {field: reason}) of the LQR design on the road."""
    road = road or road_system(model, spec)
    cov = output_covariance(design.closed_loop, road)
    row = {"design": "LQR", "stable": design.stable}
    row |= _summary(ride_metrics(cov, model.n_units)) | actuator_power(cov, model.n_units)
    fields = {k: v for k, v in ride_fields(model.n_units).items() if k in row}
    return row, unbounded_reasons(cov, fields)


def _passive_row(model: VehicleModel, spec: RoadSpec, scale: float):
    """(row, {field: reason}) of the passive vehicle with harvester damping times ``scale``."""
    scaled = VehicleModel(model.vehicle.with_damping_scale(scale))
    res = random_road_response(scaled, spec)
    row = {"design": f"passive {scale:g} C", "damping_scale": scale}
    row |= _summary(res.ride)
    row |= {
        "harvested_power_w": res.harvested_power_w,
        "harvested_power_total_w": res.harvested_power_total_w,
    }
    return row, {k: v for k, v in res.unbounded.items() if k in row}


def compare_lqr(
    model: VehicleModel,
    spec: RoadSpec,
    weights: LqrWeights | None = None,
    scales=DAMPING_CASES,
) -> dict:
    """Passive harvesting suspension at each damping scale and the LQR design on the same road.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    spec : RoadSpec
        The random road.
    weights : LqrWeights, optional
        The LQR cost weights; default ``LqrWeights()``.
    scales : sequence of float
        Harvester damping scales of the passive rows.

    Returns
    -------
    dict
        ``{"designs": [row, ...], "weights": {...}, "unbounded": {field: reason}}``; per row
        the Wk-weighted RMS heave acceleration [m/s^2], RMS body accelerations, RMS travel [m]
        and tire load [N] per unit, and the harvested (passive) or actuator (LQR) power [W].

    Raises
    ------
    IllConditionedError
        A Lyapunov or Riccati residual exceeds its tolerance.
    """
    design = design_lqr(model, weights)
    rows, unbounded = [], {}
    for s in scales:
        row, why = _passive_row(model, spec, float(s))
        rows.append(row)
        unbounded |= why
    row, why = _active_row(model, spec, design)
    rows.append(row)
    unbounded |= why
    return {"designs": rows, "weights": asdict(design.weights), "unbounded": unbounded}


def tradeoff(
    model: VehicleModel,
    spec: RoadSpec,
    weights: LqrWeights | None = None,
    comfort_factors=COMFORT_FACTORS,
    damping_scales=DAMPING_SWEEP,
) -> dict:
    """Comfort against power and road holding, sweeping LQR weights and harvester damping.

    LQR: the three body-acceleration weights times each factor (the others fixed); passive:
    harvester damping times each scale.

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    spec : RoadSpec
        The random road.
    weights : LqrWeights, optional
        Base LQR weights; default ``LqrWeights()``.
    comfort_factors : sequence of float
        Factors on the body-acceleration weights.
    damping_scales : sequence of float
        Harvester damping scales of the passive designs.

    Returns
    -------
    dict
        Arrays (SI): ``lqr_comfort_factor``, ``lqr_weighted_acc``, ``lqr_net_power_w``,
        ``lqr_supplied_power_w``, ``lqr_tire_load_n``; ``passive_damping_scale``,
        ``passive_weighted_acc``, ``passive_harvested_w``, ``passive_tire_load_n`` (tire load:
        mean over units of the RMS elastic tire load; inf where unbounded).
    """
    weights = weights or LqrWeights()
    road = road_system(model, spec)
    out: dict[str, list[float]] = {}

    def add(key, value):
        out.setdefault(key, []).append(float(value))

    for factor in comfort_factors:
        scaled = {
            k: getattr(weights, k) * float(factor) for k in ("heave_acc", "roll_acc", "pitch_acc")
        }
        row, _ = _active_row(model, spec, design_lqr(model, replace(weights, **scaled)), road)
        add("lqr_comfort_factor", factor)
        add("lqr_weighted_acc", row["rms_weighted_acceleration_m_s2"])
        add("lqr_net_power_w", row["actuator_power_total_w"])
        add("lqr_supplied_power_w", row["actuator_supplied_power_total_w"])
        add("lqr_tire_load_n", np.mean(row["rms_tire_load_n"]))
    for scale in damping_scales:
        row, _ = _passive_row(model, spec, float(scale))
        add("passive_damping_scale", scale)
        add("passive_weighted_acc", row["rms_weighted_acceleration_m_s2"])
        add("passive_harvested_w", row["harvested_power_total_w"])
        add("passive_tire_load_n", np.mean(row["rms_tire_load_n"]))
    return {k: np.array(v) for k, v in out.items()}
