"""Random-road results from the output covariance: harvested power, comfort, travel, tire load."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..full_vehicle.static import static_state
from ..full_vehicle.validity import lift_off_probability
from ..model import VehicleModel
from ..model.state_space import unit_signals, vehicle_state_space
from .covariance import _STATIC, _TIRE_WHITE, OutputCovariance, output_covariance
from .road_model import RoadModel, road_system
from .spec import RoadSpec

__all__ = [
    "PER_UNIT_RMS",
    "RandomRoadResult",
    "random_road_response",
    "ride_fields",
    "ride_metrics",
    "road_description",
    "road_power_metrics",
    "unbounded_reasons",
]

# Per-unit RMS fields of the result -> the base name of the output (``<base>_<unit>``).
PER_UNIT_RMS = {
    "rms_body_point_acceleration_m_s2": "body_acc",
    "rms_unsprung_acceleration_m_s2": "unsprung_acc",
    "rms_suspension_travel_m": "travel",
    "rms_travel_rate_m_s": "travel_rate",
    "rms_tire_load_n": "tire_load",
    "rms_tire_load_total_n": "tire_load_total",
}


def ride_metrics(cov: OutputCovariance, n_units: int) -> dict:
    """RMS comfort, working-space and road-holding values shared by passive and active designs.

    Parameters
    ----------
    cov : OutputCovariance
        Output covariance of the vehicle on the road.
    n_units : int
        Number of units N.

    Returns
    -------
    dict
        Keys (SI): ``rms_body_acceleration_m_s2`` {heave, roll, pitch} (roll and pitch in
        rad/s^2), ``rms_weighted_acceleration_m_s2`` (Wk on heave at the mass centre),
        ``rms_weighted_rotational_acceleration_rad_s2`` {roll, pitch} (We),
        ``rms_body_point_acceleration_m_s2``, ``rms_unsprung_acceleration_m_s2``,
        ``rms_suspension_travel_m``, ``rms_travel_rate_m_s``, ``rms_tire_load_n`` (elastic
        k (h - z)), ``rms_tire_load_total_n`` (with c (hdot - z')); lists per unit, inf where
        unbounded.
    """
    per = PER_UNIT_RMS
    out = {
        "rms_body_acceleration_m_s2": {
            dof: cov.rms(f"{dof}_acc") for dof in ("heave", "roll", "pitch")
        },
        "rms_weighted_acceleration_m_s2": cov.rms("heave_acc_Wk"),
        "rms_weighted_rotational_acceleration_rad_s2": {
            dof: cov.rms(f"{dof}_acc_We") for dof in ("roll", "pitch")
        },
    }
    out |= {key: [cov.rms(n) for n in unit_signals(n_units, base)] for key, base in per.items()}
    return out


def unbounded_reasons(cov: OutputCovariance, fields: dict[str, list[str]]) -> dict[str, str]:
    """Why result fields are unbounded, for the fields whose outputs have infinite variance.

    Parameters
    ----------
    cov : OutputCovariance
        Output covariance of the vehicle on the road.
    fields : dict of str to list of str
        Field name -> the outputs it is made of (:func:`ride_fields`).

    Returns
    -------
    dict of str to str
        Field -> reason, for the unbounded fields only.
    """
    reasons = {}
    for key, outputs in fields.items():
        why = [r for r in (cov.reason(o) for o in outputs) if r is not None]
        if why:
            bad = [o for o in outputs if cov.reason(o) is not None]
            reasons[key] = f"{', '.join(bad)}: {why[0]}"
    return reasons


def ride_fields(n_units: int) -> dict[str, list[str]]:
    """The outputs each :func:`ride_metrics` field is made of (for :func:`unbounded_reasons`).

    Parameters
    ----------
    n_units : int
        Number of units N.

    Returns
    -------
    dict of str to list of str
        Field name -> output names.
    """
    return {
        "rms_body_acceleration_m_s2": ["heave_acc", "roll_acc", "pitch_acc"],
        "rms_weighted_acceleration_m_s2": ["heave_acc_Wk"],
        "rms_weighted_rotational_acceleration_rad_s2": ["roll_acc_We", "pitch_acc_We"],
        **{key: unit_signals(n_units, base) for key, base in PER_UNIT_RMS.items()},
    }


def road_power_metrics(cov: OutputCovariance, model: VehicleModel) -> tuple[dict, dict]:
    """Mean road input power and tire dissipation per wheel, and reasons where unbounded.

    Input power per wheel: E[hdot_l F_l] with F_l = k_l (h_l - z_l) + c_l (hdot_l - z_l') the
    tire force. Computed directly when the road velocity is band-limited; for white road
    velocity it is unbounded when c_l > 0, and for c_l = 0 it is k_l E[z_l' (h_l - z_l)].
    Tire dissipation c_l E[(hdot_l - z_l')^2].

    Parameters
    ----------
    cov : OutputCovariance
        Output covariance of the vehicle on the road.
    model : VehicleModel
        The vehicle's model.

    Returns
    -------
    powers : dict
        ``input_power_w`` and ``tire_dissipation_w`` per unit [W].
    unbounded : dict of str to str
        Field -> why it is unbounded.
    """
    m = model.matrices
    N = model.n_units
    k = np.diag(m.K_road[3:, :])
    c = np.diag(m.C_road[3:, :])
    dofs = model.dofs
    power, loss, static = [], [], []
    for i in range(N):
        hdot, rate, defl = f"hdot_{i + 1}", f"{dofs[3 + i]}_rate", f"tire_deflection_{i + 1}"
        if cov.reason(hdot) is None:  # band-limited road velocity
            power.append(cov.covariance(hdot, f"tire_load_total_{i + 1}"))
        elif c[i] == 0.0:
            power.append(k[i] * cov.covariance(rate, defl))
            if cov.reason(defl) is not None:
                static.append(i + 1)
        else:
            power.append(math.inf)
        loss.append(0.0 if c[i] == 0.0 else c[i] * cov.variance({hdot: 1.0, rate: -1.0}))
    reasons = {}
    if any(math.isinf(x) for x in loss):
        reasons["tire_dissipation_w"] = _TIRE_WHITE
    if static:
        reasons["input_power_w"] = f"tire deflection of units {static}: {_STATIC}"
    elif any(math.isinf(x) for x in power):
        reasons["input_power_w"] = _TIRE_WHITE
    return {"input_power_w": power, "tire_dissipation_w": loss}, reasons


@dataclass(frozen=True)
class RandomRoadResult:
    """Random-road performance of a harvesting vehicle (SI; per-unit lists in unit order).

    Non-finite values (inf) are unbounded quantities; ``unbounded`` says why, per field.
    ``as_dict()`` gives the JSON contract of ``regen-suspension random-road``.

    Attributes
    ----------
    harvested_power_w : list of float
        Mean power collected in each load [W].
    harvested_power_total_w : float
        Their sum [W].
    harvester_dissipation_w : list of float
        Mean harvester dissipation per unit (load + coil) [W].
    input_power_w : list of float
        Mean road input power per wheel [W].
    tire_dissipation_w : list of float
        Mean tire dissipation per wheel [W].
    ride : dict
        RMS comfort, travel and tire-load values (:func:`ride_metrics`).
    unbounded : dict of str to str
        Field -> why it is unbounded.
    road : dict
        The road's parameters (:func:`road_description`).
    harvester_model : str
        "damper" or "circuit".
    lift_off_probability : list of float or None
        P(dynamic tire load < -static load) of the Gaussian response, per unit (None where
        the tire load is unbounded).
    """

    harvested_power_w: list[float]
    harvested_power_total_w: float
    harvester_dissipation_w: list[float]
    input_power_w: list[float]
    tire_dissipation_w: list[float]
    ride: dict
    unbounded: dict[str, str]
    road: dict
    harvester_model: str
    # Per unit P(dynamic tire load < -static load) of the Gaussian response; None where the
    # tire load is unbounded (``validity.lift_off_probability``).
    lift_off_probability: list[float | None] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {
            "harvested_power_w": self.harvested_power_w,
            "harvested_power_total_w": self.harvested_power_total_w,
            "harvester_dissipation_w": self.harvester_dissipation_w,
            "input_power_w": self.input_power_w,
            "tire_dissipation_w": self.tire_dissipation_w,
            **self.ride,
            "lift_off_probability": self.lift_off_probability,
            "harvester_model": self.harvester_model,
            "road": self.road,
            "unbounded": self.unbounded,
        }


def road_description(spec: RoadSpec, road: RoadModel) -> dict:
    """The road's parameters and derived intensities, for reports (SI).

    Parameters
    ----------
    spec : RoadSpec
        The road.
    road : RoadModel
        Its road model.

    Returns
    -------
    dict
        Class, speed, tracks, delay, band, intensities and Pade orders.
    """
    level = spec.intensity
    shaping = spec.shaping
    return {
        "road_class": spec.road_class,
        "gd_n0_m3": spec.spectrum.roughness_m3,
        "waviness": spec.spectrum.waviness,
        "road_psd": None if not spec.spectrum.table_n else spec.spectrum.describe(),
        "shaping_filter": None if shaping is None else shaping.describe(),
        "speed_m_s": spec.speed,
        "tracks": spec.tracks,
        "wheelbase_delay": spec.wheelbase_delay,
        "band_cycles_per_m": None if spec.band is None else list(spec.band),
        "band_hz": None if spec.band is None else list(spec.band_hz),
        "velocity_psd_one_sided_m2_s2_per_hz": level.one_sided_hz,
        "velocity_intensity_two_sided_m2_s": level.two_sided_hz,
        "pade_orders": {f"{tau:.6g}": n for tau, n in road.pade_orders.items()},
    }


def random_road_response(
    model: VehicleModel, spec: RoadSpec, *, kind: str | None = None
) -> RandomRoadResult:
    """Random-road performance of ``model`` on ``spec`` from one Lyapunov solution.

    Mean harvester dissipation per unit: C_l E[(Z_l' - z_l')^2] (damper) or (R_l + r_l) E[I_l^2]
    (circuit); mean harvested power: R_l/(R_l + r_l) C_l E[...] or R_l E[I_l^2].

    Parameters
    ----------
    model : VehicleModel
        The vehicle's model.
    spec : RoadSpec
        The road.
    kind : str or None
        "damper" or "circuit"; None: "circuit" when every unit has an inductance.

    Returns
    -------
    RandomRoadResult
        Mean powers [W], RMS accelerations [m/s^2, rad/s^2], travel [m] and tire loads [N],
        ``unbounded`` reasons for the infinite ones; ``as_dict()`` is the CLI's JSON.

    Raises
    ------
    IllConditionedError
        The Lyapunov residual exceeds its tolerance.
    InputError
        A bad road or kind.
    """
    kind = kind or ("circuit" if model.has_circuit else "damper")
    if kind not in ("damper", "circuit"):
        raise InputError(f"kind must be 'damper' or 'circuit', got {kind!r}")
    road = road_system(model, spec)
    cov = output_covariance(vehicle_state_space(model, kind=kind, coordinates="quasi_static"), road)
    N = model.n_units
    units = model.vehicle.units
    if kind == "circuit":
        i2 = [cov.variance(n) for n in unit_signals(N, "current")]
        h = [u.harvester for u in units]
        dissipation = [
            (x.load_resistance + x.coil_resistance) * v for x, v in zip(h, i2, strict=True)
        ]
        harvested = [x.load_resistance * v for x, v in zip(h, i2, strict=True)]
    else:
        v2 = [cov.variance(n) for n in unit_signals(N, "travel_rate")]
        # MR^2 C: the harvester's damping acts on the strut velocity MR s'.
        dissipation = [c * v for c, v in zip(model.wheel_damping, v2, strict=True)]
        harvested = [u.load_share * p for u, p in zip(units, dissipation, strict=True)]
    road_power, reasons = road_power_metrics(cov, model)
    fields = ride_fields(N)
    base = "current" if kind == "circuit" else "travel_rate"
    fields["harvester_dissipation_w"] = fields["harvested_power_w"] = unit_signals(N, base)
    ride = ride_metrics(cov, N)
    static_load = static_state(model).tire_load
    return RandomRoadResult(
        harvested_power_w=harvested,
        harvested_power_total_w=float(sum(harvested)),
        harvester_dissipation_w=dissipation,
        input_power_w=road_power["input_power_w"],
        tire_dissipation_w=road_power["tire_dissipation_w"],
        ride=ride,
        unbounded=unbounded_reasons(cov, fields) | reasons,
        road=road_description(spec, road),
        harvester_model=kind,
        lift_off_probability=lift_off_probability(static_load, ride["rms_tire_load_n"]),
    )
